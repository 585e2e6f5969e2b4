//! `study: sensitivity`: how strongly each output of a design responds to each of its inputs,
//! as the elasticity E = (x / y) dy/dx at the base design (a 1 % rise in the input x moves the
//! output y by about E %). Elasticities have no unit, so inputs as unlike as a mass and a
//! screw pitch rank on one scale, which is what a researcher asks first of a new design: which
//! parameters matter, and which way.
//!
//! Central differences at x (1 - h) and x (1 + h): E = (y+ - y-) / (2 h y0), with an error
//! of order h^2 (the test checks it against a scaling law the car obeys exactly), given only
//! where the one-sided differences agree (they part where solver noise, a kink or a step too
//! large for the output's curvature make the central value no derivative). Each
//! configuration costs 1 + 2n simulations for its n inputs, each a task of its own
//! (`crate::compute::EVALUATION`: a simulation reduced to every summary metric), so the base run
//! and its probes are cached and reused like any other.

use super::quarter_car::{
    configurations, configurations_json, metric_list, settings_json, simulation_of, strut_units,
};
use super::{Assembled, Planned};
use crate::compute::TaskInput;
use crate::model::quarter_car::{Inerter, Simulation};
use crate::plan::Task;
use crate::report::views::elasticities::Elasticities;
use crate::results::Series;
use crate::spec::schema::{k, Key, NUM, REQ};
use crate::spec::{describe, format_value, join, p, too_many, unknown, Doc, Presets};
use crate::spec::{SimSettings, SpecError, MAX_TASKS};
use polars::prelude::{Column, DataFrame};
use serde_yaml::Value;
use std::collections::BTreeMap;

/// The keys of this kind's specs (REFERENCE.md lists them). Configurations are the
/// quarter-car kind's maps.
pub const KEYS: &[Key] = &[
    k("sensitivity", "vehicle", "preset name or vehicle map", "-", "table3"),
    k("sensitivity", "road", "road map", "-", "step of 0.1 m"),
    k("sensitivity", "duration", NUM, "s", "5"),
    k("sensitivity", "sample_rate", NUM, "Hz", "1000"),
    k("sensitivity", "solver", "solver map", "-", "solver defaults"),
    k("sensitivity", "configurations", "map: label to configuration map", "-", REQ),
    k("sensitivity", "inputs", "list of input paths", "-", REQ),
    k(
        "sensitivity",
        "outputs",
        "list of metric names",
        "-",
        "RMS body acceleration and tire load, peak travel",
    ),
    k("sensitivity", "step", "number in (0, 0.5]", "-", "0.01 (each input times 0.99 and 1.01)"),
];

/// The `sensitivity` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "sensitivity",
    keys: KEYS,
    parse: |doc, fields, presets, _paper| Ok(Box::new(parse(doc, fields, presets)?)),
};

/// The outputs when the spec names none: comfort, road holding and rattle space.
const DEFAULT_OUTPUTS: [&str; 3] =
    ["body_acceleration.rms", "dynamic_tire_load.rms", "suspension_travel.peak"];

/// Elasticities of `outputs` with respect to `inputs`, for each configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityStudy {
    pub sim: SimSettings,
    pub configurations: Vec<super::Configuration>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// The relative change h of each input.
    pub step: f64,
    /// Every simulation: each configuration's base run, then its probes, input by input
    /// (the lower one first).
    pub runs: Vec<SensitivityRun>,
}

/// One simulation of a sensitivity study.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityRun {
    pub label: String,
    pub configuration: usize,
    /// The perturbed input, its base value and the factor applied (1 - h or 1 + h); `None`
    /// for the base run.
    pub probe: Option<(String, f64, f64)>,
    pub simulation: Simulation,
    pub warnings: Vec<String>,
}

pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<SensitivityStudy, SpecError> {
    let sim = doc.sim_settings(f, presets)?;
    let configurations = configurations(doc, f, presets)?;
    let step = match f.get("step") {
        None => 0.01,
        Some(v) => {
            let h = doc.number(v, &p(&["step"]))?;
            if !(h > 0.0 && h <= 0.5) {
                return Err(doc.error(
                    &p(&["step"]),
                    false,
                    format!("must be a relative change in (0, 0.5], got {}", format_value(h)),
                ));
            }
            h
        }
    };
    let resolved = RESOLVED_PER_RTOL * sim.solver.rtol;
    if step < resolved {
        return Err(doc.error(
            &p(&["step"]),
            false,
            format!(
                "{} is below what the solver resolves: at solver.rtol = {} the step must be at least {} \
                 ({} × rtol), or the solver's own error is the difference measured",
                format_value(step),
                format_value(sim.solver.rtol),
                format_value(resolved),
                format_value(RESOLVED_PER_RTOL)
            ),
        ));
    }
    let outputs = match f.get("outputs") {
        Some(v) => metric_list(doc, v, &p(&["outputs"]))?,
        None => DEFAULT_OUTPUTS.map(String::from).to_vec(),
    };
    let ipath = p(&["inputs"]);
    let items = match doc.required(f, "inputs")? {
        Value::Sequence(items) if !items.is_empty() => items,
        other => {
            return Err(doc.error(
                &ipath,
                false,
                format!("expected a list of input paths, got {}", describe(other)),
            ))
        }
    };
    let mut known = crate::inputs::simulation_paths();
    for c in &configurations {
        if let Some(s) = &c.strut {
            crate::spec::strut::add_paths(&mut known, s);
        }
    }
    // Each configuration's base simulation, which every probe of it starts from.
    let bases: Vec<Simulation> = configurations.iter().map(|c| simulation_of(&sim, c)).collect();
    let applies = |path: &str, base: &Simulation| crate::inputs::get(base, path).is_some();
    let mut inputs: Vec<(String, Vec<String>)> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let at = join(&ipath, &i.to_string());
        let path = doc.string(item, &at)?;
        if !known.contains(&path) {
            return Err(doc.error(
                &at,
                false,
                unknown("input path", &path, known.iter().map(String::as_str)),
            ));
        }
        let struts: Vec<_> = configurations.iter().map(|c| c.strut.as_ref()).collect();
        if let Some(earlier) =
            crate::inputs::same_input(&struts, inputs.iter().map(|(q, _)| q.as_str()), &path)
        {
            return Err(doc.error(&at, false, crate::spec::same_input_twice(&path, earlier)));
        }
        // Whole numbers and seeds have no derivative.
        if path.ends_with("slot_count") || path.ends_with("seed") {
            return Err(doc.error(
                &at,
                false,
                format!("`{path}` takes whole values only: it has no elasticity"),
            ));
        }
        if !bases.iter().any(|b| applies(&path, b)) {
            return Err(doc.error(&at, false, format!("`{path}` applies to no configuration")));
        }
        inputs.push((path, at));
    }
    let count = bases.iter().fold(0usize, |n, b| {
        n.saturating_add(1 + 2 * inputs.iter().filter(|(path, _)| applies(path, b)).count())
    });
    if count > MAX_TASKS {
        return Err(doc.error(&ipath, false, too_many("simulations", count, MAX_TASKS)));
    }
    let mut runs = Vec::new();
    for (ci, (c, base)) in configurations.iter().zip(&bases).enumerate() {
        runs.push(SensitivityRun {
            label: c.label.clone(),
            configuration: ci,
            probe: None,
            simulation: base.clone(),
            warnings: c.warnings.clone(),
        });
        for (path, at) in &inputs {
            let Some(x0) = crate::inputs::get(base, path) else { continue };
            if x0 == 0.0 {
                let message = format!(
                    "`{path}` is 0 in \"{}\": a relative change cannot move it (leave it out, or give it a value)",
                    c.label
                );
                return Err(doc.error(at, false, message));
            }
            let (rule, unit) = super::quarter_car::input_rule(path, c.strut.as_ref());
            for factor in [1.0 - step, 1.0 + step] {
                let x = x0 * factor;
                if x == x0 {
                    let message = format!(
                        "`{path}` = {} in \"{}\" does not move by a relative {}: the step is below its floating-point resolution",
                        format_value(x0),
                        c.label,
                        format_value(step)
                    );
                    return Err(doc.error(&p(&["step"]), false, message));
                }
                doc.quantity(&Value::from(x), at, rule, unit)?;
                let mut simulation = base.clone();
                crate::inputs::set(&mut simulation, path, x).map_err(|e| doc.error(at, false, e))?;
                if let Err(e) = simulation.road.check(simulation.duration) {
                    return Err(doc.error(at, false, e.to_string()));
                }
                if let Some((_, message)) = simulation.settings_error() {
                    return Err(doc.error(at, false, message));
                }
                // Only what the probe changes: the base run states the design's own warnings.
                let warnings = match &simulation.inerter {
                    Inerter::Variable(v) => doc.check_design(&v.flywheel, |_| at.clone())?,
                    _ => Vec::new(),
                };
                let warnings = warnings.into_iter().filter(|w| !c.warnings.contains(w)).collect();
                runs.push(SensitivityRun {
                    label: format!("{}, {path} × {}", c.label, format_value(factor)),
                    configuration: ci,
                    probe: Some((path.clone(), x0, factor)),
                    simulation,
                    warnings,
                });
            }
        }
    }
    Ok(SensitivityStudy {
        sim,
        configurations,
        inputs: inputs.into_iter().map(|(path, _)| path).collect(),
        outputs,
        step,
        runs,
    })
}

