//! A `frequency-response` study of a half car (`vehicle: { half_car: ... }`, model::half_car):
//! named configurations of its struts, optionally over a grid of varied inputs (its speed,
//! which sets the rear wheel's delay, and any input of the car: `vehicle.pitch_inertia`,
//! `front.strut.b`). Each run is one task, its gains per unit road displacement at the front
//! wheel; its modes and H2 measures are exact closed computations on the same model, done
//! where the results are assembled, as for the quarter car (`frequency_response`).

use super::vary::{Varied, VaryAxis};
use super::{Assembled, Planned, Tidy};
use crate::compute::{TaskInput, HALF_CAR_RESPONSE};
use crate::format::label_value;
use crate::model::flywheel::FlywheelDesign;
use crate::model::half_car::{HalfCar, HalfCarSweep, LinearHalfCar, HALF_CAR_OUTPUTS};
use crate::model::strut::Strut;
use crate::plan::Task;
use crate::results::Series;
use crate::spec::schema::{k, Key};
use crate::spec::{join, p, too_many, Doc, Presets, Rule, SpecError, MAX_TASKS};
use polars::prelude::DataFrame;
use serde_yaml::Value;
use std::collections::{BTreeMap, BTreeSet};

/// The keys of a half car's configuration (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("half_car_configuration", "strut", "strut map", "-", "the car's own suspensions"),
    k("half_car_configuration", "front", "strut map", "-", "`strut`, else the car's front suspension"),
    k("half_car_configuration", "rear", "strut map", "-", "`strut`, else the car's rear suspension"),
];

/// Whether a frequency-response spec's `vehicle:` is a half car.
pub fn is_half_car(f: &BTreeMap<String, &Value>) -> bool {
    matches!(f.get("vehicle"), Some(Value::Mapping(m)) if m.contains_key("half_car"))
}

/// Frequency responses, modes and H2 measures of a half car's named configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarResponseStudy {
    /// The car as the spec writes it (each configuration may replace its struts).
    pub car: HalfCar,
    /// [Hz], rising.
    pub frequency: Vec<f64>,
    /// Road roughness [m^3/cycle] of the H2 measures; their speed is each run's.
    pub kappa: f64,
    /// [m/s], unless varied.
    pub speed: f64,
    /// Each configuration's label and car.
    pub configurations: Vec<(String, HalfCar)>,
    /// Each `vary:` input path with its values, in file order.
    pub vary: Vec<(String, Vec<f64>)>,
    pub runs: Vec<HalfCarRun>,
}

/// One configuration at one point of the `vary:` grid.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarRun {
    pub label: String,
    pub configuration: usize,
    pub inputs: BTreeMap<String, f64>,
    pub sweep: HalfCarSweep,
}

/// A half car's inputs as `vary:` names them: `speed`, `vehicle.<half_car key>`,
/// `vehicle.front.tire_stiffness`, and each strut's elements as `front.strut.b`.
impl Varied for HalfCarSweep {
    fn input(&self, path: &str) -> Option<f64> {
        match path {
            "speed" => Some(self.speed),
            _ => match path.strip_prefix("vehicle.") {
                Some(rest) if !rest.contains(".strut.") => self.car.get(rest),
                Some(_) => None,
                None if path.contains(".strut.") => self.car.get(path),
                None => None,
            },
        }
    }

    fn set_input(&mut self, path: &str, value: f64) -> Result<bool, String> {
        if self.input(path).is_none() {
            return Ok(false);
        }
        if path == "speed" {
            self.speed = value;
            return Ok(true);
        }
        self.car.set(path.strip_prefix("vehicle.").unwrap_or(path), value)
    }

    fn flywheel_mut(&mut self) -> Option<&mut FlywheelDesign> {
        None
    }
}

/// Every input path a half car's `vary:` may name.
fn known_paths(car: &HalfCar) -> Vec<String> {
    let mut out = vec!["speed".to_string()];
    for path in car.paths() {
        if path.contains(".strut.") {
            out.push(path);
        } else {
            out.push(format!("vehicle.{path}"));
        }
    }
    out
}

/// The unit and sign rule of a varied input.
fn unit_and_rule(car: &HalfCar, path: &str) -> (&'static str, Rule) {
    if path == "speed" {
        return ("m/s", Rule::Positive);
    }
    if let Some((axle, element)) = path.split_once(".strut.") {
        let strut = if axle == "front" { &car.front.strut } else { &car.rear.strut };
        return crate::spec::strut::unit_and_rule(strut, element);
    }
    (crate::spec::half_car::unit_of(path.strip_prefix("vehicle.").unwrap_or(path)), Rule::Positive)
}

