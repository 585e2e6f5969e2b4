//! Ride comfort after ISO 2631-1:1997 (mechanical vibration and shock, whole-body vibration):
//! the Wk frequency weighting of vertical acceleration (Annex A), its application to a sampled
//! series, and the comfort reactions of Annex C.
//!
//! Wk is the product of four filters (Annex A, parameters of Table A.2, as ISO 8041 lists them):
//!
//! ```text
//! band-limiting high-pass  H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)           f1 = 0.4 Hz,  Q1 = 1/sqrt 2
//! band-limiting low-pass   H_l = w2^2 / (s^2 + w2 s / Q2 + w2^2)          f2 = 100 Hz,  Q2 = 1/sqrt 2
//! a-v transition           H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)   f3 = f4 = 12.5 Hz, Q4 = 0.63
//! upward step              H_s = (s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2)
//!                                                              f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91
//! ```
//!
//! with w = 2 pi f ([`wk_response`], [`wk_gain`]: the one home of the formula).
//!
//! A sampled acceleration is weighted by an exact discretisation of that 8th-order filter, not
//! by extra states in the car's ODE (the car's state stays as it is, and the weighting applies
//! to any series, a measured one too). Its eight poles are distinct (four complex pairs), so
//! H(s) = sum_i r_i / (s - p_i) with residues r_i = N(p_i) / prod_{j != i} (p_i - p_j); each
//! first-order mode x_i' = p_i x_i + u is advanced over a sample interval h exactly for an input
//! linear between samples (first-order hold): x_{k+1} = e^{p h} x_k + G0 u_k + G1 (u_{k+1} - u_k),
//! G0 = (e^{p h} - 1) / p, G1 = (e^{p h} - 1 - p h) / (p^2 h). The result is exact for a
//! piecewise-linear input; for a smooth one the error is that of linear interpolation between
//! samples (below 0.2 % in amplitude up to f_s / 50). The filter starts from rest at t = 0.

use super::spectral::Complex;
use std::f64::consts::{PI, SQRT_2};

type C = Complex;

/// The parameters of Wk (ISO 2631-1 Table A.2): (f [Hz], Q) of each second-order part.
const HIGH_PASS: (f64, f64) = (0.4, 1.0 / SQRT_2);
const LOW_PASS: (f64, f64) = (100.0, 1.0 / SQRT_2);
/// f3 [Hz] of the a-v transition's zero.
const TRANSITION_ZERO: f64 = 12.5;
const TRANSITION: (f64, f64) = (12.5, 0.63);
const STEP_ZERO: (f64, f64) = (2.37, 0.91);
const STEP_POLE: (f64, f64) = (3.35, 0.91);

/// s^2 + w s / Q + w^2 for (f, Q).
fn quadratic(s: C, (f, q): (f64, f64)) -> C {
    let w = 2.0 * PI * f;
    s * s + s * (w / q) + w * w
}

/// The numerator of Wk over the monic product of its four quadratics.
fn numerator(s: C) -> C {
    let w2 = 2.0 * PI * LOW_PASS.0;
    let w4 = 2.0 * PI * TRANSITION.0;
    let w3 = 2.0 * PI * TRANSITION_ZERO;
    s * s * (w2 * w2) * (w4 * w4) * (1.0 + s / w3) * quadratic(s, STEP_ZERO)
}

const QUADRATICS: [(f64, f64); 4] = [HIGH_PASS, LOW_PASS, TRANSITION, STEP_POLE];

/// Wk(s) = H_h H_l H_t H_s at the complex frequency s [rad/s].
pub fn wk_response(s: C) -> C {
    numerator(s) / QUADRATICS.iter().fold(C::new(1.0, 0.0), |d, &qf| d * quadratic(s, qf))
}

/// |Wk(f)|, the weighting factor at frequency f [Hz] (ISO 2631-1 Table 3 lists it at the
/// one-third-octave frequencies).
pub fn wk_gain(f: f64) -> f64 {
    wk_response(C::new(0.0, 2.0 * PI * f)).norm()
}