/// Where one input's probes of one configuration are among the runs.
struct Probes {
    base: usize,
    lower: usize,
    upper: usize,
}

impl SensitivityStudy {
    /// Each (configuration, input) pair's base run and its lower and upper probe, by index into
    /// `runs` (which `parse` lays out as each configuration's base run, then a probe pair per
    /// input that applies to it).
    fn probes(&self) -> Vec<Probes> {
        let mut out = Vec::new();
        let mut base = 0;
        for (i, r) in self.runs.iter().enumerate() {
            match &r.probe {
                None => base = i,
                Some((_, _, factor)) if *factor < 1.0 && i + 1 < self.runs.len() => {
                    out.push(Probes { base, lower: i, upper: i + 1 })
                }
                Some(_) => {}
            }
        }
        out
    }
}

/// The smallest step h per unit of the solver's `rtol`: an output carries a relative error of
/// order rtol (a few times it over a run), and the difference a probe measures is h E y, so at
/// h >= 10^4 rtol the solver's error is at most about 1e-4 of the step's own change (the
/// default rtol 1e-9 allows h down to 1e-5). Below, the elasticity would be solver noise.
pub const RESOLVED_PER_RTOL: f64 = 1e4;

/// How far the one-sided elasticities may differ and still agree: by 10 % of the larger, plus
/// 0.01. For a smooth output they differ by h x^2 y'' / y, about 0.01 at the default h = 0.01
/// for a curvature x^2 y'' / y of 1 (the central value's own error is of order h^2); solver
/// noise (which grows as 1/h), a kink at the base (the variable inerter's sliders reaching a
/// stop) or a step too large for the output's curvature show as more, and their mean is then
/// no derivative.
pub const ONE_SIDED_RTOL: f64 = 0.1;
pub const ONE_SIDED_ATOL: f64 = 0.01;

/// The one-sided elasticities from the base output `y0` and the outputs at x (1 - h) and
/// x (1 + h): (y0 - y-) / (h y0) and (y+ - y0) / (h y0). `None` when the output is zero at
/// the base (no relative change) or a value is not finite.
pub fn one_sided(y0: f64, lower: f64, upper: f64, step: f64) -> Option<(f64, f64)> {
    let below = (y0 - lower) / (step * y0);
    let above = (upper - y0) / (step * y0);
    (y0 != 0.0 && below.is_finite() && above.is_finite()).then_some((below, above))
}

/// The elasticity (the central difference, the mean of the one-sided ones) from the base output
/// `y0` and the outputs at x (1 - h) and x (1 + h): `None` where [`one_sided`] is, or where the
/// one-sided elasticities disagree (beyond [`ONE_SIDED_RTOL`] and [`ONE_SIDED_ATOL`]).
pub fn elasticity(y0: f64, lower: f64, upper: f64, step: f64) -> Option<f64> {
    let (below, above) = one_sided(y0, lower, upper, step)?;
    let agree = (above - below).abs() <= ONE_SIDED_RTOL * above.abs().max(below.abs()) + ONE_SIDED_ATOL;
    let e = (upper - lower) / (2.0 * step * y0);
    (agree && e.is_finite()).then_some(e)
}

impl super::StudyKind for SensitivityStudy {
    /// One evaluation (a simulation reduced to its metrics) per run.
    fn tasks(&self) -> Vec<Planned> {
        self.runs
            .iter()
            .enumerate()
            .map(|(i, r)| Planned {
                label: r.label.clone(),
                series: i,
                kind: crate::compute::EVALUATION,
                input: TaskInput::Simulation(r.simulation.clone()),
            })
            .collect()
    }

