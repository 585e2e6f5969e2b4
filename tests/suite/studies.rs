//! Studies beyond the paper, from YAML alone: a quarter-car study varies any input (`vary:`,
//! full grid or `zip`), and `inerterlab results` gives its tidy table, whose numbers equal a
//! `simulate` of the same inputs.

use crate::support;

use inerterlab::spec::{self, Presets};
use inerterlab::study::{self, QuarterCarStudy};
use serde_json::Value;
use std::path::Path;
use support::Project;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn presets() -> Presets {
    Presets::load(&repo().join("experiments"), repo()).unwrap()
}

fn parse(text: &str) -> Result<study::Study, spec::SpecError> {
    study::parse_study("x.yaml", text, &presets())
}

#[test]
fn the_example_sweeps_plan_45_and_33_simulations() {
    for (file, runs) in [("damping_sweep.yaml", 45), ("passive_inertance_sweep.yaml", 33)] {
        let text = std::fs::read_to_string(repo().join("experiments").join(file)).unwrap();
        let study = parse(&text).unwrap();
        assert_eq!(study::tasks(&study).len(), runs, "{file}");
    }
}

const BASE: &str = "name: s
study: quarter-car
configurations:
  Without inerter: { inerter: none }
  Passive: { inerter: { passive: { inertance: 6 } } }
";

fn runs(vary: &str) -> Vec<(String, Vec<(String, f64)>)> {
    let study = parse(&format!("{BASE}{vary}")).unwrap();
    let q = study.kind_as::<QuarterCarStudy>().expect("a quarter car");
    q.runs
        .iter()
        .map(|r| (r.label.clone(), r.inputs.iter().map(|(p, v)| (p.clone(), *v)).collect()))
        .collect()
}

#[test]
fn a_path_applies_only_to_configurations_that_have_it() {
    let r = runs("vary:\n  inerter.passive.inertance: [2, 4]\n  vehicle.sprung_mass: [300, 350]\n");
    let labels: Vec<&str> = r.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(
        labels,
        [
            "Without inerter, vehicle.sprung_mass = 300",
            "Without inerter, vehicle.sprung_mass = 350",
            "Passive, inerter.passive.inertance = 2, vehicle.sprung_mass = 300",
            "Passive, inerter.passive.inertance = 2, vehicle.sprung_mass = 350",
            "Passive, inerter.passive.inertance = 4, vehicle.sprung_mass = 300",
            "Passive, inerter.passive.inertance = 4, vehicle.sprung_mass = 350",
        ]
    );
    assert_eq!(r[0].1, [("vehicle.sprung_mass".to_string(), 300.0)]);
}

#[test]
fn zip_pairs_values_and_labelled_maps_name_them() {
    let r = runs("zip: true\nvary:\n  vehicle.sprung_mass: { light: 300, heavy: 400 }\n  vehicle.suspension_damping: [1000, 2000]\n");
    let labels: Vec<&str> = r.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(
        labels,
        [
            "Without inerter, light, vehicle.suspension_damping = 1000",
            "Without inerter, heavy, vehicle.suspension_damping = 2000",
            "Passive, light, vehicle.suspension_damping = 1000",
            "Passive, heavy, vehicle.suspension_damping = 2000",
        ]
    );
}

#[test]
fn varied_values_reach_the_simulation_and_its_key() {
    let study = parse(&format!("{BASE}vary:\n  inerter.passive.inertance: [0, 20]\n")).unwrap();
    let q = study.kind_as::<QuarterCarStudy>().expect("a quarter car");
    let passive: Vec<_> = q.runs.iter().filter(|r| r.configuration == 1).collect();
    assert_eq!(inerterlab::inputs::get(&passive[1].simulation, "inerter.passive.inertance"), Some(20.0));
    let tasks = study::tasks(&study);
    assert_eq!(tasks.len(), 3);
    assert_ne!(tasks[1].key, tasks[2].key);
}

/// (message fragment, line, column) of each refusal.
#[test]
fn vary_errors_are_located_and_suggest() {
    let cases = [
        ("vary:\n  vehicle.suspension_dampng: [1000]\n", "did you mean `vehicle.suspension_damping`?", 7, 3),
        ("vary:\n  inerter.variable.flywheel.pitch: [0.04]\n", "applies to no configuration", 7, 3),
        (
            "zip: true\nvary:\n  vehicle.sprung_mass: [300, 350]\n  vehicle.suspension_damping: [1, 2, 3]\n",
            "`vehicle.sprung_mass` has 2 values and `vehicle.suspension_damping` has 3",
            9,
            3,
        ),
        ("vary:\n  vehicle.sprung_mass: [300, -1]\n", "must be > 0 kg", 7, 30),
        ("zip: true\n", "`vary`, which is missing", 6, 1),
        ("vary:\n  duration: [1, 20000]\n", "must be at most 10000 s", 7, 17),
        (
            "vary:\n  vehicle.sprung_mass: [300]\nfigures:\n  - { x: vehicle.sprung_mas }\n",
            "did you mean `vehicle.sprung_mass`?",
            9,
            10,
        ),
    ];
    for (vary, message, line, column) in cases {
        let e = parse(&format!("{BASE}{vary}")).expect_err(vary);
        assert!(e.message.contains(message), "{vary}: {e}");
        assert_eq!(e.location, Some((line, column)), "{vary}: {e}");
    }
}

