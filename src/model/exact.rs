//! The exact discretisation of a linear quarter car (no inerter, a passive inerter, any linear
//! strut): x' = A x + B z_g(t) solved in closed form from sample to sample, no adaptive steps and
//! no tolerance. The variable inerter is non-linear (and has mode switches): model::ode.
//!
//! **One step.** Over a step of length h from t the road is a polynomial in s = (t' - t) / h,
//! z_g = sum_j q_j s^j, s in [0, 1]: exactly (the step: degree 0; a measured profile between its
//! rows: 1; an ISO 8608 road's quintic B-spline between its knots: 5) or to rounding (a sine, a
//! bump, the ISO road's fade-in: their Taylor polynomial of the least degree D whose remainder
//! bound (w h)^(D+1) / (D+1)! is below 2^-56 of the amplitude, w the road's angular rate). Then
//!
//! ```text
//! x(t + h) = Phi x(t) + sum_j Gamma_j q_j,    Phi = e^{A h},
//! Gamma_j = integral_0^1 e^{A h (1 - s)} B h s^j ds,
//! ```
//!
//! all blocks of one matrix exponential (Van Loan 1978, "Computing integrals involving the
//! matrix exponential", IEEE TAC 23(3)): e^M with M = [[A h, B h e_0^T], [0, J]], J the shift
//! of the chain u_0' = u_1, ..., u_D' = 0, whose column N + k is the response to s^k / k!.
//! Computed once per simulation (nalgebra's Pade scaling and squaring).
//!
//! **Breaks inside a step.** Where the road's formula changes at s = r (a knot, a bump's ends,
//! the end of the fade-in) the input gains sum_p d_p (s - r)^p for s > r, d the jump of its
//! Taylor coefficients there (for the C^4 spline, d_5 alone). Its response at the step's end is
//! sum_p d_p G_p(1 - r), with
//!
//! ```text
//! G_p(rho) = integral_0^rho e^{A h (rho - s)} B h s^p ds
//!          = sum_m (A h)^m B h p! rho^(m+p+1) / (m+p+1)!,
//! ```
//!
//! a series summed until three terms in a row fall below 2^-56 of Gamma_p = G_p(1), and checked
//! at rho = 1 (where its terms are largest) against that Gamma_p from the exponential. Where
//! the check fails (A h too large for the series to sum without cancellation), or where the
//! road's own rate makes w h > 1/2, each sample interval is split into 2, 4, ... equal steps.
//!
//! A sweep (a chirp) has no cheap Taylor coefficients here: it goes to the adaptive solver.

use super::ode::{HybridSystem, SampleTimes, SolverError, SolverStats, Uniform};
use super::road::{BumpShape, Table, Track};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// A Taylor remainder or series term below this fraction of its scale is rounding: 2^-56.
const NEGLIGIBLE: f64 = 1.0 / 72_057_594_037_927_936.0;
/// The largest road polynomial degree (w h <= 1/2 needs 15).
const MAX_DEGREE: usize = 24;
/// The longest jump-response series.
const MAX_TERMS: usize = 60;
/// A jump-response series ends after this many terms in a row below 2^-56 of its sum.
const SMALL_TERMS: usize = 3;
/// A jump response that matches its exponential to this (relative to its norm) is accepted.
const SERIES_CHECK: f64 = 1e-13;
/// The most steps per sample interval before giving the car to the adaptive solver.
const MAX_SUBSTEPS: usize = 1 << 12;
/// The largest w h of a road's non-polynomial piece over one step.
const MAX_ROAD_RATE: f64 = 0.5;

/// x' = A x + B z_g, read off a model's own right-hand side (so its one home stays the model).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem<const N: usize> {
    a: [[f64; N]; N],
    b: [f64; N],
}

