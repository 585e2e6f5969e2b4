//! `study: sensitivity`, checked against what the quarter car must obey whatever its numbers:
//! a scaling law (every mass, stiffness, damping and inertance times λ leaves accelerations and
//! travel as they are and multiplies the tyre load by λ, so by Euler's theorem on homogeneous
//! functions the elasticities over those inputs sum to 0, 0 and 1), linearity in the road (a
//! linear car's outputs are proportional to the step height: elasticity 1), and `simulate`.

use crate::support;

use inerterlab::spec::{self, Presets};
use inerterlab::study;
use serde_json::Value;
use std::path::Path;
use support::Project;

type Row = serde_json::Map<String, Value>;

fn results(p: &Project, name: &str) -> Vec<Row> {
    let (code, json, err) = p.cli(&["results", name, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&json).unwrap()
}

/// The sum over `rows` of configuration `config` of `<output>.elasticity`.
fn sum(rows: &[Row], config: &str, output: &str) -> f64 {
    let column = format!("{output}.elasticity");
    rows.iter().filter(|r| r["configuration"] == config).map(|r| r[&column].as_f64().unwrap()).sum()
}

const OUTPUTS: [&str; 3] = ["body_acceleration.rms", "dynamic_tire_load.rms", "suspension_travel.peak"];

#[test]
fn elasticities_over_every_mass_stiffness_and_damping_sum_as_the_scaling_law_says() {
    let spec = "name: scaling
study: sensitivity
step: 0.001
configurations:
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
  Variable (Table 4): { inerter: { variable: { flywheel: table4 } } }
inputs:
  - vehicle.sprung_mass
  - vehicle.unsprung_mass
  - vehicle.suspension_stiffness
  - vehicle.suspension_damping
  - vehicle.tire_stiffness
  - inerter.passive.inertance
  # The variable inerter's inertance is proportional to its density (flywheel and sliders),
  # and its sliders sit where their mass balances their spring: both scale together.
  - inerter.variable.flywheel.density
  - inerter.variable.flywheel.spring_constant
";
    let p = Project::with(&[("scaling.yaml", spec)]);
    p.run_ok();
    let rows = results(&p, "scaling");
    assert_eq!(rows.len(), 6 + 7);
    for config in ["Passive 6 kg", "Variable (Table 4)"] {
        for (output, expected) in OUTPUTS.iter().zip([0.0, 1.0, 0.0]) {
            // The variable car's peak travel comes from a response with mode switches (the
            // sliders at their stops): moved one input at a time it has kinks, and central
            // differences across a kink need not add up (0.0013 here). Along the scaling ray
            // itself it is invariant, which the next test shows.
            if config.starts_with("Variable") && *output == "suspension_travel.peak" {
                continue;
            }
            let s = sum(&rows, config, output);
            assert!((s - expected).abs() < 1e-4, "{config}: {output}: sum {s}, expected {expected}");
        }
        // Not a trivial sum: the terms are large and of both signs, so they cancel.
        for output in OUTPUTS {
            let terms: Vec<f64> = rows
                .iter()
                .filter(|r| r["configuration"] == config)
                .map(|r| r[&format!("{output}.elasticity")].as_f64().unwrap())
                .collect();
            let size: f64 = terms.iter().map(|e| e.abs()).sum();
            assert!(size > 0.5, "{config}: {output}: {terms:?}");
            assert!(
                terms.iter().any(|&e| e > 0.01) && terms.iter().any(|&e| e < -0.01),
                "{config}: {output}: {terms:?}"
            );
        }
    }
}

/// The law the previous test relies on, checked on the variable car directly: every mass,
/// stiffness and damping and the flywheel's density and spring times λ = 0.99, 1, 1.01.
#[test]
fn the_variable_car_is_homogeneous_along_the_scaling_ray() {
    let spec = "name: ray
study: quarter-car
zip: true
vary:
  vehicle.sprung_mass: [314.325, 317.5, 320.675]
  vehicle.unsprung_mass: [44.946, 45.4, 45.854]
  vehicle.suspension_stiffness: [21780, 22000, 22220]
  vehicle.suspension_damping: [1485, 1500, 1515]
  vehicle.tire_stiffness: [190080, 192000, 193920]
  inerter.variable.flywheel.density: [1227.6, 1240, 1252.4]
  inerter.variable.flywheel.spring_constant: [1019.7, 1030, 1040.3]
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
";
    let p = Project::with(&[("ray.yaml", spec)]);
    p.run_ok();
    let rows = results(&p, "ray");
    let at = |i: usize, m: &str| rows[i][m].as_f64().unwrap();
    for i in [0, 2] {
        let lambda = [0.99, 1.0, 1.01][i];
        for m in ["body_acceleration.rms", "suspension_travel.peak", "body_acceleration.peak"] {
            assert!((at(i, m) / at(1, m) - 1.0).abs() < 1e-12, "{m} at {lambda}");
        }
        let ratio = at(i, "dynamic_tire_load.rms") / at(1, "dynamic_tire_load.rms");
        assert!((ratio - lambda).abs() < 1e-12, "tyre load at {lambda}: {ratio}");
    }
}

#[test]
fn a_linear_cars_outputs_are_proportional_to_the_road_and_equal_simulate() {
    let spec = "name: linear
study: sensitivity
configurations:
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
inputs: [road.step.height]
outputs: [body_acceleration.rms, body_acceleration.peak, dynamic_tire_load.rms, suspension_travel.peak]
";
    let p = Project::with(&[("linear.yaml", spec)]);
    p.run_ok();
    let rows = results(&p, "linear");
    assert_eq!(rows.len(), 1);
    let row = &rows[0];
    assert_eq!(
        (row["input"].as_str(), row["value"].as_f64(), row["step"].as_f64()),
        (Some("road.step.height"), Some(0.1), Some(0.01))
    );
    for output in
        ["body_acceleration.rms", "body_acceleration.peak", "dynamic_tire_load.rms", "suspension_travel.peak"]
    {
        let e = row[&format!("{output}.elasticity")].as_f64().unwrap();
        assert!((e - 1.0).abs() < 1e-6, "{output}: {e}");
    }
    // The base run is the paper's passive car: its numbers are `simulate`'s, to the bit.
    let sim = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["simulate", "--inerter", "passive:6"])
        .output()
        .unwrap();
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let sim: Value = serde_json::from_slice(&sim.stdout).unwrap();
    for output in OUTPUTS {
        let (signal, metric) = output.split_once('.').unwrap();
        assert_eq!(row[output].as_f64(), sim["metrics"][signal][metric].as_f64(), "{output}");
    }
    // Each probe is a simulation of its own, read back by its label.
    let (code, out, err) = p.cli(&["results", "linear", "--series", "Passive 6 kg, road.step.height × 1.01"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("body_acceleration.rms,"), "{out}");
    let md = std::fs::read_to_string(p.path("reports/linear.md")).unwrap();
    assert!(md.contains("| Passive 6 kg | Road step height h (mm) | 100.0 |"), "{md}");
    assert!(md.contains("| \\+1.000 | \\+1.000 | \\+1.000 | \\+1.000 |"), "{md}");
}

#[test]
fn sensitivity_errors_are_located() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = Presets::load(&root.join("experiments"), root).unwrap();
    let parse = |text: &str| -> Result<study::Study, spec::SpecError> {
        study::parse_study("x.yaml", text, &presets)
    };
    let base = "name: s\nstudy: sensitivity\nconfigurations:\n  Passive: { inerter: { passive: { inertance: 6 } } }\n";
    let cases = [
        ("inputs: [vehicle.sprung_mas]\n", "did you mean `vehicle.sprung_mass`?", 5, 10),
        ("inputs: [inerter.variable.flywheel.pitch]\n", "applies to no configuration", 5, 10),
        ("inputs: [vehicle.sprung_mass, vehicle.sprung_mass]\n", "listed twice", 5, 31),
        ("inputs: []\n", "expected a list of input paths", 5, 9),
        ("inputs: [road.step.height]\nstep: 0.7\n", "must be a relative change in (0, 0.5]", 6, 7),
        ("inputs: [vehicle.tire_stiffness]\noutputs: [body_acceleration.mean]\n", "unknown metric", 6, 11),
    ];
    for (tail, message, line, column) in cases {
        let e = parse(&format!("{base}{tail}")).expect_err(tail);
        assert!(e.message.contains(message), "{tail}: {e}");
        assert_eq!(e.location, Some((line, column)), "{tail}: {e}");
    }
    let zero = "name: s\nstudy: sensitivity\nconfigurations:\n  Passive: { inerter: { passive: { inertance: 0 } } }\ninputs: [inerter.passive.inertance]\n";
    let e = parse(zero).unwrap_err();
    assert!(e.message.contains("is 0 in \"Passive\""), "{e}");
    let whole = "name: s\nstudy: sensitivity\nconfigurations:\n  V: { inerter: { variable: { flywheel: table4 } } }\ninputs: [inerter.variable.flywheel.slot_count]\n";
    let e = parse(whole).unwrap_err();
    assert!(e.message.contains("takes whole values only"), "{e}");
    assert_eq!(e.location, Some((5, 10)), "{e}");
}
