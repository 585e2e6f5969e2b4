//! `study: quarter-car`: time responses of the quarter car (Eqs 9-10) with named inerter
//! configurations (paper Fig 8, Tables 5-6), each at every point of a grid of varied inputs
//! (`vary:`, any input by its dotted path, `crate::inputs`). One task per run: its time series
//! when the report draws it (or `time_series: all`), else its row of summary metrics.

use super::vary::VaryAxis;
use super::{group, Assembled, Planned, Tidy};
use crate::compute::TaskInput;
use crate::model::metrics::MetricSettings;
use crate::model::quarter_car::{Inerter, Simulation, VariableModel};
use crate::plan::Task;
use crate::report::views::{
    against::Against, differences::Differences, ride_comfort::RideComfort, road::RoadFigures,
    step_response::StepResponse, summary::Summary, time_plots::TimePlots,
};
use crate::results::{Series, View};
use crate::spec::schema::{k, Key, NUM, REQ};
use crate::spec::{
    describe, flywheel_rule, format_value, join, p, schema, too_many, unknown, Doc, Presets, SpecError,
};
use crate::spec::{Rule, SimSettings, MAX_TASKS, VEHICLE_PRESET};
use polars::prelude::DataFrame;
use serde_yaml::Value;
use std::collections::{BTreeMap, BTreeSet};

/// The keys of this kind's specs and of the maps only it reads (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("quarter-car", "vehicle", "preset name or vehicle map", "-", "table3"),
    k("quarter-car", "road", "road map", "-", "step of 0.1 m"),
    k("quarter-car", "duration", NUM, "s", "5"),
    k("quarter-car", "sample_rate", NUM, "Hz", "1000"),
    k("quarter-car", "solver", "solver map", "-", "solver defaults"),
    k("quarter-car", "metrics", "metrics map", "-", "metrics defaults"),
    k("quarter-car", "configurations", "map: label to configuration map", "-", REQ),
    k("quarter-car", "vary", "map: input path to values", "-", "none (one run per configuration)"),
    k("quarter-car", "zip", "true or false", "-", "false (full grid)"),
    k("quarter-car", "figures", "list of figure maps", "-", "one per varied input"),
    k("quarter-car", "compare", "list of metric names", "-", "none"),
    k("quarter-car", "time_series", "`drawn` or `all`", "-", "drawn"),
    k("figure", "x", "input path", "-", REQ),
    k("figure", "y", "list of metric names", "-", "RMS body acceleration and dynamic tire load"),
    k("configuration", "inerter", "`none` or inerter map", "-", "one of inerter, strut"),
    k("configuration", "strut", "strut map", "-", "one of inerter, strut"),
    k("inerter", "passive", "passive map", "-", "one of passive, variable"),
    k("inerter", "variable", "variable map", "-", "one of passive, variable"),
    k("passive", "inertance", NUM, "kg", REQ),
    k("variable", "flywheel", "preset name or flywheel map", "-", REQ),
    k("variable", "model", "`quasi-static`, `momentum` or `slider-dynamics`", "-", "quasi-static"),
    k("variable", "slider_damping", NUM, "N s/m", "0"),
];

/// The `quarter-car` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "quarter-car",
    keys: KEYS,
    parse: |doc, fields, presets, paper| {
        let mut study = parse(doc, fields, presets)?;
        let flywheel = study.configurations.iter().find_map(|c| c.inerter.flywheel());
        study.companions = super::paper::companion_inertances(paper, flywheel);
        Ok(Box::new(study))
    },
};

/// Time responses of named inerter configurations (paper Fig 8, Tables 5-6), optionally over
/// a grid of varied inputs (`vary:`).
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterCarStudy {
    pub sim: SimSettings,
    pub metrics: MetricSettings,
    pub configurations: Vec<Configuration>,
    /// Each `vary:` input path with its values, in file order (empty when nothing varies).
    pub vary: Vec<(String, Vec<f64>)>,
    /// The `vary:` inputs whose every value the spec labels (`{ A: 1.6e-5, B: 6.4e-5 }`, or
    /// the ISO 8608 classes by letter): each value and its label, for the report's axes.
    pub vary_labels: crate::report::views::against::Labels,
    /// The `vary:` inputs given by name alone (`vehicle.preset`): each one's names in the
    /// spec's order, a point's value being its place here. Their results columns hold names.
    pub vary_names: BTreeMap<String, Vec<String>>,
    /// `zip: true`: the i-th values of every path go together instead of forming a grid.
    pub zip: bool,
    /// Every simulation, configuration by configuration, each at every point of the grid of
    /// the varied inputs that apply to it. Without `vary:`, one run per configuration.
    pub runs: Vec<Run>,
    /// `figures:`, the metric-against-input figures the spec chose (empty: the report's defaults).
    pub figures: Vec<FigureChoice>,
    /// `compare:`, metrics tabled with each run's difference from the first configuration's.
    pub compare: Vec<String>,
    /// Constant inertances [kg] simulated for the paper add-on besides the runs
    /// (`study::paper`); empty for a study without a `paper.table6`.
    pub companions: Vec<f64>,
}

