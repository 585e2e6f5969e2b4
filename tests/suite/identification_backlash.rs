//! Backlash (`identify::backlash`): a dead band of gap g, contact stiffness k_c and contact
//! damping α in series with an inerter b and a damper c behind it, fitted to records made here
//! by an independent computation, not the tool's: the same stated force law (beyond the gap,
//! penetration p = |δ| − g, F = ± k_c p (1 + α ṗ)⁺ (Hunt & Crossley 1975, n = 1); 0 within
//! it; δ = x − y; b ÿ + c ẏ = F) integrated under the exact drive x = X sin(ωt) by
//! the classical Runge-Kutta scheme at forty steps a sample, each contact's closing and opening
//! located by bisection to 1e-12 s (so no step straddles the law's kink), from rest ten
//! seconds before the record starts (the damper has then taken any start-up to e^-30). The
//! tool instead integrates the record's samples at the sample interval and finds the periodic
//! steady state by shooting.

use super::identification::Noise;
use super::identification_device::{project, row, within};
use super::identification_study::{json, PARAMETER_KEYS};
use inerterlab::identify::Record;
use std::f64::consts::PI;

/// The device behind the play, and the play.
#[derive(Clone, Copy)]
struct Truth {
    gap: f64,
    contact: f64,
    alpha: f64,
    b: f64,
    c: f64,
}

const TRUTH: Truth = Truth { gap: 0.001, contact: 5.0e5, alpha: 100.0, b: 100.0, c: 300.0 };
const RATE: f64 = 2000.0;

/// The contact's side: −1, 0 (in the gap), +1, of deflection δ.
fn side(delta: f64, gap: f64) -> i32 {
    if delta > gap {
        1
    } else if delta < -gap {
        -1
    } else {
        0
    }
}

/// The force through the play on `side` (held through a step: the events are located), at
/// deflection `delta` and its rate `rate`.
fn law(t: &Truth, side: i32, delta: f64, rate: f64) -> f64 {
    let s = f64::from(side);
    let (p, p_rate) = (s * delta - t.gap, s * rate);
    if side == 0 {
        0.0
    } else {
        s * t.contact * p * (1.0 + t.alpha * p_rate).max(0.0)
    }
}

/// One RK4 step of length h from time `time`, the contact's side held.
fn rk4(t: &Truth, x: &Drive, time: f64, h: f64, s: (f64, f64), on: i32) -> (f64, f64) {
    let f = |time: f64, (y, u): (f64, f64)| (u, (law(t, on, x.0(time) - y, x.1(time) - u) - t.c * u) / t.b);
    let k1 = f(time, s);
    let k2 = f(time + h / 2.0, (s.0 + h / 2.0 * k1.0, s.1 + h / 2.0 * k1.1));
    let k3 = f(time + h / 2.0, (s.0 + h / 2.0 * k2.0, s.1 + h / 2.0 * k2.1));
    let k4 = f(time + h, (s.0 + h * k3.0, s.1 + h * k3.1));
    (
        s.0 + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
        s.1 + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
    )
}

/// The drive's displacement and velocity at a time.
struct Drive(Box<dyn Fn(f64) -> f64>, Box<dyn Fn(f64) -> f64>);

