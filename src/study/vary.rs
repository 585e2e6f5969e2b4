//! The `vary:` grid of the kinds that vary inputs of named configurations (quarter-car and
//! frequency-response studies): its axes, numbers by their input path or names that stand for
//! many inputs (`vehicle.preset`, `inerter.variable.flywheel.preset`, an ISO 8608 class), the
//! grid of their points, and each configuration's runs at the points of the axes that apply to
//! it. A named point sets exactly what its values written out set, so it is the same task, with
//! the same cache key.

use crate::model::flywheel::FlywheelDesign;
use crate::model::linear::FrequencySweep;
use crate::model::quarter_car::{Inerter, Simulation, Vehicle};
use crate::model::strut::Suspension;
use crate::spec::{Doc, Point, Presets, Rule, SpecError, VEHICLE_PRESET};
use serde_yaml::Value;
use std::collections::{BTreeMap, BTreeSet};

/// `vary: { inerter.variable.flywheel.preset: [...] }`: a variable inerter's flywheel presets
/// by name, each the configuration's own flywheel keys written over the named preset.
pub const FLYWHEEL_PRESET: &str = "inerter.variable.flywheel.preset";

/// One named configuration of a quarter-car or frequency-response study: what the axes
/// apply to.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    pub label: String,
    /// `Inerter::None` when the configuration gives a strut.
    pub inerter: Inerter,
    /// The whole suspension as a network (`strut:`), replacing the vehicle's spring and damper.
    pub strut: Option<crate::model::strut::Strut>,
    pub flywheel_preset: Option<String>,
    pub warnings: Vec<String>,
}

/// What one point of an axis sets in a run.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Setting {
    /// One numeric input by its path.
    Number(String, f64),
    /// A variable inerter's whole flywheel, numbers and slider stop, for each configuration
    /// (`None` where the axis does not apply): a flywheel preset with the configuration's own
    /// keys over it.
    Flywheel(Vec<Option<FlywheelDesign>>),
}

/// One entry of a `vary:` map: its results column, whether it applies to each configuration,
/// its values, and the inputs each value sets. A number sets its own path; a name sets every
/// input it stands for (an ISO 8608 class its roughness, a vehicle preset each of the
/// vehicle's parameters, a flywheel preset the whole flywheel).
pub(crate) struct VaryAxis {
    pub path: String,
    pub applies: Vec<bool>,
    pub points: Vec<Point>,
    /// For each point, what it sets.
    pub sets: Vec<Vec<Setting>>,
    /// Whether the results column holds the points' names (a categorical input such as
    /// `vehicle.preset`) rather than their values.
    pub named: bool,
}

impl VaryAxis {
    /// An axis of numbers, each setting its own input `path`.
    pub fn numbers(path: String, applies: Vec<bool>, points: Vec<Point>) -> VaryAxis {
        let sets = points.iter().map(|pt| vec![Setting::Number(path.clone(), pt.value)]).collect();
        VaryAxis { path, applies, points, sets, named: false }
    }

    /// Whether the axis sets an input under `prefix` (`road.`, `inerter.variable.flywheel.pitch`):
    /// where an error about that input is blamed.
    pub fn sets_under(&self, prefix: &str) -> bool {
        self.path.starts_with(prefix)
            || self.sets.first().into_iter().flatten().any(|s| match s {
                Setting::Number(input, _) => input.starts_with(prefix),
                Setting::Flywheel(_) => FlywheelDesign::PARAMETERS
                    .iter()
                    .any(|p| format!("inerter.variable.flywheel.{p}").starts_with(prefix)),
            })
    }
}

/// The inputs of one run that an axis may set: a time simulation's or a frequency sweep's.
pub(crate) trait Varied {
    /// The value at `path`, `None` where it does not apply.
    fn input(&self, path: &str) -> Option<f64>;
    /// Sets `path` where it applies; returns whether it did.
    fn set_input(&mut self, path: &str, value: f64) -> Result<bool, String>;
    /// The variable inerter's flywheel (beside the vehicle's spring and damper), if any.
    fn flywheel_mut(&mut self) -> Option<&mut FlywheelDesign>;
}

impl Varied for Simulation {
    fn input(&self, path: &str) -> Option<f64> {
        crate::inputs::get(self, path)
    }
    fn set_input(&mut self, path: &str, value: f64) -> Result<bool, String> {
        crate::inputs::set(self, path, value)
    }
    fn flywheel_mut(&mut self) -> Option<&mut FlywheelDesign> {
        match &mut self.inerter {
            Inerter::Variable(v) if self.strut.is_none() => Some(&mut v.flywheel),
            _ => None,
        }
    }
}

