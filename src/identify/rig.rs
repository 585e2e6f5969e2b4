//! A virtual test rig: records of a device driven by a sine, for planning tests and for
//! testing the fit.
//!
//! The drive is x = A sin(2π f t) at each frequency, its velocity and acceleration in closed
//! form; the force is the device's ([`Device::force`]: the linear terms, the variable inerter,
//! Dahl and Bouc-Wen friction, their states in the periodic steady state of the test), plus
//! seeded Gaussian noise of the given standard deviation (the load cell's). The device is
//! written in the strut language's form: one element, or `parallel:` of elements, each
//! `inerter`, `damper`, `spring`, `coulomb` (a force [N], or `{ force: Fc, smoothing: v [m/s] }`),
//! `variable_inerter` (`{ flywheel: table2 }`, or a flywheel map from `preset: table2` or
//! `table4` with any of its values, and `model: quasi-static` or `momentum`), `dahl`
//! (`{ stiffness: σ, force: Fc }`) or `bouc_wen` (`{ stiffness, a, beta, gamma, n }`, a and n
//! 1 unless given), or `series: [{ backlash: { gap: g, stiffness: k_c, damping: α } }, { inerter: b }]`
//! (a dead band in series with an inerter, or a `parallel` of an inerter, a damper and a
//! spring; [`super::backlash`]), its node in the periodic steady state of the drive.

use super::device::{Device, Motion, Part, Slot};
use super::fit::Term;
use super::records::Record;
use crate::model::flywheel::FlywheelDesign;
use crate::model::variable_inerter::{VariableInerter, VariableModel};
use serde_yaml::Value;
use std::f64::consts::PI;

/// Regularisation band of a `coulomb` element written as a bare force [m/s]: a hundredth of
/// the slowest drive velocity of a 1 Hz, 1 mm test.
pub const DEFAULT_SMOOTHING: f64 = 1e-4;

/// The device, every value held, parsed from `text` (YAML); errors name the element.
pub fn parse_device(text: &str) -> Result<Device, String> {
    let value: Value = serde_yaml::from_str(text).map_err(|e| format!("not YAML: {e}"))?;
    parse_device_value(&value)
}

/// The device of a YAML value, as [`parse_device`].
pub fn parse_device_value(value: &Value) -> Result<Device, String> {
    let parts = match value {
        Value::Mapping(m) if m.len() == 1 && m.contains_key("parallel") => match &m["parallel"] {
            Value::Sequence(items) if !items.is_empty() => items
                .iter()
                .enumerate()
                .map(|(i, e)| element(e).map_err(|m| format!("parallel.{i}: {m}")))
                .collect::<Result<Vec<_>, _>>()?,
            _ => return Err("parallel: expected a non-empty list of elements".into()),
        },
        one => vec![element(one)?],
    };
    Ok(Device { parts, free: Vec::new() })
}

fn number(v: &Value, what: &str) -> Result<f64, String> {
    v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("{what}: expected a finite number"))
}

fn element(value: &Value) -> Result<Part, String> {
    let Value::Mapping(m) = value else {
        return Err("expected an element such as `{ inerter: 300 }`".into());
    };
    let [(key, v)] = m.iter().collect::<Vec<_>>()[..] else {
        return Err("an element is a map of one key (inerter, damper, spring, coulomb, variable_inerter, dahl or bouc_wen)".into());
    };
    let name = key.as_str().unwrap_or("");
    let field = |key: &str, default: Option<f64>| -> Result<Slot, String> {
        match (v.get(key), default) {
            (Some(x), _) => number(x, &format!("{name}.{key}")).map(Slot::Held),
            (None, Some(d)) => Ok(Slot::Held(d)),
            (None, None) => Err(format!("{name}: no `{key}`")),
        }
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
        "dahl" => return Ok(Part::Dahl { stiffness: field("stiffness", None)?, force: field("force", None)? }),
        "bouc_wen" => {
            return Ok(Part::BoucWen {
                stiffness: field("stiffness", None)?,
                a: field("a", Some(1.0))?,
                beta: field("beta", None)?,
                gamma: field("gamma", None)?,
                n: field("n", Some(1.0))?,
            })
        }
        "variable_inerter" => return variable_inerter(v),
        "series" => return backlash(v),
        other => {
            return Err(format!(
                "unknown element `{other}`; known: inerter, damper, spring, coulomb, variable_inerter, dahl, bouc_wen, series (a backlash and the device behind it)"
            ))
        }
    };
    if x < 0.0 && term != Term::Stiffness {
        return Err(format!("{name}: must be >= 0, got {x}"));
    }
    Ok(Part::Term { term, value: Slot::Held(x) })
}

