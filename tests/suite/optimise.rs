//! The optimisers against known truths: NSGA-II on the ZDT fronts (Zitzler, Deb & Thiele 2000)
//! and the constrained Srinivas problem (Srinivas & Deb 1994), whose Pareto sets are known in
//! closed form; the hypervolume against hand-computed areas and volumes; the pattern search
//! against known minima. Population, generations and the hypervolume reached are stated in
//! each test.

use inerterlab::optimise::hypervolume::{common_scale, first_at, hypervolume};
use inerterlab::optimise::nsga2::{self, crowding_distance, fronts, History, Settings};
use inerterlab::optimise::{bounded, Evaluation, Variable};
use std::convert::Infallible;

fn free(objectives: Vec<f64>) -> Evaluation {
    Evaluation { objectives, violation: 0.0 }
}

fn solve(variables: &[Variable], settings: &Settings, f: impl Fn(&[f64]) -> Evaluation) -> History {
    let out =
        nsga2::run(variables, settings, |_, batch| Ok::<_, Infallible>(batch.iter().map(|x| f(x)).collect()));
    match out {
        Ok(h) => h,
        Err(never) => match never {},
    }
}

fn front_objectives(h: &History) -> Vec<Vec<f64>> {
    h.front().iter().map(|&at| h.candidate(at).evaluation.objectives.clone()).collect()
}

/// ZDT1/ZDT2 with 30 variables in [0, 1]: f1 = x1, g = 1 + 9 sum(x2..x30)/29, and
/// f2 = g (1 - sqrt(f1/g)) (ZDT1) or g (1 - (f1/g)^2) (ZDT2). The Pareto front has g = 1.
fn zdt(x: &[f64], convex: bool) -> Evaluation {
    let f1 = x[0];
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    let h = if convex { 1.0 - (f1 / g).sqrt() } else { 1.0 - (f1 / g).powi(2) };
    free(vec![f1, g * h])
}

#[test]
fn zdt1_converges_to_two_thirds() {
    // Population 100, 250 generations (25,100 evaluations). The true front's hypervolume at
    // (1, 1) is the integral of sqrt(f1), 2/3; 100 points on it can reach about 0.662.
    let vars = vec![Variable::real(0.0, 1.0); 30];
    let h = solve(&vars, &Settings::new(100, 250, 1), |x| zdt(x, true));
    let hv = hypervolume(&front_objectives(&h), &[1.0, 1.0]);
    eprintln!("ZDT1: pop 100, 250 generations: hypervolume {hv:.4} (ideal 0.6667)");
    assert!(hv > 0.655 && hv < 2.0 / 3.0, "{hv}");
    assert_eq!(h.batches.len(), 251);
    assert!(h.batches.iter().all(|b| b.len() == 100));
}

#[test]
fn zdt2_converges_to_one_third() {
    // Population 100, 250 generations; ideal hypervolume at (1, 1): the integral of f1^2, 1/3.
    let vars = vec![Variable::real(0.0, 1.0); 30];
    let h = solve(&vars, &Settings::new(100, 250, 7), |x| zdt(x, false));
    let hv = hypervolume(&front_objectives(&h), &[1.0, 1.0]);
    eprintln!("ZDT2: pop 100, 250 generations: hypervolume {hv:.4} (ideal 0.3333)");
    assert!(hv > 0.32 && hv < 1.0 / 3.0, "{hv}");
}

/// Srinivas & Deb (1994): f1 = 2 + (x-2)^2 + (y-1)^2, f2 = 9x - (y-1)^2, x, y in [-20, 20],
/// subject to x^2 + y^2 <= 225 and x - 3y + 10 <= 0. On the circle f1 = 2 + r^2 about (2, 1),
/// f2 = 18 + 9 r cos(t) - r^2 sin(t)^2 is least at cos(t) = -9 / (2r), i.e. x = -2.5, wherever
/// that is feasible (y >= 2.5 for g2, so f1 >= 24.5; y <= sqrt(225 - 6.25) for g1, f1 <= 212.4);
/// below, the front runs along g2's edge.
fn srinivas(x: &[f64]) -> Evaluation {
    let (a, b) = (x[0], x[1]);
    let g1 = (a * a + b * b) / 225.0 - 1.0;
    let g2 = (a - 3.0 * b + 10.0) / 10.0;
    Evaluation {
        objectives: vec![2.0 + (a - 2.0).powi(2) + (b - 1.0).powi(2), 9.0 * a - (b - 1.0).powi(2)],
        violation: g1.max(0.0) + g2.max(0.0),
    }
}

