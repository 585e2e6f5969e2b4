//! Arbitrary bytes as a spec file: decode, parse, validate, expand to tasks and key them
//! (`study::check_bytes`, the same call `tests/fuzz_replay.rs` makes). Refusals are fine;
//! a panic, hang or overflow is a bug.
#![no_main]

use inerterlab::spec::{self, Presets};
use inerterlab::study;
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

/// The project's real presets, so `preset:` references resolve as they do in `run`.
fn presets() -> &'static Presets {
    static PRESETS: OnceLock<Presets> = OnceLock::new();
    PRESETS.get_or_init(|| {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        Presets::load(&root.join("experiments"), &root).expect("the project's presets load")
    })
}

fuzz_target!(|data: &[u8]| {
    let _ = study::check_bytes("fuzz.yaml", data, presets());
});
