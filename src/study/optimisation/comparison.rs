//! Comparisons in one spec: an optimisation of several `configurations:`, or of several
//! objectives at each `for_each` value, each configuration and objective optimised alike, and
//! with `compare_to:` each optimum's improvement over the reference configuration's at the
//! same value. Smith & Wang's optimal J1 and J3 of three layouts against static stiffness, and
//! their improvement over the conventional suspension (Smith & Wang 2004, Figs 4-6), from one
//! spec.
//!
//! Each configuration and objective is a part: the optimisation a spec of that one
//! `configuration` and that one objective would be ([`super::parse_one`]), driven as that study
//! is, so its candidates are the same tasks under the same cache keys (a key is the task's
//! inputs, not its study or labels). What the comparison adds is data: one table of every
//! part's optima with the columns `configuration`, `objective` and `<objective>.improvement`
//! (in %, positive: better than the reference), which the `optima_compared` view draws.
//!
//! Without `for_each`, each configuration's Pareto front of the (two) objectives is a part,
//! searched as a study of that configuration alone would search it; the results stack the
//! fronts (and every evaluation, and each hypervolume history) with each row's
//! `configuration`, and the `fronts_compared` view sets the fronts side by side, drawing a
//! conclusion only between those that converged.

use super::{parse_one, OptimisationStudy, Part, ALL_EVALUATIONS, HYPERVOLUME, OPTIMA};
use crate::plan::Task;
use crate::results::Series;
use crate::results::PARETO_SET;
use crate::results::{improvement_column, OBJECTIVE};
use crate::spec::{join, p, unknown, Doc, Presets, SpecError};
use crate::study::{quarter_car, Assembled, Planned, SearchSize, StudyKind};
use polars::prelude::{Column, DataFrame, DataType};
use serde_json::{json, Map, Value as Json};
use serde_yaml::Value;
use std::collections::BTreeMap;

/// Several configurations or objectives, each optimised alike.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// One per objective and configuration, objective by objective, each in spec order.
    pub parts: Vec<OptimisationStudy>,
    /// The configurations' labels, in spec order.
    pub labels: Vec<String>,
    /// `compare_to:`: the label of the configuration each optimum is measured against.
    pub compare_to: Option<String>,
}

