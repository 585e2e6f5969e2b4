//! `study: identification` end to end: records written here by the closed-form force of an
//! inerter with parasitic damping, stiffness and Coulomb friction under a sine
//! (`identification::record`, not the tool's device model), fitted by `run`, read back by
//! `results` (its JSON keys exactly as issue 31 gives them), keyed by the records' bytes, and
//! every bad record or spec a located error with exit code 2.

use super::identification::{record, Noise, B, C, FC, K};
use crate::support::Project;
use inerterlab::identify::apparent::{drive_frequency, inertance_and_damping};
use inerterlab::identify::Record;
use serde_json::Value;
use std::f64::consts::PI;

const SPEC: &str = "name: rig-fit
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
models:
  Full:
    parallel:
      - { inerter: fit, name: b }
      - { damper: fit, name: c }
      - { spring: { fit: { initial: 1000, bounds: [0, 10000] } }, name: k }
      - { coulomb: { force: fit, smoothing: 0.001 }, name: fc }
  Without friction:
    parallel: [ { inerter: fit, name: b }, { damper: fit, name: c }, { spring: fit, name: k } ]
";

/// The keys of `results --format json`, in order, exactly (issue 31), and the flag.
pub const PARAMETER_KEYS: [&str; 8] =
    ["study", "model", "parameter", "estimate", "std_error", "ci95_low", "ci95_high", "identifiable"];

pub fn csv(r: &Record) -> String {
    let mut out = String::from("# written by the test\ntime,displacement,force\n");
    for i in 0..r.time.len() {
        out.push_str(&format!("{},{},{}\n", r.time[i], r.displacement[i], r.force[i]));
    }
    out
}

/// The spec and three 1 s records (1, 3, 6 Hz, 2 N of noise) under experiments/.
fn project(spec: &str) -> Project {
    let p = Project::with(&[("fit.yaml", spec)]);
    std::fs::create_dir_all(p.path("experiments/records")).unwrap();
    let mut rng = Noise(11);
    for f in [1.0, 3.0, 6.0] {
        let r = record(f, 2.0, 2.0, &mut rng, false);
        p.write(&format!("records/r{f}.csv"), &csv(&r));
    }
    p
}