/// `series: [{ backlash: { gap: g, stiffness: k_c, damping: α } }, device behind]`, the device behind an
/// `inerter` or a `parallel` of one inerter with a `damper` and a `spring`
/// ([`super::backlash`]); the only series the rig simulates.
fn backlash(v: &Value) -> Result<Part, String> {
    const SHAPE: &str = "series: the rig simulates one series, a backlash and the device behind it: `[{ backlash: { gap: g, stiffness: k_c, damping: α } }, { inerter: b }]` (behind the play an inerter, or a `parallel` of an inerter, a damper and a spring); not a series spring and inerter";
    let items = v.as_sequence().filter(|i| i.len() == 2).ok_or(SHAPE)?;
    let play = items[0].get("backlash").ok_or(SHAPE)?;
    let get = |key: &str| {
        play.get(key)
            .ok_or_else(|| format!("backlash: no `{key}`"))
            .and_then(|x| number(x, &format!("backlash.{key}")))
    };
    let (gap, contact, contact_damping) = (get("gap")?, get("stiffness")?, get("damping")?);
    let behind = match items[1].get("parallel") {
        Some(Value::Sequence(list)) => list.clone(),
        _ => vec![items[1].clone()],
    };
    let mut node = [None; 3];
    for e in &behind {
        let Part::Term { term, value: Slot::Held(x) } = element(e).map_err(|m| format!("series.1: {m}"))?
        else {
            return Err(SHAPE.into());
        };
        let place = match term {
            Term::Inertance => 0,
            Term::Damping => 1,
            Term::Stiffness => 2,
            Term::Coulomb { .. } => return Err(SHAPE.into()),
        };
        if node[place].replace(x).is_some() {
            return Err(SHAPE.into());
        }
    }
    let b = node[0].ok_or(SHAPE)?;
    let values = super::backlash::Backlash {
        gap,
        contact,
        contact_damping,
        inertance: b,
        damping: node[1].unwrap_or(0.0),
        stiffness: node[2].unwrap_or(0.0),
    };
    values.check()?;
    Ok(Part::Backlash {
        gap: Slot::Held(gap),
        contact: Slot::Held(contact),
        contact_damping: Slot::Held(contact_damping),
        inertance: Slot::Held(b),
        damping: Slot::Held(values.damping),
        stiffness: Slot::Held(values.stiffness),
    })
}

/// The flywheel presets the rig knows: the paper's Tables 2 and 4.
fn preset(name: &str) -> Result<FlywheelDesign, String> {
    match name {
        "table2" => Ok(FlywheelDesign::TABLE2),
        "table4" => Ok(FlywheelDesign::TABLE4),
        other => Err(format!("unknown flywheel preset `{other}`; known: table2, table4")),
    }
}

fn variable_inerter(v: &Value) -> Result<Part, String> {
    let flywheel = v.get("flywheel").ok_or("variable_inerter: no `flywheel`")?;
    let design = match flywheel {
        Value::String(name) => preset(name)?,
        Value::Mapping(m) => {
            let base = m.get("preset").and_then(Value::as_str).map(preset).transpose()?;
            let mut design = base.unwrap_or(FlywheelDesign::TABLE2);
            for name in FlywheelDesign::PARAMETERS {
                match m.get(name) {
                    Some(x) => design
                        .set(name, number(x, &format!("variable_inerter.flywheel.{name}"))?)
                        .map_err(|e| format!("variable_inerter.flywheel.{name}: {e}"))?,
                    None if base.is_none() => {
                        return Err(format!(
                            "variable_inerter.flywheel: no `{name}` (give it, or a `preset`)"
                        ))
                    }
                    None => {}
                }
            }
            design
        }
        _ => return Err("variable_inerter.flywheel: a preset name or a flywheel map".into()),
    };
    let mut inerter = VariableInerter::paper(design);
    if let Some(model) = v.get("model") {
        let name = model.as_str().unwrap_or("");
        inerter.model = match VariableModel::from_name(name) {
            Some(VariableModel::SliderDynamics) | None => {
                return Err(format!(
                    "variable_inerter.model: `quasi-static` or `momentum` (slider dynamics is not simulated under a drive yet), got `{name}`"
                ))
            }
            Some(m) => m,
        };
    }
    inerter.check().map_err(|e| format!("variable_inerter: {e}"))?;
    Ok(Part::VariableInerter { inerter, free: Vec::new() })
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
pub fn record(device: &Device, test: &Test, random: &mut crate::optimise::Random) -> Result<Record, String> {
    let w = 2.0 * PI * test.frequency;
    let n = (test.duration * test.sample_rate).round() as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / test.sample_rate).collect();
    let displacement: Vec<f64> = time.iter().map(|t| test.amplitude * (w * t).sin()).collect();
    let velocity: Vec<f64> = time.iter().map(|t| test.amplitude * w * (w * t).cos()).collect();
    let acceleration: Vec<f64> = displacement.iter().map(|x| -w * w * x).collect();
    let period = (test.sample_rate / test.frequency).round() as usize;
    let motion = Motion {
        x: &displacement,
        v: &velocity,
        a: &acceleration,
        period,
        interval: 1.0 / test.sample_rate,
        frequency: test.frequency,
    };
    let clean = device.force(&[], &motion)?;
    let force = clean
        .iter()
        .map(|&f| {
            // Box-Muller: a standard normal from two uniforms.
            let (u1, u2) = (random.uniform().max(f64::MIN_POSITIVE), random.uniform());
            f + test.noise * (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
        })
        .collect();
    Ok(Record { time, displacement, force, velocity: None, acceleration: None })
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
