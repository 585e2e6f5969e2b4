//! A project of one's own: `init` lays out a folder in which every command works without
//! `--root`, and `snapshot` / `check` guard the numbers its reports print.

use inerterlab::snapshot::{self, Difference, Tolerance};
use std::fs;
use std::path::Path;
use std::process::Command;

/// The binary started inside `dir`, with no `--root`: (exit code, stdout, stderr).
fn inerterlab_in(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab")).args(args).current_dir(dir).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let (code, out, err) = inerterlab_in(dir, args);
    assert_eq!(code, 0, "inerterlab {args:?} failed:\n{out}{err}");
    out
}

/// A fresh project made by `init` in a temp dir (`<tmp>/study`, not yet existing).
fn project() -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let out = ok(tmp.path(), &["init", "study"]);
    assert!(out.contains("created study/experiments/my_study.yaml"), "{out}");
    let dir = tmp.path().join("study");
    (tmp, dir)
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "`{from}` not in {}", path.display());
    fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn init_lays_out_a_project_in_which_every_command_works_without_root() {
    let (_tmp, dir) = project();
    for file in [
        "experiments/presets/flywheels.yaml",
        "experiments/presets/vehicles.yaml",
        "experiments/REFERENCE.md",
        "experiments/my_study.yaml",
        "templates/study.md.j2",
        "templates/_table.html.j2",
        ".gitignore",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (rel, text) in inerterlab::project::files() {
        if rel.starts_with("templates/")
            || rel.starts_with("experiments/presets")
            || rel.ends_with("REFERENCE.md")
        {
            assert_eq!(
                fs::read_to_string(repo.join(&rel)).unwrap(),
                text,
                "{rel} differs from the project's"
            );
        }
    }
    let ignore = fs::read_to_string(dir.join(".gitignore")).unwrap();
    assert!(ignore.lines().any(|l| l == "cache/") && ignore.lines().any(|l| l == "reports/*"), "{ignore}");

    let plan = ok(&dir, &["plan"]);
    assert!(
        plan.contains("my-study / Without inerter") && plan.ends_with("2 tasks: 0 cached, 2 to compute\n"),
        "{plan}"
    );
    let run = ok(&dir, &["run"]);
    assert!(run.contains("computed 2, reused 0"), "{run}");
    for file in ["reports/my-study.html", "reports/my-study.md"] {
        assert!(dir.join(file).is_file(), "{file} not written");
    }
    let md = fs::read_to_string(dir.join("reports/my-study.md")).unwrap();
    assert!(md.contains("Passive 6 kg"), "{md}");
    assert!(ok(&dir, &["plan"]).ends_with("2 tasks: 2 cached, 0 to compute\n"));
    assert_eq!(ok(&dir, &["cache", "ls"]).lines().count(), 2);
    assert!(ok(&dir, &["cache", "verify"]).starts_with("2 entries, 0 corrupt"));
    // The one-shot commands read the project's presets too.
    assert!(ok(&dir, &["simulate", "--vehicle", "table3", "--inerter", "passive:6"])
        .contains("body_acceleration"));
}

#[test]
fn init_never_overwrites() {
    let tmp = tempfile::tempdir().unwrap();
    fs::create_dir_all(tmp.path().join("experiments")).unwrap();
    fs::write(tmp.path().join("experiments/my_study.yaml"), "mine").unwrap();
    fs::write(tmp.path().join("notes.txt"), "mine").unwrap();
    let (code, out, err) = inerterlab_in(tmp.path(), &["init", "."]);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("my_study.yaml") && err.contains("nothing was written"),
        "{err}"
    );
    assert_eq!(fs::read_to_string(tmp.path().join("experiments/my_study.yaml")).unwrap(), "mine");
    assert!(!tmp.path().join("experiments/presets").exists() && !tmp.path().join(".gitignore").exists());
    // A folder holding other files is fine.
    fs::remove_file(tmp.path().join("experiments/my_study.yaml")).unwrap();
    ok(tmp.path(), &["init", "."]);
    assert_eq!(fs::read_to_string(tmp.path().join("notes.txt")).unwrap(), "mine");
    let (code, _, err) = inerterlab_in(tmp.path(), &["init", "."]);
    assert!(code == 2 && err.contains("and ") && err.contains("more"), "{err}");
    let (code, _, err) = inerterlab_in(tmp.path(), &["init", "notes.txt"]);
    assert_eq!((code, err.as_str()), (2, "error: `notes.txt` is not a directory\n"));
}

