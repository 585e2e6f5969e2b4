//! `study: frequency-response`: the linear quarter car (model::linear) with named
//! configurations (`inerter:` beside the vehicle's spring and damper, or a whole `strut:`),
//! optionally over a grid of varied inputs: gains per unit road displacement against
//! frequency, the modes, and Smith & Wang's H2 measures J1, J3, J5. One task per run, its
//! gains at every frequency; modes and H2 are exact closed computations on the same model,
//! done where the results are assembled.

use super::quarter_car::{configuration, Configuration};
use super::vary::{Varied, VaryAxis};
use super::{column, group, Assembled, Planned, Tidy};
use crate::compute::TaskInput;
use crate::model::describing::{self, DescribingSweep};
use crate::model::flywheel::FlywheelDesign;
use crate::model::linear::{FrequencySweep, LinearQuarterCar, DEFAULT_KAPPA, DEFAULT_SPEED};
use crate::model::ode::Tolerances;
use crate::model::quarter_car::Vehicle;
use crate::model::road::iso8608::RandomRoad;
use crate::model::road::Profile;
use crate::model::strut::Suspension;
use crate::plan::Task;
use crate::results::{Series, StudyOutput};
use crate::spec::schema::{k, Key, NUM, REQ};
use crate::spec::{describe, format_value, join, p, schema, too_many, Doc, Presets, Rule, SpecError};
use crate::spec::{MAX_TASKS, VEHICLE_PRESET};
use polars::prelude::DataFrame;
use serde_yaml::Value;
use std::collections::{BTreeMap, BTreeSet};

/// The keys of this kind's specs and of the maps only it reads (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("frequency-response", "vehicle", "preset name, vehicle map or `{ half_car: ... }`", "-", "table3"),
    k("frequency-response", "configurations", "map: label to configuration map", "-", REQ),
    k(
        "frequency-response",
        "frequency",
        "frequency map or list of numbers",
        "Hz",
        "0.1 to 30 Hz, 200 points, log",
    ),
    k("frequency-response", "kappa", NUM, "m^3/cycle", "5e-7"),
    k("frequency-response", "speed", NUM, "m/s", "25"),
    k(
        "frequency-response",
        "road",
        "road map with an `iso8608` profile and its `speed`",
        "-",
        "none (no `random.*` predictions)",
    ),
    k("frequency-response", "vary", "map: input path to values", "-", "none (one run per configuration)"),
    k(
        "frequency-response",
        "amplitudes",
        "list of numbers",
        "m",
        "[0.01] (configurations with a variable inerter only)",
    ),
    k("frequency", "from", NUM, "Hz", REQ),
    k("frequency", "to", NUM, "Hz", REQ),
    k("frequency", "points", "whole number", "-", REQ),
    k("frequency", "scale", "`log` or `linear`", "-", "log"),
];

/// The `frequency-response` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "frequency-response",
    keys: KEYS,
    parse: |doc, fields, presets, _paper| {
        if super::half_car_response::is_half_car(fields) {
            let frequency = frequencies(doc, fields.get("frequency"))?;
            let h2_road = h2_road(doc, fields)?;
            return Ok(Box::new(super::half_car_response::parse(doc, fields, presets, frequency, h2_road)?));
        }
        Ok(Box::new(parse(doc, fields, presets)?))
    },
};

/// The most frequencies one run computes.
const MAX_FREQUENCIES: usize = 100_000;

/// Frequency responses, modes and H2 measures of named configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponseStudy {
    pub vehicle: Vehicle,
    pub vehicle_preset: Option<String>,
    /// [Hz], rising.
    pub frequency: Vec<f64>,
    /// Road roughness [m^3/cycle] and speed [m/s] of the H2 measures.
    pub kappa: f64,
    pub speed: f64,
    /// An ISO 8608 road and its speed [m/s]: each run's RMS responses to it are predicted
    /// from its PSD (`random.*`).
    pub road: Option<(RandomRoad, f64)>,
    pub configurations: Vec<Configuration>,
    /// Each `vary:` input path with its values, in file order (a named input's by their
    /// place among its names).
    pub vary: Vec<(String, Vec<f64>)>,
    /// The `vary:` inputs given by name alone (`vehicle.preset`,
    /// `inerter.variable.flywheel.preset`): each one's names in the spec's order. Their
    /// results columns hold names.
    pub vary_names: BTreeMap<String, Vec<String>>,
    pub runs: Vec<FrequencyRun>,
}

