//! Concurrent runs of one project, `cache gc` during runs, `gc FILE`, and SIGTERM / SIGHUP:
//! through the real binary. The loops use tiny specs so that they stay a few seconds each
//! (50 iterations of two and of three runs: 100 took 20-30 s on two busy cores).

use crate::support;

use std::collections::BTreeMap;
use std::fs;
use std::time::Duration;
use support::{finish_within, tree, Project, CAR, LONG, SWEEP};

const LIMIT: Duration = Duration::from_secs(120);

/// Three tiny studies that all land in one report, `shared`.
fn shared_specs() -> [(&'static str, String); 3] {
    let one = SWEEP.replace("title: Two materials\n", "title: Two materials\nreport: shared\n");
    let two =
        CAR.replace("name: car\n", "name: car\nreport: shared\n").replace("duration: 0.5", "duration: 0.2");
    let three = SWEEP
        .replace("name: sweep\n", "name: metals\nreport: shared\n")
        .replace("PLA: 1240, Steel: 8000", "Aluminium: 2700, Brass: 8500");
    [("a.yaml", one), ("b.yaml", two), ("c.yaml", three)]
}

/// The spec sets the concurrent runs use: each runs a different selection.
const SETS: [&[&str]; 3] = [&["experiments/a.yaml"], &["experiments/b.yaml", "experiments/c.yaml"], &[]];

fn project() -> Project {
    let specs = shared_specs();
    let refs: Vec<(&str, &str)> = specs.iter().map(|(n, t)| (*n, t.as_str())).collect();
    Project::with(&refs)
}

/// `run` and the set's spec files, by absolute path (paths are taken from the working directory).
fn run_args(p: &Project, set: &[&str]) -> Vec<String> {
    let mut args = vec!["run".to_string()];
    args.extend(set.iter().map(|s| p.path(s).display().to_string()));
    args
}

/// reports/ of a run of each spec set alone: the only states a concurrent run may leave.
fn references(sets: &[&[&str]]) -> Vec<BTreeMap<String, Vec<u8>>> {
    sets.iter()
        .map(|set| {
            let p = project();
            let args = run_args(&p, set);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let (code, out, err) = p.cli_within(&args, LIMIT);
            assert_eq!(code, 0, "{out}{err}");
            tree(&p.path("reports"))
        })
        .collect()
}

fn concurrent_runs(runs: usize, iterations: usize) {
    let sets = &SETS[..runs];
    // A run of some specs renders their report whole from the cache, or leaves it alone while a
    // study of it is not computed yet: the full report, or (before every study is cached) none.
    let mut want = references(&[&[]]);
    want.push(BTreeMap::new());
    let p = project();
    for i in 0..iterations {
        let children: Vec<_> = sets
            .iter()
            .map(|set| {
                let args = run_args(&p, set);
                let args: Vec<&str> = args.iter().map(String::as_str).collect();
                p.spawn(&args)
            })
            .collect();
        for child in children {
            let (code, out, err) = finish_within(child, LIMIT, "run");
            assert_eq!(code, 0, "iteration {i}: a concurrent run failed:\n{out}{err}");
        }
        let got = tree(&p.path("reports"));
        assert!(
            want[..if i == 0 { 2 } else { 1 }].contains(&got),
            "iteration {i}: reports/ is no single run's output (files {:?})",
            got.keys().collect::<Vec<_>>()
        );
    }
}

#[test]
fn two_concurrent_runs_of_different_spec_sets_leave_consistent_reports() {
    concurrent_runs(2, 50);
}

#[test]
fn three_concurrent_runs_of_different_spec_sets_leave_consistent_reports() {
    concurrent_runs(3, 50);
}

/// gc of experiments/ while a spec outside it runs: the run's entries are unreferenced, so
/// gc removes them between runs, and each run computes and writes them again under gc.
#[test]
fn gc_during_runs_never_deletes_what_a_live_run_uses() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    let outside = p.path("outside.yaml");
    fs::write(&outside, CAR.replace("duration: 0.5", "duration: 0.2")).unwrap();
    let outside = outside.to_str().unwrap().to_string();
    let mut skipped = 0;
    for i in 0..20 {
        let run = p.spawn(&["run", &outside]);
        let mut gcs = 0;
        let mut run = Some(run);
        while let Some(mut child) = run.take() {
            if child.try_wait().unwrap().is_some() {
                let (code, out, err) = finish_within(child, LIMIT, "run");
                assert_eq!(code, 0, "iteration {i} (after {gcs} gcs): the run failed:\n{out}{err}");
                break;
            }
            run = Some(child);
            let (code, out, err) = p.cli_within(&["cache", "gc"], LIMIT);
            assert_eq!(code, 0, "{out}{err}");
            skipped += out.lines().filter(|l| l.starts_with("kept ") && l.contains("live run")).count();
            gcs += 1;
        }
    }
    // With no run live, gc removes the outside spec's entries at last.
    let (code, out, _) = p.cli_within(&["cache", "gc"], LIMIT);
    assert_eq!(code, 0);
    assert!(!out.contains("live run"), "{out}");
    eprintln!("gc kept entries of a live run {skipped} times");
}

#[test]
fn gc_of_a_spec_file_keeps_what_the_rest_of_experiments_references() {
    let p = Project::with(&[("sweep.yaml", SWEEP), ("car.yaml", CAR)]);
    p.run_ok();
    let sweep = p.path("experiments/sweep.yaml").display().to_string();
    let (code, out, err) = p.cli_within(&["cache", "gc", &sweep], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(out.lines().last(), Some("removed 0 entries"), "{out}");
    // A spec outside experiments/ adds to what is kept; --only-these keeps only its own.
    let (code, out, err) = p.cli_within(&["cache", "gc", "--only-these", &sweep], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(out.lines().last(), Some("removed 3 entries"), "{out}");
}

#[test]
fn sigterm_and_sighup_stop_a_run_as_ctrl_c_does() {
    for (signal, code) in [(libc::SIGTERM, 143), (libc::SIGHUP, 129)] {
        let p = Project::with(&[("long.yaml", LONG)]);
        let child = p.spawn(&["run"]);
        let cache = p.path("cache");
        let started = std::time::Instant::now();
        // Signal once the run has stored a task, so its handler is surely installed.
        while !fs::read_dir(&cache)
            .is_ok_and(|d| d.flatten().any(|e| e.file_name().to_string_lossy().ends_with(".json")))
        {
            assert!(started.elapsed() < Duration::from_secs(60), "no task finished in a minute");
            std::thread::sleep(Duration::from_millis(5));
        }
        let pid = libc::pid_t::try_from(child.id()).unwrap();
        // SAFETY: signalling our own child by its pid.
        assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
        let (got, _, err) = finish_within(child, Duration::from_secs(30), "signalled run");
        assert_eq!(got, code, "signal {signal}: {err}");
        assert!(err.starts_with("interrupted: computed "), "{err}");
        let leftovers: Vec<String> = tree(&cache).into_keys().filter(|n| n.contains(".tmp")).collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
}
