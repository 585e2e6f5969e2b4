//! The reports simulate nothing of their own: every simulation the paper report needs (its
//! Table 6 explanation's constant-inertance companions included) is a planned, cached task, so
//! a run whose tasks are all cached starts no simulation. Alone in its binary, so no other
//! test's simulations are counted.

use inerterlab::model::quarter_car::simulations_started;
use inerterlab::run::{self, Paths};
use std::fs;
use std::path::Path;

#[test]
fn a_cached_run_renders_every_report_without_simulating() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir_all(dir.path().join("experiments/presets")).unwrap();
    for entry in fs::read_dir(repo.join("experiments/presets")).unwrap() {
        let path = entry.unwrap().path();
        fs::copy(&path, dir.path().join("experiments/presets").join(path.file_name().unwrap())).unwrap();
    }
    // The paper's studies: the step response carries the companions.
    for name in ["step_response.yaml", "fig2_inertance.yaml"] {
        fs::copy(repo.join("experiments").join(name), dir.path().join("experiments").join(name)).unwrap();
    }
    let paths = Paths::at(dir.path());
    let items = run::plan(&paths, &[]).unwrap();
    let companions = items.iter().filter(|i| i.task.label.starts_with("Passive what-if")).count();
    assert_eq!(companions, 2 + 81, "b at rest and at the stop, and 0..20 kg in 0.25 kg");

    let before = simulations_started();
    let first = run::run(&paths, &[], false).unwrap();
    // Three configurations and 83 companions, b = 6 kg being the study's own "Passive inerter"
    // (one task, computed once), and Fig 2's sweep, which is no simulation.
    assert_eq!(first.computed, 3 + 83 - 1 + 1);
    assert_eq!(simulations_started() - before, first.computed as u64 - 1);

    let before = simulations_started();
    let second = run::run(&paths, &[], false).unwrap();
    assert_eq!((second.computed, second.reused), (0, first.computed));
    assert_eq!(simulations_started(), before, "rendering the reports simulated");
    let md = fs::read_to_string(dir.path().join("reports/paper.md")).unwrap();
    assert!(md.contains("Scanning constant inertances from 0 to 20 kg"), "the explanation is there");
}
