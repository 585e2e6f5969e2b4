//! `study: optimisation`: the best designs over a box of inputs. Multi-objective, by NSGA-II
//! (`crate::optimise::nsga2`): the Pareto set of the objectives under the constraints. Or, with
//! `for_each:` an input swept outside, one objective minimised at each of its values by a
//! global search (`crate::optimise::global`; the pattern search of `crate::optimise::bounded`
//! on request), each optimum with what backs it (converged, starts agreed, on a bound):
//! Smith & Wang's optimal-J against static stiffness curves.
//!
//! Every candidate is a task of its own (`crate::compute::EVALUATION`: a simulation reduced to every
//! summary metric), keyed by its inputs like any simulation, so a rerun, an interrupted run or
//! another study that meets the same candidate reads it from the cache. The driver ([`drive`])
//! is iterative (generation g + 1 is bred from g's results), so the study's tasks are known only
//! once it has been driven: `run` drives it computing each generation as one batch; `plan`,
//! `results` and `cache gc` drive it reading the cache only, as far as it goes. The same seed
//! draws the same candidates, and a cached result is the computed one to the bit, so the whole
//! run replays identically.
//!
//! Objectives and constraints on the linear model's measures (`h2.J1`, `h2.J3`, `h2.J5` and,
//! on an ISO 8608 road, `random.*`) make each candidate a `crate::compute::LINEAR_EVALUATION` instead:
//! no time simulation. One study uses one kind or the other.
//!
//! [`drive`]: OptimisationStudy::drive

use super::quarter_car::{self, Configuration};
use super::{group, Assembled, Failure, Planned, Tidy};
use crate::compute::{TaskInput, LINEAR_COLUMNS};
use crate::format::thousands;
use crate::model::flywheel::{FlywheelDesign, GeometryWarning};
use crate::model::linear::{LinearMeasures, RandomRoadAt};
use crate::model::quarter_car::{Inerter, Simulation};
use crate::model::road::Profile;
use crate::model::strut::Suspension;
use crate::optimise::global::{self, Scale};
use crate::optimise::{bounded, hypervolume::hypervolume, nsga2, Evaluation, Variable};
use crate::plan::Task;
use crate::report::views::{front::Front, fronts_compared::FrontsCompared, optima::Optima};
use crate::results::Series;
use crate::spec::schema::{k, Key, NUM, REQ};
use crate::spec::{describe, format_value, join, p, unknown, Doc, Presets, SimSettings, SpecError};
use polars::prelude::DataFrame;
use serde_yaml::Value;
use std::collections::BTreeMap;

pub mod comparison;

/// The keys of this kind's specs and of the maps only it reads (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("optimisation", "vehicle", "preset name or vehicle map", "-", "table3"),
    k("optimisation", "road", "road map", "-", "step of 0.1 m"),
    k("optimisation", "duration", NUM, "s", "5"),
    k("optimisation", "sample_rate", NUM, "Hz", "1000"),
    k("optimisation", "solver", "solver map", "-", "solver defaults"),
    k("optimisation", "configuration", "configuration map", "-", "required (or `configurations`)"),
    k("optimisation", "configurations", "map: label to configuration map", "-", "none (one `configuration`)"),
    k("optimisation", "compare_to", "a label of `configurations`", "-", "none"),
    k("optimisation", "variables", "map: input path to [lower, upper] or design_variable map", "-", REQ),
    k("optimisation", "objectives", "list of `minimise <metric>` or `maximise <metric>`", "-", REQ),
    k(
        "optimisation",
        "constraints",
        "list of `<metric> <= <number>`, `<metric> >= <number>` (SI) or `flywheel buildable`",
        "-",
        "none",
    ),
    k("optimisation", "algorithm", "algorithm map", "-", "nsga2 (global_search with for_each)"),
    k("optimisation", "kappa", NUM, "m^3/cycle", "5e-7"),
    k("optimisation", "speed", NUM, "m/s", "25"),
    k("optimisation", "for_each", "map: one input path to values", "-", "none (one optimisation)"),
    k("algorithm", "nsga2", "nsga2 map", "-", ONE_ALGORITHM),
    k("algorithm", "global_search", "global_search map", "-", ONE_ALGORITHM),
    k("algorithm", "pattern_search", "pattern_search map", "-", ONE_ALGORITHM),
    k("nsga2", "population", "whole number >= 4", "-", "10 per variable, >= 40, a multiple of 4"),
    k("nsga2", "generations", "whole number (the cap)", "-", "200"),
    k("nsga2", "seed", "whole number", "-", "1"),
    k("nsga2", "hypervolume_tolerance", "number > 0", "-", "0.001"),
    k("nsga2", "window", "whole number >= 1", "generations", "10"),
    k("design_variable", "bounds", "[lower, upper]", "-", REQ),
    k("design_variable", "scale", "`log` or `linear`", "-", "log past a decade"),
    k("global_search", "population", "whole number >= 5", "-", "15 per variable, at least 20"),
    k("global_search", "max_generations", "whole number", "-", "1000"),
    k("global_search", "tolerance", NUM, "relative", "1e-6"),
    k("global_search", "starts", "whole number >= 1", "-", "4"),
    k("global_search", "seed", "whole number", "-", "1"),
    k("pattern_search", "initial_step", NUM, "fraction of range", "0.25"),
    k("pattern_search", "tolerance", NUM, "fraction of range", "0.001"),
    k("pattern_search", "max_iterations", "whole number", "-", "200"),
];

const ONE_ALGORITHM: &str = "one of nsga2, global_search, pattern_search";

/// The `optimisation` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "optimisation",
    keys: KEYS,
    parse: |doc, fields, presets, _paper| parse(doc, fields, presets),
};

impl super::StudyKind for OptimisationStudy {
    /// The full simulations of the report's designs (none until the study is driven).
    fn tasks(&self) -> Vec<Planned> {
        let Some(o) = self.outcome.as_ref().filter(|o| o.finished) else { return Vec::new() };
        o.companions
            .iter()
            .enumerate()
            .map(|(i, (label, sim))| Planned {
                label: label.clone(),
                series: i,
                kind: crate::compute::SIMULATION,
                input: TaskInput::Simulation(sim.clone()),
            })
            .chain(self.linear_references(&o.companions))
            .collect()
    }