/// One simulation of a quarter-car study: a configuration at one point of its `vary:` grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The configuration's label, then each varied value ("Passive 6 kg, vehicle.suspension_damping
    /// = 1500"); the configuration's label alone when nothing varies.
    pub label: String,
    /// Index into `configurations`.
    pub configuration: usize,
    /// The varied inputs that apply to this run, by path (empty when nothing varies).
    pub inputs: BTreeMap<String, f64>,
    pub simulation: Simulation,
    /// Geometry warnings of the run's flywheel, as sentences.
    pub warnings: Vec<String>,
    /// Whether its whole time series is stored (a run the report draws, or `time_series:
    /// all`); otherwise only its row of summary metrics is (`crate::compute::RUN_SUMMARY`).
    pub time_series: bool,
}

pub use super::vary::Configuration;

/// One entry of a quarter-car study's `figures:`: metrics (`quantity::metric_names`) against a
/// varied input path.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureChoice {
    pub x: String,
    pub y: Vec<String>,
}

/// The SI units of the strut paths among `paths` (`{"strut.b": "kg"}`), for the report's axes:
/// a strut element's path does not name its kind when the element has a name. `None` when no
/// path is a strut's.
pub(crate) fn strut_units<'p, 's>(
    paths: impl IntoIterator<Item = &'p String>,
    struts: impl IntoIterator<Item = &'s crate::model::strut::Strut> + Clone,
) -> Option<serde_json::Value> {
    let units: serde_json::Map<String, serde_json::Value> = paths
        .into_iter()
        .filter(|p| p.starts_with("strut."))
        .map(|p| (p.clone(), input_rule(p, struts.clone()).1.into()))
        .collect();
    (!units.is_empty()).then(|| units.into())
}

/// How a run's label names a varied value: `b = 300 kg` for a strut's element (its name or
/// position and its unit, which its path alone does not say), `<path> = <value>` otherwise.
pub(crate) fn value_label<'s>(
    path: &str,
    value: f64,
    struts: impl IntoIterator<Item = &'s crate::model::strut::Strut>,
) -> String {
    match path.strip_prefix("strut.") {
        Some(element) => {
            let (_, unit) = input_rule(path, struts);
            format!("{element} = {} {unit}", crate::format::label_value(value)).trim_end().to_string()
        }
        None => format!("{path} = {}", crate::format::label_value(value)),
    }
}

/// The sign rule and unit of an input path, a strut's element (in the first of `struts` that
/// has it) or any other input.
pub(crate) fn input_rule<'s>(
    path: &str,
    struts: impl IntoIterator<Item = &'s crate::model::strut::Strut>,
) -> (Rule, &'static str) {
    let of_strut = path.strip_prefix("strut.").and_then(|rest| {
        let s = struts.into_iter().find(|s| s.get(rest).is_some())?;
        let (unit, rule) = crate::spec::strut::unit_and_rule(s, rest);
        Some((rule, unit))
    });
    of_strut.unwrap_or_else(|| vary_rule(path))
}

fn vary_rule(path: &str) -> (Rule, &'static str) {
    let leaf = crate::inputs::leaf(path);
    match path.split('.').next().unwrap_or("") {
        "vehicle" if leaf == "suspension_damping" => (Rule::NonNegative, schema::unit("vehicle", leaf)),
        "vehicle" => (Rule::Positive, schema::unit("vehicle", leaf)),
        "road" => match leaf {
            "speed" | "frequency" | "from" | "to" | "length" | "roughness" | "waviness" => {
                let kind = path.split('.').nth(1).unwrap_or("road");
                (Rule::Positive, schema::unit(if leaf == "speed" { "road" } else { kind }, leaf))
            }
            "seed" | "start" => (Rule::NonNegative, schema::unit("bump", leaf)),
            _ => (Rule::Any, "m"),
        },
        "inerter" if path.starts_with("inerter.passive.") => (Rule::NonNegative, "kg"),
        "inerter" if leaf == crate::model::variable_inerter::SLIDER_DAMPING => (Rule::NonNegative, "N s/m"),
        "inerter" => (flywheel_rule(leaf), schema::unit("flywheel", leaf)),
        "solver" if leaf == "max_step" => (Rule::NonNegative, "s"),
        "solver" => (Rule::Positive, schema::unit("solver", leaf)),
        "duration" => (Rule::Positive, "s"),
        _ => (Rule::Positive, "Hz"),
    }
}

pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<QuarterCarStudy, SpecError> {
    let sim = doc.sim_settings(f, presets)?;
    let mut metrics = MetricSettings::default();
    if let Some(v) = f.get("metrics") {
        let mpath = p(&["metrics"]);
        let mf = doc.strict(v, &mpath, &["metrics"])?;
        for (key, slot) in [
            ("rise_low", &mut metrics.rise_low),
            ("rise_high", &mut metrics.rise_high),
            ("settling_band", &mut metrics.settling_band),
        ] {
            if let Some(x) = mf.get(key) {
                let kpath = join(&mpath, key);
                let x = doc.number(x, &kpath)?;
                if !(x > 0.0 && x < 1.0) {
                    return Err(doc.error(
                        &kpath,
                        false,
                        format!("must be a fraction of the peak in (0, 1), got {}", format_value(x)),
                    ));
                }
                *slot = x;
            }
        }
        if let Some(v) = mf.get("step_after_first_sample") {
            metrics.step_after_first_sample = match v {
                Value::Bool(b) => *b,
                other => {
                    let path = join(&mpath, "step_after_first_sample");
                    return Err(doc.error(
                        &path,
                        false,
                        format!("expected true or false, got {}", describe(other)),
                    ));
                }
            };
        }
        if let Some(v) = mf.get("window") {
            let wpath = join(&mpath, "window");
            let Value::Sequence(items) = v else {
                return Err(doc.error(
                    &wpath,
                    false,
                    format!("expected [from, to] in s, got {}", describe(v)),
                ));
            };
            let [a, b] = &items[..] else {
                return Err(doc.error(
                    &wpath,
                    false,
                    format!("expected [from, to], got {} values", items.len()),
                ));
            };
            let from = doc.quantity(a, &join(&wpath, "0"), Rule::NonNegative, "s")?;
            let to = doc.quantity(b, &join(&wpath, "1"), Rule::NonNegative, "s")?;
            if let Some(message) =
                crate::model::metrics::window_error([from, to], sim.duration, sim.sample_rate)
            {
                return Err(doc.error(&wpath, false, message));
            }
            metrics.window = Some([from, to]);
        }
        if metrics.rise_low >= metrics.rise_high {
            return Err(doc.error(
                &join(&mpath, "rise_high"),
                false,
                format!(
                    "must exceed rise_low ({}), got {}",
                    format_value(metrics.rise_low),
                    format_value(metrics.rise_high)
                ),
            ));
        }
    }
    let configurations = configurations(doc, f, presets)?;
    let zip = match f.get("zip") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(other) => {
            return Err(doc.error(
                &p(&["zip"]),
                false,
                format!("expected true or false, got {}", describe(other)),
            ))
        }
    };
    let axes = match f.get("vary") {
        Some(v) => vary_axes(doc, (f, v), &configurations, (&sim, presets))?,
        None if zip => {
            return Err(doc.error(&p(&["zip"]), true, "`zip` pairs the values of `vary`, which is missing"))
        }
        None => Vec::new(),
    };
    if zip {
        let first = axes.first().map_or(0, |a| a.points.len());
        if let Some(other) = axes.iter().find(|a| a.points.len() != first) {
            return Err(doc.error(
                &join(&p(&["vary"]), &other.path),
                true,
                format!(
                    "`zip: true` pairs values one to one, but `{}` has {first} values and `{}` has {}",
                    axes[0].path,
                    other.path,
                    other.points.len()
                ),
            ));
        }
    }
    let mut runs = runs(doc, &sim, &configurations, &axes, zip, metrics.window)?;
    let every_series = match f.get("time_series") {
        None => false,
        Some(Value::String(s)) if s == "drawn" => false,
        Some(Value::String(s)) if s == "all" => true,
        Some(other) => {
            let message = format!("expected `drawn` or `all`, got {}", describe(other));
            return Err(doc.error(&p(&["time_series"]), false, message));
        }
    };
    if !every_series {
        // A grid of a thousand runs is read by its metrics: their samples, 0.24 MB a run at
        // 1 kHz for 5 s, would cost more to write than to compute.
        let keys: Vec<(usize, &crate::model::road::Road)> =
            runs.iter().map(|r| (r.configuration, &r.simulation.road)).collect();
        let random = runs.iter().any(|r| {
            use crate::model::road::Profile;
            matches!(r.simulation.road.profile, Profile::Iso8608(_) | Profile::Profile(_))
        });
        let drawn = crate::results::drawn_runs(&keys, random);
        for (r, d) in runs.iter_mut().zip(drawn) {
            r.time_series = d;
        }
    }
    let (vary_labels, vary_names) = super::vary::labels_and_names(&axes, value_name);
    let vary: Vec<(String, Vec<f64>)> =
        axes.into_iter().map(|a| (a.path, a.points.iter().map(|pt| pt.value).collect())).collect();
    let figures = match f.get("figures") {
        Some(v) => figure_choices(doc, v, &vary)?,
        None => Vec::new(),
    };
    let compare = match f.get("compare") {
        Some(v) => metric_list(doc, v, &p(&["compare"]))?,
        None => Vec::new(),
    };
    Ok(QuarterCarStudy {
        sim,
        metrics,
        configurations,
        vary,
        vary_labels,
        vary_names,
        zip,
        runs,
        figures,
        compare,
        companions: Vec::new(),
    })
}