/// A comparison: `configurations:` (a label to each configuration map, as a quarter-car
/// study's) or one `configuration:` with several objectives, with `for_each:`; `compare_to:`
/// one of the labels.
pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<Comparison, SpecError> {
    let cpath = p(&["configurations"]);
    let configurations = match (f.get("configuration"), f.get("configurations")) {
        (Some(_), Some(_)) => {
            return Err(doc.error(&cpath, true, "give `configuration` or `configurations`, not both"))
        }
        (Some(v), None) => {
            vec![quarter_car::configuration(doc, presets, "Optimised".into(), v, &p(&["configuration"]))?]
        }
        (None, Some(v)) => {
            let entries = doc.entries(v, &cpath, "a map of labelled configurations")?;
            if entries.is_empty() {
                return Err(doc.error(&cpath, false, "no configurations: give at least one"));
            }
            entries
                .into_iter()
                .map(|(label, v)| {
                    let at = join(&cpath, &label);
                    quarter_car::configuration(doc, presets, label, v, &at)
                })
                .collect::<Result<Vec<_>, _>>()?
        }
        (None, None) => return Err(doc.error(&[], false, "missing required key `configuration`")),
    };
    let labels: Vec<String> = configurations.iter().map(|c| c.label.clone()).collect();
    let objectives = match f.get("objectives") {
        Some(Value::Sequence(items)) if !items.is_empty() => items.len(),
        // Not a list: the part's parser says what is wrong with it.
        _ => 1,
    };
    let mut parts = Vec::with_capacity(objectives * configurations.len());
    if f.contains_key("for_each") {
        for objective in 0..objectives {
            for c in &configurations {
                parts.push(parse_one(doc, f, presets, c.clone(), Part::Objective(objective))?);
            }
        }
    } else {
        // Without `for_each`, the configurations are compared by their Pareto fronts.
        for c in &configurations {
            parts.push(parse_one(doc, f, presets, c.clone(), Part::Front)?);
        }
        if objectives != 2 || !matches!(parts[0].algorithm, super::Algorithm::Nsga2(_)) {
            return Err(doc.error(
                &cpath,
                true,
                "`configurations` are compared by their Pareto fronts of two objectives (NSGA-II), or by their optima at each value of `for_each`: give two `objectives`, or `for_each`",
            ));
        }
    }
    // A variable no configuration has is a mistake, as in a study of one.
    let vpath = p(&["variables"]);
    if let Some(v) = f.get("variables") {
        for (path, _) in doc.entries(v, &vpath, "a map of input paths to [lower, upper]")? {
            if !parts.iter().any(|part| part.variables.iter().any(|d| d.path == path)) {
                let message =
                    format!("`{path}` applies to none of the configurations ({})", labels.join(", "));
                return Err(doc.error(&join(&vpath, &path), true, message));
            }
        }
    }
    let compare_to = match f.get("compare_to") {
        None => None,
        Some(v) => {
            let at = p(&["compare_to"]);
            let label = doc.string(v, &at)?;
            if !labels.contains(&label) {
                let message = unknown("configuration", &label, labels.iter().map(String::as_str));
                return Err(doc.error(&at, false, message));
            }
            if labels.len() < 2 {
                return Err(doc.error(
                    &at,
                    false,
                    "`compare_to` needs another configuration to compare with it",
                ));
            }
            Some(label)
        }
    };
    Ok(Comparison { parts, labels, compare_to })
}

impl Comparison {
    /// Whether the parts are Pareto fronts (no `for_each`), one per configuration.
    pub fn fronts(&self) -> bool {
        self.parts[0].for_each.is_none()
    }

    /// The part of configuration `label` that minimises objective `metric`.
    fn part(&self, label: &str, metric: &str) -> Option<&OptimisationStudy> {
        self.parts.iter().find(|s| s.configuration.label == label && s.objectives[0].metric == metric)
    }

    /// The columns a table of the comparison starts with: the swept input, every variable (of
    /// any configuration), each objective and its improvement.
    fn leading_columns(&self) -> Vec<String> {
        let mut out: Vec<String> = self.parts[0].for_each.iter().map(|(path, _)| path.clone()).collect();
        for part in &self.parts {
            for v in &part.variables {
                if !out.contains(&v.path) {
                    out.push(v.path.clone());
                }
            }
        }
        for o in self.objectives() {
            out.push(o.metric.clone());
            if !self.fronts() {
                out.push(improvement_column(&o.metric));
            }
        }
        out
    }

    /// The objectives, each once, in spec order.
    fn objectives(&self) -> Vec<&super::Objective> {
        match self.fronts() {
            true => self.parts[0].objectives.iter().collect(),
            false => self.parts.iter().step_by(self.labels.len()).map(|s| &s.objectives[0]).collect(),
        }
    }

    /// Each optimum's improvement over the reference's at the same swept value, in % (positive:
    /// better): 100 (J_ref - J) / |J_ref| for a minimised objective, 100 (J - J_ref) / |J_ref|
    /// for a maximised one; none where either optimum does not meet the constraints or has no
    /// value. One value per row of `summary`, the part's optima.
    fn improvement(
        &self,
        part: &OptimisationStudy,
        summary: &DataFrame,
        reference: &DataFrame,
    ) -> Result<Vec<Option<f64>>, String> {
        let objective = &part.objectives[0];
        let swept = &part.for_each.as_ref().ok_or("a comparison sweeps `for_each`")?.0;
        let read = |frame: &DataFrame, name: &str| crate::results::column(frame, name);
        let optima = |frame: &DataFrame| -> Result<Vec<(f64, Option<f64>)>, String> {
            let (x, y) = (read(frame, swept)?, read(frame, &objective.metric)?);
            let feasible = read(frame, "feasible")?;
            Ok(x.into_iter()
                .zip(y.into_iter().zip(feasible).map(|(y, f)| Some(y).filter(|y| y.is_finite() && f == 1.0)))
                .collect())
        };
        let theirs = optima(reference)?;
        Ok(optima(summary)?
            .into_iter()
            .map(|(x, y)| {
                let r = theirs.iter().find(|(rx, _)| *rx == x).and_then(|(_, r)| *r).filter(|r| *r != 0.0)?;
                let gain = if objective.maximise { y? - r } else { r - y? };
                Some(100.0 * gain / r.abs())
            })
            .collect())
    }
}