impl<const N: usize> LinearSystem<N> {
    /// A and B of a linear car from the same car on a level road at 0 m and at 1 m: column j
    /// of A is its derivative at the unit state e_j, B its derivative at rest on the 1 m road.
    pub fn probe<S: HybridSystem<N>>(without_road: &S, unit_road: &S) -> LinearSystem<N> {
        let rest = [0.0; N];
        let mode = without_road.mode(0.0, &rest);
        let offset = without_road.derivative(0.0, &rest, mode);
        let mut a = [[0.0; N]; N];
        for j in 0..N {
            let mut unit = rest;
            unit[j] = 1.0;
            let column = without_road.derivative(0.0, &unit, mode);
            for i in 0..N {
                a[i][j] = column[i] - offset[i];
            }
        }
        let driven = unit_road.derivative(0.0, &rest, mode);
        LinearSystem { a, b: std::array::from_fn(|i| driven[i] - offset[i]) }
    }
}

/// Which formula of the road holds: a segment index (a knot interval, a profile's row, a bump's
/// before / inside / after) and whether the ISO road's fade-in multiplies it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    index: usize,
    fade: bool,
}

/// The road as this scheme reads it (borrowed from the task's track).
#[derive(Debug, Clone, Copy)]
enum Input<'a> {
    Level(f64),
    Sine { amplitude: f64, omega: f64 },
    Bump { height: f64, shape: BumpShape, start: f64, end: f64, omega: f64 },
    Profile { times: &'a [f64], z: &'a [f64] },
    Spline { table: &'a Table, dt: f64, fade_in: f64 },
}

/// out_j = amplitude x^j / j! f^(j)(phase), f = sin or cos: the Taylor coefficients of
/// amplitude f(phase + x s) in s.
fn harmonic(amplitude: f64, phase: f64, x: f64, sine: bool, out: &mut [f64]) {
    let (s, c) = phase.sin_cos();
    let cycle = if sine { [s, c, -s, -c] } else { [c, -s, -c, s] };
    let mut scale = amplitude;
    for (j, o) in out.iter_mut().enumerate() {
        if j > 0 {
            scale *= x / j as f64;
        }
        *o = scale * cycle[j % 4];
    }
}

/// The least D with x^(D+1) / (D+1)! <= 2^-56: the degree of a Taylor polynomial of a harmonic
/// of rate x per step that is exact to rounding over the step.
fn harmonic_degree(x: f64) -> usize {
    let mut term = x;
    let mut d = 0;
    while term > NEGLIGIBLE && d < MAX_DEGREE {
        d += 1;
        term *= x / (d + 1) as f64;
    }
    d
}