impl Varied for FrequencySweep {
    /// A strut replaces the vehicle's spring and damper, so those two paths do not apply to it.
    fn input(&self, path: &str) -> Option<f64> {
        match path.strip_prefix("vehicle.") {
            Some("suspension_stiffness" | "suspension_damping")
                if matches!(self.suspension, Suspension::Strut(_)) =>
            {
                None
            }
            Some(name) => self.vehicle.get(name),
            None => self.suspension.get(path),
        }
    }
    fn set_input(&mut self, path: &str, value: f64) -> Result<bool, String> {
        if self.input(path).is_none() {
            return Ok(false);
        }
        match path.strip_prefix("vehicle.") {
            Some(name) => self.vehicle.set(name, value).map(|()| true),
            None => self.suspension.set(path, value),
        }
    }
    fn flywheel_mut(&mut self) -> Option<&mut FlywheelDesign> {
        match &mut self.suspension {
            Suspension::Inerter(Inerter::Variable(v)) => Some(&mut v.flywheel),
            _ => None,
        }
    }
}

/// The first of `base` (each configuration's run) that has the input `path`, or the located
/// error: the path applies to no configuration, or is no input at all (then `known` lists
/// those that are).
pub(crate) fn first_having<'b, T: Varied>(
    doc: &Doc,
    base: &'b [T],
    (path, epath): (&str, &[String]),
    known: &[String],
) -> Result<&'b T, SpecError> {
    base.iter().find(|b| b.input(path).is_some()).ok_or_else(|| {
        let message = if known.iter().any(|k| k == path) {
            format!("`{path}` applies to no configuration")
        } else {
            crate::spec::unknown("input path", path, known.iter().map(String::as_str))
        };
        doc.error(epath, true, message)
    })
}

/// An axis of the numbers a `vary:` entry gives `path` (`values` at `epath`), each in `unit`
/// and obeying the input's sign `rule`; `applies` says which configurations have the input.
pub(crate) fn number_axis(
    doc: &Doc,
    (path, values, epath): (String, &Value, &[String]),
    (unit, rule): (&str, Rule),
    applies: Vec<bool>,
) -> Result<VaryAxis, SpecError> {
    let points = doc.points(values, epath, unit)?;
    for pt in &points {
        doc.quantity(&Value::from(pt.value), &pt.path, rule, unit)?;
    }
    Ok(VaryAxis::numbers(path, applies, points))
}

/// The axis of a `vary:` entry given by names, `None` for any other path: `vehicle.preset`
/// (each name's vehicle with the spec's own `vehicle:` keys over it) and
/// [`FLYWHEEL_PRESET`] (each name's flywheel with each configuration's own flywheel keys over
/// it). A point's value is its place in the list; the report and `results` show its name.
pub(crate) fn named_axis(
    doc: &Doc,
    (f, path, values): (&BTreeMap<String, &Value>, &str, &Value),
    epath: &[String],
    configurations: &[Configuration],
    presets: &Presets,
) -> Result<Option<VaryAxis>, SpecError> {
    if path == VEHICLE_PRESET {
        let named = doc.vehicle_presets(f, values, epath, presets)?;
        let sets = named
            .iter()
            .map(|(_, v)| {
                let value = |p: &str| v.get(p).unwrap_or(f64::NAN);
                Vehicle::PARAMETERS
                    .iter()
                    .map(|p| Setting::Number(format!("vehicle.{p}"), value(p)))
                    .collect()
            })
            .collect();
        let points = named.into_iter().map(|(pt, _)| pt).collect();
        let applies = vec![true; configurations.len()];
        return Ok(Some(VaryAxis { path: path.to_string(), applies, points, sets, named: true }));
    }
    if path != FLYWHEEL_PRESET {
        return Ok(None);
    }
    let applies: Vec<bool> = configurations
        .iter()
        .map(|c| c.strut.is_none() && matches!(c.inerter, Inerter::Variable(_)))
        .collect();
    if !applies.contains(&true) {
        return Err(doc.error(
            epath,
            true,
            format!("`{path}` applies to no configuration: none has an `inerter: {{ variable: .. }}`"),
        ));
    }
    let names = doc.preset_names(values, epath, presets.flywheels.keys().map(String::as_str), "flywheel")?;
    let mut sets = Vec::new();
    for (pt, name) in names.iter().map(|pt| (pt, pt.label.clone().unwrap_or_default())) {
        let designs = configurations
            .iter()
            .zip(&applies)
            .map(|(c, &applies)| {
                applies.then(|| configuration_flywheel(doc, c, &name, &pt.path, presets)).transpose()
            })
            .collect::<Result<Vec<_>, SpecError>>()?;
        sets.push(vec![Setting::Flywheel(designs)]);
    }
    Ok(Some(VaryAxis { path: path.to_string(), applies, points: names, sets, named: true }))
}

