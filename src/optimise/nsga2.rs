//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan, "A fast and elitist multiobjective genetic
//! algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2), 2002), as the paper and its authors'
//! reference C code (nsga2-v1.1, Kanpur) define it:
//!
//! - fast non-dominated sort (Sec. III-A) under constraint domination (Sec. VI);
//! - crowding distance (Sec. III-B), boundary members infinitely far;
//! - binary tournament: domination first, then the larger crowding distance, then a coin
//!   (the C code's `tournament`), over two random permutations of the population;
//! - simulated binary crossover (Deb & Agrawal 1995), bounded form, pc = 0.9, eta_c = 20,
//!   each variable crossed with probability 1/2;
//! - polynomial mutation (Deb & Goyal 1996), bounded form, pm = 1/n, eta_m = 20;
//! - elitist survival: parents and offspring together (2N), filled front by front, the last
//!   front cut by crowding distance.
//!
//! Two additions to Deb's algorithm, both off in [`Settings::new`]: the initial population
//! may start from given designs ([`Settings::seeds`], the rest drawn at random), and the run
//! may stop once its front has stopped growing ([`Stagnation`]): the hypervolume of the best
//! front seen so far (the feasible designs no evaluation dominates), set against the one
//! `window` generations before on their common scale, rose by less than `tolerance` (relative). Where the run reaches
//! `generations` first, [`History::converged`] says whether it was still rising.
//!
//! Whole-number variables are varied as reals and rounded to the nearest whole number inside
//! their bounds before evaluation (the candidate that is evaluated is the one that is kept).
//! Each generation's offspring are evaluated as one batch by the caller.

use super::{constrained_dominates, Evaluation, Random, Variable};

/// The algorithm's settings; [`Settings::new`] gives Deb's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub population: usize,
    /// Generations of offspring after the initial population: `population * (generations + 1)`
    /// evaluations in all.
    pub generations: usize,
    pub seed: u64,
    pub crossover_probability: f64,
    pub crossover_eta: f64,
    /// Per variable; `None` is 1 / (number of variables).
    pub mutation_probability: Option<f64>,
    pub mutation_eta: f64,
    /// Designs the initial population starts from (repaired into the bounds, each once, at
    /// most `population`); the rest is drawn at random.
    pub seeds: Vec<Vec<f64>>,
    /// When to stop before `generations`; `None`: run them all.
    pub stagnation: Option<Stagnation>,
}

/// The generation cap of [`Settings::sized`].
pub const DEFAULT_GENERATIONS: usize = 200;
/// The relative hypervolume gain below which [`Settings::sized`] stops.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;
/// The generations [`Settings::sized`] measures that gain over.
pub const DEFAULT_WINDOW: usize = 10;

/// The stop on a front that no longer grows: the relative hypervolume gain over `window`
/// generations ([`super::hypervolume::relative_gain`]) below `tolerance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stagnation {
    pub tolerance: f64,
    pub window: usize,
}

impl Settings {
    /// Sized from the number of variables `n` where the spec does not say: a population of
    /// 10 n, at least 40, rounded up to a multiple of 4 (Deb's tournaments take four at a time);
    /// at most [`DEFAULT_GENERATIONS`] generations, stopping once the front's hypervolume
    /// gained less than [`DEFAULT_TOLERANCE`] over [`DEFAULT_WINDOW`] generations.
    pub fn sized(n: usize, seed: u64) -> Settings {
        let population = (10 * n).max(40).div_ceil(4) * 4;
        Settings {
            stagnation: Some(Stagnation { tolerance: DEFAULT_TOLERANCE, window: DEFAULT_WINDOW }),
            ..Settings::new(population, DEFAULT_GENERATIONS, seed)
        }
    }

    pub fn new(population: usize, generations: usize, seed: u64) -> Settings {
        Settings {
            population,
            generations,
            seed,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            seeds: Vec::new(),
            stagnation: None,
        }
    }
}

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub x: Vec<f64>,
    pub evaluation: Evaluation,
}

