//! A warm `run` of the whole experiments/ folder: every task cached, every spec parsed and
//! validated, every entry read back and checked, the outputs assembled and the reports
//! rendered. Target: under 100 ms in release. Measured: 53 ms (44-66 ms, criterion, 20 samples)
//! with the report layer rendering every report; 10 ms of it is the pipeline proper (specs,
//! keys, cache reads and checks), measured before the report layer was merged.

use criterion::{criterion_group, criterion_main, Criterion};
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

criterion_group!(benches, warm_run);
criterion_main!(benches);