impl StudyKind for Comparison {
    /// Per-point searches simulate no design for the report (`OptimisationStudy::tasks` is
    /// empty for them: no front, so no extremes or references). Each configuration's front
    /// has its designs simulated as a study of it alone has them (its extremes, knee and the
    /// references), each labelled `<configuration>: <its own label>`.
    fn tasks(&self) -> Vec<Planned> {
        let mut out: Vec<Planned> = Vec::new();
        for part in self.parts.iter().filter(|_| self.fronts()) {
            let start = out.len();
            out.extend(part.tasks().into_iter().map(|t| Planned {
                label: format!("{}: {}", part.configuration.label, t.label),
                series: start + t.series,
                ..t
            }));
        }
        out
    }

    /// One table of every part's optima, objective by objective and within each configuration
    /// by configuration: the columns of a study of one (`OptimisationStudy::assemble`), then
    /// `objective` and, with `compare_to`, `<objective>.improvement`; `results --all` every
    /// part's evaluations with their `configuration` and `objective`. The inputs are those of a
    /// study of one but for `configurations` (each one's network and variables), every
    /// objective, and `evaluations` and `failed` per configuration and objective.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        if self.fronts() {
            return self.assemble_fronts(name, tasks, frame, source);
        }
        let assembled: Vec<Assembled> = self
            .parts
            .iter()
            .map(|part| {
                part.assemble(name, tasks, frame, source)
                    .map_err(|e| format!("{}, {}: {e}", part.configuration.label, part.objectives[0].metric))
            })
            .collect::<Result<_, _>>()?;
        let mut optima = Vec::new();
        let mut evaluations = Vec::new();
        let mut warnings = Vec::new();
        for (part, a) in self.parts.iter().zip(&assembled) {
            let metric = &part.objectives[0].metric;
            let label = &part.configuration.label;
            let mut extra = Vec::new();
            if let Some(reference) = &self.compare_to {
                let at = self.part(reference, metric).ok_or("no reference part")?;
                let theirs = &assembled[self.parts.iter().position(|s| std::ptr::eq(s, at)).unwrap_or(0)];
                extra
                    .push((improvement_column(metric), self.improvement(part, &a.summary, &theirs.summary)?));
            }
            optima.push((a.summary.clone(), Some(metric.as_str()), extra));
            evaluations.push((series_of(a, ALL_EVALUATIONS)?.frame, Some(metric.as_str()), Vec::new()));
            let own = series_of(a, OPTIMA)?;
            warnings.extend(own.warnings.iter().map(|w| format!("{label}, {metric}: {w}")));
        }
        let summary = stacked(name, &self.leading_columns(), &optima)?;
        let series = vec![
            plain(OPTIMA, summary.clone(), warnings),
            plain(ALL_EVALUATIONS, stacked(name, &self.leading_columns(), &evaluations)?, Vec::new()),
            plain(HYPERVOLUME, series_of(&assembled[0], HYPERVOLUME)?.frame, Vec::new()),
        ];
        Ok(Assembled {
            inputs: self.inputs(&assembled),
            series,
            summary,
            varied: Vec::new(),
            views: vec![crate::report::views::optima_compared::OptimaCompared.into()],
            companions: Vec::new(),
        })
    }

    fn drive(&mut self, name: &str, batch: &mut crate::study::Batch<'_>) {
        // Each part as a study of its own would be, one after another; a part the cache does
        // not hold to its end (a read-only drive) stops there and the next one goes on, so
        // `plan` lists what each has.
        for part in &mut self.parts {
            part.drive(name, batch);
        }
    }

    fn search_size(&self, name: &str) -> Option<SearchSize> {
        let sizes: Vec<SearchSize> = self.parts.iter().filter_map(|s| s.search_size(name)).collect();
        let costliest = |s: &&SearchSize| crate::budget::cost(&s.like).seconds();
        let like = sizes.iter().max_by(|a, b| costliest(a).total_cmp(&costliest(b)))?.like.clone();
        Some(SearchSize {
            evaluations: sizes.iter().map(|s| s.evaluations).sum(),
            capped: sizes.iter().all(|s| s.capped),
            designs: sizes.iter().map(|s| s.designs).sum(),
            like,
        })
    }

    fn pending(&self) -> Option<(usize, usize)> {
        let each: Vec<(usize, usize)> = self
            .parts
            .iter()
            .map(|s| s.pending().unwrap_or((0, s.outcome.as_ref().map_or(0, |o| o.evaluated.len()))))
            .collect();
        let missing: usize = each.iter().map(|e| e.0).sum();
        (self.parts.iter().any(|s| s.pending().is_some())).then(|| (missing, each.iter().map(|e| e.1).sum()))
    }

    fn into_evaluation_tasks(self: Box<Self>) -> (Vec<Task>, Vec<Task>) {
        let (mut driven, mut pending) = (Vec::new(), Vec::new());
        for part in self.parts {
            let (d, p) = part.into_evaluation_tasks();
            driven.extend(d);
            pending.extend(p);
        }
        (driven, pending)
    }
}