/// The rows `results` prints as JSON, each checked to hold `keys` in that order.
pub fn json(p: &Project, args: &[&str], keys: &[&str]) -> Vec<serde_json::Map<String, Value>> {
    let (code, out, err) = p.cli(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    for line in out.lines().filter(|l| l.trim_start().starts_with('{')) {
        let at: Vec<usize> = keys.iter().map(|k| line.find(&format!("\"{k}\":")).expect(k)).collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{line}");
        assert_eq!(line.matches("\": ").count(), keys.len(), "{line}");
    }
    let rows: Value = serde_json::from_str(&out).unwrap();
    rows.as_array().unwrap().iter().map(|r| r.as_object().unwrap().clone()).collect()
}

#[test]
fn an_identification_study_recovers_the_device_within_its_intervals_and_compares_models() {
    let p = project(SPEC);
    let out = p.run_ok();
    assert!(out.contains("computed 4"), "{out}");
    let rows = json(&p, &["results", "rig-fit", "--format", "json"], &PARAMETER_KEYS);
    assert_eq!(rows.len(), 7, "{rows:?}");
    for (name, truth) in [("b", B), ("c", C), ("k", K), ("fc", FC)] {
        let row = rows.iter().find(|r| r["model"] == "Full" && r["parameter"] == name).unwrap();
        let (lo, hi) = (row["ci95_low"].as_f64().unwrap(), row["ci95_high"].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{name}: [{lo}, {hi}] misses {truth}: {row:?}");
        assert_eq!(row["identifiable"], true);
        let se = row["std_error"].as_f64().unwrap();
        assert!(((hi - lo) / (2.0 * se) - 1.96).abs() < 0.01, "{row:?}");
    }
    let keys = ["study", "model", "record", "residual_rms", "nrmse", "aic", "bic"];
    let fits = json(&p, &["results", "rig-fit", "--fits", "--format", "json"], &keys);
    assert_eq!(fits.len(), 6);
    for record in ["records/r1.csv", "records/r3.csv", "records/r6.csv"] {
        let of = |m: &str| fits.iter().find(|r| r["model"] == m && r["record"] == record).unwrap();
        let (full, without) = (of("Full"), of("Without friction"));
        // The noise is 2 N: the true model leaves it, the one without friction leaves more.
        let rms = full["residual_rms"].as_f64().unwrap();
        assert!((rms / 2.0 - 1.0).abs() < 0.1, "{record}: residual RMS {rms}");
        assert!(full["bic"].as_f64() < without["bic"].as_f64(), "{record}: {full:?} {without:?}");
    }
    let html = std::fs::read_to_string(p.path("reports/rig-fit.html")).unwrap();
    for text in
        ["Apparent inertance", "Fitted parameters", "Model comparison", "Residuals", "b_app = −Re(F/X)/ω²"]
    {
        assert!(html.contains(text), "the report lacks {text}");
    }
    // Not an identification: --fits is refused by name.
    let (code, _, err) = p.cli(&["results", "nothing", "--fits"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn a_changed_record_recomputes_and_an_unchanged_or_renamed_one_does_not() {
    let p = project(SPEC);
    assert!(p.run_ok().contains("computed 4, reused 0"));
    assert!(p.run_ok().contains("computed 0, reused 4"));
    // Renamed (and the spec pointing to it): the same bytes, the same fit.
    std::fs::rename(p.path("experiments/records/r6.csv"), p.path("experiments/records/six.csv")).unwrap();
    p.write("fit.yaml", &SPEC.replace("records/r6.csv", "records/six.csv"));
    assert!(p.run_ok().contains("computed 0, reused 4"));
    // One force value changed: every model fitted to that record again.
    let path = p.path("experiments/records/r1.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let line = text.lines().nth(100).unwrap().to_string();
    let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
    cells[2] = format!("{}", cells[2].parse::<f64>().unwrap() + 1.0);
    std::fs::write(&path, text.replacen(&line, &cells.join(","), 1)).unwrap();
    assert!(p.run_ok().contains("computed 4, reused 0"));
}

#[test]
fn one_frequency_cannot_tell_an_inertance_from_a_stiffness_and_says_so() {
    let spec = "name: one
study: identification
data: [records/r3.csv]
device:
  parallel: [ { inerter: fit, name: b }, { damper: fit, name: c }, { spring: fit, name: k }, { coulomb: { force: 20, smoothing: 0.001 } } ]
";
    let p = project(spec);
    p.run_ok();
    let rows = json(&p, &["results", "one", "--format", "json"], &PARAMETER_KEYS);
    let get = |name: &str| rows.iter().find(|r| r["parameter"] == name).unwrap().clone();
    for name in ["b", "k"] {
        let row = get(name);
        assert_eq!(row["identifiable"], false, "{row:?}");
        assert!(row["std_error"].is_null() && row["ci95_low"].is_null() && row["ci95_high"].is_null());
        assert_eq!(row["model"], "device");
    }
    let c = get("c");
    let (lo, hi) = (c["ci95_low"].as_f64().unwrap(), c["ci95_high"].as_f64().unwrap());
    assert!(c["identifiable"] == true && lo <= C && C <= hi, "{c:?}");
    let html = std::fs::read_to_string(p.path("reports/one.html")).unwrap();
    assert!(html.contains("not identifiable"));
}

#[test]
fn the_drive_frequency_and_apparent_inertance_of_a_sine_record_are_exact() {
    for f in [0.7, 1.0, 3.0, 6.3] {
        let mut rng = Noise(0);
        // Noise-free, the device linear (no friction): F/X = k - b w^2 + j c w.
        let r = record(f, 3.0, 0.0, &mut rng, true);
        let v = r.velocity.as_ref().unwrap();
        let force: Vec<f64> = r.force.iter().zip(v).map(|(f, v)| f - FC * (v / 1e-3).tanh()).collect();
        let found = drive_frequency(&r.time, &r.displacement).unwrap();
        assert!((found / f - 1.0).abs() < 1e-9, "{f} Hz found as {found}");
        let (b, c) = inertance_and_damping(&r.time, &r.displacement, &force, found);
        let w = 2.0 * PI * f;
        assert!((b / (B - K / (w * w)) - 1.0).abs() < 1e-6, "{f} Hz: b_app {b}");
        assert!((c / C - 1.0).abs() < 1e-6, "{f} Hz: c_app {c}");
    }
    // Less than a period: none.
    let mut rng = Noise(0);
    let short = record(1.0, 0.4, 0.0, &mut rng, false);
    assert_eq!(drive_frequency(&short.time, &short.displacement), None);
}

#[test]
fn bad_records_and_specs_are_located_errors_with_exit_code_2() {
    let p = project(SPEC);
    let good = std::fs::read_to_string(p.path("experiments/records/r3.csv")).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let with_line = |i: usize, text: &str| {
        let mut l = lines.clone();
        l[i] = text;
        l.join("\n") + "\n"
    };
    let cell = |i: usize, c: usize| lines[i].split(',').nth(c).unwrap().to_string();
    let short = {
        let mut rng = Noise(0);
        csv(&record(1.0, 0.4, 2.0, &mut rng, false))
    };
    let cases: Vec<(String, &str)> = vec![
        // Line 12 of the file is the tenth sample: its time set back.
        (with_line(11, &format!("0,{},{}", cell(11, 1), cell(11, 2))), "r3.csv:12: time 0 s does not rise"),
        (
            with_line(20, &format!("{},NaN,{}", cell(20, 0), cell(20, 2))),
            "r3.csv:21: displacement: NaN is not finite",
        ),
        (
            good.replacen("time,displacement,force", "time,force", 1)
                .lines()
                .map(|l| l.split(',').take(2).collect::<Vec<_>>().join(",") + "\n")
                .collect(),
            "r3.csv:2: no `displacement` column",
        ),
        (
            with_line(30, &format!("{},{},{}", cell(30, 0), 4.5, cell(30, 2))),
            "r3.csv:31: displacement 4.5 m is beyond the 1 m a rig travels: is it in millimetres?",
        ),
        (short, "less than one period of a drive"),
    ];
    for (text, wanted) in cases {
        p.write("records/r3.csv", &text);
        let (code, _, err) = p.cli(&["run"]);
        assert_eq!(code, 2, "{wanted}: {err}");
        assert!(err.contains("experiments/fit.yaml:3:") && err.contains("data.1: record records/"), "{err}");
        assert!(err.contains(wanted), "wanted {wanted}: {err}");
        assert!(!p.path("reports/rig-fit.html").exists());
    }
    p.write("records/r3.csv", &good);
    let specs = [
        (
            SPEC.replace("records/r6.csv", "records/missing.csv"),
            "data.2: record records/missing.csv: cannot be read",
        ),
        (
            SPEC.replace(
                "{ damper: fit, name: c }, { spring: fit, name: k } ]",
                "{ series: [ { spring: 1e5 }, { inerter: fit } ] } ]",
            ),
            "`series` has internal states",
        ),
        (SPEC.replace("bounds: [0, 10000]", "bounds: [10000, 0]"), "low 10000 must be below high 0"),
        (
            SPEC.replace(
                "{ inerter: fit, name: b }, { damper: fit, name: c }, { spring",
                "{ inerter: fit, name: b }, { damper: fit, name: b }, { spring",
            ),
            "a second parameter named `b`",
        ),
        (
            SPEC.replace("coulomb: { force: fit", "coulomb: { force: fitt"),
            "expected a number or `fit`, got \"fitt\"",
        ),
        (SPEC.replace("{ inerter: fit, name: b }\n", "{ inertor: fit, name: b }\n"), "unknown key `inertor`"),
        (SPEC.replace("models:", "device: { inerter: fit }\nmodels:"), "give `device` or `models`, not both"),
        (
            SPEC.replace(
                "fit, name: b }, { damper: fit, name: c }, { spring: fit, name: k } ]",
                "3, name: b }, { damper: 4, name: c } ]",
            ),
            "nothing to fit",
        ),
    ];
    for (spec, wanted) in specs {
        p.write("fit.yaml", &spec);
        let (code, _, err) = p.cli(&["run"]);
        assert_eq!(code, 2, "{wanted}: {err}");
        assert!(err.contains("experiments/fit.yaml:") && err.contains(wanted), "wanted {wanted}: {err}");
    }
}

/// The shipped rig study (`experiments/identification_rig.yaml`, its records in
/// `experiments/rig/`), as committed by `inerterlab snapshot rig-identification`; its fit
/// recovers the device the rig was given.
#[test]
fn the_shipped_rig_study_passes_check_against_its_committed_snapshot() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = std::fs::read_to_string(repo.join("experiments/identification_rig.yaml")).unwrap();
    let p = Project::with(&[("identification_rig.yaml", &spec)]);
    std::fs::create_dir_all(p.path("experiments/rig")).unwrap();
    for f in [1, 3, 6] {
        let name = format!("rig/rig-{f}hz.csv");
        std::fs::copy(repo.join("experiments").join(&name), p.path("experiments").join(&name)).unwrap();
    }
    p.run_ok();
    let file = "reports/rig-identification.numbers.json";
    std::fs::copy(repo.join(file), p.path(file)).unwrap();
    let (code, out, err) = p.cli(&["check"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("rig-identification: 109 numbers match"), "{out}");
    // The rig's device (the spec's comment): b 300 kg, c 150 N s/m, k 2000 N/m, Fc 20 N.
    let rows = json(&p, &["results", "rig-identification", "--format", "json"], &PARAMETER_KEYS);
    for (name, truth) in [("b", 300.0), ("c", 150.0), ("k", 2000.0), ("fc", 20.0)] {
        let row = rows
            .iter()
            .find(|r| r["model"] == "Inerter, damper, spring and friction" && r["parameter"] == name);
        let row = row.unwrap();
        let (lo, hi) = (row["ci95_low"].as_f64().unwrap(), row["ci95_high"].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{name}: {row:?}");
    }
    let html = std::fs::read_to_string(p.path("reports/rig-identification.html")).unwrap();
    assert!(html.contains("virtual-rig records") && html.contains("inerterlab rig --device"));
    // The rig's truth beside the estimates (`truth:` in the spec).
    assert!(html.contains("s truth"), "the report shows the rig's truth");
}

/// `truth:` (the device a rig's records were made with) shown beside the fit: the parameter
/// table's "Rig's truth" column holds its values ("-" where it has no such element), and the
/// apparent-inertance table its b_app and c_app, here against the closed forms of the
/// records' device: b − k/ω², and c plus the Coulomb friction's fundamental
/// (1/(πV)) ∫ Fc tanh(V cos φ / s) cos φ dφ over a period, by the midpoint rule. It keys
/// nothing: a changed truth refits nothing.
#[test]
fn the_rig_truth_is_shown_beside_the_estimates_and_keys_nothing() {
    let truth = "{parallel: [{inerter: 300}, {damper: 150}, {spring: 2000}, {coulomb: {force: 20, smoothing: 0.001}}]}";
    let p = project(&format!("{SPEC}truth: {truth}\n"));
    let (code, out, err) = p.cli(&["snapshot", "rig-fit"]);
    assert_eq!(code, 0, "{out}{err}");
    let numbers = |p: &Project| -> serde_json::Map<String, Value> {
        let text = std::fs::read_to_string(p.path("reports/rig-fit.numbers.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let shown = numbers(&p);
    let get = |n: &serde_json::Map<String, Value>, id: &str| -> String {
        n.get(id).and_then(Value::as_str).unwrap_or_else(|| panic!("no {id}: {:?}", n.keys())).to_string()
    };
    for (name, unit, value) in [("b", "kg", B), ("c", "N s/m", C), ("k", "N/m", K), ("fc", "N", FC)] {
        let at = get(&shown, &format!("rig-fit/parameters/Full/{name}/{unit}/Rig's truth"));
        assert_eq!(at.parse::<f64>().unwrap(), value, "{name}: {at}");
    }
    let amplitude = 0.005;
    for f in [1.0, 3.0, 6.0] {
        let w = 2.0 * PI * f;
        let speed = amplitude * w;
        let n = 20_000;
        let friction: f64 = (0..n)
            .map(|i| {
                let phi = 2.0 * PI * (i as f64 + 0.5) / n as f64;
                FC * (speed * phi.cos() / 1e-3).tanh() * phi.cos()
            })
            .sum::<f64>()
            * (2.0 * PI / n as f64)
            / (PI * speed);
        let id = |what: &str| format!("rig-fit/apparent-truth/records/r{f}.csv/{what}");
        let b: f64 = get(&shown, &id("b_app, rig's truth (kg)")).parse().unwrap();
        let c: f64 = get(&shown, &id("c_app, rig's truth (N s/m)")).parse().unwrap();
        let (b_true, c_true) = (B - K / (w * w), C + friction);
        // Four significant figures printed, the reading over the fitted samples (not whole periods).
        assert!((b / b_true - 1.0).abs() < 1e-3, "{f} Hz: b_app {b} against {b_true}");
        assert!((c / c_true - 1.0).abs() < 2e-3, "{f} Hz: c_app {c} against {c_true}");
    }
    let html = std::fs::read_to_string(p.path("reports/rig-fit.html")).unwrap();
    assert!(html.contains("Rig&#x27;s truth") || html.contains("Rig's truth"), "the column's title");
    // A truth without the friction: "-" where it has none; the fit not redone.
    let without = "{parallel: [{inerter: 300}, {damper: 150}, {spring: 2000}]}";
    p.write("fit.yaml", &format!("{SPEC}truth: {without}\n"));
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("computed 0,"), "{out}");
    let (code, out, err) = p.cli(&["snapshot", "rig-fit"]);
    assert_eq!(code, 0, "{out}{err}");
    let shown = numbers(&p);
    assert!(!shown.contains_key("rig-fit/parameters/Full/fc/N/Rig's truth"), "a dash is not a number");
    assert_eq!(get(&shown, "rig-fit/parameters/Full/b/kg/Rig's truth").parse::<f64>().unwrap(), B);
}