/// `configurations:`, a map of labelled [`configuration`]s for a time simulation.
pub(crate) fn configurations(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<Vec<Configuration>, SpecError> {
    let cpath = p(&["configurations"]);
    let entries =
        doc.entries(doc.required(f, "configurations")?, &cpath, "a map of labelled configurations")?;
    if entries.is_empty() {
        return Err(doc.error(&cpath, false, "no configurations: give at least one"));
    }
    let mut configurations = Vec::new();
    for (label, v) in entries {
        let lpath = join(&cpath, &label);
        let c = configuration(doc, presets, label, v, &lpath)?;
        if let Some(strut) = &c.strut {
            // Where the time model can place a variable inerter is narrower than the spec's.
            crate::model::strut_car::supported(strut)
                .map_err(|e| doc.error(&join(&lpath, "strut"), false, e.to_string()))?;
        }
        configurations.push(c);
    }
    Ok(configurations)
}

/// One entry of `configurations:`: `inerter:` (none, passive or variable, beside the vehicle's
/// spring and damper) or `strut:` (the whole suspension as a network, `spec::strut`).
pub(crate) fn configuration(
    doc: &Doc,
    presets: &Presets,
    label: String,
    v: &Value,
    lpath: &[String],
) -> Result<Configuration, SpecError> {
    let cf = doc.strict_in(v, lpath, "configuration", &group(KEYS, "configuration"))?;
    if let Some(sv) = cf.get("strut") {
        if cf.contains_key("inerter") {
            return Err(doc.error(
                lpath,
                false,
                "give `inerter` or `strut`, not both (a strut is the whole suspension)",
            ));
        }
        let strut = crate::spec::strut::parse(doc, sv, &join(lpath, "strut"), presets)?;
        let warnings = strut.check().unwrap_or_default();
        return Ok(Configuration {
            label,
            inerter: Inerter::None,
            strut: Some(strut),
            flywheel_preset: None,
            warnings,
        });
    }
    let ipath = join(lpath, "inerter");
    let iv = cf
        .get("inerter")
        .ok_or_else(|| doc.error(lpath, false, "missing `inerter` (none, passive or variable) or `strut`"))?;
    let (inerter, flywheel_preset, warnings) = match iv {
        Value::String(s) if s == "none" => (Inerter::None, None, Vec::new()),
        Value::String(s) => {
            return Err(doc.error(&ipath, false, format!("`{s}` is not an inerter: write `none`, `{{ passive: {{ inertance: .. }} }}` or `{{ variable: {{ flywheel: .. }} }}`")))
        }
        other => {
            let inf = doc.strict_in(other, &ipath, "inerter", &group(KEYS, "inerter"))?;
            if inf.len() != 1 {
                return Err(doc.error(&ipath, false, "give exactly one of `passive`, `variable`"));
            }
            if let Some(pv) = inf.get("passive") {
                let ppath = join(&ipath, "passive");
                let pf = doc.strict_in(pv, &ppath, "passive", &group(KEYS, "passive"))?;
                let bpath = join(&ppath, "inertance");
                let b = pf.get("inertance").ok_or_else(|| doc.error(&ppath, false, "missing `inertance`"))?;
                let inertance = doc.quantity(b, &bpath, Rule::NonNegative, "kg")?;
                (Inerter::Passive { inertance }, None, Vec::new())
            } else {
                let vpath = join(&ipath, "variable");
                let variable = inf.get("variable").copied().unwrap_or(&Value::Null);
                // A spec that varies the flywheel preset starts each flywheel from the first.
                let started = super::vary::start_flywheel(doc, variable);
                let variable = started.as_ref().unwrap_or(variable);
                let (v, preset, warnings) = doc.variable_inerter(variable, &vpath, ("variable", &group(KEYS, "variable")), presets)?;
                (Inerter::Variable(v), preset.map(str::to_string), warnings)
            }
        }
    };
    Ok(Configuration { label, inerter, strut: None, flywheel_preset, warnings })
}

/// `figures:`: a list of `{ x: <varied path>, y: [<metric>, ...] }`.
fn figure_choices(doc: &Doc, v: &Value, vary: &[(String, Vec<f64>)]) -> Result<Vec<FigureChoice>, SpecError> {
    let fpath = p(&["figures"]);
    let Value::Sequence(items) = v else {
        return Err(doc.error(&fpath, false, format!("expected a list of figure maps, got {}", describe(v))));
    };
    let varied: Vec<&str> = vary.iter().map(|(path, _)| path.as_str()).collect();
    let mut out = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let ipath = join(&fpath, &i.to_string());
        let ff = doc.strict_in(item, &ipath, "figure", &group(KEYS, "figure"))?;
        let xpath = join(&ipath, "x");
        let xv = ff.get("x").ok_or_else(|| doc.error(&ipath, false, "missing `x` (a varied input path)"))?;
        let x = doc.string(xv, &xpath)?;
        if !varied.contains(&x.as_str()) {
            let message = if varied.is_empty() {
                format!("`{x}` is not varied: the study has no `vary`")
            } else {
                unknown("varied input", &x, varied.iter().copied())
            };
            return Err(doc.error(&xpath, false, message));
        }
        let y = match ff.get("y") {
            None => vec!["body_acceleration.rms".to_string(), "dynamic_tire_load.rms".to_string()],
            Some(v) => metric_list(doc, v, &join(&ipath, "y"))?,
        };
        out.push(FigureChoice { x, y });
    }
    Ok(out)
}

/// A non-empty list of metric names (`quantity::metric_names`), each error at its entry.
pub(crate) fn metric_list(doc: &Doc, v: &Value, path: &[String]) -> Result<Vec<String>, SpecError> {
    let metrics = crate::quantity::metric_names();
    match v {
        Value::Sequence(names) if !names.is_empty() => names
            .iter()
            .enumerate()
            .map(|(j, n)| {
                let npath = join(path, &j.to_string());
                let name = doc.string(n, &npath)?;
                if metrics.contains(&name) {
                    Ok(name)
                } else {
                    Err(doc.error(
                        &npath,
                        false,
                        unknown("metric", &name, metrics.iter().map(String::as_str)),
                    ))
                }
            })
            .collect(),
        other => {
            Err(doc.error(path, false, format!("expected a list of metric names, got {}", describe(other))))
        }
    }
}

