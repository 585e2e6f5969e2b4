//! Replays the fuzz corpus kept in the repo (`tests/fuzz/corpus/spec/`, minimized from runs
//! of the `spec` target in `tests/fuzz/`) through `study::check_bytes`, the function the fuzz
//! target calls: CI never runs the fuzzer, but every input it once found interesting must
//! still be parsed, validated and planned, or refused, without a panic.

use inerterlab::spec::{self, Presets};
use inerterlab::study;
use std::path::Path;

fn presets(root: &Path) -> Presets {
    Presets::load(&root.join("experiments"), root).unwrap()
}

#[test]
fn every_fuzz_corpus_input_is_planned_or_refused_without_panicking() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = presets(root);
    let mut files: Vec<_> =
        std::fs::read_dir(root.join("tests/fuzz/corpus/spec")).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 10, "the corpus has {} files", files.len());
    let (mut planned, mut refused) = (0, 0);
    for file in &files {
        let bytes = std::fs::read(file).unwrap();
        let outcome = std::panic::catch_unwind(|| study::check_bytes("corpus.yaml", &bytes, &presets));
        match outcome {
            Ok(Ok(_)) => planned += 1,
            Ok(Err(_)) => refused += 1,
            Err(_) => panic!("{} panicked", file.display()),
        }
    }
    // Both paths exercised, or the corpus has rotted into one kind of input.
    assert!(planned > 0 && refused > 0, "{planned} planned, {refused} refused");
}

#[test]
fn check_bytes_counts_the_tasks_a_run_computes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = presets(root);
    let mut total = 0;
    for file in spec::default_spec_files(&root.join("experiments")).unwrap() {
        // Named as `run` names it: an identification's records are found beside its spec.
        let name = spec::display_path(&file, root);
        total += study::check_bytes(&name, &std::fs::read(&file).unwrap(), &presets).unwrap();
    }
    // The tasks `plan` lists for the same specs (a task shared by two studies counts twice),
    // against an empty cache: a cached optimisation would list its later generations too.
    let empty = tempfile::tempdir().unwrap();
    let paths =
        inerterlab::run::Paths { cache: empty.path().join("cache"), ..inerterlab::run::Paths::at(root) };
    let planned = inerterlab::run::plan(&paths, &[]).unwrap();
    assert_eq!(total, planned.len());
    assert!(total > 50);
    let err = study::check_bytes("bad.yaml", b"name: x\nstudy: \xff\n", &presets).unwrap_err();
    assert_eq!((err.file.as_str(), err.location), ("bad.yaml", Some((2, 8))));
}