/// A configuration: the car with `strut:` on both axles, or `front:` / `rear:` on one.
fn configuration(
    doc: &Doc,
    car: &HalfCar,
    v: &Value,
    path: &[String],
    presets: &Presets,
) -> Result<HalfCar, SpecError> {
    let keys = super::group(KEYS, "half_car_configuration");
    let fields = doc.strict_in(v, path, "half_car_configuration", &keys)?;
    let strut = |key: &str| -> Result<Option<Strut>, SpecError> {
        fields.get(key).map(|sv| crate::spec::strut::parse(doc, sv, &join(path, key), presets)).transpose()
    };
    let (both, front, rear) = (strut("strut")?, strut("front")?, strut("rear")?);
    if both.is_some() && (front.is_some() || rear.is_some()) {
        let key = if front.is_some() { "front" } else { "rear" };
        let message = "`strut` sets both axles: give `strut` alone, or `front` and `rear`";
        return Err(doc.error(&join(path, key), true, message));
    }
    let mut out = car.clone();
    if let Some(s) = front.or_else(|| both.clone()) {
        out.front.strut = s;
    }
    if let Some(s) = rear.or(both) {
        out.rear.strut = s;
    }
    Ok(out)
}

/// The study of `f`, whose `frequency:` and H2 road (`kappa`, `speed`) the frequency-response
/// kind has read (`frequency_response::KIND`).
pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
    frequency: Vec<f64>,
    (kappa, speed): (f64, f64),
) -> Result<HalfCarResponseStudy, SpecError> {
    for (key, why) in [
        ("road", "a half car's random-road predictions are not computed yet (the quarter car's are)"),
        ("amplitudes", "a half car's struts are linear: its gains do not depend on the road's amplitude"),
    ] {
        if f.contains_key(key) {
            return Err(doc.error(&p(&[key]), true, format!("`{key}` does not apply to a half car: {why}")));
        }
    }
    let vpath = p(&["vehicle"]);
    let Some(Value::Mapping(vehicle)) = f.get("vehicle") else {
        return Err(doc.error(&vpath, false, "expected a map holding `half_car:`"));
    };
    if let Some(other) = vehicle.keys().filter_map(Value::as_str).find(|k| *k != "half_car") {
        let message =
            format!("`{other}` beside `half_car`: a half car is given by its `half_car:` map alone");
        return Err(doc.error(&join(&vpath, other), true, message));
    }
    let car = crate::spec::half_car::at(doc, &vehicle["half_car"], &join(&vpath, "half_car"), presets)?;
    let cpath = p(&["configurations"]);
    let entries =
        doc.entries(doc.required(f, "configurations")?, &cpath, "a map of labelled configurations")?;
    if entries.is_empty() {
        return Err(doc.error(&cpath, false, "no configurations: give at least one"));
    }
    let configurations = entries
        .into_iter()
        .map(|(label, v)| {
            let lpath = join(&cpath, &label);
            Ok((label, configuration(doc, &car, v, &lpath, presets)?))
        })
        .collect::<Result<Vec<_>, SpecError>>()?;
    let base: Vec<HalfCarSweep> = configurations
        .iter()
        .map(|(_, car)| HalfCarSweep { car: car.clone(), speed, frequency: frequency.clone() })
        .collect();
    let axes = match f.get("vary") {
        Some(v) => vary_axes(doc, v, &base)?,
        None => Vec::new(),
    };
    let count = super::vary::grid_size(&axes, false).saturating_mul(configurations.len());
    if count > MAX_TASKS {
        return Err(doc.error(&p(&["vary"]), false, too_many("runs", count, MAX_TASKS)));
    }
    let grid = super::vary::grid(&axes, false);
    let mut runs = Vec::new();
    let mut labels = BTreeSet::new();
    for (ci, (name, _)) in configurations.iter().enumerate() {
        for point in super::vary::configuration_points(&axes, &grid, ci) {
            let mut sweep = base[ci].clone();
            let inputs = super::vary::apply(doc, &mut sweep, &axes, &point, ci)?;
            let parts: Vec<String> = point
                .iter()
                .map(|&(a, j)| {
                    let (path, pt) = (&axes[a].path, &axes[a].points[j]);
                    let (unit, _) = unit_and_rule(&sweep.car, path);
                    let text = || format!("{path} = {} {unit}", label_value(pt.value)).trim_end().to_string();
                    pt.label.clone().unwrap_or_else(text)
                })
                .collect();
            let label = if parts.is_empty() { name.clone() } else { format!("{name}, {}", parts.join(", ")) };
            let at_run = match point.last() {
                Some(&(a, j)) => axes[a].points[j].path.clone(),
                None => join(&cpath, name),
            };
            if !labels.insert(label.clone()) {
                let message =
                    format!("two runs would both be labelled \"{label}\"; give the values distinct labels");
                return Err(doc.error(&p(&["vary"]), false, message));
            }
            sweep.car.check().map_err(|(key, e)| doc.error(&at_run, false, format!("{label}: {key} {e}")))?;
            // Stable and computable here, so a run's failure is never a result.
            let linear = LinearHalfCar::new(&sweep.car, sweep.speed)
                .map_err(|e| doc.error(&at_run, false, format!("{label}: {e}")))?;
            linear.h2(kappa).map_err(|e| doc.error(&at_run, false, format!("{label}: {e}")))?;
            runs.push(HalfCarRun { label, configuration: ci, inputs, sweep });
        }
    }
    let vary = axes.into_iter().map(|a| (a.path, a.points.iter().map(|pt| pt.value).collect())).collect();
    Ok(HalfCarResponseStudy { car, frequency, kappa, speed, configurations, vary, runs })
}

