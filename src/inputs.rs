//! The inputs of a simulation as dotted paths: `vehicle.suspension_damping`,
//! `road.step.height`, `inerter.passive.inertance`, `inerter.variable.flywheel.pitch`,
//! `inerter.variable.slider_damping` (sliders with their own dynamics),
//! `duration`, `sample_rate`, `solver.rtol`, and a strut's element values `strut.<position or
//! name>` (model::strut). The same path names an input in a spec's `vary:`,
//! a column of `inerterlab results` and a figure's axis, so one list here serves all three.
//!
//! A path *applies* to a simulation when the simulation has that input: every simulation has a
//! vehicle, a road, a duration; only one with a passive inerter has `inerter.passive.inertance`.

use crate::model::flywheel::FlywheelDesign;
use crate::model::quarter_car::{Inerter, Simulation, Vehicle};
use crate::model::road::Road;
use crate::model::strut::Strut;

const FLYWHEEL: &str = "inerter.variable.flywheel.";
const SLIDER_DAMPING: &str = "inerter.variable.slider_damping";

/// Every path a quarter-car study may vary, in the order a reader meets them.
pub fn simulation_paths() -> Vec<String> {
    let mut out: Vec<String> = Vehicle::PARAMETERS.iter().map(|p| format!("vehicle.{p}")).collect();
    out.extend(Road::paths().into_iter().map(|p| format!("road.{p}")));
    out.push("inerter.passive.inertance".into());
    out.extend(FlywheelDesign::PARAMETERS.iter().map(|p| format!("{FLYWHEEL}{p}")));
    out.push(SLIDER_DAMPING.into());
    out.extend(
        ["duration", "sample_rate", "solver.rtol", "solver.atol", "solver.max_step"].map(String::from),
    );
    out
}

/// The value of `path` in `sim`, or `None` when the path does not apply to it (or is unknown).
pub fn get(sim: &Simulation, path: &str) -> Option<f64> {
    if let Some(p) = path.strip_prefix("strut.") {
        return sim.strut.as_ref()?.get(p);
    }
    if let Some(p) = path.strip_prefix("vehicle.") {
        // A strut replaces the vehicle's spring and damper.
        if sim.strut.is_some() && p.starts_with("suspension_") {
            return None;
        }
        return sim.vehicle.get(p);
    }
    if let Some(p) = path.strip_prefix(FLYWHEEL) {
        return sim.inerter.flywheel()?.get(p);
    }
    if path == SLIDER_DAMPING {
        return match &sim.inerter {
            Inerter::Variable(v) => v.get(crate::model::variable_inerter::SLIDER_DAMPING),
            _ => None,
        };
    }
    if let Some(p) = path.strip_prefix("road.") {
        return sim.road.get(p);
    }
    match (path, &sim.inerter) {
        ("inerter.passive.inertance", Inerter::Passive { inertance }) => Some(*inertance),
        ("duration", ..) => Some(sim.duration),
        ("sample_rate", ..) => Some(sim.sample_rate),
        ("solver.rtol", ..) => Some(sim.tolerances.rtol),
        ("solver.atol", ..) => Some(sim.tolerances.atol),
        ("solver.max_step", ..) => Some(sim.tolerances.max_step),
        _ => None,
    }
}

/// Sets `path` in `sim` when it applies. Returns whether it did. The model's own setters
/// check what they check (a whole slot count); sign rules and limits are the spec's.
pub fn set(sim: &mut Simulation, path: &str, value: f64) -> Result<bool, String> {
    if get(sim, path).is_none() {
        return Ok(false);
    }
    if let Some(p) = path.strip_prefix("strut.") {
        return sim.strut.as_mut().map_or(Ok(false), |s| s.set(p, value));
    }
    if let Some(p) = path.strip_prefix("vehicle.") {
        sim.vehicle.set(p, value)?;
        return Ok(true);
    }
    if let Some(p) = path.strip_prefix(FLYWHEEL) {
        if let Inerter::Variable(v) = &mut sim.inerter {
            v.flywheel.set(p, value).map_err(|e| e.to_string())?;
        }
        return Ok(true);
    }
    if path == SLIDER_DAMPING {
        if let Inerter::Variable(v) = &mut sim.inerter {
            v.set(crate::model::variable_inerter::SLIDER_DAMPING, value)?;
        }
        return Ok(true);
    }
    if let Some(p) = path.strip_prefix("road.") {
        return sim.road.set(p, value);
    }
    let slot = match (path, &mut sim.inerter) {
        ("inerter.passive.inertance", Inerter::Passive { inertance }) => inertance,
        ("duration", ..) => &mut sim.duration,
        ("sample_rate", ..) => &mut sim.sample_rate,
        ("solver.rtol", ..) => &mut sim.tolerances.rtol,
        ("solver.atol", ..) => &mut sim.tolerances.atol,
        ("solver.max_step", ..) => &mut sim.tolerances.max_step,
        _ => return Ok(false),
    };
    *slot = value;
    Ok(true)
}

/// The one spelling of the input `path` names where `strut` is the suspension: a strut
/// element by name (`strut.k`) is its position (`strut.parallel.0.spring`); any other path is
/// its own (design.md: every input has one dotted path).
pub fn canonical(strut: Option<&Strut>, path: &str) -> String {
    match (strut, path.strip_prefix("strut.")) {
        (Some(s), Some(rest)) => s.canonical(rest).map_or_else(|| path.to_string(), |c| format!("strut.{c}")),
        _ => path.to_string(),
    }
}

/// The path among `earlier` that names the same input as `path` in any of `struts` (each
/// configuration's, `None` for one without): the same text, or two spellings of one strut
/// element. A list of inputs (`vary:`, `variables:`, `for_each:`, `inputs:`) holds each once.
pub fn same_input<'a>(
    struts: &[Option<&Strut>],
    earlier: impl IntoIterator<Item = &'a str>,
    path: &str,
) -> Option<&'a str> {
    let one =
        |a: &str| a == path || struts.iter().any(|s| s.is_some() && canonical(*s, a) == canonical(*s, path));
    earlier.into_iter().find(|a| one(a))
}

/// The last segment of a path: the parameter's own name (`suspension_damping`), which the
/// report's quantity list knows.
pub fn leaf(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_reads_back_what_it_set() {
        let flywheel = FlywheelDesign::TABLE2;
        let sliders = crate::model::quarter_car::VariableInerter {
            model: crate::model::quarter_car::VariableModel::SliderDynamics,
            ..crate::model::quarter_car::VariableInerter::paper(flywheel)
        };
        for inerter in [
            Inerter::None,
            Inerter::Passive { inertance: 6.0 },
            Inerter::variable(flywheel),
            Inerter::Variable(sliders),
        ] {
            for path in simulation_paths() {
                let mut sim = Simulation::paper(inerter);
                let applies = get(&sim, &path).is_some();
                // 3 is a valid value for every input, slot_count included.
                assert_eq!(set(&mut sim, &path, 3.0), Ok(applies), "{path}");
                assert_eq!(get(&sim, &path), applies.then_some(3.0), "{path}");
            }
        }
    }

    #[test]
    fn inerter_paths_apply_only_to_their_inerter() {
        let none = Simulation::paper(Inerter::None);
        assert_eq!(get(&none, "inerter.passive.inertance"), None);
        assert_eq!(get(&none, "inerter.variable.flywheel.pitch"), None);
        assert_eq!(get(&none, "vehicle.suspension_damping"), Some(1500.0));
        assert_eq!(get(&none, "vehicle.nonsense"), None);
    }
}
