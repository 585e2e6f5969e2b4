//! A search's whole cost is estimated before anything runs (issue 27, items 9 and 10): an
//! optimisation is held to the time limit, its spec's `budget:`, `--memory` and the disk as a
//! grid of tasks is, sized from its population times its generation cap (or its pattern
//! searches' poll cap), and what the cache already holds of it does not count against time.

use crate::support;

use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(60);

/// NSGA-II on a time simulation at `max_step: 1e-6`: 5e6 solver steps a candidate, 1e5
/// candidates, hours of work in nine lines.
const LONG_SEARCH: &str = "name: long-search
study: optimisation
solver: { max_step: 1.0e-6 }
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 100]
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
algorithm: { nsga2: { population: 100, generations: 999, seed: 1 } }
";

#[test]
fn a_search_over_the_time_limit_is_refused_before_it_starts() {
    let p = Project::with(&[("long.yaml", LONG_SEARCH)]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["error: long-search / its search (at most 100000 evaluations)", " h on ", "--yes"] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(!p.path("reports").exists());
    // Nothing of it computed: the cache holds no evaluation.
    let cached = std::fs::read_dir(p.path("cache")).map_or(0, |d| {
        d.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("pack")).count()
    });
    assert_eq!(cached, 0, "evaluations were computed before the refusal");
    // Its own `budget:` replaces the run's limit, and says so.
    p.write("long.yaml", &format!("{LONG_SEARCH}budget: 60\n"));
    let (code, _, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("its spec's `budget:`"), "{err}");
}

/// 1,000,000 H2 evaluations (the most a spec may ask for): each is cheap, but all of them are
/// held while the search runs.
fn big_search() -> String {
    support::h2_search("big-search", 1000, 999)
}

#[test]
fn a_search_over_the_memory_budget_is_refused_before_it_starts() {
    let p = Project::with(&[("big.yaml", &big_search())]);
    let (code, out, err) = p.cli_within(&["run", "--memory", "300M"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["big-search / its search (at most 1000000 evaluations)", "budget of 300.0 MiB", "--memory"] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(!p.path("reports").exists());
}

/// A small H2 search, computed once; then held to a `budget:` its whole search is over: the
/// cache holds all of it, so the rerun computes nothing and is not refused.
#[test]
fn what_the_cache_holds_of_a_search_does_not_count_against_its_time() {
    let small = support::h2_search("big-search", 20, 9);
    let p = Project::with(&[("small.yaml", &small)]);
    p.run_ok();
    // 200 evaluations at a quarter millisecond each are well over a microsecond.
    p.write("small.yaml", &format!("{small}budget: 1.0e-6\n"));
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "a cached search was refused: {out}{err}");
    // A search that needs more than the cache holds is refused.
    p.write("small.yaml", &format!("{}budget: 1.0e-6\n", small.replace("generations: 9", "generations: 19")));
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("its spec's `budget:`"), "{err}");
}

/// A strut of 20,000 branches (a 0.9 MB spec) has 40,001 internal states (with the static spring beside them): its dense
/// state-space form alone would be 13 GB. Counted before any matrix is built, it is refused
/// at once: `plan` exits 2 within an address space of 2 GiB (before, it took 5.7 GB or
/// aborted, exit 134).
#[test]
fn a_strut_too_large_to_realise_is_refused_before_its_matrices_are_built() {
    use std::os::unix::process::CommandExt as _;
    let branches = "      - series: [{spring: 2e4}, {inerter: 10}]\n".repeat(20_000);
    let spec = format!(
        "name: wide\nstudy: quarter-car\nduration: 0.5\nconfigurations:\n  Wide:\n    strut:\n      parallel:\n      - {{ spring: 20000 }}\n{branches}"
    );
    let p = Project::with(&[("wide.yaml", &spec)]);
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"));
    cmd.args(["plan", "--root"]).arg(p.root());
    // SAFETY: setrlimit is async-signal-safe; the limit applies to the child alone.
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit { rlim_cur: 2 << 30, rlim_max: 2 << 30 };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) == 0 {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        });
    }
    let child =
        cmd.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let (code, out, err) = support::finish_within(child, LIMIT, "plan");
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("40001 internal states; at most 16"), "{err}");
}
