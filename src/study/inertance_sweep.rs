//! `study: inertance-sweep`: inertance b(omega) of one flywheel design or a grid of them
//! (paper Figs 2-7). One task per design, its whole omega sweep.

use super::{column, Assembled, Planned, Tidy};
use crate::compute::TaskInput;
use crate::model::flywheel::FlywheelDesign;
use crate::plan::Task;
use crate::results::Series;
use crate::spec::schema::{k, Key, REQ};
use crate::spec::{
    describe, flywheel_rule, format_value, join, p, schema, too_many, unknown, Doc, Presets, SpecError,
};
use crate::spec::{Design, Rule, MAX_SWEEP_VALUES, MAX_TASKS};
use polars::prelude::DataFrame;
use serde_yaml::Value;
use std::collections::BTreeMap;

/// The keys of this kind's specs and of the maps only it reads (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("inertance-sweep", "flywheel", "preset name or flywheel map", "-", REQ),
    k("inertance-sweep", "vary", "map: flywheel parameter to values", "-", "none (one design)"),
    k("inertance-sweep", "omega", "range map or list of numbers", "rad/s", REQ),
];

/// The `inertance-sweep` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "inertance-sweep",
    keys: KEYS,
    parse: |doc, fields, presets, _paper| Ok(Box::new(parse(doc, fields, presets)?)),
};

/// Inertance b(omega) of one or more flywheel designs (paper Figs 2-7).
#[derive(Debug, Clone, PartialEq)]
pub struct InertanceSweep {
    pub flywheel: FlywheelDesign,
    pub flywheel_preset: Option<String>,
    /// Every speed [rad/s].
    pub omega: Vec<f64>,
    /// Each `vary` parameter with its values, in file order.
    pub vary: Vec<(String, Vec<f64>)>,
    /// The full grid of the `vary` values (one design when nothing varies).
    pub designs: Vec<Design>,
}

/// One design of a `vary` grid: each varied parameter's value and the path it came from.
type GridPoint = BTreeMap<String, (f64, Vec<String>)>;

pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<InertanceSweep, SpecError> {
    let base = doc.flywheel(doc.required(f, "flywheel")?, &p(&["flywheel"]), presets)?;
    let base_warnings = doc.check_design(&base.design, |field| p(&["flywheel", field]))?;
    let opath = p(&["omega"]);
    let omega = match doc.required(f, "omega")? {
        Value::Sequence(items) => items
            .iter()
            .enumerate()
            .map(|(i, item)| doc.quantity(item, &join(&opath, &i.to_string()), Rule::NonNegative, "rad/s"))
            .collect::<Result<Vec<_>, _>>()?,
        v @ Value::Mapping(_) => {
            let w = doc.range(v, &opath, "rad/s")?;
            if w[0] < 0.0 {
                return Err(doc.error(
                    &join(&opath, "from"),
                    false,
                    format!("must be >= 0 rad/s, got {}", format_value(w[0])),
                ));
            }
            w
        }
        other => {
            return Err(doc.error(
                &opath,
                false,
                format!("expected a range map or a list of speeds, got {}", describe(other)),
            ))
        }
    };
    if omega.is_empty() {
        return Err(doc.error(&opath, false, "no speeds: give at least one"));
    }
    // Rising, each once: the table's rows and the figure's curve follow the list's order.
    if let Some(i) = omega.windows(2).position(|w| w[1] <= w[0]) {
        return Err(doc.error(
            &join(&opath, &(i + 1).to_string()),
            false,
            format!("speeds must rise, got {} after {}", format_value(omega[i + 1]), format_value(omega[i])),
        ));
    }
    // The grid of every vary value, built up one parameter at a time.
    let mut vary = Vec::new();
    let mut grid: Vec<(Vec<String>, GridPoint)> = vec![(Vec::new(), BTreeMap::new())];
    if let Some(v) = f.get("vary") {
        let vpath = p(&["vary"]);
        let entries = doc.entries(v, &vpath, "a map of flywheel parameters to values")?;
        if entries.is_empty() {
            return Err(doc.error(&vpath, false, "nothing to vary: give at least one parameter"));
        }
        for (param, values) in entries {
            let ppath = join(&vpath, &param);
            if !FlywheelDesign::PARAMETERS.contains(&param.as_str()) {
                return Err(doc.error(
                    &ppath,
                    true,
                    unknown("flywheel parameter", &param, FlywheelDesign::PARAMETERS),
                ));
            }
            let points = doc.points(values, &ppath, schema::unit("flywheel", &param))?;
            vary.push((param.clone(), points.iter().map(|pt| pt.value).collect()));
            let designs = grid.len().saturating_mul(points.len());
            if designs > MAX_TASKS {
                return Err(doc.error(&ppath, false, too_many("designs", designs, MAX_TASKS)));
            }
            let values = designs.saturating_mul(omega.len());
            if values > MAX_SWEEP_VALUES {
                let what = format!("values ({designs} designs x {} speeds)", omega.len());
                return Err(doc.error(&opath, false, too_many(&what, values, MAX_SWEEP_VALUES)));
            }
            let mut next = Vec::with_capacity(grid.len() * points.len());
            for (labels, params) in &grid {
                for pt in &points {
                    let mut labels = labels.clone();
                    labels.push(
                        pt.label
                            .clone()
                            .unwrap_or_else(|| format!("{param} = {}", crate::format::label_value(pt.value))),
                    );
                    let mut params = params.clone();
                    params.insert(param.clone(), (pt.value, pt.path.clone()));
                    next.push((labels, params));
                }
            }
            grid = next;
        }
    }
    let mut designs = Vec::with_capacity(grid.len());
    let mut seen = std::collections::BTreeSet::new();
    for (labels, params) in grid {
        let mut design = base.design;
        for (param, (value, vpath)) in &params {
            let unit = schema::unit("flywheel", param);
            doc.quantity(&Value::from(*value), vpath, flywheel_rule(param), unit)?;
            design.set(param, *value).map_err(|e| doc.design_error(e, |_| vpath.clone()))?;
        }
        let warnings = doc.check_design(&design, |field| match params.get(field) {
            Some((_, vpath)) => vpath.clone(),
            None => p(&["flywheel"]),
        })?;
        let label = if labels.is_empty() {
            base.preset.map_or_else(|| "flywheel".to_string(), str::to_string)
        } else {
            labels.join(", ")
        };
        // Two values that print alike (1000 and 1000.00001) would draw two curves under one
        // legend entry and one series label; the value that repeats a label is the one named.
        if !seen.insert(label.clone()) {
            let last = params.values().last().map_or_else(|| p(&["vary"]), |(_, vpath)| vpath.clone());
            return Err(doc.error(
                &last,
                false,
                format!("two designs would both be labelled \"{label}\"; give the values distinct labels"),
            ));
        }
        let parameters = params.into_iter().map(|(k, (v, _))| (k, v)).collect();
        designs.push(Design { label, parameters, design, warnings });
    }
    if designs.len() == 1 && designs[0].parameters.is_empty() {
        designs[0].warnings = base_warnings;
    }
    Ok(InertanceSweep {
        flywheel: base.design,
        flywheel_preset: base.preset.map(str::to_string),
        omega,
        vary,
        designs,
    })
}