    /// `results`: the final Pareto set (or each value's optimum), one row per design; the
    /// series: that table, every evaluation (`results --all`), the hypervolume per generation
    /// and the full simulations of the report's designs.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let o = self
            .outcome
            .as_ref()
            .filter(|o| o.finished)
            .ok_or("the optimisation has not been run to its end (`inerterlab run`)")?;
        let mut inputs = quarter_car::settings_json(&self.sim);
        inputs["configuration"] = match &self.configuration.strut {
            Some(s) => serde_json::json!({ "strut": s.to_string() }),
            None => serde_json::json!({ "inerter": self.configuration.inerter }),
        };
        // On the linear model with no design simulated in time (a one-objective search keeps
        // none), the time settings are unused, and the road too unless a random.* measure
        // reads it: listed as unused, not as inputs.
        let mut unused: Vec<(&str, &str)> = Vec::new();
        if self.linear.is_some() && o.companions.is_empty() {
            for key in ["duration", "sample_rate", "solver"] {
                inputs.as_object_mut().map(|m| m.remove(key));
            }
            let why = "the linear model's measures need no time simulation";
            unused.extend([("duration", why), ("sample_rate", why), ("solver", why)]);
            if !self.metrics_used().any(|m| m.starts_with("random.")) {
                inputs.as_object_mut().map(|m| m.remove("road"));
                unused.push((
                    "road",
                    "the H2 measures take white-noise road velocity (kappa, speed), not the road",
                ));
            }
        }
        if let Some(unused) = super::unused_inputs(self.configuration.strut.is_some(), &unused) {
            inputs["unused"] = unused;
        }
        // The white-noise road of the H2 measures, only where one of them is asked for: the
        // random.* measures use the study's own road.
        let h2 = self.metrics_used().any(|m| m.starts_with("h2."));
        if let Some(l) = self.linear.as_ref().filter(|_| h2) {
            inputs["kappa"] = l.kappa.into();
            inputs["speed"] = l.speed.into();
        }
        inputs["variables"] = self
            .variables
            .iter()
            .map(|v| (v.path.clone(), serde_json::json!([v.lower, v.upper])))
            .collect::<serde_json::Map<_, _>>()
            .into();
        inputs["objectives"] = self
            .objectives
            .iter()
            .map(|o| format!("{} {}", if o.maximise { "maximise" } else { "minimise" }, o.metric))
            .collect::<Vec<_>>()
            .into();
        inputs["constraints"] = self
            .constraints
            .iter()
            .map(|c| match c {
                Constraint::Bound { metric, at_most, value } => {
                    format!("{metric} {} {}", if *at_most { "<=" } else { ">=" }, format_value(*value))
                }
                Constraint::FlywheelBuildable => "flywheel buildable".into(),
            })
            .collect::<Vec<_>>()
            .into();
        inputs["algorithm"] = match &self.algorithm {
            Algorithm::Nsga2(s) => serde_json::json!({ "nsga2": {
                "population": s.population, "generations": s.generations, "seed": s.seed,
                "hypervolume_tolerance": s.stagnation.map(|t| t.tolerance),
                "window": s.stagnation.map(|t| t.window),
                "crossover_probability": s.crossover_probability, "crossover_eta": s.crossover_eta,
                "mutation_probability": s.mutation_probability.unwrap_or(1.0 / self.variables.len() as f64),
                "mutation_eta": s.mutation_eta } }),
            Algorithm::GlobalSearch(s) => serde_json::json!({ "global_search": {
                "population": s.population_for(self.variables.len()), "max_generations": s.max_generations,
                "tolerance": s.tolerance, "starts": s.starts, "seed": s.seed,
                "scales": self.variables.iter().map(|v| (v.path.clone(), v.scale.name().into()))
                    .collect::<serde_json::Map<_, _>>() } }),
            Algorithm::PatternSearch(s) => serde_json::json!({ "pattern_search": {
                "initial_step": s.initial_step, "tolerance": s.tolerance, "max_iterations": s.max_iterations } }),
        };
        if let Some((path, values)) = &self.for_each {
            let mut swept = serde_json::Map::new();
            swept.insert(path.clone(), serde_json::json!(values));
            inputs["for_each"] = swept.into();
        }
        let paths: Vec<&String> =
            self.variables.iter().map(|v| &v.path).chain(self.for_each.as_ref().map(|(p, _)| p)).collect();
        if let Some(units) = quarter_car::strut_units(paths, self.configuration.strut.as_ref()) {
            inputs["units"] = units;
        }
        inputs["evaluations"] = o.evaluated.len().into();
        let failed = failure_counts(&o.evaluated);
        if !o.evaluated.is_empty() && o.evaluated.iter().all(|e| e.task.is_none() || e.failure.is_some()) {
            return Err(self.every_candidate_failed(o));
        }
        inputs["failed"] = failed
            .iter()
            .map(|(f, n)| (f.word().to_string(), (*n).into()))
            .collect::<serde_json::Map<_, _>>()
            .into();
        let mut notices: Vec<String> = failed
            .iter()
            .map(|(f, n)| {
                format!(
                    "{} of {} candidates {} ({}): each is taken as infeasible and the search went on.",
                    thousands(*n),
                    thousands(o.evaluated.len()),
                    f.word(),
                    f.meaning()
                )
            })
            .collect();
        if let (Algorithm::Nsga2(s), Some(converged)) = (&self.algorithm, o.converged) {
            let run = o.hypervolume.len().saturating_sub(1);
            let gain = o.gains.last().copied().filter(|g| g.is_finite());
            inputs["convergence"] = serde_json::json!({
                "converged": converged,
                "generations": run,
                "generation_cap": s.generations,
                "hypervolume_gain": gain,
                "seeded": self.seeds().into_iter().map(|(n, _)| n).collect::<Vec<_>>(),
            });
            if !converged {
                let window = s.stagnation.map_or(0, |t| t.window);
                let tolerance = s.stagnation.map_or(0.0, |t| t.tolerance);
                notices.push(self.not_converged(o, run, window, tolerance, gain));
            }
        }
        let unusable = o.evaluated.iter().filter(|e| e.task.is_none()).count();
        if let Some(why) =
            o.evaluated.iter().find(|e| e.task.is_none()).and_then(|e| self.simulation(&e.x, e.point).err())
        {
            notices.push(format!(
                "{} of {} candidates cannot be simulated (the first: {why}): each is taken as infeasible and the search went on.",
                thousands(unusable),
                thousands(o.evaluated.len()),
            ));
        }
        notices.extend(self.buildable_decides(o));
        let best: Vec<&Evaluated> = o.best.iter().map(|&i| &o.evaluated[i]).collect();
        if !best.is_empty() && best.iter().all(|e| !e.evaluation.feasible()) {
            let least = best.iter().map(|e| e.evaluation.violation).fold(f64::INFINITY, f64::min);
            let what = if self.for_each.is_some() { "optima" } else { "Pareto set" };
            notices.push(format!(
                "Infeasible: no design the search evaluated meets the constraints; the designs listed are the least violating (total violation {} at best), not the {what}.",
                if least < f64::MAX { format_value(least) } else { "unmeasured".into() }
            ));
        } else {
            // A value whose best has no result had no candidate with one: it has no design to
            // show, least violating or not (and without constraints, nothing to violate).
            let no_result: Vec<&Evaluated> =
                best.iter().copied().filter(|e| e.evaluation.violation == f64::MAX).collect();
            let violating = best.iter().filter(|e| !e.evaluation.feasible()).count() - no_result.len();
            if violating > 0 {
                notices.push(format!(
                    "Infeasible: {violating} of the {} values have no design that meets the constraints; their rows are the least violating designs, marked `feasible` 0 with their violation.",
                    best.len()
                ));
            }
            notices.extend(no_result.iter().map(|e| self.no_result_at(o, e.point)));
        }
        let one_objective = !matches!(self.algorithm, Algorithm::Nsga2(_));
        let summary =
            self.table(name, &best, false, Some(&o.searched).filter(|_| one_objective).map(|s| &s[..]))?;
        let all: Vec<&Evaluated> = o.evaluated.iter().collect();
        let plain = |label: &str, frame: DataFrame| Series {
            label: label.to_string(),
            configuration: label.to_string(),
            parameters: BTreeMap::new(),
            keys: Vec::new(),
            warnings: Vec::new(),
            frame,
            source: None,
        };
        let generations: Vec<f64> = (0..o.hypervolume.len()).map(|g| g as f64).collect();
        let mut series = vec![
            Series {
                warnings: notices,
                ..plain(if self.for_each.is_some() { OPTIMA } else { PARETO_SET }, summary.clone())
            },
            plain(ALL_EVALUATIONS, self.table(name, &all, true, None)?),
            plain(
                HYPERVOLUME,
                crate::compute::frame_of(vec![
                    ("generation", generations),
                    ("hypervolume", o.hypervolume.clone()),
                ])?,
            ),
        ];
        for t in tasks {
            series.push(Series {
                label: t.label.clone(),
                configuration: t.label.clone(),
                parameters: BTreeMap::new(),
                keys: vec![t.key.clone()],
                warnings: Vec::new(),
                frame: frame(t)?,
                source: source(t),
            });
        }
        Ok(Assembled {
            inputs,
            series,
            summary,
            varied: Vec::new(),
            views: match self.for_each {
                Some(_) => vec![Optima.into()],
                None => vec![Front.into(), FrontsCompared.into()],
            },
            companions: Vec::new(),
        })
    }

    fn drive(&mut self, name: &str, batch: &mut super::Batch<'_>) {
        OptimisationStudy::drive(self, name, batch)
    }

    fn search_size(&self, name: &str) -> Option<super::SearchSize> {
        OptimisationStudy::search_size(self, name)
    }

    fn pending(&self) -> Option<(usize, usize)> {
        OptimisationStudy::pending(self)
    }

    fn into_evaluation_tasks(self: Box<Self>) -> (Vec<Task>, Vec<Task>) {
        OptimisationStudy::into_evaluation_tasks(*self)
    }
}

/// At most this many evaluations in one study (population x (generations + 1)).
pub const MAX_EVALUATIONS: usize = 1_000_000;

/// The paper's passive optimum (Table 6: 6 kg at c = 1500 N s/m), the reference beside a front.
pub const PASSIVE_OPTIMUM: f64 = 6.0;

pub use crate::results::{ALL_EVALUATIONS, HYPERVOLUME, LINEAR_REFERENCE, OPTIMA, PARETO_SET};

/// One decision variable: an input path and its bounds (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVariable {
    pub path: String,
    pub lower: f64,
    pub upper: f64,
    /// Whole numbers only (`slot_count`).
    pub integer: bool,
    /// How the global search samples it (`scale:`, else logarithmic past a decade).
    pub scale: Scale,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    /// A summary metric (`quantity::metric_names`).
    pub metric: String,
    pub maximise: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// `<metric> <= value` (`at_most`) or `>= value`, SI.
    Bound { metric: String, at_most: bool, value: f64 },
    /// No `GeometryWarning` of the flywheel: slots inside the rim, a slider inside its slot at
    /// the stop, slots not overlapping.
    FlywheelBuildable,
}