/// One configuration at one point of the `vary:` grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyRun {
    pub label: String,
    pub configuration: usize,
    pub inputs: BTreeMap<String, f64>,
    pub sweep: FrequencySweep,
    /// The sine road's amplitude [m] of a non-linear run's describing function; `None` for a
    /// linear run (its gains do not depend on amplitude).
    pub amplitude: Option<f64>,
}

/// The road amplitude of a describing function when `amplitudes:` is not given [m].
pub const DEFAULT_AMPLITUDE: f64 = 0.01;

fn suspension(c: &Configuration) -> Suspension {
    match &c.strut {
        Some(s) => Suspension::Strut(s.clone()),
        None => Suspension::Inerter(c.inerter),
    }
}

/// The frequencies a response is taken at, Hz: far around the quarter car's modes (1-15 Hz)
/// and the ISO 8608 band, and inside what double precision resolves (at 1e308 Hz the solves
/// overflow; at 1e-300 Hz the gains are subnormal noise).
pub const FREQUENCY_RANGE: (f64, f64) = (1e-4, 1e5);

/// Why `f` Hz is outside [`FREQUENCY_RANGE`], if it is.
pub fn frequency_error(f: f64) -> Option<String> {
    let (lo, hi) = FREQUENCY_RANGE;
    (!(lo..=hi).contains(&f)).then(|| {
        format!(
            "must be from {} to {} Hz (around the car's modes, where the gains are resolved), got {}",
            format_value(lo),
            format_value(hi),
            format_value(f)
        )
    })
}

/// `frequency:`: a list, or `{ from, to, points, scale }`.
fn frequencies(doc: &Doc, v: Option<&&Value>) -> Result<Vec<f64>, SpecError> {
    let fpath = p(&["frequency"]);
    let (from, to, points, log) = match v {
        None => (0.1, 30.0, 200, true),
        Some(Value::Sequence(items)) => {
            let mut out = Vec::new();
            for (i, item) in items.iter().enumerate() {
                let ipath = join(&fpath, &i.to_string());
                let f = doc.quantity(item, &ipath, Rule::Positive, "Hz")?;
                if let Some(message) = frequency_error(f) {
                    return Err(doc.error(&ipath, false, message));
                }
                if out.last().is_some_and(|&last| f <= last) {
                    return Err(doc.error(&ipath, false, "frequencies must rise"));
                }
                out.push(f);
            }
            if out.is_empty() || out.len() > MAX_FREQUENCIES {
                return Err(doc.error(&fpath, false, format!("give 1 to {MAX_FREQUENCIES} frequencies")));
            }
            return Ok(out);
        }
        Some(v) => {
            let keys = group(KEYS, "frequency");
            let ff = doc.strict_in(v, &fpath, "frequency", &keys)?;
            let need = |key: &str| {
                ff.get(key).copied().ok_or_else(|| doc.error(&fpath, false, format!("missing `{key}`")))
            };
            let from = doc.quantity(need("from")?, &join(&fpath, "from"), Rule::Positive, "Hz")?;
            let to = doc.quantity(need("to")?, &join(&fpath, "to"), Rule::Positive, "Hz")?;
            for (key, f) in [("from", from), ("to", to)] {
                if let Some(message) = frequency_error(f) {
                    return Err(doc.error(&join(&fpath, key), false, message));
                }
            }
            let ppath = join(&fpath, "points");
            let n = doc.number(need("points")?, &ppath)?;
            if !(n.fract() == 0.0 && (2.0..=MAX_FREQUENCIES as f64).contains(&n)) {
                let message =
                    format!("must be a whole number from 2 to {MAX_FREQUENCIES}, got {}", format_value(n));
                return Err(doc.error(&ppath, false, message));
            }
            if to <= from {
                let message =
                    format!("must exceed `from` ({} Hz), got {}", format_value(from), format_value(to));
                return Err(doc.error(&join(&fpath, "to"), false, message));
            }
            let log = match ff.get("scale") {
                None => true,
                Some(Value::String(s)) if s == "log" => true,
                Some(Value::String(s)) if s == "linear" => false,
                Some(other) => {
                    let spath = join(&fpath, "scale");
                    return Err(doc.error(
                        &spath,
                        false,
                        format!("expected `log` or `linear`, got {}", describe(other)),
                    ));
                }
            };
            (from, to, n as usize, log)
        }
    };
    Ok(grid(from, to, points, log))
}

