//! Sentences a report prints must be true (issue 27, the fourth hostile pass, B13-B17), through
//! the real binary:
//! - every view of a per-value search labels a value with no feasible design as infeasible:
//!   the figure draws it apart under its own legend, the caption and the table's heading say
//!   so (B13);
//! - a candidate whose car has a mode that never decays is counted as unstable, and a value
//!   none of whose candidates gave a result shows no design, not a "least violating" one (B14);
//! - `check` names a report the run makes without a snapshot, and refuses a snapshot with an
//!   id written twice (B17).

use crate::support;

use std::fs;
use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(300);

/// A per-value global search whose constraint no design meets (suspension travel under 1 mm
/// on a 0.1 m step).
const INFEASIBLE: &str = "name: inf
study: optimisation
duration: 1
sample_rate: 100
configuration: { inerter: { passive: { inertance: 5 } } }
variables:
  inerter.passive.inertance: [0, 20]
for_each:
  vehicle.suspension_damping: [1000, 2000]
objectives: [ minimise body_acceleration.rms ]
constraints: [ suspension_travel.peak <= 0.001 ]
algorithm: { global_search: { population: 5, max_generations: 3, starts: 2 } }
";

#[test]
fn a_value_without_a_feasible_design_is_called_infeasible_in_every_view() {
    let p = Project::with(&[("inf.yaml", INFEASIBLE)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let md = fs::read_to_string(p.path("reports/inf.md")).unwrap();
    let svg = fs::read_to_string(p.path("reports/inf/inf-optima-figure.svg")).unwrap();
    // Neither the caption nor the table's heading calls a least violating design an optimum.
    let caption = md.lines().find(|l| l.starts_with("![")).expect("a figure");
    assert!(caption.contains("Infeasible") && caption.contains("least violating"), "{caption}");
    assert!(!caption.contains("Optimum of"), "{caption}");
    assert!(!md.contains("The optimum at each value"), "{md}");
    assert!(md.contains("none meets the constraints (infeasible"), "{md}");
    // The figure: its axis does not say optimal, its legend says infeasible.
    assert!(!svg.contains("Optimal "), "the figure's axis calls an infeasible design optimal");
    assert!(svg.contains("infeasible: least violating design"), "no infeasible legend in the figure");
}

#[test]
fn some_values_infeasible_are_drawn_apart_from_the_optima() {
    // At a soft damping no design keeps the travel under 100 mm (160 mm at best); at a stiff
    // one some do (78 mm).
    let spec = INFEASIBLE
        .replace("suspension_travel.peak <= 0.001", "suspension_travel.peak <= 0.1")
        .replace("[1000, 2000]", "[100, 4000]");
    let p = Project::with(&[("inf.yaml", &spec)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let md = fs::read_to_string(p.path("reports/inf.md")).unwrap();
    let svg = fs::read_to_string(p.path("reports/inf/inf-optima-figure.svg")).unwrap();
    let rows: Vec<&str> =
        md.lines().filter(|l| l.starts_with("| 100 |") || l.starts_with("| 4000 |")).collect();
    assert_eq!(rows.len(), 2, "{md}");
    assert!(rows[0].contains("infeasible") && !rows[1].contains("infeasible"), "{rows:?}");
    let caption = md.lines().find(|l| l.starts_with("![")).expect("a figure");
    assert!(caption.contains("infeasible at Suspension damping c (N s/m) = 100"), "{caption}");
    assert!(md.contains("The optimum at each value (global search); infeasible at"), "{md}");
    assert!(svg.contains("optimum (meets the constraints)") && svg.contains("infeasible: least violating"));
}

/// k = 0 leaves the strut without a spring: every candidate's body drifts (a mode that never
/// decays, an infinite H2 norm). There are no constraints.
const UNSTABLE: &str = "name: uns
study: optimisation
configuration: { strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] } }
variables:
  strut.c: [0, 3000]
for_each:
  strut.k: [0, 10000]
objectives: [ minimise h2.J5 ]
algorithm: { global_search: { population: 5, max_generations: 5, starts: 2 } }
";

/// A `for_each` value at which no candidate can be simulated at any bound is refused before
/// anything runs, naming the value and why (it used to run, call every candidate "failed in the
/// solver" and print a "least violating design" with no constraints); unstable candidates
/// inside a usable box are counted as unstable (`optimisation_study::unstable_candidates_*`).
#[test]
fn unstable_candidates_are_counted_as_unstable_and_show_no_design() {
    let p = Project::with(&[("uns.yaml", UNSTABLE)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("experiments/uns.yaml:7:") && err.contains("for_each.strut.k.0:"), "{err}");
    assert!(err.contains("no candidate at this value can be simulated"), "{err}");
    assert!(!err.contains("failed in the solver") && !p.path("reports/uns.md").exists(), "{err}");
}

#[test]
fn check_names_a_report_without_its_snapshot() {
    let p = Project::new();
    let (code, out, err) = p.cli_within(&["snapshot"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let snapshots: Vec<_> = fs::read_dir(p.path("reports"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|f| f.to_string_lossy().ends_with(".numbers.json"))
        .collect();
    assert!(snapshots.len() >= 2, "{snapshots:?}");
    let gone = &snapshots[0];
    let report = gone.file_name().unwrap().to_string_lossy().trim_end_matches(".numbers.json").to_string();
    fs::remove_file(gone).unwrap();
    let (code, out, err) = p.cli_within(&["check"], LIMIT);
    assert_eq!(code, 1, "a report without its snapshot passed: {out}{err}");
    assert!(out.contains(&format!("{report}: no snapshot")) && out.contains("unchecked"), "{out}");
}

#[test]
fn check_refuses_a_snapshot_with_an_id_written_twice() {
    let p = Project::new();
    let (code, out, err) = p.cli_within(&["snapshot"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let file = p.path("reports/sweep.numbers.json");
    let text = fs::read_to_string(&file).unwrap();
    // The first entry again, ahead of itself, with another number: a plain map keeps the last.
    let first = text.lines().nth(1).unwrap().trim_end_matches(',').to_string();
    let (id, _) = first.split_once(": ").unwrap();
    let doubled = text.replacen('{', &format!("{{\n  {id}: \"9\","), 1);
    fs::write(&file, doubled).unwrap();
    let (code, out, err) = p.cli_within(&["check"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    let id: String = serde_json::from_str(id).unwrap();
    assert!(err.contains(&format!("the id `{id}` appears more than once")), "{err}");
}

#[test]
fn an_unconverged_front_says_why_its_gain_was_not_measured() {
    // Every candidate is feasible (no constraints); 4 generations never fill the stop's
    // window of 10, so the warning must not blame a missing feasible front.
    let spec = "name: c2
study: optimisation
duration: 1
sample_rate: 100
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  inerter.variable.flywheel.density: [1000, 8000]
  vehicle.suspension_damping: [500, 4000]
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
algorithm: { nsga2: { population: 12, generations: 4, seed: 3 } }
";
    let p = Project::with(&[("c2.yaml", spec)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let md = fs::read_to_string(p.path("reports/c2.md")).unwrap();
    let warning = md.lines().find(|l| l.contains("Not converged")).expect("a not-converged warning");
    assert!(!warning.contains("no feasible"), "{warning}");
    assert!(warning.contains("came before a full window of 10 generations could be measured"), "{warning}");
    assert!(!warning.contains("still rose"), "a gain never measured is said to rise: {warning}");
}

#[test]
fn noise_and_a_lone_defined_elasticity_are_not_called_the_strongest_response() {
    // The solver's tolerances move no output beyond rounding.
    let tolerances = "name: tol
study: sensitivity
duration: 1
sample_rate: 200
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
inputs: [solver.rtol, solver.atol]
";
    // A half step: most one-sided differences disagree; what is left is tiny.
    let coarse = "name: coarse
study: sensitivity
duration: 1
sample_rate: 200
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
inputs: [inerter.variable.flywheel.pitch, vehicle.sprung_mass]
step: 0.5
";
    let p = Project::with(&[("tol.yaml", tolerances), ("coarse.yaml", coarse)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let tol = fs::read_to_string(p.path("reports/tol.md")).unwrap();
    assert!(!tol.contains("responds most"), "{tol}");
    assert!(tol.contains("no input moves") && tol.contains("under 0.01 in size"), "{tol}");
    let coarse = fs::read_to_string(p.path("reports/coarse.md")).unwrap();
    for line in coarse.lines().filter(|l| l.contains("responds most")) {
        // Each strongest response is at least the resolution, and says what was left out.
        assert!(!line.contains("(+0.00") && !line.contains("(-0.00"), "{line}");
    }
    if coarse.contains("disagree:") {
        assert!(coarse.contains("inputs left out: "), "{coarse}");
    }
}

#[test]
fn a_varied_road_value_the_spec_leaves_unset_is_named_as_such() {
    let spec = "name: a51
study: quarter-car
sample_rate: 100
duration: 2
road: { speed: 10, iso8608: { class: C, seed: 1 } }
configurations:
  A: { inerter: none }
vary:
  road.iso8608.length: [10, 20]
";
    let p = Project::with(&[("a51.yaml", spec)]);
    let (code, out, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(!err.contains("inerter") && !err.contains("strut"), "{err}");
    assert!(
        err.contains("is not set in this study") && err.contains("give `length` under `road.iso8608`"),
        "{err}"
    );
}

#[test]
fn a_spec_with_a_byte_order_mark_is_read() {
    let p = Project::with(&[("bom.yaml", &format!("\u{feff}{}", support::CAR))]);
    let (code, out, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert!(!err.contains("more than one document"), "{err}");
}

#[test]
fn a_template_that_does_not_parse_is_refused_before_anything_runs() {
    let p = Project::with(&[("car.yaml", support::CAR)]);
    fs::create_dir_all(p.path("templates")).unwrap();
    fs::write(p.path("templates/car.md.j2"), "{% if %}\n").unwrap();
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("car.md.j2") && err.contains("syntax error"), "{err}");
    assert!(!out.contains("computed"), "it computed before reading the templates: {out}");
    let cached = walk(&p.path("cache"));
    assert!(cached.is_empty(), "entries were cached: {cached:?}");
}

/// The files under `dir` (none when it does not exist).
fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let Ok(entries) = fs::read_dir(dir) else { return Vec::new() };
    entries
        .flatten()
        .flat_map(|e| if e.path().is_dir() { walk(&e.path()) } else { vec![e.path()] })
        .filter(|f| f.extension().is_some_and(|x| x == "parquet"))
        .collect()
}
