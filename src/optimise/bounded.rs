//! A deterministic bounded minimiser of one objective: compass (pattern) search, as analysed
//! by Kolda, Lewis & Torczon, "Optimization by direct search", SIAM Review 45(3), 2003.
//!
//! Start from the best point of a small grid over the box (each variable at its lower bound,
//! centre and upper bound while that is at most 81 points; the centre alone otherwise), then
//! poll x +/- step_i e_i for every variable i and the diagonals x +/- step_i e_i +/- step_j e_j
//! of every pair (with coordinate directions alone, the search stalls where a constraint's edge
//! runs across the axes: Kolda et al. Sec. 8.1), each clipped into the box and whole numbers
//! kept whole. Move to the best poll point that beats x; when none does, halve every step. Stop when
//! each step is below `tolerance` times its variable's range (a whole-number variable: below
//! 1), or after `max_iterations` polls. Constraints by Deb's feasibility rule: less violation
//! first, then the lower objective. No randomness: the same inputs give the same optimum.
//!
//! Many independent searches (one per swept value of a `for_each:`) advance together, so each
//! round of polls of all of them is one batch of evaluations.

use super::{Evaluation, Variable};
use std::collections::HashMap;

#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The first poll step, as a fraction of each variable's range.
    pub initial_step: f64,
    /// Stop when every step is below this fraction of its variable's range.
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { initial_step: 0.25, tolerance: 1e-3, max_iterations: 200 }
    }
}

/// The best point one search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub x: Vec<f64>,
    pub evaluation: Evaluation,
    /// Distinct points evaluated by this search.
    pub evaluations: usize,
    /// Whether the steps shrank below the tolerance (false: stopped by `max_iterations`).
    pub converged: bool,
}

/// Deb's feasibility rule on one objective: is `a` better than `b`?
pub fn better(a: &Evaluation, b: &Evaluation) -> bool {
    if a.violation != b.violation {
        return a.violation < b.violation;
    }
    a.objectives[0] < b.objectives[0]
}

struct Search {
    x: Vec<f64>,
    best: Option<Evaluation>,
    step: Vec<f64>,
    seen: HashMap<Vec<u64>, Evaluation>,
    done: bool,
    converged: bool,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The starting grid of the box.
fn start_points(variables: &[Variable]) -> Vec<Vec<f64>> {
    let levels = |v: &Variable| -> Vec<f64> {
        let mut out = vec![v.repair(v.lower), v.repair(0.5 * (v.lower + v.upper)), v.repair(v.upper)];
        out.dedup();
        out
    };
    let total: usize = variables.iter().map(|v| levels(v).len()).product();
    if total > 81 {
        return vec![variables.iter().map(|v| v.repair(0.5 * (v.lower + v.upper))).collect()];
    }
    let mut out: Vec<Vec<f64>> = vec![Vec::new()];
    for v in variables {
        out = out
            .into_iter()
            .flat_map(|p| levels(v).into_iter().map(move |l| [p.clone(), vec![l]].concat()))
            .collect();
    }
    out
}

/// Minimises `problems` independent problems over the same box. `evaluate(round, batch)`
/// evaluates (problem, point) pairs in order; the first objective is minimised.
pub fn minimise<E>(
    problems: usize,
    variables: &[Variable],
    settings: &Settings,
    mut evaluate: impl FnMut(usize, &[(usize, Vec<f64>)]) -> Result<Vec<Evaluation>, E>,
) -> Result<Vec<Outcome>, E> {
    let range: Vec<f64> = variables.iter().map(|v| v.upper - v.lower).collect();
    let mut searches: Vec<Search> = (0..problems)
        .map(|_| Search {
            x: Vec::new(),
            best: None,
            step: range.iter().map(|r| r * settings.initial_step).collect(),
            seen: HashMap::new(),
            done: false,
            converged: false,
        })
        .collect();
    let starts = start_points(variables);
    let mut round = 0;
    loop {
        // This round's points of every live search, each point once per search.
        let mut batch: Vec<(usize, Vec<f64>)> = Vec::new();
        for (p, s) in searches.iter().enumerate().filter(|(_, s)| !s.done) {
            let points: Vec<Vec<f64>> = if round == 0 { starts.clone() } else { polls(s, variables) };
            for x in points {
                if !s.seen.contains_key(&bits(&x)) && !batch.iter().any(|(q, y)| *q == p && *y == x) {
                    batch.push((p, x));
                }
            }
        }
        let evaluated = if batch.is_empty() { Vec::new() } else { evaluate(round, &batch)? };
        for ((p, x), e) in batch.into_iter().zip(evaluated) {
            searches[p].seen.insert(bits(&x), e);
        }
        let mut live = false;
        for s in searches.iter_mut().filter(|s| !s.done) {
            let candidates: Vec<Vec<f64>> = if round == 0 { starts.clone() } else { polls(s, variables) };
            let mut moved = false;
            for x in candidates {
                let e = &s.seen[&bits(&x)];
                if s.best.as_ref().is_none_or(|b| better(e, b)) {
                    s.best = Some(e.clone());
                    s.x = x;
                    moved = true;
                }
            }
            if round > 0 && !moved {
                for step in &mut s.step {
                    *step *= 0.5;
                }
            }
            let small = s.step.iter().zip(variables).zip(&range).all(|((step, v), r)| {
                if v.integer {
                    *step < 1.0
                } else {
                    *step <= settings.tolerance * r
                }
            });
            s.converged = small;
            s.done = small || round >= settings.max_iterations;
            live |= !s.done;
        }
        round += 1;
        if !live {
            break;
        }
    }
    Ok(searches
        .into_iter()
        .map(|s| Outcome {
            evaluations: s.seen.len(),
            converged: s.converged,
            evaluation: s.best.unwrap_or(Evaluation { objectives: vec![f64::NAN], violation: f64::INFINITY }),
            x: s.x,
        })
        .collect())
}

/// The poll points around a search's current point: +step, then -step, per variable; then
/// the four diagonals of each pair of variables.
fn polls(s: &Search, variables: &[Variable]) -> Vec<Vec<f64>> {
    let steps: Vec<Option<f64>> = variables
        .iter()
        .zip(&s.step)
        .map(|(v, &step)| match v.integer {
            true if step < 1.0 => None,
            true => Some(step.round()),
            false if step > 0.0 => Some(step),
            false => None,
        })
        .collect();
    let mut directions: Vec<Vec<(usize, f64)>> = Vec::new();
    for i in 0..variables.len() {
        for sign in [1.0, -1.0] {
            directions.push(vec![(i, sign)]);
        }
    }
    for i in 0..variables.len() {
        for j in i + 1..variables.len() {
            for (a, b) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                directions.push(vec![(i, a), (j, b)]);
            }
        }
    }
    let mut out = Vec::new();
    for d in directions {
        if d.iter().any(|&(i, _)| steps[i].is_none()) {
            continue;
        }
        let mut y = s.x.clone();
        for &(i, sign) in &d {
            y[i] = variables[i].repair(s.x[i] + sign * steps[i].unwrap_or(0.0));
        }
        if y != s.x && !out.contains(&y) {
            out.push(y);
        }
    }
    out
}