/// The entries of a quarter-car `vary:` map: (input path, whether it applies to each
/// configuration, its values). Every value is checked against its input's sign rule here.
fn vary_axes(
    doc: &Doc,
    (f, v): (&BTreeMap<String, &Value>, &Value),
    configurations: &[Configuration],
    (sim, presets): (&SimSettings, &Presets),
) -> Result<Vec<VaryAxis>, SpecError> {
    let vpath = p(&["vary"]);
    let entries = doc.entries(v, &vpath, "a map of input paths to values")?;
    if entries.is_empty() {
        return Err(doc.error(&vpath, false, "nothing to vary: give at least one input path"));
    }
    let mut known = crate::inputs::simulation_paths();
    for c in configurations {
        if let Some(s) = &c.strut {
            crate::spec::strut::add_paths(&mut known, s);
        }
    }
    let struts: Vec<_> = configurations.iter().map(|c| c.strut.as_ref()).collect();
    let mut axes: Vec<VaryAxis> = Vec::new();
    for (path, values) in entries {
        let epath = join(&vpath, &path);
        // An ISO 8608 class varies by its letters: each is its class's roughness, labelled.
        if path == CLASS_PATH {
            let points = class_points(doc, values, &epath)?;
            let path = ROUGHNESS_PATH.to_string();
            let applies = configurations
                .iter()
                .map(|c| crate::inputs::get(&simulation_of(sim, c), &path).is_some())
                .collect::<Vec<bool>>();
            if !applies.contains(&true) {
                return Err(doc.error(
                    &epath,
                    true,
                    format!("`{CLASS_PATH}` needs an ISO 8608 `road:` (`iso8608: {{ class: C, seed: 1 }}`)"),
                ));
            }
            if axes.iter().any(|a| a.path == path) {
                return Err(doc.error(
                    &epath,
                    true,
                    crate::spec::same_input_twice(CLASS_PATH, ROUGHNESS_PATH),
                ));
            }
            axes.push(VaryAxis::numbers(path, applies, points));
            continue;
        }
        // A preset varies by its name: each sets every parameter of the vehicle or flywheel.
        if let Some(axis) = super::vary::named_axis(doc, (f, &path, values), &epath, configurations, presets)?
        {
            axes.push(axis);
            continue;
        }
        if !known.contains(&path) {
            return Err(doc.error(
                &epath,
                true,
                unknown("input path", &path, known.iter().map(String::as_str)),
            ));
        }
        if let Some(earlier) = crate::inputs::same_input(&struts, axes.iter().map(|a| a.path.as_str()), &path)
        {
            return Err(doc.error(&epath, true, crate::spec::same_input_twice(&path, earlier)));
        }
        let applies: Vec<bool> = configurations
            .iter()
            .map(|c| crate::inputs::get(&simulation_of(sim, c), &path).is_some())
            .collect();
        if !applies.contains(&true) {
            let what = match path.split('.').next() {
                Some("strut") => Some("a strut with that element"),
                _ if path.starts_with("inerter.passive.") => Some("a passive inerter"),
                _ if path.starts_with("inerter.") => Some("a variable inerter"),
                // A strut replaces the vehicle's spring and damper.
                Some("vehicle") => Some("a spring and damper of the vehicle's own (every one has a strut)"),
                _ => None,
            };
            let message = match (what, path.rsplit_once('.')) {
                (Some(what), _) => format!("`{path}` applies to no configuration: none has {what}"),
                // Not a configuration's: a value the study leaves unset (a road's derived length).
                (None, Some((parent, leaf))) => format!(
                    "`{path}` is not set in this study, so there is no value to vary: give `{leaf}` under `{parent}` first"
                ),
                (None, None) => format!("`{path}` is not set in this study, so there is no value to vary"),
            };
            return Err(doc.error(&epath, true, message));
        }
        let (rule, unit) = input_rule(&path, configurations.iter().filter_map(|c| c.strut.as_ref()));
        axes.push(super::vary::number_axis(doc, (path, values, &epath), (unit, rule), applies)?);
    }
    Ok(axes)
}

/// `vary: { road.iso8608.class: [B, C, D] }`: the classes by name.
const CLASS_PATH: &str = "road.iso8608.class";
/// ... each varying this input, by its class's mean roughness (`iso8608::class_roughness`).
const ROUGHNESS_PATH: &str = "road.iso8608.roughness";

/// How a labelled value is named on the report's axes and legends: an ISO 8608 roughness as
/// its class ("class C"), any other as the spec labels it.
fn value_name(path: &str, label: &str) -> String {
    if path == ROUGHNESS_PATH {
        format!("class {label}")
    } else {
        label.to_string()
    }
}

/// The roughness axis of a `vary: { road.iso8608.class: [..] }` as (Gd(n0), letter): every
/// point labelled with the class whose mean roughness it is, so that `results` keeps the
/// letters in a `road.iso8608.class` column beside the numbers. `None` for any other axis.
fn iso_classes(labels: &crate::report::views::against::Labels) -> Option<Vec<(f64, String)>> {
    use crate::model::road::iso8608::class_roughness;
    let (_, points) = labels.iter().find(|(path, _)| path == ROUGHNESS_PATH)?;
    points
        .iter()
        .map(|(value, name)| {
            let letter = name.strip_prefix("class ")?;
            let mut chars = letter.chars();
            let class = chars.next().filter(|_| chars.next().is_none())?;
            (class_roughness(class)?.to_bits() == value.to_bits()).then(|| (*value, letter.to_string()))
        })
        .collect()
}

