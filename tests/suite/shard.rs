//! `run --shard K/N` and `slurm` (without a Slurm: tests/slurm/run.sh runs a real one):
//! shards are disjoint and cover every task whatever the spec order, four shards then a plain
//! run give the reports of one local run byte for byte, and the job scripts say what they run.

use crate::support;

use inerterlab::run::{self, Paths};
use inerterlab::shard::Shard;
use std::collections::BTreeSet;
use support::{differences, tree, Project, CAR, SPECS, STUDY, SWEEP};

/// Every spec kind, plus a quarter-car sweep for a few dozen keys.
fn specs() -> Vec<(&'static str, String)> {
    let mut out: Vec<(&str, String)> = SPECS.iter().map(|(n, t)| (*n, t.to_string())).collect();
    out.push((
        "grid.yaml",
        "name: grid\nstudy: quarter-car\nduration: 0.2\nsample_rate: 100\nvary:\n  vehicle.suspension_damping: { from: 1000, to: 3000, step: 250 }\n  inerter.passive.inertance: [0, 3, 6]\nconfigurations:\n  Passive: { inerter: { passive: { inertance: 6 } } }\n".to_string(),
    ));
    out
}

fn project() -> Project {
    let specs = specs();
    let refs: Vec<(&str, &str)> = specs.iter().map(|(n, t)| (*n, t.as_str())).collect();
    Project::with(&refs)
}

fn keys(p: &Project) -> Vec<String> {
    let studies = run::load(&Paths::at(p.root()), &[]).unwrap();
    let keys: BTreeSet<String> = studies.iter().flat_map(inerterlab::study::tasks).map(|t| t.key).collect();
    keys.into_iter().collect()
}

#[test]
fn shards_are_disjoint_and_cover_every_key() {
    let p = project();
    let keys = keys(&p);
    assert!(keys.len() > 30, "{}", keys.len());
    for n in 1..=7u64 {
        let shards: Vec<Shard> = (1..=n).map(|k| Shard { index: k, count: n }).collect();
        for key in &keys {
            assert_eq!(shards.iter().filter(|s| s.owns(key)).count(), 1, "{key} in {n} shards");
        }
        // Even to within sampling noise: no shard of 4 or fewer is empty here.
        if n <= 4 {
            assert!(shards.iter().all(|s| keys.iter().any(|k| s.owns(k))), "an empty shard of {n}");
        }
    }
}

/// `computed N` of a shard's summary line.
fn computed(out: &str) -> usize {
    let at = out.find("computed ").unwrap_or_else(|| panic!("{out}"));
    out[at + 9..].split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap()
}

#[test]
fn shards_in_any_spec_order_compute_each_missing_task_once_and_render_nothing() {
    let p = project();
    let total = keys(&p).len();
    // Half the specs cached first: the shards slice what is missing.
    let (code, out, err) = p.cli(&["run", &p.path("experiments/car.yaml").display().to_string()]);
    assert_eq!(code, 0, "{out}{err}");
    let cached = out.split("computed ").nth(1).unwrap().split(',').next().unwrap().parse::<usize>().unwrap();
    let _ = std::fs::remove_dir_all(p.path("reports"));
    let mut files: Vec<String> =
        specs().iter().map(|(n, _)| p.path(&format!("experiments/{n}")).display().to_string()).collect();
    let mut sum = 0;
    for k in 1..=3 {
        files.rotate_left(1); // a different order for every shard
        let shard = format!("{k}/3");
        let mut args = vec!["run", "--shard", &shard];
        args.extend(files.iter().map(String::as_str));
        let (code, out, err) = p.cli(&args);
        assert_eq!(code, 0, "{out}{err}");
        assert!(out.starts_with(&format!("shard {k}/3: ")), "{out}");
        sum += computed(&out);
    }
    assert_eq!(sum + cached, total, "every missing task once");
    assert!(!p.path("reports").exists(), "a shard renders nothing");
    let (_, plan, _) = p.cli(&["plan"]);
    assert!(plan.ends_with(&format!("{total} tasks: {total} cached, 0 to compute\n")), "{plan}");
}

