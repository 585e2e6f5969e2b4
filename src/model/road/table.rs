//! A road sampled at knots in time. A measured profile is linear between its rows: the track
//! *is* that interpolant (exact, not an approximation the solver smooths over), and its knots
//! are its kinks, which [`Table::next_kink`] hands to the solver so that no step straddles one.
//! A generated random road (uniform, periodic knots) is the periodic cubic spline through its
//! knots instead: twice continuously differentiable, so it has no kinks and the solver's steps
//! are bounded by accuracy rather than by the knot spacing, and it follows the band-limited sum
//! of cosines the knots sample far more closely than straight lines do (at 16 knots per
//! wavelength it is within 6e-5 of a unit cosine, straight lines within 2e-2).

use std::f64::consts::PI;

#[derive(Debug, Clone, PartialEq)]
enum Knots {
    /// Knots at j dt, repeating with period `z.len() - 1` knots (z[period] == z[0]), the cubic
    /// spline through them with `curvature` c_j = z''(j dt) dt^2 / 6 (index units), c[period]
    /// == c[0].
    Spline { dt: f64, curvature: Vec<f64> },
    /// Knots at increasing times, linear between them, the last value held after the last knot.
    At(Vec<f64>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    knots: Knots,
    z: Vec<f64>,
    /// [s]: z is multiplied by (1 - cos(pi t / fade_in)) / 2 before this time (0: no fade).
    fade_in: f64,
}

impl Table {
    /// The periodic cubic spline through `z` (one period, z[0] repeated at its end) with knots
    /// every `dt`.
    pub fn periodic(dt: f64, z: Vec<f64>, fade_in: f64) -> Table {
        let curvature = periodic_spline_curvature(&z[..z.len() - 1]);
        Table { knots: Knots::Spline { dt, curvature }, z, fade_in }
    }

    /// Knots at increasing `times` (at least two) with values `z`, linear between them.
    pub fn at(times: Vec<f64>, z: Vec<f64>) -> Table {
        Table { knots: Knots::At(times), z, fade_in: 0.0 }
    }

    /// The knot times and values of one period (or of the whole table).
    pub fn knots(&self) -> (Vec<f64>, &[f64]) {
        let t = match &self.knots {
            Knots::Spline { dt, .. } => (0..self.z.len()).map(|j| j as f64 * dt).collect(),
            Knots::At(t) => t.clone(),
        };
        (t, &self.z)
    }

    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        let z = match &self.knots {
            Knots::Spline { dt, curvature: c } => {
                // s >= 0, so truncation is the floor (without a libm call on baseline x86-64),
                // and a run shorter than one period never needs the division of `%`.
                let s = (t / dt).max(0.0);
                let mut i = s as usize;
                let u = s - i as f64;
                let period = c.len() - 1;
                if i >= period {
                    i %= period;
                }
                let w = 1.0 - u;
                w * self.z[i] + u * self.z[i + 1] + w * (w * w - 1.0) * c[i] + u * (u * u - 1.0) * c[i + 1]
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

    /// The first kink after `t`: a measured profile's next knot, skipping one within a
    /// billionth of a knot interval (the knot the solver has just stopped at, up to rounding).
    /// A spline has none.
    #[inline]
    pub fn next_kink(&self, t: f64) -> f64 {
        match &self.knots {
            Knots::Spline { .. } => f64::INFINITY,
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

/// The curvatures c_j = z''_j / 6 (unit knot spacing) of the periodic cubic spline through the
/// `period` values z_j, with c_period == c_0 appended: the cyclic system c_{j-1} + 4 c_j + c_{j+1}
/// = z_{j-1} - 2 z_j + z_{j+1} (continuity of the slope at every knot), solved by the Thomas
/// algorithm with the Sherman-Morrison correction for its two corner entries.
fn periodic_spline_curvature(z: &[f64]) -> Vec<f64> {
    let n = z.len();
    if n < 3 {
        // Too few knots to bend: straight lines (a generated road has thousands).
        return vec![0.0; n.max(1) + 1];
    }
    let d: Vec<f64> = (0..n).map(|j| z[(j + n - 1) % n] - 2.0 * z[j] + z[(j + 1) % n]).collect();
    // A = T + u v^T with T tridiagonal (1, 4, 1) but T[0][0] = 4 - gamma and T[n-1][n-1] =
    // 4 - 1 / gamma, u = (gamma, 0, ..., 0, 1), v = (1, 0, ..., 0, 1 / gamma).
    let gamma = -4.0;
    let solve = |rhs: &[f64]| -> Vec<f64> {
        let diag = |j: usize| match j {
            0 => 4.0 - gamma,
            j if j == n - 1 => 4.0 - 1.0 / gamma,
            _ => 4.0,
        };
        let mut upper = vec![0.0; n];
        let mut x = vec![0.0; n];
        let mut pivot = diag(0);
        x[0] = rhs[0] / pivot;
        for j in 1..n {
            upper[j] = 1.0 / pivot;
            pivot = diag(j) - upper[j];
            x[j] = (rhs[j] - x[j - 1]) / pivot;
        }
        for j in (0..n - 1).rev() {
            x[j] -= upper[j + 1] * x[j + 1];
        }
        x
    };
    let y = solve(&d);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = 1.0;
    let q = solve(&u);
    let factor = (y[0] + y[n - 1] / gamma) / (1.0 + q[0] + q[n - 1] / gamma);
    let mut c: Vec<f64> = y.iter().zip(&q).map(|(y, q)| y - factor * q).collect();
    c.push(c[0]);
    c
}
