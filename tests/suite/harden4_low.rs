//! The low-severity defects of issue 27 (item 21) mended here, through the real binary:
//! - a closed stderr loses the error line, not the exit code (was a panic, exit 101);
//! - the one-shot `response` checks its inputs as a spec's are: the H2 road's speed is a
//!   road's (1e308 m/s printed a null H2 with exit 0), its frequencies rise;
//! - numbers past floating point are said to be that, not "is the damping zero?".

use crate::support;

use std::process::{Command, Stdio};
use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(60);

#[test]
fn a_closed_stderr_keeps_the_exit_code_of_a_refusal() {
    use std::os::fd::{FromRawFd as _, OwnedFd};
    let p = Project::with(&[("bad.yaml", "name: bad\nstudy: no-such-kind\n")]);
    for args in [&["run", "--root"][..], &["plan", "--root"]] {
        // Stderr a pipe whose reader is gone: each write fails with EPIPE (std's `eprintln!`
        // panicked on it, exit 101).
        let mut fds = [0; 2];
        // SAFETY: `fds` has room for the two descriptors pipe writes.
        assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
        // SAFETY: both descriptors were just opened by pipe and are owned here alone.
        let (reader, writer) = unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) };
        drop(reader);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_inerterlab"));
        cmd.args(args).arg(p.root()).stdout(Stdio::null()).stderr(Stdio::from(writer));
        let status = cmd.status().unwrap();
        assert_eq!(status.code(), Some(2), "{args:?}: {status:?}");
    }
}

#[test]
fn response_refuses_what_a_spec_refuses() {
    let p = Project::with(&[]);
    let cases: [(&[&str], &str); 4] = [
        (&["--speed", "1e308"], "--speed: must be > 0 and at most 100 m/s"),
        (&["--kappa", "1e300"], "--kappa: must be > 0 and at most"),
        (&["--frequency", "5,1,2"], "--frequency: frequencies must rise"),
        (&["--frequency", "1,1"], "--frequency: frequencies must rise"),
    ];
    for (extra, message) in cases {
        let mut args = vec!["response", "--inerter", "passive:6"];
        if !extra.contains(&"--frequency") {
            args.extend(["--frequency", "1,2"]);
        }
        args.extend(extra);
        let (code, out, err) = p.oneshot_within(&args, LIMIT);
        assert_eq!(code, 2, "{extra:?}: {out}{err}");
        assert!(err.contains(message), "{extra:?}: {err}");
        assert!(out.is_empty(), "{extra:?}: {out}");
    }
    // A spec's H2 road is held to the same rule.
    let spec = "name: fr\nstudy: frequency-response\nspeed: 1e308\nconfigurations:\n  X: { inerter: none }\n";
    p.write("fr.yaml", spec);
    let (code, _, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("fr.yaml:3:") && err.contains("speed: must be > 0 and at most 100 m/s"), "{err}");
}

#[test]
fn a_spring_past_floating_point_is_not_called_undamped() {
    let p = Project::with(&[]);
    let strut = "{ parallel: [ { spring: 1e300 }, { damper: 1500 } ] }";
    let args = ["response", "--strut", strut, "--frequency", "1,2"];
    let (code, out, err) = p.oneshot_within(&args, LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(!err.contains("damping zero"), "{err}");
    assert!(err.contains("past floating point"), "{err}");
}
