//! The linear model's measures, the cost of an optimisation candidate on `h2.*` or `random.*`
//! objectives: J1, J3, J5 of a series damper-inerter strut by its Lyapunov equation (ours)
//! beside the same norms by adaptive quadrature of |T(jw)|^2 over a band wide enough to agree
//! to 1e-6 (the baseline), and the RMS responses predicted on an ISO 8608 class C road. And
//! the key of such a candidate, its sorted leaves hashed as its serializer writes them (ours),
//! beside the same fields gathered in a map first, and the walk of its `serde_json::Value`
//! (the baseline, the definition the keys are held to).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use inerterlab::model::linear::{LinearMeasures, LinearQuarterCar, RandomRoadAt};
use inerterlab::model::quarter_car::Vehicle;
use inerterlab::model::road::iso8608::{RandomRoad, DEFAULT_BAND, N0};
use inerterlab::model::strut::{Element, Strut, Suspension};

fn series_strut() -> Strut {
    let s = Strut::new;
    s(Element::Parallel(vec![
        s(Element::Spring(22000.0)),
        s(Element::Series(vec![s(Element::Damper(1500.0)), s(Element::Inerter(300.0))])),
    ]))
}

fn class_c(band: [f64; 2]) -> RandomRoad {
    RandomRoad { roughness: 256e-6, waviness: 2.0, seed: 1, band, length: None }
}

fn h2(c: &mut Criterion) {
    let v = Vehicle::TABLE3;
    let suspension = Suspension::Strut(series_strut());
    let mut group = c.benchmark_group("h2_series_strut");
    group.bench_function("lyapunov", |b| {
        b.iter(|| {
            LinearQuarterCar::new(black_box(&v), black_box(&suspension)).unwrap().h2(5e-7, 25.0).unwrap()
        })
    });
    // kappa = Gd(n0) n0^2 / 2 makes the ISO road's w = 2 spectrum Smith & Wang's white velocity.
    let wide = class_c([1e-6, 1e6]);
    let _kappa = wide.roughness * N0 * N0 / 2.0;
    group.bench_function("quadrature", |b| {
        b.iter(|| {
            LinearQuarterCar::new(black_box(&v), black_box(&suspension))
                .unwrap()
                .random_response(&wide, 25.0)
                .unwrap()
        })
    });
    group.finish();
    let candidate = LinearMeasures {
        vehicle: v,
        suspension: suspension.clone(),
        kappa: 5e-7,
        speed: 25.0,
        road: Some(RandomRoadAt { speed: 20.0, iso8608: class_c(DEFAULT_BAND) }),
    };
    c.bench_function("candidate_h2_and_class_c_road", |b| {
        b.iter(|| black_box(&candidate).compute().unwrap())
    });
}

fn key(c: &mut Criterion) {
    use inerterlab::plan::{fields_of, fields_of_json, key_of, key_of_inputs};
    let candidate = LinearMeasures {
        vehicle: Vehicle::TABLE3,
        suspension: Suspension::Strut(series_strut()),
        kappa: 5e-7,
        speed: 25.0,
        road: None,
    };
    let kind = inerterlab::compute::LINEAR_EVALUATION;
    assert_eq!(key_of(kind, &fields_of(&candidate)), key_of(kind, &fields_of_json(&candidate)));
    assert_eq!(key_of_inputs(kind, &candidate), key_of(kind, &fields_of_json(&candidate)));
    let mut group = c.benchmark_group("candidate_key");
    // What a task is keyed with: the sorted leaves hashed, no map built.
    group.bench_function("leaves", |b| b.iter(|| key_of_inputs(kind, black_box(&candidate))));
    group.bench_function("direct", |b| b.iter(|| key_of(kind, &fields_of(black_box(&candidate)))));
    group.bench_function("json_value", |b| b.iter(|| key_of(kind, &fields_of_json(black_box(&candidate)))));
    group.finish();
}

criterion_group!(benches, h2, key);
criterion_main!(benches);