#[test]
fn srinivas_constrained_front_is_found() {
    // Population 100, 100 generations (10,100 evaluations), reference (250, 0).
    // The truth: the non-dominated points of a 1000 x 1000 grid of the box.
    let vars = vec![Variable::real(-20.0, 20.0); 2];
    let h = solve(&vars, &Settings::new(100, 100, 3), srinivas);
    let front = h.front();
    assert!(front.len() >= 90, "{}", front.len());
    // Where the true front is the line f1 + f2 = -0.25 (24.5 <= f1 <= 212.4), no design beats
    // it, and the found ones lie on it: median gap 0.2 % of f1, the worst (sparse ends) 2.3 %.
    let mut gaps = Vec::new();
    for &at in &front {
        let c = h.candidate(at);
        assert!(c.evaluation.feasible(), "{c:?}");
        let (f1, f2) = (c.evaluation.objectives[0], c.evaluation.objectives[1]);
        if (25.0..212.0).contains(&f1) {
            gaps.push((f1 + f2 + 0.25) / f1);
        }
    }
    gaps.sort_by(|a, b| a.total_cmp(b));
    assert!(gaps.len() > 50 && gaps[0] >= -1e-12, "{gaps:?}");
    assert!(gaps[gaps.len() / 2] < 0.005 && gaps[gaps.len() - 1] < 0.05, "{gaps:?}");
    let n = 1000;
    let mut grid: Vec<Vec<f64>> = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let x = [-20.0 + 40.0 * i as f64 / n as f64, -20.0 + 40.0 * j as f64 / n as f64];
            let e = srinivas(&x);
            if e.feasible() {
                grid.push(e.objectives);
            }
        }
    }
    let truth = grid;
    let reference = [250.0, 0.0];
    let ideal = hypervolume(&truth, &reference);
    let hv = hypervolume(&front_objectives(&h), &reference);
    eprintln!(
        "Srinivas: pop 100, 100 generations: hypervolume {hv:.1}, grid front's {ideal:.1} ({:.4})",
        hv / ideal
    );
    // The grid's front lies a little behind the true one; NSGA-II's may pass it.
    // 100 points against the grid front's thousands: 0.988 reached.
    assert!(hv / ideal > 0.98 && hv / ideal < 1.01, "{hv} of {ideal}");
}

