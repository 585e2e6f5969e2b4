//! Presets varied by name beyond the quarter car's vehicle (issue 30): a frequency-response
//! study over vehicle presets, and a variable inerter's flywheel presets (slider stop
//! included) with a configuration's own keys over each. A named run is the task of its values
//! written out: the same key, nothing computed again.

use crate::support::Project;
use std::f64::consts::PI;
use std::fs;

/// A frequency-response study over two vehicle presets, the spec's own tyre stiffness over
/// each, crossed with a varied damping.
const RESPONSES: &str = "name: responses
study: frequency-response
vehicle: { tire_stiffness: 200000 }
frequency: { from: 0.5, to: 20, points: 5 }
configurations:
  Conventional: { inerter: none }
  Parallel 6 kg: { inerter: { passive: { inertance: 6 } } }
vary:
  vehicle.preset: [table3, heavy]
  vehicle.suspension_damping: [1000, 2000]
";

/// The study of one preset's values written out.
fn written_out(name: &str, sprung_mass: f64) -> String {
    crate::language::preset_written_out(RESPONSES, name, sprung_mass)
}

/// Smith & Wang's (2004) J1 of the conventional suspension (spring k, damper c), closed form:
/// J1² = (2π)² κ V ((m_s + m_u) k² / c + k_t c) / (2 m_s²).
fn conventional_j1(ms: f64, mu: f64, k: f64, c: f64, kt: f64) -> f64 {
    let (kappa, speed): (f64, f64) = (5e-7, 25.0);
    2.0 * PI * (kappa * speed).sqrt() * (((ms + mu) * k * k / c + kt * c) / (2.0 * ms * ms)).sqrt()
}

fn cell<'a>(header: &[&str], line: &'a str, column: &str) -> &'a str {
    let at = header.iter().position(|h| *h == column).unwrap_or_else(|| panic!("no {column}: {header:?}"));
    line.split(',').nth(at).unwrap()
}

