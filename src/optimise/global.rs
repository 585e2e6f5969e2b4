//! The default per-point minimiser of one objective over a box: a global search whose answer
//! says how far it can be trusted (how many independent starts agreed, whether it converged,
//! which variables sit on a bound).
//!
//! 1. **Space-filling sample**: `population` points of an Owen-scrambled Sobol sequence
//!    (Burley 2020, crate `sobol_burley`) in the unit cube, each variable mapped to its bounds
//!    linearly or, where the bounds span more than a decade (or `Scale::Log` is asked for),
//!    logarithmically, so 0.1-1 kg is sampled as densely as 100-1000 kg.
//! 2. **Differential evolution** (Storn & Price 1997) from that sample, as scipy's
//!    `differential_evolution` does it but rand/1/bin (see `Search::breed`): mutation F
//!    dithered in [0.5, 1) per generation, crossover 0.7, a trial outside the cube redrawn uniformly, and the whole
//!    generation evaluated at once (scipy's `updating='deferred'`). Stops when the population's
//!    objectives agree (standard deviation <= 0.01 x |mean|, scipy's `tol`), when it has
//!    collapsed to one point (every coordinate within 1e-3 of the cube), or at
//!    `max_generations` (not converged).
//! 3. **Polish**: Nelder-Mead (Lagarias et al. 1998 coefficients) in the unit cube, points
//!    clamped into it, from the evolution's best and from the best distinct points of the
//!    first sample (the independent starts whose agreement the result reports). Each stops
//!    when its simplex's objectives agree to `tolerance` (relative, 1e-6) or the simplex has
//!    shrunk below 1e-9 of the cube, or after 200 x n iterations (not converged).
//!
//! Constraints by Deb's feasibility rule (`bounded::better`); a non-finite objective is
//! worse than any finite one, so one unstable candidate does not end the search.
//!
//! Written here, not taken from `argmin` or a CMA-ES crate: those own the loop and call the
//! objective one point at a time, and this search is driven a batch at a time by a caller that
//! reads each candidate from a cache and advances many searches (one per `for_each` value)
//! together, each round one batch (as `bounded` does). The same inputs and seed give the same
//! candidates, bit for bit.

use super::bounded::better;
use super::{Evaluation, Random, Variable};
use std::collections::HashMap;

/// How a variable is mapped onto the unit cube the search works in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Uniform in the logarithm (positive bounds only).
    Log,
}

impl Scale {
    /// The default of a variable: logarithmic when its bounds are positive and span more than
    /// a decade, linear otherwise.
    pub fn default_for(lower: f64, upper: f64) -> Scale {
        if lower > 0.0 && upper > 10.0 * lower {
            Scale::Log
        } else {
            Scale::Linear
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The first sample's size and the evolution's population; `None`: 15 per variable
    /// (scipy's `popsize`), at least 20.
    pub population: Option<usize>,
    pub max_generations: usize,
    /// Relative tolerance in the objective at which a polish stops.
    pub tolerance: f64,
    /// Local polishes per problem: the evolution's best and `starts - 1` sample points.
    pub starts: usize,
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { population: None, max_generations: 1000, tolerance: 1e-6, starts: 4, seed: 1 }
    }
}

impl Settings {
    pub fn population_for(&self, variables: usize) -> usize {
        self.population.unwrap_or((15 * variables).max(20))
    }
}

/// Two polished starts agree when their objectives differ by at most this much, relative: the
/// four significant figures the reports print.
pub const AGREEMENT: f64 = 1e-4;

/// A variable's optimum is on its bound within this fraction of its (scaled) range.
pub const ON_BOUND: f64 = 1e-4;

/// The best point one problem's search found, and what backs it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub x: Vec<f64>,
    pub evaluation: Evaluation,
    /// Distinct points evaluated for this problem.
    pub evaluations: usize,
    /// The evolution stopped by its criterion and the best polish by its tolerance.
    pub converged: bool,
    /// Polished starts, and how many of them reached the best value within [`AGREEMENT`].
    pub starts: usize,
    pub starts_agreed: usize,
    /// Per variable: whether the optimum sits on a bound (within [`ON_BOUND`]).
    pub on_bound: Vec<bool>,
}

