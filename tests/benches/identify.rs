//! Identification from rig records: a four-parameter algebraic fit (inertance, damping,
//! stiffness, Coulomb friction) to three 6,000-sample sine records (1, 3, 6 Hz at 2 kHz, 2 N
//! of force noise), velocity and acceleration derived from the displacement (ours: the local
//! polynomial, then the weighted fit with its errors), beside the least that answers the same
//! question: one ordinary fit through the normal equations with the derivatives given (the
//! baseline; no weights, no errors, no identifiability).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use inerterlab::identify::fit::{fit, Parameter, Term};
use inerterlab::identify::records::Record;
use nalgebra::{Matrix4, Vector4};
use std::f64::consts::PI;

const SMOOTHING: f64 = 1e-3;

fn records() -> Vec<Record> {
    let mut state = 1u64;
    let mut uniform = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    [1.0, 3.0, 6.0]
        .iter()
        .map(|&f| {
            let w = 2.0 * PI * f;
            let time: Vec<f64> = (0..6000).map(|i| i as f64 / 2000.0).collect();
            let x: Vec<f64> = time.iter().map(|t| 0.005 * (w * t).sin()).collect();
            let v: Vec<f64> = time.iter().map(|t| 0.005 * w * (w * t).cos()).collect();
            let a: Vec<f64> = time.iter().map(|t| -0.005 * w * w * (w * t).sin()).collect();
            let force = (0..time.len())
                .map(|i| {
                    let noise = (-2.0 * uniform().max(1e-300).ln()).sqrt() * (2.0 * PI * uniform()).cos();
                    300.0 * a[i]
                        + 150.0 * v[i]
                        + 2000.0 * x[i]
                        + 20.0 * (v[i] / SMOOTHING).tanh()
                        + 2.0 * noise
                })
                .collect();
            Record { time, displacement: x, force, velocity: Some(v), acceleration: Some(a) }
        })
        .collect()
}

fn identify(c: &mut Criterion) {
    let given = records();
    let derived: Vec<Record> =
        given.iter().map(|r| Record { velocity: None, acceleration: None, ..r.clone() }).collect();
    let p = |name: &str, term| Parameter { name: name.into(), term, value: None };
    let device = vec![
        p("b", Term::Inertance),
        p("c", Term::Damping),
        p("k", Term::Stiffness),
        p("Fc", Term::Coulomb { smoothing: SMOOTHING }),
    ];
    let mut group = c.benchmark_group("fit_4_parameters_3_records_of_6000");
    group.bench_function("ours_derived_weighted_with_errors", |b| {
        b.iter(|| fit(black_box(&derived), black_box(&device)).unwrap())
    });
    group.bench_function("ours_given_derivatives", |b| {
        b.iter(|| fit(black_box(&given), black_box(&device)).unwrap())
    });
    group.bench_function("baseline_normal_equations", |b| {
        b.iter(|| {
            let (mut m, mut r) = (Matrix4::<f64>::zeros(), Vector4::<f64>::zeros());
            for rec in black_box(&given) {
                let (v, a) = (rec.velocity.as_ref().unwrap(), rec.acceleration.as_ref().unwrap());
                for i in 0..rec.time.len() {
                    let phi = Vector4::new(a[i], v[i], rec.displacement[i], (v[i] / SMOOTHING).tanh());
                    m += phi * phi.transpose();
                    r += phi * rec.force[i];
                }
            }
            m.lu().solve(&r).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, identify);
criterion_main!(benches);