impl Comparison {
    /// A comparison of fronts: every part's Pareto set stacked (the summary), every part's
    /// evaluations and hypervolume history stacked, each row with its `configuration`; then
    /// each part's simulated designs (`tasks`, in part order), a series each under its
    /// configuration.
    fn assemble_fronts(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let mut rest = tasks;
        let mut designs = Vec::new();
        let assembled: Vec<Assembled> = self
            .parts
            .iter()
            .map(|part| {
                let (own, after) = rest.split_at(part.tasks().len().min(rest.len()));
                rest = after;
                let a = part
                    .assemble(name, own, frame, source)
                    .map_err(|e| format!("{}: {e}", part.configuration.label))?;
                let simulated = a.series.iter().filter(|s| own.iter().any(|t| t.label == s.label));
                designs.extend(
                    simulated
                        .map(|s| Series { configuration: part.configuration.label.clone(), ..s.clone() }),
                );
                Ok(a)
            })
            .collect::<Result<_, String>>()?;
        let (mut fronts, mut evaluations, mut histories) = (Vec::new(), Vec::new(), Vec::new());
        let mut warnings = Vec::new();
        for (part, a) in self.parts.iter().zip(&assembled) {
            let label = &part.configuration.label;
            let own = series_of(a, PARETO_SET)?;
            warnings.extend(own.warnings.iter().map(|w| format!("{label}: {w}")));
            fronts.push((own.frame, None, Vec::new()));
            evaluations.push((series_of(a, ALL_EVALUATIONS)?.frame, None, Vec::new()));
            let mut history = series_of(a, HYPERVOLUME)?.frame;
            let labels = Column::new("configuration".into(), vec![label.clone(); history.height()]);
            history.with_column(labels).map_err(|e| e.to_string())?;
            histories.push((history, None, Vec::new()));
        }
        let lead = self.leading_columns();
        let summary = stacked(name, &lead, &fronts)?;
        let series = vec![
            plain(PARETO_SET, summary.clone(), warnings),
            plain(ALL_EVALUATIONS, stacked(name, &lead, &evaluations)?, Vec::new()),
            plain(HYPERVOLUME, stacked(name, &["generation".to_string()], &histories)?, Vec::new()),
        ]
        .into_iter()
        .chain(designs)
        .collect();
        Ok(Assembled {
            inputs: self.inputs(&assembled),
            series,
            summary,
            varied: Vec::new(),
            views: vec![crate::report::views::fronts_compared::FrontsCompared.into()],
            companions: Vec::new(),
        })
    }

