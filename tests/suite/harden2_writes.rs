//! Nothing is written or deleted outside reports/ and cache/ whatever links were left there;
//! templates may not pull in files from elsewhere nor loop for ever; plotted ranges stay sane
//! for extreme values. Through the real binary on a temp project.

use crate::support;

use std::fs;
use std::os::unix::fs::symlink;
use std::path::Path;
use std::time::Duration;
use support::{tree, Project, CAR, SWEEP};

const LIMIT: Duration = Duration::from_secs(120);

fn is_link(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
}

#[test]
fn links_left_in_reports_are_replaced_never_written_or_deleted_through() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    let outside = tempfile::tempdir().unwrap();
    let victim = outside.path().join("victim.txt");
    fs::write(&victim, "keep me").unwrap();
    let precious = outside.path().join("precious.svg");
    fs::write(&precious, "<svg/>").unwrap();
    let reports = p.path("reports");
    fs::create_dir_all(&reports).unwrap();
    // Links at the report's own names, at the old fixed temp names, and at its figure folder.
    for name in ["sweep.html", "sweep.md", "sweep.html.tmp", "sweep.md.tmp"] {
        symlink(&victim, reports.join(name)).unwrap();
    }
    symlink(outside.path(), reports.join("sweep")).unwrap();
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(fs::read_to_string(&victim).unwrap(), "keep me", "a report was written through a link");
    assert!(precious.exists(), "stale-SVG removal deleted a file outside reports/");
    assert_eq!(fs::read_dir(outside.path()).unwrap().count(), 2, "a file was added outside reports/");
    for name in ["sweep.html", "sweep.md", "sweep"] {
        assert!(!is_link(&reports.join(name)), "reports/{name} is still a link");
    }
    assert!(fs::read_to_string(reports.join("sweep.html")).unwrap().contains("<html"));
    assert!(reports.join("sweep").is_dir());
    // No temp file of ours is left behind.
    let temps: Vec<String> = tree(&reports).into_keys().filter(|n| n.contains(".tmp-")).collect();
    assert!(temps.is_empty(), "{temps:?}");
}

/// The repo's templates copied into the project, so it can change them.
fn with_templates(p: &Project) -> std::path::PathBuf {
    let dir = p.path("templates");
    fs::create_dir_all(&dir).unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("templates");
    for entry in fs::read_dir(repo).unwrap() {
        let path = entry.unwrap().path();
        fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
    }
    dir
}

#[test]
fn a_template_linked_to_a_file_outside_templates_is_refused() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    let dir = with_templates(&p);
    let outside = tempfile::tempdir().unwrap();
    let secret = outside.path().join("secret.j2");
    fs::write(&secret, "SECRET {{ report.title }}").unwrap();
    symlink(&secret, dir.join("sweep.md.j2")).unwrap();
    // Refused as bad input (exit 2) when the templates are read, before anything runs.
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("outside the templates directory"), "{err}");
    assert!(!p.path("cache").exists() || tree(&p.path("cache")).is_empty(), "computed before refusing");
    assert!(!tree(&p.path("reports")).values().any(|b| String::from_utf8_lossy(b).contains("SECRET")));
    // A link within templates/ is fine.
    fs::remove_file(dir.join("sweep.md.j2")).unwrap();
    symlink(dir.join("study.md.j2"), dir.join("sweep.md.j2")).unwrap();
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn a_runaway_template_runs_out_of_fuel_with_a_clear_error() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    let dir = with_templates(&p);
    let endless = "{% for a in range(10000) %}{% for b in range(10000) %}{% for c in range(10000) %}\
                   x{% endfor %}{% endfor %}{% endfor %}";
    fs::write(dir.join("sweep.html.j2"), endless).unwrap();
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 1, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("template `sweep.html.j2` took more than"), "{err}");
}