impl<'a> Input<'a> {
    fn of(track: &'a Track) -> Option<Input<'a>> {
        Some(match track {
            Track::Level(h) => Input::Level(*h),
            Track::Sine(s) => Input::Sine { amplitude: s.amplitude, omega: 2.0 * PI * s.frequency },
            Track::Bump(b) => Input::Bump {
                height: b.height,
                shape: b.shape,
                start: b.start,
                end: b.start + b.duration,
                omega: match b.shape {
                    BumpShape::Cosine => 2.0 * PI / b.duration,
                    BumpShape::HalfSine => PI / b.duration,
                },
            },
            Track::Table(table) => match (table.quintic(), table.linear_knots()) {
                (Some((dt, _, fade_in)), _) => Input::Spline { table, dt, fade_in },
                (None, Some((times, z))) => Input::Profile { times, z },
                (None, None) => return None,
            },
            Track::Sweep(_) => return None,
        })
    }

    /// The angular rate [rad/s] of the road's non-polynomial pieces (0: polynomial throughout).
    fn rate(&self) -> f64 {
        match *self {
            Input::Level(_) | Input::Profile { .. } => 0.0,
            Input::Sine { omega, .. } | Input::Bump { omega, .. } => omega,
            Input::Spline { fade_in, .. } => {
                if fade_in > 0.0 {
                    PI / fade_in
                } else {
                    0.0
                }
            }
        }
    }

    /// The degree of the road's polynomial over a step of `h`.
    fn degree(&self, h: f64) -> usize {
        let harmonic = harmonic_degree(self.rate() * h);
        match self {
            Input::Level(_) => 0,
            Input::Profile { .. } => 1,
            Input::Sine { .. } | Input::Bump { .. } => harmonic,
            Input::Spline { fade_in, .. } => 5 + if *fade_in > 0.0 { harmonic } else { 0 },
        }
    }

    /// The piece holding just after `t` (pieces are right-continuous, as the track is).
    fn piece(&self, t: f64) -> Piece {
        match *self {
            Input::Level(_) | Input::Sine { .. } => Piece { index: 0, fade: false },
            Input::Bump { start, end, .. } => {
                Piece { index: usize::from(t >= start) + usize::from(t >= end), fade: false }
            }
            Input::Profile { times, .. } => Piece { index: times.partition_point(|&x| x <= t), fade: false },
            Input::Spline { dt, fade_in, .. } => {
                Piece { index: (t / dt).max(0.0) as usize, fade: t < fade_in }
            }
        }
    }

    /// The next change of formula after `piece` and the piece after it. From the piece, not a
    /// time, so that rounding in t can neither skip a break nor repeat one.
    fn next_break(&self, piece: Piece) -> Option<(f64, Piece)> {
        let next = Piece { index: piece.index + 1, fade: piece.fade };
        match *self {
            Input::Level(_) | Input::Sine { .. } => None,
            Input::Bump { start, end, .. } => match piece.index {
                0 => Some((start, next)),
                1 => Some((end, next)),
                _ => None,
            },
            Input::Profile { times, .. } => times.get(piece.index).map(|&t| (t, next)),
            Input::Spline { dt, fade_in, .. } => {
                let knot = next.index as f64 * dt;
                if piece.fade && fade_in <= knot {
                    Some((fade_in, Piece { index: piece.index, fade: false }))
                } else {
                    Some((knot, next))
                }
            }
        }
    }

    /// The Taylor coefficients in s = (t' - t) / h of `piece`'s formula at `t` (continued past
    /// its end where a break needs it), into `q` (degree q.len() - 1); returns how many lead
    /// (the rest are zero).
    fn taylor(&self, piece: Piece, t: f64, h: f64, q: &mut [f64], segments: &mut Segments) -> usize {
        q.fill(0.0);
        match *self {
            Input::Level(height) => {
                q[0] = height;
                1
            }
            Input::Sine { amplitude, omega } => {
                harmonic(amplitude, omega * t, omega * h, true, q);
                q.len()
            }
            Input::Bump { height, shape, start, omega, .. } => {
                if piece.index != 1 {
                    return 0;
                }
                let phase = omega * (t - start);
                match shape {
                    BumpShape::Cosine => {
                        harmonic(-0.5 * height, phase, omega * h, false, q);
                        q[0] += 0.5 * height;
                    }
                    BumpShape::HalfSine => harmonic(height, phase, omega * h, true, q),
                }
                q.len()
            }
            Input::Profile { times, z } => {
                let k = piece.index;
                if k == 0 {
                    q[0] = z[0];
                    1
                } else if k >= times.len() {
                    q[0] = z[times.len() - 1];
                    1
                } else {
                    let slope = (z[k] - z[k - 1]) / (times[k] - times[k - 1]);
                    q[0] = z[k - 1] + (t - times[k - 1]) * slope;
                    q[1] = slope * h;
                    2
                }
            }
            Input::Spline { table, dt, fade_in } => {
                // The segment's polynomial in u = t / dt - i, shifted to u0 (repeated synthetic
                // division) and scaled to s (u = u0 + s h / dt).
                let mut b = segments.coefficients(table, piece.index);
                let u0 = t / dt - piece.index as f64;
                for i in 0..5 {
                    for j in (i..5).rev() {
                        b[j] += u0 * b[j + 1];
                    }
                }
                for (v, scale) in b.iter_mut().zip(segments.scale(h / dt)) {
                    *v *= scale;
                }
                if piece.fade {
                    // (1 - cos(pi t / fade_in)) / 2 times the spline, truncated at q's degree.
                    let omega = PI / fade_in;
                    let mut f = [0.0; MAX_DEGREE + 1];
                    let f = &mut f[..q.len()];
                    harmonic(-0.5, omega * t, omega * h, false, f);
                    f[0] += 0.5;
                    for (i, bi) in b.iter().enumerate() {
                        for (j, fj) in f.iter().enumerate().take(q.len() - i) {
                            q[i + j] += bi * fj;
                        }
                    }
                    q.len()
                } else {
                    q[..6].copy_from_slice(&b);
                    6
                }
            }
        }
    }

    /// The jump d of the Taylor coefficients (in s from the break, per step of `h`) where the
    /// road passes from `left` to `right` at `t`.
    #[allow(clippy::too_many_arguments)] // the step's scratch space, passed to stay off the heap
    fn jump(
        &self,
        left: Piece,
        right: Piece,
        t: f64,
        h: f64,
        d: &mut [f64],
        scratch: &mut [f64],
        segments: &mut Segments,
    ) {
        if let Input::Spline { table, dt, .. } = *self {
            if !left.fade && !right.fade && right.index == left.index + 1 {
                // The spline is C^4: adjacent segments differ by a multiple of (t - knot)^5 alone.
                d.fill(0.0);
                let a5 = segments.coefficients(table, right.index)[5]
                    - segments.coefficients(table, left.index)[5];
                d[5] = a5 * segments.fifth_power(h / dt);
                return;
            }
        }
        self.taylor(right, t, h, d, segments);
        self.taylor(left, t, h, scratch, segments);
        for (di, si) in d.iter_mut().zip(scratch.iter()) {
            *di -= si;
        }
    }
}

/// The spline's segments as a run reads them: each knot interval's power coefficients
/// ([`Table::quintic_segment`]) computed once, though a step's Taylor terms and the jump at the
/// knot it crosses both ask for them (the last two held: the step's and the next), and the
/// powers (h / dt)^j that scale u to s, the same for every step.
struct Segments {
    held: [(usize, [f64; 6]); 2],
    /// The ratio the powers are of, (h / dt)^j, j = 0..=5, by repeated multiplication (as the
    /// Taylor terms scale), and (h / dt)^5 by `powi` (as the jump scales).
    ratio: f64,
    powers: [f64; 6],
    fifth: f64,
}

impl Segments {
    fn new() -> Segments {
        Segments { held: [(usize::MAX, [0.0; 6]); 2], ratio: f64::NAN, powers: [0.0; 6], fifth: 0.0 }
    }