/// Everything a run saw.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// Batch g: the candidates evaluated in generation g (0: the initial population).
    pub batches: Vec<Vec<Candidate>>,
    /// The population after survival in generation g, as (batch, index) into `batches`.
    pub populations: Vec<Vec<(usize, usize)>>,
    /// Per generation: the relative hypervolume gain of its feasible front over the front
    /// `window` generations before (NaN for the first `window`; without [`Stagnation`], empty).
    pub gains: Vec<f64>,
    /// With [`Stagnation`]: whether the last gain is below its tolerance (the front stopped
    /// growing); false for a run that reached `generations` while its front still grew.
    pub converged: Option<bool>,
    /// The first `seeded` candidates of batch 0 are [`Settings::seeds`].
    pub seeded: usize,
}

impl History {
    pub fn candidate(&self, at: (usize, usize)) -> &Candidate {
        &self.batches[at.0][at.1]
    }

    /// The final population's first front (constraint domination), each design once, in
    /// population order: the Pareto set the run found. The seeded designs are set beside the
    /// population, so a seed that crowding dropped still stands on the front unless a member
    /// dominates it: no front is worse than a design it started from.
    pub fn front(&self) -> Vec<(usize, usize)> {
        let Some(population) = self.populations.last() else { return Vec::new() };
        let mut last = population.clone();
        last.extend((0..self.seeded).map(|i| (0, i)).filter(|at| !population.contains(at)));
        let evaluations: Vec<Evaluation> =
            last.iter().map(|&at| self.candidate(at).evaluation.clone()).collect();
        let mut out: Vec<(usize, usize)> = Vec::new();
        for i in super::non_dominated(&evaluations) {
            let x = &self.candidate(last[i]).x;
            if !out.iter().any(|&at| &self.candidate(at).x == x) {
                out.push(last[i]);
            }
        }
        out
    }
}

/// The settings a run cannot work with.
pub fn check(variables: &[Variable], settings: &Settings) -> Result<(), String> {
    if settings.population < 4 {
        return Err(format!("population must be at least 4, got {}", settings.population));
    }
    if variables.is_empty() {
        return Err("no variables".into());
    }
    for (i, v) in variables.iter().enumerate() {
        if !(v.lower.is_finite() && v.upper.is_finite() && v.lower <= v.upper) {
            return Err(format!("variable {i}: bounds [{}, {}] are not an interval", v.lower, v.upper));
        }
        if v.integer && v.lower.ceil() > v.upper.floor() {
            return Err(format!("variable {i}: no whole number in [{}, {}]", v.lower, v.upper));
        }
    }
    Ok(())
}

/// Runs NSGA-II. `evaluate(generation, candidates)` evaluates one generation's batch, in
/// order; its error stops the run (nothing after it is drawn).
pub fn run<E>(
    variables: &[Variable],
    settings: &Settings,
    mut evaluate: impl FnMut(usize, &[Vec<f64>]) -> Result<Vec<Evaluation>, E>,
) -> Result<History, E> {
    let n = settings.population;
    let mut rng = Random::new(settings.seed);
    let pm = settings.mutation_probability.unwrap_or(1.0 / variables.len() as f64);
    let mut initial: Vec<Vec<f64>> = Vec::with_capacity(n);
    for seed in &settings.seeds {
        let x: Vec<f64> = variables.iter().zip(seed).map(|(v, &x)| v.repair(x)).collect();
        if x.len() == variables.len() && initial.len() < n && !initial.contains(&x) {
            initial.push(x);
        }
    }
    let seeded = initial.len();
    while initial.len() < n {
        initial.push(variables.iter().map(|v| v.repair(rng.between(v.lower, v.upper))).collect());
    }
    let mut history =
        History { batches: Vec::new(), populations: Vec::new(), gains: Vec::new(), converged: None, seeded };
    let evaluated = evaluate(0, &initial)?;
    history.batches.push(zip_batch(initial, evaluated));
    // The initial population is ranked for the first tournament (Deb 2002, Sec. III-C).
    let mut population: Vec<(usize, usize)> = (0..n).map(|i| (0, i)).collect();
    let mut crowding = crowding_of(&history, &population);
    history.populations.push(population.clone());
    let mut gains = Gains::new(settings.stagnation);
    gains.push(&history);
    for generation in 1..=settings.generations {
        if gains.stagnated() {
            break;
        }
        let mut offspring: Vec<Vec<f64>> = Vec::with_capacity(n + 3);
        for _ in 0..2 {
            let order = permutation(&mut rng, n);
            let mut i = 0;
            while i < n && offspring.len() < n {
                let pick = |k: usize| order[(i + k) % n];
                let a = tournament(&mut rng, &history, &population, &crowding, pick(0), pick(1));
                let b = tournament(&mut rng, &history, &population, &crowding, pick(2), pick(3));
                let (c1, c2) = sbx(
                    &mut rng,
                    variables,
                    settings,
                    &history.candidate(population[a]).x,
                    &history.candidate(population[b]).x,
                );
                for mut child in [c1, c2] {
                    mutate(&mut rng, variables, pm, settings.mutation_eta, &mut child);
                    for (x, v) in child.iter_mut().zip(variables) {
                        *x = v.repair(*x);
                    }
                    offspring.push(child);
                }
                i += 4;
            }
        }
        offspring.truncate(n);
        let evaluated = evaluate(generation, &offspring)?;
        history.batches.push(zip_batch(offspring, evaluated));
        let mut union = population.clone();
        union.extend((0..n).map(|i| (generation, i)));
        population = survivors(&history, &union, n);
        crowding = crowding_of(&history, &population);
        history.populations.push(population.clone());
        gains.push(&history);
    }
    history.converged = settings.stagnation.map(|_| gains.stagnated());
    history.gains = gains.gains;
    Ok(history)
}