/// The flywheel of configuration `c` with the preset `name` in place of its own: the keys its
/// `flywheel:` map writes (other than `preset`) over the named preset, as
/// `flywheel: { preset: <name>, ... }` has them. A design the overrides make impossible is an
/// error at the varied name.
fn configuration_flywheel(
    doc: &Doc,
    c: &Configuration,
    name: &str,
    at: &[String],
    presets: &Presets,
) -> Result<FlywheelDesign, SpecError> {
    let written = flywheel_written(doc, &c.label);
    let mut map = match written {
        Some(Value::Mapping(m)) => m.clone(),
        _ => serde_yaml::Mapping::new(),
    };
    map.insert("preset".into(), name.into());
    let fpath = crate::spec::p(&["configurations", &c.label, "inerter", "variable", "flywheel"]);
    let design = doc.flywheel_map(&Value::Mapping(map), &fpath, Some(presets))?;
    doc.check_design(&design, |_| at.to_vec())?;
    Ok(design)
}

/// The `flywheel:` a configuration writes for its variable inerter, as written.
fn flywheel_written<'d>(doc: &'d Doc, label: &str) -> Option<&'d Value> {
    doc.root.get("configurations")?.get(label)?.get("inerter")?.get("variable")?.get("flywheel")
}

/// A configuration's `inerter: { variable: .. }` map as it reads in a spec that varies the
/// flywheel preset by name: its flywheel starts from the first name when it names no preset
/// of its own (so that it writes only the keys it holds fixed). `None` when nothing changes.
pub(crate) fn start_flywheel(doc: &Doc, variable: &Value) -> Option<Value> {
    let first = doc.root.get("vary")?.get(FLYWHEEL_PRESET)?.as_sequence()?.first()?.as_str()?;
    let Value::Mapping(map) = variable else { return None };
    let mut map = map.clone();
    match map.get_mut("flywheel") {
        None => {
            map.insert("flywheel".into(), first.into());
        }
        Some(Value::Mapping(flywheel)) if !flywheel.contains_key("preset") => {
            flywheel.insert("preset".into(), first.into());
        }
        Some(_) => return None,
    }
    Some(Value::Mapping(map))
}

/// The grid's points as one value index per axis: the full product, the last axis varying
/// fastest as in a nested loop written in file order, or (`zip`) the i-th values together.
pub(crate) fn grid(axes: &[VaryAxis], zip: bool) -> Vec<Vec<usize>> {
    let count = grid_size(axes, zip);
    (0..count)
        .map(|mut i| {
            if zip {
                return vec![i; axes.len()];
            }
            let mut at = vec![0; axes.len()];
            for (a, axis) in axes.iter().enumerate().rev() {
                at[a] = i % axis.points.len();
                i /= axis.points.len();
            }
            at
        })
        .collect()
}

/// How many points the grid has (saturating).
pub(crate) fn grid_size(axes: &[VaryAxis], zip: bool) -> usize {
    if zip {
        axes.first().map_or(1, |a| a.points.len())
    } else {
        axes.iter().fold(1usize, |n, a| n.saturating_mul(a.points.len()))
    }
}

/// The points configuration `ci` is run at: each grid point projected on the axes that apply
/// to it, as (axis, value index) pairs, each once (the same projected point from several grid
/// points is one run), in grid order.
pub(crate) fn configuration_points(
    axes: &[VaryAxis],
    grid: &[Vec<usize>],
    ci: usize,
) -> Vec<Vec<(usize, usize)>> {
    let applying: Vec<usize> = (0..axes.len()).filter(|&a| axes[a].applies[ci]).collect();
    let mut seen = BTreeSet::new();
    grid.iter()
        .map(|at| applying.iter().map(|&a| (a, at[a])).collect::<Vec<_>>())
        .filter(|point| seen.insert(point.clone()))
        .collect()
}

/// Sets configuration `ci`'s run `target` at `point`; returns its varied inputs by path (a
/// named point by its place). Named points first, so that a varied number overrides the input
/// a name set (`vehicle.preset` with `vehicle.sprung_mass`), as the spec's own keys do. An
/// error is the model's, at the point's entry.
pub(crate) fn apply<T: Varied>(
    doc: &Doc,
    target: &mut T,
    axes: &[VaryAxis],
    point: &[(usize, usize)],
    ci: usize,
) -> Result<BTreeMap<String, f64>, SpecError> {
    let mut order = point.to_vec();
    order.sort_by_key(|&(a, _)| !axes[a].named);
    let mut inputs = BTreeMap::new();
    for (a, i) in order {
        let pt = &axes[a].points[i];
        for setting in &axes[a].sets[i] {
            match setting {
                Setting::Number(input, value) => {
                    target.set_input(input, *value).map_err(|e| doc.error(&pt.path, false, e))?;
                }
                Setting::Flywheel(designs) => {
                    if let (Some(flywheel), Some(Some(design))) = (target.flywheel_mut(), designs.get(ci)) {
                        *flywheel = *design;
                    }
                }
            }
        }
        inputs.insert(axes[a].path.clone(), pt.value);
    }
    Ok(inputs)
}

