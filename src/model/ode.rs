//! Adaptive Dormand-Prince 5(4) with dense output and located mode switches.
//!
//! Written by hand rather than taken from a crate because the quarter car needs three things
//! together that the Rust ODE crates we measured do not combine: a fixed-size state on the stack
//! (no allocation per step, so a 5 s run costs microseconds), dense output evaluated exactly at
//! the sample times, and *hybrid modes*: the variable inerter's inertance has a kink where the
//! sliders reach their stop, and integrating across a kink silently drops the method to first
//! order. Here each mode's right-hand side is smooth, a switching function's sign change is
//! located on the dense output, the step is cut there, and integration restarts in the new mode
//! (after the system's `reset`, which may make the state jump, as a slider's impact does).
//!
//! Coefficients: Dormand & Prince (1980); dense output: Hairer, Norsett & Wanner, *Solving ODEs I*,
//! 2nd ed., the `contd5` interpolant of DOPRI5.

/// A system of N first-order ODEs whose right-hand side is smooth within each mode.
pub trait HybridSystem<const N: usize> {
    type Mode: Copy + PartialEq;
    /// The mode a state belongs to (used at the start and after each located switch).
    fn mode(&self, t: f64, y: &[f64; N]) -> Self::Mode;
    /// dy/dt within `mode`, extended smoothly a little past the mode's boundary.
    fn derivative(&self, t: f64, y: &[f64; N], mode: Self::Mode) -> [f64; N];
    /// Changes sign where the system leaves `mode`. Return a constant for "never".
    fn switching(&self, t: f64, y: &[f64; N], mode: Self::Mode) -> f64;
    /// The first time after `t` at which the right-hand side has a kink known in advance (a
    /// road's knot or a bump's end): steps end exactly there, so none straddles it. Infinity
    /// for none. The right-hand side must stay continuous there (a kink, not a jump).
    fn next_kink(&self, _t: f64) -> f64 {
        f64::INFINITY
    }
    /// The state just after a located switch out of `mode`, before the new mode is read: a jump
    /// such as an impact's loss of velocity. The state itself by default (no jump).
    fn reset(&self, _t: f64, y: &[f64; N], _mode: Self::Mode) -> [f64; N] {
        *y
    }
}

/// Error control and limits.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Relative tolerance per step.
    pub rtol: f64,
    /// Absolute tolerance per step (in the state's units).
    pub atol: f64,
    /// Largest step [s]; 0 for none.
    #[serde(default)]
    pub max_step: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { rtol: 1e-9, atol: 1e-12, max_step: 0.0 }
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    #[error("step size underflow at t = {t} s (h = {h:e} s): the problem is too stiff or singular")]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("state became non-finite at t = {t} s")]
    NonFinite { t: f64 },
    #[error("more than {0} steps")]
    TooManySteps(usize),
    #[error("tolerances must be finite and positive (rtol = {rtol}, atol = {atol})")]
    BadTolerances { rtol: f64, atol: f64 },
}

/// Counters, for benchmarks and convergence tests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolverStats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
    pub switches: usize,
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const MAX_STEPS: usize = 10_000_000;

fn axpy<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (c, k) in terms {
            s += c * k[i];
        }
        *o += h * s;
    }
    out
}

/// The dense-output polynomial of one accepted step.
#[derive(Clone, Copy)]
struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    fn at(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let mut y = [0.0; N];
        for (i, yi) in y.iter_mut().enumerate() {
            let r = &self.r;
            *yi = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])));
        }
        y
    }
}