/// Per variable: whether `x` sits on one of its bounds, within [`ON_BOUND`] of its range on
/// its scale.
pub fn on_bound(variables: &[Variable], scales: &[Scale], x: &[f64]) -> Vec<bool> {
    Cube { variables, scales }.to_unit(x).iter().map(|&a| a <= ON_BOUND || a >= 1.0 - ON_BOUND).collect()
}

/// The unit cube <-> the box.
struct Cube<'a> {
    variables: &'a [Variable],
    scales: &'a [Scale],
}

impl Cube<'_> {
    fn to_box(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(self.variables.iter().zip(self.scales))
            .map(|(&u, (v, s))| {
                let u = u.clamp(0.0, 1.0);
                let x = match s {
                    Scale::Linear => v.lower + u * (v.upper - v.lower),
                    Scale::Log => (v.lower.ln() + u * (v.upper / v.lower).ln()).exp(),
                };
                v.repair(x)
            })
            .collect()
    }

    fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.variables.iter().zip(self.scales))
            .map(|(&x, (v, s))| match s {
                Scale::Linear => (x - v.lower) / (v.upper - v.lower),
                Scale::Log => (x / v.lower).ln() / (v.upper / v.lower).ln(),
            })
            .collect()
    }
}

/// The objective with a non-finite value made the worst, for sorting and statistics.
fn value(e: &Evaluation) -> f64 {
    let f = e.objectives[0];
    if f.is_nan() {
        f64::INFINITY
    } else {
        f
    }
}

/// Deb's rule with a NaN objective ranked below everything.
fn beats(a: &Evaluation, b: &Evaluation) -> bool {
    let key = |e: &Evaluation| Evaluation { objectives: vec![value(e)], violation: e.violation };
    better(&key(a), &key(b))
}

/// One Nelder-Mead simplex in the unit cube, vertices sorted best first.
struct Simplex {
    vertices: Vec<(Vec<f64>, Evaluation)>,
    iterations: usize,
    done: bool,
    converged: bool,
    /// The points asked for this iteration: reflection, expansion, outside and inside
    /// contraction (evaluated together, one round), or the new vertices after the first.
    asked: Vec<Vec<f64>>,
    /// `asked` holds the vertices after the first (the initial simplex's, or a shrink's).
    new_vertices: bool,
}

fn clamp_unit(u: Vec<f64>) -> Vec<f64> {
    u.into_iter().map(|v| v.clamp(0.0, 1.0)).collect()
}

impl Simplex {
    /// The initial vertices around `u`: a step of 0.05 of the cube per coordinate, inwards.
    fn initial(u: &[f64]) -> Vec<Vec<f64>> {
        let mut out = vec![u.to_vec()];
        for i in 0..u.len() {
            let mut v = u.to_vec();
            v[i] = if u[i] + 0.05 <= 1.0 { u[i] + 0.05 } else { u[i] - 0.05 };
            out.push(v);
        }
        out
    }