/// Every figure axis at its extremes: huge and tiny inputs, flat series, values that
/// overflow a padded range. Each run must finish (no endless tick search in plotters) and
/// either render or fail with a located error.
#[test]
fn extreme_values_on_every_figure_axis_finish() {
    // b = 1.75e308 kg, flat: padding its range by 5 % overflowed to infinity and hung plotters'
    // tick search (reproduced: the run never finished). The second speed makes b infinite.
    let flat_huge = "name: sweep
study: inertance-sweep
flywheel: table2
vary:
  density: { Dense: 1.786e303 }
  pitch: { Fine: 2.5e-5 }
omega: [0]
";
    let overflowing = flat_huge.replace("omega: [0]", "omega: [0, 0.001]");
    // A passive inertance of 1e300 solves (a flat b(t) of 1e300 to plot); 1.79e308 makes the
    // solver's state non-finite (a located error).
    let huge_car = CAR.replace("inertance: 6", "inertance: 1.0e300");
    let huger_car = CAR.replace("inertance: 6", "inertance: 1.79e308");
    let tiny_car = CAR.replace("height: 0.1", "height: 1.0e-300");
    let sweeps = [
        SWEEP.replace("PLA: 1240, Steel: 8000", "PLA: 1.0e-300, Steel: 5.0e-324"),
        SWEEP.replace("PLA: 1240, Steel: 8000", "PLA: 1.0e300, Steel: 1.0e300"),
        SWEEP.replace("omega: { from: 0, to: 150, step: 5 }", "omega: [1.0e300, 1.7e308]"),
        SWEEP.replace("omega: { from: 0, to: 150, step: 5 }", "omega: [0, 5.0e-324]"),
        SWEEP.replace("omega: { from: 0, to: 150, step: 5 }", "omega: [1.0e20, 1.0000000000000002e20]"),
    ];
    let mut outcomes = Vec::new();
    let specs = [flat_huge.to_string(), overflowing, huge_car, huger_car, tiny_car];
    for (i, spec) in specs.iter().chain(&sweeps).enumerate() {
        let p = Project::with(&[("x.yaml", spec.as_str())]);
        let (code, out, err) = p.cli_within(&["run"], LIMIT);
        assert!(code == 0 || code == 1 || code == 2, "spec {i}: exit {code}: {out}{err}");
        assert!(!err.contains("panicked"), "spec {i}: {err}");
        if code != 0 {
            assert_eq!(err.lines().count(), 1, "spec {i}: {err}");
        }
        outcomes.push(code);
    }
    // The flat huge inertance used to hang the report stage: it must now render; its
    // overflowing neighbour is a located error, as is the solver's non-finite state.
    assert_eq!(&outcomes[..5], &[0, 1, 0, 1, 0], "{outcomes:?}");
    eprintln!("exit codes: {outcomes:?}");
}

/// Two `report: paper` studies with `figure: 2` both wrote reports/paper/fig2.svg, so the
/// Markdown showed one of them twice: now an error naming the file, and no report written.
#[test]
fn two_figures_with_one_file_name_are_an_error() {
    let fig2 =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/fig2_inertance.yaml"))
            .unwrap();
    let twin = fig2.replace("name: fig2-inertance", "name: fig2-twin");
    let p = Project::with(&[("fig2_inertance.yaml", fig2.as_str()), ("twin.yaml", twin.as_str())]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("two figures of the report are both paper/fig2.svg"), "{err}");
    assert!(!p.path("reports/paper.md").exists());
}

#[test]
fn temps_a_killed_run_left_in_reports_are_removed_and_a_live_one_kept() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    fs::create_dir_all(p.path("reports")).unwrap();
    // A process that has exited: its pid names a temp nobody will rename.
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let orphan = p.path(&format!("reports/.sweep.html.tmp-{dead}-0"));
    let live = p.path(&format!("reports/.sweep.html.tmp-{}-0", std::process::id()));
    fs::write(&orphan, "half a report").unwrap();
    fs::write(&live, "being written").unwrap();
    p.run_ok();
    assert!(!orphan.exists(), "an orphaned temp survived a run");
    assert!(live.exists(), "a live process's temp was removed");
}