const SWEEP: &str = "name: damping
study: quarter-car
duration: 0.5
sample_rate: 200
vary:
  vehicle.suspension_damping: [1000, 2000]
configurations:
  Without inerter: { inerter: none }
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
";

#[test]
fn results_are_tidy_rows_equal_to_simulate() {
    let p = Project::with(&[("damping.yaml", SWEEP)]);
    let (code, _, err) = p.cli(&["results", "damping"]);
    assert_eq!(code, 1, "not yet run: {err}");
    assert!(err.contains("4 of the 4 tasks of `damping` are not cached"), "{err}");
    p.run_ok();
    let (code, json, err) = p.cli(&["results", "damping", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Map<String, Value>> = serde_json::from_str(&json).unwrap();
    assert_eq!(rows.len(), 4);
    let mut names: Vec<String> =
        vec!["study", "configuration", "vehicle.suspension_damping"].into_iter().map(String::from).collect();
    names.extend(inerterlab::quantity::metric_names());
    assert_eq!(
        rows[0].keys().cloned().collect::<std::collections::BTreeSet<_>>(),
        names.iter().cloned().collect()
    );
    assert_eq!(rows[3]["configuration"], "Passive 6 kg");
    assert_eq!(rows[3]["vehicle.suspension_damping"], 2000.0);

    // The same inputs through `simulate`: equal to the bit.
    std::fs::write(
        p.path("car.yaml"),
        "sprung_mass: 317.5\nunsprung_mass: 45.4\nsuspension_stiffness: 22000\nsuspension_damping: 2000\ntire_stiffness: 192000\n",
    )
    .unwrap();
    let car = p.path("car.yaml");
    let sim = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args([
            "simulate",
            "--inerter",
            "passive:6",
            "--duration",
            "0.5",
            "--sample-rate",
            "200",
            "--vehicle",
        ])
        .arg(&car)
        .output()
        .unwrap();
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let sim: Value = serde_json::from_slice(&sim.stdout).unwrap();
    for signal in ["body_acceleration", "dynamic_tire_load", "suspension_travel"] {
        for metric in ["rms", "peak", "rise_time", "settling_time", "overshoot"] {
            let ours = rows[3][&format!("{signal}.{metric}")].as_f64().unwrap();
            assert_eq!(ours, sim["metrics"][signal][metric].as_f64().unwrap(), "{signal}.{metric}");
        }
    }
    for name in inerterlab::quantity::RIDE_METRICS {
        let (signal, metric) = name.split_once('.').unwrap();
        assert_eq!(
            rows[3][name].as_f64().unwrap(),
            sim["metrics"][signal][metric].as_f64().unwrap(),
            "{name}"
        );
    }

    let (code, csv, _) = p.cli(&["results", "damping"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[0].starts_with("study,configuration,vehicle.suspension_damping,body_acceleration.rms,"));
    assert!(lines[1].starts_with("damping,Without inerter,1000,"), "{}", lines[1]);

    let file = p.path("damping.parquet");
    let (code, out, err) =
        p.cli(&["results", "damping", "--format", "parquet", "--output", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("4 rows"));
    use polars::prelude::SerReader as _;
    let back = polars::prelude::ParquetReader::new(std::fs::File::open(&file).unwrap()).finish().unwrap();
    assert_eq!(back.height(), 4);
    assert_eq!(back.width(), 3 + inerterlab::quantity::metric_names().len());

    let (code, series, err) =
        p.cli(&["results", "damping", "--series", "Passive 6 kg, vehicle.suspension_damping = 2000"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(series.lines().count(), 1 + 101);
    assert!(series.starts_with(
        "time,body_acceleration,dynamic_tire_load,suspension_travel,inertance,flywheel_speed\n"
    ));

    let (code, _, err) = p.cli(&["results", "dampin"]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `damping`?"), "{err}");
}

#[test]
fn a_varied_study_gets_metric_figures_and_a_summary_table() {
    let p = Project::with(&[("damping.yaml", SWEEP)]);
    p.run_ok();
    let md = std::fs::read_to_string(p.path("reports/damping.md")).unwrap();
    assert!(
        md.contains("RMS body acceleration and RMS dynamic tire load against suspension damping c (N s/m)"),
        "{md}"
    );
    assert!(md.contains("Every simulation (4 in all)"));
    // A warning every run of a configuration shares is said once for the configuration.
    assert!(!md.contains("Geometry warnings"), "no variable inerter here");
    let svg = p.path(
        "reports/damping/damping-body-acceleration-rms-dynamic-tire-load-rms-vehicle-suspension-damping.svg",
    );
    assert!(svg.is_file(), "{}", svg.display());
}

#[test]
fn the_init_example_sweeps_once_its_vary_lines_are_uncommented() {
    let text = std::fs::read_to_string(repo().join("src/project/example.yaml")).unwrap();
    let uncommented: String = text
        .lines()
        .map(|l| match l.strip_prefix("# ") {
            Some(rest)
                if rest.starts_with("vary:") || rest.starts_with("figures:") || rest.starts_with("  ") =>
            {
                rest
            }
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let study = parse(&uncommented).unwrap();
    let q = study.kind_as::<QuarterCarStudy>().expect("a quarter car");
    assert_eq!((q.runs.len(), q.figures.len()), (2 * 8, 1));
}

/// Runs the example specs `specs` in a project of their own, puts the committed snapshot of
/// each report of `expected` (name, count) beside them and asserts that `check` finds every
/// number as committed.
fn numbers_match_committed_snapshots(specs: &[&str], expected: &[(&str, usize)]) {
    let texts: Vec<(String, String)> = specs
        .iter()
        .map(|f| (f.to_string(), std::fs::read_to_string(repo().join("experiments").join(f)).unwrap()))
        .collect();
    let refs: Vec<(&str, &str)> = texts.iter().map(|(f, t)| (f.as_str(), t.as_str())).collect();
    let p = Project::with(&refs);
    p.run_ok();
    for (name, _) in expected {
        let file = format!("reports/{name}.numbers.json");
        std::fs::copy(repo().join(&file), p.path(&file)).unwrap();
    }
    let (code, out, err) = p.cli(&["check"]);
    assert_eq!(code, 0, "{out}{err}");
    for (name, count) in expected {
        assert!(out.contains(&format!("{name}: {count} numbers match")), "{out}");
    }
}

/// The example sweeps' reported numbers are pinned like the paper's: the committed
/// `reports/<name>.numbers.json` (written by `inerterlab snapshot`) pass `check` against what
/// the real pipeline prints now.
#[test]
fn the_example_sweeps_numbers_pass_check_against_their_committed_snapshots() {
    numbers_match_committed_snapshots(
        &["damping_sweep.yaml", "passive_inertance_sweep.yaml"],
        &[("damping-sweep", 288), ("passive-inertance-sweep", 216)],
    );
}

/// The roads report (ISO roads, bump, sweep) as committed by `inerterlab snapshot roads`.
#[test]
fn the_roads_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(
        &["roads_iso.yaml", "roads_bump.yaml", "roads_sweep.yaml"],
        &[("roads", 686)],
    );
}

/// The optimisation report (four NSGA-II fronts, the per-stiffness optima).
#[test]
fn the_optimisation_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(
        &[
            "optimisation_damping.yaml",
            "optimisation_passive.yaml",
            "optimisation_series.yaml",
            "optimisation_variable.yaml",
            "optimisation_stiffness.yaml",
        ],
        &[("optimisation", 650)],
    );
}

/// The road fronts: on the linear model's predictions (no time simulation per candidate), and
/// simulated in time with the variable inerter beside the passive designs.
#[test]
fn the_road_optimisation_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(
        &[
            "optimisation_road_damping.yaml",
            "optimisation_road_passive.yaml",
            "optimisation_road_series.yaml",
            "optimisation_road_time_damping.yaml",
            "optimisation_road_time_passive.yaml",
            "optimisation_road_time_variable.yaml",
        ],
        &[("optimisation-road", 1071)],
    );
}

/// Smith & Wang's optimal J1, J3, J5 against static stiffness, four layouts each, from one
/// spec (`configurations:`, three objectives, `compare_to:`).
#[test]
fn the_optimal_h2_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(&["optimal_h2.yaml"], &[("optimal-h2", 524)]);
}

/// The three models of the variable inerter on the step and on a class C road.
#[test]
fn the_inerter_models_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(
        &["inerter_models_step.yaml", "inerter_models_road.yaml"],
        &[("inerter-models", 109)],
    );
}

/// The variable inerter's describing functions beside the passive inerters that bracket it.
#[test]
fn the_variable_inerter_response_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(
        &["variable_inerter_response.yaml"],
        &[("variable-inerter-response", 90)],
    );
}

/// The networks report (H2 and modes tables of four struts over a sweep of inertance).
#[test]
fn the_networks_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(&["networks.yaml"], &[("networks", 395)]);
}

/// The half car's report (gains, H2 and modes of three struts front and rear over speed).
#[test]
fn the_half_car_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(&["half_car.yaml"], &[("half-car", 334)]);
}

/// The sensitivity study (`study: sensitivity`), as committed by `inerterlab snapshot sensitivity`.
#[test]
fn the_sensitivity_numbers_pass_check_against_their_committed_snapshot() {
    numbers_match_committed_snapshots(&["sensitivity.yaml"], &[("sensitivity", 85)]);
}

/// A sweep of more than six runs keeps the time series of the runs its report draws (each
/// configuration's first and last) and only the metrics of the others, the same numbers to
/// the bit as from the whole series (`time_series: all`).
#[test]
fn a_large_sweep_keeps_the_drawn_series_and_the_same_metrics() {
    let spec = |extra: &str| {
        format!(
            "name: big\nstudy: quarter-car\nduration: 0.5\nsample_rate: 200\nvary:\n  vehicle.suspension_damping: {{ from: 1000, to: 8000, step: 1000 }}\nconfigurations:\n  Passive 6 kg: {{ inerter: {{ passive: {{ inertance: 6 }} }} }}\n{extra}"
        )
    };
    let drawn = Project::with(&[("big.yaml", &spec(""))]);
    drawn.run_ok();
    let all = Project::with(&[("big.yaml", &spec("time_series: all\n"))]);
    all.run_ok();
    let (_, kept, _) = all.cli(&["results", "big", "--format", "json"]);
    let (_, summarised, _) = drawn.cli(&["results", "big", "--format", "json"]);
    assert_eq!(kept, summarised);
    assert_eq!(serde_json::from_str::<Vec<Value>>(&kept).unwrap().len(), 8);

    let (code, series, err) =
        drawn.cli(&["results", "big", "--series", "Passive 6 kg, vehicle.suspension_damping = 8000"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(series.lines().count(), 1 + 101);
    let (code, _, err) =
        drawn.cli(&["results", "big", "--series", "Passive 6 kg, vehicle.suspension_damping = 4000"]);
    assert_eq!(code, 2);
    assert!(err.contains("is not stored") && err.contains("time_series: all"), "{err}");
    let (code, _, err) =
        all.cli(&["results", "big", "--series", "Passive 6 kg, vehicle.suspension_damping = 4000"]);
    assert_eq!(code, 0, "{err}");

    // The reports are the same: they draw the kept runs only.
    let report = |p: &Project| std::fs::read_to_string(p.path("reports/big.md")).unwrap();
    let strip = |s: String| {
        s.lines().filter(|l| !l.contains("blake3") && !l.contains(".yaml")).collect::<Vec<_>>().join("\n")
    };
    assert_eq!(strip(report(&drawn)), strip(report(&all)));
    let bad = Project::with(&[("big.yaml", &spec("time_series: some\n"))]);
    let (code, _, err) = bad.cli(&["run"]);
    assert_eq!(code, 2);
    assert!(err.contains("big.yaml:9:14: time_series: expected `drawn` or `all`"), "{err}");
}

/// Which runs a report draws, and so which keep their samples: each configuration's first and
/// last run in the order configurations are first seen, in one pass over a large grid; on a
/// random road also every run on the first, middle and last distinct road.
#[test]
fn the_drawn_runs_are_each_configurations_extremes_and_the_road_panels() {
    use inerterlab::results::{drawn_runs, time_plot_runs};
    assert_eq!(time_plot_runs(&["a", "b", "a", "b", "a", "c", "c"]), vec![0, 4, 1, 3, 5, 6]);
    assert_eq!(time_plot_runs(&["a"; 5]), vec![0, 1, 2, 3, 4]);
    let big: Vec<usize> = (0..100_000).map(|i| i % 3).collect();
    assert_eq!(time_plot_runs(&big), vec![0, 99_999, 1, 99_997, 2, 99_998]);
    // Configuration 0 on seven roads, configuration 1 on the first of them.
    let runs: Vec<(usize, char)> = "abcdefg".chars().map(|r| (0, r)).chain([(1, 'a')]).collect();
    let drawn = |random| -> Vec<usize> { (0..8).filter(|&i| drawn_runs(&runs, random)[i]).collect() };
    assert_eq!(drawn(false), vec![0, 6, 7]);
    assert_eq!(drawn(true), vec![0, 3, 6, 7]);
}
