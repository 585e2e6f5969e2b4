//! A virtual test rig: records of a device driven by a sine, for planning tests and for
//! testing the fit.
//!
//! The drive is x = A sin(2π f t) at each frequency, its velocity and acceleration in closed
//! form; the force is the device's (its terms of [`Term`]), plus seeded Gaussian noise of the
//! given standard deviation (the load cell's). The device is written in the strut language's
//! form: one element, or `parallel:` of elements, each `inerter`, `damper`, `spring` or
//! `coulomb` (a force [N], or `{ force: Fc, smoothing: v [m/s] }`). A `series:` has internal
//! states: a rig for it must simulate the device under the drive, which is ahead.

use super::fit::Term;
use super::records::Record;
use serde_yaml::Value;
use std::f64::consts::PI;

/// Regularisation band of a `coulomb` element written as a bare force [m/s]: a hundredth of
/// the slowest drive velocity of a 1 Hz, 1 mm test.
pub const DEFAULT_SMOOTHING: f64 = 1e-4;

/// The device's terms and their values, parsed from `text` (YAML); errors name the element.
pub fn parse_device(text: &str) -> Result<Vec<(Term, f64)>, String> {
    let value: Value = serde_yaml::from_str(text).map_err(|e| format!("not YAML: {e}"))?;
    let elements = match &value {
        Value::Mapping(m) if m.len() == 1 && m.contains_key("parallel") => match &m["parallel"] {
            Value::Sequence(items) if !items.is_empty() => items.clone(),
            _ => return Err("parallel: expected a non-empty list of elements".into()),
        },
        Value::Mapping(m) if m.len() == 1 && m.contains_key("series") => {
            return Err("series: a device with internal states; the rig drives devices without them so far (a parallel of inerter, damper, spring and coulomb)".into())
        }
        other => vec![other.clone()],
    };
    elements.iter().enumerate().map(|(i, e)| element(e).map_err(|m| format!("parallel.{i}: {m}"))).collect()
}

fn element(value: &Value) -> Result<(Term, f64), String> {
    let Value::Mapping(m) = value else {
        return Err("expected an element such as `{ inerter: 300 }`".into());
    };
    let [(key, v)] = m.iter().collect::<Vec<_>>()[..] else {
        return Err("an element is a map of one key (inerter, damper, spring or coulomb)".into());
    };
    let name = key.as_str().unwrap_or("");
    let number = |v: &Value, what: &str| {
        v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("{what}: expected a finite number"))
    };
    let (term, x) = match name {
        "inerter" => (Term::Inertance, number(v, "inerter")?),
        "damper" => (Term::Damping, number(v, "damper")?),
        "spring" => (Term::Stiffness, number(v, "spring")?),
        "coulomb" => match v {
            Value::Mapping(c) => {
                let force = number(c.get("force").ok_or("coulomb: no `force`")?, "coulomb.force")?;
                let smoothing =
                    c.get("smoothing").map_or(Ok(DEFAULT_SMOOTHING), |s| number(s, "coulomb.smoothing"))?;
                if smoothing <= 0.0 {
                    return Err("coulomb.smoothing: must be > 0 m/s".into());
                }
                (Term::Coulomb { smoothing }, force)
            }
            v => (Term::Coulomb { smoothing: DEFAULT_SMOOTHING }, number(v, "coulomb")?),
        },
        "series" => {
            return Err(
                "series: a device with internal states; the rig drives devices without them so far".into()
            )
        }
        other => return Err(format!("unknown element `{other}`; known: inerter, damper, spring, coulomb")),
    };
    if x < 0.0 && term != Term::Stiffness {
        return Err(format!("{name}: must be >= 0, got {x}"));
    }
    Ok((term, x))
}

/// A test's drive and recording.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test {
    /// [Hz]
    pub frequency: f64,
    /// [m]
    pub amplitude: f64,
    /// [s]
    pub duration: f64,
    /// [Hz]
    pub sample_rate: f64,
    /// Standard deviation of the force noise [N].
    pub noise: f64,
}

/// The record of `device` under `test`, its noise drawn from `random`.
pub fn record(device: &[(Term, f64)], test: &Test, random: &mut crate::optimise::Random) -> Record {
    let w = 2.0 * PI * test.frequency;
    let n = (test.duration * test.sample_rate).round() as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / test.sample_rate).collect();
    let displacement: Vec<f64> = time.iter().map(|t| test.amplitude * (w * t).sin()).collect();
    let velocity: Vec<f64> = time.iter().map(|t| test.amplitude * w * (w * t).cos()).collect();
    let force = (0..n)
        .map(|i| {
            let (x, v, a) = (displacement[i], velocity[i], -w * w * displacement[i]);
            let f: f64 = device.iter().map(|(term, value)| value * term.regressor(x, v, a)).sum();
            // Box-Muller: a standard normal from two uniforms.
            let (u1, u2) = (random.uniform().max(f64::MIN_POSITIVE), random.uniform());
            f + test.noise * (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
        })
        .collect();
    Record { time, displacement, force, velocity: None, acceleration: None }
}

/// A record as CSV: `#` lines saying what made it, the header, a line a sample.
pub fn to_csv(record: &Record, about: &str) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for line in about.lines() {
        let _ = writeln!(out, "# {line}");
    }
    out.push_str("time,displacement,force\n");
    for i in 0..record.time.len() {
        let _ = writeln!(out, "{},{},{}", record.time[i], record.displacement[i], record.force[i]);
    }
    out
}