impl Constraint {
    /// Its column in `results`.
    pub fn column(&self) -> String {
        match self {
            Constraint::Bound { metric, .. } => metric.clone(),
            Constraint::FlywheelBuildable => "flywheel.buildable".into(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Algorithm {
    Nsga2(nsga2::Settings),
    /// The default with `for_each`: Sobol sample, differential evolution, polish.
    GlobalSearch(global::Settings),
    PatternSearch(bounded::Settings),
}

/// The linear model's settings of an optimisation on h2.* / random.* measures.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSettings {
    pub kappa: f64,
    pub speed: f64,
    pub road: Option<RandomRoadAt>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OptimisationStudy {
    pub sim: SimSettings,
    pub configuration: Configuration,
    pub variables: Vec<DesignVariable>,
    pub objectives: Vec<Objective>,
    pub constraints: Vec<Constraint>,
    pub algorithm: Algorithm,
    /// `for_each:`: the swept input and its values (per-point optima).
    pub for_each: Option<(String, Vec<f64>)>,
    /// Candidates evaluated on the linear model (objectives h2.*, random.*); `None`: by time
    /// simulation.
    pub linear: Option<LinearSettings>,
    /// What driving the study found; `None` until [`OptimisationStudy::drive`].
    pub outcome: Option<Outcome>,
}

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// NSGA-II generation (0: the initial population) or one-objective search round.
    pub generation: usize,
    /// Index into `for_each` values (0 without).
    pub point: usize,
    pub x: Vec<f64>,
    /// The candidate's task (kept, so `plan` and `gc` need not key it again); `None` for a
    /// design no equation can use (not simulated, infeasible).
    pub task: Option<Task>,
    pub label: String,
    /// Every summary metric in `quantity::metric_names` order (NaN when not simulated).
    pub metrics: Vec<f64>,
    /// Geometry warnings of the candidate's flywheel.
    pub warnings: usize,
    /// Why its model gave no result, if it gave none (the candidate is then infeasible).
    pub failure: Option<super::Failure>,
    pub evaluation: Evaluation,
}

/// A driven study.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub evaluated: Vec<Evaluated>,
    /// False when the cache ran out before the end (a read-only drive): `pending` is the first
    /// batch not cached.
    pub finished: bool,
    pub pending: Vec<Task>,
    /// Indices into `evaluated`: the final Pareto set (NSGA-II, sorted by the first objective)
    /// or each `for_each` value's optimum (one-objective searches), in value order.
    pub best: Vec<usize>,
    /// Per generation: hypervolume of the population's feasible front, objectives normalised
    /// to [0, 1] over every feasible evaluation, reference point 1.1 in each.
    pub hypervolume: Vec<f64>,
    /// Designs simulated in full for the report: (label, simulation).
    pub companions: Vec<(String, Simulation)>,
    /// Per `for_each` value (one-objective searches only): what backs its optimum.
    pub searched: Vec<Searched>,
    /// NSGA-II: whether the front stopped growing before the generation cap
    /// (`nsga2::History::converged`); `None` for the pattern search.
    pub converged: Option<bool>,
    /// NSGA-II, per generation: the relative hypervolume gain over the window before.
    pub gains: Vec<f64>,
}

/// What backs one per-point optimum: the `converged`, `starts`, `starts_agreed` and
/// `<variable>.on_bound` columns of `results`.
#[derive(Debug, Clone, PartialEq)]
pub struct Searched {
    pub converged: bool,
    pub starts: usize,
    pub starts_agreed: usize,
    /// Per variable.
    pub on_bound: Vec<bool>,
}

fn whole(doc: &Doc, v: &Value, path: &[String], min: f64) -> Result<u64, SpecError> {
    let x = doc.number(v, path)?;
    if x.fract() != 0.0 || x < min || x > 1e15 {
        return Err(doc.error(
            path,
            false,
            format!("must be a whole number >= {min}, got {}", format_value(x)),
        ));
    }
    Ok(x as u64)
}

/// A list value at `path`.
fn list<'v>(doc: &Doc, v: &'v Value, path: &[String], what: &str) -> Result<&'v [Value], SpecError> {
    match v {
        Value::Sequence(items) if !items.is_empty() => Ok(items),
        other => Err(doc.error(path, false, format!("expected a list of {what}, got {}", describe(other)))),
    }
}

fn metric_name(doc: &Doc, name: &str, path: &[String]) -> Result<String, SpecError> {
    let mut metrics = crate::quantity::metric_names();
    metrics.extend(LINEAR_COLUMNS.map(String::from));
    if metrics.iter().any(|m| m == name) {
        Ok(name.to_string())
    } else {
        Err(doc.error(path, false, unknown("metric", name, metrics.iter().map(String::as_str))))
    }
}

/// Whether `metric` is one of the linear model's measures (no time simulation).
fn is_linear(metric: &str) -> bool {
    LINEAR_COLUMNS.contains(&metric)
}

/// One optimisation of one `configuration`, or (`configurations:`, or several objectives with
/// `for_each`) a comparison of one per configuration and objective ([`comparison`]).
fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<Box<dyn super::StudyKind>, SpecError> {
    let several_objectives =
        f.get("objectives").is_some_and(|v| matches!(v, Value::Sequence(o) if o.len() > 1));
    if f.contains_key("configurations") || (f.contains_key("for_each") && several_objectives) {
        return Ok(Box::new(comparison::parse(doc, f, presets)?));
    }
    if f.contains_key("compare_to") {
        return Err(doc.error(
            &p(&["compare_to"]),
            true,
            "`compare_to` names one of several `configurations`, and this study has one `configuration`",
        ));
    }
    let cpath = p(&["configuration"]);
    let configuration = quarter_car::configuration(
        doc,
        presets,
        String::from("Optimised"),
        doc.required(f, "configuration")?,
        &cpath,
    )?;
    Ok(Box::new(parse_one(doc, f, presets, configuration, Part::Alone)?))
}

/// What of a spec one optimisation is: the whole study, or a part of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Part {
    /// A study of one `configuration`.
    Alone,
    /// A `for_each` comparison's part: one configuration minimising the spec's objective at
    /// this index.
    Objective(usize),
    /// A Pareto comparison's part: one configuration's front of every objective.
    Front,
}