    #[inline]
    fn coefficients(&mut self, table: &Table, index: usize) -> [f64; 6] {
        if let Some((_, a)) = self.held.iter().find(|(i, _)| *i == index) {
            return *a;
        }
        let a = table.quintic_segment(index);
        self.held = [self.held[1], (index, a)];
        a
    }

    /// 1, r, r^2, ..., r^5 for r = h / dt.
    #[inline]
    fn scale(&mut self, ratio: f64) -> [f64; 6] {
        self.set_ratio(ratio);
        self.powers
    }

    /// r^5 for r = h / dt.
    #[inline]
    fn fifth_power(&mut self, ratio: f64) -> f64 {
        self.set_ratio(ratio);
        self.fifth
    }

    fn set_ratio(&mut self, ratio: f64) {
        if ratio.to_bits() != self.ratio.to_bits() {
            let mut power = 1.0;
            for p in &mut self.powers {
                *p = power;
                power *= ratio;
            }
            self.fifth = ratio.powi(5);
            self.ratio = ratio;
        }
    }
}

/// Whether the exact discretisation covers this road (every road but a sweep).
pub fn supports(track: &Track) -> bool {
    Input::of(track).is_some()
}

/// A linear car's exact discretisation over steps of `h`, for one road and sample rate.
#[derive(Debug, Clone)]
pub struct Discretisation<'a, const N: usize> {
    input: Input<'a>,
    /// Steps per sample interval.
    substeps: usize,
    h: f64,
    /// Phi = e^{A h} by columns: `phi_columns[j][i]` is Phi_ij.
    phi_columns: [[f64; N]; N],
    /// Gamma_j, j = 0..=D.
    gamma: Vec<[f64; N]>,
    /// The terms (A h)^m B h p! / (m+p+1)! of G_p, for each p = 0..=D.
    jumps: Vec<Vec<[f64; N]>>,
}