    /// The resolved inputs: the first part's (the inputs every part shares) with the
    /// configurations, objectives, variables, evaluations and failures of all.
    fn inputs(&self, assembled: &[Assembled]) -> Json {
        let mut inputs = assembled[0].inputs.clone();
        let Some(map) = inputs.as_object_mut() else { return inputs };
        map.remove("configuration");
        let mut configurations = Map::new();
        let mut variables = Map::new();
        let mut units = Map::new();
        let mut evaluations = Map::new();
        let mut failed = Map::new();
        let mut convergence = Map::new();
        for (part, a) in self.parts.iter().zip(assembled) {
            let label = &part.configuration.label;
            let metric = &part.objectives[0].metric;
            let mut own = a.inputs["configuration"].clone();
            own["variables"] = part.variables.iter().map(|v| Json::from(v.path.clone())).collect();
            // The search's settings are sized from the variables (a population per variable).
            own["algorithm"] = a.inputs["algorithm"].clone();
            configurations.insert(label.clone(), own);
            if let Some(v) = a.inputs["variables"].as_object() {
                variables.extend(v.clone());
            }
            if let Some(u) = a.inputs.get("units").and_then(Json::as_object) {
                units.extend(u.clone());
            }
            let fronts = self.fronts();
            let per = |m: &mut Map<String, Json>, v: Json| {
                let entry = m.entry(label.clone()).or_insert_with(|| json!({}));
                match fronts {
                    true => *entry = v,
                    false => entry[metric.as_str()] = v,
                }
            };
            if let Some(c) = a.inputs.get("convergence") {
                convergence.insert(label.clone(), c.clone());
            }
            per(&mut evaluations, a.inputs["evaluations"].clone());
            if a.inputs["failed"].as_object().is_some_and(|f| !f.is_empty()) {
                per(&mut failed, a.inputs["failed"].clone());
            }
        }
        // The vehicle's spring and damper are unused only if no configuration uses them.
        let mut unused: Option<Map<String, Json>> = None;
        let mut every = true;
        for a in assembled {
            match a.inputs.get("unused").and_then(Json::as_object) {
                None => every = false,
                Some(own) => {
                    unused = Some(match unused.take() {
                        None => own.clone(),
                        Some(shared) => shared.into_iter().filter(|(k, _)| own.contains_key(k)).collect(),
                    })
                }
            }
        }
        map.remove("unused");
        if let Some(unused) = unused.filter(|u| every && !u.is_empty()) {
            map.insert("unused".into(), unused.into());
        }
        // Settings the configurations differ in (a population sized from their variables)
        // as a value per configuration.
        if let Some(Json::Object(algorithm)) = map.get_mut("algorithm") {
            for settings in algorithm.values_mut().filter_map(Json::as_object_mut) {
                for (key, value) in settings.iter_mut() {
                    let each: Map<String, Json> = configurations
                        .iter()
                        .map(|(label, c)| {
                            let own = c["algorithm"].as_object().and_then(|a| a.values().next());
                            (label.clone(), own.and_then(|s| s.get(key)).cloned().unwrap_or(Json::Null))
                        })
                        .collect();
                    if each.values().any(|v| v != value) {
                        *value = each.into();
                    }
                }
            }
        }
        map.insert("configurations".into(), configurations.into());
        map.insert(
            "objectives".into(),
            self.objectives()
                .into_iter()
                .map(|o| {
                    Json::from(format!("{} {}", if o.maximise { "maximise" } else { "minimise" }, o.metric))
                })
                .collect(),
        );
        map.insert("variables".into(), variables.into());
        if !units.is_empty() {
            map.insert("units".into(), units.into());
        }
        map.insert("evaluations".into(), evaluations.into());
        // Each front's own search, by configuration (`fronts_compared` reads each one's).
        if map.remove("convergence").is_some() {
            map.insert("convergence".into(), convergence.into());
        }
        map.insert("failed".into(), failed.into());
        if let Some(reference) = &self.compare_to {
            map.insert("compare_to".into(), reference.clone().into());
        }
        inputs
    }
}