/// `points` frequencies from `from` to `to`, both included, evenly spaced (in log when `log`).
pub fn grid(from: f64, to: f64, points: usize, log: bool) -> Vec<f64> {
    let at = |i: usize| i as f64 / (points - 1) as f64;
    (0..points)
        .map(|i| match (i, log) {
            (0, _) => from,
            (i, _) if i == points - 1 => to,
            (i, true) => (from.ln() + (to.ln() - from.ln()) * at(i)).exp(),
            (i, false) => from + (to - from) * at(i),
        })
        .collect()
}

pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<FrequencyResponseStudy, SpecError> {
    let settings = doc.sim_settings(f, presets)?;
    let frequency = frequencies(doc, f.get("frequency"))?;
    let (kappa, speed) = h2_road(doc, f)?;
    let road = f.get("road").map(|v| random_road(doc, v, presets)).transpose()?;
    let amplitudes = match f.get("amplitudes") {
        None => vec![DEFAULT_AMPLITUDE],
        Some(v) => amplitudes(doc, v)?,
    };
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
            configuration(doc, presets, label, v, &lpath)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let base: Vec<FrequencySweep> = configurations
        .iter()
        .map(|c| FrequencySweep {
            vehicle: settings.vehicle,
            suspension: suspension(c),
            frequency: frequency.clone(),
        })
        .collect();
    let axes = match f.get("vary") {
        Some(v) => vary_axes(doc, (f, v), &configurations, &base, presets)?,
        None => Vec::new(),
    };
    let count = super::vary::grid_size(&axes, false);
    if count.saturating_mul(configurations.len()) > MAX_TASKS {
        let n = count.saturating_mul(configurations.len());
        return Err(doc.error(&p(&["vary"]), false, too_many("runs", n, MAX_TASKS)));
    }
    let grid = super::vary::grid(&axes, false);
    let mut runs = Vec::new();
    let mut labels = BTreeSet::new();
    for (ci, c) in configurations.iter().enumerate() {
        for point in super::vary::configuration_points(&axes, &grid, ci) {
            let mut sweep = base[ci].clone();
            let inputs = super::vary::apply(doc, &mut sweep, &axes, &point, ci)?;
            let parts: Vec<String> = point
                .iter()
                .map(|&(a, j)| {
                    let (path, pt) = (&axes[a].path, &axes[a].points[j]);
                    let strut = c.strut.as_ref();
                    pt.label.clone().unwrap_or_else(|| super::quarter_car::value_label(path, pt.value, strut))
                })
                .collect();
            let label =
                if parts.is_empty() { c.label.clone() } else { format!("{}, {}", c.label, parts.join(", ")) };
            let at_run = || match point.last() {
                Some(&(a, j)) => axes[a].points[j].path.clone(),
                None => join(&cpath, &c.label),
            };
            let located = |e: String| doc.error(&at_run(), false, e);
            let mut push = |label: String, amplitude: Option<f64>| {
                if !labels.insert(label.clone()) {
                    let message = format!(
                        "two runs would both be labelled \"{label}\"; give the values distinct labels"
                    );
                    return Err(doc.error(&p(&["vary"]), false, message));
                }
                runs.push(FrequencyRun {
                    label,
                    configuration: ci,
                    inputs: inputs.clone(),
                    sweep: sweep.clone(),
                    amplitude,
                });
                Ok(())
            };
            if describing::is_nonlinear(&sweep.suspension) {
                // A describing function per amplitude, simulated where the time model can.
                if let Suspension::Strut(s) = &sweep.suspension {
                    crate::model::strut_car::supported(s).map_err(|e| located(format!("{label}: {e}")))?;
                }
                for &amplitude in &amplitudes {
                    let d = describing_sweep(&sweep, amplitude);
                    d.settling_time().map_err(|e| located(format!("{label}: {e}")))?;
                    push(format!("{label}, A = {} m", format_value(amplitude)), Some(amplitude))?;
                }
                continue;
            }
            let car = LinearQuarterCar::new(&sweep.vehicle, &sweep.suspension)
                .map_err(|e| located(format!("{label}: {e}")))?;
            // The random-road quadrature is left to `assemble` (it costs thousands of gains, and
            // the stable car checked here is all it needs).
            car.h2(kappa, speed).map_err(|e| located(format!("{label}: {e}")))?;
            push(label, None)?;
        }
    }
    let (_, vary_names) = super::vary::labels_and_names(&axes, |_, label| label.to_string());
    let vary = axes.into_iter().map(|a| (a.path, a.points.iter().map(|pt| pt.value).collect())).collect();
    Ok(FrequencyResponseStudy {
        vehicle: settings.vehicle,
        vehicle_preset: settings.vehicle_preset,
        frequency,
        kappa,
        speed,
        road,
        configurations,
        vary,
        vary_names,
        runs,
    })
}

