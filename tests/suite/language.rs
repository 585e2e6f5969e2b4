//! The study language for everyday research (issue 30): specs anywhere, a single spec of a
//! shared report rendering what it has, keys holding only what a computation uses, inputs
//! varied by name, comparisons in one spec.

use crate::support::{h2_search, Project, CAR, SWEEP};
use std::fs;
use std::path::Path;

/// A frequency-response study on a vehicle preset that only the folder beside it defines.
const OUTSIDE: &str = "name: outside
title: A heavier corner, written outside the project
study: frequency-response
vehicle: heavy
configurations:
  Conventional: { strut: { parallel: [ { spring: 22000 }, { damper: 1500 } ] } }
  Parallel inerter: { strut: { parallel: [ { spring: 22000 }, { damper: 1500 }, { inerter: { preset: small } } ] } }
frequency: { from: 0.5, to: 20, points: 5 }
";

/// A heavier corner as a vehicle preset.
pub(crate) const HEAVY: &str = "heavy:
  sprung_mass: 400
  unsprung_mass: 45.4
  suspension_stiffness: 22000
  suspension_damping: 1500
  tire_stiffness: 192000
";

/// The project's vehicle presets and [`HEAVY`].
pub(crate) fn with_heavy(p: &Project) {
    let presets = p.path("experiments/presets/vehicles.yaml");
    let mut text = fs::read_to_string(&presets).unwrap();
    text.push_str(HEAVY);
    fs::write(&presets, text).unwrap();
}

/// A folder outside the project holding `spec` as `name` and a `presets/vehicles.yaml`.
fn outside(name: &str, spec: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir_all(dir.path().join("presets")).unwrap();
    fs::write(dir.path().join("presets/vehicles.yaml"), HEAVY).unwrap();
    fs::write(dir.path().join(name), spec).unwrap();
    dir
}

fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_spec_outside_the_project_runs_then_results_and_check_find_it() {
    // The vehicle `heavy` comes from the presets beside the spec.
    let spec = OUTSIDE.replace("{ inerter: { preset: small } }", "{ inerter: 150 }");
    let elsewhere = outside("outside.yaml", &spec);
    let file = elsewhere.path().join("outside.yaml");
    let p = Project::with(&[("car.yaml", CAR)]);
    let (code, out, err) = p.cli(&["run", arg(&file)]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(p.path("reports/outside.md").exists(), "{out}");
    let report = fs::read_to_string(p.path("reports/outside.md")).unwrap();
    assert!(report.contains("400 kg"), "the preset beside the spec was not used:\n{report}");

    // `results` by name: not among experiments/'s specs, found through the cache's index.
    let (code, csv, err) = p.cli(&["results", "outside"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.contains("outside,Conventional,") && csv.contains("outside,Parallel inerter,"), "{csv}");
    // And among the specs given, the same table.
    let (code, given, err) = p.cli(&["results", "outside", arg(&file)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(given, csv);
    // The project's own studies are still found as before.
    p.run_ok();
    let (code, _, err) = p.cli(&["results", "car"]);
    assert_eq!(code, 0, "{err}");

    // snapshot and check on the spec: its report alone.
    let (code, out, err) = p.cli(&["snapshot", arg(&file)]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("outside.numbers.json"), "{out}");
    assert!(!out.contains("car.numbers.json"), "a spec's snapshot wrote the project's: {out}");
    let (code, out, err) = p.cli(&["check", arg(&file)]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.starts_with("outside: ") && out.contains("numbers match"), "{out}");
    // A changed number is found.
    fs::write(&file, spec.replace("sprung_mass", "x").replace("vehicle: heavy", "vehicle: table3")).unwrap();
    let (code, out, err) = p.cli(&["check", arg(&file)]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("changed"), "{out}");
}

#[test]
fn an_unknown_preset_beside_a_spec_is_named_with_file_and_line() {
    let elsewhere = outside("outside.yaml", &OUTSIDE.replace("vehicle: heavy", "vehicle: heavvy"));
    let file = elsewhere.path().join("outside.yaml");
    let p = Project::with(&[]);
    let (code, out, err) = p.cli(&["run", arg(&file)]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("outside.yaml:4:"), "{err}");
    assert!(err.contains("vehicle") && err.contains("heavy"), "{err}");
    assert!(!p.path("cache/index").exists(), "a bad spec wrote to the cache");
}

#[test]
fn another_experiments_dir_keeps_the_projects_presets() {
    let elsewhere =
        outside("outside.yaml", &OUTSIDE.replace("{ inerter: { preset: small } }", "{ inerter: 150 }"));
    let car = CAR.replace("name: car", "name: car-elsewhere");
    fs::write(elsewhere.path().join("car.yaml"), car).unwrap();
    let p = Project::with(&[]);
    // `car` names the project's vehicle `table3` and flywheel `table4`, `outside` the vehicle
    // beside it: before, the experiments folder's presets were the only ones (none here).
    let (code, out, err) = p.cli(&["plan", "--experiments-dir", arg(elsewhere.path())]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("car-elsewhere / Variable inerter") && out.contains("outside / Conventional"),
        "{out}"
    );
}

#[test]
fn one_spec_of_a_shared_report_renders_what_is_cached_and_names_what_is_missing() {
    let shared = |text: &str| text.replacen("\nstudy:", "\nreport: shared\nstudy:", 1);
    // A search beside them: not run, it has no result (it failed the run with exit 1).
    let search = shared(&h2_search("search", 8, 3));
    let (sweep, car) = (shared(SWEEP), shared(CAR));
    let p = Project::with(&[("sweep.yaml", &sweep), ("car.yaml", &car), ("search.yaml", &search)]);
    let one = p.path("experiments/sweep.yaml");
    let (code, _, err) = p.cli(&["run", arg(&one)]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("reports/shared rendered without its studies car, search"), "{err}");
    let partial = fs::read_to_string(p.path("reports/shared.md")).unwrap();
    assert!(partial.contains("Two materials"), "{partial}");
    assert!(
        partial.contains("This report is partial: its studies car, search are not computed yet"),
        "{partial}"
    );
    assert!(!partial.contains("Without inerter"), "{partial}");

    // Once everything is computed, one spec's run renders the report whole and says nothing.
    p.run_ok();
    let whole = fs::read_to_string(p.path("reports/shared.md")).unwrap();
    assert!(whole.contains("Two materials") && whole.contains("Without inerter"), "{whole}");
    assert!(!whole.contains("partial"), "{whole}");
    let (code, _, err) = p.cli(&["run", arg(&one)]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("rendered without"), "{err}");
    assert_eq!(
        fs::read_to_string(p.path("reports/shared.md")).unwrap(),
        whole,
        "one spec's run changed the report"
    );
}

/// A strut study on the frequency response and in time: the vehicle's spring and damper unused.
const STRUTS: &str = "name: struts
study: frequency-response
vehicle: { preset: table3 }
configurations:
  Series damper-inerter: { strut: { parallel: [ { spring: 22000 }, { series: [ { damper: 1500 }, { inerter: 200 } ] } ] } }
frequency: { from: 0.5, to: 20, points: 5 }
";

const STRUT_CAR: &str = "name: strut-car
study: quarter-car
vehicle: { preset: table3 }
road: { step: { height: 0.05 } }
duration: 0.5
sample_rate: 200
configurations:
  Parallel inerter: { strut: { parallel: [ { spring: 22000 }, { damper: 1500 }, { inerter: 100 } ] } }
";

#[test]
fn changing_an_input_a_computation_does_not_use_computes_nothing_and_plan_says_so() {
    let p = Project::with(&[("struts.yaml", STRUTS), ("car.yaml", STRUT_CAR)]);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 2, reused 0"), "{out}");
    let before = fs::read_to_string(p.path("reports/struts.md")).unwrap();
    let results_before = p.cli(&["results", "struts"]).1;
    // The reports say why the vehicle's spring and damper are not among the inputs used.
    for report in ["reports/struts.md", "reports/strut-car.md"] {
        let text = fs::read_to_string(p.path(report)).unwrap();
        assert!(
            text.contains("| unused: vehicle.suspension\\_stiffness | the strut replaces")
                && text.contains("the strut replaces the vehicle's spring and damper"),
            "{report}:\n{text}"
        );
    }
    // Its entries' inputs hold no spring or damper of the vehicle.
    for sidecar in fs::read_dir(p.path("cache")).unwrap().filter_map(|e| e.ok()) {
        let name = sidecar.file_name().into_string().unwrap();
        if name.ends_with(".json") {
            let text = fs::read_to_string(sidecar.path()).unwrap();
            assert!(!text.contains("suspension_stiffness"), "{name}: {text}");
        }
    }

    let stiffer = |text: &str| {
        text.replace(
            "{ preset: table3 }",
            "{ preset: table3, suspension_stiffness: 30000, suspension_damping: 900 }",
        )
    };
    p.write("struts.yaml", &stiffer(STRUTS));
    p.write("car.yaml", &stiffer(STRUT_CAR));
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(plan.contains("2 tasks: 2 cached, 0 to compute"), "{plan}");
    for line in plan.lines().take(2) {
        assert!(
            line.contains(": cached ")
                && line.contains("changed, computing nothing: vehicle.suspension_stiffness 22000 -> 30000 (unused: the strut replaces the vehicle's spring and damper)")
                && line.contains("vehicle.suspension_damping 1500 -> 900"),
            "{plan}"
        );
    }
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 2"), "{out}");
    assert_eq!(p.cli(&["results", "struts"]).1, results_before);
    let after = fs::read_to_string(p.path("reports/struts.md")).unwrap();
    assert_eq!(after.matches("unused: vehicle").count(), before.matches("unused: vehicle").count());
    // A used input still computes.
    p.write(
        "struts.yaml",
        &STRUTS
            .replace("sprung_mass", "x")
            .replace("{ preset: table3 }", "{ preset: table3, sprung_mass: 400 }"),
    );
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(plan.contains("changed: vehicle.sprung_mass 317.5 -> 400"), "{plan}");
}

const CLASSES: &str = "name: classes
study: quarter-car
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 1
sample_rate: 100
configurations:
  Without inerter: { inerter: none }
vary:
  road.iso8608.class: [B, C, D]
";

#[test]
fn an_iso_class_varies_by_its_letters() {
    let p = Project::with(&[("classes.yaml", CLASSES)]);
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    for class in ["B", "C", "D"] {
        assert!(plan.contains(&format!("classes / Without inerter, {class} [")), "{plan}");
    }
    p.run_ok();
    let (code, csv, err) = p.cli(&["results", "classes"]);
    assert_eq!(code, 0, "{err}");
    // Each class at its ISO 8608 mean roughness Gd(n0) = 16e-6 x 4^k (A: k = 0).
    let column = csv.lines().next().unwrap().split(',').position(|c| c == "road.iso8608.roughness").unwrap();
    let roughness: Vec<f64> =
        csv.lines().skip(1).map(|l| l.split(',').nth(column).unwrap().parse().unwrap()).collect();
    assert_eq!(roughness, [64e-6, 256e-6, 1024e-6], "{csv}");
    // ... and `results` keeps the letters, a text column beside the roughness.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.get(column + 1), Some(&"road.iso8608.class"), "{csv}");
    let letters: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(column + 1).unwrap()).collect();
    assert_eq!(letters, ["B", "C", "D"], "{csv}");
    // The C run is the spec's own road: the same numbers as the study without `vary`.
    let plain = CLASSES
        .replace("name: classes", "name: plain")
        .replace("vary:\n  road.iso8608.class: [B, C, D]\n", "");
    p.write("plain.yaml", &plain);
    p.run_ok();
    let (_, one, _) = p.cli(&["results", "plain"]);
    let c_row = csv.lines().nth(2).unwrap().split(',').skip(column + 2).collect::<Vec<_>>().join(",");
    let plain_row = one.lines().nth(1).unwrap().split(',').skip(2).collect::<Vec<_>>().join(",");
    assert_eq!(c_row, plain_row, "{csv}\n{one}");

    p.write("classes.yaml", &CLASSES.replace("[B, C, D]", "[B, X]"));
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("classes.yaml:10:")
            && err.contains("vary.road.iso8608.class.1")
            && err.contains("expected an ISO 8608 class (A, B, C"),
        "{err}"
    );
}

#[test]
fn vehicle_takes_an_inline_map_and_a_preset_and_no_spring_under_a_strut() {
    let p = Project::with(&[]);
    let run = |args: &[&str]| {
        let mut all = vec!["response", "--frequency", "1,2"];
        all.extend_from_slice(args);
        let (code, out, err) = p.oneshot_within(&all, std::time::Duration::from_secs(60));
        assert_eq!(code, 0, "{args:?}: {err}");
        let json: serde_json::Value = serde_json::from_str(&out).unwrap();
        json["h2"]["J1"].as_f64().unwrap()
    };
    let strut = "{ parallel: [ { spring: 22000 }, { damper: 1500 } ] }";
    let table3 = run(&["--vehicle", "table3"]);
    assert_eq!(run(&["--vehicle", "{ preset: table3 }"]), table3);
    assert_eq!(run(&["--vehicle", "{ preset: table3 }", "--strut", strut]), table3);
    // Without the spring and damper a strut needs none: the same car.
    let bare = "{ sprung_mass: 317.5, unsprung_mass: 45.4, tire_stiffness: 192000 }";
    assert_eq!(run(&["--vehicle", bare, "--strut", strut]), table3);
    let heavier = run(&["--vehicle", "{ preset: table3, sprung_mass: 400 }"]);
    assert!(heavier != table3);
    fs::write(p.path("car.yaml"), "preset: table3\nsprung_mass: 400\n").unwrap();
    assert_eq!(run(&["--vehicle", "car.yaml"]), heavier);
    // Bad input: named, with its line and column, exit 2.
    let (code, _, err) =
        p.oneshot_within(&["response", "--vehicle", bare], std::time::Duration::from_secs(60));
    assert_eq!(code, 2);
    assert!(err.contains("--vehicle:1:1: missing `suspension_stiffness`"), "{err}");
    let (code, _, err) = p.oneshot_within(
        &["response", "--vehicle", "{ preset: table3, spring_mass: 3 }"],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("--vehicle:1:19: spring_mass: unknown key")
            && err.contains("did you mean `sprung_mass`"),
        "{err}"
    );
}

#[test]
fn plan_says_a_random_roads_derived_length_and_why_it_moved() {
    let p = Project::with(&[(
        "classes.yaml",
        CLASSES.replace("vary:\n  road.iso8608.class: [B, C, D]\n", "").as_str(),
    )]);
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        plan.contains("classes / Without inerter [simulation]: new; road length 20 m (speed x duration)"),
        "{plan}"
    );
    p.run_ok();
    p.write(
        "classes.yaml",
        &CLASSES
            .replace("vary:\n  road.iso8608.class: [B, C, D]\n", "")
            .replace("duration: 1\n", "duration: 2\n"),
    );
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        plan.contains(
            "changed: duration 1 -> 2; road length 40 m (speed x duration, was 20 m: a new random road)"
        ),
        "{plan}"
    );
}

