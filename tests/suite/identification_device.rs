//! Devices fitted by simulation (`identify::device`): the paper's variable inerter, Dahl and
//! Bouc-Wen friction, each on records made here by an independent computation, not the tool's
//! device model: the variable inerter's b(ω) from Eqs 2-8 written out below, the hysteretic
//! forces by a classical Runge-Kutta integration in time of their published equations
//! (Dahl 1968: dF/dt = σ v (1 − (F/Fc) sgn v); Bouc-Wen: dz/dt = A v − β|v||z|^{n−1}z − γ v|z|^n),
//! at twenty steps a sample, from rest two periods before the record starts (so the record is
//! in the test's steady state).

use super::identification::Noise;
use super::identification_study::{csv, json, PARAMETER_KEYS};
use crate::support::Project;
use inerterlab::identify::apparent::inertance_and_damping;
use inerterlab::identify::Record;
use inerterlab::model::describing::device_describing;
use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::variable_inerter::VariableInerter;
use std::f64::consts::PI;

/// Eqs 2-8 by hand for a flywheel of density `rho`, spring `k` and Table 2's geometry:
/// b(ω) = (2π/p)² [J_disc − n J_slot + n m (t²/10 + (r0 + e)²)], e from Eq 7 held to Eq 8's
/// stop e_max = L − t/2.
fn table2_inertance(rho: f64, k: f64, omega: f64) -> f64 {
    let (d_o, d_i, a, l, t, p, n): (f64, f64, f64, f64, f64, f64, f64) =
        (0.15, 0.02, 0.005, 0.05, 0.04, 0.025, 4.0);
    let m = rho * PI * t * t * t / 6.0;
    let r0 = d_i / 2.0 + a + t / 2.0;
    let e_max = l - t / 2.0;
    let denominator = k - m * omega * omega;
    let e = if denominator <= 0.0 { e_max } else { (m * omega * omega * r0 / denominator).min(e_max) };
    let disc = rho * PI * t * (d_o.powi(4) - d_i.powi(4)) / 32.0;
    let slot = rho * l * t * t * ((l * l + t * t) / 12.0 + (d_i / 2.0 + a + l / 2.0).powi(2));
    let slider = m * (t * t / 10.0 + (r0 + e).powi(2));
    (2.0 * PI / p).powi(2) * (disc - n * slot + n * slider)
}

/// The apparent inertance of F = b(ω_f) a under x = X sin θ, by hand: with a = −Xω² sin θ,
/// b_app = Im(F₁)/(Xω²) = (1/π) ∫ b(2π|v|/p) sin²θ dθ over a period (midpoint rule, 200,000
/// points).
fn table2_apparent(rho: f64, k: f64, amplitude: f64, frequency: f64) -> f64 {
    let w = 2.0 * PI * frequency;
    let n = 200_000;
    let sum: f64 = (0..n)
        .map(|i| {
            let theta = 2.0 * PI * (i as f64 + 0.5) / n as f64;
            let speed = 2.0 * PI * (amplitude * w * theta.cos()).abs() / 0.025;
            table2_inertance(rho, k, speed) * theta.sin().powi(2)
        })
        .sum();
    sum * (2.0 * PI / n as f64) / PI
}

/// A sine record at `f` Hz, 2 kHz, `seconds` long, of the force `force(x, v, a)` plus `noise` N.
fn sine(
    f: f64,
    amplitude: f64,
    seconds: f64,
    noise: f64,
    rng: &mut Noise,
    force: impl Fn(f64, f64, f64) -> f64,
) -> Record {
    let w = 2.0 * PI * f;
    let n = (seconds * 2000.0) as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / 2000.0).collect();
    let x: Vec<f64> = time.iter().map(|t| amplitude * (w * t).sin()).collect();
    let force = time
        .iter()
        .map(|t| {
            let (x, v, a) = (
                amplitude * (w * t).sin(),
                amplitude * w * (w * t).cos(),
                -amplitude * w * w * (w * t).sin(),
            );
            force(x, v, a) + noise * rng.normal()
        })
        .collect();
    Record { time, displacement: x, force, velocity: None, acceleration: None }
}

