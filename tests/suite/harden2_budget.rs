//! Memory and time bombs the validator accepts are refused before anything is computed, with
//! the budget named and the way to change it; `plan` shows the estimate.

use crate::support;

use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(60);

/// `record(3000)`: six lines the validator accepts that peaked at 5.6 GB, 3e7 samples.
/// Streamed now (its estimate is a chunk's, tests/harden3_stream.rs), so a budget below that
/// refuses it.
#[test]
fn a_run_over_the_memory_budget_is_refused_before_computing() {
    let p = Project::with(&[("record.yaml", &support::record(3000))]);
    let (code, out, err) = p.cli_within(&["run", "--memory", "16M"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["error: record / Passive", "30000001 rows", "budget of 16.0 MiB", "--memory"] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(!p.path("reports").exists());
    let (code, _, err) = p.cli_within(&["run", "--memory", "lots"], LIMIT);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--memory"), "{err}");
}

#[test]
fn one_shot_commands_refuse_outputs_over_the_memory_budget() {
    let p = Project::with(&[]);
    let args = ["simulate", "--duration", "10000", "--sample-rate", "10000", "--memory", "1G"];
    let (code, out, err) = p.oneshot_within(&args, LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("over the memory budget of 1.0 GiB"), "{err}");
    let args = ["inertance", "--flywheel", "table2", "--omega", "0:1e6:0.1", "--memory", "1G"];
    let (code, out, err) = p.oneshot_within(&args, LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("over the memory budget"), "{err}");
}

/// As `max_step: 5.1e-7` with 100 000 densities (about 31 h), in fewer tasks so the test
/// stays quick: 10 000 densities, 1e11 solver steps (each run under the solver's 1e7 cap,
/// which a smaller `max_step` would pass and be refused as a spec error).
const SLOW: &str = "name: slow
study: suspension-study
flywheel: table4
solver: { max_step: 5.1e-7 }
parameters:
  density: { from: 1000, to: 10999, step: 1 }
";

#[test]
fn a_run_over_the_time_limit_needs_yes_and_plan_shows_the_estimate() {
    let p = Project::with(&[("slow.yaml", SLOW)]);
    let (code, out, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 0, "{err}");
    let estimate = out.lines().find(|l| l.starts_with("estimate: ")).unwrap_or_else(|| panic!("{out}"));
    assert!(estimate.contains(" h on "), "{estimate}");
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["error: slow / ", "over 60 min, the run's limit", "--yes", "10000 tasks"] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(!p.path("reports").exists());
}

/// A spec's `budget:` holds its study to its own limit instead of the run's: the 1e12-step
/// study passes with a budget above its estimate, and a small study fails with a budget below.
#[test]
fn a_spec_budget_replaces_the_run_limit_for_its_study() {
    use inerterlab::{budget, study};
    use std::collections::BTreeMap;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = inerterlab::spec::Presets::load(&root.join("experiments"), root).unwrap();
    let slow = study::parse_study("slow.yaml", &format!("{SLOW}budget: 1e9\n"), &presets).unwrap();
    assert_eq!(slow.budget, Some(1e9));
    let tasks = study::tasks(&slow);
    let missing: Vec<_> = tasks.iter().collect();
    let none = BTreeMap::new();
    let err = budget::check(&tasks, &missing, &none).unwrap_err().to_string();
    assert!(err.contains("over 60 min, the run's limit"), "{err}");
    let own = BTreeMap::from([("slow".to_string(), 1e9)]);
    let estimate = budget::check(&tasks, &missing, &own).unwrap();
    assert!(estimate.seconds > 3600.0, "{estimate:?}");
    let tight = BTreeMap::from([("slow".to_string(), 60.0)]);
    let err = budget::check(&tasks, &missing, &tight).unwrap_err().to_string();
    assert!(err.starts_with("slow / "), "{err}");
    // Held to its own budget, the advice is to raise that, not to add one.
    assert!(err.contains("over 60 s, its spec's `budget:` (seconds); raise that"), "{err}");
    assert!(!err.contains("give the study a `budget:`"), "{err}");

    let spec = "name: x\nstudy: quarter-car\nbudget: -1\nconfigurations:\n  A: { inerter: none }\n";
    let e = study::parse_study("x.yaml", spec, &presets).unwrap_err();
    assert_eq!((e.path.as_str(), e.location.map(|l| l.0)), ("budget", Some(3)), "{e}");
    assert!(e.message.contains("positive number of seconds"), "{e}");
}
