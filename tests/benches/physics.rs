//! Physics benchmarks (issue 2): one 5 s step simulation (1 kHz output, rtol 1e-9) with the
//! variable inerter, the same with the passive inerter for comparison, and a 1,000-point
//! inertance sweep of the Table 2 flywheel.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::ode::Tolerances;
use inerterlab::model::quarter_car::{simulate, Inerter, Simulation};

fn step_simulation(c: &mut Criterion) {
    for (name, inerter) in [
        ("step_5s_variable_table4", Inerter::Variable { flywheel: FlywheelDesign::TABLE4 }),
        ("step_5s_passive_6kg", Inerter::Passive { inertance: 6.0 }),
        ("step_5s_without_inerter", Inerter::None),
    ] {
        let mut sim = Simulation::paper(inerter);
        sim.tolerances = Tolerances { rtol: 1e-9, ..Tolerances::default() };
        c.bench_function(name, |b| b.iter(|| simulate(black_box(&sim)).unwrap()));
    }
}

fn inertance_sweep(c: &mut Criterion) {
    let design = FlywheelDesign::TABLE2;
    let omegas: Vec<f64> = (0..1000).map(|i| i as f64 * 0.15).collect();
    c.bench_function("inertance_sweep_1000_table2", |b| {
        b.iter(|| {
            let d = black_box(&design);
            omegas.iter().map(|&w| d.state_at(w)).collect::<Vec<_>>()
        })
    });
}

criterion_group!(benches, step_simulation, inertance_sweep);
criterion_main!(benches);