/// A hysteretic state under x = X sin(ωt), at each sample of a 2 kHz record: RK4 in time on
/// `rate(state, v)`, twenty steps a sample, from rest two periods before t = 0.
fn hysteretic(f: f64, amplitude: f64, seconds: f64, rate: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let w = 2.0 * PI * f;
    let v = |t: f64| amplitude * w * (w * t).cos();
    let h = 1.0 / 2000.0 / 20.0;
    let warm = (2.0 / f * 2000.0 * 20.0).round() as i64;
    let samples = (seconds * 2000.0) as i64 + 1;
    let mut s = 0.0;
    let mut out = Vec::new();
    for step in -warm..samples * 20 {
        if step >= 0 && step % 20 == 0 {
            out.push(s);
        }
        let t = step as f64 * h;
        let k1 = rate(s, v(t));
        let k2 = rate(s + 0.5 * h * k1, v(t + 0.5 * h));
        let k3 = rate(s + 0.5 * h * k2, v(t + 0.5 * h));
        let k4 = rate(s + h * k3, v(t + h));
        s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    out.truncate(samples as usize);
    out
}

pub fn project(spec: &str, records: &[(f64, Record)]) -> Project {
    let p = Project::with(&[("fit.yaml", spec)]);
    std::fs::create_dir_all(p.path("experiments/records")).unwrap();
    for (f, r) in records {
        p.write(&format!("records/r{f}.csv"), &csv(r));
    }
    p
}

pub fn row<'a>(
    rows: &'a [serde_json::Map<String, serde_json::Value>],
    model: &str,
    name: &str,
) -> &'a serde_json::Map<String, serde_json::Value> {
    rows.iter()
        .find(|r| r["model"] == model && r["parameter"] == name)
        .unwrap_or_else(|| panic!("no {model}/{name}: {rows:?}"))
}

pub fn within(rows: &[serde_json::Map<String, serde_json::Value>], model: &str, name: &str, truth: f64) {
    let r = row(rows, model, name);
    assert_eq!(r["identifiable"], true, "{r:?}");
    let (lo, hi) = (r["ci95_low"].as_f64().unwrap(), r["ci95_high"].as_f64().unwrap());
    assert!(lo <= truth && truth <= hi, "{model}/{name}: [{lo}, {hi}] misses {truth}");
}

/// The paper's b(ω) by hand agrees with the tool's flywheel (Table 2), so the by-hand
/// describing function below is a check of the rig and the fundamental, not of a formula
/// copied from the tool.
#[test]
fn eqs_2_to_8_by_hand_are_the_flywheels_inertance() {
    for omega in [0.0, 20.0, 50.0, 70.0, 80.0, 200.0] {
        let (ours, theirs) =
            (table2_inertance(2700.0, 1030.0, omega), FlywheelDesign::TABLE2.inertance(omega));
        assert!((ours / theirs - 1.0).abs() < 1e-12, "{omega} rad/s: {ours} against {theirs}");
    }
}

/// Must show (issue 31): a variable inerter's apparent inertance, from a noise-free virtual-rig
/// sine record, is the describing function at the record's amplitude and frequency, both the
/// tool's (`device_describing`, what the report draws as the paper's prediction) and the one
/// by hand. Tolerance 1e-4 of b: b(|v|) has a corner where the sliders reach their stop, so
/// the force's harmonics fall as 1/k² and the record's 1,000 or 500 samples a period alias
/// them into its fundamental by about 1e-6 of it; 4,096 points a period leave the tool's
/// describing function within 1e-5; the 1e-4 is the margin over both.
#[test]
fn a_variable_inerters_apparent_inertance_is_its_describing_function() {
    let p = Project::with(&[]);
    let out = p.path("rig");
    for (amplitude, f) in [(0.01, 2.0), (0.01, 4.0), (0.004, 4.0)] {
        let (code, _, err) = p.oneshot_within(
            &[
                "rig",
                "--device",
                "{variable_inerter: {flywheel: table2}}",
                "--frequency",
                &f.to_string(),
                "--amplitude",
                &amplitude.to_string(),
                "--duration",
                "2",
                "--sample-rate",
                "2000",
                "--noise",
                "0",
                "--seed",
                "1",
                "--output",
                out.to_str().unwrap(),
            ],
            std::time::Duration::from_secs(60),
        );
        assert_eq!(code, 0, "{err}");
        let record = inerterlab::identify::read_record(&out.join(format!("rig-{f}hz.csv"))).unwrap();
        let (b_app, c_app) = inertance_and_damping(&record.time, &record.displacement, &record.force, f);
        let (tool, tool_c) =
            device_describing(&VariableInerter::paper(FlywheelDesign::TABLE2), amplitude, f).unwrap();
        let hand = table2_apparent(2700.0, 1030.0, amplitude, f);
        let (rest, stop) = FlywheelDesign::TABLE2.inertance_range();
        assert!(rest < b_app && b_app < stop, "{b_app} outside [{rest}, {stop}]");
        for (what, expected) in [("by hand", hand), ("the tool's describing function", tool)] {
            assert!(
                (b_app / expected - 1.0).abs() < 1e-4,
                "{amplitude} m, {f} Hz: b_app {b_app} against {what} {expected}"
            );
        }
        // The quasi-static inertance stores and returns energy: no apparent damping.
        assert!(
            c_app.abs() < 1e-4 * b_app * 2.0 * PI * f && tool_c.abs() < 1e-9 * tool,
            "c_app {c_app}, {tool_c}"
        );
    }
}

