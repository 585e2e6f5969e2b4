//! The default per-point search (`optimise::global`) against standard test functions whose
//! global minima are known (Rastrigin, Ackley, Rosenbrock; Jamil & Yang 2013), a bound-sitting
//! optimum, and Smith & Wang's J1 of the k || (c series (b || k1)) strut, whose optima were
//! found independently (scipy differential evolution over log-scaled c, b, k1, polished), with
//! the conventional suspension's J1 against its closed form.

use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::quarter_car::Vehicle;
use inerterlab::model::strut::{Element, Strut};
use inerterlab::optimise::global::{self, Outcome, Scale, Settings};
use inerterlab::optimise::{Evaluation, Variable};
use std::convert::Infallible;
use std::f64::consts::PI;

fn free(f: f64) -> Evaluation {
    Evaluation { objectives: vec![f], violation: 0.0 }
}

/// The default search of `problems` problems over `variables`, each scale its default.
fn search(problems: usize, variables: &[Variable], f: impl Fn(usize, &[f64]) -> Evaluation) -> Vec<Outcome> {
    let scales: Vec<Scale> = variables.iter().map(|v| Scale::default_for(v.lower, v.upper)).collect();
    global::minimise(problems, variables, &scales, &Settings::default(), |_, batch| {
        Ok::<_, Infallible>(batch.iter().map(|(p, x)| f(*p, x)).collect())
    })
    .unwrap()
}

fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64 + x.iter().map(|v| v * v - 10.0 * (2.0 * PI * v).cos()).sum::<f64>()
}

fn ackley(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let squares = x.iter().map(|v| v * v).sum::<f64>() / n;
    let cosines = x.iter().map(|v| (2.0 * PI * v).cos()).sum::<f64>() / n;
    -20.0 * (-0.2 * squares.sqrt()).exp() - cosines.exp() + 20.0 + std::f64::consts::E
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
}

/// Asserts the search reached `minimum` at `at` in every problem: the objective within the
/// tolerance (1e-6, relative to max(1, |minimum|)), the point within 1e-3, and converged.
fn reaches(name: &str, outcomes: &[Outcome], minimum: f64, at: &[f64]) {
    for o in outcomes {
        let f = o.evaluation.objectives[0];
        assert!(
            (f - minimum).abs() <= 1e-6 * minimum.abs().max(1.0),
            "{name}: {f} at {:?}, want {minimum}",
            o.x
        );
        for (x, want) in o.x.iter().zip(at) {
            assert!((x - want).abs() <= 1e-3, "{name}: {:?}, want {at:?}", o.x);
        }
        assert!(o.converged, "{name}: not converged: {o:?}");
        assert!(o.starts_agreed >= 1 && o.starts_agreed <= o.starts, "{name}: {o:?}");
        assert!(o.on_bound.iter().all(|b| !b), "{name}: an interior optimum on its bound: {o:?}");
    }
}

#[test]
fn rastrigin_in_3_to_5_dimensions_reaches_its_global_minimum() {
    for n in 3..=5 {
        let box_ = vec![Variable::real(-5.12, 5.12); n];
        let o = search(1, &box_, |_, x| free(rastrigin(x)));
        reaches(&format!("Rastrigin {n}-D"), &o, 0.0, &vec![0.0; n]);
    }
}

#[test]
fn ackley_in_3_to_5_dimensions_reaches_its_global_minimum() {
    for n in 3..=5 {
        let box_ = vec![Variable::real(-32.768, 32.768); n];
        let o = search(1, &box_, |_, x| free(ackley(x)));
        reaches(&format!("Ackley {n}-D"), &o, 0.0, &vec![0.0; n]);
    }
}

#[test]
fn rosenbrock_in_3_to_5_dimensions_reaches_its_global_minimum() {
    for n in 3..=5 {
        let box_ = vec![Variable::real(-5.0, 10.0); n];
        let o = search(1, &box_, |_, x| free(rosenbrock(x)));
        reaches(&format!("Rosenbrock {n}-D"), &o, 0.0, &vec![1.0; n]);
    }
}

/// Shifted so the minima are not zero (the relative tolerance applies) and differ per
/// problem: three problems advanced together, each its own optimum.
#[test]
fn problems_searched_together_each_reach_their_own_minimum() {
    let shifts = [0.5, -1.5, 2.25];
    let box_ = vec![Variable::real(-5.12, 5.12); 3];
    let o = search(3, &box_, |p, x| {
        let y: Vec<f64> = x.iter().map(|v| v - shifts[p]).collect();
        free(rastrigin(&y) + 7.0)
    });
    for (p, o) in o.iter().enumerate() {
        reaches(&format!("shifted Rastrigin {p}"), std::slice::from_ref(o), 7.0, &[shifts[p]; 3]);
    }
}

