//! Optimisers that know nothing of suspensions: a box of variables (some whole numbers), a
//! vector of objectives to minimise and a constraint violation per candidate, evaluated a batch
//! at a time by a caller that may look each candidate up in a cache or stop between batches.
//!
//! - [`nsga2`]: NSGA-II exactly as Deb, Pratap, Agarwal & Meyarivan (2002) define it.
//! - [`hypervolume`]: the dominated hypervolume of a front (its convergence measure).
//! - [`global`]: the default per-point search for one objective: Sobol sample, differential
//!   evolution, Nelder-Mead polish from several starts (per-point optima).
//! - [`bounded`]: a deterministic bounded pattern search for one objective (`pattern_search`).
//!
//! Written here rather than taken from a crate: the crates with NSGA-II (`nsga` 0.1, unkept
//! since 2019; `optirustic`, `moors`, `metalforge`, `scirs2-optimize`) call the objective one
//! candidate at a time or through rayon, own the loop (no way to stop between generations and
//! resume from a cache), and none keeps whole-number variables whole; ndarray or rayon would
//! come with them. The algorithm is some 300 lines and is tested against the ZDT fronts.
//!
//! Randomness: PCG-XSL-RR 128/64 (`rand_pcg::Pcg64`, O'Neill 2014), a published generator
//! whose output for a given state is fixed (value-stable across rand_pcg releases), seeded from
//! the spec's `seed` alone, so the same seed gives the same candidates, bit for bit.

pub mod bounded;
pub mod global;
pub mod hypervolume;
pub mod nsga2;

use rand_core::Rng as _;

/// One decision variable: its bounds, and whether it takes whole numbers only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub lower: f64,
    pub upper: f64,
    pub integer: bool,
}

impl Variable {
    pub fn real(lower: f64, upper: f64) -> Variable {
        Variable { lower, upper, integer: false }
    }

    /// `x` inside the bounds, and whole for a whole-number variable (rounded half away from 0,
    /// then kept within the bounds' whole numbers).
    pub fn repair(&self, x: f64) -> f64 {
        let x = x.clamp(self.lower, self.upper);
        if self.integer {
            x.round().clamp(self.lower.ceil(), self.upper.floor())
        } else {
            x
        }
    }
}

/// What an evaluation gives back: objectives (all minimised) and the total constraint
/// violation (0 when every constraint holds; Deb 2002 Sec. VI sums the normalised violations).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub objectives: Vec<f64>,
    pub violation: f64,
}

impl Evaluation {
    pub fn feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

/// Pareto dominance of objective vectors: no worse in every objective, better in one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// Constraint domination (Deb 2002, Sec. VI, Definition 1): a feasible candidate beats an
/// infeasible one, of two infeasible ones the smaller violation wins, of two feasible ones
/// Pareto dominance decides.
pub fn constrained_dominates(a: &Evaluation, b: &Evaluation) -> bool {
    match (a.feasible(), b.feasible()) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation < b.violation,
        (true, true) => dominates(&a.objectives, &b.objectives),
    }
}

/// Which of two candidates constraint-dominates the other, if either: `Some(true)` for `a`,
/// `Some(false)` for `b`. The same answers as [`constrained_dominates`] both ways round, in one
/// pass over the objectives (the non-dominated sort asks it of every pair).
pub fn domination(a: &Evaluation, b: &Evaluation) -> Option<bool> {
    match (a.feasible(), b.feasible()) {
        (true, false) => Some(true),
        (false, true) => Some(false),
        (false, false) if a.violation < b.violation => Some(true),
        (false, false) if b.violation < a.violation => Some(false),
        (false, false) => None,
        (true, true) => {
            let (mut a_better, mut b_better) = (false, false);
            for (x, y) in a.objectives.iter().zip(&b.objectives) {
                a_better |= x < y;
                b_better |= x > y;
            }
            match (a_better, b_better) {
                (true, false) => Some(true),
                (false, true) => Some(false),
                _ => None,
            }
        }
    }
}

/// The indices of the candidates no other candidate constraint-dominates, in input order.
pub fn non_dominated(evaluations: &[Evaluation]) -> Vec<usize> {
    (0..evaluations.len())
        .filter(|&i| !evaluations.iter().any(|other| constrained_dominates(other, &evaluations[i])))
        .collect()
}

/// The seeded generator every optimiser draws from (see the module comment).
#[derive(Debug, Clone)]
pub struct Random(rand_pcg::Pcg64);

impl Random {
    /// PCG64 with the seed (mixed with rand_pcg's documented example state) as its state and
    /// rand_pcg's documented example stream, so seeds 0, 1, 2 ... start distinct sequences.
    pub fn new(seed: u64) -> Random {
        const STREAM: u128 = 0x0a02_bdbf_7bb3_c0a7_ac28_fa16_a64a_bf96;
        Random(rand_pcg::Pcg64::new(u128::from(seed) ^ 0xcafe_f00d_d15e_a5e5, STREAM))
    }

    /// Uniform in [0, 1): the top 53 bits of the next output, times 2^-53.
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform whole number in [0, n), by rejection (no modulo bias). `n` > 0.
    pub fn below(&mut self, n: usize) -> usize {
        let n = n as u64;
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let v = self.0.next_u64();
            if v < zone {
                return (v % n) as usize;
            }
        }
    }

    /// Uniform in [lower, upper].
    pub fn between(&mut self, lower: f64, upper: f64) -> f64 {
        lower + self.uniform() * (upper - lower)
    }
}
