//! The per-point search's cost: the default global search (Sobol sample, differential
//! evolution, Nelder-Mead polish from four starts; `optimise::global`) over the three
//! variables c, b, k1 of the k || (c series (b || k1)) strut on the H2 model, one `for_each`
//! value, on one core; beside the pattern search it replaced as the default (the baseline,
//! a local search that finds the wrong basin here), in the same run.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::quarter_car::Vehicle;
use inerterlab::model::strut::{Element, Strut};
use inerterlab::optimise::{bounded, global, Evaluation, Variable};
use std::convert::Infallible;

/// Smith & Wang's car: 250 / 35 kg, k_t 150 kN/m.
const CAR: Vehicle = Vehicle {
    sprung_mass: 250.0,
    unsprung_mass: 35.0,
    suspension_stiffness: 10_000.0,
    suspension_damping: 1000.0,
    tire_stiffness: 150_000.0,
};

fn j1(x: &[f64]) -> Evaluation {
    let s = Strut::new;
    let strut = s(Element::Parallel(vec![
        s(Element::Spring(10_000.0)),
        s(Element::Series(vec![
            s(Element::Damper(x[0])),
            s(Element::Parallel(vec![s(Element::Inerter(x[1])), s(Element::Spring(x[2]))])),
        ])),
    ]));
    let j =
        LinearQuarterCar::with_strut(&CAR, &strut).and_then(|c| c.h2(5e-7, 25.0)).map_or(f64::NAN, |h| h.j1);
    Evaluation { objectives: vec![j], violation: 0.0 }
}

fn batch(points: &[(usize, Vec<f64>)]) -> Result<Vec<Evaluation>, Infallible> {
    Ok(points.iter().map(|(_, x)| j1(x)).collect())
}

fn per_point(c: &mut Criterion) {
    let box_ = [Variable::real(100.0, 2e4), Variable::real(0.1, 1000.0), Variable::real(100.0, 1e6)];
    let scales: Vec<global::Scale> =
        box_.iter().map(|v| global::Scale::default_for(v.lower, v.upper)).collect();
    let mut group = c.benchmark_group("per_point_search_3_variables_h2");
    group.sample_size(20);
    group.bench_function("global_search (ours)", |b| {
        b.iter(|| {
            global::minimise(1, black_box(&box_), &scales, &global::Settings::default(), |_, p| batch(p))
        })
    });
    group.bench_function("pattern_search (baseline, the former default)", |b| {
        let settings = bounded::Settings { tolerance: 1e-6, ..Default::default() };
        b.iter(|| bounded::minimise(1, black_box(&box_), &settings, |_, p| batch(p)))
    });
    group.finish();
}

criterion_group!(benches, per_point);
criterion_main!(benches);
