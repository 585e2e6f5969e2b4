//! Packed results: summary-sized entries share pack files (100,000 points are not 200,000
//! files), and keep every guarantee of loose entries: read back bit for bit, listed, verified,
//! a damaged pack recomputed rather than trusted, and gc dropping what no spec references.

use crate::support;

use std::fs;
use support::Project;

fn files(p: &Project) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(p.path("cache"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.retain(|n| !n.starts_with('.') && n != "index");
    names.sort();
    names
}

#[test]
fn summary_results_share_packs_and_keep_the_cache_guarantees() {
    let p = Project::with(&[("points.yaml", &support::points(6900))]);
    let first = p.run_ok();
    assert!(first.ends_with("computed 60, reused 0\n"), "{first}");
    let names = files(&p);
    assert!(names.len() <= 4 && names.iter().all(|n| n.starts_with("pack-")), "{names:?}");
    let (_, listed, _) = p.cli(&["cache", "ls"]);
    assert_eq!(listed.lines().count(), 60, "{listed}");
    let (code, verify, _) = p.cli(&["cache", "verify"]);
    assert_eq!((code, verify.as_str()), (0, "60 entries, 0 corrupt\n"));
    let reports = support::tree(&p.path("reports"));
    let again = p.run_ok();
    assert!(again.ends_with("computed 0, reused 60\n"), "{again}");
    assert_eq!(support::tree(&p.path("reports")), reports, "read back bit for bit");
    // A pack cut short: its entries are corrupt, recomputed, never trusted.
    let pack = names.iter().find(|n| n.ends_with(".parquet")).unwrap();
    let path = p.path("cache").join(pack);
    let bytes = fs::read(&path).unwrap();
    fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let (code, verify, _) = p.cli(&["cache", "verify"]);
    assert_eq!(code, 1, "{verify}");
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("was corrupt") && !out.ends_with("computed 0, reused 60\n"), "{out}{err}");
    assert_eq!(support::tree(&p.path("reports")), reports);
    // gc: the study halved drops the other half's packed entries.
    p.write("points.yaml", &support::points(3900));
    std::thread::sleep(std::time::Duration::from_millis(1100));
    let (_, before, _) = p.cli(&["cache", "ls"]);
    let (code, gc, err) = p.cli(&["cache", "gc"]);
    assert_eq!(code, 0, "{err}");
    assert!(gc.ends_with("removed 30 entries\n"), "{gc}");
    let (_, listed, _) = p.cli(&["cache", "ls"]);
    assert_eq!(listed.lines().count(), 30, "{listed}");
    // A pack rewritten with the entries kept keeps each one's metadata (kind, study, label)
    // as it was; only its share of the bytes moves.
    let metadata = |l: &str| {
        let (head, study_label) = l.split_once(" B  ").unwrap();
        let mut words = head.split_whitespace();
        (words.next().unwrap().to_string(), words.next().unwrap().to_string(), study_label.to_string())
    };
    let before: std::collections::HashSet<_> = before.lines().map(metadata).collect();
    assert!(listed.lines().all(|l| before.contains(&metadata(l))), "{listed}\nbefore:\n{before:?}");
    let out = p.run_ok();
    assert!(out.ends_with("computed 0, reused 30\n"), "{out}");
}