    fn sort(&mut self) {
        self.vertices.sort_by(|a, b| {
            if beats(&a.1, &b.1) {
                std::cmp::Ordering::Less
            } else if beats(&b.1, &a.1) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
    }

    /// Whether the simplex has converged (objectives within `tolerance`, relative, or the
    /// simplex below 1e-9 of the cube).
    fn settled(&self, tolerance: f64) -> bool {
        let best = &self.vertices[0];
        let worst = &self.vertices[self.vertices.len() - 1];
        let same_feasibility = best.1.violation == worst.1.violation;
        let (fb, fw) = (value(&best.1), value(&worst.1));
        let spread_ok = same_feasibility && fb.is_finite() && fw - fb <= tolerance * fb.abs();
        let size = self
            .vertices
            .iter()
            .skip(1)
            .map(|(v, _)| v.iter().zip(&best.0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        spread_ok || size <= 1e-9
    }

    /// The next points to evaluate (empty when done).
    fn ask(&mut self, tolerance: f64, max_iterations: usize) -> Vec<Vec<f64>> {
        self.sort();
        if self.settled(tolerance) {
            self.done = true;
            self.converged = true;
        } else if self.iterations >= max_iterations {
            self.done = true;
        }
        if self.done {
            return Vec::new();
        }
        self.iterations += 1;
        let n = self.vertices.len() - 1;
        let centroid: Vec<f64> =
            (0..n).map(|i| self.vertices[..n].iter().map(|(v, _)| v[i]).sum::<f64>() / n as f64).collect();
        let worst = &self.vertices[n].0;
        let along = |t: f64| -> Vec<f64> {
            clamp_unit(centroid.iter().zip(worst).map(|(c, w)| c + t * (c - w)).collect())
        };
        // Reflection (1), expansion (2), outside (0.5) and inside (-0.5) contraction.
        self.asked = vec![along(1.0), along(2.0), along(0.5), along(-0.5)];
        self.new_vertices = false;
        self.asked.clone()
    }

    /// The step of Nelder-Mead given the evaluations of what [`Simplex::ask`] asked.
    fn tell(&mut self, evaluated: Vec<Evaluation>) {
        let n = self.vertices.len() - 1;
        if self.new_vertices {
            self.vertices.truncate(1);
            self.vertices.extend(std::mem::take(&mut self.asked).into_iter().zip(evaluated));
            self.new_vertices = false;
            return;
        }
        let asked = std::mem::take(&mut self.asked);
        let mut pts = asked.into_iter().zip(evaluated);
        let (r, e, oc, ic) = match (pts.next(), pts.next(), pts.next(), pts.next()) {
            (Some(r), Some(e), Some(oc), Some(ic)) => (r, e, oc, ic),
            _ => return,
        };
        let best = &self.vertices[0].1;
        let second_worst = &self.vertices[n - 1].1;
        let worst = &self.vertices[n].1;
        let replace = if beats(&r.1, best) {
            Some(if beats(&e.1, &r.1) { e } else { r })
        } else if beats(&r.1, second_worst) {
            Some(r)
        } else if beats(&r.1, worst) {
            // Between the second worst and the worst: the outside contraction, if no worse.
            (!beats(&r.1, &oc.1)).then_some(oc)
        } else {
            beats(&ic.1, worst).then_some(ic)
        };
        match replace {
            Some(v) => self.vertices[n] = v,
            None => {
                // Shrink towards the best vertex: evaluated next round.
                let b = self.vertices[0].0.clone();
                self.asked = self.vertices[1..]
                    .iter()
                    .map(|(v, _)| v.iter().zip(&b).map(|(x, y)| y + 0.5 * (x - y)).collect())
                    .collect();
                self.new_vertices = true;
            }
        }
    }
}

enum Phase {
    Sample,
    Evolve,
    Polish,
    Done,
}

/// One problem's search.
struct Search {
    phase: Phase,
    population: Vec<(Vec<f64>, Evaluation)>,
    /// The first sample, kept for the independent polish starts.
    sample: Vec<(Vec<f64>, Evaluation)>,
    trials: Vec<Vec<f64>>,
    generation: usize,
    evolved: bool,
    simplices: Vec<Simplex>,
    seen: HashMap<Vec<u64>, Evaluation>,
    random: Random,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Minimises `problems` independent problems over the same box (each variable on its
/// `scales` entry). `evaluate(round, batch)` evaluates (problem, point) pairs in order; the
/// first objective is minimised.
pub fn minimise<E>(
    problems: usize,
    variables: &[Variable],
    scales: &[Scale],
    settings: &Settings,
    mut evaluate: impl FnMut(usize, &[(usize, Vec<f64>)]) -> Result<Vec<Evaluation>, E>,
) -> Result<Vec<Outcome>, E> {
    let cube = Cube { variables, scales };
    let n = variables.len();
    let size = settings.population_for(n).max(5);
    // One scrambled Sobol sample shared by every problem (the problems differ, not the box).
    // The crate gives 2^16 points of 256 dimensions per seed: past those, another seed.
    let seed = (settings.seed ^ (settings.seed >> 32)) as u32;
    let dims = sobol_burley::NUM_DIMENSIONS;
    let sample: Vec<Vec<f64>> = (0..size as u32)
        .map(|i| {
            (0..n as u32)
                .map(|d| f64::from(sobol_burley::sample(i & 0xffff, d % dims, seed ^ (d / dims) ^ (i >> 16))))
                .collect()
        })
        .collect();
    let mut searches: Vec<Search> = (0..problems)
        .map(|p| Search {
            phase: Phase::Sample,
            population: Vec::new(),
            sample: Vec::new(),
            trials: Vec::new(),
            generation: 0,
            evolved: false,
            simplices: Vec::new(),
            seen: HashMap::new(),
            random: Random::new(settings.seed.wrapping_add(p as u64)),
        })
        .collect();
    let max_polish = 200 * n.max(1);
    let mut round = 0;
    loop {
        // Each live search's points of this round, in the unit cube.
        let asked: Vec<Vec<Vec<f64>>> =
            searches.iter_mut().map(|s| s.ask(&sample, settings, size, max_polish)).collect();
        if asked.iter().all(Vec::is_empty) {
            break;
        }
        let mut batch: Vec<(usize, Vec<f64>)> = Vec::new();
        for (p, points) in asked.iter().enumerate() {
            for u in points {
                let x = cube.to_box(u);
                if !searches[p].seen.contains_key(&bits(&x)) && !batch.iter().any(|(q, y)| *q == p && *y == x)
                {
                    batch.push((p, x));
                }
            }
        }
        let evaluated = if batch.is_empty() { Vec::new() } else { evaluate(round, &batch)? };
        for ((p, x), e) in batch.into_iter().zip(evaluated) {
            searches[p].seen.insert(bits(&x), e);
        }
        for (s, points) in searches.iter_mut().zip(asked) {
            if points.is_empty() {
                continue;
            }
            let evaluations: Vec<Evaluation> =
                points.iter().map(|u| s.seen[&bits(&cube.to_box(u))].clone()).collect();
            s.tell(points, evaluations);
        }
        round += 1;
    }
    Ok(searches.into_iter().map(|s| s.outcome(&cube)).collect())
}

impl Search {
    /// This round's points; moves to the next phase when the current one has finished.
    fn ask(
        &mut self,
        sample: &[Vec<f64>],
        settings: &Settings,
        size: usize,
        max_polish: usize,
    ) -> Vec<Vec<f64>> {
        loop {
            match self.phase {
                Phase::Sample => return sample.to_vec(),
                Phase::Evolve => {
                    if self.evolution_settled() {
                        self.evolved = true;
                        self.start_polish(settings);
                        continue;
                    }
                    if self.generation >= settings.max_generations {
                        self.start_polish(settings);
                        continue;
                    }
                    self.generation += 1;
                    self.trials = self.breed(size);
                    return self.trials.clone();
                }
                Phase::Polish => {
                    let mut out = Vec::new();
                    for s in self.simplices.iter_mut().filter(|s| !s.done) {
                        if s.new_vertices {
                            out.extend(s.asked.iter().cloned());
                        } else {
                            out.extend(s.ask(settings.tolerance, max_polish));
                        }
                    }
                    if out.is_empty() && self.simplices.iter().all(|s| s.done) {
                        self.phase = Phase::Done;
                        continue;
                    }
                    return out;
                }
                Phase::Done => return Vec::new(),
            }
        }
    }

    fn tell(&mut self, points: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) {
        match self.phase {
            Phase::Sample => {
                self.population = points.into_iter().zip(evaluations).collect();
                self.sample = self.population.clone();
                self.phase = Phase::Evolve;
            }
            Phase::Evolve => {
                // Deferred updating: each trial against its own target, all at once.
                for (i, (u, e)) in points.into_iter().zip(evaluations).enumerate() {
                    if !beats(&self.population[i].1, &e) {
                        self.population[i] = (u, e);
                    }
                }
            }
            Phase::Polish => {
                let mut evaluations = evaluations.into_iter();
                for s in self.simplices.iter_mut().filter(|s| !s.done) {
                    let k = s.asked.len();
                    s.tell(evaluations.by_ref().take(k).collect());
                }
            }
            Phase::Done => {}
        }
    }

    fn best_of(members: &[(Vec<f64>, Evaluation)]) -> usize {
        (0..members.len()).fold(0, |b, i| if beats(&members[i].1, &members[b].1) { i } else { b })
    }

    /// rand/1/bin with dithered F in [0.5, 1) and crossover 0.7; a coordinate outside the
    /// cube is redrawn uniformly (scipy's handling). rand/1/bin, not scipy's default
    /// best/1/bin: over 20 seeds best/1/bin missed Rastrigin's global minimum in 4 and 5
    /// dimensions 2 and 3 times, rand/1/bin never (at about twice the evaluations).
    fn breed(&mut self, size: usize) -> Vec<Vec<f64>> {
        let f = 0.5 + 0.5 * self.random.uniform();
        let n = self.population[0].0.len();
        (0..size)
            .map(|i| {
                let pick = |random: &mut Random, not: &[usize]| loop {
                    let j = random.below(size);
                    if !not.contains(&j) {
                        return j;
                    }
                };
                let r0 = pick(&mut self.random, &[i]);
                let r1 = pick(&mut self.random, &[i, r0]);
                let r2 = pick(&mut self.random, &[i, r0, r1]);
                let forced = self.random.below(n);
                let target = &self.population[i].0;
                let (base, a, b) = (&self.population[r0].0, &self.population[r1].0, &self.population[r2].0);
                (0..n)
                    .map(|d| {
                        let cross = d == forced || self.random.uniform() < 0.7;
                        let v = if cross { base[d] + f * (a[d] - b[d]) } else { target[d] };
                        if (0.0..=1.0).contains(&v) {
                            v
                        } else {
                            self.random.uniform()
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// scipy's criterion (objective standard deviation <= 0.01 |mean|, every member
    /// feasible) or the population collapsed to within 1e-3 of the cube.
    fn evolution_settled(&self) -> bool {
        let pop = &self.population;
        let m = pop.len() as f64;
        let all_feasible = pop.iter().all(|(_, e)| e.feasible() && value(e).is_finite());
        let agree = all_feasible && {
            let mean = pop.iter().map(|(_, e)| value(e)).sum::<f64>() / m;
            let var = pop.iter().map(|(_, e)| (value(e) - mean).powi(2)).sum::<f64>() / m;
            var.sqrt() <= 0.01 * mean.abs()
        };
        let n = pop[0].0.len();
        let collapsed = (0..n).all(|d| {
            let (lo, hi) = pop
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (u, _)| (lo.min(u[d]), hi.max(u[d])));
            hi - lo <= 1e-3
        });
        agree || collapsed
    }

    /// Polish from the evolution's best and the best sample points at least 0.1 of the cube
    /// apart (in every coordinate's largest difference) from the starts chosen before them.
    fn start_polish(&mut self, settings: &Settings) {
        let mut starts = vec![self.population[Self::best_of(&self.population)].clone()];
        let mut order: Vec<usize> = (0..self.sample.len()).collect();
        order.sort_by(|&a, &b| {
            let (ea, eb) = (&self.sample[a].1, &self.sample[b].1);
            if beats(ea, eb) {
                std::cmp::Ordering::Less
            } else if beats(eb, ea) {
                std::cmp::Ordering::Greater
            } else {
                a.cmp(&b)
            }
        });
        let distance = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        for i in order {
            if starts.len() >= settings.starts.max(1) {
                break;
            }
            let candidate = &self.sample[i];
            if starts.iter().all(|(u, _)| distance(u, &candidate.0) >= 0.1) {
                starts.push(candidate.clone());
            }
        }
        self.simplices = starts
            .into_iter()
            .map(|(u, e)| {
                // The start is evaluated; the other vertices are, in the first polish round.
                let asked = Simplex::initial(&u).split_off(1);
                let vertices = vec![(u, e)];
                Simplex { vertices, iterations: 0, done: false, converged: false, asked, new_vertices: true }
            })
            .collect();
        self.phase = Phase::Polish;
    }

    fn outcome(self, cube: &Cube<'_>) -> Outcome {
        let polished: Vec<&(Vec<f64>, Evaluation)> = self.simplices.iter().map(|s| &s.vertices[0]).collect();
        let evaluations = self.seen.len();
        if polished.is_empty() {
            // Stopped before any polish (a read-only drive ends with an error instead).
            return Outcome {
                x: Vec::new(),
                evaluation: Evaluation { objectives: vec![f64::NAN], violation: f64::INFINITY },
                evaluations,
                converged: false,
                starts: 0,
                starts_agreed: 0,
                on_bound: Vec::new(),
            };
        }
        let best =
            (0..polished.len()).fold(0, |b, i| if beats(&polished[i].1, &polished[b].1) { i } else { b });
        let (u, evaluation) = polished[best];
        let fb = value(evaluation);
        let starts_agreed = polished
            .iter()
            .filter(|(_, e)| {
                e.violation == evaluation.violation && (value(e) - fb).abs() <= AGREEMENT * fb.abs()
            })
            .count();
        let x = cube.to_box(u);
        Outcome {
            on_bound: on_bound(cube.variables, cube.scales, &x),
            x,
            evaluation: evaluation.clone(),
            evaluations,
            converged: self.evolved && self.simplices[best].converged,
            starts: polished.len(),
            starts_agreed,
        }
    }
}