/// The optimisation of `configuration` as `part` of the spec. In a comparison, the variables
/// that do not apply to the configuration are left out (another configuration has them)
/// instead of refused.
pub(crate) fn parse_one(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
    configuration: Configuration,
    part: Part,
) -> Result<OptimisationStudy, SpecError> {
    let compared = part != Part::Alone;
    let sim = doc.sim_settings(f, presets)?;
    let base = quarter_car::simulation_of(&sim, &configuration);
    let mut known = crate::inputs::simulation_paths();
    if let Some(s) = &configuration.strut {
        crate::spec::strut::add_paths(&mut known, s);
    }
    let applies = |doc: &Doc, path: &str, at: &[String]| -> Result<(), SpecError> {
        if !known.iter().any(|k| k == path) {
            return Err(doc.error(at, true, unknown("input path", path, known.iter().map(String::as_str))));
        }
        if crate::inputs::get(&base, path).is_none() {
            return Err(doc.error(
                at,
                true,
                format!("`{path}` does not apply to the configuration's inerter"),
            ));
        }
        Ok(())
    };
    let struts = [configuration.strut.as_ref()];
    let vpath = p(&["variables"]);
    let mut variables: Vec<DesignVariable> = Vec::new();
    for (path, v) in
        doc.entries(doc.required(f, "variables")?, &vpath, "a map of input paths to [lower, upper]")?
    {
        let at = join(&vpath, &path);
        if compared && applies(doc, &path, &at).is_err() {
            continue;
        }
        applies(doc, &path, &at)?;
        let earlier = crate::inputs::same_input(&struts, variables.iter().map(|v| v.path.as_str()), &path);
        if let Some(earlier) = earlier {
            return Err(doc.error(&at, true, crate::spec::same_input_twice(&path, earlier)));
        }
        // `[lower, upper]`, or `{ bounds: [lower, upper], scale: log | linear }`.
        let (bounds, bounds_at, scale) = match v {
            Value::Mapping(_) => {
                let vf = doc.strict_in(v, &at, "design variable", &group(KEYS, "design_variable"))?;
                let scale = match vf.get("scale") {
                    None => None,
                    Some(x) => match doc.string(x, &join(&at, "scale"))?.as_str() {
                        "log" => Some((Scale::Log, join(&at, "scale"))),
                        "linear" => Some((Scale::Linear, join(&at, "scale"))),
                        other => {
                            return Err(doc.error(
                                &join(&at, "scale"),
                                false,
                                format!("expected `log` or `linear`, got \"{other}\""),
                            ))
                        }
                    },
                };
                let bounds = vf
                    .get("bounds")
                    .copied()
                    .ok_or_else(|| doc.error(&at, false, "missing required key `bounds`"))?;
                (bounds, join(&at, "bounds"), scale)
            }
            other => (other, at.clone(), None),
        };
        let bounds = match bounds {
            Value::Sequence(b) if b.len() == 2 => b,
            other => {
                return Err(doc.error(
                    &bounds_at,
                    false,
                    format!("expected [lower, upper], got {}", describe(other)),
                ))
            }
        };
        let (rule, unit) = quarter_car::input_rule(&path, configuration.strut.as_ref());
        let lower = doc.quantity(&bounds[0], &join(&bounds_at, "0"), rule, unit)?;
        let upper = doc.quantity(&bounds[1], &join(&bounds_at, "1"), rule, unit)?;
        if lower >= upper {
            return Err(doc.error(
                &at,
                false,
                format!(
                    "lower bound {} must be below the upper {}",
                    format_value(lower),
                    format_value(upper)
                ),
            ));
        }
        if path.ends_with(".seed") {
            return Err(doc.error(
                &at,
                true,
                "a road's seed picks one random road, not a design: an optimum over seeds is the luckiest road. Sweep seeds with `for_each` instead",
            ));
        }
        let integer = path.ends_with("slot_count");
        if integer && lower.ceil() > upper.floor() {
            return Err(doc.error(&at, false, "no whole number between the bounds"));
        }
        let scale = match scale {
            Some((Scale::Log, at)) if lower <= 0.0 => {
                return Err(doc.error(
                    &at,
                    false,
                    format!("a log scale needs a positive lower bound, got {}", format_value(lower)),
                ))
            }
            Some((scale, _)) => scale,
            None => Scale::default_for(lower, upper),
        };
        variables.push(DesignVariable { path, lower, upper, integer, scale });
    }
    if variables.is_empty() && compared {
        let message = format!("no variable applies to configuration `{}`", configuration.label);
        return Err(doc.error(&vpath, false, message));
    }
    if variables.is_empty() {
        return Err(doc.error(&vpath, false, "no variables: give at least one input path"));
    }
    let opath = p(&["objectives"]);
    let mut objectives = Vec::new();
    for (i, item) in list(doc, doc.required(f, "objectives")?, &opath, "objectives")?.iter().enumerate() {
        let at = join(&opath, &i.to_string());
        let text = doc.string(item, &at)?;
        let (sense, name) = text.split_once(' ').unwrap_or(("", text.as_str()));
        let maximise = match sense {
            "minimise" | "minimize" => false,
            "maximise" | "maximize" => true,
            _ => {
                return Err(doc.error(
                    &at,
                    false,
                    format!("write `minimise <metric>` or `maximise <metric>`, got \"{text}\""),
                ))
            }
        };
        let metric = metric_name(doc, name.trim(), &at)?;
        if objectives.iter().any(|o: &Objective| o.metric == metric) {
            return Err(doc.error(&at, false, format!("`{metric}` is already an objective")));
        }
        objectives.push(Objective { metric, maximise });
    }
    // A comparison's part minimises one of them (each checked above, for every part alike).
    if let Part::Objective(i) = part {
        objectives = vec![objectives.swap_remove(i)];
    }
    let mut constraints = Vec::new();
    if let Some(v) = f.get("constraints") {
        let kpath = p(&["constraints"]);
        for (i, item) in list(doc, v, &kpath, "constraints")?.iter().enumerate() {
            let at = join(&kpath, &i.to_string());
            let text = doc.string(item, &at)?;
            let words: Vec<&str> = text.split_whitespace().collect();
            let constraint = match words[..] {
                ["flywheel", "buildable"] => {
                    if !matches!(configuration.inerter, Inerter::Variable { .. }) {
                        return Err(doc.error(&at, false, "`flywheel buildable` needs a variable inerter"));
                    }
                    Constraint::FlywheelBuildable
                }
                [name, op @ ("<=" | ">="), value] => {
                    let value = value
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| doc.error(&at, false, format!("`{value}` is not a number")))?;
                    Constraint::Bound { metric: metric_name(doc, name, &at)?, at_most: op == "<=", value }
                }
                _ => {
                    return Err(doc.error(
                        &at,
                        false,
                        format!("write `<metric> <= <number>`, `<metric> >= <number>` or `flywheel buildable`, got \"{text}\""),
                    ))
                }
            };
            constraints.push(constraint);
        }
    }
    let linear = linear_settings(doc, f, &sim, &configuration, &objectives, &constraints)?;
    let for_each = match f.get("for_each") {
        None => None,
        Some(v) => {
            let fpath = p(&["for_each"]);
            let entries = doc.entries(v, &fpath, "a map of one input path to values")?;
            let [(path, values)] = &entries[..] else {
                return Err(doc.error(&fpath, false, "give exactly one input path to sweep"));
            };
            let at = join(&fpath, path);
            applies(doc, path, &at)?;
            if let Some(earlier) =
                crate::inputs::same_input(&struts, variables.iter().map(|v| v.path.as_str()), path)
            {
                return Err(doc.error(&at, true, format!("`{path}` is also a variable (`{earlier}`)")));
            }
            let (rule, unit) = quarter_car::input_rule(path, configuration.strut.as_ref());
            let points = doc.points(values, &at, unit)?;
            for pt in &points {
                doc.quantity(&Value::from(pt.value), &pt.path, rule, unit)?;
            }
            Some((path.clone(), points.iter().map(|pt| pt.value).collect::<Vec<f64>>()))
        }
    };
    let apath = p(&["algorithm"]);
    let algorithm = match f.get("algorithm") {
        None if for_each.is_some() => Algorithm::GlobalSearch(global::Settings::default()),
        None => Algorithm::Nsga2(nsga2::Settings::sized(variables.len(), 1)),
        Some(v) => {
            let af = doc.strict_in(v, &apath, "algorithm", &group(KEYS, "algorithm"))?;
            if af.len() != 1 {
                return Err(doc.error(
                    &apath,
                    false,
                    "give exactly one of `nsga2`, `global_search`, `pattern_search`",
                ));
            }
            if let Some(nv) = af.get("nsga2") {
                let npath = join(&apath, "nsga2");
                let nf = doc.strict_in(nv, &npath, "nsga2", &group(KEYS, "nsga2"))?;
                let get = |key: &str, default: u64, min: f64| match nf.get(key) {
                    Some(x) => whole(doc, x, &join(&npath, key), min),
                    None => Ok(default),
                };
                let sized = nsga2::Settings::sized(variables.len(), get("seed", 1, 0.0)?);
                let window = get("window", nsga2::DEFAULT_WINDOW as u64, 1.0)? as usize;
                let tolerance = match nf.get("hypervolume_tolerance") {
                    None => nsga2::DEFAULT_TOLERANCE,
                    Some(x) => {
                        let at = join(&npath, "hypervolume_tolerance");
                        let x = doc.number(x, &at)?;
                        if !(x > 0.0 && x < 1.0) {
                            return Err(doc.error(
                                &at,
                                false,
                                format!("must be a relative gain in (0, 1), got {}", format_value(x)),
                            ));
                        }
                        x
                    }
                };
                let settings = nsga2::Settings {
                    population: get("population", sized.population as u64, 4.0)? as usize,
                    generations: get("generations", sized.generations as u64, 0.0)? as usize,
                    stagnation: Some(nsga2::Stagnation { tolerance, window }),
                    ..sized
                };
                let total = settings.population.saturating_mul(settings.generations + 1);
                if total > MAX_EVALUATIONS {
                    return Err(doc.error(
                        &npath,
                        false,
                        crate::spec::too_many("evaluations", total, MAX_EVALUATIONS),
                    ));
                }
                if for_each.is_some() {
                    return Err(doc.error(
                        &npath,
                        true,
                        "`for_each` optimises one objective per value: use `global_search` (the default) or `pattern_search`",
                    ));
                }
                Algorithm::Nsga2(settings)
            } else if let Some(gv) = af.get("global_search") {
                let gpath = join(&apath, "global_search");
                let gf = doc.strict_in(gv, &gpath, "global_search", &group(KEYS, "global_search"))?;
                let get = |key: &str, min: f64| {
                    gf.get(key).map(|x| whole(doc, x, &join(&gpath, key), min)).transpose()
                };
                let mut settings = global::Settings::default();
                settings.population = get("population", 5.0)?.map(|n| n as usize);
                settings.max_generations =
                    get("max_generations", 0.0)?.map_or(settings.max_generations, |n| n as usize);
                settings.starts = get("starts", 1.0)?.map_or(settings.starts, |n| n as usize);
                settings.seed = get("seed", 0.0)?.map_or(settings.seed, |n| n);
                if let Some(x) = gf.get("tolerance") {
                    let tpath = join(&gpath, "tolerance");
                    let x = doc.number(x, &tpath)?;
                    if !(x > 0.0 && x < 1.0) {
                        return Err(doc.error(
                            &tpath,
                            false,
                            format!("must be in (0, 1), got {}", format_value(x)),
                        ));
                    }
                    settings.tolerance = x;
                }
                let problems = for_each.as_ref().map_or(1, |(_, v)| v.len());
                let size = settings.population_for(variables.len()).max(5);
                let total = problems.saturating_mul(size).saturating_mul(settings.max_generations + 1);
                if total > MAX_EVALUATIONS {
                    return Err(doc.error(
                        &gpath,
                        false,
                        crate::spec::too_many("evaluations", total, MAX_EVALUATIONS),
                    ));
                }
                if objectives.len() != 1 {
                    return Err(doc.error(
                        &gpath,
                        true,
                        "the global search minimises one objective: give exactly one",
                    ));
                }
                Algorithm::GlobalSearch(settings)
            } else {
                let spath = join(&apath, "pattern_search");
                let sv = af.get("pattern_search").copied().unwrap_or(&Value::Null);
                let sf = doc.strict_in(sv, &spath, "pattern_search", &group(KEYS, "pattern_search"))?;
                let mut settings = bounded::Settings::default();
                for (key, slot) in
                    [("initial_step", &mut settings.initial_step), ("tolerance", &mut settings.tolerance)]
                {
                    if let Some(x) = sf.get(key) {
                        let kpath = join(&spath, key);
                        let x = doc.number(x, &kpath)?;
                        if !(x > 0.0 && x <= 1.0) {
                            return Err(doc.error(
                                &kpath,
                                false,
                                format!("must be a fraction of the range in (0, 1], got {}", format_value(x)),
                            ));
                        }
                        *slot = x;
                    }
                }
                if let Some(x) = sf.get("max_iterations") {
                    settings.max_iterations = whole(doc, x, &join(&spath, "max_iterations"), 1.0)? as usize;
                }
                if objectives.len() != 1 {
                    return Err(doc.error(
                        &spath,
                        true,
                        "the pattern search minimises one objective: give exactly one",
                    ));
                }
                Algorithm::PatternSearch(settings)
            }
        }
    };
    if for_each.is_some() && objectives.len() != 1 {
        return Err(doc.error(
            &opath,
            false,
            "`for_each` minimises one objective at each value: give exactly one",
        ));
    }
    check_reachable(doc, f, &base, &variables)?;
    let mut study = OptimisationStudy {
        sim,
        configuration,
        variables,
        objectives,
        constraints,
        algorithm,
        for_each,
        linear,
        outcome: None,
    };
    let seeds: Vec<Vec<f64>> = study.seeds().into_iter().map(|(_, x)| x).collect();
    if let Algorithm::Nsga2(settings) = &mut study.algorithm {
        settings.seeds = seeds;
    }
    Ok(study)
}

