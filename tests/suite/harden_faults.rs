//! Faults through the real binary: SIGKILL at random moments, Ctrl-C, a solver that fails,
//! and two runs that must render byte-identical reports. Each run is a separate process on a
//! temp project, as a user's night sweep would be.

use crate::support;

use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};
use support::{
    assert_no_non_finite_text, differences, interrupted_count, tree, Project, H2_SEARCH, LONG, LONG_TASKS,
};

/// The repo's own experiments (every study of the paper; ~1 s cold in debug) in a temp project.
fn real_project() -> Project {
    let p = Project::with(&[]);
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    for entry in fs::read_dir(&repo).unwrap() {
        let path = entry.unwrap().path();
        // The paper's studies (163 distinct tasks): the example sweeps would only slow the kills.
        let paper = fs::read_to_string(&path).is_ok_and(|t| t.contains("\nreport: paper\n"));
        if path.extension().is_some_and(|e| e == "yaml") && paper {
            fs::copy(&path, p.path("experiments").join(path.file_name().unwrap())).unwrap();
        }
    }
    p
}

/// A small deterministic generator (xorshift64*), so a failing kill schedule can be replayed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn entry_keys(cache: &Path) -> Vec<String> {
    let mut keys: Vec<String> = fs::read_dir(cache)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter_map(|n| n.strip_suffix(".json").map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    keys.sort();
    keys
}

#[test]
fn runs_killed_at_random_moments_leave_nothing_a_later_run_trusts_wrongly() {
    let reference = real_project();
    let started = Instant::now();
    reference.run_ok();
    let cold = started.elapsed().max(Duration::from_millis(200));
    let want = tree(&reference.path("reports"));
    assert!(want.len() > 10, "{:?}", want.keys());

    let p = real_project();
    let mut rng = Rng(0x1e2e_47e1_ab5e_ed01);
    let (mut kills, mut finished) = (0, 0);
    // Delays are drawn over a window that starts at a cold run's length and adapts to how
    // long runs on this cache really last (shorter once most entries are there).
    let mut window = cold.mul_f64(1.2);
    for _ in 0..60 {
        if kills >= 24 {
            break;
        }
        let mut child = p.spawn_run();
        std::thread::sleep(window.mul_f64(rng.unit()));
        if child.try_wait().unwrap().is_some() {
            finished += 1;
            window = window.mul_f64(0.7);
        } else {
            child.kill().unwrap(); // SIGKILL
            kills += 1;
            window = window.mul_f64(1.1).min(cold.mul_f64(1.2));
        }
        child.wait().unwrap();
        // Drop about a third of the entries so the next run always has work to be killed in.
        let cache = p.path("cache");
        for key in entry_keys(&cache) {
            if rng.unit() < 0.33 {
                for ext in ["json", "parquet"] {
                    let _ = fs::remove_file(cache.join(format!("{key}.{ext}")));
                }
            }
        }
    }
    assert!(kills >= 20, "only {kills} runs were still going when killed ({finished} finished)");

    let out = p.run_ok();
    let last = out.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("computed ") && last.ends_with(&format!("reused {}", 163 - count(last))),
        "{last}"
    );
    let got = tree(&p.path("reports"));
    assert_eq!(differences(&want, &got), Vec::<String>::new(), "reports differ from an uninterrupted run");
    assert_no_non_finite_text(&got);

    let (code, verify, err) = p.cli(&["cache", "verify"]);
    assert_eq!(code, 0, "{verify}{err}");
    assert!(verify.ends_with(" 0 corrupt\n"), "{verify}");
    // A write cut by SIGKILL may leave its temp file; the cache never reads those.
    for name in tree(&p.path("cache")).keys() {
        let file = name.rsplit('/').next().unwrap();
        let known = file.starts_with(".tmp-") || file.ends_with(".json") || file.ends_with(".parquet");
        assert!(known, "stray file cache/{name}");
    }
    assert!(!got.keys().any(|k| k.contains(".tmp")), "a report temp file survived a full run");
    eprintln!("kills survived: {kills} ({finished} runs finished before their kill)");
}