/// The `vary:` entries: each path with its values, checked against the first configuration
/// that has the input (its sign rule and unit).
fn vary_axes(doc: &Doc, v: &Value, base: &[HalfCarSweep]) -> Result<Vec<VaryAxis>, SpecError> {
    let vpath = p(&["vary"]);
    let entries = doc.entries(v, &vpath, "a map of input paths to values")?;
    if entries.is_empty() {
        return Err(doc.error(&vpath, false, "nothing to vary: give at least one input path"));
    }
    let mut known: Vec<String> = Vec::new();
    for b in base {
        for path in known_paths(&b.car) {
            if !known.contains(&path) {
                known.push(path);
            }
        }
    }
    let mut axes: Vec<VaryAxis> = Vec::new();
    for (path, values) in entries {
        let epath = join(&vpath, &path);
        let first = super::vary::first_having(doc, base, (&path, &epath), &known)?;
        let unit_rule = unit_and_rule(&first.car, &path);
        let applies = base.iter().map(|b| b.input(&path).is_some()).collect();
        axes.push(super::vary::number_axis(doc, (path, values, &epath), unit_rule, applies)?);
    }
    Ok(axes)
}

/// The H2 columns of a half car's tidy table: `h2.<output>`, in `HALF_CAR_OUTPUTS` order.
fn h2_column(output: &str) -> String {
    format!("h2.{output}")
}

impl super::StudyKind for HalfCarResponseStudy {
    /// One frequency sweep per run.
    fn tasks(&self) -> Vec<Planned> {
        let task = |(i, r): (usize, &HalfCarRun)| Planned {
            label: r.label.clone(),
            series: i,
            kind: HALF_CAR_RESPONSE,
            input: TaskInput::HalfCar(r.sweep.clone()),
        };
        self.runs.iter().enumerate().map(task).collect()
    }

    /// A series per run (its gains); the tidy table has a row per run: its varied inputs, the
    /// H2 measure of each output and each mode's frequency and damping ratio.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        _source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let configurations: serde_json::Map<String, serde_json::Value> = self
            .configurations
            .iter()
            .map(|(label, car)| {
                let struts = serde_json::json!({
                    "front": car.front.strut.to_string(),
                    "rear": car.rear.strut.to_string(),
                });
                (label.clone(), struts)
            })
            .collect();
        let mut inputs = serde_json::json!({
            "half_car": self.car,
            "frequency": self.frequency,
            "kappa": self.kappa,
            "speed": self.speed,
            "wheelbase": self.car.wheelbase(),
            "gains_per": "unit road displacement at the front wheel",
            "configurations": configurations,
        });
        if !self.vary.is_empty() {
            inputs["vary"] = super::vary::vary_json(&self.vary, &BTreeMap::new());
        }
        let mut tidy = Tidy::default();
        for (path, _) in &self.vary {
            tidy.declare(path);
        }
        for output in HALF_CAR_OUTPUTS {
            tidy.declare(&h2_column(output));
        }
        let mut series = Vec::new();
        for (r, t) in self.runs.iter().zip(tasks) {
            let (configuration, _) = &self.configurations[r.configuration];
            let row = tidy.row(configuration);
            for (path, _) in &self.vary {
                tidy.set(row, path, r.inputs.get(path).copied());
            }
            let car =
                LinearHalfCar::new(&r.sweep.car, r.sweep.speed).map_err(|e| format!("{}: {e}", r.label))?;
            let h2 = car.h2(self.kappa).map_err(|e| format!("{}: {e}", r.label))?;
            for (output, value) in HALF_CAR_OUTPUTS.iter().zip(h2) {
                tidy.set(row, &h2_column(output), Some(value));
            }
            tidy.set_modes(row, &car.pairs(), &car.real_poles());
            series.push(Series {
                label: r.label.clone(),
                configuration: configuration.clone(),
                parameters: r.inputs.clone(),
                keys: vec![t.key.clone()],
                warnings: Vec::new(),
                frame: frame(t)?,
                source: None,
            });
        }
        Ok(Assembled {
            inputs,
            series,
            summary: tidy.finish(name)?,
            varied: self.vary.iter().map(|(path, _)| path.clone()).collect(),
            views: vec![crate::report::views::frequency_response::FrequencyResponse.into()],
            companions: Vec::new(),
        })
    }
}
