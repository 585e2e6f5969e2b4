//! An inerter with a series parasitic spring (the compliance of its screw, nut and mounts),
//! fitted by non-linear least squares with the device simulated under the measured
//! displacement: a device with an internal state, whose force is not linear in its parameters.
//!
//! The spring k joins the driven terminal (displacement x) to a node y, the inerter b the node
//! to the fixed terminal: F = k (x − y) = b ÿ. The node's state (y, ẏ) is integrated over each
//! record by the classical Runge-Kutta scheme at the sample interval, x between samples by the
//! four-point (cubic) interpolation of its samples (an error of order h⁴, as the scheme's).
//! Undamped, a free oscillation at √(k/b) never dies out, so a record cannot be assumed to start
//! at rest or in steady state: each record's initial y and ẏ are parameters too.
//!
//! Fitted by [`least_squares`](super::nonlinear::least_squares) (Levenberg-Marquardt), started
//! from the closed form of the apparent inertances (1/b_app = 1/b − ω²/k for this device, a line
//! in ω² through the records' fundamentals).

use super::apparent::{fundamental, inertance_and_damping};
pub use super::nonlinear::{
    least_squares, NonlinearError as SeriesError, NonlinearEstimate, NonlinearFit as SeriesFit,
};
use super::records::Record;

/// The force of the series spring-inerter under `record`'s displacement, from the node's state
/// (y0, u0) at the first sample.
pub fn simulate(record: &Record, k: f64, b: f64, y0: f64, u0: f64) -> Vec<f64> {
    let x = &record.displacement;
    let n = x.len();
    let h = record.interval();
    // x halfway between samples i and i + 1: cubic through four samples, quadratic at the ends.
    let mid = |i: usize| -> f64 {
        if i >= 1 && i + 2 < n {
            (-x[i - 1] + 9.0 * x[i] + 9.0 * x[i + 1] - x[i + 2]) / 16.0
        } else if i + 2 < n {
            (3.0 * x[i] + 6.0 * x[i + 1] - x[i + 2]) / 8.0
        } else {
            (-x[i - 1] + 6.0 * x[i] + 3.0 * x[i + 1]) / 8.0
        }
    };
    let w2 = k / b;
    let accel = |xd: f64, y: f64| w2 * (xd - y);
    let (mut y, mut u) = (y0, u0);
    let mut force = Vec::with_capacity(n);
    force.push(k * (x[0] - y));
    for i in 0..n - 1 {
        let xm = mid(i);
        let (k1y, k1u) = (u, accel(x[i], y));
        let (k2y, k2u) = (u + 0.5 * h * k1u, accel(xm, y + 0.5 * h * k1y));
        let (k3y, k3u) = (u + 0.5 * h * k2u, accel(xm, y + 0.5 * h * k2y));
        let (k4y, k4u) = (u + h * k3u, accel(x[i + 1], y + h * k3y));
        y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        force.push(k * (x[i + 1] - y));
    }
    force
}

/// The start: k and b from the records' apparent inertances at their drive frequencies
/// (`frequencies` [Hz]), 1/b_app = 1/b − ω²/k fitted as a line in ω²; each record's node state
/// from the steady state, y = x − F/k (the fundamentals of x and F at the first sample).
fn start(records: &[Record], frequencies: &[f64]) -> Result<Vec<f64>, SeriesError> {
    if records.len() < 2 {
        return Err(SeriesError::Start("two records at different frequencies are needed".into()));
    }
    let points: Vec<(f64, f64)> = records
        .iter()
        .zip(frequencies)
        .map(|(r, &f)| {
            let w = 2.0 * std::f64::consts::PI * f;
            let (b_app, _) = inertance_and_damping(&r.time, &r.displacement, &r.force, f);
            (w * w, 1.0 / b_app)
        })
        .collect();
    let n = points.len() as f64;
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let (b, k) = (1.0 / (my - slope * mx), -1.0 / slope);
    if !(b > 0.0 && k > 0.0 && b.is_finite() && k.is_finite()) {
        return Err(SeriesError::Start(format!(
            "b = {b} kg, k = {k} N/m from 1/b_app against ω²: the records do not look like a series spring and inerter"
        )));
    }
    let mut theta = vec![k, b];
    for (r, &f) in records.iter().zip(frequencies) {
        let w = 2.0 * std::f64::consts::PI * f;
        let (xf, ff) = (fundamental(&r.time, &r.displacement, f), fundamental(&r.time, &r.force, f));
        let y = xf - ff / k;
        let phase = nalgebra::Complex::new(0.0, w * r.time[0]).exp();
        theta.push((y * phase).re);
        theta.push((y * nalgebra::Complex::new(0.0, w) * phase).re);
    }
    Ok(theta)
}

/// Fits k and b (and each record's initial node state) to `records`, sine tests at
/// `frequencies` [Hz].
pub fn fit_series(records: &[Record], frequencies: &[f64]) -> Result<SeriesFit, SeriesError> {
    let theta0 = start(records, frequencies)?;
    let mut scale = vec![theta0[0], theta0[1]];
    for (r, &f) in records.iter().zip(frequencies) {
        let amplitude = r.displacement.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-9);
        scale.push(amplitude);
        scale.push(amplitude * 2.0 * std::f64::consts::PI * f);
    }
    let mut names = vec!["k".to_string(), "b".to_string()];
    for r in 0..records.len() {
        names.push(format!("y0.{}", r + 1));
        names.push(format!("v0.{}", r + 1));
    }
    let measured: Vec<&[f64]> = records.iter().map(|r| r.force.as_slice()).collect();
    let simulated = |theta: &[f64]| -> Option<Vec<Vec<f64>>> {
        Some(
            records
                .iter()
                .enumerate()
                .map(|(r, record)| simulate(record, theta[0], theta[1], theta[2 + 2 * r], theta[3 + 2 * r]))
                .collect(),
        )
    };
    least_squares(&measured, &simulated, theta0, scale, names)
}