/// A variable inerter whose spring and density are fitted, from records made by Eqs 2-8 by hand
/// (spring 1500 N/m, density 2700 kg/m³; the fit starts from Table 2's 1030 N/m and 2500): both
/// within their intervals; and the report draws the paper's prediction beside the measured
/// apparent inertance.
#[test]
fn a_variable_inerters_flywheel_is_recovered_within_its_intervals() {
    let spec = "name: vi-fit
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
models:
  Variable inerter:
    variable_inerter:
      flywheel: { preset: table2, spring_constant: fit, density: { fit: { initial: 2500 } } }
  Constant inerter:
    inerter: fit
";
    let mut rng = Noise(3);
    let records: Vec<(f64, Record)> = [1.0, 3.0, 6.0]
        .iter()
        .map(|&f| {
            let force =
                |_x: f64, v: f64, a: f64| table2_inertance(2700.0, 1500.0, 2.0 * PI * v.abs() / 0.025) * a;
            (f, sine(f, 0.01, 2.0, 2.0, &mut rng, force))
        })
        .collect();
    let p = project(spec, &records);
    p.run_ok();
    let rows = json(&p, &["results", "vi-fit", "--format", "json"], &PARAMETER_KEYS);
    within(&rows, "Variable inerter", "spring_constant", 1500.0);
    within(&rows, "Variable inerter", "density", 2700.0);
    let html = std::fs::read_to_string(p.path("reports/vi-fit.html")).unwrap();
    assert!(html.contains("Eqs 2-8 (the paper), flywheel as given"), "no paper prediction drawn");
}

/// Dahl friction beside an inerter: σ = 2e5 N/m, Fc = 20 N, b = 300 kg, from records of the
/// test's RK4 integration of Dahl's equation in time.
#[test]
fn dahl_friction_is_recovered_within_its_intervals() {
    let (sigma, fc, b) = (2.0e5, 20.0, 300.0);
    let spec = "name: dahl-fit
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
models:
  Dahl:
    parallel: [ { inerter: fit, name: b }, { dahl: { stiffness: fit, force: fit } } ]
  Coulomb:
    parallel: [ { inerter: fit, name: b }, { coulomb: fit } ]
";
    let mut rng = Noise(4);
    let records: Vec<(f64, Record)> = [1.0, 3.0, 6.0]
        .iter()
        .map(|&f| {
            let state = hysteretic(f, 0.005, 2.0, |s, v| sigma * v * (1.0 - s / fc * v.signum()));
            let mut r = sine(f, 0.005, 2.0, 2.0, &mut rng, |_, _, a| b * a);
            for (force, s) in r.force.iter_mut().zip(&state) {
                *force += s;
            }
            (f, r)
        })
        .collect();
    let p = project(spec, &records);
    p.run_ok();
    let rows = json(&p, &["results", "dahl-fit", "--format", "json"], &PARAMETER_KEYS);
    within(&rows, "Dahl", "b", b);
    within(&rows, "Dahl", "dahl_stiffness", sigma);
    within(&rows, "Dahl", "dahl_force", fc);
}