/// Two vehicle presets by name, the spec's own `vehicle:` key over each, crossed with a
/// varied damping: `time_series: all`, so that every run is one task kind whatever is drawn.
const PRESETS: &str = "name: vehicles
study: quarter-car
vehicle: { tire_stiffness: 200000 }
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 1
sample_rate: 100
time_series: all
configurations:
  Without inerter: { inerter: none }
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
vary:
  vehicle.preset: [table3, heavy]
  vehicle.suspension_damping: [1000, 2000]
";

/// The study of one preset's values written out.
fn written_out(name: &str, sprung_mass: f64) -> String {
    preset_written_out(PRESETS, name, sprung_mass)
}

/// A study `spec` that varies `vehicle.preset: [table3, heavy]` under `vehicle: {
/// tire_stiffness: 200000 }`, with one preset's values written out instead, named `name`.
pub(crate) fn preset_written_out(spec: &str, name: &str, sprung_mass: f64) -> String {
    let own = spec.lines().next().unwrap_or_default();
    spec.replacen(own, &format!("name: {name}"), 1).replace("  vehicle.preset: [table3, heavy]\n", "").replace(
        "vehicle: { tire_stiffness: 200000 }",
        &format!(
            "vehicle: {{ sprung_mass: {sprung_mass}, unsprung_mass: 45.4, suspension_stiffness: 22000, suspension_damping: 1500, tire_stiffness: 200000 }}"
        ),
    )
}