fn norm<const N: usize>(v: &[f64; N]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

impl<'a, const N: usize> Discretisation<'a, N> {
    /// The discretisation of `system` on `track` sampled at `rate` [Hz]; `None` for a road it
    /// does not cover or a system too stiff for [`MAX_SUBSTEPS`] steps per sample.
    pub fn new(system: &LinearSystem<N>, track: &'a Track, rate: f64) -> Option<Discretisation<'a, N>> {
        let input = Input::of(track)?;
        let interval = 1.0 / rate;
        let mut substeps = ((input.rate() * interval / MAX_ROAD_RATE).ceil() as usize).max(1);
        while substeps <= MAX_SUBSTEPS {
            if let Some(d) = Self::with_substeps(system, input, interval, substeps) {
                return Some(d);
            }
            substeps *= 2;
        }
        None
    }

    fn with_substeps(
        system: &LinearSystem<N>,
        input: Input<'a>,
        interval: f64,
        substeps: usize,
    ) -> Option<Discretisation<'a, N>> {
        let h = interval / substeps as f64;
        let degree = input.degree(h);
        let size = N + degree + 1;
        let mut m = DMatrix::<f64>::zeros(size, size);
        for i in 0..N {
            for j in 0..N {
                m[(i, j)] = system.a[i][j] * h;
            }
            m[(i, N)] = system.b[i] * h;
        }
        for k in 0..degree {
            m[(N + k, N + k + 1)] = 1.0;
        }
        let e = m.exp();
        if e.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let phi_columns = std::array::from_fn(|j| std::array::from_fn(|i| e[(i, j)]));
        let mut factorial = 1.0;
        let gamma: Vec<[f64; N]> = (0..=degree)
            .map(|k| {
                if k > 0 {
                    factorial *= k as f64;
                }
                std::array::from_fn(|i| factorial * e[(i, N + k)])
            })
            .collect();
        // (A h)^m B h, m = 0, 1, ...
        let mut powers: Vec<[f64; N]> = vec![std::array::from_fn(|i| system.b[i] * h)];
        for _ in 1..MAX_TERMS {
            let v = powers.last().copied().unwrap_or([0.0; N]);
            powers.push(std::array::from_fn(|i| (0..N).map(|j| system.a[i][j] * h * v[j]).sum()));
        }
        let mut jumps = Vec::with_capacity(degree + 1);
        for (p, target) in gamma.iter().enumerate() {
            let scale = norm(target);
            // p! / (p + 1)!, then divided by (m + p + 1) for each further term.
            let mut coefficient = 1.0 / (p + 1) as f64;
            let mut terms = Vec::new();
            let mut small_in_a_row = 0;
            for (m, power) in powers.iter().enumerate() {
                if m > 0 {
                    coefficient /= (m + p + 1) as f64;
                }
                let term: [f64; N] = std::array::from_fn(|i| coefficient * power[i]);
                small_in_a_row = if norm(&term) <= NEGLIGIBLE * scale { small_in_a_row + 1 } else { 0 };
                terms.push(term);
                if small_in_a_row == SMALL_TERMS {
                    break;
                }
            }
            // The series at rho = 1 (its largest terms) against the exponential's Gamma_p.
            let sum: [f64; N] = std::array::from_fn(|i| terms.iter().rev().map(|t| t[i]).sum());
            let error: [f64; N] = std::array::from_fn(|i| sum[i] - target[i]);
            if small_in_a_row < SMALL_TERMS || norm(&error) > SERIES_CHECK * scale {
                return None;
            }
            jumps.push(terms);
        }
        Some(Discretisation { input, substeps, h, phi_columns, gamma, jumps })
    }

    /// Steps per sample interval (1 unless the car or the road needs more).
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The response at rho steps after a break with Taylor jump `d`, sum_p d_p G_p(rho), as
    /// its terms d_p rho^(p+1) sum_m (...) rho^m, one vector for each p with d_p != 0, appended
    /// to `out` in the order of p (the order the state adds them in).
    fn jump_response(&self, d: &[f64], rho: f64, out: &mut Vec<[f64; N]>) {
        for (p, (&dp, terms)) in d.iter().zip(&self.jumps).enumerate() {
            if dp == 0.0 {
                continue;
            }
            let mut acc = [0.0; N];
            for term in terms.iter().rev() {
                for i in 0..N {
                    acc[i] = acc[i] * rho + term[i];
                }
            }
            let factor = dp * rho.powi(p as i32 + 1);
            out.push(std::array::from_fn(|i| factor * acc[i]));
        }
    }

    /// The road's terms of one step from `t` to `t_end`, which do not depend on the state: its
    /// Taylor coefficients q_j (into `ahead.q`) and the responses to the breaks inside it (into
    /// `ahead.jumps`), closed by an entry of `ahead.ends`.
    fn road_terms(&self, t: f64, t_end: f64, scratch: &mut Scratch, ahead: &mut Ahead<N>) {
        let degree = self.gamma.len() - 1;
        let Scratch { q, d, other, segments } = scratch;
        let (q, d, other) = (&mut q[..=degree], &mut d[..=degree], &mut other[..=degree]);
        let piece = self.input.piece(t);
        let terms = self.input.taylor(piece, t, self.h, q, segments);
        ahead.q.extend_from_slice(&q[..terms]);
        let mut left = piece;
        while let Some((at, right)) = self.input.next_break(left) {
            if at >= t_end {
                break;
            }
            self.input.jump(left, right, at, self.h, d, other, segments);
            self.jump_response(d, (t_end - at) / self.h, &mut ahead.jumps);
            left = right;
        }
        ahead.ends.push((ahead.q.len(), ahead.jumps.len()));
    }

    /// [`Self::road_terms`] of `LANES` steps at once on a spline past its fade-in, each step
    /// crossing at most one knot: the same operations on each step's own values, side by side
    /// in vector lanes (so the same bits); `false`, with nothing written, where a step is not
    /// of that kind.
    fn spline_terms(
        &self,
        steps: &[(f64, f64); LANES],
        ahead: &mut Ahead<N>,
        segments: &mut SegmentRun,
    ) -> bool {
        let Input::Spline { table, dt, .. } = self.input else { return false };
        let h = self.h;
        let mut index = [0usize; LANES];
        for (i, &(t, t_end)) in index.iter_mut().zip(steps) {
            let piece = self.input.piece(t);
            // Past the fade-in, and the knot after the next one not inside the step.
            if piece.fade || t_end > (piece.index + 2) as f64 * dt {
                return false;
            }
            *i = piece.index;
        }
        segments.cover(table, index[0], index[LANES - 1] + 1);
        // The segment's polynomial in u shifted to u0 and scaled to s, as `Input::taylor`.
        let mut b = [[0.0; LANES]; 6];
        for (l, &i) in index.iter().enumerate() {
            let a = segments.at(i);
            for (bj, aj) in b.iter_mut().zip(a) {
                bj[l] = aj;
            }
        }
        let u0: [f64; LANES] = std::array::from_fn(|l| steps[l].0 / dt - index[l] as f64);
        for i in 0..5 {
            for j in (i..5).rev() {
                let (lo, hi) = b.split_at_mut(j + 1);
                for ((v, w), u) in lo[j].iter_mut().zip(&hi[0]).zip(&u0) {
                    *v += u * w;
                }
            }
        }
        let powers = segments.powers;
        for (bj, scale) in b.iter_mut().zip(powers) {
            for v in bj.iter_mut() {
                *v *= scale;
            }
        }
        // The jump at the knot, d_5 (the spline is C^4), and its response (`Self::jump_response`).
        let knot: [f64; LANES] = std::array::from_fn(|l| (index[l] + 1) as f64 * dt);
        let crosses: [bool; LANES] = std::array::from_fn(|l| knot[l] < steps[l].1);
        let mut factor = [0.0; LANES];
        let mut jumps = [false; LANES];
        let mut acc = [[0.0; LANES]; N];
        if crosses.iter().any(|&c| c) {
            let rho: [f64; LANES] = std::array::from_fn(|l| (steps[l].1 - knot[l]) / h);
            for term in self.jumps[5].iter().rev() {
                for (a, ti) in acc.iter_mut().zip(term) {
                    for (al, r) in a.iter_mut().zip(&rho) {
                        *al = *al * r + ti;
                    }
                }
            }
            for l in 0..LANES {
                let d5 = (segments.at(index[l] + 1)[5] - segments.at(index[l])[5]) * segments.fifth;
                // rho^6 as `powi` forms it: rho^2 (rho^2)^2.
                let r2 = rho[l] * rho[l];
                factor[l] = d5 * (r2 * (r2 * r2));
                // No term for a zero d_5, as `Self::jump_response` skips a zero d_p.
                jumps[l] = crosses[l] && d5 != 0.0;
            }
        }
        for l in 0..LANES {
            ahead.q.extend(b.iter().map(|bj| bj[l]));
            if jumps[l] {
                ahead.jumps.push(std::array::from_fn(|i| factor[l] * acc[i][l]));
            }
            ahead.ends.push((ahead.q.len(), ahead.jumps.len()));
        }
        true
    }

    /// Integrates from `y0` at t = 0 over `times`, handing the samples to `sample(times, states)`
    /// in order, a block at a time.
    ///
    /// A block of sample intervals at a time, in two passes: the road's terms of each step
    /// first (they do not depend on the state, so the steps' chains run side by side, a spline's
    /// in vector lanes), then x <- Phi x + sum_j Gamma_j q_j + the break responses, the same
    /// operations in the same order as one step after another.
    pub fn integrate(
        &self,
        y0: [f64; N],
        times: &Uniform,
        mut sample: impl FnMut(&[f64], &[[f64; N]]),
    ) -> Result<SolverStats, SolverError> {
        let mut stats = SolverStats::default();
        if times.is_empty() {
            return Ok(stats);
        }
        let mut scratch = Scratch {
            q: [0.0; MAX_DEGREE + 1],
            d: [0.0; MAX_DEGREE + 1],
            other: [0.0; MAX_DEGREE + 1],
            segments: Segments::new(),
        };
        let mut run = SegmentRun::new(self.h, &self.input);
        let mut ahead = Ahead::<N>::default();
        let mut steps: Vec<(f64, f64)> = Vec::with_capacity(BLOCK * self.substeps);
        let mut states: Vec<[f64; N]> = Vec::with_capacity(BLOCK);
        let mut sample_times: Vec<f64> = Vec::with_capacity(BLOCK);
        let mut y = y0;
        sample(&[times.at(0)], &[y]);
        let mut first = 1;
        while first < times.len() {
            let last = (first + BLOCK).min(times.len());
            steps.clear();
            for n in first..last {
                let t_prev = times.at(n - 1);
                for k in 0..self.substeps {
                    let t = t_prev + k as f64 * self.h;
                    let t_end = if k + 1 == self.substeps { times.at(n) } else { t + self.h };
                    steps.push((t, t_end));
                }
            }
            ahead.clear();
            let mut groups = steps.chunks_exact(LANES);
            for group in groups.by_ref() {
                let group: &[(f64, f64); LANES] = group.try_into().expect("a group of LANES steps");
                if !self.spline_terms(group, &mut ahead, &mut run) {
                    for &(t, t_end) in group {
                        self.road_terms(t, t_end, &mut scratch, &mut ahead);
                    }
                }
            }
            for &(t, t_end) in groups.remainder() {
                self.road_terms(t, t_end, &mut scratch, &mut ahead);
            }
            let (mut q_from, mut jumps_from) = (0, 0);
            let mut ends = ahead.ends.iter();
            for _ in first..last {
                for _ in 0..self.substeps {
                    let &(q_to, jumps_to) = ends.next().expect("an entry for each step");
                    // Phi x + sum_j Gamma_j q_j, column by column so that the N rows run in
                    // vector lanes; each row sums its terms in the order j = 0, 1, ... as a dot
                    // product would; then the breaks' responses.
                    let mut next = [0.0; N];
                    for (column, yj) in self.phi_columns.iter().zip(&y) {
                        for (s, p) in next.iter_mut().zip(column) {
                            *s += p * yj;
                        }
                    }
                    for (g, qk) in self.gamma.iter().zip(&ahead.q[q_from..q_to]) {
                        for (s, gi) in next.iter_mut().zip(g) {
                            *s += gi * qk;
                        }
                    }
                    for jump in &ahead.jumps[jumps_from..jumps_to] {
                        for (s, j) in next.iter_mut().zip(jump) {
                            *s += j;
                        }
                    }
                    (q_from, jumps_from) = (q_to, jumps_to);
                    y = next;
                }
                stats.accepted += self.substeps;
                states.push(y);
            }
            // The samples after the block's states, so that their own evaluations (independent
            // of one another) follow one another with nothing between; those before a state
            // that is not finite, and then the error.
            sample_times.clear();
            sample_times.extend((first..last).map(|n| times.at(n)));
            let bad = states.iter().position(|y| y.iter().any(|v| !v.is_finite()));
            let good = bad.unwrap_or(states.len());
            if good > 0 {
                sample(&sample_times[..good], &states[..good]);
            }
            if bad.is_some() {
                return Err(SolverError::NonFinite { t: sample_times[good] });
            }
            states.clear();
            first = last;
        }
        Ok(stats)
    }
}

/// Sample intervals integrated a block at a time (the road's terms of a block held at once).
const BLOCK: usize = 256;
/// Steps whose spline terms are computed side by side.
const LANES: usize = 4;

/// The scalar pass's scratch space (kept off the heap).
struct Scratch {
    q: [f64; MAX_DEGREE + 1],
    d: [f64; MAX_DEGREE + 1],
    other: [f64; MAX_DEGREE + 1],
    segments: Segments,
}

/// A block's road terms, step after step: `ends[k]` is where step k's entries of `q` and
/// `jumps` end.
#[derive(Default)]
struct Ahead<const N: usize> {
    q: Vec<f64>,
    jumps: Vec<[f64; N]>,
    ends: Vec<(usize, usize)>,
}

impl<const N: usize> Ahead<N> {
    fn clear(&mut self) {
        self.q.clear();
        self.jumps.clear();
        self.ends.clear();
    }
}

/// The spline's segments over a run of knot intervals ([`Table::quintic_segment`], each
/// computed once), for the lanes of [`Discretisation::spline_terms`], with the powers
/// (h / dt)^j of [`Segments`].
struct SegmentRun {
    first: usize,
    held: Vec<[f64; 6]>,
    powers: [f64; 6],
    fifth: f64,
}

impl SegmentRun {
    fn new(h: f64, input: &Input) -> SegmentRun {
        let mut segments = Segments::new();
        let ratio = match *input {
            Input::Spline { dt, .. } => h / dt,
            _ => 1.0,
        };
        let powers = segments.scale(ratio);
        SegmentRun { first: 0, held: Vec::new(), powers, fifth: segments.fifth_power(ratio) }
    }

    /// Holds the segments `from..=to` (those already held and still needed are kept).
    fn cover(&mut self, table: &Table, from: usize, to: usize) {
        let held_to = self.first + self.held.len();
        if from >= self.first && to < held_to {
            return;
        }
        if from >= self.first && from < held_to {
            self.held.drain(..from - self.first);
        } else {
            self.held.clear();
        }
        self.first = from;
        // A block's worth ahead, so that the lanes rarely come back here.
        let next = self.first + self.held.len();
        let end = to.max(from + 2 * BLOCK) + 1;
        self.held.resize(end - self.first, [0.0; 6]);
        table.quintic_segments(next, &mut self.held[next - self.first..]);
    }

    #[inline]
    fn at(&self, index: usize) -> [f64; 6] {
        self.held[index - self.first]
    }
}