/// The poles with positive imaginary part (one of each conjugate pair).
fn upper_poles() -> [C; 4] {
    QUADRATICS.map(|(f, q)| {
        let w = 2.0 * PI * f;
        C::new(-w / (2.0 * q), w * (1.0 - 1.0 / (4.0 * q * q)).sqrt())
    })
}

/// Wk discretised exactly (first-order hold) for samples `dt` [s] apart.
#[derive(Debug, Clone)]
pub struct WkFilter {
    /// Per mode: (e^{p h}, G0, G1, residue).
    modes: [(C, C, C, C); 4],
}

impl WkFilter {
    pub fn new(dt: f64) -> WkFilter {
        let upper = upper_poles();
        let all: Vec<C> = upper.iter().flat_map(|&p| [p, p.conj()]).collect();
        let modes = upper.map(|p| {
            let others = all.iter().filter(|&&q| q != p).fold(C::new(1.0, 0.0), |acc, &q| acc * (p - q));
            let residue = numerator(p) / others;
            let e = (p * dt).exp();
            let g0 = (e - 1.0) / p;
            let g1 = (e - 1.0 - p * dt) / (p * p * dt);
            (e, g0, g1, residue)
        });
        WkFilter { modes }
    }

    /// The Wk-weighted series of `u` sampled every `dt` (the filter at rest before u[0]).
    pub fn apply(&self, u: &[f64]) -> Vec<f64> {
        let mut x = [C::new(0.0, 0.0); 4];
        let mut out = Vec::with_capacity(u.len());
        for k in 0..u.len() {
            // Real output: each conjugate pair contributes 2 Re(r x).
            out.push(x.iter().zip(&self.modes).map(|(xi, m)| 2.0 * (m.3 * *xi).re).sum());
            if let Some(&next) = u.get(k + 1) {
                let du = next - u[k];
                for (xi, &(e, g0, g1, _)) in x.iter_mut().zip(&self.modes) {
                    *xi = e * *xi + g0 * u[k] + g1 * du;
                }
            }
        }
        out
    }
}

/// The Wk-weighted series of an acceleration sampled uniformly every `dt` [s].
pub fn weighted(acceleration: &[f64], dt: f64) -> Vec<f64> {
    WkFilter::new(dt).apply(acceleration)
}

/// Vibration dose value (ISO 2631-1 Eq 9) [m/s^1.75]: (integral of a_w^4 dt)^(1/4), the integral
/// by the trapezoidal rule over the samples.
pub fn vibration_dose_value(weighted: &[f64], dt: f64) -> f64 {
    let n = weighted.len();
    if n < 2 {
        return 0.0;
    }
    let fourth = |v: f64| v * v * v * v;
    let inner: f64 = weighted[1..n - 1].iter().map(|&v| fourth(v)).sum();
    (dt * (inner + 0.5 * (fourth(weighted[0]) + fourth(weighted[n - 1])))).powf(0.25)
}

/// Crest factor (ISO 2631-1 6.2.1): peak |a_w| over the RMS of a_w; 0 for a zero signal.
pub fn crest_factor(weighted: &[f64]) -> f64 {
    let rms = super::metrics::rms(weighted);
    if rms > 0.0 {
        super::metrics::peak(weighted) / rms
    } else {
        0.0
    }
}

/// ISO 2631-1 Annex C.2.3's likely reactions to a weighted RMS acceleration [m/s^2] (public
/// transport), lower bound of each: the bands overlap, so a value may lie in two.
pub const COMFORT_BANDS: [(f64, f64, &str); 6] = [
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, f64::INFINITY, "extremely uncomfortable"),
];

/// The reaction(s) Annex C gives for a weighted RMS acceleration, e.g. "a little uncomfortable"
/// or, where two bands overlap, "a little uncomfortable to fairly uncomfortable".
pub fn comfort_band(weighted_rms: f64) -> String {
    let hits: Vec<&str> = COMFORT_BANDS
        .iter()
        .filter(|(lo, hi, _)| weighted_rms >= *lo && weighted_rms < *hi)
        .map(|(_, _, name)| *name)
        .collect();
    match hits[..] {
        [] => "not finite".to_string(),
        [one] => one.to_string(),
        [first, .., last] => format!("{first} to {last}"),
    }
}
