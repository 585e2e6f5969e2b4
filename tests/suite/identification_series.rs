//! An inerter with a series parasitic spring (`identify::series`), a device with an internal
//! state, fitted by Levenberg-Marquardt with the device simulated under the measured
//! displacement; its records written here by the closed-form steady state of the series
//! spring-inerter under a sine (its dynamic stiffness H = −k b ω² / (k − b ω²), so F = H x
//! and the node y = x − F/k), not by the tool's simulation.

use super::identification::Noise;
use inerterlab::identify::series::{fit_series, simulate};
use inerterlab::identify::Record;
use std::f64::consts::PI;

const K: f64 = 1.0e6;
const B: f64 = 300.0;
const AMPLITUDE: f64 = 0.005;

/// The steady-state record at `f` Hz, 1 kHz, 2 s, `noise` N on the force; and the node's
/// state (y, ẏ) at t = 0.
fn steady(f: f64, noise: f64, rng: &mut Noise) -> (Record, (f64, f64)) {
    steady_at(f, 1000.0, 2000, noise, rng)
}

/// The same at `rate` Hz, `samples` intervals long.
fn steady_at(f: f64, rate: f64, samples: usize, noise: f64, rng: &mut Noise) -> (Record, (f64, f64)) {
    let w = 2.0 * PI * f;
    let h = -K * B * w * w / (K - B * w * w);
    let time: Vec<f64> = (0..=samples).map(|i| i as f64 / rate).collect();
    let x: Vec<f64> = time.iter().map(|t| AMPLITUDE * (w * t).sin()).collect();
    let force = x.iter().map(|x| h * x + noise * rng.normal()).collect();
    let node = (0.0, AMPLITUDE * w * (1.0 - h / K));
    (Record { time, displacement: x, force, velocity: None, acceleration: None }, node)
}

#[test]
fn the_simulated_series_device_reproduces_its_closed_form_steady_state() {
    let mut rng = Noise(0);
    for f in [1.0, 3.0, 6.0] {
        let (r, (y0, u0)) = steady(f, 0.0, &mut rng);
        let simulated = simulate(&r, K, B, y0, u0);
        let peak = r.force.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = r.force.iter().zip(&simulated).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // RK4 at 1 kHz, cubic mid-points: an error of order (h w_n)^4 of the force.
        assert!(worst < 1e-5 * peak, "{f} Hz: {worst} N of {peak} N");
    }
}

#[test]
fn an_inerter_with_a_series_spring_is_recovered_within_its_intervals() {
    let mut rng = Noise(5);
    let frequencies = [1.0, 3.0, 6.0];
    let (records, nodes): (Vec<Record>, Vec<(f64, f64)>) =
        frequencies.iter().map(|&f| steady(f, 2.0, &mut rng)).unzip();
    let fit = fit_series(&records, &frequencies).unwrap();
    assert!(fit.converged, "{}", fit.termination);
    let mut truth = vec![K, B];
    for (y0, u0) in nodes {
        truth.extend([y0, u0]);
    }
    for (e, t) in fit.estimates.iter().zip(truth) {
        let (lo, hi) = e.ci95.unwrap_or_else(|| panic!("{} not identifiable ({})", e.name, e.inflation));
        assert!(lo <= t && t <= hi, "{}: {} [{lo}, {hi}] misses {t}", e.name, e.estimate);
    }
    for rms in &fit.residual_rms {
        assert!((rms / 2.0 - 1.0).abs() < 0.1, "residual RMS {rms} against the 2 N noise");
    }
}

