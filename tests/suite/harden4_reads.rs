//! Files the tool reads besides the specs are read with the specs' guards (issue 27, items 13
//! and 14): a measured road profile and a number snapshot must be regular files, at most a cap
//! long, and a profile inside the project. A FIFO, a device, a huge file or a link out of the
//! project is refused at once with exit 2, by every command that reads it.

use crate::support;

use std::path::Path;
use std::time::Duration;
use support::Project;

/// Long enough for a debug binary's start, far shorter than a hang.
const LIMIT: Duration = Duration::from_secs(60);

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

#[test]
fn a_road_profile_that_is_not_a_small_regular_file_inside_the_project_is_refused_by_every_command() {
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("road.csv"), "0,0\n1,0.01\n2,0\n").unwrap();
    let p = Project::with(&[]);
    let roads = p.path("roads");
    std::fs::create_dir_all(&roads).unwrap();
    mkfifo(&roads.join("fifo.csv"));
    std::os::unix::fs::symlink("/dev/zero", roads.join("zero.csv")).unwrap();
    std::os::unix::fs::symlink(outside.path().join("road.csv"), roads.join("out.csv")).unwrap();
    // Sparse: 2 GiB long, no disk used.
    std::fs::File::create(roads.join("huge.csv")).unwrap().set_len(2 << 30).unwrap();
    let cases = [
        ("roads/fifo.csv", "not a regular file"),
        ("roads/zero.csv", "outside the project"),
        ("roads/out.csv", "outside the project"),
        ("roads/huge.csv", "larger than"),
        (&*format!("{}/road.csv", outside.path().display()), "inside the project"),
        ("../road.csv", "inside the project"),
    ];
    let mut failures = Vec::new();
    for (file, why) in cases {
        p.write("measured.yaml", &support::measured_road(file));
        for command in [&["plan"][..], &["run"], &["results", "measured"], &["cache", "gc"]] {
            let (code, out, err) = p.cli_within(command, LIMIT);
            if code != 2 || !err.contains(why) || !err.contains("measured.yaml") {
                failures.push(format!("{file}, {command:?}: exit {code}: {out}{err}"));
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
    // A link inside the project to a file inside it is still read.
    std::fs::write(roads.join("real.csv"), "0,0\n1,0.01\n2,0\n20,0\n").unwrap();
    std::os::unix::fs::symlink(roads.join("real.csv"), roads.join("in.csv")).unwrap();
    p.write("measured.yaml", &support::measured_road("roads/in.csv"));
    let (code, out, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn a_snapshot_that_is_not_a_small_regular_file_is_refused_before_anything_runs() {
    let p = Project::with(&[("sweep.yaml", support::SWEEP)]);
    let reports = p.path("reports");
    std::fs::create_dir_all(&reports).unwrap();
    let snapshot = reports.join("sweep.numbers.json");
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("n.json"), "{}").unwrap();
    type Make = Box<dyn Fn(&Path)>;
    let makers: [(&str, Make); 3] = [
        ("a FIFO", Box::new(mkfifo)),
        ("a huge file", Box::new(|p: &Path| std::fs::File::create(p).unwrap().set_len(3 << 30).unwrap())),
        ("a link", {
            let target = outside.path().join("n.json");
            Box::new(move |p: &Path| std::os::unix::fs::symlink(&target, p).unwrap())
        }),
    ];
    for (what, make) in makers {
        let _ = std::fs::remove_file(&snapshot);
        make(&snapshot);
        let (code, out, err) = p.cli_within(&["check"], LIMIT);
        assert_eq!(code, 2, "{what}: {out}{err}");
        assert!(err.contains("sweep.numbers.json"), "{what}: {err}");
        assert!(!p.path("cache").exists(), "{what}: computed before refusing");
    }
}