/// The points of a class list: each letter its class's Gd(n0), labelled with the letter, so
/// the runs and `results` keep the A-H names. Any other value is an error at its line.
fn class_points(doc: &Doc, values: &Value, path: &[String]) -> Result<Vec<crate::spec::Point>, SpecError> {
    use crate::model::road::iso8608::{class_roughness, CLASSES};
    let Value::Sequence(items) = values else {
        return Err(doc.error(
            path,
            false,
            format!("expected a list of ISO 8608 classes such as [B, C, D], got {}", describe(values)),
        ));
    };
    if items.is_empty() {
        return Err(doc.error(path, false, "no values: give at least one"));
    }
    let names: String = CLASSES.iter().map(char::to_string).collect::<Vec<_>>().join(", ");
    let mut points: Vec<crate::spec::Point> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let ipath = join(path, &i.to_string());
        let letter = item.as_str().filter(|t| t.len() == 1).and_then(|t| t.chars().next());
        let Some(value) = letter.and_then(class_roughness) else {
            return Err(doc.error(
                &ipath,
                false,
                format!("expected an ISO 8608 class ({names}), got {}", describe(item)),
            ));
        };
        let label = letter.map(|c| c.to_ascii_uppercase().to_string());
        if points.iter().any(|p| p.label == label) {
            return Err(doc.error(
                &ipath,
                false,
                format!("class {} appears twice", label.unwrap_or_default()),
            ));
        }
        points.push(crate::spec::Point { label, value, path: ipath });
    }
    Ok(points)
}

/// Every run of a quarter-car study: each configuration at each point of the grid (or the
/// zipped list) of the `vary` entries that apply to it, in configuration then grid order.
/// Every rule that ties inputs together (the road and the metrics window against the
/// duration, the sample count, the flywheel's geometry, the strut's static stiffness) is
/// checked at each point, as for the spec's own values, and blamed on a varied input.
fn runs(
    doc: &Doc,
    sim: &SimSettings,
    configurations: &[Configuration],
    axes: &[VaryAxis],
    zip: bool,
    window: Option<[f64; 2]>,
) -> Result<Vec<Run>, SpecError> {
    let count = super::vary::grid_size(axes, zip);
    if count.saturating_mul(configurations.len()) > MAX_TASKS {
        let n = count.saturating_mul(configurations.len());
        return Err(doc.error(&p(&["vary"]), false, too_many("simulations", n, MAX_TASKS)));
    }
    let grid = super::vary::grid(axes, zip);
    let mut runs = Vec::new();
    let mut labels = BTreeSet::new();
    for (ci, c) in configurations.iter().enumerate() {
        for point in super::vary::configuration_points(axes, &grid, ci) {
            let mut simulation = simulation_of(sim, c);
            let inputs = super::vary::apply(doc, &mut simulation, axes, &point, ci)?;
            let parts: Vec<String> = point
                .iter()
                .map(|&(a, i)| {
                    let (path, pt) = (&axes[a].path, &axes[a].points[i]);
                    pt.label.clone().unwrap_or_else(|| value_label(path, pt.value, c.strut.as_ref()))
                })
                .collect();
            let at_path = |prefix: &str| {
                point
                    .iter()
                    .find(|&&(a, _)| axes[a].sets_under(prefix))
                    .map(|&(a, i)| axes[a].points[i].path.clone())
            };
            if let Err(e) = simulation.road.check(simulation.duration) {
                return Err(match at_path("road.").or_else(|| at_path("duration")) {
                    Some(path) => doc.error(&path, false, e.to_string()),
                    None => doc.road_error(&p(&["road"]), &e),
                });
            }
            if let Some((field, message)) = simulation.settings_error() {
                let path = at_path(field)
                    .or_else(|| at_path("duration"))
                    .or_else(|| at_path("sample_rate"))
                    .unwrap_or_else(|| field.split('.').map(String::from).collect());
                return Err(doc.error(&path, false, message));
            }
            let window_error = window.and_then(|w| {
                crate::model::metrics::window_error(w, simulation.duration, simulation.sample_rate)
            });
            if let Some(message) = window_error {
                let path = at_path("duration")
                    .or_else(|| at_path("sample_rate"))
                    .unwrap_or_else(|| p(&["metrics", "window"]));
                return Err(doc.error(&path, false, format!("the metrics window {message}")));
            }
            if let Some(Err(e)) = simulation.strut.as_ref().map(crate::model::strut::Strut::check) {
                let path = at_path("strut.").unwrap_or_else(|| p(&["configurations", &c.label]));
                return Err(doc.error(&path, false, format!("{}: {e}", c.label)));
            }
            let warnings = match &simulation.inerter {
                Inerter::Variable(v) => {
                    let flywheel = &v.flywheel;
                    let fallback =
                        at_path("inerter.variable.").unwrap_or_else(|| p(&["configurations", &c.label]));
                    doc.check_design(flywheel, |field| {
                        at_path(&format!("inerter.variable.flywheel.{field}"))
                            .unwrap_or_else(|| fallback.clone())
                    })?
                }
                _ => c.warnings.clone(),
            };
            let label =
                if parts.is_empty() { c.label.clone() } else { format!("{}, {}", c.label, parts.join(", ")) };
            if !labels.insert(label.clone()) {
                return Err(doc.error(
                    &p(&["vary"]),
                    false,
                    format!(
                        "two simulations would both be labelled \"{label}\"; give the values distinct labels"
                    ),
                ));
            }
            runs.push(Run { label, configuration: ci, inputs, simulation, warnings, time_series: true });
        }
    }
    Ok(runs)
}