/// `study: identification` with a `series` model, beside a parallel one, on records of the
/// series device: the series model recovers k and b within their intervals and wins on BIC.
#[test]
fn a_series_model_in_an_identification_study_is_fitted_and_preferred() {
    let spec = "name: series-fit
study: identification
data: [r1.csv, r3.csv, r6.csv]
models:
  Series spring and inerter:
    series: [ { spring: fit, name: k }, { inerter: { fit: { initial: 100 } }, name: b } ]
  Parallel spring and inerter:
    parallel: [ { spring: fit, name: k }, { inerter: fit, name: b } ]
";
    let p = crate::support::Project::with(&[("series.yaml", spec)]);
    let mut rng = Noise(9);
    for f in [1.0, 3.0, 6.0] {
        let (r, _) = steady(f, 2.0, &mut rng);
        let mut text = String::from("time,displacement,force\n");
        for i in 0..r.time.len() {
            text.push_str(&format!("{},{},{}\n", r.time[i], r.displacement[i], r.force[i]));
        }
        p.write(&format!("r{f}.csv"), &text);
    }
    p.run_ok();
    let (code, out, err) = p.cli(&["results", "series-fit", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = rows.as_array().unwrap();
    // The spec's free parameters only (the initial states are the fit's, not rows).
    assert_eq!(rows.len(), 4, "{out}");
    for (name, truth) in [("k", K), ("b", B)] {
        let row = rows
            .iter()
            .find(|r| r["model"] == "Series spring and inerter" && r["parameter"] == name)
            .unwrap();
        let (lo, hi) = (row["ci95_low"].as_f64().unwrap(), row["ci95_high"].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{name}: {row}");
    }
    let (code, out, err) = p.cli(&["results", "series-fit", "--fits", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let fits: serde_json::Value = serde_json::from_str(&out).unwrap();
    let bic = |model: &str| -> f64 {
        fits.as_array()
            .unwrap()
            .iter()
            .filter(|r| r["model"] == model)
            .map(|r| r["bic"].as_f64().unwrap())
            .sum()
    };
    assert!(bic("Series spring and inerter") < bic("Parallel spring and inerter") - 10.0, "{out}");
    let html = std::fs::read_to_string(p.path("reports/series-fit.html")).unwrap();
    assert!(html.contains("series(spring k = fit"), "the inputs name the series model");
    assert!(
        html.contains("fitted by Levenberg-Marquardt") && html.contains("converged after"),
        "how it converged"
    );
    // One record cannot start the fit: refused at the spec.
    p.write("series.yaml", &spec.replace("[r1.csv, r3.csv, r6.csv]", "[r3.csv]"));
    let (code, _, err) = p.cli(&["run"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("needs records at two drive frequencies"), "{err}");
}

/// Issue 31: the series fit's 95 % intervals of k and b cover the truth about 95 times in 100.
/// 200 seeds of three short records (1, 3 and 6 Hz, 500 Hz for 1 s, 20 N of noise: the
/// simulation's error at that step, about 1e-4 of the force, stays under a tenth of a standard
/// error); each interval covers with probability 0.95, so each count of 200 is binomial (mean
/// 190, standard deviation 3.1): within 3 deviations, 181 to 199. Also the estimates' spread
/// over the seeds against their reported standard errors (within 20 %, the spread of 200
/// normal draws' deviation being 5 %).
#[test]
fn the_series_fits_intervals_cover_the_truth_95_times_in_100() {
    let frequencies = [1.0, 3.0, 6.0];
    let mut covered = [0usize; 2];
    let mut z2 = [0.0f64; 2];
    for seed in 0..200u64 {
        let mut rng = Noise(1000 + seed);
        let records: Vec<Record> =
            frequencies.iter().map(|&f| steady_at(f, 500.0, 500, 20.0, &mut rng).0).collect();
        let fit = fit_series(&records, &frequencies).unwrap();
        for (c, truth) in [K, B].into_iter().enumerate() {
            let e = &fit.estimates[c];
            let (lo, hi) = e.ci95.unwrap();
            covered[c] += usize::from(lo <= truth && truth <= hi);
            z2[c] += ((e.estimate - truth) / e.std_error.unwrap()).powi(2);
        }
    }
    for (c, name) in ["k", "b"].iter().enumerate() {
        assert!((181..=199).contains(&covered[c]), "{name}: covered {} times of 200", covered[c]);
        let spread = (z2[c] / 200.0).sqrt();
        assert!((spread - 1.0).abs() < 0.2, "{name}: the errors spread {spread} standard errors");
    }
}