impl super::StudyKind for InertanceSweep {
    /// One task per design: its whole omega sweep.
    fn tasks(&self) -> Vec<Planned> {
        let planned = |(i, d): (usize, &Design)| Planned {
            label: d.label.clone(),
            series: i,
            kind: crate::compute::INERTANCE_SWEEP,
            input: TaskInput::Sweep { design: d.design, omega: self.omega.clone() },
        };
        self.designs.iter().enumerate().map(planned).collect()
    }

    /// A series per design; the tidy table has a row per design and speed.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        _source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let vary: serde_json::Map<String, serde_json::Value> =
            self.vary.iter().map(|(k, v)| (k.clone(), serde_json::json!(v))).collect();
        let inputs = serde_json::json!({
            "flywheel": self.flywheel,
            "flywheel_preset": self.flywheel_preset,
            "omega": self.omega,
            "vary": vary,
        });
        let series = self
            .designs
            .iter()
            .zip(tasks)
            .map(|(d, t)| {
                Ok(Series {
                    label: d.label.clone(),
                    configuration: d.label.clone(),
                    parameters: d.parameters.clone(),
                    keys: vec![t.key.clone()],
                    warnings: d.warnings.clone(),
                    frame: frame(t)?,
                    source: None,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let mut tidy = Tidy::default();
        let varied: Vec<&str> = self.vary.iter().map(|(p, _)| p.as_str()).collect();
        for p in &varied {
            tidy.declare(&format!("flywheel.{p}"));
        }
        let names = crate::compute::SWEEP_COLUMNS;
        for s in &series {
            let columns: Vec<Vec<f64>> =
                names.iter().map(|c| column(&s.frame, c)).collect::<Result<_, _>>()?;
            for i in 0..columns[0].len() {
                let row = tidy.row(&s.configuration);
                for p in &varied {
                    tidy.set(row, &format!("flywheel.{p}"), s.parameters.get(*p).copied());
                }
                for (name, values) in names.iter().zip(&columns) {
                    tidy.set(row, name, Some(values[i]));
                }
            }
        }
        Ok(Assembled {
            inputs,
            series,
            summary: tidy.finish(name)?,
            varied: Vec::new(),
            views: vec![crate::report::views::inertance_curves::InertanceCurves {
                base: match &self.flywheel_preset {
                    Some(p) => format!("{} flywheel", crate::spec::preset_title(p)),
                    None => "Flywheel".into(),
                },
            }
            .into()],
            companions: Vec::new(),
        })
    }
}