/// The best front seen by each generation (the feasible designs no evaluation so far
/// dominates: an archive, so it never loses ground, where the population's front can lose a
/// point to crowding) and its relative hypervolume gain over the one `window` generations before.
struct Gains {
    stagnation: Option<Stagnation>,
    fronts: Vec<Vec<Vec<f64>>>,
    gains: Vec<f64>,
}

impl Gains {
    fn new(stagnation: Option<Stagnation>) -> Gains {
        Gains { stagnation, fronts: Vec::new(), gains: Vec::new() }
    }

    /// Takes in the latest batch of `history`.
    fn push(&mut self, history: &History) {
        let Some(Stagnation { window, .. }) = self.stagnation else { return };
        let latest = history.batches.last().map_or(&[][..], Vec::as_slice);
        let seen: Vec<Evaluation> = self
            .fronts
            .last()
            .into_iter()
            .flatten()
            .map(|o| Evaluation { objectives: o.clone(), violation: 0.0 })
            .chain(latest.iter().map(|c| c.evaluation.clone()).filter(Evaluation::feasible))
            .collect();
        let seen: Vec<&Evaluation> = seen.iter().collect();
        let mut front: Vec<Vec<f64>> = fronts(&seen)
            .first()
            .map_or_else(Vec::new, |f| f.iter().map(|&i| seen[i].objectives.clone()).collect());
        // Each point once: a design evaluated again must not grow the archive.
        front.sort_by(|a, b| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        front.dedup();
        let gain = match self.fronts.len().checked_sub(window) {
            Some(then) if window > 0 => super::hypervolume::relative_gain(&self.fronts[then], &front),
            _ => f64::NAN,
        };
        self.fronts.push(front);
        self.gains.push(gain);
    }

    /// The last gain is known and below the tolerance.
    fn stagnated(&self) -> bool {
        match (self.stagnation, self.gains.last()) {
            (Some(s), Some(&g)) => g < s.tolerance,
            _ => false,
        }
    }
}

fn zip_batch(xs: Vec<Vec<f64>>, evaluations: Vec<Evaluation>) -> Vec<Candidate> {
    xs.into_iter().zip(evaluations).map(|(x, evaluation)| Candidate { x, evaluation }).collect()
}

/// Fisher-Yates shuffle of 0..n.
fn permutation(rng: &mut Random, n: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        out.swap(i, rng.below(i + 1));
    }
    out
}

/// Deb's binary tournament between population members `i` and `j`.
fn tournament(
    rng: &mut Random,
    history: &History,
    population: &[(usize, usize)],
    crowding: &[f64],
    i: usize,
    j: usize,
) -> usize {
    let (a, b) = (&history.candidate(population[i]).evaluation, &history.candidate(population[j]).evaluation);
    if constrained_dominates(a, b) {
        return i;
    }
    if constrained_dominates(b, a) {
        return j;
    }
    if crowding[i] > crowding[j] {
        return i;
    }
    if crowding[j] > crowding[i] {
        return j;
    }
    if rng.uniform() <= 0.5 {
        i
    } else {
        j
    }
}

