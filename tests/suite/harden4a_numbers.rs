//! Wrong numbers under right labels (issue 27, third hostile pass), through the real binary:
//! an elasticity whose one-sided differences part is flagged, never printed as one; and
//! `check` counts a non-finite snapshot value as a difference under any tolerance.
//! (Inputs reached by two paths, derived constraints at every grid point and sensitivity steps
//! below the solver's resolution are in the malformed-spec corpus, `tests/specs/invalid/`.)

use crate::support;

use inerterlab::snapshot::{self, Tolerance};
use serde_json::Value;
use std::fs;
use support::Project;

/// An input whose outputs are exactly linear (the step height: the linear car's responses are
/// proportional to it) beside one whose outputs curve strongly over x (1 ± 0.5) (the sprung
/// mass): at a step that large the one-sided differences of the second part.
const WIDE_STEP: &str = "name: wide
study: sensitivity
duration: 1.0
sample_rate: 200
step: 0.5
configurations:
  Without inerter: { inerter: none }
inputs: [road.step.height, vehicle.sprung_mass]
outputs: [body_acceleration.rms]
";

#[test]
fn one_sided_differences_that_disagree_are_flagged_not_printed_as_an_elasticity() {
    let p = Project::with(&[("wide.yaml", WIDE_STEP)]);
    p.run_ok();
    let (code, json, err) = p.cli(&["results", "wide", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Map<String, Value>> = serde_json::from_str(&json).unwrap();
    let row = |input: &str| rows.iter().find(|r| r["input"] == input).unwrap_or_else(|| panic!("{json}"));
    let (e, below, above) = (
        "body_acceleration.rms.elasticity",
        "body_acceleration.rms.elasticity_below",
        "body_acceleration.rms.elasticity_above",
    );

    // Linear: both one-sided elasticities are 1, and so is the central one.
    let height = row("road.step.height");
    for column in [e, below, above] {
        let v = height[column].as_f64().unwrap_or_else(|| panic!("{column}: {height:?}"));
        assert!((v - 1.0).abs() < 1e-6, "{column} = {v}");
    }

    // Curved: the one-sided values are given and part by far more than 10 % (+ 0.01); no
    // elasticity.
    let mass = row("vehicle.sprung_mass");
    let (lo, hi) = (mass[below].as_f64().unwrap(), mass[above].as_f64().unwrap());
    assert!((hi - lo).abs() > 0.1 * hi.abs().max(lo.abs()) + 0.01, "below {lo}, above {hi}");
    assert!(mass[e].is_null(), "an elasticity printed where the one-sided ones disagree: {mass:?}");

    // The report says so in the cell, with both values, and explains it.
    let md = fs::read_to_string(p.path("reports/wide.md")).unwrap();
    assert!(md.contains("disagree: "), "{md}");
    assert!(md.contains("\"disagree\": the one-sided elasticities"), "{md}");
}

/// A fresh project made by `init`, with its snapshot taken.
fn snapshotted() -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let run = |dir: &std::path::Path, args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
            .args(args)
            .current_dir(dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    };
    run(tmp.path(), &["init", "study"]);
    let dir = tmp.path().join("study");
    run(&dir, &["snapshot"]);
    (tmp, dir)
}

#[test]
fn a_snapshot_value_edited_to_overflow_fails_check_under_any_tolerance() {
    let (_tmp, dir) = snapshotted();
    let file = dir.join("reports/my-study.numbers.json");
    let numbers = snapshot::read(&file).unwrap();
    let (id, _) = numbers.iter().find(|(_, v)| v.parse::<f64>().is_ok()).expect("a plain number");
    for edited in ["1e999", "-1e999", "NaN", "inf"] {
        let mut bad = numbers.clone();
        bad.insert(id.clone(), edited.to_string());
        snapshot::write(&file, &bad).unwrap();
        for rtol in ["0", "0.5", "1e300"] {
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
                .args(["check", "--rtol", rtol])
                .current_dir(&dir)
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert_eq!(out.status.code(), Some(1), "{edited} at rtol {rtol} passed:\n{stdout}");
            assert!(stdout.contains(&format!("changed  {id}: {edited} -> ")), "{stdout}");
        }
    }
}

#[test]
fn non_finite_numbers_are_never_close_to_anything() {
    let one = |before: &str, after: &str| {
        let b = snapshot::Numbers::from([("a".to_string(), before.to_string())]);
        let a = snapshot::Numbers::from([("a".to_string(), after.to_string())]);
        snapshot::compare(&b, &a, &Tolerance::new(1e300, 1e300).unwrap()).len()
    };
    for (before, after) in [
        ("1e999", "1.25"),
        ("1.25", "1e999"),
        ("1e999 kg", "1.25 kg"),
        ("1e999", "1e999"),
        ("NaN", "NaN"),
        ("inf", "1.25"),
        ("-inf", "-inf"),
    ] {
        assert_eq!(one(before, after), 1, "{before} -> {after}");
    }
    // A word that merely starts like one is text, and equal text is equal.
    assert_eq!(one("infeasible, 1.25", "infeasible, 1.25"), 0);
    assert_eq!(one("1.25", "1.3"), 0, "a huge tolerance still passes finite numbers");
}