/// `kappa:` [m^3/cycle] and `speed:` [m/s] of the H2 measures, each > 0, Smith & Wang's
/// 5e-7 and 25 when not given (frequency-response and optimisation specs alike).
pub(crate) fn h2_road(doc: &Doc, f: &BTreeMap<String, &Value>) -> Result<(f64, f64), SpecError> {
    let positive = |key: &str, default: f64, unit: &str| match f.get(key) {
        None => Ok(default),
        Some(v) => doc.quantity(v, &p(&[key]), Rule::Positive, unit),
    };
    let (kappa, speed) =
        (positive("kappa", DEFAULT_KAPPA, "m^3/cycle")?, positive("speed", DEFAULT_SPEED, "m/s")?);
    crate::model::linear::check_h2_road(kappa, speed)
        .map_err(|(key, message)| doc.error(&p(&[key]), false, message))?;
    Ok((kappa, speed))
}

/// `amplitudes:`: road amplitudes [m] of the describing functions, each positive, at most 1 m.
fn amplitudes(doc: &Doc, v: &Value) -> Result<Vec<f64>, SpecError> {
    let apath = p(&["amplitudes"]);
    let Value::Sequence(items) = v else {
        return Err(doc.error(
            &apath,
            false,
            format!("expected a list of amplitudes (m), got {}", describe(v)),
        ));
    };
    if items.is_empty() {
        return Err(doc.error(&apath, false, "an empty list: give at least one amplitude (m)"));
    }
    let mut out: Vec<f64> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let ipath = join(&apath, &i.to_string());
        let a = doc.quantity(item, &ipath, Rule::Positive, "m")?;
        if a > 1.0 {
            return Err(doc.error(&ipath, false, format!("must be at most 1 m, got {}", format_value(a))));
        }
        if out.contains(&a) {
            return Err(doc.error(&ipath, false, format!("{} m is listed twice", format_value(a))));
        }
        out.push(a);
    }
    Ok(out)
}

/// The describing-function task of a non-linear run (default solver tolerances).
fn describing_sweep(sweep: &FrequencySweep, amplitude: f64) -> DescribingSweep {
    DescribingSweep {
        vehicle: sweep.vehicle,
        suspension: sweep.suspension.clone(),
        amplitude,
        frequency: sweep.frequency.clone(),
        tolerances: Tolerances::default(),
    }
}

/// `road:`: an ISO 8608 road with its speed, the only kind whose responses are predicted from
/// a spectrum (a deterministic road is a time simulation: a quarter-car study).
fn random_road(doc: &Doc, v: &Value, presets: &Presets) -> Result<(RandomRoad, f64), SpecError> {
    let rpath = p(&["road"]);
    let road = doc.road_map(v, &rpath, &presets.root, crate::model::quarter_car::DEFAULT_DURATION)?;
    let Profile::Iso8608(random) = road.profile else {
        let message = format!(
            "a frequency-response study predicts responses to an `iso8608` road only, got `{}` (simulate other roads in a quarter-car study)",
            road.kind()
        );
        return Err(doc.error(&rpath, false, message));
    };
    let Some(speed) = road.speed else {
        return Err(doc.error(
            &rpath,
            false,
            "missing `speed` (m/s): the road's spectrum in time depends on it",
        ));
    };
    Ok((random, speed))
}

