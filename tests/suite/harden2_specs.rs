//! Spec files that are not files (a device, a FIFO, links to them), too large, or nested deep
//! enough to make the YAML parser quadratic: each one `error:` line naming the file (and the
//! line and column), exit code 2, promptly.

use crate::support;

use std::fs;
use std::os::unix::fs::symlink;
use std::time::Duration;
use support::{Project, SWEEP};

const LIMIT: Duration = Duration::from_secs(60);

fn mkfifo(path: &std::path::Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

fn refused(p: &Project, args: &[&str], want: &str) {
    let oneshot = matches!(args[0], "inertance" | "simulate");
    let (code, out, err) = if oneshot { p.oneshot_within(args, LIMIT) } else { p.cli_within(args, LIMIT) };
    assert_eq!(code, 2, "{args:?}: {out}{err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: ") && err.contains(want), "{args:?}: `{want}` not in {err}");
    assert!(!p.path("cache").exists() || fs::read_dir(p.path("cache")).unwrap().count() == 0);
}

#[test]
fn devices_fifos_and_links_to_them_are_not_read_as_specs() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    refused(&p, &["run", "/dev/zero"], "not a regular file");
    let fifo = p.path("experiments/fifo.yaml");
    mkfifo(&fifo);
    refused(&p, &["run", fifo.to_str().unwrap()], "not a regular file");
    let zero = p.path("zero.yaml");
    symlink("/dev/zero", &zero).unwrap();
    refused(&p, &["inertance", "--flywheel", zero.to_str().unwrap(), "--omega", "0"], "not a regular file");
    fs::remove_file(&fifo).unwrap();
    // Presets linked to a device and to a FIFO.
    let presets = p.path("experiments/presets/flywheels.yaml");
    fs::remove_file(&presets).unwrap();
    symlink("/dev/zero", &presets).unwrap();
    refused(&p, &["run"], "presets/flywheels.yaml");
    fs::remove_file(&presets).unwrap();
    let fifo = p.path("fifo");
    mkfifo(&fifo);
    symlink(&fifo, &presets).unwrap();
    refused(&p, &["plan"], "not a regular file");
}

#[test]
fn large_and_deeply_nested_specs_are_refused_before_parsing() {
    let p = Project::with(&[]);
    // 100 000 brackets in a free-form value took libyaml 39 s.
    p.write("deep.yaml", &format!("{SWEEP}paper: {}\n", "[".repeat(100_000)));
    refused(&p, &["run"], "deep.yaml:8:72: nested more than 64 levels deep");
    p.write("deep.yaml", &format!("{SWEEP}paper:\n  {}x\n", "- ".repeat(100_000)));
    refused(&p, &["plan"], "deep.yaml:9:3: nested more than");
    let padding = format!("# {}\n", "x".repeat(1000)).repeat(1100);
    p.write("deep.yaml", &format!("{SWEEP}{padding}"));
    refused(&p, &["run"], "deep.yaml: larger than 1048576 bytes");
    // A spec with ordinary nesting still runs.
    p.write("deep.yaml", &format!("{SWEEP}paper: {{ a: [[1, 2], {{ b: [3] }}] }}\n"));
    let (code, out, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn errors_name_the_field_and_cause_at_fault() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = inerterlab::spec::Presets::load(&root.join("experiments"), root).unwrap();
    let spec =
        |flywheel: &str| format!("name: x\nstudy: inertance-sweep\nflywheel: {flywheel}\nomega: [0, 10]\n");
    for (flywheel, path, message) in [
        ("{ preset: table2, pitch: 1e-300 }", "flywheel.pitch", "too fine"),
        ("{ preset: table2, slot_count: 1e15 }", "flywheel.slot_count", "at most 1000000 slots, got 1e15"),
        ("{ preset: table2, slot_count: 2.5 }", "flywheel.slot_count", "whole number"),
    ] {
        let e = inerterlab::study::parse_study("x.yaml", &spec(flywheel), &presets).unwrap_err();
        assert_eq!(e.path, path, "{e}");
        assert!(e.message.contains(message), "{e}");
    }
}
