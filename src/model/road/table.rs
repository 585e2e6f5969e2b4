//! A road sampled at knots in time and linear between them. The track *is* this interpolant
//! (exact, not an approximation the solver smooths over), and its knots are its kinks, which
//! [`Table::next_kink`] hands to the solver so that no step straddles one.

use std::f64::consts::PI;

#[derive(Debug, Clone, PartialEq)]
enum Knots {
    /// Knots at j dt; with `period` knots the table repeats (z[period] == z[0]).
    Uniform { dt: f64, period: Option<usize> },
    /// Knots at increasing times, the last value held after the last knot.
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
    /// A periodic table of `z` (one period, z[0] repeated at its end) with knots every `dt`.
    pub fn periodic(dt: f64, z: Vec<f64>, fade_in: f64) -> Table {
        let period = Some(z.len() - 1);
        Table { knots: Knots::Uniform { dt, period }, z, fade_in }
    }

    /// Knots at increasing `times` (at least two) with values `z`.
    pub fn at(times: Vec<f64>, z: Vec<f64>) -> Table {
        Table { knots: Knots::At(times), z, fade_in: 0.0 }
    }

    /// The knot times and values of one period (or of the whole table).
    pub fn knots(&self) -> (Vec<f64>, &[f64]) {
        let t = match &self.knots {
            Knots::Uniform { dt, .. } => (0..self.z.len()).map(|j| j as f64 * dt).collect(),
            Knots::At(t) => t.clone(),
        };
        (t, &self.z)
    }

    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        let z = match &self.knots {
            Knots::Uniform { dt, period } => {
                let s = (t / dt).max(0.0);
                let j = s.floor();
                let frac = s - j;
                let mut i = j as usize;
                match period {
                    Some(m) => i %= m,
                    None => {
                        if i + 1 >= self.z.len() {
                            return self.z[self.z.len() - 1];
                        }
                    }
                }
                self.z[i] + frac * (self.z[i + 1] - self.z[i])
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

    /// The first knot after `t`, skipping one within a billionth of a knot interval (the knot
    /// the solver has just stopped at, up to rounding).
    #[inline]
    pub fn next_kink(&self, t: f64) -> f64 {
        match &self.knots {
            Knots::Uniform { dt, .. } => {
                let next = ((t / dt).floor() + 1.0) * dt;
                if next - t <= 1e-9 * dt {
                    next + dt
                } else {
                    next
                }
            }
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