/// The non-dominated fronts, best first, as indices into `evaluations` in ascending order
/// within a front: those of the fast non-dominated sort ([`fronts_by_counting`], Deb 2002),
/// found by efficient non-dominated sorting with sequential search (ENS-SS, Zhang et al. 2015,
/// IEEE TEVC 19(2)). The candidates are taken in an order in which none can be dominated by a
/// later one (feasible first, by objectives lexicographically; then infeasible by violation), and
/// each joins the first front none of whose members dominates it: a front is compared with only
/// until a dominating member is found, instead of every pair (the sort was a ninth of `plan`
/// on a 100,000-evaluation study). Lexicographic order is consistent with dominance only
/// without NaN, so an objective that is NaN takes the counting sort.
pub fn fronts(evaluations: &[&Evaluation]) -> Vec<Vec<usize>> {
    if evaluations.iter().any(|e| e.objectives.iter().any(|x| x.is_nan()) || e.violation.is_nan()) {
        return fronts_by_counting(evaluations);
    }
    let mut order: Vec<usize> = (0..evaluations.len()).collect();
    order.sort_by(|&a, &b| {
        let (x, y) = (evaluations[a], evaluations[b]);
        let by_violation = match (x.feasible(), y.feasible()) {
            (true, true) => std::cmp::Ordering::Equal,
            _ => (!x.feasible()).cmp(&!y.feasible()).then(x.violation.total_cmp(&y.violation)),
        };
        let by_objectives = || // As dominance compares: -0 and 0 alike (no NaN here).
            x.objectives.iter().zip(&y.objectives).filter_map(|(p, q)| p.partial_cmp(q)).find(|o| o.is_ne());
        by_violation.then_with(|| by_objectives().unwrap_or(std::cmp::Ordering::Equal)).then(a.cmp(&b))
    });
    // With two objectives the latest member alone decides: along a front (all feasible, or
    // all of one violation) the first objective rises and the second falls, ties aside, so a
    // member that dominates the next one in lexicographic order would dominate the latest too.
    let two = evaluations.iter().all(|e| e.objectives.len() == 2);
    let mut out: Vec<Vec<usize>> = Vec::new();
    for s in order {
        let dominated = |front: &Vec<usize>| {
            let by = |&m: &usize| super::domination(evaluations[m], evaluations[s]) == Some(true);
            match front.last() {
                Some(latest) if two => by(latest),
                // The latest members first: the likeliest to dominate the next in that order.
                _ => front.iter().rev().any(by),
            }
        };
        match out.iter().position(|front| !dominated(front)) {
            Some(k) => out[k].push(s),
            None => out.push(vec![s]),
        }
    }
    for front in &mut out {
        front.sort_unstable();
    }
    out
}

/// Fast non-dominated sort (Deb 2002, Sec. III-A): the fronts, best first, as indices into
/// `evaluations` in ascending order within a front. Every pair is compared; [`fronts`] gives
/// the same fronts with fewer comparisons, and this where it cannot (a NaN objective).
pub fn fronts_by_counting(evaluations: &[&Evaluation]) -> Vec<Vec<usize>> {
    let n = evaluations.len();
    let mut dominated_by: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    for p in 0..n {
        for q in p + 1..n {
            match super::domination(evaluations[p], evaluations[q]) {
                Some(true) => {
                    dominated_by[p].push(q);
                    count[q] += 1;
                }
                Some(false) => {
                    dominated_by[q].push(p);
                    count[p] += 1;
                }
                None => {}
            }
        }
    }
    let mut out = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&p| count[p] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &p in &current {
            for &q in &dominated_by[p] {
                count[q] -= 1;
                if count[q] == 0 {
                    next.push(q);
                }
            }
        }
        next.sort_unstable();
        out.push(std::mem::take(&mut current));
        current = next;
    }
    out
}

/// Crowding distance of each member of one front (Deb 2002, Sec. III-B): per objective, the
/// normalised gap between its neighbours; the extremes of any objective are infinite.
pub fn crowding_distance(front: &[&Evaluation]) -> Vec<f64> {
    let n = front.len();
    let mut distance = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = front[0].objectives.len();
    for k in 0..m {
        let mut order: Vec<usize> = (0..n).collect();
        // Ties by index, so the same front always gives the same distances.
        order.sort_by(|&a, &b| front[a].objectives[k].total_cmp(&front[b].objectives[k]).then(a.cmp(&b)));
        let (lo, hi) = (front[order[0]].objectives[k], front[order[n - 1]].objectives[k]);
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        if hi > lo {
            for w in 1..n - 1 {
                let gap = front[order[w + 1]].objectives[k] - front[order[w - 1]].objectives[k];
                distance[order[w]] += gap / (hi - lo);
            }
        }
    }
    distance
}