/// A part's series of `label`.
fn series_of(a: &Assembled, label: &str) -> Result<Series, String> {
    a.series.iter().find(|s| s.label == label).cloned().ok_or_else(|| format!("no `{label}` series"))
}

/// A table of the comparison as a series of its own.
fn plain(label: &str, frame: DataFrame, warnings: Vec<String>) -> Series {
    Series {
        label: label.to_string(),
        configuration: label.to_string(),
        parameters: BTreeMap::new(),
        keys: Vec::new(),
        warnings,
        frame,
        source: None,
    }
}

/// The rows of `tables` one after another, each table's with its objective (when the tables
/// have one each) and its extra columns: `study`, `configuration`, `objective`, the columns
/// of `lead`, then every other number column in the order first met; null where a table has
/// none.
#[allow(clippy::type_complexity)]
fn stacked(
    name: &str,
    lead: &[String],
    tables: &[(DataFrame, Option<&str>, Vec<(String, Vec<Option<f64>>)>)],
) -> Result<DataFrame, String> {
    let mut names: Vec<String> = lead.to_vec();
    for (frame, _, extra) in tables {
        let own = frame.get_column_names().into_iter().map(|n| n.to_string());
        for n in own.chain(extra.iter().map(|(n, _)| n.clone())) {
            if !["study", "configuration"].contains(&n.as_str()) && !names.contains(&n) {
                names.push(n);
            }
        }
    }
    // A leading column no table has is left out.
    names.retain(|n| {
        tables.iter().any(|(f, _, extra)| f.column(n).is_ok() || extra.iter().any(|(e, _)| e == n))
    });
    let height: usize = tables.iter().map(|(f, _, _)| f.height()).sum();
    let mut configuration = Vec::with_capacity(height);
    let mut objective = Vec::with_capacity(height);
    for (frame, metric, _) in tables {
        let labels = frame.column("configuration").map_err(|e| e.to_string())?;
        let labels = labels.str().map_err(|e| e.to_string())?;
        configuration.extend(labels.iter().map(|l| l.unwrap_or("").to_string()));
        if let Some(metric) = metric {
            objective.extend(std::iter::repeat_n(metric.to_string(), frame.height()));
        }
    }
    let mut columns = vec![
        Column::new("study".into(), vec![name.to_string(); height]),
        Column::new("configuration".into(), configuration),
    ];
    if tables.iter().all(|(_, metric, _)| metric.is_some()) {
        columns.push(Column::new(OBJECTIVE.into(), objective));
    }
    for n in &names {
        let mut values: Vec<Option<f64>> = Vec::with_capacity(height);
        for (frame, _, extra) in tables {
            if let Some((_, v)) = extra.iter().find(|(e, _)| e == n) {
                values.extend(v.iter().copied());
            } else if let Ok(c) = frame.column(n) {
                let c = c.cast(&DataType::Float64).map_err(|e| e.to_string())?;
                values.extend(c.f64().map_err(|e| e.to_string())?.iter());
            } else {
                values.extend(std::iter::repeat_n(None, frame.height()));
            }
        }
        columns.push(Column::new(n.as_str().into(), values));
    }
    DataFrame::new(height, columns).map_err(|e| e.to_string())
}