/// Bouc-Wen hysteresis (k = 4e4 N/m, A = 1, β = 600 m⁻¹, γ = 200 m⁻¹, n = 1: a loop of about
/// 50 N) beside an inerter, from the test's RK4 in time: with A held, k, β and γ are recovered
/// within their intervals; with A fitted too, k and A scale together (z → λz) and both are said
/// to be not identifiable.
#[test]
fn bouc_wen_hysteresis_is_recovered_and_its_scale_is_said_to_be_unidentifiable() {
    let (k, beta, gamma, b) = (4.0e4, 600.0, 200.0, 300.0);
    let spec = "name: bw-fit
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
models:
  Bouc-Wen:
    parallel:
      - { inerter: fit, name: b }
      - { bouc_wen: { stiffness: fit, beta: fit, gamma: { fit: { initial: 100 } } }, name: bw }
  Bouc-Wen with A:
    parallel:
      - { inerter: fit, name: b }
      - { bouc_wen: { stiffness: fit, a: fit, beta: fit, gamma: { fit: { initial: 100 } } }, name: bw }
";
    let mut rng = Noise(5);
    let records: Vec<(f64, Record)> = [1.0, 3.0, 6.0]
        .iter()
        .map(|&f| {
            let z = hysteretic(f, 0.005, 2.0, |z, v| v - beta * v.abs() * z - gamma * v * z.abs());
            let mut r = sine(f, 0.005, 2.0, 2.0, &mut rng, |_, _, a| b * a);
            for (force, z) in r.force.iter_mut().zip(&z) {
                *force += k * z;
            }
            (f, r)
        })
        .collect();
    let p = project(spec, &records);
    p.run_ok();
    let rows = json(&p, &["results", "bw-fit", "--format", "json"], &PARAMETER_KEYS);
    within(&rows, "Bouc-Wen", "b", b);
    within(&rows, "Bouc-Wen", "bw_stiffness", k);
    within(&rows, "Bouc-Wen", "bw_beta", beta);
    within(&rows, "Bouc-Wen", "bw_gamma", gamma);
    for name in ["bw_stiffness", "bw_a"] {
        let r = row(&rows, "Bouc-Wen with A", name);
        assert_eq!(r["identifiable"], false, "{r:?}");
        assert!(r["ci95_low"].is_null(), "{r:?}");
    }
    let html = std::fs::read_to_string(p.path("reports/bw-fit.html")).unwrap();
    assert!(html.contains("not identifiable"));
}

/// Issue 31: a candidate whose start cannot be formed is a failed candidate, reported as such,
/// the others fitted and the run's exit code 0. Records of an inerter with a negative
/// stiffness (b_app = b + |k|/ω², falling with frequency) give the series model's start line
/// 1/b_app = 1/b − ω²/k a rising slope: no positive series k.
#[test]
fn a_series_start_that_cannot_be_formed_is_a_failed_candidate_not_a_failed_run() {
    let spec = "name: failing
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
models:
  Series:
    series: [ { spring: fit, name: k }, { inerter: fit, name: b } ]
  Parallel:
    parallel: [ { spring: fit, name: k }, { inerter: fit, name: b } ]
";
    let mut rng = Noise(6);
    let records: Vec<(f64, Record)> = [1.0, 3.0, 6.0]
        .iter()
        .map(|&f| (f, sine(f, 0.005, 2.0, 2.0, &mut rng, |x, _, a| 300.0 * a - 2000.0 * x)))
        .collect();
    let p = project(spec, &records);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}\n{err}");
    // The report's warning, on the terminal too.
    assert!(
        err.contains(
            "warning: failing: model `Series` was not fitted: its starting values could not be formed"
        ),
        "{err}"
    );
    let rows = json(&p, &["results", "failing", "--format", "json"], &PARAMETER_KEYS);
    assert!(rows.iter().all(|r| r["model"] == "Parallel") && rows.len() == 2, "{rows:?}");
    // The purpose here is the failure beside a fit: the fit within 4 standard errors (a miss
    // one time in 16,000), not its 95 % interval's coverage, which the coverage tests check.
    for (name, truth) in [("b", 300.0), ("k", -2000.0)] {
        let r = row(&rows, "Parallel", name);
        let z = (r["estimate"].as_f64().unwrap() - truth) / r["std_error"].as_f64().unwrap();
        assert!(z.abs() < 4.0, "{name}: {z} standard errors from {truth}");
    }
    let keys = ["study", "model", "record", "residual_rms", "nrmse", "aic", "bic"];
    let fits = json(&p, &["results", "failing", "--fits", "--format", "json"], &keys);
    assert!(fits.iter().all(|r| r["model"] == "Parallel") && fits.len() == 3, "{fits:?}");
    let html = std::fs::read_to_string(p.path("reports/failing.html")).unwrap();
    assert!(
        html.contains("Series: not fitted: its starting values could not be formed"),
        "the parameter table's note"
    );
    assert!(html.contains("was not fitted"), "the study's warning");
}
