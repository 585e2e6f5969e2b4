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
    let w = 2.0 * std::f64::consts::PI * frequency;
    let span = time[time.len() - 1] - time[0];
    let periods = (span * frequency).floor().max(1.0);
    let end = time[0] + periods / frequency;
    // Normal equations of [cos, sin, 1]: three unknowns, well conditioned over whole periods.
    let (mut m, mut r) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for (&t, &v) in time.iter().zip(y).take_while(|(&t, _)| t <= end + 1e-12 * span) {
        let row = Vector3::new((w * t).cos(), (w * t).sin(), 1.0);
        m += row * row.transpose();
        r += row * v;
    }
    let s = m.lu().solve(&r).unwrap_or_else(Vector3::zeros);
    // a cos + b sin = Re((a − jb) e^{jωt}).
    Complex::new(s[0], -s[1])
}

/// (b_app [kg], c_app [N s/m]) of a sine record at `frequency` [Hz].
pub fn inertance_and_damping(time: &[f64], x: &[f64], force: &[f64], frequency: f64) -> (f64, f64) {
    let h = fundamental(time, force, frequency) / fundamental(time, x, frequency);
    let w = 2.0 * std::f64::consts::PI * frequency;
    (-h.re / (w * w), h.im / w)
}
