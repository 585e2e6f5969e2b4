//! The one-shot CLI contract: field names, formats, and exit code 2 with one line on bad input.

use std::process::Command;

fn inerterlab(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab")).args(args).output().expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

#[test]
fn inertance_json_has_the_contract_fields() {
    let (code, out, err) = inerterlab(&["inertance", "--flywheel", "table2", "--omega", "0,50,100"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for key in ["omega", "slider_position", "moment_of_inertia", "inertance"] {
        assert!(rows[0][key].is_f64() || rows[0][key].is_i64(), "missing {key}");
    }
    // At rest the sliders sit at e = 0; at 100 rad/s (past the 72.5 rad/s stop) at L - t/2.
    assert_eq!(rows[0]["slider_position"].as_f64().unwrap(), 0.0);
    assert!((rows[2]["slider_position"].as_f64().unwrap() - 0.03).abs() < 1e-15);
    assert!((rows[0]["inertance"].as_f64().unwrap() - 264.64).abs() < 0.01);
    assert!(v["warnings"].is_array());
}

#[test]
fn inertance_grid_and_overrides_and_csv() {
    let (code, out, err) = inerterlab(&[
        "inertance",
        "--flywheel",
        "table2",
        "--set",
        "density=8000",
        "--omega",
        "0:150:0.25",
        "--format",
        "csv",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "omega,slider_position,moment_of_inertia,inertance");
    assert_eq!(lines.len(), 1 + 601);
    let last: Vec<f64> = lines[601].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last[0], 150.0);
    // Steel: 8000 / 2700 times the aluminium maximum of 333.22 kg (the equations are linear in rho).
    assert!((last[3] - 333.223 * 8000.0 / 2700.0).abs() < 0.01, "{}", last[3]);
}

#[test]
fn simulate_json_metrics_reproduce_table6() {
    let (code, out, err) = inerterlab(&["simulate", "--vehicle", "table3", "--inerter", "passive:6"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    for signal in ["body_acceleration", "dynamic_tire_load", "suspension_travel"] {
        for m in ["rms", "peak", "rise_time", "settling_time", "overshoot"] {
            assert!(v["metrics"][signal][m].is_number(), "{signal}.{m}");
        }
    }
    let ba = v["metrics"]["body_acceleration"]["rms"].as_f64().unwrap();
    let dtl = v["metrics"]["dynamic_tire_load"]["rms"].as_f64().unwrap();
    assert!((ba / 1.9644 - 1.0).abs() < 1e-3, "{ba}");
    assert!((dtl / 1240.26 - 1.0).abs() < 1e-3, "{dtl}");
}

#[test]
fn simulate_variable_table4_warns_and_csv_has_all_outputs() {
    let (code, out, err) = inerterlab(&["simulate", "--inerter", "variable:table4", "--duration", "0.5"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let warnings: Vec<&str> = v["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    assert!(warnings.iter().any(|w| w.contains("past the rim")), "{warnings:?}");

    let (code, out, err) =
        inerterlab(&["simulate", "--inerter", "variable:table4", "--duration", "0.5", "--format", "csv"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "time,body_acceleration,dynamic_tire_load,suspension_travel,inertance,flywheel_speed"
    );
    assert_eq!(lines.len(), 1 + 501);
    assert!(err.contains("warning:"));
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let cases: &[&[&str]] = &[
        &["inertance", "--flywheel", "table9", "--omega", "0,1"],
        &["inertance", "--flywheel", "table2", "--omega", "10:0:1"],
        &["inertance", "--flywheel", "table2", "--omega", "0:10:0"],
        &["inertance", "--flywheel", "table2", "--omega", "a,b"],
        // Speeds out of order or repeated (the rows follow the list).
        &["inertance", "--flywheel", "table2", "--omega", "3,2,1"],
        &["inertance", "--flywheel", "table2", "--omega", "1,1,1"],
        &["inertance", "--flywheel", "table2", "--set", "density=-1", "--omega", "0"],
        &["inertance", "--flywheel", "table2", "--set", "densty=1", "--omega", "0"],
        &["inertance", "--flywheel", "table2", "--set", "slot_length=0.01", "--omega", "0"],
        &["inertance", "--flywheel", "missing.yaml", "--omega", "0"],
        &["simulate", "--inerter", "passive:-6"],
        &["simulate", "--inerter", "passive:nan"],
        &["simulate", "--inerter", "magic"],
        &["simulate", "--duration", "0"],
        &["simulate", "--sample-rate", "-5"],
        &["simulate", "--road", "bump:0.1"],
        &["simulate", "--inerter", "none", "--set", "density=1"],
        &["simulate", "--road", "{ speed: -10, bump: { height: 0.05, length: 1 } }"],
        &["simulate", "--road", "{ speed: 20, iso8608: { class: Z, seed: 1 } }"],
        &["simulate", "--road", "{ speed: 20, iso8608: { class: C, seed: 1, band: [2, 1] } }"],
        &["simulate", "--road", "{ speed: 20, iso8608: { class: C, seed: 1, length: 0 } }"],
        &["simulate", "--road", "{ speed: 20, profile: { file: no/such.csv } }"],
        &["simulate", "--road", "{ bump: { height: 0.05, length: 1 } }"],
        &["response", "--frequency", "1,1e308"],
        &["response", "--frequency", "1e-300:1e-299:5"],
        &["simulate", "--window", "3:1"],
        &["simulate", "--window", "1:9"],
    ];
    for args in cases {
        let (code, out, err) = inerterlab(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}

#[test]
fn flywheel_yaml_file_errors_name_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fly.yaml");
    std::fs::write(&path, "density: 2700\nouter_diameter: 0.15\nthicknes: 0.04\n").unwrap();
    let (code, _, err) = inerterlab(&["inertance", "--flywheel", path.to_str().unwrap(), "--omega", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("fly.yaml:3"), "{err}");
    assert!(err.contains("thicknes"), "{err}");
}

#[test]
fn yaml_presets_equal_the_paper_tables_in_rust() {
    use inerterlab::model::{flywheel::FlywheelDesign, quarter_car::Vehicle};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = inerterlab::spec::Presets::load(&root.join("experiments"), root).unwrap();
    assert_eq!(presets.flywheels["table2"], FlywheelDesign::TABLE2);
    assert_eq!(presets.flywheels["table4"], FlywheelDesign::TABLE4);
    assert_eq!(presets.vehicles["table3"], Vehicle::TABLE3);
}

#[test]
fn one_shot_commands_see_the_projects_own_presets() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("experiments/presets")).unwrap();
    std::fs::write(
        dir.path().join("experiments/presets/flywheels.yaml"),
        "steel:\n  density: 8000\n  outer_diameter: 0.15\n  inner_diameter: 0.02\n  slot_offset: 0.005\n  \
         slot_length: 0.05\n  thickness: 0.04\n  pitch: 0.025\n  spring_constant: 1030\n  slot_count: 4\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .current_dir(dir.path())
        .args(["inertance", "--flywheel", "steel", "--omega", "150"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&String::from_utf8_lossy(&out.stdout));
    let b = v["rows"][0]["inertance"].as_f64().unwrap();
    assert!((b - 333.223 * 8000.0 / 2700.0).abs() < 0.01, "{b}");
    let (code, _, err) = inerterlab(&["inertance", "--flywheel", "steel", "--omega", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("table2, table4"), "{err}");
}

#[test]
fn run_with_root_uses_that_projects_templates_wherever_it_is_started() {
    let root = tempfile::tempdir().unwrap();
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(root.path().join("experiments/presets")).unwrap();
    std::fs::create_dir_all(root.path().join("templates")).unwrap();
    for preset in ["flywheels.yaml", "vehicles.yaml"] {
        std::fs::copy(
            repo.join("experiments/presets").join(preset),
            root.path().join("experiments/presets").join(preset),
        )
        .unwrap();
    }
    for entry in std::fs::read_dir(repo.join("templates")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, root.path().join("templates").join(path.file_name().unwrap())).unwrap();
    }
    std::fs::write(root.path().join("templates/mine.md.j2"), "MY LAYOUT: {{ report.title }}\n").unwrap();
    std::fs::write(
        root.path().join("experiments/mine.yaml"),
        "name: mine\ntitle: My sweep\nreport: mine\nstudy: inertance-sweep\nflywheel: table2\nomega: { from: 0, to: 10, step: 5 }\n",
    )
    .unwrap();
    let elsewhere = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .current_dir(elsewhere.path())
        .args(["run", "--root", root.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(root.path().join("reports/mine.md")).unwrap();
    assert!(md.starts_with("MY LAYOUT: "), "{md}");
    assert!(root.path().join("reports/mine.html").exists());
}

#[test]
fn simulate_on_a_road_reports_ride_measures_over_the_window() {
    let (code, out, err) = inerterlab(&[
        "simulate",
        "--inerter",
        "passive:6",
        "--duration",
        "3",
        "--window",
        "1:3",
        "--road",
        "{ speed: 10, bump: { height: 0.05, length: 1, start: 0.5 } }",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let body = &v["metrics"]["body_acceleration"];
    for key in ["rms", "weighted_rms", "vdv", "crest_factor", "comfort"] {
        assert!(!body[key].is_null(), "{key}: {out}");
    }
    assert!(v["metrics"]["dynamic_tire_load"]["rms_ratio"].as_f64().unwrap() > 0.0);
    assert_eq!(v["window"], serde_json::json!([1.0, 3.0]));
}

#[test]
fn a_bad_road_spec_exits_2_and_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(root.path().join("experiments")).unwrap();
    std::fs::write(
        root.path().join("experiments/bad.yaml"),
        "name: bad\nstudy: quarter-car\nroad: { speed: 20, iso8608: { class: Z, seed: 1 } }\nconfigurations:\n  A: { inerter: none }\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["run", "--root", root.path().to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("experiments/bad.yaml:3:") && err.contains("road.iso8608.class"), "{err}");
    for dir in ["cache", "reports"] {
        let entries = std::fs::read_dir(root.path().join(dir)).map(|d| d.count()).unwrap_or(0);
        assert_eq!(entries, 0, "{dir} written");
    }
}

/// `inerterlab ... | head`: the reader stops early; the command ends quietly, exit 0, no panic.
#[test]
fn a_reader_that_stops_early_ends_the_output_without_a_panic() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    // About 4 MB of CSV, far more than a pipe holds.
    let mut child = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["inertance", "--flywheel", "table2", "--omega", "0:150:0.002", "--format", "csv"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("piped")).read_line(&mut first).expect("a line");
    assert!(first.starts_with("omega"), "{first}");
    let out = child.wait_with_output().expect("it ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}
