//! Physics benchmarks (issue 2): one 5 s step simulation (1 kHz output, rtol 1e-9) with the
//! variable inerter, the same with the passive inerter for comparison, and a 1,000-point
//! inertance sweep of the Table 2 flywheel; and 200 s on an ISO 8608 class C road at 20 m/s
//! (1 kHz output, the profile generated inside the timed run) with the passive and the variable
//! inerter, beside the same 200 s on the paper's step as the baseline.
//!
//! The solver (issue 32): `method_by_tolerance` runs the variable inerter's 5 s step with each
//! adaptive pair at rtol 1e-5 ... 1e-11 (where DOP853 starts to pay: `ode::DOP853_BELOW_RTOL`),
//! and `road_200s` the linear cars by their exact discretisation beside the adaptive solver
//! (`adaptive_...`), the change measured against the last in the same run.
//! tests/benches/scipy_baseline.py times the same problems in scipy (README.md here); the
//! `cpu` group measures ours in CPU time, as that script measures scipy's, so that the ratio
//! does not move with the machine's load. The allocator is the one the binary ships
//! (mimalloc, src/main.rs), so a run's fresh columns cost here what they cost in a `run`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};

#[path = "cpu_time.rs"]
mod cpu_time;
use cpu_time::CpuTime;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::ode::{Method, Tolerances};
use inerterlab::model::quarter_car::{simulate, simulate_with, Inerter, Simulation, Solver};
use inerterlab::model::road::{iso8608, Profile, RandomRoad, Road};

fn step_simulation(c: &mut Criterion) {
    for (name, inerter) in [
        ("step_5s_variable_table4", Inerter::variable(FlywheelDesign::TABLE4)),
        ("step_5s_passive_6kg", Inerter::Passive { inertance: 6.0 }),
        ("step_5s_without_inerter", Inerter::None),
    ] {
        let mut sim = Simulation::paper(inerter);
        sim.tolerances = Tolerances { rtol: 1e-9, ..Tolerances::default() };
        c.bench_function(name, |b| b.iter(|| simulate(black_box(&sim)).unwrap()));
    }
}

fn method_by_tolerance(c: &mut Criterion) {
    let mut group = c.benchmark_group("method_by_tolerance");
    for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11] {
        let mut sim = Simulation::paper(Inerter::variable(FlywheelDesign::TABLE4));
        sim.tolerances = Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 };
        for (name, method) in [("dopri5", Method::DormandPrince54), ("dop853", Method::DormandPrince853)] {
            group.bench_function(format!("variable_step_5s_{name}_rtol{rtol:e}"), |b| {
                b.iter(|| simulate_with(black_box(&sim), Solver::Pair(method)).unwrap())
            });
        }
    }
    group.finish();
}

/// The ISO 8608 class C road at 20 m/s of `road_200s` and `cpu`.
fn iso_class_c() -> Road {
    Road {
        speed: Some(20.0),
        profile: Profile::Iso8608(RandomRoad {
            roughness: iso8608::class_roughness('C').unwrap(),
            waviness: 2.0,
            seed: 1,
            band: iso8608::DEFAULT_BAND,
            length: None,
        }),
    }
}

fn iso_road_simulation(c: &mut Criterion) {
    let iso = iso_class_c();
    let mut group = c.benchmark_group("road_200s");
    group.sample_size(10);
    for rtol in [1e-7, 1e-9] {
        for (name, inerter) in [
            ("without_inerter", Inerter::None),
            ("passive_6kg", Inerter::Passive { inertance: 6.0 }),
            ("variable_table4", Inerter::variable(FlywheelDesign::TABLE4)),
        ] {
            for (road_name, road) in [("step", Road::step(0.1)), ("iso_c_20mps", iso.clone())] {
                let mut sim = Simulation::paper(inerter);
                sim.road = road;
                sim.duration = 200.0;
                sim.tolerances = Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 };
                group.bench_function(format!("{road_name}_{name}_rtol{rtol:e}"), |b| {
                    b.iter(|| simulate(black_box(&sim)).unwrap())
                });
                // The linear cars' last solver, beside their exact discretisation.
                if !matches!(inerter, Inerter::Variable(_)) {
                    group.bench_function(format!("adaptive_{road_name}_{name}_rtol{rtol:e}"), |b| {
                        b.iter(|| simulate_with(black_box(&sim), Solver::Adaptive).unwrap())
                    });
                }
            }
        }
    }
    group.finish();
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

/// In CPU time (the figures of tests/benches/README.md beside scipy's): the variable inerter's
/// 5 s step at rtol 1e-9 (DOP853, what the pipeline picks) and the 200 s ISO road at rtol 1e-9
/// for each car (the linear ones by their exact discretisation).
fn cpu(c: &mut Criterion<CpuTime>) {
    let mut group = c.benchmark_group("cpu");
    let mut step = Simulation::paper(Inerter::variable(FlywheelDesign::TABLE4));
    step.tolerances = Tolerances { rtol: 1e-9, atol: 1e-12, max_step: 0.0 };
    group.bench_function("variable_step_5s_rtol1e-9", |b| b.iter(|| simulate(black_box(&step)).unwrap()));
    for (name, inerter) in [
        ("without_inerter", Inerter::None),
        ("passive_6kg", Inerter::Passive { inertance: 6.0 }),
        ("variable_table4", Inerter::variable(FlywheelDesign::TABLE4)),
    ] {
        let mut sim = Simulation::paper(inerter);
        sim.road = iso_class_c();
        sim.duration = 200.0;
        sim.tolerances = Tolerances { rtol: 1e-9, atol: 1e-12, max_step: 0.0 };
        group.sample_size(10);
        group.bench_function(format!("iso_c_20mps_200s_{name}_rtol1e-9"), |b| {
            b.iter(|| simulate(black_box(&sim)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, step_simulation, inertance_sweep, method_by_tolerance, iso_road_simulation);
criterion_group! {
    name = cpu_benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cpu
}
criterion_main!(benches, cpu_benches);