    /// A series per run (its one row of metrics). The tidy table has a row per configuration
    /// and input: `input`, its base `value` [SI], `step`, then each output's base value and
    /// `<output>.elasticity`.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        _source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let mut inputs = settings_json(&self.sim);
        inputs["configurations"] = configurations_json(&self.configurations);
        inputs["inputs"] = serde_json::json!(self.inputs);
        inputs["step"] = self.step.into();
        let struts = self.configurations.iter().filter_map(|c| c.strut.as_ref());
        if let Some(units) = strut_units(&self.inputs, struts) {
            inputs["units"] = units;
        }
        let mut series = Vec::with_capacity(self.runs.len());
        let mut outputs: Vec<Vec<f64>> = Vec::with_capacity(self.runs.len());
        for (r, t) in self.runs.iter().zip(tasks) {
            let row = frame(t)?;
            let value = |m: &String| {
                row.column(m).ok().and_then(|c| c.f64().ok()).and_then(|c| c.get(0)).unwrap_or(f64::NAN)
            };
            outputs.push(self.outputs.iter().map(value).collect());
            series.push(Series {
                label: r.label.clone(),
                configuration: self.configurations[r.configuration].label.clone(),
                parameters: r.probe.iter().map(|(path, x0, factor)| (path.clone(), x0 * factor)).collect(),
                keys: vec![t.key.clone()],
                warnings: r.warnings.clone(),
                frame: row,
                source: None,
            });
        }
        if outputs.len() != self.runs.len() {
            return Err(format!("{} results for {} simulations", outputs.len(), self.runs.len()));
        }
        // A row per (configuration, input): its base run, then its two probes.
        let (mut configuration, mut input, mut value) = (Vec::new(), Vec::new(), Vec::new());
        let mut base: Vec<Vec<Option<f64>>> = vec![Vec::new(); self.outputs.len()];
        let mut elasticities: Vec<Vec<Option<f64>>> = vec![Vec::new(); self.outputs.len()];
        let mut below: Vec<Vec<Option<f64>>> = vec![Vec::new(); self.outputs.len()];
        let mut above: Vec<Vec<Option<f64>>> = vec![Vec::new(); self.outputs.len()];
        for p in self.probes() {
            let run = &self.runs[p.lower];
            let Some((path, x0, _)) = &run.probe else { continue };
            configuration.push(self.configurations[run.configuration].label.clone());
            input.push(path.clone());
            value.push(*x0);
            for o in 0..self.outputs.len() {
                let (y0, lower, upper) = (outputs[p.base][o], outputs[p.lower][o], outputs[p.upper][o]);
                base[o].push(Some(y0).filter(|y| y.is_finite()));
                elasticities[o].push(elasticity(y0, lower, upper, self.step));
                let sided = one_sided(y0, lower, upper, self.step);
                below[o].push(sided.map(|s| s.0));
                above[o].push(sided.map(|s| s.1));
            }
        }
        let height = configuration.len();
        let mut columns = vec![
            Column::new("study".into(), vec![name.to_string(); height]),
            Column::new("configuration".into(), configuration),
            Column::new("input".into(), input),
            Column::new("value".into(), value),
            Column::new("step".into(), vec![self.step; height]),
        ];
        for (o, (((b, e), lo), hi)) in
            self.outputs.iter().zip(base.into_iter().zip(elasticities).zip(below).zip(above))
        {
            columns.push(Column::new(o.as_str().into(), b));
            columns.push(Column::new(format!("{o}.elasticity").into(), e));
            columns.push(Column::new(format!("{o}.elasticity_below").into(), lo));
            columns.push(Column::new(format!("{o}.elasticity_above").into(), hi));
        }
        let summary = DataFrame::new(height, columns).map_err(|e| e.to_string())?;
        Ok(Assembled {
            inputs,
            series,
            summary,
            varied: Vec::new(),
            views: vec![Elasticities {
                outputs: self.outputs.clone(),
                one_sided: (ONE_SIDED_RTOL, ONE_SIDED_ATOL),
            }
            .into()],
            companions: Vec::new(),
        })
    }
}