/// The force through the play at every sample of a `seconds` record at `RATE` under
/// x = X sin(2π f t): event-located integration from rest 10 s before t = 0.
fn through_play(t: &Truth, f: f64, amplitude: f64, seconds: f64) -> (Vec<f64>, Vec<f64>) {
    let w = 2.0 * PI * f;
    let drive =
        Drive(Box::new(move |t| amplitude * (w * t).sin()), Box::new(move |t| amplitude * w * (w * t).cos()));
    let x = |time: f64| drive.0(time);
    let h = 1.0 / (RATE * 40.0);
    let warm = 10.0;
    let (mut time, mut s) = (-warm, (x(-warm), 0.0));
    let mut on = side(x(time) - s.0, t.gap);
    let samples = (seconds * RATE) as usize + 1;
    let (mut times, mut force) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    for i in 0..samples {
        let until = i as f64 / RATE;
        // Steps of h up to the sample, each cut at a contact's event.
        while until - time > 1e-13 {
            let step = h.min(until - time);
            let next = rk4(t, &drive, time, step, s, on);
            let now = side(x(time + step) - next.0, t.gap);
            if now == on {
                (time, s) = (time + step, next);
                continue;
            }
            // The event within the step: bisect on the step's length, the side held.
            let (mut lo, mut hi) = (0.0, step);
            while hi - lo > 1e-12 {
                let mid = 0.5 * (lo + hi);
                let at = rk4(t, &drive, time, mid, s, on);
                if side(x(time + mid) - at.0, t.gap) == on {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            s = rk4(t, &drive, time, hi, s, on);
            time += hi;
            on = side(x(time) - s.0, t.gap);
        }
        times.push(until);
        force.push(law(t, on, x(until) - s.0, drive.1(until) - s.1));
    }
    (times, force)
}

/// A record of the play's force at `f` Hz, `noise` N of load-cell noise.
fn record(t: &Truth, f: f64, amplitude: f64, noise: f64, rng: &mut Noise) -> Record {
    let (time, force) = through_play(t, f, amplitude, 1.5);
    let w = 2.0 * PI * f;
    let displacement = time.iter().map(|s| amplitude * (w * s).sin()).collect();
    let force = force.iter().map(|v| v + noise * rng.normal()).collect();
    Record { time, displacement, force, velocity: None, acceleration: None }
}

/// The tool's force of the same device under the same (noise-free) samples is the test's:
/// its integration at the sample interval and its shooting for the steady state agree with
/// the event-located integration from rest to 0.5 % of the force's peak (the contacts'
/// ringing at √(k_c/b) = 22.5 Hz included).
#[test]
fn the_tools_backlash_force_is_the_event_located_integrations() {
    use inerterlab::identify::backlash::Backlash;
    let tool = Backlash {
        gap: TRUTH.gap,
        contact: TRUTH.contact,
        contact_damping: TRUTH.alpha,
        inertance: TRUTH.b,
        damping: TRUTH.c,
        stiffness: 0.0,
    };
    for f in [1.0, 3.0, 6.0] {
        let r = record(&TRUTH, f, 0.005, 0.0, &mut Noise(1));
        let force = tool.force(&r.displacement, 1.0 / RATE, f).unwrap();
        let peak = r.force.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = r.force.iter().zip(&force).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 5e-3 * peak, "{f} Hz: {worst} N of {peak} N");
        // The play shows: the force is nil over part of each period (the gap in transit).
        let idle = r.force.iter().filter(|v| v.abs() < 1e-9).count();
        assert!(idle > r.force.len() / 50, "{f} Hz: {idle} samples in the gap");
    }
}

const SPEC: &str = "name: backlash-fit
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
models:
  Backlash:
    series:
      - { backlash: { gap: fit, stiffness: fit, damping: fit } }
      - { parallel: [ { inerter: fit, name: b }, { damper: fit, name: c } ] }
  Without backlash:
    parallel: [ { inerter: fit, name: b }, { damper: fit, name: c } ]
";

/// Issue 31: backlash recovered within its intervals from records of the independent
/// integration (1, 3, 6 Hz, 5 mm, 2 N of noise), and preferred to the model without it.
#[test]
fn backlash_is_recovered_within_its_intervals() {
    let mut rng = Noise(31);
    let records: Vec<(f64, Record)> =
        [1.0, 3.0, 6.0].iter().map(|&f| (f, record(&TRUTH, f, 0.005, 2.0, &mut rng))).collect();
    let p = project(SPEC, &records);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(!err.contains("was not fitted"), "{err}");
    let rows = json(&p, &["results", "backlash-fit", "--format", "json"], &PARAMETER_KEYS);
    within(&rows, "Backlash", "backlash_gap", TRUTH.gap);
    within(&rows, "Backlash", "backlash_stiffness", TRUTH.contact);
    within(&rows, "Backlash", "backlash_damping", TRUTH.alpha);
    within(&rows, "Backlash", "b", TRUTH.b);
    within(&rows, "Backlash", "c", TRUTH.c);
    let keys = ["study", "model", "record", "residual_rms", "nrmse", "aic", "bic"];
    let fits = json(&p, &["results", "backlash-fit", "--fits", "--format", "json"], &keys);
    let aic = |model: &str| -> f64 {
        fits.iter().filter(|r| r["model"] == model).map(|r| r["aic"].as_f64().unwrap()).sum()
    };
    assert!(aic("Backlash") + 10.0 < aic("Without backlash"), "{fits:?}");
    // The residual at the noise: the model is the device.
    for r in fits.iter().filter(|r| r["model"] == "Backlash") {
        let rms = r["residual_rms"].as_f64().unwrap();
        assert!((rms - 2.0).abs() < 0.15, "{r:?}");
    }
    let html = std::fs::read_to_string(p.path("reports/backlash-fit.html")).unwrap();
    assert!(html.contains("periodic steady state"), "the fit's note says how the node starts");
}

/// A gap wider than the stroke never closes: the records cannot tell the backlash from none,
/// and the fit says so (its values and the inerter's behind it not identifiable, no interval,
/// wherever the optimum puts the gap: one the strokes close may fit the noise with a play of
/// a few grams), while the damper beside it (outside the play, 200 N s/m) is recovered.
#[test]
fn a_gap_the_stroke_never_closes_is_said_to_be_not_identifiable() {
    let spec = "name: wide-gap
study: identification
data: [records/r1.csv, records/r3.csv, records/r6.csv]
device:
  parallel:
    - { damper: fit, name: c0 }
    - series:
        - { backlash: { gap: fit, stiffness: fit, damping: fit } }
        - { inerter: fit, name: b }
";
    let mut rng = Noise(5);
    let w = |f: f64| 2.0 * PI * f;
    let records: Vec<(f64, Record)> = [1.0, 3.0, 6.0]
        .iter()
        .map(|&f| {
            // 0.5 mm of stroke against a 1 mm gap: nothing passes the play, only the damper.
            let mut r = record(&TRUTH, f, 0.0005, 0.0, &mut rng);
            assert!(r.force.iter().all(|v| *v == 0.0));
            for (i, v) in r.force.iter_mut().enumerate() {
                *v = 200.0 * 0.0005 * w(f) * (w(f) * r.time[i]).cos() + 0.2 * rng.normal();
            }
            (f, r)
        })
        .collect();
    let p = project(spec, &records);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}\n{err}");
    let rows = json(&p, &["results", "wide-gap", "--format", "json"], &PARAMETER_KEYS);
    within(&rows, "device", "c0", 200.0);
    for name in ["backlash_gap", "backlash_stiffness", "backlash_damping", "b"] {
        let r = row(&rows, "device", name);
        assert_eq!(r["identifiable"], false, "{r:?}");
        assert!(r["ci95_low"].is_null() && r["std_error"].is_null(), "{r:?}");
    }
}
