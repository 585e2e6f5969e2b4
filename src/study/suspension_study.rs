//! `study: suspension-study`: each flywheel design parameter varied alone around a base
//! design, against RMS body acceleration, RMS dynamic tyre load and peak suspension travel (the
//! study the paper describes but does not show). One task per point, reduced to a row.

use super::quarter_car::settings_json;
use super::{column, Assembled, Planned, Tidy};
use crate::compute::{frame_of, TaskInput, POINT_COLUMNS};
use crate::model::flywheel::FlywheelDesign;
use crate::model::quarter_car::Inerter;
use crate::plan::Task;
use crate::results::Series;
use crate::spec::schema::{k, Key, NUM, REQ};
use crate::spec::{flywheel_rule, join, p, schema, too_many, unknown, Doc, Presets, SpecError};
use crate::spec::{Design, SimSettings, MAX_TASKS};
use polars::prelude::DataFrame;
use serde_yaml::Value;
use std::collections::BTreeMap;

/// The keys of this kind's specs and of the maps only it reads (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("suspension-study", "vehicle", "preset name or vehicle map", "-", "table3"),
    k("suspension-study", "road", "road map", "-", "step of 0.1 m"),
    k("suspension-study", "duration", NUM, "s", "5"),
    k("suspension-study", "sample_rate", NUM, "Hz", "1000"),
    k("suspension-study", "solver", "solver map", "-", "solver defaults"),
    k("suspension-study", "flywheel", "preset name or flywheel map", "-", REQ),
    k("suspension-study", "parameters", "map: flywheel parameter to values", "-", REQ),
];

/// The `suspension-study` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "suspension-study",
    keys: KEYS,
    parse: |doc, fields, presets, _paper| Ok(Box::new(parse(doc, fields, presets)?)),
};

/// Suspension metrics against each flywheel parameter, varied one at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionStudy {
    pub sim: SimSettings,
    pub flywheel: FlywheelDesign,
    pub flywheel_preset: Option<String>,
    pub parameters: Vec<ParameterSweep>,
}

/// One varied parameter of a suspension study: a design per value.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSweep {
    pub parameter: String,
    pub values: Vec<f64>,
    pub points: Vec<Design>,
}

pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<SuspensionStudy, SpecError> {
    let sim = doc.sim_settings(f, presets)?;
    let base = doc.flywheel(doc.required(f, "flywheel")?, &p(&["flywheel"]), presets)?;
    doc.check_design(&base.design, |field| p(&["flywheel", field]))?;
    let ppath = p(&["parameters"]);
    let entries =
        doc.entries(doc.required(f, "parameters")?, &ppath, "a map of flywheel parameters to values")?;
    if entries.is_empty() {
        return Err(doc.error(&ppath, false, "no parameters: give at least one"));
    }
    let mut parameters = Vec::new();
    let mut tasks = 0usize;
    for (param, v) in entries {
        let path = join(&ppath, &param);
        if !FlywheelDesign::PARAMETERS.contains(&param.as_str()) {
            return Err(doc.error(
                &path,
                true,
                unknown("flywheel parameter", &param, FlywheelDesign::PARAMETERS),
            ));
        }
        let unit = schema::unit("flywheel", &param);
        let mut points = Vec::new();
        let values = doc.points(v, &path, unit)?;
        tasks += values.len();
        if tasks > MAX_TASKS {
            return Err(doc.error(&path, false, too_many("points in all", tasks, MAX_TASKS)));
        }
        for pt in values {
            let mut design = base.design;
            doc.quantity(&Value::from(pt.value), &pt.path, flywheel_rule(&param), unit)?;
            design.set(&param, pt.value).map_err(|e| doc.design_error(e, |_| pt.path.clone()))?;
            let warnings =
                doc.check_design(
                    &design,
                    |field| {
                        if field == param {
                            pt.path.clone()
                        } else {
                            p(&["flywheel"])
                        }
                    },
                )?;
            points.push(Design {
                label: format!("{param} = {}", crate::format::label_value(pt.value)),
                parameters: BTreeMap::from([(param.clone(), pt.value)]),
                design,
                warnings,
            });
        }
        let values = points.iter().map(|d| d.parameters[&param]).collect();
        parameters.push(ParameterSweep { parameter: param, values, points });
    }
    Ok(SuspensionStudy {
        sim,
        flywheel: base.design,
        flywheel_preset: base.preset.map(str::to_string),
        parameters,
    })
}