#[test]
fn a_frequency_response_study_varies_vehicle_presets_by_name() {
    let p = Project::with(&[
        ("light.yaml", &written_out("light", 317.5)),
        ("heavy.yaml", &written_out("heavy", 400.0)),
    ]);
    crate::language::with_heavy(&p);
    let out = p.run_ok();
    assert!(out.contains("computed 8"), "{out}");
    // Each named run is the sweep of its values written out: the same keys.
    p.write("responses.yaml", RESPONSES);
    let (code, out, err) = p.cli(&["run", p.path("experiments/responses.yaml").to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 8"), "{out}");
    // A varied parameter overrides its preset's value wherever `vary` writes it.
    let swapped = RESPONSES.replace("name: responses", "name: swapped").replace(
        "  vehicle.preset: [table3, heavy]\n  vehicle.suspension_damping: [1000, 2000]\n",
        "  vehicle.suspension_damping: [1000, 2000]\n  vehicle.preset: [table3, heavy]\n",
    );
    p.write("swapped.yaml", &swapped);
    let (code, out, err) = p.cli(&["run", p.path("experiments/swapped.yaml").to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 8"), "{out}");
    fs::remove_file(p.path("experiments/swapped.yaml")).unwrap();

    // The results name each row's preset in a text column; the rows are the written-out
    // studies' rows, bit for bit.
    let (code, csv, err) = p.cli(&["results", "responses"]);
    assert_eq!(code, 0, "{err}");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[..4], ["study", "configuration", "vehicle.preset", "vehicle.suspension_damping"]);
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    let presets: Vec<&str> = rows.iter().map(|l| cell(&header, l, "vehicle.preset")).collect();
    assert_eq!(
        presets,
        ["table3", "table3", "heavy", "heavy", "table3", "table3", "heavy", "heavy"],
        "{csv}"
    );
    let tail = |line: &str, skip: usize| line.split(',').skip(skip).collect::<Vec<_>>().join(",");
    for (name, at) in [("light", [0, 1, 4, 5]), ("heavy", [2, 3, 6, 7])] {
        let (_, own, _) = p.cli(&["results", name]);
        let own: Vec<&str> = own.lines().skip(1).collect();
        assert_eq!(own.len(), 4, "{name}");
        for (line, row) in own.iter().zip(at) {
            assert_eq!(tail(line, 2), tail(rows[row], 3), "{name}\n{csv}");
        }
    }
    // An independent truth: the conventional car's J1 in closed form, on the heavy preset
    // with the spec's own tyre stiffness over it.
    for (row, c) in [(2, 1000.0), (3, 2000.0)] {
        assert_eq!(cell(&header, rows[row], "configuration"), "Conventional", "{csv}");
        let got: f64 = cell(&header, rows[row], "h2.J1").parse().unwrap();
        let want = conventional_j1(400.0, 45.4, 22000.0, c, 200000.0);
        assert!((got - want).abs() <= 1e-9 * want, "c {c}: J1 {got}, closed form {want}");
    }
    // The gains name the preset too.
    let (code, gains, err) = p.cli(&["results", "responses", "--frequencies"]);
    assert_eq!(code, 0, "{err}");
    let gh: Vec<&str> = gains.lines().next().unwrap().split(',').collect();
    let named: Vec<&str> = gains.lines().skip(1).map(|l| cell(&gh, l, "vehicle.preset")).collect();
    assert_eq!(named.len(), 40, "{gains}");
    assert!(
        named[..10].iter().all(|n| *n == "table3") && named[10..20].iter().all(|n| *n == "heavy"),
        "{gains}"
    );

    // The report labels the runs by name and draws J1/J3/J5 against the preset by its names.
    let report = fs::read_to_string(p.path("reports/responses.md")).unwrap();
    assert!(
        report.contains("| Conventional, heavy, vehicle.suspension\\_damping = 1000 | 0.8005 |"),
        "{report}"
    );
    assert!(report.contains("| vary: vehicle.preset | table3, heavy |"), "{report}");
    assert!(!report.contains("vehicle: Sprung mass"), "{report}");
    assert!(report.contains("against preset"), "{report}");

    // A misspelt name: its file, line and entry, a suggestion, exit 2.
    p.write("responses.yaml", &RESPONSES.replace("[table3, heavy]", "[table3, hevy]"));
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("responses.yaml:9:")
            && err.contains("vary.vehicle.preset.1")
            && err.contains("unknown vehicle preset `hevy`; did you mean `heavy`?"),
        "{err}"
    );
}

/// A steel flywheel whose sliders stop inside their slots: a preset with a non-numeric value.
const STEEL: &str = "steel:
  density: 7800
  outer_diameter: 0.15
  inner_diameter: 0.02
  slot_offset: 0.005
  slot_length: 0.05
  thickness: 0.04
  pitch: 0.025
  spring_constant: 1030
  slot_count: 4
  slider_stop: slot_end
";

/// Two flywheel presets by name, the configuration's own pitch over each; a passive
/// configuration beside it, to which the presets do not apply.
const FLYWHEELS: &str = "name: flywheels
study: quarter-car
road: { step: { height: 0.05 } }
duration: 0.5
sample_rate: 200
time_series: all
configurations:
  Variable: { inerter: { variable: { flywheel: { pitch: 0.03 } } } }
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
vary:
  inerter.variable.flywheel.preset: [table2, steel]
";

/// The study of one preset's flywheel written out number by number from the preset file.
fn flywheel_written_out(name: &str, density: f64, stop: &str) -> String {
    FLYWHEELS.replace("name: flywheels", &format!("name: {name}")).replace("vary:\n  inerter.variable.flywheel.preset: [table2, steel]\n", "").replace(
        "{ flywheel: { pitch: 0.03 } }",
        &format!(
            "{{ flywheel: {{ density: {density}, outer_diameter: 0.15, inner_diameter: 0.02, slot_offset: 0.005, slot_length: 0.05, thickness: 0.04, pitch: 0.03, spring_constant: 1030, slot_count: 4, slider_stop: {stop} }} }}"
        ),
    )
}

#[test]
fn a_flywheel_preset_varies_by_name_with_the_configurations_own_keys_over_it() {
    let p = Project::with(&[
        ("aluminium.yaml", &flywheel_written_out("aluminium", 2700.0, "paper")),
        ("steel.yaml", &flywheel_written_out("steel", 7800.0, "slot_end")),
    ]);
    let presets = p.path("experiments/presets/flywheels.yaml");
    let mut text = fs::read_to_string(&presets).unwrap();
    assert!(
        text.contains("table2:\n  # Paper Table 2: reference design (aluminium).\n  density: 2700\n"),
        "{text}"
    );
    text.push_str(STEEL);
    fs::write(&presets, text).unwrap();
    let out = p.run_ok();
    // Two variable runs and the passive one (the same task in both files).
    assert!(out.contains("computed 3"), "{out}");
    // Each named run is its preset file's values, slider stop included, with the pitch the
    // configuration writes over them: the same simulations, nothing computed.
    p.write("flywheels.yaml", FLYWHEELS);
    let (code, out, err) = p.cli(&["run", p.path("experiments/flywheels.yaml").to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 3"), "{out}");
    // A varied parameter overrides both the preset and the configuration's own key.
    let varied = FLYWHEELS
        .replace("name: flywheels", "name: pitches")
        .replace("{ pitch: 0.03 }", "{ pitch: 0.02 }")
        .replace("[table2, steel]\n", "[table2, steel]\n  inerter.variable.flywheel.pitch: [0.03]\n");
    p.write("pitches.yaml", &varied);
    let (code, out, err) = p.cli(&["run", p.path("experiments/pitches.yaml").to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 3"), "{out}");

    // The results name each variable run's preset; the passive run has none.
    let (code, csv, err) = p.cli(&["results", "flywheels"]);
    assert_eq!(code, 0, "{err}");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[2], "inerter.variable.flywheel.preset", "{csv}");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    let named: Vec<(&str, &str)> = rows
        .iter()
        .map(|l| (cell(&header, l, "configuration"), cell(&header, l, "inerter.variable.flywheel.preset")))
        .collect();
    assert_eq!(named, [("Variable", "table2"), ("Variable", "steel"), ("Passive 6 kg", "")], "{csv}");
    let tail = |line: &str, skip: usize| line.split(',').skip(skip).collect::<Vec<_>>().join(",");
    for (name, row) in [("aluminium", 0), ("steel", 1)] {
        let (_, own, _) = p.cli(&["results", name]);
        let first = own.lines().nth(1).unwrap();
        assert_eq!(tail(first, 2), tail(rows[row], 3), "{name}\n{own}\n{csv}");
    }
    let report = fs::read_to_string(p.path("reports/flywheels.md")).unwrap();
    assert!(report.contains("| Variable | steel | "), "{report}");
    assert!(
        report.contains("| configuration: Variable | variable inerter, its flywheel preset varied |"),
        "{report}"
    );

    // A misspelt name: its file, line and entry, a suggestion, exit 2.
    fs::remove_file(p.path("experiments/pitches.yaml")).unwrap();
    p.write("flywheels.yaml", &FLYWHEELS.replace("[table2, steel]", "[table2, stell]"));
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("flywheels.yaml:11:")
            && err.contains("vary.inerter.variable.flywheel.preset.1")
            && err.contains("unknown flywheel preset `stell`; did you mean `steel`?"),
        "{err}"
    );
    // Presets apply only where a configuration has a variable inerter beside the spring.
    p.write(
        "flywheels.yaml",
        &FLYWHEELS.replace("  Variable: { inerter: { variable: { flywheel: { pitch: 0.03 } } } }\n", ""),
    );
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("applies to no configuration"), "{err}");
}

/// A frequency-response study varies flywheel presets too: a describing function per preset.
#[test]
fn a_frequency_response_study_plans_a_describing_function_per_flywheel_preset() {
    let spec = "name: described
study: frequency-response
frequency: { from: 1, to: 10, points: 3 }
configurations:
  Variable: { inerter: { variable: { flywheel: table4 } } }
vary:
  inerter.variable.flywheel.preset: [table2, table4]
";
    let p = Project::with(&[("described.yaml", spec)]);
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        plan.contains("Variable, table2, A = 0.01 m") && plan.contains("Variable, table4, A = 0.01 m"),
        "{plan}"
    );
}

/// A `{ from, to, step }` grid's point carries the sum's rounding (0.025 + 5 × 0.0025 is
/// 0.037500000000000006 in binary): its label reads the decimal the spec meant, while the
/// results keep the value computed, as its cache key does.
#[test]
fn a_range_points_label_reads_as_its_decimal() {
    let spec = "name: slots
study: inertance-sweep
flywheel: table2
vary:
  slot_length: { from: 0.025, to: 0.04, step: 0.0025 }
omega: [0, 50, 100]
";
    let p = Project::with(&[("slots.yaml", spec)]);
    let computed: f64 = 0.025 + 5.0 * 0.0025;
    assert_eq!(computed.to_string(), "0.037500000000000006");
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(plan.contains("slots / slot_length = 0.0375 "), "{plan}");
    assert!(!plan.contains("00000"), "{plan}");
    p.run_ok();
    let (code, csv, err) = p.cli(&["results", "slots"]);
    assert_eq!(code, 0, "{err}");
    assert!(csv.contains(",0.037500000000000006,"), "{csv}");
    let report = fs::read_to_string(p.path("reports/slots.md")).unwrap();
    assert!(!report.contains("0.037500000000000006"), "{report}");
}

/// A frequency-response study's road is where its `random.*` predictions are made, not an
/// input its runs vary: a class varied by name there is refused at its line.
#[test]
fn a_frequency_response_study_refuses_a_varied_road() {
    let spec = "name: classes
study: frequency-response
road: { speed: 20, iso8608: { class: C, seed: 1 } }
configurations:
  Conventional: { inerter: none }
vary:
  road.iso8608.class: [B, C]
";
    let p = Project::with(&[("classes.yaml", spec)]);
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("classes.yaml:7:") && err.contains("is not an input of a frequency-response run"),
        "{err}"
    );
}