/// How the candidates are evaluated on the linear model, when every objective and bound is a
/// linear measure: H2 at `kappa`, `speed`, and the `random.*` ones on the study's ISO road.
fn linear_settings(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    sim: &SimSettings,
    configuration: &Configuration,
    objectives: &[Objective],
    constraints: &[Constraint],
) -> Result<Option<LinearSettings>, SpecError> {
    let mut named: Vec<(&str, Vec<String>)> = objectives
        .iter()
        .enumerate()
        .map(|(i, o)| (o.metric.as_str(), p(&["objectives", &i.to_string()])))
        .collect();
    for (i, c) in constraints.iter().enumerate() {
        if let Constraint::Bound { metric, .. } = c {
            named.push((metric.as_str(), p(&["constraints", &i.to_string()])));
        }
    }
    let linear: Vec<&(&str, Vec<String>)> = named.iter().filter(|(m, _)| is_linear(m)).collect();
    let Some((first, at)) = linear.first().map(|x| (x.0, x.1.clone())) else {
        for key in ["kappa", "speed"] {
            if f.contains_key(key) {
                return Err(doc.error(
                    &p(&[key]),
                    true,
                    format!(
                        "`{key}` applies to the h2.* measures only, and no objective or constraint names one"
                    ),
                ));
            }
        }
        return Ok(None);
    };
    if let Some((time, at)) = named.iter().find(|(m, _)| !is_linear(m)) {
        let message = format!("`{time}` needs a time simulation and `{first}` the linear model: one optimisation uses one or the other (the linear model's measures are h2.* and random.*)");
        return Err(doc.error(at, false, message));
    }
    if constraints.contains(&Constraint::FlywheelBuildable)
        || matches!(configuration.inerter, Inerter::Variable { .. })
        || configuration.strut.as_ref().is_some_and(|s| s.has_variable_inerter())
    {
        return Err(doc.error(
            &at,
            false,
            format!("`{first}` is a measure of the linear model, and the variable inerter is not linear"),
        ));
    }
    let (kappa, speed) = super::frequency_response::h2_road(doc, f)?;
    let road = if linear.iter().any(|(m, _)| m.starts_with("random.")) {
        match (&sim.road.profile, sim.road.speed) {
            (Profile::Iso8608(r), Some(v)) => Some(RandomRoadAt { speed: v, iso8608: r.clone() }),
            _ => {
                let message = format!("`{first}`: the random.* measures need `road: {{ speed: .., iso8608: {{ .. }} }}`, an ISO 8608 road and its speed");
                return Err(doc.error(&at, false, message));
            }
        }
    } else {
        None
    };
    Ok(Some(LinearSettings { kappa, speed, road }))
}

/// How far a flywheel is from buildable: each geometry warning's excess relative to its limit
/// (never zero for a warning, so any warning makes the design infeasible).
fn geometry_violation(warnings: &[GeometryWarning]) -> f64 {
    warnings
        .iter()
        .map(|w| {
            let (over, limit) = match *w {
                GeometryWarning::SlotPastRim { slot_end, rim } => (slot_end, rim),
                GeometryWarning::SliderPastSlotEnd { slider_edge, slot_end, .. } => (slider_edge, slot_end),
                GeometryWarning::SlotsOverlap { half_width, clearance } => (half_width, clearance),
            };
            ((over - limit) / limit.abs().max(1e-12)).max(1e-9)
        })
        .sum()
}

/// How many candidates failed, by reason (only the reasons met), in [`Failure::ALL`] order.
fn failure_counts(evaluated: &[Evaluated]) -> Vec<(Failure, usize)> {
    Failure::ALL
        .into_iter()
        .map(|f| (f, evaluated.iter().filter(|e| e.failure == Some(f)).count()))
        .filter(|(_, n)| *n > 0)
        .collect()
}

/// The evaluation of a candidate without a result (no equation can use the design, or its
/// model failed): infeasible, and worse than every design with a result.
fn failed_evaluation(objectives: usize) -> Evaluation {
    Evaluation { objectives: vec![f64::INFINITY; objectives], violation: f64::MAX }
}

/// Where a drive stops when its batch has no answer (a read-only drive met what is not
/// cached): the first batch still needed. The algorithms are generic over why they stop.
struct Pending(Vec<Task>);

impl OptimisationStudy {
    fn optimise_variables(&self) -> Vec<Variable> {
        self.variables
            .iter()
            .map(|v| Variable { lower: v.lower, upper: v.upper, integer: v.integer })
            .collect()
    }

    /// Evaluations the algorithm plans in all (one-objective searches: unknown in advance; the
    /// rounds run).
    pub fn planned_evaluations(&self) -> Option<usize> {
        match &self.algorithm {
            Algorithm::Nsga2(s) => Some(s.population * (s.generations + 1)),
            Algorithm::GlobalSearch(_) | Algorithm::PatternSearch(_) => None,
        }
    }

    /// At most how many evaluations the search makes, and the costliest candidate task of the
    /// box's centre at each `for_each` value, for the budgets before it runs. NSGA-II makes its
    /// population at each generation up to its cap; each pattern search its starting grid
    /// (at most 81 points) and at most `max_iterations` polls of 2n² points (n variables: ±
    /// each, and the four diagonals of each pair).
    pub fn search_size(&self, study: &str) -> Option<super::SearchSize> {
        let n = self.variables.len();
        let points = self.for_each.as_ref().map_or(1, |(_, values)| values.len());
        let evaluations = match &self.algorithm {
            Algorithm::Nsga2(s) => s.population.saturating_mul(s.generations + 1),
            Algorithm::PatternSearch(s) => {
                let grid = 3usize.checked_pow(n as u32).filter(|&g| g <= 81).unwrap_or(1);
                points.saturating_mul(grid + s.max_iterations.saturating_mul(2 * n * n))
            }
            // Not the cap (a thousand generations, which no shipped search comes near) but a
            // generous typical size: the sample, 20 generations a variable, and each polish
            // at 50 simplex steps a variable of n + 2 points. For the three-variable
            // strut that is 5,745 a point, against the 3,100 it takes.
            Algorithm::GlobalSearch(s) => {
                let population = s.population_for(n);
                let evolution = population.saturating_mul(1 + 20 * n.max(1));
                let polish = s.starts.saturating_mul(50 * n.max(1) * (n + 2));
                points.saturating_mul(evolution + polish)
            }
        };
        let centre: Vec<f64> = self.variables.iter().map(|v| 0.5 * (v.lower + v.upper)).collect();
        // The centre's simulation whether or not its design is buildable: the cost is the
        // run's length and sampling, not the design.
        let like = (0..points)
            .map(|point| {
                let mut sim = quarter_car::simulation_of(&self.sim, &self.configuration);
                let values = self.for_each.iter().map(|(path, values)| (path, values[point]));
                for (path, value) in
                    values.chain(self.variables.iter().map(|v| &v.path).zip(centre.iter().copied()))
                {
                    let _ = crate::inputs::set(&mut sim, path, value);
                }
                self.candidate_task(study, "a candidate".into(), sim)
            })
            .max_by(|a, b| crate::budget::cost(a).seconds().total_cmp(&crate::budget::cost(b).seconds()))?;
        let capped = !matches!(self.algorithm, Algorithm::GlobalSearch(_));
        // Once a front is found the report simulates its designs (`companions`): its extremes
        // and knee, and the references, those beside a linear model once more on it.
        let designs = match self.algorithm {
            Algorithm::Nsga2(_) => {
                let references = self.references();
                let linear = self.linear_references(&references).len();
                self.objectives.len() + 1 + references.len() + linear
            }
            Algorithm::GlobalSearch(_) | Algorithm::PatternSearch(_) => 0,
        };
        Some(super::SearchSize { evaluations, capped, designs, like })
    }

    /// The simulation of candidate `x` at `for_each` value `point`, and its geometry warnings;
    /// an error for a design no equation can use.
    pub fn simulation(&self, x: &[f64], point: usize) -> Result<(Simulation, Vec<GeometryWarning>), String> {
        let mut sim = quarter_car::simulation_of(&self.sim, &self.configuration);
        if let Some((path, values)) = &self.for_each {
            crate::inputs::set(&mut sim, path, values[point])?;
        }
        for (v, &value) in self.variables.iter().zip(x) {
            crate::inputs::set(&mut sim, &v.path, value)?;
        }
        let warnings = unusable(&sim)?;
        Ok((sim, warnings))
    }

    fn label(&self, generation: usize, point: usize, index: usize) -> String {
        match (&self.for_each, &self.algorithm) {
            (Some((path, values)), _) => {
                format!("{path} = {}, round {generation}, point {index}", format_value(values[point]))
            }
            (None, Algorithm::Nsga2(_)) => format!("generation {generation}, candidate {index}"),
            (None, Algorithm::GlobalSearch(_) | Algorithm::PatternSearch(_)) => {
                format!("round {generation}, point {index}")
            }
        }
    }

