//! Memory and time bombs the validator accepts are refused before anything is computed, with
//! the budget named and the way to change it; `plan` shows the estimate.

mod support;

use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(60);

/// Six lines the validator accepts that peaked at 5.6 GB: 3e7 samples.
const LONG_RECORD: &str = "name: record
study: quarter-car
duration: 3000
sample_rate: 10000
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
";

#[test]
fn a_run_over_the_memory_budget_is_refused_before_computing() {
    let p = Project::with(&[("record.yaml", LONG_RECORD)]);
    let (code, out, err) = p.cli_within(&["run", "--memory", "1G"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["error: record / Passive", "30000001 rows", "budget of 1.0 GiB", "--memory"] {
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
/// stays quick: 2 000 densities at `max_step: 1e-8`, 1e12 solver steps.
const SLOW: &str = "name: slow
study: suspension-study
flywheel: table4
solver: { max_step: 1.0e-8 }
parameters:
  density: { from: 1000, to: 2999, step: 1 }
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
    for part in ["error: slow / ", "over the limit of 60 min", "--yes", "2000 tasks"] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(!p.path("reports").exists());
}