#[test]
fn four_shards_then_a_run_give_the_reports_of_a_local_run_byte_for_byte() {
    let local = project();
    local.run_ok();
    let sharded = project();
    for k in 1..=4 {
        let shard = format!("{k}/4");
        let (code, out, err) = sharded.cli(&["run", "--shard", &shard]);
        assert_eq!(code, 0, "{out}{err}");
    }
    let out = sharded.run_ok();
    assert!(out.contains("computed 0,"), "{out}");
    let (a, b) = (tree(&local.path("reports")), tree(&sharded.path("reports")));
    assert!(!a.is_empty());
    assert_eq!(differences(&a, &b), Vec::<String>::new());
}

#[test]
fn bad_shards_are_usage_errors() {
    let p = Project::with(&[("car.yaml", CAR)]);
    for bad in ["0/4", "5/4", "1/0", "x", "2", "a/b"] {
        let (code, _, err) = p.cli(&["run", "--shard", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.starts_with(&format!("error: --shard {bad}: ")), "{err}");
    }
    // `slurm` outside a job array, and with an index out of its range.
    let env = |id: Option<&'static str>, count: Option<&'static str>| {
        move |name: &str| match name {
            "SLURM_ARRAY_TASK_ID" => id.map(String::from),
            "SLURM_ARRAY_TASK_COUNT" => count.map(String::from),
            _ => None,
        }
    };
    assert_eq!(Shard::parse("slurm", env(Some("3"), Some("4"))), Ok(Shard { index: 3, count: 4 }));
    let err = Shard::parse("slurm", env(None, Some("4"))).unwrap_err().to_string();
    assert!(err.contains("SLURM_ARRAY_TASK_ID` is not set"), "{err}");
    let err = Shard::parse("slurm", env(Some("0"), Some("4"))).unwrap_err().to_string();
    assert!(err.contains("--array=1-N"), "{err}");
    let (code, _, err) = p.cli(&["run", "--shard", "slurm"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn slurm_writes_an_array_of_shards_and_a_report_job() {
    let p = Project::with(&[("sweep.yaml", SWEEP), ("study.yaml", STUDY)]);
    let (code, out, err) =
        p.cli(&["slurm", "--jobs", "3", "--partition", "short", "--time", "0:10:00", "--cpus", "2"]);
    assert_eq!(code, 0, "{out}{err}");
    let dir = std::fs::read_dir(p.path("cache/slurm")).unwrap().next().unwrap().unwrap().path();
    let array = std::fs::read_to_string(dir.join("array.sh")).unwrap();
    let report = std::fs::read_to_string(dir.join("report.sh")).unwrap();
    for line in [
        "#SBATCH --array=1-3",
        "#SBATCH --partition=short",
        "#SBATCH --time=0:10:00",
        "#SBATCH --cpus-per-task=2",
    ] {
        assert!(
            array.contains(line) && (line.contains("array") || report.contains(line)),
            "{line}\n{array}\n{report}"
        );
    }
    assert!(array.contains("run --shard \"$SLURM_ARRAY_TASK_ID/3\" --root /"), "{array}");
    assert!(report.contains(" run --root /") && !report.contains("--shard"), "{report}");
    assert!(out.contains("submit: id=$(sbatch --parsable /"), "{out}");
    assert!(out.contains("sbatch --parsable --dependency=afterok:${id%%;*} /"), "{out}");
    // The same command writes the same scripts; nothing was computed.
    let (code, again, _) =
        p.cli(&["slurm", "--jobs", "3", "--partition", "short", "--time", "0:10:00", "--cpus", "2"]);
    assert_eq!((code, again), (0, out));
    assert_eq!(std::fs::read_dir(p.path("cache/slurm")).unwrap().count(), 1);
    // Options that would smuggle lines into the script, and no jobs.
    for bad in [
        &["--jobs", "0"][..],
        &["--jobs", "2", "--partition", "a\n#SBATCH --x"],
        &["--jobs", "2", "--time", "1 h"],
    ] {
        let mut args = vec!["slurm"];
        args.extend_from_slice(bad);
        let (code, _, err) = p.cli(&args);
        assert_eq!(code, 2, "{bad:?}: {err}");
    }
}