    /// The measures of each evaluation, in its task's frame order.
    fn measure_names(&self) -> &'static [&'static str] {
        match &self.linear {
            Some(l) if l.road.is_none() => &LINEAR_COLUMNS[..3],
            Some(_) => &LINEAR_COLUMNS,
            None => crate::quantity::metric_names_static(),
        }
    }

    /// The task of one candidate: a simulation reduced to its metrics, or the linear measures.
    fn candidate_task(&self, study: &str, label: String, sim: Simulation) -> Task {
        let (kind, input) = match &self.linear {
            None => (crate::compute::EVALUATION, TaskInput::Simulation(sim)),
            Some(l) => {
                let suspension = match sim.strut {
                    Some(s) => Suspension::Strut(s),
                    None => Suspension::Inerter(sim.inerter),
                };
                let measures = LinearMeasures {
                    vehicle: sim.vehicle,
                    suspension,
                    kappa: l.kappa,
                    speed: l.speed,
                    road: l.road.clone(),
                };
                (crate::compute::LINEAR_EVALUATION, TaskInput::Linear(measures))
            }
        };
        // Keyed and stored within one batch: its fields are listed once for both.
        crate::plan::task_listed(study, label, 0, kind, input)
    }

    fn evaluation(&self, metrics: &[f64], warnings: &[GeometryWarning]) -> Evaluation {
        let names = self.measure_names();
        let at = |m: &str| names.iter().position(|n| *n == m).map_or(f64::NAN, |i| metrics[i]);
        let objectives =
            self.objectives.iter().map(|o| if o.maximise { -at(&o.metric) } else { at(&o.metric) }).collect();
        let violation = self
            .constraints
            .iter()
            .map(|c| match c {
                Constraint::Bound { metric, at_most, value } => {
                    let excess = if *at_most { at(metric) - value } else { value - at(metric) };
                    excess.max(0.0) / value.abs().max(1e-12)
                }
                Constraint::FlywheelBuildable => geometry_violation(warnings),
            })
            .sum();
        Evaluation { objectives, violation }
    }

    /// Evaluates one batch of (point, x): the tasks of the designs that can be simulated go to
    /// `batch` together; the rest are infeasible without a task.
    fn evaluate(
        &self,
        study: &str,
        generation: usize,
        points: &[(usize, Vec<f64>)],
        batch: &mut super::Batch<'_>,
        out: &mut Vec<Evaluated>,
    ) -> Result<Vec<Evaluation>, Pending> {
        // Keyed on every core: the keys of a generation are most of a replay's work.
        let indexed: Vec<(usize, &(usize, Vec<f64>))> = points.iter().enumerate().collect();
        let keyed = crate::parallel::parallel_each(&indexed, |&(i, (point, x))| {
            let label = self.label(generation, *point, i);
            match self.simulation(x, *point) {
                Ok((sim, warnings)) => {
                    let task = self.candidate_task(study, label.clone(), sim);
                    (label, Some(task), warnings)
                }
                Err(_) => (label, None, Vec::new()),
            }
        });
        let mut tasks = Vec::with_capacity(keyed.len());
        let mut prepared = Vec::with_capacity(keyed.len());
        for (label, task, warnings) in keyed {
            prepared.push((label, task.is_some(), warnings));
            tasks.extend(task);
        }
        let Some(rows) = batch(&tasks) else { return Err(Pending(tasks)) };
        let mut rows = rows.into_iter();
        let mut tasks = tasks.into_iter();
        let names = self.measure_names();
        let mut evaluations = Vec::with_capacity(points.len());
        for ((point, x), (label, simulated, warnings)) in points.iter().zip(prepared) {
            let task = if simulated { tasks.next() } else { None }.map(|mut t| {
                t.forget_listed();
                t
            });
            let mut failure = None;
            let (metrics, evaluation) = match &task {
                Some(t) => {
                    let row = match rows.next() {
                        Some(Ok(row)) => row,
                        Some(Err(f)) => {
                            failure = Some(f);
                            Vec::new()
                        }
                        None => Vec::new(),
                    };
                    let columns = crate::plan::task_columns(t);
                    // The task's columns are the measures, in order; by name should they part.
                    let metrics: Vec<f64> = if columns == names && row.len() == names.len() {
                        row
                    } else {
                        let at = |n: &&str| columns.iter().position(|c| c == n).and_then(|i| row.get(i));
                        names.iter().map(|n| at(n).copied().unwrap_or(f64::NAN)).collect()
                    };
                    let e = match failure {
                        // No result: worse than any design with one (Deb's rules take it as
                        // infeasible, and it never joins a front).
                        Some(_) => failed_evaluation(self.objectives.len()),
                        None => self.evaluation(&metrics, &warnings),
                    };
                    (metrics, e)
                }
                // A design no equation can use: worse than any that can be simulated.
                None => (vec![f64::NAN; names.len()], failed_evaluation(self.objectives.len())),
            };
            evaluations.push(evaluation.clone());
            out.push(Evaluated {
                generation,
                point: *point,
                x: x.clone(),
                task,
                label,
                metrics,
                warnings: warnings.len(),
                failure,
                evaluation,
            });
        }
        Ok(evaluations)
    }

    /// Runs the algorithm, each generation (or round of polls) one call of `batch`. Stops early,
    /// keeping what it saw, when `batch` has no answer for a generation (read-only drives).
    pub fn drive(&mut self, study: &str, batch: &mut super::Batch<'_>) {
        let variables = self.optimise_variables();
        // Room for every evaluation a search plans: 100,000 are not moved as the list grows.
        let mut evaluated = Vec::with_capacity(self.planned_evaluations().unwrap_or(0));
        let this = &*self;
        let problems = this.for_each.as_ref().map_or(1, |(_, v)| v.len());
        let mut searched = Vec::new();
        let found = match &this.algorithm {
            Algorithm::Nsga2(settings) => nsga2::run(&variables, settings, |g, xs| {
                let points: Vec<(usize, Vec<f64>)> = xs.iter().map(|x| (0, x.clone())).collect();
                this.evaluate(study, g, &points, &mut *batch, &mut evaluated)
            })
            .map(|h| {
                let (front, hv) = this.front_of(&h);
                (front, hv, h.converged, h.gains)
            }),
            Algorithm::GlobalSearch(settings) => {
                let scales: Vec<Scale> = this.variables.iter().map(|v| v.scale).collect();
                global::minimise(problems, &variables, &scales, settings, |round, points| {
                    this.evaluate(study, round, points, &mut *batch, &mut evaluated)
                })
                .map(|found| {
                    searched = found
                        .iter()
                        .map(|o| Searched {
                            converged: o.converged,
                            starts: o.starts,
                            starts_agreed: o.starts_agreed,
                            on_bound: o.on_bound.clone(),
                        })
                        .collect();
                    (found.into_iter().map(|o| o.x).collect(), Vec::new(), None, Vec::new())
                })
            }
            Algorithm::PatternSearch(settings) => {
                bounded::minimise(problems, &variables, settings, |round, points| {
                    this.evaluate(study, round, points, &mut *batch, &mut evaluated)
                })
                .map(|found| {
                    let linear = vec![Scale::Linear; variables.len()];
                    searched = found
                        .iter()
                        .map(|o| Searched {
                            converged: o.converged,
                            starts: 1,
                            starts_agreed: 1,
                            on_bound: global::on_bound(&variables, &linear, &o.x),
                        })
                        .collect();
                    (found.into_iter().map(|o| o.x).collect(), Vec::new(), None, Vec::new())
                })
            }
        };
        let outcome = match found {
            Err(Pending(pending)) => Outcome {
                evaluated,
                finished: false,
                pending,
                best: Vec::new(),
                hypervolume: Vec::new(),
                companions: Vec::new(),
                searched: Vec::new(),
                converged: None,
                gains: Vec::new(),
            },
            Ok((best, hypervolume, converged, gains)) => {
                let best: Vec<usize> = match &this.algorithm {
                    Algorithm::Nsga2(_) => best.iter().map(|x| x[0] as usize).collect(),
                    // Each search's optimum, found among its own evaluations.
                    Algorithm::GlobalSearch(_) | Algorithm::PatternSearch(_) => best
                        .iter()
                        .enumerate()
                        .filter_map(|(p, x)| evaluated.iter().position(|e| e.point == p && &e.x == x))
                        .collect(),
                };
                let mut best = best;
                if let Algorithm::Nsga2(_) = this.algorithm {
                    let key = |i: &usize| evaluated[*i].evaluation.objectives[0];
                    best.sort_by(|a, b| key(a).total_cmp(&key(b)).then(a.cmp(b)));
                }
                let companions = this.companions(&evaluated, &best);
                Outcome {
                    evaluated,
                    finished: true,
                    pending: Vec::new(),
                    best,
                    hypervolume,
                    companions,
                    searched,
                    converged,
                    gains,
                }
            }
        };
        self.outcome = Some(outcome);
    }

    /// The final front as indices into the evaluations laid end to end (each wrapped as a
    /// one-element vector, the shape the pattern search's optima share), and the hypervolume
    /// per generation.
    fn front_of(&self, h: &nsga2::History) -> (Vec<Vec<f64>>, Vec<f64>) {
        let feasible: Vec<&Vec<f64>> = h
            .batches
            .iter()
            .flatten()
            .filter(|c| c.evaluation.feasible())
            .map(|c| &c.evaluation.objectives)
            .collect();
        let m = self.objectives.len();
        let lo: Vec<f64> =
            (0..m).map(|k| feasible.iter().map(|o| o[k]).fold(f64::INFINITY, f64::min)).collect();
        let hi: Vec<f64> =
            (0..m).map(|k| feasible.iter().map(|o| o[k]).fold(f64::NEG_INFINITY, f64::max)).collect();
        let normalise = |o: &[f64]| -> Vec<f64> {
            (0..m).map(|k| if hi[k] > lo[k] { (o[k] - lo[k]) / (hi[k] - lo[k]) } else { 0.0 }).collect()
        };
        let reference = vec![1.1; m];
        let hv = h
            .populations
            .iter()
            .map(|pop| {
                let pts: Vec<Vec<f64>> = pop
                    .iter()
                    .map(|&at| &h.candidate(at).evaluation)
                    .filter(|e| e.feasible())
                    .map(|e| normalise(&e.objectives))
                    .collect();
                hypervolume(&pts, &reference)
            })
            .collect();
        let mut starts = Vec::with_capacity(h.batches.len());
        let mut n = 0;
        for b in &h.batches {
            starts.push(n);
            n += b.len();
        }
        let front = h.front().iter().map(|&(g, i)| vec![(starts[g] + i) as f64]).collect();
        (front, hv)
    }

    /// The designs the report simulates in full: the front's extremes (best in each
    /// objective) and its knee (closest to the ideal point, each objective scaled to [0, 1]
    /// over the front), beside the paper's Table 4 design and its passive optimum (6 kg).
    /// The metrics the objectives and bounds read.
    fn metrics_used(&self) -> impl Iterator<Item = &str> {
        let bounded = self.constraints.iter().filter_map(|c| match c {
            Constraint::Bound { metric, .. } => Some(metric.as_str()),
            Constraint::FlywheelBuildable => None,
        });
        self.objectives.iter().map(|o| o.metric.as_str()).chain(bounded)
    }

    fn companions(&self, evaluated: &[Evaluated], best: &[usize]) -> Vec<(String, Simulation)> {
        let Algorithm::Nsga2(_) = self.algorithm else { return Vec::new() };
        let front: Vec<&Evaluated> =
            best.iter().map(|&i| &evaluated[i]).filter(|e| e.evaluation.feasible()).collect();
        let mut out = Vec::new();
        let sim = |e: &Evaluated| self.simulation(&e.x, e.point).ok().map(|s| s.0);
        if !front.is_empty() {
            let m = self.objectives.len();
            let obj = |e: &Evaluated, k: usize| e.evaluation.objectives[k];
            for (k, o) in self.objectives.iter().enumerate() {
                let pick = front.iter().min_by(|a, b| obj(a, k).total_cmp(&obj(b, k))).copied();
                let what =
                    crate::quantity::metric(&o.metric).map_or(o.metric.clone(), |q| q.label.to_lowercase());
                let sense = if o.maximise { "Highest" } else { "Lowest" };
                if let Some(s) = pick.and_then(sim) {
                    out.push((format!("Front: {sense} {what}"), s));
                }
            }
            let range: Vec<(f64, f64)> = (0..m)
                .map(|k| {
                    front.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                        (lo.min(obj(e, k)), hi.max(obj(e, k)))
                    })
                })
                .collect();
            let distance = |e: &Evaluated| -> f64 {
                (0..m)
                    .map(|k| {
                        let (lo, hi) = range[k];
                        if hi > lo {
                            ((obj(e, k) - lo) / (hi - lo)).powi(2)
                        } else {
                            0.0
                        }
                    })
                    .sum()
            };
            let knee = front.iter().min_by(|a, b| distance(a).total_cmp(&distance(b))).copied();
            if let Some(s) = knee.and_then(sim) {
                out.push(("Front: knee".to_string(), s));
            }
        }
        out.extend(self.references());
        out
    }

    /// Where `flywheel buildable` alone decides the study: slotted designs were evaluated and
    /// none of them is buildable (at the paper's stop, Eq 8, a slider's outer half is past its
    /// slot's end), so every design that passes is a plain disc, a constant inertance; and the
    /// buildable variant, `slider_stop: slot_end`, named where the paper's stop is the cause.
    fn buildable_decides(&self, o: &Outcome) -> Option<String> {
        if !self.constraints.contains(&Constraint::FlywheelBuildable) {
            return None;
        }
        let slots = self.variables.iter().position(|v| v.path.ends_with("slot_count"))?;
        let slotted: Vec<&Evaluated> =
            o.evaluated.iter().filter(|e| e.task.is_some() && e.x[slots] > 0.0).collect();
        let buildable = slotted.iter().filter(|e| e.warnings == 0).count();
        let paper_stop = self.configuration.inerter.flywheel().is_none_or(|f| f.slider_stop.is_paper());
        let (why, variant) = if paper_stop {
            (
                "at the paper's slider stop, Eq 8, a slider's outer half lies past its slot's end",
                " The buildable variant the geometry allows is a stop inside the slot, `slider_stop: slot_end` on the flywheel (e_max = L - t, the slider's outer edge at the slot's end): an option beside the paper's model, not the paper's.",
            )
        } else {
            ("even with the stop inside the slot, their slots run past the rim or overlap", "")
        };
        (!slotted.is_empty() && buildable == 0).then(|| {
            format!(
                "`flywheel buildable` decides this study: none of the {} slotted designs evaluated is buildable ({why}), so every design that passes is a plain disc, whose inertance is constant. The front is that of a passive inerter made as a flywheel, not of a variable inerter.{variant}",
                thousands(slotted.len())
            )
        })
    }

    /// Why an NSGA-II search that ran `run` generations did not converge, as far as it is
    /// known: the gain over the last `window` generations (the stop's measure) when there is
    /// one, else what kept it from being measured.
    fn not_converged(
        &self,
        o: &Outcome,
        run: usize,
        window: usize,
        tolerance: f64,
        gain: Option<f64>,
    ) -> String {
        let cap = match &self.algorithm {
            Algorithm::Nsga2(s) => s.generations,
            _ => run,
        };
        let percent = format_value(100.0 * tolerance);
        let stop = format!("a gain under {percent} %");
        let feasible_by = |g: usize| o.evaluated.iter().any(|e| e.generation <= g && e.evaluation.feasible());
        match gain {
            Some(g) => format!(
                "Not converged: the search reached its cap of {cap} generations while the front's hypervolume still rose (by {:.2} % over its last {window} generations; the stop asks for less than {percent} %). The front is not the Pareto set of this box: raise `generations`.",
                100.0 * g
            ),
            None if run < window => format!(
                "Not converged: the cap of {cap} generations came before a full window of {window} generations could be measured (the stop compares the front with the one {window} generations before and asks for {stop}), so whether the front still grows is not known. The front is not shown to be the Pareto set of this box: raise `generations` above {window}, or lower `window`."
            ),
            None if !feasible_by(run) => format!(
                "Not converged: the search reached its cap of {cap} generations with no feasible design, so no front to measure (the stop asks for {stop}). Raise `generations`, or widen what the constraints allow."
            ),
            None => format!(
                "Not converged: the search reached its cap of {cap} generations, and no design of generations 0 to {} was feasible, so there is no front {window} generations back to measure the gain against (the stop asks for {stop}). The front is not shown to be the Pareto set of this box: raise `generations`.",
                run - window
            ),
        }
    }

    /// The notice of a `for_each` value none of whose candidates has a result: how many, and why.
    fn no_result_at(&self, o: &Outcome, point: usize) -> String {
        let here: Vec<Evaluated> = o.evaluated.iter().filter(|e| e.point == point).cloned().collect();
        let mut reasons: Vec<String> = failure_counts(&here)
            .iter()
            .map(|(f, k)| format!("{} {} ({})", thousands(*k), f.word(), f.meaning()))
            .collect();
        let unusable = here.iter().filter(|e| e.task.is_none()).count();
        if unusable > 0 {
            reasons.push(format!("{} no equation can use", thousands(unusable)));
        }
        let (path, value) = match &self.for_each {
            Some((path, values)) => (path.as_str(), values.get(point).copied().unwrap_or(f64::NAN)),
            None => ("the study", f64::NAN),
        };
        let objectives: Vec<&str> = self.objectives.iter().map(|o| o.metric.as_str()).collect();
        let counts = failure_counts(&here);
        let all = match counts.as_slice() {
            [(f, k)] if *k == here.len() => {
                format!("all {} candidates {} ({})", thousands(*k), f.word(), f.meaning())
            }
            _ => format!("all {} candidates failed: {}", thousands(here.len()), reasons.join(", ")),
        };
        format!(
            "No result at {path} = {}: no design at this value has a finite {}; {all}. Its row has no design and no optimum.",
            format_value(value),
            objectives.join(", "),
        )
    }

    /// The error of a study none of whose candidates has a result, naming why.
    fn every_candidate_failed(&self, o: &Outcome) -> String {
        let n = o.evaluated.len();
        let mut reasons: Vec<String> = failure_counts(&o.evaluated)
            .iter()
            .map(|(f, k)| format!("{} {} ({})", thousands(*k), f.word(), f.meaning()))
            .collect();
        let unusable = o.evaluated.iter().filter(|e| e.task.is_none()).count();
        if unusable > 0 {
            let why = o
                .evaluated
                .iter()
                .find(|e| e.task.is_none())
                .and_then(|e| self.simulation(&e.x, e.point).err())
                .unwrap_or_default();
            reasons.push(format!("{} no equation can use ({why})", thousands(unusable)));
        }
        format!(
            "every one of the {} candidates failed: {}; nothing in these bounds gives a result, so there is no optimum to report (narrow the bounds)",
            thousands(n),
            reasons.join(", ")
        )
    }

    /// The designs a front is compared with: the paper's Table 4 design and its passive
    /// optimum (6 kg at the vehicle's damping).
    fn references(&self) -> Vec<(String, Simulation)> {
        vec![
            ("Table 4 design".into(), self.sim.simulation(Inerter::variable(FlywheelDesign::TABLE4))),
            (
                format!("Passive {} kg", format_value(PASSIVE_OPTIMUM)),
                self.sim.simulation(Inerter::Passive { inertance: PASSIVE_OPTIMUM }),
            ),
        ]
    }

    /// The designs NSGA-II's first population starts from, so that no front ends worse than
    /// them: the study's own configuration and each reference design, where every variable
    /// reads a value of that design inside its bounds (a design outside the box, or one the
    /// variables do not describe, is not in the search space). Named, in that order.
    pub fn seeds(&self) -> Vec<(String, Vec<f64>)> {
        let own =
            ("the configuration".to_string(), quarter_car::simulation_of(&self.sim, &self.configuration));
        std::iter::once(own)
            .chain(self.references())
            .filter_map(|(name, sim)| {
                let x: Option<Vec<f64>> = self
                    .variables
                    .iter()
                    .map(|v| crate::inputs::get(&sim, &v.path).filter(|x| (v.lower..=v.upper).contains(x)))
                    .collect();
                // Whole-number variables take whole values only: a design between them is not in the box.
                let x =
                    x.filter(|x| self.variables.iter().zip(x).all(|(v, x)| !v.integer || x.fract() == 0.0));
                x.map(|x| (name, x))
            })
            .collect()
    }

    /// `Some((missing, total))` evaluations while the study is not driven to its end.
    pub fn pending(&self) -> Option<(usize, usize)> {
        match &self.outcome {
            Some(o) if o.finished => None,
            Some(o) => {
                let total = self.planned_evaluations().unwrap_or(o.evaluated.len() + o.pending.len());
                Some((total.saturating_sub(o.evaluated.len()).max(o.pending.len()), total))
            }
            None => {
                let total = self.planned_evaluations().unwrap_or(1);
                Some((total, total))
            }
        }
    }

    /// The evaluation tasks seen so far (each read from the cache, or computed, as the study
    /// was driven) and the first batch not cached.
    pub fn into_evaluation_tasks(self) -> (Vec<Task>, Vec<Task>) {
        let Some(o) = self.outcome else { return Default::default() };
        (o.evaluated.into_iter().filter_map(|e| e.task).collect(), o.pending)
    }

    /// On the linear model's measures (h2.*, random.*) a time response does not place a
    /// reference design on the front: the references that are linear (the passive optimum, not
    /// the variable Table 4 design) are evaluated on the linear model as candidates are.
    fn linear_references(&self, companions: &[(String, Simulation)]) -> Vec<Planned> {
        if self.linear.is_none() {
            return Vec::new();
        }
        companions
            .iter()
            .filter(|(label, sim)| !label.starts_with("Front") && sim.inerter.flywheel().is_none())
            .enumerate()
            .map(|(i, (label, sim))| {
                let task = self.candidate_task("", format!("{label}{LINEAR_REFERENCE}"), sim.clone());
                Planned {
                    label: task.label,
                    series: companions.len() + i,
                    kind: task.kind,
                    input: *task.input,
                }
            })
            .collect()
    }

    /// The columns of a row of `results`: the swept input, each variable, each objective and
    /// constraint (each name once).
    fn columns(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let mut add = |c: String| {
            if !out.contains(&c) {
                out.push(c);
            }
        };
        if let Some((path, _)) = &self.for_each {
            add(path.clone());
        }
        self.variables.iter().for_each(|v| add(v.path.clone()));
        self.objectives.iter().for_each(|o| add(o.metric.clone()));
        self.constraints.iter().for_each(|c| add(c.column()));
        out
    }

    fn value(&self, e: &Evaluated, column: &str) -> Option<f64> {
        if column == "flywheel.buildable" {
            return e.task.as_ref().map(|_| if e.warnings == 0 { 1.0 } else { 0.0 });
        }
        if let Some((path, values)) = self.for_each.as_ref().filter(|(p, _)| p == column) {
            let _ = path;
            return Some(values[e.point]);
        }
        if let Some(i) = self.variables.iter().position(|v| v.path == column) {
            return Some(e.x[i]);
        }
        let names = self.measure_names();
        names.iter().position(|n| *n == column).map(|i| e.metrics[i]).filter(|v| v.is_finite())
    }

    /// `searched`: what backs each point's optimum (the optima table of a one-objective search).
    fn table(
        &self,
        name: &str,
        rows: &[&Evaluated],
        all: bool,
        searched: Option<&[Searched]>,
    ) -> Result<DataFrame, String> {
        let mut tidy = Tidy::default();
        let columns = self.columns();
        if all {
            tidy.declare("generation");
        }
        for c in &columns {
            tidy.declare(c);
        }
        for e in rows {
            let r = tidy.row(&self.configuration.label);
            if all {
                tidy.set(r, "generation", Some(e.generation as f64));
            }
            for c in &columns {
                tidy.set(r, c, self.value(e, c));
            }
            // Every view says whether a design meets the constraints, and by how much not
            // (none where there is no result to measure).
            // `+ 0.0`: an empty sum of violations is -0, printed as 0.
            let v = e.evaluation.violation + 0.0;
            tidy.set(r, "violation", (v < f64::MAX).then_some(v));
            tidy.set(r, "feasible", Some(if e.evaluation.feasible() { 1.0 } else { 0.0 }));
            if let (false, Some(converged)) = (all, self.outcome.as_ref().and_then(|o| o.converged)) {
                tidy.set(r, "converged", Some(if converged { 1.0 } else { 0.0 }));
            }
            if let Some(v) = searched.filter(|_| !all).and_then(|s| s.get(e.point)) {
                let flag = |b: bool| Some(if b { 1.0 } else { 0.0 });
                tidy.set(r, "converged", flag(v.converged));
                tidy.set(r, "starts", Some(v.starts as f64));
                tidy.set(r, "starts_agreed", Some(v.starts_agreed as f64));
                for (d, on) in self.variables.iter().zip(&v.on_bound) {
                    tidy.set(r, &format!("{}.on_bound", d.path), flag(*on));
                }
            }
        }
        tidy.finish(name)
    }
}