/// Increasing sample times, given by index: a slice, or [`Uniform`] times computed as they
/// are asked for (a long record's times are never all held).
pub trait SampleTimes {
    fn len(&self) -> usize;
    fn at(&self, i: usize) -> f64;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl SampleTimes for [f64] {
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl<const M: usize> SampleTimes for [f64; M] {
    fn len(&self) -> usize {
        M
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl SampleTimes for Vec<f64> {
    fn len(&self) -> usize {
        Vec::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

/// `count` samples at `rate` [Hz] from 0: t_i = i / rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    pub count: usize,
    pub rate: f64,
}

impl SampleTimes for Uniform {
    fn len(&self) -> usize {
        self.count
    }
    fn at(&self, i: usize) -> f64 {
        i as f64 / self.rate
    }
}

/// Integrates `system` from `y0` at `t_start`, calling `sample(t, &y, mode)` at each of the
/// increasing `sample_times` (all within [t_start, t_end] with t_end = last sample time).
pub fn integrate<const N: usize, S: HybridSystem<N>, T: SampleTimes + ?Sized>(
    system: &S,
    t_start: f64,
    y0: [f64; N],
    sample_times: &T,
    tol: &Tolerances,
    mut sample: impl FnMut(f64, &[f64; N], S::Mode),
) -> Result<SolverStats, SolverError> {
    if !(tol.rtol > 0.0 && tol.atol > 0.0 && tol.rtol.is_finite() && tol.atol.is_finite()) {
        return Err(SolverError::BadTolerances { rtol: tol.rtol, atol: tol.atol });
    }
    let mut stats = SolverStats::default();
    if sample_times.is_empty() {
        return Ok(stats);
    }
    let t_end = sample_times.at(sample_times.len() - 1);
    let mut next_sample = 0;
    let mut t = t_start;
    let mut y = y0;
    let mut mode = system.mode(t, &y);
    while next_sample < sample_times.len() && sample_times.at(next_sample) <= t {
        sample(sample_times.at(next_sample), &y, mode);
        next_sample += 1;
    }
    let span = t_end - t_start;
    if span <= 0.0 {
        return Ok(stats);
    }
    let max_step = if tol.max_step > 0.0 { tol.max_step } else { span };
    let err_norm = |y: &[f64; N], y_new: &[f64; N], err: &[f64; N]| -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sc = tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs());
            s += (err[i] / sc).powi(2);
        }
        (s / N as f64).sqrt()
    };

    let mut k1 = system.derivative(t, &y, mode);
    stats.evaluations += 1;
    let mut h = initial_step(system, t, &y, &k1, mode, tol, max_step, &mut stats);
    let mut err_prev: f64 = 1e-4;
    let mut last_rejected = false;
    while t < t_end {
        if stats.accepted + stats.rejected > MAX_STEPS {
            return Err(SolverError::TooManySteps(MAX_STEPS));
        }
        h = h.min(max_step);
        // A step that would pass a known kink ends on it instead; the controller's proposal is
        // kept for the step after.
        let h_free = h;
        let kink = system.next_kink(t);
        let at_kink = kink < t_end && t + h >= kink;
        if at_kink {
            h = kink - t;
        }
        // A step that would end within 1 % of t_end is stretched to end exactly there (as in
        // Hairer's DOPRI5), so rounding in t never leaves a sliver of a last step.
        let last = !at_kink && t + 1.01 * h >= t_end;
        if last {
            h = t_end - t;
        }
        let t_new = if last {
            t_end
        } else if at_kink {
            kink
        } else {
            t + h
        };
        if h < 1e-14 * t.abs().max(1.0) {
            return Err(SolverError::StepSizeUnderflow { t, h });
        }
        let (y_new, k7, err, ks) = step(system, t, &y, &k1, h, mode);
        stats.evaluations += 6;
        let e = err_norm(&y, &y_new, &err);
        if !e.is_finite() {
            if h < 1e-12 {
                return Err(SolverError::NonFinite { t });
            }
            h *= 0.1;
            stats.rejected += 1;
            last_rejected = true;
            continue;
        }
        if e > 1.0 {
            let fac = (0.9 * e.powf(-0.2)).max(0.2);
            h *= fac;
            stats.rejected += 1;
            last_rejected = true;
            continue;
        }
        // Accepted. Build dense output, then look for a switch inside the step.
        let dense = dense_output(t, h, &y, &y_new, &ks, &k7);
        let g0 = system.switching(t, &y, mode);
        let g1 = system.switching(t_new, &y_new, mode);
        if g0 != 0.0 && g1.signum() != g0.signum() && g1 != 0.0 {
            // Restart from the dense output at the located switch: `locate_switch` returns the
            // end on the new mode's side, so the restart state really lies in the new mode and
            // the next step's g0 has the new sign (re-integrating to the switch would land a
            // local error away, possibly still on the old side).
            let t_switch = locate_switch(system, &dense, mode, t, t_new, g0);
            let ys = if t_switch >= t_new { y_new } else { dense.at(t_switch) };
            while next_sample < sample_times.len() && sample_times.at(next_sample) <= t_switch {
                let ts = sample_times.at(next_sample);
                sample(ts, &if ts >= t_switch { ys } else { dense.at(ts) }, mode);
                next_sample += 1;
            }
            stats.accepted += 1;
            stats.switches += 1;
            let hs = t_switch - t;
            t = t_switch;
            y = system.reset(t, &ys, mode);
            let new_mode = system.mode(t, &y);
            mode = if new_mode == mode { flip_hint(system, t, &y, mode, &dense) } else { new_mode };
            k1 = system.derivative(t, &y, mode);
            stats.evaluations += 1;
            h = hs.max(h * 0.5);
            last_rejected = false;
            continue;
        }
        while next_sample < sample_times.len() && sample_times.at(next_sample) <= t_new {
            let ts = sample_times.at(next_sample);
            let ys = if ts >= t_new { y_new } else { dense.at(ts) };
            sample(ts, &ys, mode);
            next_sample += 1;
        }
        stats.accepted += 1;
        for v in &y_new {
            if !v.is_finite() {
                return Err(SolverError::NonFinite { t: t_new });
            }
        }
        t = t_new;
        y = y_new;
        k1 = k7;
        // PI step-size controller (Hairer & Wanner, beta = 0.04).
        let mut fac = 0.9 * e.max(1e-10).powf(-0.2 + 0.75 * 0.04) * err_prev.powf(0.04);
        fac = fac.clamp(0.2, 10.0);
        if last_rejected {
            fac = fac.min(1.0);
        }
        h *= fac;
        if at_kink && !last_rejected {
            h = h.max(h_free);
        }
        err_prev = e.max(1e-4);
        last_rejected = false;
    }
    // Any samples at exactly t_end not yet emitted (rounding) get the final state.
    while next_sample < sample_times.len() {
        sample(sample_times.at(next_sample), &y, mode);
        next_sample += 1;
    }
    Ok(stats)
}

/// After a located switch, `mode()` may still report the old mode because the state sits on
/// the boundary to rounding. Decide from the switching function just past the switch.
fn flip_hint<const N: usize, S: HybridSystem<N>>(
    system: &S,
    t: f64,
    y: &[f64; N],
    mode: S::Mode,
    _dense: &Dense<N>,
) -> S::Mode {
    // Probe a short Euler step ahead in the current mode and ask for the mode there.
    let f = system.derivative(t, y, mode);
    let dt = 1e-9;
    let mut probe = *y;
    for i in 0..N {
        probe[i] += dt * f[i];
    }
    system.mode(t + dt, &probe)
}

#[allow(clippy::type_complexity)]
fn step<const N: usize, S: HybridSystem<N>>(
    system: &S,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
    mode: S::Mode,
) -> ([f64; N], [f64; N], [f64; N], [[f64; N]; 6]) {
    let k2 = system.derivative(t + C2 * h, &axpy(y, h, &[(A21, k1)]), mode);
    let k3 = system.derivative(t + C3 * h, &axpy(y, h, &[(A31, k1), (A32, &k2)]), mode);
    let k4 = system.derivative(t + C4 * h, &axpy(y, h, &[(A41, k1), (A42, &k2), (A43, &k3)]), mode);
    let k5 =
        system.derivative(t + C5 * h, &axpy(y, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]), mode);
    let k6 = system.derivative(
        t + h,
        &axpy(y, h, &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]),
        mode,
    );
    let y_new = axpy(y, h, &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
    let k7 = system.derivative(t + h, &y_new, mode);
    let mut err = [0.0; N];
    for i in 0..N {
        err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
    }
    (y_new, k7, err, [*k1, k2, k3, k4, k5, k6])
}

fn dense_output<const N: usize>(
    t: f64,
    h: f64,
    y: &[f64; N],
    y_new: &[f64; N],
    ks: &[[f64; N]; 6],
    k7: &[f64; N],
) -> Dense<N> {
    let [k1, _k2, k3, k4, k5, k6] = ks;
    let mut r = [[0.0; N]; 5];
    for i in 0..N {
        let dy = y_new[i] - y[i];
        let bspl = h * k1[i] - dy;
        r[0][i] = y[i];
        r[1][i] = dy;
        r[2][i] = bspl;
        r[3][i] = dy - h * k7[i] - bspl;
        r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
    Dense { t0: t, h, r }
}

#[allow(clippy::too_many_arguments)] // the solver state, passed rather than bundled for one call
fn initial_step<const N: usize, S: HybridSystem<N>>(
    system: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    mode: S::Mode,
    tol: &Tolerances,
    max_step: f64,
    stats: &mut SolverStats,
) -> f64 {
    // Hairer-Wanner's starting-step heuristic.
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * y[i].abs();
        d0 += (y[i] / sc).powi(2);
        d1 += (f0[i] / sc).powi(2);
    }
    let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let h0 = h0.min(max_step);
    let y1 = axpy(y, h0, &[(1.0, f0)]);
    let f1 = system.derivative(t + h0, &y1, mode);
    stats.evaluations += 1;
    let mut d2 = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * y[i].abs();
        d2 += ((f1[i] - f0[i]) / sc).powi(2);
    }
    let d2 = (d2 / N as f64).sqrt() / h0;
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
    (100.0 * h0).min(h1).min(max_step)
}

/// Finds the switching time on the dense output by the Illinois variant of regula falsi.
fn locate_switch<const N: usize, S: HybridSystem<N>>(
    system: &S,
    dense: &Dense<N>,
    mode: S::Mode,
    mut a: f64,
    mut b: f64,
    mut ga: f64,
) -> f64 {
    let mut gb = system.switching(b, &dense.at(b), mode);
    let mut side = 0;
    for _ in 0..100 {
        if (b - a).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0) {
            break;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c.is_finite() && c > a && c < b { c } else { 0.5 * (a + b) };
        let gc = system.switching(c, &dense.at(c), mode);
        if gc == 0.0 {
            return c;
        }
        if gc.signum() == gb.signum() {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    // The end on the new-mode side, so the restart really is past the switch.
    b
}