/// Each member's crowding distance within its front (the tournament's second criterion).
fn crowding_of(history: &History, members: &[(usize, usize)]) -> Vec<f64> {
    let evaluations: Vec<&Evaluation> = members.iter().map(|&at| &history.candidate(at).evaluation).collect();
    let mut crowding = vec![0.0; members.len()];
    for front in fronts(&evaluations) {
        let of_front: Vec<&Evaluation> = front.iter().map(|&i| evaluations[i]).collect();
        for (&i, d) in front.iter().zip(crowding_distance(&of_front)) {
            crowding[i] = d;
        }
    }
    crowding
}

/// Elitist survival (Deb 2002, Sec. III-C): whole fronts while they fit, then the last
/// front's members by decreasing crowding distance (ties by position).
fn survivors(history: &History, union: &[(usize, usize)], n: usize) -> Vec<(usize, usize)> {
    let evaluations: Vec<&Evaluation> = union.iter().map(|&at| &history.candidate(at).evaluation).collect();
    let mut out = Vec::with_capacity(n);
    for front in fronts(&evaluations) {
        if out.len() + front.len() <= n {
            out.extend(front.iter().map(|&i| union[i]));
            if out.len() == n {
                break;
            }
            continue;
        }
        let of_front: Vec<&Evaluation> = front.iter().map(|&i| evaluations[i]).collect();
        let distance = crowding_distance(&of_front);
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| distance[b].total_cmp(&distance[a]).then(a.cmp(&b)));
        out.extend(order.iter().take(n - out.len()).map(|&w| union[front[w]]));
        break;
    }
    out
}

/// Bounded simulated binary crossover of two parents (the reference code's `realcross`).
fn sbx(
    rng: &mut Random,
    variables: &[Variable],
    settings: &Settings,
    p1: &[f64],
    p2: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let (mut c1, mut c2) = (p1.to_vec(), p2.to_vec());
    if rng.uniform() > settings.crossover_probability {
        return (c1, c2);
    }
    let eta = settings.crossover_eta;
    for (i, v) in variables.iter().enumerate() {
        if rng.uniform() > 0.5 || (p1[i] - p2[i]).abs() <= 1e-14 {
            continue;
        }
        let (y1, y2) = (p1[i].min(p2[i]), p1[i].max(p2[i]));
        let (yl, yu) = (v.lower, v.upper);
        let r = rng.uniform();
        let spread = |beta: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if r <= 1.0 / alpha {
                (r * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - r * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let low = 0.5 * ((y1 + y2) - spread(1.0 + 2.0 * (y1 - yl) / (y2 - y1)) * (y2 - y1));
        let high = 0.5 * ((y1 + y2) + spread(1.0 + 2.0 * (yu - y2) / (y2 - y1)) * (y2 - y1));
        let (low, high) = (low.clamp(yl, yu), high.clamp(yl, yu));
        if rng.uniform() <= 0.5 {
            (c1[i], c2[i]) = (high, low);
        } else {
            (c1[i], c2[i]) = (low, high);
        }
    }
    (c1, c2)
}

/// Bounded polynomial mutation (the reference code's `realmutate`).
fn mutate(rng: &mut Random, variables: &[Variable], pm: f64, eta: f64, x: &mut [f64]) {
    for (y, v) in x.iter_mut().zip(variables) {
        if rng.uniform() > pm {
            continue;
        }
        let (yl, yu) = (v.lower, v.upper);
        if yu <= yl {
            continue;
        }
        let (d1, d2) = ((*y - yl) / (yu - yl), (yu - *y) / (yu - yl));
        let r = rng.uniform();
        let power = 1.0 / (eta + 1.0);
        let dq = if r <= 0.5 {
            let val = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - d1).powf(eta + 1.0);
            val.powf(power) - 1.0
        } else {
            let val = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - val.powf(power)
        };
        *y = (*y + dq * (yu - yl)).clamp(yl, yu);
    }
}