/// The `vary:` inputs whose every value the spec labels, each value with its label (`name`
/// says how a label reads on an axis), and the inputs given by name alone, each one's names
/// in the spec's order (a point's value being its place there).
pub(crate) fn labels_and_names(
    axes: &[VaryAxis],
    name: impl Fn(&str, &str) -> String,
) -> (crate::report::views::against::Labels, BTreeMap<String, Vec<String>>) {
    let labels = axes
        .iter()
        .filter_map(|a| {
            let labelled: Option<Vec<(f64, String)>> =
                a.points.iter().map(|pt| Some((pt.value, name(&a.path, pt.label.as_ref()?)))).collect();
            Some((a.path.clone(), labelled?))
        })
        .collect();
    let names = axes
        .iter()
        .filter(|a| a.named)
        .map(|a| (a.path.clone(), a.points.iter().filter_map(|pt| pt.label.clone()).collect()))
        .collect();
    (labels, names)
}

/// The parameters of `vehicles` that every one of them shares, by name: what a study that
/// varies the vehicle preset lists as its vehicle.
pub(crate) fn shared_vehicle<'v>(vehicles: impl Iterator<Item = &'v Vehicle> + Clone) -> serde_json::Value {
    let shared: serde_json::Map<String, serde_json::Value> = Vehicle::PARAMETERS
        .iter()
        .filter_map(|name| {
            let mut values = vehicles.clone().map(|v| v.get(name));
            let first = values.next()??;
            values.all(|v| v == Some(first)).then(|| (name.to_string(), first.into()))
        })
        .collect();
    shared.into()
}

/// `vary:`'s values as the report's inputs list them: numbers, or a named input's names.
pub(crate) fn vary_json(
    vary: &[(String, Vec<f64>)],
    names: &BTreeMap<String, Vec<String>>,
) -> serde_json::Value {
    let values = |k: &String, v: &Vec<f64>| match names.get(k) {
        Some(names) => serde_json::json!(names),
        None => serde_json::json!(v),
    };
    let vary: serde_json::Map<String, serde_json::Value> =
        vary.iter().map(|(k, v)| (k.clone(), values(k, v))).collect();
    vary.into()
}

/// A varied input's cell in a results row: a named input's name (a text column), else its
/// value.
pub(crate) fn set_cell(
    tidy: &mut super::Tidy,
    row: usize,
    path: &str,
    value: Option<f64>,
    names: &BTreeMap<String, Vec<String>>,
) {
    match names.get(path) {
        Some(names) => {
            let name = value.and_then(|i| names.get(i as usize)).map(String::as_str);
            tidy.set_text(row, path, name)
        }
        None => tidy.set(row, path, value),
    }
}

/// Declares a varied input's results column: text for a named input.
pub(crate) fn declare_cell(tidy: &mut super::Tidy, path: &str, names: &BTreeMap<String, Vec<String>>) {
    match names.contains_key(path) {
        true => tidy.declare_text(path),
        false => tidy.declare(path),
    }
}

/// A study that varies the flywheel preset lists, for each configuration it applies to, the
/// flywheel parameters every one of its runs shares (in `configurations`, the inputs' map by
/// label) in place of the first preset's, and no preset of its own.
pub(crate) fn shared_flywheels<'r>(
    configurations: &mut serde_json::Value,
    runs: impl Iterator<Item = (&'r str, Option<&'r FlywheelDesign>)>,
) {
    let mut by_label: BTreeMap<&str, Vec<serde_json::Value>> = BTreeMap::new();
    for (label, design) in runs {
        if let Some(d) = design {
            by_label.entry(label).or_default().push(serde_json::to_value(d).unwrap_or_default());
        }
    }
    for (label, designs) in by_label {
        let Some(entry) = configurations.get_mut(label) else { continue };
        let Some(first) = designs.first().and_then(|d| d.as_object()) else { continue };
        let shared: serde_json::Map<String, serde_json::Value> = first
            .iter()
            .filter(|(k, v)| designs.iter().all(|d| d.get(k.as_str()) == Some(v)))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        entry["flywheel"] = shared.into();
        if let Some(map) = entry.as_object_mut() {
            map.remove("flywheel_preset");
            map.insert("flywheel_varied".into(), true.into());
        }
    }
}