#[test]
fn same_seed_same_run_and_other_seeds_differ() {
    let vars = vec![Variable::real(0.0, 1.0); 5];
    let a = solve(&vars, &Settings::new(20, 10, 42), |x| zdt(x, true));
    let b = solve(&vars, &Settings::new(20, 10, 42), |x| zdt(x, true));
    let c = solve(&vars, &Settings::new(20, 10, 43), |x| zdt(x, true));
    assert_eq!(a, b);
    let bits = |h: &History| -> Vec<u64> {
        h.batches.iter().flatten().flat_map(|c| c.x.iter().map(|v| v.to_bits())).collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn whole_number_variables_stay_whole_and_in_bounds() {
    let vars = vec![Variable { lower: 2.0, upper: 12.0, integer: true }, Variable::real(0.0, 1.0)];
    let h = solve(&vars, &Settings::new(20, 40, 5), |x| free(vec![(x[0] - 7.0).abs() + x[1], 1.0 - x[1]]));
    for c in h.batches.iter().flatten() {
        assert_eq!(c.x[0].fract(), 0.0, "{:?}", c.x);
        assert!((2.0..=12.0).contains(&c.x[0]) && (0.0..=1.0).contains(&c.x[1]));
    }
    // The front is x0 = 7 for every x1.
    assert!(h.front().iter().all(|&at| h.candidate(at).x[0] == 7.0));
}

#[test]
fn non_dominated_sort_and_crowding_by_hand() {
    let e = |a: f64, b: f64| free(vec![a, b]);
    let evaluations = [e(1.0, 5.0), e(2.0, 2.0), e(3.0, 3.0), e(5.0, 1.0), e(4.0, 4.0), e(6.0, 6.0)];
    let refs: Vec<&Evaluation> = evaluations.iter().collect();
    assert_eq!(fronts(&refs), vec![vec![0, 1, 3], vec![2], vec![4], vec![5]]);
    // Front 0 sorted by f1: (1,5), (2,2), (5,1): the middle one's distance is
    // (5-1)/(5-1) + (5-1)/(5-1) = 2.
    let d = crowding_distance(&[&evaluations[0], &evaluations[1], &evaluations[3]]);
    assert_eq!(d, vec![f64::INFINITY, 2.0, f64::INFINITY]);
    // Constraint domination: any feasible point beats an infeasible one, less violation wins.
    let bad = Evaluation { objectives: vec![0.0, 0.0], violation: 0.5 };
    let worse = Evaluation { objectives: vec![-1.0, -1.0], violation: 1.0 };
    let refs = vec![&bad, &evaluations[5], &worse];
    assert_eq!(fronts(&refs), vec![vec![1], vec![0], vec![2]]);
}

#[test]
fn hypervolume_by_hand() {
    // Two points at reference (4, 4): boxes 3x1 and 1x3 overlapping in 1x1: 5.
    assert_eq!(hypervolume(&[vec![1.0, 3.0], vec![3.0, 1.0]], &[4.0, 4.0]), 5.0);
    // Dominated and outside points add nothing.
    let pts = vec![vec![1.0, 3.0], vec![3.0, 1.0], vec![3.5, 3.5], vec![5.0, 0.0]];
    assert_eq!(hypervolume(&pts, &[4.0, 4.0]), 5.0);
    // 3-D: (0,0,2), (0,2,0), (2,0,0) at (3,3,3): each box 3x3x1 or alike; inclusion-exclusion
    // gives 3*9 - 3*3 + 1 = 19.
    let pts = vec![vec![0.0, 0.0, 2.0], vec![0.0, 2.0, 0.0], vec![2.0, 0.0, 0.0]];
    assert!((hypervolume(&pts, &[3.0, 3.0, 3.0]) - 19.0).abs() < 1e-12);
    // A 3-D single point is its box.
    assert_eq!(hypervolume(&[vec![1.0, 2.0, 0.5]], &[2.0, 3.0, 1.0]), 0.5);
}

#[test]
fn pattern_search_finds_bounded_minima() {
    let vars = vec![Variable::real(-2.0, 2.0), Variable::real(-1.0, 3.0)];
    let settings = bounded::Settings { tolerance: 1e-6, ..Default::default() };
    // Two problems at once: a quadratic bowl inside the box at (a, 0.5), and the same bowl
    // centred outside, whose bounded minimum is on the edge x0 = 2.
    let centres = [0.3, 5.0];
    let mut rounds = 0;
    let out = bounded::minimise(2, &vars, &settings, |_, batch| {
        rounds += 1;
        Ok::<_, Infallible>(
            batch
                .iter()
                .map(|(p, x)| free(vec![(x[0] - centres[*p]).powi(2) + 3.0 * (x[1] - 0.5).powi(2)]))
                .collect(),
        )
    })
    .unwrap();
    assert!((out[0].x[0] - 0.3).abs() < 1e-5 && (out[0].x[1] - 0.5).abs() < 1e-5, "{:?}", out[0]);
    assert!(out[1].x[0] == 2.0 && (out[1].x[1] - 0.5).abs() < 1e-5, "{:?}", out[1]);
    assert!(out.iter().all(|o| o.converged));
    assert!(rounds < 100, "{rounds}");
    // A constraint x0 + x1 >= 2 moves the bowl's optimum onto the line: on x0 + x1 = 2 the
    // gradient (2(x0 - 0.3), 6(x1 - 0.5)) is normal to it at x0 = 0.3 + 3t, x1 = 0.5 + t,
    // 0.8 + 4t = 2: (1.2, 0.8), value 0.81 + 0.27 = 1.08.
    let out = bounded::minimise(1, &vars, &settings, |_, batch| {
        Ok::<_, Infallible>(
            batch
                .iter()
                .map(|(_, x)| Evaluation {
                    objectives: vec![(x[0] - 0.3).powi(2) + 3.0 * (x[1] - 0.5).powi(2)],
                    violation: (2.0 - x[0] - x[1]).max(0.0),
                })
                .collect(),
        )
    })
    .unwrap();
    assert!(out[0].evaluation.feasible());
    let v = out[0].evaluation.objectives[0];
    assert!((1.08 - 1e-9..1.08 * 1.001).contains(&v), "{v} {:?}", out[0].x);
}

#[test]
fn pattern_search_keeps_whole_numbers_whole() {
    let vars = vec![Variable { lower: 1.0, upper: 40.0, integer: true }, Variable::real(0.0, 1.0)];
    let out = bounded::minimise(1, &vars, &Default::default(), |_, batch| {
        for (_, x) in batch {
            assert_eq!(x[0].fract(), 0.0);
        }
        Ok::<_, Infallible>(batch.iter().map(|(_, x)| free(vec![(x[0] - 17.3).powi(2) + x[1]])).collect())
    })
    .unwrap();
    assert_eq!(out[0].x[0], 17.0);
    assert!(out[0].x[1] < 1e-3);
}

/// The fronts comparison's two numbers on fronts whose answers are known by hand. A: the
/// segment from (1, 0) to (0, 1), two designs; B: one design at (0.5, 0.5). The union spans
/// [0, 1] in both objectives, so the common scale is the identity: A dominates two 0.1-wide
/// strips of the 1.1 box, 2 (0.1 x 1.1) - 0.01 = 0.21; B the square 0.6 x 0.6 = 0.36.
#[test]
fn fronts_compare_on_one_scale_and_interpolate_between_designs() {
    let a = vec![(1.0, 0.0), (0.0, 1.0)];
    let b = vec![(0.5, 0.5)];
    let hv = common_scale(&[a.clone(), b.clone()]);
    assert!((hv[0] - 0.21).abs() < 1e-12 && (hv[1] - 0.36).abs() < 1e-12, "{hv:?}");
    // The scale is the union's: the same fronts in other units (x 1000 + 5, x 0.01) give the same.
    let moved = |f: &[(f64, f64)]| f.iter().map(|p| (1000.0 * p.0 + 5.0, 0.01 * p.1)).collect::<Vec<_>>();
    let hv_moved = common_scale(&[moved(&a), moved(&b)]);
    assert!(hv.iter().zip(&hv_moved).all(|(x, y)| (x - y).abs() < 1e-12), "{hv_moved:?}");
    // A third front at (3, 3) widens the scale to [0, 3]: A's designs sit at 1/3, B's at 1/6,
    // the far one at the corner (1, 1). Hypervolume depends on the scale (here A overtakes B),
    // which is why the comparison puts every front on the same one.
    let hv3 = common_scale(&[a.clone(), b.clone(), vec![(3.0, 3.0)]]);
    let side = 1.1 - 1.0 / 3.0;
    let expected = [2.0 * side * 1.1 - side * side, (1.1 - 1.0 / 6.0) * (1.1 - 1.0 / 6.0), 0.1 * 0.1];
    assert!(hv3.iter().zip(expected).all(|(x, e)| (x - e).abs() < 1e-12), "{hv3:?} against {expected:?}");
    // Along A the first objective is 1 - y; at a design exactly, that design; outside, none.
    assert_eq!(first_at(&a, 0.25), Some(0.75));
    assert_eq!(first_at(&a, 1.0), Some(0.0));
    assert_eq!(first_at(&a, 0.0), Some(1.0));
    assert_eq!(first_at(&a, 1.5), None);
    assert_eq!(first_at(&a, -0.1), None);
    assert_eq!(first_at(&b, 0.5), Some(0.5));
    assert_eq!(first_at(&b, 0.6), None);
    assert_eq!(first_at(&[], 0.0), None);
    // Three designs: between the second and third.
    let c = vec![(4.0, 1.0), (2.0, 2.0), (1.0, 4.0)];
    assert_eq!(first_at(&c, 3.0), Some(1.5));
}

/// The one-pass pairwise test the non-dominated sort uses answers as constraint domination
/// does both ways round, on candidates with ties, infeasible ones of equal and unequal
/// violation, and NaN.
#[test]
fn one_pass_domination_agrees_with_constraint_domination_both_ways() {
    use inerterlab::optimise::{constrained_dominates, domination};
    let values = [0.0, 1.0, 2.0, f64::NAN];
    let mut all = Vec::new();
    for a in values {
        for b in values {
            for violation in [0.0, 0.5, 1.0] {
                all.push(Evaluation { objectives: vec![a, b], violation });
            }
        }
    }
    for x in &all {
        for y in &all {
            let want = match (constrained_dominates(x, y), constrained_dominates(y, x)) {
                (true, false) => Some(true),
                (false, true) => Some(false),
                (false, false) => None,
                (true, true) => panic!("both dominate: {x:?} {y:?}"),
            };
            assert_eq!(domination(x, y), want, "{x:?} against {y:?}");
        }
    }
}

/// The fronts by efficient non-dominated sorting equal those of the counting sort (every pair
/// compared, Deb 2002), on random populations of two and three objectives with ties, signed
/// zeros, infinities and infeasible candidates of equal and unequal violation.
#[test]
fn efficient_non_dominated_sort_gives_the_counting_sorts_fronts() {
    use inerterlab::optimise::nsga2::fronts_by_counting;
    let mut seed = 7u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let values = [0.0, -0.0, 1.0, 2.0, 2.5, 3.0, f64::INFINITY];
    for round in 0..300 {
        let m = 2 + round % 2;
        let n = 1 + next() % 60;
        let population: Vec<Evaluation> = (0..n)
            .map(|_| Evaluation {
                objectives: (0..m).map(|_| values[next() % values.len()]).collect(),
                violation: [0.0, 0.0, 0.0, 0.5, 1.0][next() % 5],
            })
            .collect();
        let refs: Vec<&Evaluation> = population.iter().collect();
        assert_eq!(fronts(&refs), fronts_by_counting(&refs), "round {round}: {population:?}");
    }
}

/// ZDT1 (30 variables) stopped by its generation cap long before its front settles: the run
/// says it did not converge. The same problem on 2 variables settles well inside 250
/// generations: the run stops on its own, before the cap, and says it converged.
#[test]
fn a_front_stopped_by_its_cap_while_growing_is_not_converged() {
    let stop = Some(nsga2::Stagnation { tolerance: 1e-3, window: 10 });
    let vars = vec![Variable::real(0.0, 1.0); 30];
    let capped = Settings { stagnation: stop, ..Settings::new(40, 15, 1) };
    let h = solve(&vars, &capped, |x| zdt(x, true));
    assert_eq!(h.batches.len(), 16, "ran to its cap");
    let gain = *h.gains.last().unwrap();
    eprintln!("ZDT1 capped at 15 generations: last 10-generation gain {gain:.4}");
    assert!(gain > 1e-3, "still growing: {gain}");
    assert_eq!(h.converged, Some(false));
    // Without a stop rule a run makes no claim.
    assert_eq!(solve(&vars, &Settings::new(40, 15, 1), |x| zdt(x, true)).converged, None);

    let small = vec![Variable::real(0.0, 1.0); 2];
    let settled = Settings { stagnation: stop, ..Settings::new(40, 250, 1) };
    let h = solve(&small, &settled, |x| zdt(x, true));
    let generations = h.batches.len() - 1;
    eprintln!(
        "ZDT1 on 2 variables: stopped at generation {generations}, gain {:.2e}",
        h.gains.last().unwrap()
    );
    assert!(generations < 250, "stopped before its cap: {generations}");
    assert_eq!(h.converged, Some(true));
    assert!(*h.gains.last().unwrap() < 1e-3);
    // And its front is near the true one (hypervolume 2/3 at (1, 1)).
    let hv = hypervolume(&front_objectives(&h), &[1.0, 1.0]);
    assert!(hv > 0.64, "{hv}");
}

/// Seeded designs on ZDT1's true front (g = 1), with a search too short to reach that front
/// from random starts: each seed is matched or dominated by a member of the final front, so
/// the front is never worse than a design it started from. Without the seeds the short
/// search's front is dominated by them (checked too: the test can fail).
#[test]
fn every_seeded_design_is_matched_or_dominated_by_the_front() {
    let vars = vec![Variable::real(0.0, 1.0); 30];
    let on_front = |f1: f64| {
        let mut x = vec![0.0; 30];
        x[0] = f1;
        x
    };
    let seeds: Vec<Vec<f64>> = [0.05, 0.3, 0.8].iter().map(|&f| on_front(f)).collect();
    let seeded = Settings { seeds: seeds.clone(), ..Settings::new(20, 5, 3) };
    let h = solve(&vars, &seeded, |x| zdt(x, true));
    assert_eq!(h.seeded, 3);
    let front = front_objectives(&h);
    let weakly = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x <= y);
    for s in &seeds {
        let target = zdt(s, true).objectives;
        assert!(front.iter().any(|m| weakly(m, &target)), "seed {target:?} beaten by nothing in {front:?}");
    }
    let unseeded = front_objectives(&solve(&vars, &Settings::new(20, 5, 3), |x| zdt(x, true)));
    assert!(
        seeds.iter().all(|s| !unseeded.iter().any(|m| weakly(m, &zdt(s, true).objectives))),
        "the short search reaches the true front by itself: the test shows nothing"
    );
}
