//! A warm `run` of the whole experiments/ folder: every task cached, every spec parsed and
//! validated, every entry read back and checked, the outputs assembled and the reports
//! rendered; beside it the no-op `inerterlab run`, which finds every report fresh
//! (`freshness`) and reads nothing back. Figures: tests/benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use inerterlab::model::quarter_car::{simulate, Inerter, Simulation};
use inerterlab::run::{self, Paths};
use std::path::Path;

#[path = "cpu_time.rs"]
mod cpu_time;
use cpu_time::CpuTime;

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

fn warm_run(c: &mut Criterion) {
    let root = tempfile::tempdir().unwrap();
    copy_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments"), &root.path().join("experiments"));
    let paths = Paths::at(root.path());
    let cold = std::sync::Once::new();
    let mut group = c.benchmark_group("pipeline");
    group.sample_size(20);
    // Cold first: every task computed once (some are shared between studies, reused within
    // the run). In each benchmark, so that a filter naming another one skips it.
    let cold_run = || cold.call_once(|| assert!(run::run(&paths, &[], false).unwrap().computed > 0));
    // Every report assembled and rendered again (what `check` and `snapshot` do), against the
    // no-op `inerterlab run`, which finds every report fresh and leaves it alone.
    group.bench_function("warm run of experiments/, every report rendered", |b| {
        cold_run();
        b.iter(|| {
            let s = run::run(&paths, &[], false).unwrap();
            assert_eq!(s.computed, 0);
            s
        })
    });
    group.bench_function("no-op run of experiments/ (inerterlab run)", |b| {
        cold_run();
        b.iter(|| {
            let s = run::run_leaving_fresh_reports(&paths, &[], false).unwrap();
            assert_eq!(s.computed, 0);
            assert!(s.reports.is_empty(), "a report was rendered again");
            s
        })
    });
    group.finish();
}

/// Cost per task, side by side in CPU time: a cold run of a 1,000-simulation quarter-car sweep
/// (specs, keys, compute, Parquet entries written and read back, tidy table, report) against the
/// same 1,000 simulations solved bare, and solved with their metrics computed in memory. Issue
/// 8's target is the first within 1.3x of the second.
fn cold_sweep(c: &mut Criterion<CpuTime>) {
    const N: usize = 1000;
    let root = tempfile::tempdir().unwrap();
    copy_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/presets"),
        &root.path().join("experiments/presets"),
    );
    let spec = format!(
        "name: sweep\nstudy: quarter-car\nvary:\n  inerter.passive.inertance: {{ from: 0.01, to: {}, step: 0.01 }}\nconfigurations:\n  Passive: {{ inerter: {{ passive: {{ inertance: 6 }} }} }}\n",
        N as f64 * 0.01
    );
    std::fs::write(root.path().join("experiments/sweep.yaml"), spec).unwrap();
    let paths = Paths::at(root.path());
    let sims: Vec<Simulation> =
        (1..=N).map(|i| Simulation::paper(Inerter::Passive { inertance: 0.01 * i as f64 })).collect();
    let mut group = c.benchmark_group("cost per simulation");
    group.sample_size(10);
    group.bench_function("1000 bare solves", |b| {
        b.iter(|| sims.iter().map(|s| simulate(s).unwrap().samples.body_acceleration.len()).sum::<usize>())
    });
    // The same solves and the summary metrics of each (two passes over the samples, the Wk
    // filter), in memory: what the sweep computes, without keys, cache or report.
    group.bench_function("1000 solves and their metrics", |b| {
        b.iter(|| {
            let settings = Default::default();
            sims.iter()
                .map(|s| {
                    let r = simulate(s).unwrap().samples;
                    let signals =
                        [&r.body_acceleration[..], &r.dynamic_tire_load[..], &r.suspension_travel[..]];
                    let static_load = s.vehicle.static_tire_load();
                    inerterlab::quantity::summary(&r.time, signals, &r.inertance, static_load, &settings)[0]
                })
                .sum::<f64>()
        })
    });
    // The metrics alone, over samples solved beforehand (ten runs, each measured 100 times).
    let solved: Vec<_> = sims.iter().step_by(N / 10).map(|s| simulate(s).unwrap().samples).collect();
    group.bench_function("their metrics alone", |b| {
        b.iter(|| {
            let settings = Default::default();
            (0..N)
                .map(|i| {
                    let r = &solved[i % solved.len()];
                    let signals =
                        [&r.body_acceleration[..], &r.dynamic_tire_load[..], &r.suspension_travel[..]];
                    inerterlab::quantity::summary(&r.time, signals, &r.inertance, 3559.0, &settings)[0]
                })
                .sum::<f64>()
        })
    });
    group.bench_function("cold run of a 1000-simulation sweep", |b| {
        b.iter_batched(
            || {
                let _ = std::fs::remove_dir_all(&paths.cache);
            },
            |()| {
                let s = run::run(&paths, &[], false).unwrap();
                assert_eq!(s.computed, N);
                s
            },
            criterion::BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, warm_run);
criterion_group! {
    name = cost;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cold_sweep
}
criterion_main!(benches, cost);
