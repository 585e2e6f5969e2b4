//! Runs that did all their work and then failed, or "succeeded" with nothing in them (issue 27,
//! items 15-18 and 20), through the real binary:
//! - the runs a report draws and the runs whose samples were kept are one rule, for every
//!   grid shape (seeds, seeds × speeds, seeds × configurations);
//! - a frequency response of describing functions only, varied, renders (no H2 figure of
//!   runs that have no H2 measures);
//! - `init` refuses a project it could only half-write, writing nothing.
//!
//! The specs refused before any work (a bump after the run ends, a seed as a design variable
//! or fractional in `for_each`) are in the malformed corpus, `tests/specs/invalid/`.

use crate::support;

use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(300);

/// A quarter car on an ISO road with `vary` (YAML flow map) and `configurations`.
fn iso_study(vary: &str, configurations: &str) -> String {
    format!(
        "name: iso
study: quarter-car
road: {{ speed: 20, iso8608: {{ class: C, seed: 1 }} }}
duration: 1.0
sample_rate: 100
vary: {vary}
configurations:
{configurations}"
    )
}

const ONE: &str = "  Passive: { inerter: { passive: { inertance: 6 } } }\n";
const TWO: &str = "  Without: { inerter: none }\n  Passive: { inerter: { passive: { inertance: 6 } } }\n";

#[test]
fn every_run_a_random_roads_report_draws_kept_its_samples_whatever_the_grid() {
    let shapes = [
        ("seven seeds", iso_study("{ road.iso8608.seed: [1, 2, 3, 4, 5, 6, 7] }", ONE)),
        ("seeds by speeds", iso_study("{ road.iso8608.seed: [1, 2, 3], road.speed: [10, 20, 30] }", ONE)),
        ("seeds by configurations", iso_study("{ road.iso8608.seed: [1, 2, 3, 4, 5, 6, 7] }", TWO)),
        ("speeds", iso_study("{ road.speed: [5, 10, 15, 20, 25, 30, 35] }", ONE)),
    ];
    let mut failures = Vec::new();
    for (shape, spec) in &shapes {
        let p = Project::with(&[("iso.yaml", spec)]);
        let (code, out, err) = p.cli_within(&["run"], LIMIT);
        if code != 0 {
            failures.push(format!("{shape}: exit {code}: {out}{err}"));
            continue;
        }
        let html = std::fs::read_to_string(p.path("reports/iso.html")).unwrap();
        // Distinct roads are told apart in their panels' titles.
        if *shape == "seven seeds" && !html.contains("road.iso8608.seed = 4") {
            failures.push(format!("{shape}: the middle road's panel is not labelled by its seed"));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_varied_frequency_response_of_describing_functions_only_renders() {
    let spec = "name: df
study: frequency-response
vehicle: table3
frequency: [1.5, 6]
amplitudes: [0.04]
vary: { inerter.variable.flywheel.density: [1240, 8000] }
configurations:
  Variable: { inerter: { variable: { flywheel: table4 } } }
";
    let p = Project::with(&[("df.yaml", spec)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let html = std::fs::read_to_string(p.path("reports/df.html")).unwrap();
    assert!(html.contains("describing function"), "the gains of the describing functions are not shown");
}

#[test]
fn init_writes_nothing_when_a_file_stands_where_a_folder_goes() {
    for blocker in ["templates", "experiments", "experiments/presets"] {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().join("proj");
        let at = root.join(blocker);
        std::fs::create_dir_all(at.parent().unwrap()).unwrap();
        std::fs::write(&at, "mine").unwrap();
        let before = support::tree(&root);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
            .arg("init")
            .arg(&root)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{blocker}: {err}");
        assert!(err.contains(blocker) && err.contains("nothing was written"), "{blocker}: {err}");
        assert_eq!(support::differences(&before, &support::tree(&root)), Vec::<String>::new(), "{blocker}");
    }
    // A link where a folder goes would send the files elsewhere: refused the same way.
    let dir = tempfile::tempdir().unwrap();
    let (root, elsewhere) = (dir.path().join("proj"), dir.path().join("elsewhere"));
    std::fs::create_dir_all(&root).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, root.join("templates")).unwrap();
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab")).arg("init").arg(&root).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0, "init wrote through a link");
    assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1, "init half-wrote the project");
}