#[test]
fn a_vehicle_preset_varies_by_its_name() {
    let p = Project::with(&[
        ("light.yaml", &written_out("light", 317.5)),
        ("heavy.yaml", &written_out("heavy", 400.0)),
    ]);
    with_heavy(&p);
    let out = p.run_ok();
    assert!(out.contains("computed 8"), "{out}");
    // Each named point is the simulation of its values written out: the same keys.
    p.write("vehicles.yaml", PRESETS);
    let (code, out, err) = p.cli(&["run", arg(&p.path("experiments/vehicles.yaml"))]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 8"), "{out}");
    // A varied parameter overrides its preset's value wherever it is written in `vary`.
    let swapped = PRESETS.replace("name: vehicles", "name: swapped").replace(
        "  vehicle.preset: [table3, heavy]\n  vehicle.suspension_damping: [1000, 2000]\n",
        "  vehicle.suspension_damping: [1000, 2000]\n  vehicle.preset: [table3, heavy]\n",
    );
    assert_ne!(swapped, PRESETS.replace("name: vehicles", "name: swapped"));
    p.write("swapped.yaml", &swapped);
    let (code, out, err) = p.cli(&["run", arg(&p.path("experiments/swapped.yaml"))]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0, reused 8"), "{out}");
    fs::remove_file(p.path("experiments/swapped.yaml")).unwrap();
    // The results name each row's preset; the numbers are the written-out studies'.
    let (code, csv, err) = p.cli(&["results", "vehicles"]);
    assert_eq!(code, 0, "{err}");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[..5],
        ["study", "configuration", "vehicle.preset", "vehicle.suspension_damping", header[4]]
    );
    let presets: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(2).unwrap()).collect();
    assert_eq!(
        presets,
        ["table3", "table3", "heavy", "heavy", "table3", "table3", "heavy", "heavy"],
        "{csv}"
    );
    let tail = |line: &str, skip: usize| line.split(',').skip(skip).collect::<Vec<_>>().join(",");
    for (name, rows) in [("light", [1, 2, 5, 6]), ("heavy", [3, 4, 7, 8])] {
        let (_, own, _) = p.cli(&["results", name]);
        let own: Vec<&str> = own.lines().skip(1).collect();
        for (line, row) in own.iter().zip(rows) {
            assert_eq!(tail(line, 2), tail(csv.lines().nth(row).unwrap(), 3), "{name}\n{csv}");
        }
    }
    // The report names the presets: in its table, and as the figure's labelled axis.
    let report = fs::read_to_string(p.path("reports/vehicles.md")).unwrap();
    assert!(report.contains("| preset | table3 | table3 | heavy | heavy | table3 |"), "{report}");
    // The inputs list the vehicle's parameters every run shares, not the first preset's.
    assert!(report.contains("| vary: vehicle.preset | table3, heavy |"), "{report}");
    assert!(report.contains("| vehicle: Tire stiffness, k\\_t | 200000 N/m |"), "{report}");
    assert!(!report.contains("vehicle: Sprung mass"), "{report}");
    assert!(report.contains("against preset"), "{report}");
    let svg: String = fs::read_dir(p.path("reports"))
        .unwrap()
        .flat_map(|e| walk(&e.unwrap().path()))
        .filter(|f| f.extension().is_some_and(|x| x == "svg") && f.to_string_lossy().contains("preset"))
        .map(|f| fs::read_to_string(f).unwrap().split_whitespace().collect::<String>())
        .collect();
    assert!(svg.contains(">table3<") && svg.contains(">heavy<"), "no preset ticks");

    // An unknown name: its file, line and entry, exit 2.
    p.write("vehicles.yaml", &PRESETS.replace("[table3, heavy]", "[table3, hevy]"));
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("vehicles.yaml:12:")
            && err.contains("vary.vehicle.preset.1")
            && err.contains("unknown vehicle preset `hevy`; did you mean `heavy`?"),
        "{err}"
    );
}

/// Every file under `path` (itself, when a file).
fn walk(path: &Path) -> Vec<std::path::PathBuf> {
    if path.is_dir() {
        fs::read_dir(path).unwrap().flat_map(|e| walk(&e.unwrap().path())).collect()
    } else {
        vec![path.to_path_buf()]
    }
}
