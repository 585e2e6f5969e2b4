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
    let w = 2.0 * PI * f;
    let h = -K * B * w * w / (K - B * w * w);
    let time: Vec<f64> = (0..2001).map(|i| i as f64 / 1000.0).collect();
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