impl super::StudyKind for SuspensionStudy {
    /// One simulation per point, reduced to a row of metrics.
    fn tasks(&self) -> Vec<Planned> {
        let mut out = Vec::new();
        for (i, sweep) in self.parameters.iter().enumerate() {
            for pt in &sweep.points {
                let inerter = Inerter::variable(pt.design);
                out.push(Planned {
                    label: pt.label.clone(),
                    series: i,
                    kind: crate::compute::SUSPENSION_POINT,
                    input: TaskInput::Simulation(self.sim.simulation(inerter)),
                });
            }
        }
        out
    }

    /// A series per parameter, a row per value; the tidy table has a row per point.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        _source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let mut inputs = settings_json(&self.sim);
        let parameters: serde_json::Map<String, serde_json::Value> =
            self.parameters.iter().map(|p| (p.parameter.clone(), serde_json::json!(p.values))).collect();
        inputs["flywheel"] = serde_json::json!(self.flywheel);
        inputs["flywheel_preset"] = serde_json::json!(self.flywheel_preset);
        inputs["parameters"] = parameters.into();
        let mut series = Vec::new();
        for (i, sweep) in self.parameters.iter().enumerate() {
            let point_tasks: Vec<&Task> = tasks.iter().filter(|t| t.series == i).collect();
            let mut columns: Vec<(&str, Vec<f64>)> = vec![("value", sweep.values.clone())];
            columns.extend(POINT_COLUMNS.iter().map(|c| (*c, Vec::with_capacity(sweep.values.len()))));
            for t in &point_tasks {
                let row = frame(t)?;
                for (name, values) in columns.iter_mut().skip(1) {
                    let v = row.column(name).ok().and_then(|c| c.f64().ok()).and_then(|c| c.get(0));
                    values.push(v.unwrap_or(f64::NAN));
                }
            }
            let mut warnings: Vec<String> = Vec::new();
            for pt in &sweep.points {
                for w in &pt.warnings {
                    let w = format!("{}: {w}", pt.label);
                    if !warnings.contains(&w) {
                        warnings.push(w);
                    }
                }
            }
            series.push(Series {
                label: sweep.parameter.clone(),
                configuration: sweep.parameter.clone(),
                parameters: BTreeMap::new(),
                keys: point_tasks.iter().map(|t| t.key.clone()).collect(),
                warnings,
                frame: frame_of(columns).map_err(|e| format!("{}: {e}", sweep.parameter))?,
                source: None,
            });
        }
        // The frames' column names, and the summary metrics they are.
        let names = [
            ("rms_body_acceleration", "body_acceleration.rms"),
            ("rms_dynamic_tire_load", "dynamic_tire_load.rms"),
            ("peak_suspension_travel", "suspension_travel.peak"),
            ("min_inertance", "inertance.min"),
            ("max_inertance", "inertance.max"),
        ];
        let paths: Vec<String> =
            self.parameters.iter().map(|p| format!("inerter.variable.flywheel.{}", p.parameter)).collect();
        let mut tidy = Tidy::default();
        for path in &paths {
            tidy.declare(path);
        }
        for (s, path) in series.iter().zip(&paths) {
            let values = column(&s.frame, "value")?;
            let columns: Vec<Vec<f64>> =
                names.iter().map(|(c, _)| column(&s.frame, c)).collect::<Result<_, _>>()?;
            for (i, value) in values.iter().enumerate() {
                let row = tidy.row(&s.configuration);
                tidy.set(row, path, Some(*value));
                for ((_, name), values) in names.iter().zip(&columns) {
                    tidy.set(row, name, Some(values[i]));
                }
            }
        }
        Ok(Assembled {
            inputs,
            series,
            summary: tidy.finish(name)?,
            varied: Vec::new(),
            views: vec![crate::report::views::parameter_curves::ParameterCurves.into()],
            companions: Vec::new(),
        })
    }
}
