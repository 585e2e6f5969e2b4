//! `run` prints each study's warnings on stderr, as its report says them (`warning: STUDY:
//! sentence`), whether stderr is a terminal or not: any kind's (a flywheel that cannot be built
//! as given, a candidate model not fitted), read from what the report would say.

use crate::support::Project;

/// Table 4's slots end at r = 55 mm, past its 50 mm rim: a geometry warning of the design.
const SWEEP: &str = "name: rim
study: inertance-sweep
flywheel: table4
omega: { from: 0, to: 100, step: 10 }
";

/// The sentence the report gives the sweep (the start the test looks for).
const RIM: &str = "warning: rim: slots run past the rim: they end at r = 55.0 mm";

#[test]
fn run_prints_a_studys_report_warnings_without_a_terminal() {
    let p = Project::with(&[("rim.yaml", SWEEP)]);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(err.lines().any(|l| l.starts_with(RIM)), "{err}");
    // The same sentence the report gives.
    let html = std::fs::read_to_string(p.path("reports/rim.html")).unwrap();
    assert!(html.contains("slots run past the rim: they end at r = 55.0 mm"));
    // Nothing to say, nothing said: a rerun renders nothing and prints no warning of a study
    // it did not run (the fresh report is left alone).
    let (code, _, err) = p.cli(&["run"]);
    assert_eq!(code, 0);
    assert!(!err.contains("warning:"), "{err}");
}

#[test]
fn run_prints_a_studys_report_warnings_on_a_terminal() {
    let p = Project::with(&[("rim.yaml", SWEEP)]);
    // `script` gives the command a pseudo-terminal (stderr a TTY: the progress bar is drawn).
    let bin = env!("CARGO_BIN_EXE_inerterlab");
    let command = format!("{bin} run --root '{}'", p.root().display());
    let out = std::process::Command::new("script").args(["-qec", &command, "/dev/null"]).output();
    let Ok(out) = out else {
        eprintln!("no `script` here to give a terminal: skipped");
        return;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains(RIM), "{text}");
}

/// `check` renders into a scratch directory and `--reports-dir` into another: neither takes
/// the project's reports' freshness record, so a plain `run` after them writes nothing (and
/// says no study's warnings again).
#[test]
fn check_and_another_reports_dir_leave_the_projects_reports_fresh() {
    let p = Project::with(&[("rim.yaml", SWEEP)]);
    p.run_ok();
    let (code, _, err) = p.cli(&["snapshot", "rim"]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = p.cli(&["check"]);
    assert_eq!(code, 0, "{out}{err}");
    let other = p.path("elsewhere");
    let (code, out, err) = p.cli(&["run", "--reports-dir", other.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(other.join("rim.html").exists(), "{out}");
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(!out.contains("wrote"), "a fresh report was rendered again: {out}");
    assert!(!err.contains("warning:"), "{err}");
    // And the other directory is fresh in its own right.
    let (_, out, _) = p.cli(&["run", "--reports-dir", other.to_str().unwrap()]);
    assert!(!out.contains("wrote"), "{out}");
}
