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

/// The residue of Wk at each upper pole: r_i = N(p_i) / prod_{j != i} (p_i - p_j).
fn residues() -> [C; 4] {
    let upper = upper_poles();
    let all: Vec<C> = upper.iter().flat_map(|&p| [p, p.conj()]).collect();
    upper.map(|p| {
        let others = all.iter().filter(|&&q| q != p).fold(C::new(1.0, 0.0), |acc, &q| acc * (p - q));
        numerator(p) / others
    })
}

/// The four modes' complex values, one lane per mode, real and imaginary parts apart: the
/// same arithmetic on each lane, which the compiler turns into vector instructions (the scalar
/// `Complex` layout it did not), with each lane's operations, and so its bits, unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lanes {
    re: [f64; 4],
    im: [f64; 4],
}

impl Lanes {
    const ZERO: Lanes = Lanes { re: [0.0; 4], im: [0.0; 4] };

    fn of(values: [C; 4]) -> Lanes {
        Lanes { re: values.map(|v| v.re), im: values.map(|v| v.im) }
    }
}

/// Wk discretised exactly (first-order hold) for samples `dt` [s] apart.
#[derive(Debug, Clone)]
pub struct WkFilter {
    /// Per mode: e^{p h}, G0, G1.
    decay: Lanes,
    hold: Lanes,
    ramp: Lanes,
    residues: Lanes,
}

/// The real output of the modes' states: each conjugate pair contributes 2 Re(r x), summed
/// mode by mode.
#[inline(always)]
fn output(x: &Lanes, residues: &Lanes) -> f64 {
    let parts: [f64; 4] =
        std::array::from_fn(|j| 2.0 * (residues.re[j] * x.re[j] - residues.im[j] * x.im[j]));
    parts.iter().sum()
}

impl WkFilter {
    pub fn new(dt: f64) -> WkFilter {
        let steps = upper_poles().map(|p| {
            let e = (p * dt).exp();
            let g0 = (e - 1.0) / p;
            let g1 = (e - 1.0 - p * dt) / (p * p * dt);
            (e, g0, g1)
        });
        WkFilter {
            decay: Lanes::of(steps.map(|s| s.0)),
            hold: Lanes::of(steps.map(|s| s.1)),
            ramp: Lanes::of(steps.map(|s| s.2)),
            residues: Lanes::of(residues()),
        }
    }

    /// The modes' states advanced over one interval, the input going linearly from `u` to
    /// `next`: x <- e^{p h} x + G0 u + G1 (next - u), as complex arithmetic would do it.
    #[inline(always)]
    fn advance(&self, x: &mut Lanes, u: f64, next: f64) {
        let du = next - u;
        let (e, g0, g1) = (&self.decay, &self.hold, &self.ramp);
        let re: [f64; 4] =
            std::array::from_fn(|j| ((e.re[j] * x.re[j] - e.im[j] * x.im[j]) + g0.re[j] * u) + g1.re[j] * du);
        let im: [f64; 4] =
            std::array::from_fn(|j| ((e.re[j] * x.im[j] + e.im[j] * x.re[j]) + g0.im[j] * u) + g1.im[j] * du);
        *x = Lanes { re, im };
    }

    /// The Wk-weighted series of `u` sampled every `dt` (the filter at rest before u[0]).
    pub fn apply(&self, u: &[f64]) -> Vec<f64> {
        let mut x = Lanes::ZERO;
        let mut out = Vec::with_capacity(u.len());
        for k in 0..u.len() {
            out.push(output(&x, &self.residues));
            if let Some(&next) = u.get(k + 1) {
                self.advance(&mut x, u[k], next);
            }
        }
        out
    }
}

/// Wk applied to samples fed one at a time, the interval read off the first two sample times
/// (as [`crate::model::metrics::RideMetrics`] reads it): each weighted value as its sample
/// arrives, the same numbers as [`WkFilter::apply`] over the whole series.
#[derive(Debug, Clone)]
pub struct WkStream {
    filter: Option<WkFilter>,
    residues: Lanes,
    x: Lanes,
    /// The previous sample (time, input), and the interval once two samples came.
    previous: Option<(f64, f64)>,
    dt: Option<f64>,
}

impl Default for WkStream {
    fn default() -> WkStream {
        WkStream { filter: None, residues: Lanes::of(residues()), x: Lanes::ZERO, previous: None, dt: None }
    }
}