#[test]
fn an_optimum_on_its_bound_is_said_to_be_and_a_log_scale_is_the_default_past_a_decade() {
    assert_eq!(Scale::default_for(0.1, 1000.0), Scale::Log);
    assert_eq!(Scale::default_for(100.0, 999.0), Scale::Linear);
    assert_eq!(Scale::default_for(0.0, 1000.0), Scale::Linear);
    assert_eq!(Scale::default_for(-1.0, 1000.0), Scale::Linear);
    // Falls towards x0's upper bound; x1 has an interior optimum at 3 (log-scaled box).
    let box_ = [Variable::real(1.0, 2.0), Variable::real(0.1, 1000.0)];
    let o = search(1, &box_, |_, x| free(-x[0] + (x[1].ln() - 3f64.ln()).powi(2)));
    let o = &o[0];
    assert_eq!(o.on_bound, [true, false], "{o:?}");
    assert!((o.x[0] - 2.0).abs() <= 1e-4 && (o.x[1] - 3.0).abs() <= 1e-2, "{o:?}");
    assert!(o.converged, "{o:?}");
}

/// A non-finite objective (an unstable candidate, say) is worse than any value, not the end.
#[test]
fn a_non_finite_objective_is_the_worst_not_a_failure() {
    let box_ = vec![Variable::real(-2.0, 2.0); 3];
    let o = search(1, &box_, |_, x| free(if x[0] < 0.0 { f64::NAN } else { rosenbrock(x) + 1.0 }));
    reaches("Rosenbrock with a NaN half", &o, 1.0, &[1.0; 3]);
}

/// Smith & Wang's car (their Sec. 4: m_s 250 kg, m_u 35 kg, k_t 150 kN/m); the static
/// stiffness and damping fields are overridden by the strut.
const SMITH_WANG: Vehicle = Vehicle {
    sprung_mass: 250.0,
    unsprung_mass: 35.0,
    suspension_stiffness: 10_000.0,
    suspension_damping: 1000.0,
    tire_stiffness: 150_000.0,
};

fn leaf(e: Element) -> Strut {
    Strut::new(e)
}

/// k || (c series (b || k1)).
fn layout(k: f64, c: f64, b: f64, k1: f64) -> Strut {
    leaf(Element::Parallel(vec![
        leaf(Element::Spring(k)),
        leaf(Element::Series(vec![
            leaf(Element::Damper(c)),
            leaf(Element::Parallel(vec![leaf(Element::Inerter(b)), leaf(Element::Spring(k1))])),
        ])),
    ]))
}

fn j1(strut: &Strut) -> f64 {
    LinearQuarterCar::with_strut(&SMITH_WANG, strut).and_then(|c| c.h2(5e-7, 25.0)).map_or(f64::NAN, |h| h.j1)
}

/// Conventional J1 in closed form: J1^2 = (2 pi)^2 kappa V (k_t c + (m_s + m_u) k^2 / c)
/// / (2 m_s^2), least at c = k sqrt((m_s + m_u) / k_t), where
/// J1 = 2 pi sqrt(kappa V) sqrt(k sqrt((m_s + m_u) k_t)) / m_s (Smith & Wang 2004, Sec. 4).
fn conventional_optimum(k: f64) -> f64 {
    let v = SMITH_WANG;
    2.0 * PI
        * (5e-7f64 * 25.0).sqrt()
        * (k * ((v.sprung_mass + v.unsprung_mass) * v.tire_stiffness).sqrt()).sqrt()
        / v.sprung_mass
}

#[test]
fn j1_of_the_series_inerter_layout_reaches_the_independent_optima() {
    // The closed form by itself: Smith & Wang's printed 0.7185 and 1.0161.
    assert!((conventional_optimum(10_000.0) - 0.7185).abs() < 5e-5);
    assert!((conventional_optimum(20_000.0) - 1.0161).abs() < 5e-5);
    let stiffness = [10_000.0, 20_000.0];
    let conventional = search(2, &[Variable::real(100.0, 20_000.0)], |p, x| {
        free(j1(&leaf(Element::Parallel(vec![
            leaf(Element::Spring(stiffness[p])),
            leaf(Element::Damper(x[0])),
        ]))))
    });
    for (o, k) in conventional.iter().zip(stiffness) {
        let want = conventional_optimum(k);
        assert!((o.evaluation.objectives[0] - want).abs() <= 1e-6 * want, "k {k}: {o:?}, want {want}");
        assert_eq!(o.starts_agreed, o.starts, "{o:?}");
    }
    let box_ = [Variable::real(100.0, 2e4), Variable::real(0.1, 1000.0), Variable::real(100.0, 1e6)];
    let o = search(2, &box_, |p, x| free(j1(&layout(stiffness[p], x[0], x[1], x[2]))));
    for ((o, k), want) in o.iter().zip(stiffness).zip([0.56368, 0.90822]) {
        let got = o.evaluation.objectives[0];
        assert!((got - want).abs() <= 1e-3 * want, "k {k}: J1 {got} at {:?}, want {want}", o.x);
        assert!(got < conventional_optimum(k), "k {k}");
        assert!(o.converged, "{o:?}");
    }
}