/// The simulation of a configuration with the study's settings (its strut, when it has one).
pub(crate) fn simulation_of(sim: &SimSettings, c: &Configuration) -> Simulation {
    Simulation { strut: c.strut.clone(), ..sim.simulation(c.inerter) }
}

/// The resolved inputs of a study's simulations, as `results.rs` documents them.
pub(crate) fn settings_json(s: &SimSettings) -> serde_json::Value {
    serde_json::json!({
        "vehicle": s.vehicle,
        "vehicle_preset": s.vehicle_preset,
        "road": road_json(&s.road),
        "duration": s.duration,
        "sample_rate": s.sample_rate,
        "solver": s.solver,
    })
}

/// A road's serde form (what keys it) with a measured profile's file named beside its
/// digest, as the inputs table shows it.
fn road_json(road: &crate::model::road::Road) -> serde_json::Value {
    use crate::model::road::Profile;
    let mut json = serde_json::to_value(road).unwrap_or_default();
    if let (Profile::Profile(measured), Some(profile)) =
        (&road.profile, json.get_mut("profile").and_then(|p| p.as_object_mut()))
    {
        profile.insert("file".into(), measured.file.clone().into());
    }
    json
}

/// The configurations as `results.rs` documents them, by label: each `{"inerter": ..}` (a
/// variable inerter with its flywheel) or `{"strut": "<the network in one line>"}`.
pub(crate) fn configurations_json(configurations: &[Configuration]) -> serde_json::Value {
    let map: serde_json::Map<String, serde_json::Value> = configurations
        .iter()
        .map(|c| match &c.strut {
            Some(s) => (c.label.clone(), serde_json::json!({ "strut": s.to_string() })),
            None => (c.label.clone(), inerter_json(&c.inerter, &c.flywheel_preset)),
        })
        .collect();
    map.into()
}

/// A configuration's inerter as the report's inputs show it; a variable inerter's model and
/// slider damping only when it is not the paper's.
pub(crate) fn inerter_json(inerter: &Inerter, preset: &Option<String>) -> serde_json::Value {
    match inerter {
        Inerter::None => serde_json::json!({ "inerter": "none" }),
        Inerter::Passive { inertance } => serde_json::json!({ "inerter": "passive", "inertance": inertance }),
        Inerter::Variable(v) => {
            let mut out = serde_json::json!({ "inerter": "variable", "flywheel": v.flywheel, "flywheel_preset": preset });
            if !v.model.is_quasi_static() {
                out["model"] = v.model.name().into();
            }
            if v.model == VariableModel::SliderDynamics {
                out["slider_damping"] = v.slider_damping.into();
            }
            out
        }
    }
}

/// The configuration name of the paper add-on's constant-inertance companions.
const COMPANION: &str = "Passive what-if";

fn companion_label(b: f64) -> String {
    format!("{COMPANION}, inerter.passive.inertance = {}", format_value(b))
}

/// The metrics a varied study draws against each varied input unless `figures:` says otherwise.
const DEFAULT_AGAINST: [&str; 2] = ["body_acceleration.rms", "dynamic_tire_load.rms"];
/// The summary table's metrics. The tyre load's peak is k_t times the step at t = 0 whatever
/// the suspension: not shown.
const SUMMARY_METRICS: [&str; 6] = [
    "body_acceleration.rms",
    "body_acceleration.peak",
    "dynamic_tire_load.rms",
    "suspension_travel.peak",
    "inertance.min",
    "inertance.max",
];

impl QuarterCarStudy {
    /// With `vary:`, the metrics against each varied input (or the spec's `figures:`), the
    /// table of every run, and the time plots. Without, the step-response layout of the paper's
    /// Figs 8-9 and Tables 5-6 for named configurations; unless `compare:` asks for a table of
    /// differences, then shown beside the time plots and the road.
    fn views(&self) -> Vec<View> {
        let differences =
            (!self.compare.is_empty()).then(|| Differences { metrics: self.compare.clone() }.into());
        let plots_and_road = || [TimePlots.into(), RoadFigures.into()];
        if self.vary.is_empty() {
            return match differences {
                Some(d) => [plots_and_road().to_vec(), vec![d, RideComfort.into()]].concat(),
                None => vec![StepResponse.into()],
            };
        }
        let default_y = || DEFAULT_AGAINST.map(String::from).to_vec();
        let against =
            |x: &String, y: Vec<String>| Against { x: x.clone(), y, labels: self.vary_labels.clone() }.into();
        let mut views: Vec<View> = if self.figures.is_empty() {
            self.vary.iter().map(|(x, _)| against(x, default_y())).collect()
        } else {
            self.figures.iter().map(|f| against(&f.x, f.y.clone())).collect()
        };
        views.push(Summary { metrics: SUMMARY_METRICS.map(String::from).to_vec() }.into());
        views.extend(differences);
        views.extend(plots_and_road());
        views.push(RideComfort.into());
        views
    }
}

