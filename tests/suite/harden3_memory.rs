//! Peak memory of a long run, measured on the real binary: it no longer grows with the
//! series' length (the samples are streamed to the cache and read back a chunk at a time).

use crate::support;

use support::{record, Project};

/// Runs `inerterlab run` on a project and returns its peak resident memory [bytes], from the
/// kernel's accounting of the child (`wait4`'s `ru_maxrss`).
fn peak_of_run(p: &Project) -> u64 {
    let out = std::fs::File::create(p.path("run.out")).unwrap();
    let err = std::fs::File::create(p.path("run.err")).unwrap();
    // Reaped by `wait4` below, which reports the child's peak memory as `wait` does not.
    #[allow(clippy::zombie_processes)]
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["run", "--root"])
        .arg(p.root())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap();
    let mut status = 0;
    // SAFETY: rusage is plain data, written by the kernel.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32);
    let log = std::fs::read_to_string(p.path("run.err")).unwrap_or_default();
    assert!(libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0, "run failed: {log}");
    usage.ru_maxrss as u64 * 1024
}

/// The memory of a long run no longer grows with its length: 30 s at 10 kHz (3e5 samples,
/// 14 MB of columns) peaks within 24 MiB of a 1 s run of the same car. Before streaming, the
/// debug binary peaked at 86 MiB for 30 s and 39 MiB for 1 s (+47 MiB, 200 B a sample); now
/// 34 and 27 MiB.
#[test]
fn a_long_runs_peak_memory_does_not_grow_with_its_length() {
    let short = peak_of_run(&Project::with(&[("record.yaml", &record(1))]));
    let long = peak_of_run(&Project::with(&[("record.yaml", &record(30))]));
    let mib = |b: u64| b as f64 / (1 << 20) as f64;
    assert!(long < short + (24 << 20), "30 s peaked at {:.0} MiB, 1 s at {:.0} MiB", mib(long), mib(short));
}