/// Why no equation can use `sim`, naming the input at fault: its road against its duration,
/// its settings (`Simulation::settings_error`), its flywheel's geometry, its strut; else the
/// flywheel's geometry warnings. What a quarter-car study checks at each grid point, here for
/// each `for_each` value and each candidate a search proposes.
fn unusable(sim: &Simulation) -> Result<Vec<GeometryWarning>, String> {
    sim.road.check(sim.duration).map_err(|e| format!("road.{}: {}", e.field, e.message))?;
    if let Some((field, message)) = sim.settings_error() {
        return Err(format!("{field} {message}"));
    }
    if let Some(Err(e)) = sim.strut.as_ref().map(crate::model::strut::Strut::check) {
        return Err(format!("strut: {e}"));
    }
    match &sim.inerter {
        Inerter::Variable(v) => v.check(),
        _ => Ok(Vec::new()),
    }
}

/// The inputs a search can reach are checked as a quarter-car study checks each grid point,
/// before anything runs: each `for_each` value, and at each one every variable at each of its
/// bounds alone and all at once, must apply to the simulation (a fractional seed does not),
/// and its road and sampling must hold for its duration (a bump the run never reaches does
/// not). Otherwise every candidate would fail, or win on a flat road, only once it ran. A
/// design no equation can use (a flywheel's inner diameter past its outer) at one corner is the
/// search's to find infeasible, with its reason counted; one unusable at every point visited
/// (each variable at each bound alone and all at once) leaves nothing to search, and is
/// refused at that `for_each` value (as a `vary` value is) or at `variables`.
fn check_reachable(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    base: &Simulation,
    variables: &[DesignVariable],
) -> Result<(), SpecError> {
    // The first reason a point visited cannot be used by the equations, until one can.
    let design_error = std::cell::RefCell::new(Some(None::<String>));
    let point = |settings: &[(&str, f64)]| -> Result<(), String> {
        let mut sim = base.clone();
        for &(path, value) in settings {
            crate::inputs::set(&mut sim, path, value)?;
        }
        sim.road.check(sim.duration).map_err(|e| format!("road.{}: {}", e.field, e.message))?;
        if let Some((field, message)) = sim.settings_error() {
            return Err(format!("{field}: {message}"));
        }
        let mut first = design_error.borrow_mut();
        match (unusable(&sim), first.as_mut()) {
            (Ok(_), _) => *first = None,
            (Err(e), Some(none @ None)) => *none = Some(e),
            (Err(_), _) => {}
        }
        Ok(())
    };
    // (path of the value in the spec, input path, value) of each `for_each` value, or none.
    let mut sweep: Vec<Option<(Vec<String>, String, f64)>> = vec![None];
    if let Some(v) = f.get("for_each") {
        let fpath = p(&["for_each"]);
        if let [(path, values)] = &doc.entries(v, &fpath, "a map of one input path to values")?[..] {
            let unit = quarter_car::input_rule(path, base.strut.as_ref()).1;
            let points = doc.points(values, &join(&fpath, path), unit)?;
            sweep = points.into_iter().map(|pt| Some((pt.path, path.clone(), pt.value))).collect();
        }
    }
    let bound = |v: &DesignVariable, upper: bool| match (upper, v.integer) {
        (false, false) => v.lower,
        (false, true) => v.lower.ceil(),
        (true, false) => v.upper,
        (true, true) => v.upper.floor(),
    };
    for at in &sweep {
        let fixed: Vec<(&str, f64)> = at.iter().map(|(_, path, value)| (path.as_str(), *value)).collect();
        if let (Err(e), Some((where_, _, _))) = (point(&fixed), at) {
            return Err(doc.error(where_, false, e));
        }
        // The configuration's own values of the variables are no candidate: only the bounds count.
        *design_error.borrow_mut() = Some(None);
        let of = at.as_ref().map_or_else(String::new, |(_, path, value)| {
            format!(" (at `for_each` {path} = {})", format_value(*value))
        });
        for (i, v) in variables.iter().enumerate() {
            for upper in [false, true] {
                let mut settings = fixed.clone();
                settings.push((v.path.as_str(), bound(v, upper)));
                if let Err(e) = point(&settings) {
                    let side = if upper { "upper" } else { "lower" };
                    let at = join(&join(&p(&["variables"]), &v.path), if upper { "1" } else { "0" });
                    let message = format!(
                        "at its {side} bound {}{of}, {e}",
                        format_value(settings[settings.len() - 1].1)
                    );
                    return Err(doc.error(&at, false, message));
                }
                // All at one side at once: variables that only fail together (a bump's start
                // and the run's duration).
                if i + 1 == variables.len() {
                    let mut all = fixed.clone();
                    all.extend(variables.iter().map(|v| (v.path.as_str(), bound(v, upper))));
                    if let Err(e) = point(&all) {
                        let side = if upper { "upper" } else { "lower" };
                        let message = format!("with every variable at its {side} bound{of}, {e}");
                        return Err(doc.error(&p(&["variables"]), false, message));
                    }
                }
            }
        }
        if let Some(Some(why)) = design_error.borrow().clone() {
            let (at, what) = match at {
                Some((where_, _, _)) => (where_.clone(), "at this value".to_string()),
                None => (p(&["variables"]), "in this box".to_string()),
            };
            let message = format!(
                "no candidate {what} can be simulated: at each bound of every variable (alone and all \
                 at once), {why}"
            );
            return Err(doc.error(&at, false, message));
        }
    }
    Ok(())
}
