//! A road sampled at knots in time. A measured profile is linear between its rows: the track
//! *is* that interpolant (exact, not an approximation the solver smooths over), and its knots
//! are its kinks, which [`Table::next_kink`] hands to the solver so that no step straddles one.
//! A generated random road (uniform, periodic knots) is the periodic quintic B-spline that
//! interpolates the band-limited sum of cosines at its knots instead: four times continuously
//! differentiable, so it has no kinks, and within 2e-5 of a unit cosine at 8 knots per
//! wavelength, 2.5e-7 at 16 ([`quintic_symbol`]; tests/roads.rs bounds it against the sum of
//! cosines).
//!
//! Why quintic: on an ISO road the solver's steps are set by the road's own content, not by the
//! interpolant (25 s of class C at 20 m/s, rtol 1e-9: 32,393 accepted steps on the directly
//! summed cosines, 32,396 on this spline, 33,008 on the cubic spline it replaced; tests/benches/README.md
//! "Random roads"), so the interpolant's job is accuracy and a cheap set-up: its coefficients come from
//! the road's spectrum by one inverse FFT (no linear system), and its error is O(dt^6) where the
//! cubic spline's was O(dt^4), so half the knots still do better.

use std::f64::consts::PI;

#[derive(Debug, Clone, PartialEq)]
enum Knots {
    /// The periodic quintic B-spline s(t) = sum_j c_j B5(t / dt - j), B5 the centred cardinal
    /// B-spline of degree 5, with `period` coefficients stored as c_{-2}, ..., c_{period + 2}
    /// (two before and three after one period, so an evaluation never wraps an index).
    Quintic { dt: f64, period: usize },
    /// Knots at increasing times, linear between them, the last value held after the last knot.
    At(Vec<f64>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    knots: Knots,
    /// The values at the knots (`At`) or the padded B-spline coefficients (`Quintic`).
    z: Vec<f64>,
    /// [s]: z is multiplied by (1 - cos(pi t / fade_in)) / 2 before this time (0: no fade).
    fade_in: f64,
}

/// The quintic B-spline's values at the knots, B5(0) = 66/120, B5(+-1) = 26/120, B5(+-2) =
/// 1/120, as a discrete Fourier symbol: (66 + 52 cos theta + 2 cos 2 theta) / 120 at theta = 2 pi
/// k / M. The spline through the values of a periodic signal with DFT Z_k has coefficients with
/// DFT Z_k / symbol(theta_k) (the symbol is at least 16/120, so the division is well
/// conditioned): the one home of that step.
pub fn quintic_symbol(theta: f64) -> f64 {
    (66.0 + 52.0 * theta.cos() + 2.0 * (2.0 * theta).cos()) / 120.0
}

/// The uniform quintic B-spline's basis matrix times 120: row r holds the power coefficients in
/// u of the weight of c_{i-2+r} on knot interval i ([`Table::quintic_segment`]).
const QUINTIC_BASIS: [[f64; 6]; 6] = [
    [1.0, -5.0, 10.0, -10.0, 5.0, -1.0],
    [26.0, -50.0, 20.0, 20.0, -20.0, 5.0],
    [66.0, 0.0, -60.0, 0.0, 30.0, -10.0],
    [26.0, 50.0, 20.0, -20.0, -20.0, 10.0],
    [1.0, 5.0, 10.0, 10.0, 5.0, -5.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
];

impl Table {
    /// The periodic quintic B-spline with knots every `dt` and the `coefficients` of one period
    /// (from [`quintic_symbol`]), faded in over `fade_in` [s].
    pub fn periodic(dt: f64, coefficients: &[f64], fade_in: f64) -> Table {
        let period = coefficients.len();
        let z = (0..period + 5).map(|j| coefficients[(j + 2 * period - 2) % period]).collect();
        Table { knots: Knots::Quintic { dt, period }, z, fade_in }
    }

    /// Knots at increasing `times` (at least two) with values `z`, linear between them.
    pub fn at(times: Vec<f64>, z: Vec<f64>) -> Table {
        Table { knots: Knots::At(times), z, fade_in: 0.0 }
    }

    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        let z = match &self.knots {
            Knots::Quintic { dt, period } => {
                // s >= 0, so truncation is the floor (without a libm call on baseline x86-64),
                // and a run shorter than one period never needs the division of `%`.
                let s = (t / dt).max(0.0);
                let mut i = s as usize;
                let u = s - i as f64;
                if i >= *period {
                    i %= period;
                }
                // The six uniform quintic B-spline weights of c_{i-2}, ..., c_{i+3} at u in
                // [0, 1), by their symmetric form in u and w = 1 - u (each a polynomial of
                // degree 5; they sum to 1 and equal (1, 26, 66, 26, 1, 0) / 120 at u = 0).
                let w = 1.0 - u;
                let outer = |u: f64| 1.0 + u * (5.0 + u * (10.0 + u * (10.0 + u * (5.0 - 5.0 * u))));
                let inner = |u: f64| {
                    let u2 = u * u;
                    66.0 + u2 * (-60.0 + u2 * (30.0 - 10.0 * u))
                };
                let c = &self.z[i..i + 6];
                let (w2, u2) = (w * w, u * u);
                (w2 * w2 * w * c[0]
                    + outer(w) * c[1]
                    + inner(u) * c[2]
                    + inner(w) * c[3]
                    + outer(u) * c[4]
                    + u2 * u2 * u * c[5])
                    / 120.0
            }
            Knots::At(times) => {
                let k = times.partition_point(|&x| x <= t);
                if k == 0 {
                    self.z[0]
                } else if k >= times.len() {
                    self.z[times.len() - 1]
                } else {
                    let (t0, t1) = (times[k - 1], times[k]);
                    self.z[k - 1] + (t - t0) / (t1 - t0) * (self.z[k] - self.z[k - 1])
                }
            }
        };
        if t < self.fade_in {
            z * 0.5 * (1.0 - (PI * t / self.fade_in).cos())
        } else {
            z
        }
    }

    /// The spline's knot spacing [s], its period (in knots) and fade-in [s], for the exact
    /// discretisation (model::exact); `None` for a measured profile.
    pub(crate) fn quintic(&self) -> Option<(f64, usize, f64)> {
        match self.knots {
            Knots::Quintic { dt, period } => Some((dt, period, self.fade_in)),
            Knots::At(_) => None,
        }
    }

    /// A measured profile's knot times and values; `None` for a spline.
    pub(crate) fn linear_knots(&self) -> Option<(&[f64], &[f64])> {
        match &self.knots {
            Knots::At(times) => Some((times, &self.z)),
            Knots::Quintic { .. } => None,
        }
    }

    /// The spline on its knot interval `i` (any i >= 0; the period wraps) as a polynomial in
    /// u in [0, 1): its power coefficients a_0..a_5 of s = sum a_j u^j, from the same six
    /// coefficients and weights as [`Table::displacement`] (the weights' expansion in u, times
    /// 120: the uniform quintic B-spline's basis matrix). Unfaded. Spline tables only.
    pub(crate) fn quintic_segment(&self, i: usize) -> [f64; 6] {
        let Knots::Quintic { period, .. } = self.knots else { return [0.0; 6] };
        let c = &self.z[i % period..i % period + 6];
        let mut a = [0.0; 6];
        for (r, row) in QUINTIC_BASIS.iter().enumerate() {
            for (j, w) in row.iter().enumerate() {
                a[j] += w * c[r];
            }
        }
        a.map(|v| v / 120.0)
    }

    /// [`Table::quintic_segment`] of the intervals `from`, `from + 1`, ..., one for each entry
    /// of `out`: the same sums, four intervals side by side in vector lanes.
    pub(crate) fn quintic_segments(&self, from: usize, out: &mut [[f64; 6]]) {
        let Knots::Quintic { period, .. } = self.knots else {
            out.fill([0.0; 6]);
            return;
        };
        let mut groups = out.chunks_exact_mut(4);
        let mut i = from;
        for group in groups.by_ref() {
            let starts: [usize; 4] = std::array::from_fn(|l| (i + l) % period);
            let mut a = [[0.0; 4]; 6];
            for (r, row) in QUINTIC_BASIS.iter().enumerate() {
                let c: [f64; 4] = std::array::from_fn(|l| self.z[starts[l] + r]);
                for (aj, w) in a.iter_mut().zip(row) {
                    for (v, cl) in aj.iter_mut().zip(&c) {
                        *v += w * cl;
                    }
                }
            }
            for (l, segment) in group.iter_mut().enumerate() {
                *segment = std::array::from_fn(|j| a[j][l] / 120.0);
            }
            i += 4;
        }
        for segment in groups.into_remainder() {
            *segment = self.quintic_segment(i);
            i += 1;
        }
    }

    /// The first kink after `t`: a measured profile's next knot, skipping one within a
    /// billionth of a knot interval (the knot the solver has just stopped at, up to rounding).
    /// A spline has none.
    #[inline]
    pub fn next_kink(&self, t: f64) -> f64 {
        match &self.knots {
            Knots::Quintic { .. } => f64::INFINITY,
            Knots::At(times) => {
                let k = times.partition_point(|&x| x <= t);
                let Some(&next) = times.get(k) else { return f64::INFINITY };
                let gap = if k > 0 { next - times[k - 1] } else { next.abs().max(1e-3) };
                if next - t <= 1e-9 * gap {
                    times.get(k + 1).copied().unwrap_or(f64::INFINITY)
                } else {
                    next
                }
            }
        }
    }
}
