//! A warm `run` of the whole experiments/ folder: every task cached, every spec parsed and
//! validated, every entry read back and checked, the outputs assembled and the reports
//! rendered. Target: under 100 ms in release. Measured: 53 ms (44-66 ms, criterion, 20 samples)
//! with the report layer rendering every report; 10 ms of it is the pipeline proper (specs,
//! keys, cache reads and checks), measured before the report layer was merged.

use criterion::{criterion_group, criterion_main, Criterion};
use inerterlab::model::quarter_car::{simulate, Inerter, Simulation};
use inerterlab::run::{self, Paths};
use std::path::Path;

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
    let cold = run::run(&paths, &[], false).unwrap();
    assert_eq!(cold.reused, 0);
    let mut group = c.benchmark_group("pipeline");
    group.sample_size(20);
    group.bench_function("warm run of experiments/", |b| {
        b.iter(|| {
            let s = run::run(&paths, &[], false).unwrap();
            assert_eq!(s.computed, 0);
            s
        })
    });
    group.finish();
}

/// Cost per task, side by side: a cold run of a 200-simulation quarter-car sweep (specs, keys,
/// compute, Parquet entries written and read back, tidy table, report) against the same 200
/// simulations solved bare. Issue 8's target is the first within 1.3x of the second.
fn cold_sweep(c: &mut Criterion) {
    const N: usize = 200;
    let root = tempfile::tempdir().unwrap();
    copy_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/presets"),
        &root.path().join("experiments/presets"),
    );
    let spec = format!(
        "name: sweep\nstudy: quarter-car\nvary:\n  inerter.passive.inertance: {{ from: 0.1, to: {}, step: 0.1 }}\nconfigurations:\n  Passive: {{ inerter: {{ passive: {{ inertance: 6 }} }} }}\n",
        N as f64 * 0.1
    );
    std::fs::write(root.path().join("experiments/sweep.yaml"), spec).unwrap();
    let paths = Paths::at(root.path());
    let sims: Vec<Simulation> =
        (1..=N).map(|i| Simulation::paper(Inerter::Passive { inertance: 0.1 * i as f64 })).collect();
    let mut group = c.benchmark_group("cost per simulation");
    group.sample_size(10);
    group.bench_function("200 bare solves", |b| {
        b.iter(|| sims.iter().map(|s| simulate(s).unwrap().body_acceleration.len()).sum::<usize>())
    });
    group.bench_function("cold run of a 200-simulation sweep", |b| {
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

criterion_group!(benches, warm_run, cold_sweep);
criterion_main!(benches);