/// The `vary:` entries: each path with its values (or a preset's names,
/// `study::vary::named_axis`), each number checked against the first configuration that has
/// the input (its sign rule and unit).
fn vary_axes(
    doc: &Doc,
    (f, v): (&BTreeMap<String, &Value>, &Value),
    configurations: &[Configuration],
    base: &[FrequencySweep],
    presets: &Presets,
) -> Result<Vec<VaryAxis>, SpecError> {
    let vpath = p(&["vary"]);
    let entries = doc.entries(v, &vpath, "a map of input paths to values")?;
    if entries.is_empty() {
        return Err(doc.error(&vpath, false, "nothing to vary: give at least one input path"));
    }
    let mut known: Vec<String> = Vehicle::PARAMETERS.iter().map(|p| format!("vehicle.{p}")).collect();
    known.push(VEHICLE_PRESET.into());
    known.push("inerter.passive.inertance".into());
    known.push(super::vary::FLYWHEEL_PRESET.into());
    known.extend(FlywheelDesign::PARAMETERS.iter().map(|p| format!("inerter.variable.flywheel.{p}")));
    for b in base {
        if let Suspension::Strut(s) = &b.suspension {
            crate::spec::strut::add_paths(&mut known, s);
        }
    }
    let struts: Vec<_> = base
        .iter()
        .map(|b| match &b.suspension {
            Suspension::Strut(s) => Some(s),
            Suspension::Inerter(_) => None,
        })
        .collect();
    let mut axes: Vec<VaryAxis> = Vec::new();
    for (path, values) in entries {
        let epath = join(&vpath, &path);
        if let Some(axis) = super::vary::named_axis(doc, (f, &path, values), &epath, configurations, presets)?
        {
            axes.push(axis);
            continue;
        }
        if path.starts_with("road.") {
            let message = format!(
                "`{path}` is not an input of a frequency-response run: its `road` only sets where the `random.*` predictions are made; vary the road in a quarter-car study, or write a study per road"
            );
            return Err(doc.error(&epath, true, message));
        }
        if let Some(earlier) = crate::inputs::same_input(&struts, axes.iter().map(|a| a.path.as_str()), &path)
        {
            return Err(doc.error(&epath, true, crate::spec::same_input_twice(&path, earlier)));
        }
        let first = super::vary::first_having(doc, base, (&path, &epath), &known)?;
        let (unit, rule) = match (&first.suspension, path.strip_prefix("strut.")) {
            (Suspension::Strut(s), Some(rest)) => crate::spec::strut::unit_and_rule(s, rest),
            _ if path.starts_with("inerter.variable.flywheel.") => {
                let leaf = crate::inputs::leaf(&path);
                (schema::unit("flywheel", leaf), crate::spec::flywheel_rule(leaf))
            }
            _ if path.starts_with("inerter.") => ("kg", Rule::NonNegative),
            _ if path == "vehicle.suspension_damping" => {
                (schema::unit("vehicle", "suspension_damping"), Rule::NonNegative)
            }
            _ => (schema::unit("vehicle", crate::inputs::leaf(&path)), Rule::Positive),
        };
        let applies = base.iter().map(|b| b.input(&path).is_some()).collect();
        axes.push(super::vary::number_axis(doc, (path, values, &epath), (unit, rule), applies)?);
    }
    Ok(axes)
}

pub use crate::results::{H2_COLUMNS, RANDOM_COLUMNS};