impl WkStream {
    /// The weighted value at the next sample (time [s], acceleration).
    pub fn push(&mut self, t: f64, u: f64) -> f64 {
        if let Some((t0, previous)) = self.previous {
            let dt = *self.dt.get_or_insert(t - t0);
            let filter = self.filter.get_or_insert_with(|| WkFilter::new(dt));
            filter.advance(&mut self.x, previous, u);
        }
        self.previous = Some((t, u));
        output(&self.x, &self.residues)
    }

    /// [`WkStream::push`] of each sample in turn, the weighted values appended to `out`: the
    /// same numbers, with the modes' states held in registers for the run of samples.
    pub fn push_slice(&mut self, time: &[f64], u: &[f64], out: &mut Vec<f64>) {
        let n = time.len().min(u.len());
        let mut k = 0;
        // The first two samples set the interval and the filter.
        while k < n && self.filter.is_none() {
            out.push(self.push(time[k], u[k]));
            k += 1;
        }
        let (Some(filter), Some((_, previous))) = (&self.filter, self.previous) else { return };
        if k == n {
            return;
        }
        let mut state = (self.x, previous);
        weigh_run(filter, &self.residues, &mut state, &u[k..n], out);
        self.x = state.0;
        self.previous = Some((time[n - 1], state.1));
    }

    /// The sample interval: that of the first two samples, 1 s with fewer.
    pub fn dt(&self) -> f64 {
        self.dt.unwrap_or(1.0)
    }
}

/// The filter over a run of samples `u`, from the modes' state and the input before `u`
/// (`state`, left as after the last sample), the weighted values appended to `out`. On a CPU
/// with AVX2 the four lanes of each step are one vector operation (two with the baseline's
/// SSE2); the operations, and so the bits, are the same either way (Rust never fuses a
/// multiply and an add).
fn weigh_run(filter: &WkFilter, residues: &Lanes, state: &mut (Lanes, f64), u: &[f64], out: &mut Vec<f64>) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { weigh_run_avx2(filter, residues, state, u, out) };
    }
    weigh_run_portable(filter, residues, state, u, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn weigh_run_avx2(
    filter: &WkFilter,
    residues: &Lanes,
    state: &mut (Lanes, f64),
    u: &[f64],
    out: &mut Vec<f64>,
) {
    weigh_run_portable(filter, residues, state, u, out)
}

#[inline(always)]
fn weigh_run_portable(
    filter: &WkFilter,
    residues: &Lanes,
    state: &mut (Lanes, f64),
    u: &[f64],
    out: &mut Vec<f64>,
) {
    let (mut x, mut previous) = *state;
    out.reserve(u.len());
    for &next in u {
        filter.advance(&mut x, previous, next);
        previous = next;
        out.push(output(&x, residues));
    }
    *state = (x, previous);
}

/// The Wk-weighted series of an acceleration sampled uniformly every `dt` [s].
pub fn weighted(acceleration: &[f64], dt: f64) -> Vec<f64> {
    WkFilter::new(dt).apply(acceleration)
}

/// The trapezoidal sum of a_w^4 of [`vibration_dose_value`], fed a sample at a time.
#[derive(Debug, Clone, Copy, Default)]
pub struct DoseSum {
    count: usize,
    first: f64,
    /// The interior samples' sum, and the latest sample (interior once another follows).
    inner: f64,
    last: f64,
}

impl DoseSum {
    pub fn push(&mut self, v: f64) {
        if self.count == 0 {
            self.first = v;
        } else if self.count > 1 {
            self.inner += fourth(self.last);
        }
        self.last = v;
        self.count += 1;
    }

    /// (integral of a_w^4 dt)^(1/4); 0 for fewer than two samples.
    pub fn value(&self, dt: f64) -> f64 {
        if self.count < 2 {
            return 0.0;
        }
        (dt * (self.inner + 0.5 * (fourth(self.first) + fourth(self.last)))).powf(0.25)
    }
}

fn fourth(v: f64) -> f64 {
    v * v * v * v
}

/// Vibration dose value (ISO 2631-1 Eq 9) [m/s^1.75]: (integral of a_w^4 dt)^(1/4), the integral
/// by the trapezoidal rule over the samples.
pub fn vibration_dose_value(weighted: &[f64], dt: f64) -> f64 {
    let mut sum = DoseSum::default();
    weighted.iter().for_each(|&v| sum.push(v));
    sum.value(dt)
}

/// The crest factor from a weighted signal's peak and RMS.
pub fn crest_of(peak: f64, rms: f64) -> f64 {
    if rms > 0.0 {
        peak / rms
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