impl super::StudyKind for QuarterCarStudy {
    /// One simulation per run: its time series, or its row of metrics for a run no view draws.
    fn tasks(&self) -> Vec<Planned> {
        let planned = |(i, r): (usize, &Run)| {
            let (kind, input) = if r.time_series {
                (crate::compute::SIMULATION, TaskInput::Simulation(r.simulation.clone()))
            } else {
                let summary = TaskInput::Summary { simulation: r.simulation.clone(), metrics: self.metrics };
                (crate::compute::RUN_SUMMARY, summary)
            };
            Planned { label: r.label.clone(), series: i, kind, input }
        };
        let mut out: Vec<Planned> = self.runs.iter().enumerate().map(planned).collect();
        for (i, &b) in self.companions.iter().enumerate() {
            out.push(Planned {
                label: companion_label(b),
                series: self.runs.len() + i,
                kind: crate::compute::SIMULATION,
                // A companion: the study's settings with a constant inertance b.
                input: TaskInput::Simulation(self.sim.simulation(Inerter::Passive { inertance: b })),
            });
        }
        out
    }

    /// A series per run; the tidy table has a row per run: its varied inputs, then every
    /// summary metric (`quantity::metric_names`) of its time series.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let mut inputs = settings_json(&self.sim);
        if self.vary_names.contains_key(VEHICLE_PRESET) {
            // The presets vary the vehicle: listed are the parameters every run shares.
            inputs["vehicle"] = super::vary::shared_vehicle(self.runs.iter().map(|r| &r.simulation.vehicle));
        }
        inputs["metrics"] = serde_json::json!(self.metrics);
        inputs["configurations"] = configurations_json(&self.configurations);
        if self.vary_names.contains_key(super::vary::FLYWHEEL_PRESET) {
            let runs = self.runs.iter().map(|r| {
                (self.configurations[r.configuration].label.as_str(), r.simulation.inerter.flywheel())
            });
            super::vary::shared_flywheels(&mut inputs["configurations"], runs);
        }
        let struts = !self.configurations.is_empty() && self.configurations.iter().all(|c| c.strut.is_some());
        if let Some(unused) = super::unused_inputs(struts, &[]) {
            inputs["unused"] = unused;
        }
        if !self.vary.is_empty() {
            inputs["vary"] = super::vary::vary_json(&self.vary, &self.vary_names);
            if self.zip {
                inputs["zip"] = true.into();
            }
            let struts = self.configurations.iter().filter_map(|c| c.strut.as_ref());
            if let Some(units) = strut_units(self.vary.iter().map(|(p, _)| p), struts) {
                inputs["units"] = units;
            }
        }
        let (run_tasks, companion_tasks) = tasks.split_at(self.runs.len().min(tasks.len()));
        let companions = self
            .companions
            .iter()
            .zip(companion_tasks)
            .map(|(&b, t)| {
                Ok(Series {
                    label: companion_label(b),
                    configuration: COMPANION.to_string(),
                    parameters: BTreeMap::from([("inerter.passive.inertance".to_string(), b)]),
                    keys: vec![t.key.clone()],
                    warnings: Vec::new(),
                    frame: frame(t)?,
                    source: source(t),
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        // A run without its time series has its metrics' row instead, taken aside here.
        let mut rows: Vec<Option<DataFrame>> = Vec::with_capacity(self.runs.len());
        let series = self
            .runs
            .iter()
            .zip(run_tasks)
            .map(|(r, t)| {
                let (frame, source) = if r.time_series {
                    rows.push(None);
                    (frame(t)?, source(t))
                } else {
                    rows.push(Some(frame(t)?));
                    (DataFrame::empty(), None)
                };
                Ok(Series {
                    label: r.label.clone(),
                    configuration: self.configurations[r.configuration].label.clone(),
                    parameters: r.inputs.clone(),
                    keys: vec![t.key.clone()],
                    warnings: r.warnings.clone(),
                    frame,
                    source,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let mut tidy = Tidy::default();
        let classes = iso_classes(&self.vary_labels);
        for (path, _) in &self.vary {
            super::vary::declare_cell(&mut tidy, path, &self.vary_names);
            if path == ROUGHNESS_PATH && classes.is_some() {
                tidy.declare_text(CLASS_PATH);
            }
        }
        for ((s, run), metrics) in series.iter().zip(&self.runs).zip(&rows) {
            let row = tidy.row(&s.configuration);
            for (path, _) in &self.vary {
                super::vary::set_cell(
                    &mut tidy,
                    row,
                    path,
                    s.parameters.get(path).copied(),
                    &self.vary_names,
                );
            }
            if let (Some(classes), Some(g)) = (&classes, s.parameters.get(ROUGHNESS_PATH)) {
                let letter = classes.iter().find(|(value, _)| value.to_bits() == g.to_bits());
                tidy.set_text(row, CLASS_PATH, letter.map(|(_, l)| l.as_str()));
            }
            let static_load = run.simulation.vehicle.static_tire_load();
            // Every metric: computed with the run, or streamed from the cache for a long series.
            let names = crate::quantity::metric_names_static();
            let values = match metrics {
                Some(m) => names
                    .iter()
                    .map(|n| super::column(m, n).map(|c| c.first().copied().unwrap_or(f64::NAN)))
                    .collect::<Result<Vec<f64>, String>>()?,
                None => s.summary(static_load, &self.metrics).map_err(|e| format!("{}: {e}", s.label))?,
            };
            for (name, value) in names.iter().zip(values) {
                tidy.set(row, name, Some(value));
            }
        }
        Ok(Assembled {
            inputs,
            series,
            summary: tidy.finish(name)?,
            varied: self.vary.iter().map(|(path, _)| path.clone()).collect(),
            views: self.views(),
            companions,
        })
    }
}