impl super::StudyKind for FrequencyResponseStudy {
    /// One frequency sweep per run.
    fn tasks(&self) -> Vec<Planned> {
        self.runs
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let (kind, input) = match r.amplitude {
                    None => (crate::compute::FREQUENCY_RESPONSE, TaskInput::Frequency(r.sweep.clone())),
                    Some(a) => (
                        crate::compute::DESCRIBING_FUNCTION,
                        TaskInput::Describing(describing_sweep(&r.sweep, a)),
                    ),
                };
                Planned { label: r.label.clone(), series: i, kind, input }
            })
            .collect()
    }

    /// A series per run (its gains); the tidy table has a row per run: its varied inputs, J1,
    /// J3, J5 and each mode's frequency and damping ratio.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        _source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let configurations = super::quarter_car::configurations_json(&self.configurations);
        let mut inputs = serde_json::json!({
            "vehicle": self.vehicle,
            "vehicle_preset": self.vehicle_preset,
            "frequency": self.frequency,
            "kappa": self.kappa,
            "speed": self.speed,
            "configurations": configurations,
        });
        if let Some((road, speed)) = &self.road {
            inputs["road"] = serde_json::json!({ "speed": speed, "iso8608": road });
        }
        let struts = !self.configurations.is_empty() && self.configurations.iter().all(|c| c.strut.is_some());
        if let Some(unused) = super::unused_inputs(struts, &[]) {
            inputs["unused"] = unused;
        }
        if self.vary_names.contains_key(super::vary::FLYWHEEL_PRESET) {
            let runs = self.runs.iter().map(|r| {
                let flywheel = match &r.sweep.suspension {
                    Suspension::Inerter(i) => i.flywheel(),
                    Suspension::Strut(_) => None,
                };
                (self.configurations[r.configuration].label.as_str(), flywheel)
            });
            super::vary::shared_flywheels(&mut inputs["configurations"], runs);
        }
        if self.vary_names.contains_key(VEHICLE_PRESET) {
            // The presets vary the vehicle: listed are the parameters every run shares.
            inputs["vehicle"] = super::vary::shared_vehicle(self.runs.iter().map(|r| &r.sweep.vehicle));
        }
        if !self.vary.is_empty() {
            inputs["vary"] = super::vary::vary_json(&self.vary, &self.vary_names);
            let struts = self.configurations.iter().filter_map(|c| c.strut.as_ref());
            if let Some(units) = super::quarter_car::strut_units(self.vary.iter().map(|(p, _)| p), struts) {
                inputs["units"] = units;
            }
        }
        let mut tidy = Tidy::default();
        for (path, _) in &self.vary {
            super::vary::declare_cell(&mut tidy, path, &self.vary_names);
        }
        if self.runs.iter().any(|r| r.amplitude.is_some()) {
            tidy.declare("amplitude");
        }
        for c in H2_COLUMNS {
            tidy.declare(c);
        }
        if self.road.is_some() {
            for c in RANDOM_COLUMNS {
                tidy.declare(c);
            }
        }
        let mut series = Vec::new();
        for (r, t) in self.runs.iter().zip(tasks) {
            let c = &self.configurations[r.configuration];
            let row = tidy.row(&c.label);
            for (path, _) in &self.vary {
                super::vary::set_cell(&mut tidy, row, path, r.inputs.get(path).copied(), &self.vary_names);
            }
            if let Some(amplitude) = r.amplitude {
                // Non-linear: its gains are the describing function; H2, modes and random-road
                // predictions are the linear model's and do not apply.
                tidy.set(row, "amplitude", Some(amplitude));
            } else {
                self.linear_measures(&mut tidy, row, r)?;
            }
            series.push(Series {
                label: r.label.clone(),
                configuration: c.label.clone(),
                parameters: r.inputs.clone(),
                keys: vec![t.key.clone()],
                warnings: c.warnings.clone(),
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

impl FrequencyResponseStudy {
    /// A linear run's H2 measures, modes and (with a road) random-road predictions.
    fn linear_measures(&self, tidy: &mut Tidy, row: usize, r: &FrequencyRun) -> Result<(), String> {
        let car = LinearQuarterCar::new(&r.sweep.vehicle, &r.sweep.suspension)
            .map_err(|e| format!("{}: {e}", r.label))?;
        let h2 = car.h2(self.kappa, self.speed).map_err(|e| format!("{}: {e}", r.label))?;
        for (column, value) in H2_COLUMNS.iter().zip([h2.j1, h2.j3, h2.j5]) {
            tidy.set(row, column, Some(value));
        }
        if let Some((road, speed)) = &self.road {
            let rms = car.random_response(road, *speed).map_err(|e| format!("{}: {e}", r.label))?;
            let values = [
                rms.body_acceleration,
                rms.weighted_body_acceleration,
                rms.dynamic_tire_load,
                rms.suspension_travel,
            ];
            for (column, value) in RANDOM_COLUMNS.iter().zip(values) {
                tidy.set(row, column, Some(value));
            }
        }
        tidy.set_modes(row, &car.pairs(), &car.real_poles());
        Ok(())
    }
}

/// `results --frequencies`: a row per run and frequency: `study`, `configuration`, the varied
/// inputs, then the gains and phases (the runs' frames' columns).
pub fn gain_rows(out: &StudyOutput) -> Result<DataFrame, String> {
    let names: BTreeMap<String, Vec<String>> = out
        .varied
        .iter()
        .filter_map(|p| Some((p.clone(), crate::report::data::varied_names(out, p)?)))
        .collect();
    let mut tidy = Tidy::default();
    for path in &out.varied {
        super::vary::declare_cell(&mut tidy, path, &names);
    }
    for s in &out.series {
        // The frame's own columns: `compute::FREQUENCY_COLUMNS`, or a half car's `HALF_CAR_COLUMNS`.
        let gains: Vec<String> = s.frame.get_column_names().iter().map(|c| c.to_string()).collect();
        let columns: Vec<Vec<f64>> = gains.iter().map(|c| column(&s.frame, c)).collect::<Result<_, _>>()?;
        for i in 0..s.frame.height() {
            let row = tidy.row(&s.configuration);
            for path in &out.varied {
                super::vary::set_cell(&mut tidy, row, path, s.parameters.get(path).copied(), &names);
            }
            for (name, values) in gains.iter().zip(&columns) {
                tidy.set(row, name, Some(values[i]));
            }
        }
    }
    tidy.finish(&out.name)
}
