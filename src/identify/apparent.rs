//! Apparent inertance and damping of a sine record, from its fundamental.
//!
//! Convention: x(t) = Re(X e^{jωt}), F(t) = Re(F e^{jωt}), F the force the device transmits
//! for a displacement x of its terminals. For an inerter b, damper c and spring k in
//! parallel, F / X = k − bω² + jcω; so the apparent inertance b_app = −Re(F/X)/ω² and the
//! apparent damping c_app = Im(F/X)/ω (a stiffness lowers b_app by k/ω², as the rig sees it).

use nalgebra::{Complex, Matrix3, Vector3};

/// A record's fundamental at `frequency` [Hz]: the complex amplitude Y of
/// y ≈ Re(Y e^{jωt}) + offset, fitted by least squares over the whole periods of the record
/// (the last, incomplete one left out).
pub fn fundamental(time: &[f64], y: &[f64], frequency: f64) -> Complex<f64> {
    sine_fit(time, y, frequency, whole_periods_end(time, frequency)).0
}

/// The end of the whole periods of `frequency` in a record that starts at `time[0]`.
fn whole_periods_end(time: &[f64], frequency: f64) -> f64 {
    let span = time[time.len() - 1] - time[0];
    let periods = (span * frequency).floor().max(1.0);
    time[0] + periods / frequency
}

/// The least-squares fit of y ≈ Re(Y e^{jωt}) + offset over the samples up to `end`: Y, and
/// the residual sum of squares.
fn sine_fit(time: &[f64], y: &[f64], frequency: f64, end: f64) -> (Complex<f64>, f64) {
    let w = 2.0 * std::f64::consts::PI * frequency;
    let span = time[time.len() - 1] - time[0];
    let within = || time.iter().zip(y).take_while(|(&t, _)| t <= end + 1e-12 * span);
    // Normal equations of [cos, sin, 1]: three unknowns, well conditioned over whole periods.
    let (mut m, mut r) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for (&t, &v) in within() {
        let row = Vector3::new((w * t).cos(), (w * t).sin(), 1.0);
        m += row * row.transpose();
        r += row * v;
    }
    let s = m.lu().solve(&r).unwrap_or_else(Vector3::zeros);
    let rss = within().map(|(&t, &v)| (v - s[0] * (w * t).cos() - s[1] * (w * t).sin() - s[2]).powi(2)).sum();
    // a cos + b sin = Re((a − jb) e^{jωt}).
    (Complex::new(s[0], -s[1]), rss)
}

/// (b_app [kg], c_app [N s/m]) of a sine record at `frequency` [Hz].
pub fn inertance_and_damping(time: &[f64], x: &[f64], force: &[f64], frequency: f64) -> (f64, f64) {
    let h = fundamental(time, force, frequency) / fundamental(time, x, frequency);
    let w = 2.0 * std::f64::consts::PI * frequency;
    (-h.re / (w * w), h.im / w)
}

/// The drive frequency [Hz] of a sine record: first from the crossings of its mean (their
/// times interpolated linearly; (crossings − 1) half-periods between the first and the last),
/// then refined to the frequency whose sine (and offset) fits the displacement best over the
/// whole periods of the first estimate (golden-section search for the least residual within
/// half a frequency bin, 1/(2 × span), about it): a pure sine's residual vanishes at its
/// frequency. `None` when the record holds less than one period (fewer than three crossings).
pub fn drive_frequency(time: &[f64], x: &[f64]) -> Option<f64> {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let crossings: Vec<f64> = (1..x.len())
        .filter(|&i| (x[i - 1] - mean) * (x[i] - mean) < 0.0)
        .map(|i| {
            let (a, b) = (x[i - 1] - mean, x[i] - mean);
            time[i - 1] + (time[i] - time[i - 1]) * a / (a - b)
        })
        .collect();
    if crossings.len() < 3 {
        return None;
    }
    let span = crossings[crossings.len() - 1] - crossings[0];
    let rough = (crossings.len() - 1) as f64 / (2.0 * span);
    let record_span = time[time.len() - 1] - time[0];
    if !(rough.is_finite() && rough * record_span >= 1.0) {
        return None;
    }
    let end = whole_periods_end(time, rough);
    let closeness = |f: f64| -sine_fit(time, x, f, end).1;
    let half_bin = 0.5 / record_span;
    let (mut lo, mut hi) = ((rough - half_bin).max(0.5 * rough), rough + half_bin);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut pa, mut pb) = (closeness(a), closeness(b));
    while hi - lo > 1e-12 * rough {
        if pa > pb {
            hi = b;
            (b, pb) = (a, pa);
            a = hi - g * (hi - lo);
            pa = closeness(a);
        } else {
            lo = a;
            (a, pa) = (b, pb);
            b = lo + g * (hi - lo);
            pb = closeness(b);
        }
    }
    Some(0.5 * (lo + hi))
}
