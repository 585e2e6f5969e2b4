//! Numbers that cannot be right are refused, not presented (issue 27, hostile pass B3-B6):
//! solver tolerances looser than the rule, a metrics window holding fewer than two samples, a
//! sample rate below one sample per run, through `simulate`'s flags (a spec's own values and
//! every point of `vary`/`for_each` are in the malformed-spec corpus, `tests/specs/invalid/`);
//! and a search's candidates no equation can use are counted with their reason.

use crate::support;

use inerterlab::model::metrics::samples_in_window;
use std::process::Command;
use support::Project;

/// `simulate` takes no project: the binary alone, (exit code, stdout, stderr).
fn simulate(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab")).arg("simulate").args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

#[test]
fn simulate_refuses_settings_that_cannot_give_a_right_number() {
    for (args, names) in [
        (
            &["--rtol", "1e308", "--inerter", "variable:table4"][..],
            "--rtol (solver.rtol) must be in (0, 1e-3]",
        ),
        (&["--atol", "1e308"][..], "--atol (solver.atol) must be in (0, 1e-6]"),
        (
            &["--window", "0.501:0.509", "--sample-rate", "100"][..],
            "--window [0.501, 0.509] s holds 0 sample(s)",
        ),
        (&["--sample-rate", "0.5"][..], "--sample-rate (sample_rate) must be at least 1/duration = 1 Hz"),
    ] {
        let mut all = vec!["--duration", "1"];
        all.extend_from_slice(args);
        let (code, out, err) = simulate(&all);
        assert_eq!(code, 2, "{all:?}: {out}{err}");
        assert!(err.contains(names), "{all:?}: want `{names}` in {err}");
        assert!(out.is_empty(), "{all:?} printed a result: {out}");
    }
    // The loosest allowed values still run.
    let (code, _, err) =
        simulate(&["--duration", "1", "--sample-rate", "1", "--rtol", "1e-3", "--atol", "1e-6"]);
    assert_eq!(code, 0, "{err}");
}

/// The count the rule is judged by, against the times the model samples at (i / rate, both
/// ends included) filtered by hand.
#[test]
fn samples_in_a_window_are_counted_as_the_model_samples() {
    for (duration, rate) in [(1.0f64, 100.0f64), (5.0, 1000.0), (0.7, 30.0), (2.0, 3.0), (1.0, 1.0)] {
        let count = (duration * rate).round() as usize + 1;
        let times: Vec<f64> = (0..count).map(|i| i as f64 / rate).collect();
        for w in [[0.0, duration], [0.501, 0.509], [0.5, 0.51], [0.3, 0.3], [0.1, 0.35], [0.0, 0.0]] {
            let by_hand = times.iter().filter(|&&t| t >= w[0] && t <= w[1]).count();
            assert_eq!(samples_in_window(w, duration, rate), by_hand, "{w:?} over {duration} s at {rate} Hz");
        }
    }
}

/// A box whose one end has the flywheel's inner diameter past its outer (0.1 m): those
/// candidates are infeasible with their reason named and counted, never "failed in the solver".
#[test]
fn candidates_no_equation_can_use_are_counted_with_their_reason() {
    let p = Project::with(&[(
        "box.yaml",
        "name: box
study: optimisation
duration: 1
sample_rate: 100
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  inerter.variable.flywheel.inner_diameter: [0.01, 0.2]
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
algorithm: { nsga2: { population: 8, generations: 2, seed: 1 } }
",
    )]);
    p.run_ok();
    let md = std::fs::read_to_string(p.path("reports/box.md")).unwrap();
    let notice =
        md.lines().find(|l| l.contains("candidates cannot be simulated")).unwrap_or_else(|| panic!("{md}"));
    assert!(
        notice.contains("inner_diameter` must be smaller than outer") && notice.contains("(0.1 m), got 0."),
        "{notice}"
    );
    assert!(!md.contains("failed in the solver"), "{md}");
}

/// A bump the run never reaches at some candidates of a box (its start and the duration are
/// both variables): those are named for the road, not as a solver failure.
#[test]
fn candidates_that_miss_the_bump_are_named_for_the_road_not_the_solver() {
    let p = Project::with(&[(
        "bump.yaml",
        "name: bump
study: optimisation
sample_rate: 100
duration: 2
road: { speed: 10, bump: { height: 0.05, length: 2, start: 0.2 } }
configuration: { inerter: { passive: { inertance: 5 } } }
variables:
  road.bump.start: [0, 1.5]
  duration: [0.5, 2]
objectives: [ minimise body_acceleration.rms ]
algorithm: { nsga2: { population: 8, generations: 2, seed: 1 } }
",
    )]);
    p.run_ok();
    let md = std::fs::read_to_string(p.path("reports/bump.md")).unwrap();
    assert!(!md.contains("failed in the solver"), "{md}");
    let notice =
        md.lines().find(|l| l.contains("candidates cannot be simulated")).unwrap_or_else(|| panic!("{md}"));
    assert!(notice.contains("road.bump.start: the tyre reaches the bump at"), "{notice}");
}

/// RMS without underflow or overflow of the squares: of a signal of size 1e-300 it is that
/// size (it was 0 beside a nonzero peak), of 1e200 it is finite; of an ordinary signal it is
/// bit for bit sqrt(sum x^2 / n) summed in order.
#[test]
fn rms_of_tiny_and_huge_signals_is_their_size_and_of_ordinary_ones_unchanged() {
    use inerterlab::model::metrics::rms;
    let close = |a: f64, b: f64| ((a - b) / b).abs() < 1e-12;
    let tiny = [3e-304, -3e-304, 3e-304, -3e-304];
    assert!(close(rms(&tiny), 3e-304), "{}", rms(&tiny));
    let mixed = [1e-300, 0.0, -2e-300, 2e-300];
    assert!(close(rms(&mixed), (9.0f64 / 4.0).sqrt() * 1e-300), "{}", rms(&mixed));
    assert!(close(rms(&[1e200, -1e200]), 1e200), "{}", rms(&[1e200, -1e200]));
    let ordinary: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin() * 1.3).collect();
    let plain = (ordinary.iter().fold(0.0, |s, x| s + x * x) / 1000.0).sqrt();
    assert_eq!(rms(&ordinary).to_bits(), plain.to_bits());
    assert_eq!(rms(&[0.0, 0.0]), 0.0);
}

/// Through the binary: a 1e-300 m step gives a body RMS of the peak's size, not 0.
#[test]
fn a_tiny_road_gives_an_rms_of_its_size_not_zero() {
    let (code, out, err) = simulate(&["--road", "step:1e-300", "--duration", "1", "--sample-rate", "100"]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let body = &json["metrics"]["body_acceleration"];
    let (rms, peak) = (body["rms"].as_f64().unwrap(), body["peak"].as_f64().unwrap());
    assert!(peak > 0.0 && rms > 0.01 * peak && rms <= peak, "rms {rms}, peak {peak}: {out}");
}
