//! Test support, not part of the API: builds the `StudyOutput`s of a directory of spec files by
//! calling the model directly, in exactly the shapes `results.rs` documents. It reads only what
//! the project's specs use; the real pipeline (spec validation, cache, parallel run) lives
//! elsewhere. Used by the report tests and to look at the rendered pages.

use crate::grid;
use crate::model::flywheel::FlywheelDesign;
use crate::model::metrics;
use crate::model::ode::Tolerances;
use crate::model::quarter_car::{simulate, Inerter, Vehicle};
use crate::model::road::Road;
use crate::results::{Series, StudyOutput};
use crate::spec::SimSettings;
use polars::prelude::{Column, DataFrame};
use serde_json::{json, Map, Value};
use serde_yaml::Value as Yaml;
use std::collections::BTreeMap;
use std::path::Path;

type Result<T> = std::result::Result<T, String>;

/// One `StudyOutput` per `*.yaml` in `experiments_dir` (sorted by file name); presets from
/// `experiments_dir/presets`. `spec_file` is given relative to the directory's parent.
pub fn outputs_from_specs(experiments_dir: &Path) -> Result<Vec<StudyOutput>> {
    let presets = |file: &str| -> Result<Yaml> { read_yaml(&experiments_dir.join("presets").join(file)) };
    let flywheels = presets("flywheels.yaml")?;
    let vehicles = presets("vehicles.yaml")?;
    let mut files: Vec<_> = std::fs::read_dir(experiments_dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    let root = experiments_dir.parent().unwrap_or(Path::new(""));
    files
        .iter()
        .map(|path| {
            let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
            let spec: Yaml =
                serde_yaml::from_slice(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
            let rel = path.strip_prefix(root).unwrap_or(path).to_string_lossy().replace('\\', "/");
            // Only the paper's studies: the fixture knows nothing of `vary:` in a quarter car.
            if text(&spec, "report").as_deref() != Some("paper") {
                return Ok(None);
            }
            study(&spec, &rel, blake3::hash(&bytes).to_hex().to_string(), &flywheels, &vehicles)
                .map(Some)
                .map_err(|e| format!("{rel}: {e}"))
        })
        .filter_map(|r| r.transpose())
        .collect()
}

fn read_yaml(path: &Path) -> Result<Yaml> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_yaml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn to_json(y: &Yaml) -> Result<Value> {
    serde_json::to_value(y).map_err(|e| e.to_string())
}

fn text(spec: &Yaml, key: &str) -> Option<String> {
    spec.get(key).and_then(Yaml::as_str).map(|s| s.trim().to_string())
}

/// A preset name or an inline map -> (resolved map, preset name).
fn resolve(v: &Yaml, presets: &Yaml) -> Result<(Value, Option<String>)> {
    match v {
        Yaml::String(name) => {
            let map = presets.get(name.as_str()).ok_or_else(|| format!("unknown preset `{name}`"))?;
            Ok((to_json(map)?, Some(name.clone())))
        }
        other => Ok((to_json(other)?, None)),
    }
}

/// A range map, a list, or a labelled map -> [(label, value)].
fn values(param: &str, v: &Yaml) -> Result<Vec<(String, f64)>> {
    // Grid points carry rounding noise (0.037500000000000006): labels show 12 significant digits.
    let labelled = |x: f64| (format!("{param} = {}", round12(x)), x);
    match v {
        Yaml::Sequence(items) => {
            items.iter().map(|i| i.as_f64().map(labelled).ok_or("not a number".into())).collect()
        }
        Yaml::Mapping(m) if m.contains_key("from") => {
            let f = |k: &str| v.get(k).and_then(Yaml::as_f64).ok_or(format!("range needs `{k}`"));
            Ok(grid::range(f("from")?, f("to")?, f("step")?)?.into_iter().map(labelled).collect())
        }
        Yaml::Mapping(m) => m
            .iter()
            .map(|(k, x)| {
                Ok((k.as_str().ok_or("label must be text")?.to_string(), x.as_f64().ok_or("not a number")?))
            })
            .collect(),
        _ => Err(format!("`{param}`: expected a list, a range or a labelled map")),
    }
}

fn round12(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn frame(columns: Vec<(&str, Vec<f64>)>) -> Result<DataFrame> {
    let height = columns.first().map_or(0, |c| c.1.len());
    DataFrame::new(height, columns.into_iter().map(|(n, v)| Column::new(n.into(), v)).collect())
        .map_err(|e| e.to_string())
}

fn study(
    spec: &Yaml,
    spec_file: &str,
    spec_hash: String,
    flywheels: &Yaml,
    vehicles: &Yaml,
) -> Result<StudyOutput> {
    let name = text(spec, "name").ok_or("no `name`")?;
    let kind = text(spec, "study").ok_or("no `study`")?;
    let mut out = StudyOutput {
        title: text(spec, "title").unwrap_or_else(|| name.clone()),
        report: text(spec, "report").unwrap_or_else(|| name.clone()),
        figure: spec.get("figure").and_then(Yaml::as_u64).map(|n| n as u32),
        note: text(spec, "note"),
        spec_file: spec_file.to_string(),
        spec_hash,
        inputs: Value::Null,
        paper: spec.get("paper").map(to_json).transpose()?.unwrap_or(Value::Null),
        series: Vec::new(),
        summary: DataFrame::default(),
        varied: Vec::new(),
        figures: Vec::new(),
        name,
        kind: kind.clone(),
    };
    match kind.as_str() {
        "inertance-sweep" => sweep(spec, flywheels, &mut out)?,
        "quarter-car" => quarter_car(spec, flywheels, vehicles, &mut out)?,
        "suspension-study" => suspension(spec, flywheels, vehicles, &mut out)?,
        other => return Err(format!("unknown study `{other}`")),
    }
    Ok(out)
}

fn design(map: &Value) -> Result<FlywheelDesign> {
    serde_json::from_value(map.clone()).map_err(|e| e.to_string())
}

fn sweep(spec: &Yaml, flywheels: &Yaml, out: &mut StudyOutput) -> Result<()> {
    let (fly, preset) = resolve(spec.get("flywheel").ok_or("no `flywheel`")?, flywheels)?;
    let base = design(&fly)?;
    let omega =
        values("omega", spec.get("omega").ok_or("no `omega`")?)?.into_iter().map(|v| v.1).collect::<Vec<_>>();
    let mut vary = Map::new();
    let mut cases = vec![(String::new(), BTreeMap::new())];
    if let Some(Yaml::Mapping(m)) = spec.get("vary") {
        let (param, v) = m.iter().next().ok_or("empty `vary`")?;
        let param = param.as_str().ok_or("parameter name must be text")?;
        let vals = values(param, v)?;
        vary.insert(param.into(), json!(vals.iter().map(|v| v.1).collect::<Vec<_>>()));
        cases =
            vals.into_iter().map(|(label, x)| (label, BTreeMap::from([(param.to_string(), x)]))).collect();
    }
    for (label, parameters) in cases {
        let mut d = base;
        for (k, v) in &parameters {
            d.set(k, *v).map_err(|e| e.to_string())?;
        }
        let warnings = d.check().map_err(|e| e.to_string())?.iter().map(|w| w.to_string()).collect();
        let states: Vec<_> = omega.iter().map(|&w| d.state_at(w)).collect();
        let col =
            |f: fn(&crate::model::flywheel::FlywheelState) -> f64| states.iter().map(f).collect::<Vec<f64>>();
        let frame = frame(vec![
            ("omega", col(|s| s.omega)),
            ("slider_position", col(|s| s.slider_position)),
            ("moment_of_inertia", col(|s| s.moment_of_inertia)),
            ("inertance", col(|s| s.inertance)),
        ])?;
        out.series.push(Series {
            configuration: label.clone(),
            label,
            parameters,
            keys: Vec::new(),
            warnings,
            frame,
        });
    }
    out.inputs = json!({"flywheel": fly, "flywheel_preset": preset, "omega": omega, "vary": vary});
    Ok(())
}

struct Common {
    sim: SimSettings,
    inputs: Map<String, Value>,
}

fn common(spec: &Yaml, vehicles: &Yaml) -> Result<Common> {
    let (veh, preset) = resolve(spec.get("vehicle").ok_or("no `vehicle`")?, vehicles)?;
    let road_json = to_json(spec.get("road").ok_or("no `road`")?)?;
    let road: Road = serde_json::from_value(road_json.clone()).map_err(|e| e.to_string())?;
    let duration = spec.get("duration").and_then(Yaml::as_f64).ok_or("no `duration`")?;
    let sample_rate = spec.get("sample_rate").and_then(Yaml::as_f64).ok_or("no `sample_rate`")?;
    let mut tolerances = Tolerances::default();
    if let Some(s) = spec.get("solver") {
        tolerances = serde_json::from_value(to_json(s)?).map_err(|e| e.to_string())?;
    }
    let mut inputs = Map::new();
    inputs.insert("vehicle".into(), veh.clone());
    inputs.insert("vehicle_preset".into(), json!(preset.clone()));
    inputs.insert("road".into(), road_json);
    inputs.insert("duration".into(), json!(duration));
    inputs.insert("sample_rate".into(), json!(sample_rate));
    inputs.insert("solver".into(), serde_json::to_value(tolerances).map_err(|e| e.to_string())?);
    let vehicle: Vehicle = serde_json::from_value(veh).map_err(|e| e.to_string())?;
    let sim =
        SimSettings { vehicle, vehicle_preset: preset, road, duration, sample_rate, solver: tolerances };
    Ok(Common { sim, inputs })
}

fn quarter_car(spec: &Yaml, flywheels: &Yaml, vehicles: &Yaml, out: &mut StudyOutput) -> Result<()> {
    let c = common(spec, vehicles)?;
    let mut inputs = c.inputs.clone();
    let settings: metrics::MetricSettings = match spec.get("metrics") {
        Some(m) => serde_json::from_value(to_json(m)?).map_err(|e| e.to_string())?,
        None => metrics::MetricSettings::default(),
    };
    inputs.insert("metrics".into(), serde_json::to_value(settings).map_err(|e| e.to_string())?);
    let Some(Yaml::Mapping(configs)) = spec.get("configurations") else {
        return Err("no `configurations`".into());
    };
    let mut resolved = Map::new();
    for (label, config) in configs {
        let label = label.as_str().ok_or("configuration names must be text")?.to_string();
        let inerter = config.get("inerter").ok_or("configuration needs `inerter`")?;
        let (model, json) = match inerter {
            Yaml::String(s) if s == "none" => (Inerter::None, json!({"inerter": "none"})),
            _ if inerter.get("passive").is_some() => {
                let b = inerter["passive"]
                    .get("inertance")
                    .and_then(Yaml::as_f64)
                    .ok_or("passive needs `inertance`")?;
                (Inerter::Passive { inertance: b }, json!({"inerter": "passive", "inertance": b}))
            }
            _ if inerter.get("variable").is_some() => {
                let (fly, preset) = resolve(
                    inerter["variable"].get("flywheel").ok_or("variable needs `flywheel`")?,
                    flywheels,
                )?;
                (
                    Inerter::Variable { flywheel: design(&fly)? },
                    json!({"inerter": "variable", "flywheel": fly, "flywheel_preset": preset}),
                )
            }
            _ => return Err(format!("configuration `{label}`: unknown inerter")),
        };
        let r = simulate(&c.sim.simulation(model)).map_err(|e| e.to_string())?;
        let frame = frame(vec![
            ("time", r.time),
            ("body_acceleration", r.body_acceleration),
            ("dynamic_tire_load", r.dynamic_tire_load),
            ("suspension_travel", r.suspension_travel),
            ("inertance", r.inertance),
            ("flywheel_speed", r.flywheel_speed),
        ])?;
        let warnings = r.warnings.iter().map(|w| w.to_string()).collect();
        out.series.push(Series {
            configuration: label.clone(),
            label: label.clone(),
            parameters: BTreeMap::new(),
            keys: Vec::new(),
            warnings,
            frame,
        });
        resolved.insert(label, json);
    }
    inputs.insert("configurations".into(), Value::Object(resolved));
    out.inputs = Value::Object(inputs);
    Ok(())
}

fn suspension(spec: &Yaml, flywheels: &Yaml, vehicles: &Yaml, out: &mut StudyOutput) -> Result<()> {
    let c = common(spec, vehicles)?;
    let (fly, preset) = resolve(spec.get("flywheel").ok_or("no `flywheel`")?, flywheels)?;
    let base = design(&fly)?;
    let Some(Yaml::Mapping(params)) = spec.get("parameters") else { return Err("no `parameters`".into()) };
    let mut listed = Map::new();
    for (param, v) in params {
        let param = param.as_str().ok_or("parameter names must be text")?;
        let vals: Vec<f64> = values(param, v)?.into_iter().map(|v| v.1).collect();
        let mut cols: [Vec<f64>; 6] = Default::default();
        // sentence -> the values whose designs it applies to
        let mut warned: Vec<(String, Vec<String>)> = Vec::new();
        for &x in &vals {
            let mut d = base;
            d.set(param, x).map_err(|e| e.to_string())?;
            let r = simulate(&c.sim.simulation(Inerter::Variable { flywheel: d }))
                .map_err(|e| format!("{param} = {x}: {e}"))?;
            for w in r.warnings.iter().map(|w| w.to_string()) {
                match warned.iter_mut().find(|(text, _)| *text == w) {
                    Some((_, at)) => at.push(round12(x).to_string()),
                    None => warned.push((w, vec![round12(x).to_string()])),
                }
            }
            let fold = |f: fn(f64, f64) -> f64, init| r.inertance.iter().copied().fold(init, f);
            let row = [
                x,
                metrics::rms(&r.body_acceleration),
                metrics::rms(&r.dynamic_tire_load),
                metrics::peak(&r.suspension_travel),
                fold(f64::min, f64::INFINITY),
                fold(f64::max, f64::NEG_INFINITY),
            ];
            for (col, v) in cols.iter_mut().zip(row) {
                col.push(v);
            }
        }
        let [value, ba, dtl, travel, b_min, b_max] = cols;
        let frame = frame(vec![
            ("value", value),
            ("rms_body_acceleration", ba),
            ("rms_dynamic_tire_load", dtl),
            ("peak_suspension_travel", travel),
            ("min_inertance", b_min),
            ("max_inertance", b_max),
        ])?;
        let warnings =
            warned.into_iter().map(|(w, at)| format!("{w} ({param} = {})", at.join(", "))).collect();
        listed.insert(param.to_string(), json!(vals));
        out.series.push(Series {
            configuration: param.to_string(),
            label: param.to_string(),
            parameters: BTreeMap::new(),
            keys: Vec::new(),
            warnings,
            frame,
        });
    }
    let mut inputs = c.inputs;
    inputs.insert("flywheel".into(), fly);
    inputs.insert("flywheel_preset".into(), json!(preset));
    inputs.insert("parameters".into(), Value::Object(listed));
    out.inputs = Value::Object(inputs);
    Ok(())
}
