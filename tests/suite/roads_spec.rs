//! Road specs: a measured profile's bytes are part of its tasks' keys (editing the file reruns
//! exactly the tasks that use it), varied road paths reach the simulations, and the ISO road's
//! serde form is its canonical description.

use inerterlab::{plan, study};
use std::path::Path;

fn keys(root: &Path) -> Vec<(String, String)> {
    let files = inerterlab::spec::default_spec_files(&root.join("experiments")).unwrap();
    let studies = study::load_studies(&root.join("experiments"), &files, root).unwrap();
    studies
        .iter()
        .flat_map(|s| study::tasks(s).into_iter().map(|t| (t.label.clone(), t.key.clone())))
        .collect()
}

#[test]
fn editing_a_profile_file_changes_exactly_its_tasks_keys() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    std::fs::create_dir_all(r.join("experiments")).unwrap();
    std::fs::create_dir_all(r.join("roads")).unwrap();
    let csv = |bump: f64| {
        let mut s = String::from("distance,height\n");
        for i in 0..=400 {
            let x = i as f64 * 0.05;
            s.push_str(&format!("{x},{}\n", if (5.0..6.0).contains(&x) { bump } else { 0.0 }));
        }
        s
    };
    std::fs::write(r.join("roads/kerb.csv"), csv(0.02)).unwrap();
    std::fs::write(
        r.join("experiments/measured.yaml"),
        "name: measured\nstudy: quarter-car\nroad: { speed: 10, profile: { file: roads/kerb.csv } }\nduration: 1.5\nconfigurations:\n  A: { inerter: none }\n",
    )
    .unwrap();
    std::fs::write(
        r.join("experiments/iso.yaml"),
        "name: iso\nstudy: quarter-car\nroad: { speed: 10, iso8608: { class: B, seed: 4 } }\nduration: 1\nconfigurations:\n  A: { inerter: none }\nvary:\n  road.iso8608.seed: [4, 5]\n",
    )
    .unwrap();
    let before = keys(r);
    std::fs::write(r.join("roads/kerb.csv"), csv(0.03)).unwrap();
    let after = keys(r);
    assert_eq!(before.len(), 3);
    let changed: Vec<&String> =
        before.iter().zip(&after).filter(|(a, b)| a.1 != b.1).map(|(a, _)| &a.0).collect();
    assert_eq!(changed, vec!["A"], "{before:?} / {after:?}");
    // The two seeds are two roads.
    let seeds: Vec<&String> = before.iter().filter(|(l, _)| l.contains("seed")).map(|(_, k)| k).collect();
    assert_eq!(seeds.len(), 2);
    assert_ne!(seeds[0], seeds[1]);
}

#[test]
fn the_road_key_fields_name_speed_seed_and_file_hash_not_path() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    std::fs::create_dir_all(r.join("experiments")).unwrap();
    std::fs::write(r.join("p.csv"), "0,0\n10,0.01\n20,0\n").unwrap();
    std::fs::write(
        r.join("experiments/p.yaml"),
        "name: p\nstudy: quarter-car\nroad: { speed: 5, profile: { file: p.csv } }\nduration: 2\nconfigurations:\n  A: { inerter: none }\n",
    )
    .unwrap();
    let files = inerterlab::spec::default_spec_files(&r.join("experiments")).unwrap();
    let studies = study::load_studies(&r.join("experiments"), &files, r).unwrap();
    let q = studies[0].kind_as::<study::QuarterCarStudy>().expect("a quarter car");
    let fields = plan::simulation_fields(&q.runs[0].simulation);
    let names: Vec<&String> = fields.keys().filter(|k| k.starts_with("road.")).collect();
    // The file's contents, not its path (moving it reruns nothing: harden5_low).
    assert_eq!(names, ["road.profile.blake3", "road.speed"]);
}