#[test]
fn snapshot_then_check_passes_and_an_edited_input_fails_it_naming_the_moved_numbers() {
    let (_tmp, dir) = project();
    let out = ok(&dir, &["snapshot"]);
    assert!(out.starts_with("wrote ./reports/my-study.numbers.json ("), "{out}");
    let numbers = snapshot::read(&dir.join("reports/my-study.numbers.json")).unwrap();
    let rms = "my-study/rms/Passive 6 kg/RMS BA (m/s²)";
    assert!(numbers.contains_key(rms), "{:#?}", numbers.keys().collect::<Vec<_>>());
    assert!(numbers.keys().all(|id| !id.contains("blake3")), "provenance is not a result");

    let out = ok(&dir, &["check"]);
    assert!(out.starts_with("my-study: ") && out.contains("numbers match"), "{out}");
    let report = fs::read(dir.join("reports/my-study.md")).unwrap();

    // A comment is not a number.
    edit(&dir.join("experiments/my_study.yaml"), "# An example study", "# My study");
    ok(&dir, &["check"]);

    edit(&dir.join("experiments/my_study.yaml"), "inertance: 6 }", "inertance: 12 }");
    let (code, out, err) = inerterlab_in(&dir, &["check"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains(&format!("changed  {rms}: {} -> ", numbers[rms])), "{out}");
    assert!(out.contains(" %)"), "relative change shown: {out}");
    assert!(!out.contains("Without inerter/RMS BA"), "the reference did not move: {out}");
    assert!(out.contains("inputs/configuration: Passive 6 kg/Value: passive inerter, b = 6 kg -> passive inerter, b = 12 kg (+100.000 %)"), "{out}");
    assert!(out.ends_with("rerun `inerterlab snapshot` to accept them\n"), "{out}");
    // check writes no report: the page still shows what was snapshotted.
    assert!(fs::read(dir.join("reports/my-study.md")).unwrap() == report, "check rewrote the report");
}

#[test]
fn a_tolerance_lets_a_small_change_pass() {
    let (_tmp, dir) = project();
    ok(&dir, &["snapshot", "my-study"]);
    edit(&dir.join("experiments/my_study.yaml"), "suspension_damping: 1500", "suspension_damping: 1505");
    let (code, out, _) = inerterlab_in(&dir, &["check"]);
    assert_eq!(code, 1, "a 0.3 % damping change moves printed numbers: {out}");
    let out = ok(&dir, &["check", "my-study", "--rtol", "0.01"]);
    assert!(out.contains("numbers match"), "{out}");
    let (code, _, err) = inerterlab_in(&dir, &["check", "--rtol", "-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.starts_with("error: --rtol") && err.lines().count() == 1, "{err}");
}

#[test]
fn check_without_a_snapshot_or_of_an_unknown_report_is_an_input_error() {
    let (_tmp, dir) = project();
    let (code, _, err) = inerterlab_in(&dir, &["check"]);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: no snapshot") && err.contains("inerterlab snapshot"), "{err}");
    fs::create_dir_all(dir.join("reports")).unwrap();
    fs::write(dir.join("reports/my-study.numbers.json"), "[1, 2]").unwrap();
    let (code, _, err) = inerterlab_in(&dir, &["check"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.starts_with("error: `./reports/my-study.numbers.json`: ") && err.lines().count() == 1,
        "{err}"
    );
    let (code, _, err) = inerterlab_in(&dir, &["snapshot", "nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("no report `nope`") && err.contains("my-study"), "{err}");
}

fn numbers(pairs: &[(&str, &str)]) -> snapshot::Numbers {
    pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
}

#[test]
fn compare_lists_changed_new_and_removed_ids_with_their_relative_change() {
    let before = numbers(&[("a", "2.0000"), ("b", "1.00 to 2.00 kg"), ("c", "5"), ("gone", "1")]);
    let after = numbers(&[("a", "2.0100"), ("b", "1.00 to 2.02 kg"), ("c", "5"), ("fresh", "3")]);
    let d = snapshot::compare(&before, &after, &Tolerance::default());
    assert_eq!(d.len(), 4, "{d:?}");
    assert!(
        matches!(&d[0], Difference::Changed { id, relative: Some(r), .. } if id == "a" && (r - 0.005).abs() < 1e-12)
    );
    assert!(
        matches!(&d[1], Difference::Changed { id, relative: Some(r), .. } if id == "b" && (r - 0.01).abs() < 1e-12)
    );
    assert_eq!(d[0].to_string(), "changed  a: 2.0000 -> 2.0100 (+0.500 %)");
    assert!(matches!(&d[2], Difference::Added { id, .. } if id == "fresh"));
    assert!(matches!(&d[3], Difference::Removed { id, .. } if id == "gone"));
    let tol = Tolerance::new(0.02, 0.0).unwrap();
    assert_eq!(snapshot::compare(&before, &after, &tol).len(), 2, "only the new and the removed id");
    // Text around the numbers that changed is a change whatever the tolerance.
    let unit = numbers(&[("a", "2.0000 N")]);
    assert_eq!(
        snapshot::compare(&numbers(&[("a", "2.0000 kg")]), &unit, &Tolerance::new(1.0, 1.0).unwrap()).len(),
        1
    );
}

#[test]
fn ids_name_the_study_the_row_and_the_column() {
    // A configuration at each value of a swept input: the text cell alone does not tell the
    // rows apart, so the swept value joins the row's name, with its column.
    let report = serde_json::json!({
        "name": "mine",
        "studies": [{
            "name": "damping-sweep",
            "tables": [{
                "id": "damping-sweep-summary",
                "header": ["Configuration", "Damping (N s/m)", "RMS BA (m/s²)", "Note"],
                "column_ids": ["configuration", "vehicle.suspension_damping", "body_acceleration.rms", "note"],
                "numeric": [false, true, true, false],
                "rows": [
                    ["Passive 6 kg", "1000", "1.9876", "soft"],
                    ["Passive 6 kg", "1500", "1.9642", "-"],
                    ["Without inerter", "1500", "2.0044", "-"],
                ],
            }],
        }],
        "provenance": { "specs": { "id": "specs", "header": ["File", "blake3"], "rows": [["a.yaml", "00ff"]] } },
    });
    let ids = snapshot::numbers(&report);
    assert_eq!(
        ids.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>(),
        [
            "damping-sweep/summary/Passive 6 kg/vehicle.suspension_damping=1000/body_acceleration.rms = 1.9876",
            "damping-sweep/summary/Passive 6 kg/vehicle.suspension_damping=1500/body_acceleration.rms = 1.9642",
            "damping-sweep/summary/Without inerter/vehicle.suspension_damping=1500/body_acceleration.rms = 2.0044",
        ]
    );
}