/// Waits, polling, until `reached` holds while `child` is still running; `what` names it.
fn wait_while_running(child: &mut std::process::Child, what: &str, reached: impl Fn() -> bool) {
    let waited = Instant::now();
    while !reached() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before {what}");
        assert!(waited.elapsed() < Duration::from_secs(60), "not {what} in a minute");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The `computed N` of a run's last line.
fn count(last: &str) -> usize {
    last.trim_start_matches("computed ").split(',').next().unwrap().parse().unwrap()
}

#[test]
fn ctrl_c_stops_promptly_keeps_finished_tasks_and_the_rerun_reuses_them() {
    let p = Project::with(&[("long.yaml", LONG)]);
    let mut child = p.spawn_run();
    let cache = p.path("cache");
    wait_while_running(&mut child, "any task was stored", || !entry_keys(&cache).is_empty());
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: signalling our own child by its pid.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let signalled = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(signalled.elapsed() < Duration::from_secs(20), "still running 20 s after Ctrl-C");
        std::thread::sleep(Duration::from_millis(10));
    };
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(status.code(), Some(130), "{stderr}");
    // Summary-sized results are packed many to a file, so the count is the run's own; the
    // rerun below proves that many were kept.
    let kept = interrupted_count(&stderr);
    assert!((1..LONG_TASKS).contains(&kept), "{kept} of {LONG_TASKS} kept");
    assert!(!stderr.contains("panicked"));
    let leftovers: Vec<String> = tree(&cache).into_keys().filter(|n| n.contains(".tmp")).collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    assert!(tree(&p.path("reports")).is_empty(), "an interrupted run rendered reports");

    let out = p.run_ok();
    assert!(out.ends_with(&format!("computed {}, reused {kept}\n", LONG_TASKS - kept)), "{out}");
}

/// The evaluations packed in `cache`, each pack's entries counted (none before it exists).
fn packed_entries(cache: &Path) -> usize {
    if !cache.is_dir() {
        return 0;
    }
    support::packs_with_labels(cache).values().map(Vec::len).sum()
}

#[test]
fn ctrl_c_stores_every_evaluation_an_optimisation_computed() {
    // A search's evaluations wait in memory until a pack is due (thousands of them, or 2 s):
    // Ctrl-C must store those waiting, and count what reached the cache.
    // A window longer than the cap: the search runs every generation (it would stop on its
    // own once its front stopped growing, before the Ctrl-C).
    let long = H2_SEARCH.replace("seed: 1 }", "seed: 1, window: 1000 }");
    let p = Project::with(&[("h2big.yaml", &long)]);
    let mut child = p.spawn_run();
    let cache = p.path("cache");
    wait_while_running(&mut child, "its first pack", || packed_entries(&cache) > 0);
    let first_pack = packed_entries(&cache);
    std::thread::sleep(Duration::from_millis(300));
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: signalling our own child by its pid.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let kept = interrupted_count(&stderr);
    assert_eq!(packed_entries(&cache), kept, "every evaluation counted is in a pack");
    assert!(kept > first_pack, "those waiting at Ctrl-C were stored: {kept} against {first_pack}");
    let (code, verify, err) = p.cli(&["cache", "verify"]);
    assert_eq!(code, 0, "{verify}{err}");
    assert!(verify.ends_with(" 0 corrupt\n"), "{verify}");
}

#[test]
fn a_solver_failure_names_the_task_and_its_inputs_and_writes_no_report() {
    let p = Project::with(&[(
        "stiff.yaml",
        "name: stiff
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 0.5
sample_rate: 100
solver: { rtol: 1.0e-300, atol: 1.0e-300 }
configurations:
  Impossible tolerance: { inerter: { variable: { flywheel: table4 } } }
",
    )]);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 1, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for part in [
        "stiff / Impossible tolerance: solver failed: step size underflow",
        "inerter.variable.flywheel.density=",
        "solver.rtol=1e-300",
        "vehicle.sprung_mass=317.5",
    ] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(tree(&p.path("reports")).is_empty(), "a failed run rendered reports");
    assert!(entry_keys(&p.path("cache")).is_empty(), "a failed task was cached");
}

#[test]
fn two_fresh_runs_render_byte_identical_reports_without_non_finite_numbers() {
    let (a, b) = (real_project(), real_project());
    a.run_ok();
    b.run_ok();
    let (ra, rb) = (tree(&a.path("reports")), tree(&b.path("reports")));
    assert!(ra.keys().any(|k| k.ends_with(".html")) && ra.keys().any(|k| k.ends_with(".svg")));
    assert_eq!(differences(&ra, &rb), Vec::<String>::new());
    assert_no_non_finite_text(&ra);
    // And a warm rerun (every frame from the cache) renders the same bytes again.
    a.run_ok();
    assert_eq!(differences(&ra, &tree(&a.path("reports"))), Vec::<String>::new());
}
