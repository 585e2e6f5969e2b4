//! `study: identification`: what a built device is, from test-rig records. Each candidate
//! model (`device:`, or several under `models:`) is a device in the strut language whose
//! values are held or written `fit`; its fitted parameters are estimated from every record at
//! once by weighted least squares (`identify::fit`), with standard errors, 95 % intervals,
//! correlations and identifiability, each record's residual RMS, NRMSE, AIC and BIC, and the
//! apparent inertance and damping of each record's fundamental, measured and fitted.
//!
//! The records (`data:`, CSV files relative to the spec's folder) are read and checked when
//! the spec is, every defect located in its file; their bytes' blake3 keys the fit, so an
//! edited record recomputes and an untouched one does not. Each model is two tasks: its
//! statistics and its fitted samples (`identify::task`).
//!
//! Four forms are fitted: a parallel of inerter, damper, spring and regularised Coulomb
//! friction (no internal state: the force is linear in the parameters); a parallel that also
//! holds the paper's variable inerter (any flywheel value `fit`), Dahl or Bouc-Wen friction,
//! or a `series` of a `backlash` and the device behind it (simulated under the measured motion
//! and fitted by Levenberg-Marquardt, `identify::device`, `identify::backlash`); and a
//! top-level `series` of a spring and an inerter (its node an internal state,
//! `identify::series`). Other networks with internal states are refused by name. A candidate
//! that cannot be fitted (its start not formed, the optimiser not converged) is reported as
//! not fitted beside the others, not the run's error. `truth:` (the device a virtual rig's
//! records were made with) is shown beside the fitted values in the report; it keys nothing.

use super::{Assembled, Planned};
use crate::compute::TaskInput;
use crate::identify::device::{Device, Free, Part, Slot};
use crate::identify::fit::{Parameter, Term};
use crate::identify::records::read_record;
use crate::identify::rig::DEFAULT_SMOOTHING;
use crate::identify::task::{Failure, Guess, Identification, KeyedRecord, Statistic, Statistics};
use crate::plan::Task;
use crate::report::views::identification::{IdentificationViews, RigTruth};
use crate::results::{Series, StudyOutput};
use crate::spec::schema::{k, Key, REQ};
use crate::spec::{describe, format_value, join, p, unknown, Doc, Presets, Rule, SpecError};
use polars::prelude::{Column, DataFrame};
use serde_yaml::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The keys of this kind's specs and of its device nodes (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("identification", "data", "list of CSV file paths", "-", REQ),
    k("identification", "device", "device map", "-", "one of `device` and `models`"),
    k("identification", "models", "map: label to device map", "-", "one of `device` and `models`"),
    k("identification", "truth", "device map, every value a number", "-", "none"),
    k("device", "inerter", "number, `fit` or fit map", "kg", ONE_OF),
    k("device", "damper", "number, `fit` or fit map", "N s/m", ONE_OF),
    k("device", "spring", "number, `fit` or fit map", "N/m", ONE_OF),
    k("device", "coulomb", "number, `fit`, fit map or coulomb map", "N", ONE_OF),
    k("device", "variable_inerter", "variable_inerter map, flywheel values may be `fit`", "-", ONE_OF),
    k("device", "dahl", "dahl map", "-", ONE_OF),
    k("device", "bouc_wen", "bouc_wen map", "-", ONE_OF),
    k("device", "parallel", "list of device maps", "-", ONE_OF),
    k(
        "device",
        "series",
        "list of a spring and an inerter, or of a backlash and the device behind it",
        "-",
        ONE_OF,
    ),
    k("device", "backlash", "backlash map, first in a `series`", "-", ONE_OF),
    k("device", "name", "name ([a-z][a-z0-9_]*)", "-", "the element's key"),
    k("dahl", "stiffness", "number, `fit` or fit map", "N/m", REQ),
    k("dahl", "force", "number, `fit` or fit map", "N", REQ),
    k("bouc_wen", "stiffness", "number, `fit` or fit map", "N/m", REQ),
    k("bouc_wen", "a", "number, `fit` or fit map", "-", "1"),
    k("bouc_wen", "beta", "number, `fit` or fit map", "m^-n", REQ),
    k("bouc_wen", "gamma", "number, `fit` or fit map", "m^-n", REQ),
    k("bouc_wen", "n", "number, `fit` or fit map", "-", "1"),
    k("backlash", "gap", "number, `fit` or fit map", "m", REQ),
    k("backlash", "stiffness", "number, `fit` or fit map", "N/m", REQ),
    k("backlash", "damping", "number, `fit` or fit map", "s/m", REQ),
    k("coulomb", "force", "number, `fit` or fit map", "N", REQ),
    k("coulomb", "smoothing", "number", "m/s", "0.0001"),
    k("fit", "initial", "number", "SI", "none"),
    k("fit", "bounds", "[low, high]", "SI", "none"),
];

/// A device map holds one of its element keys.
const ONE_OF: &str = "one of the ten";

/// The `identification` kind in the registry ([`super::KINDS`]).
pub const KIND: super::Kind = super::Kind {
    name: "identification",
    keys: KEYS,
    parse: |doc, fields, presets, _paper| Ok(Box::new(parse(doc, fields, presets)?)),
};

/// The label of the one model a spec gives as `device:`.
pub const DEVICE_LABEL: &str = "device";

/// The elements a device may hold, with their terms' units.
const ELEMENTS: [&str; 4] = ["inerter", "damper", "spring", "coulomb"];

/// Elements of the strut language (and of the issue) the fit does not take yet: they have
/// internal states.
const WITH_STATES: [&str; 3] = ["series", "backlash", "lugre"];

/// Whether a device map is a `series` whose first element is a `backlash`: a dead band in
/// series with the device behind it (`identify::backlash`), fitted as a simulated part.
fn is_backlash_series(v: &Value) -> bool {
    v.get("series")
        .and_then(Value::as_sequence)
        .and_then(|items| items.first())
        .is_some_and(|first| first.get("backlash").is_some())
}

/// Elements whose force is not linear in their parameters or that have states: a model with
/// one is simulated and fitted by Levenberg-Marquardt (`identify::device`).
const SIMULATED: [&str; 3] = ["variable_inerter", "dahl", "bouc_wen"];
// (A top-level `series` of a spring and an inerter is fitted: `series_model`.)

/// One candidate model: its label, the device in one line, its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub label: String,
    pub description: String,
    pub parameters: Vec<Guess>,
    /// A spring and an inerter in series (`identify::series`), not a parallel.
    pub series: bool,
    /// A parallel with a simulated element (`identify::device`); `parameters` is then empty.
    pub device: Option<Device>,
}

impl Model {
    /// What each fitted parameter is, in the spec's order (`Part::roles`: `inertance`,
    /// `dahl.force`, `backlash.gap` ...); a series spring and inerter's `series.<term>`.
    pub fn roles(&self) -> Vec<String> {
        match &self.device {
            Some(d) => {
                let mut roles = vec![String::new(); d.free.len()];
                for (role, slot) in d.parts.iter().flat_map(|p| p.roles()) {
                    if let Slot::Free(i) = slot {
                        roles[i] = role;
                    }
                }
                roles
            }
            None => self
                .parameters
                .iter()
                .filter(|g| g.parameter.value.is_none())
                .map(|g| {
                    let term = g.parameter.term.name();
                    if self.series {
                        format!("series.{term}")
                    } else {
                        term.to_string()
                    }
                })
                .collect(),
        }
    }

    /// The fitted parameters in the spec's order.
    pub fn free(&self) -> Vec<Free> {
        match &self.device {
            Some(d) => d.free.clone(),
            None => self
                .parameters
                .iter()
                .filter(|g| g.parameter.value.is_none())
                .map(|g| Free {
                    name: g.parameter.name.clone(),
                    unit: g.parameter.term.unit(),
                    initial: g.initial,
                    bounds: g.bounds,
                })
                .collect(),
        }
    }
}

/// A parsed identification study.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentificationStudy {
    /// Each record's file as the spec names it (relative to the spec's folder).
    pub files: Vec<String>,
    pub records: Arc<Vec<KeyedRecord>>,
    pub models: Vec<Model>,
    /// `truth:`, the device the records were made with (a virtual rig's), if known.
    pub truth: Option<Truth>,
}

/// The device a rig's records were made with (`truth:`, every value a number, as
/// `inerterlab rig --device` takes it): the report shows its values and apparent inertance
/// and damping beside the fitted ones. It keys nothing: the fit does not read it.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// The device in one line of YAML's flow form, as the spec gives it.
    pub text: String,
    pub device: Device,
}

impl Truth {
    /// The value of each role (`Part::roles`) the device has once: a linear term's summed over
    /// its elements (two dampers in parallel are one of their sum), any other given twice
    /// left out (which one a fitted value is would be a guess).
    pub fn values(&self) -> BTreeMap<String, f64> {
        let mut seen: BTreeMap<String, (f64, usize)> = BTreeMap::new();
        for part in &self.device.parts {
            let linear = matches!(part, Part::Term { .. });
            for (role, slot) in part.roles() {
                let entry = seen.entry(role).or_insert((0.0, 0));
                entry.0 += slot.at(&[]);
                entry.1 += if linear { 0 } else { 1 };
            }
        }
        seen.into_iter().filter(|(_, (_, n))| *n <= 1).map(|(role, (v, _))| (role, v)).collect()
    }
}

/// A YAML value in one line of flow form (`{parallel: [{inerter: 300}, {damper: 150}]}`).
fn flow(v: &Value) -> String {
    match v {
        Value::Mapping(m) => {
            let items: Vec<String> = m.iter().map(|(k, v)| format!("{}: {}", flow(k), flow(v))).collect();
            format!("{{{}}}", items.join(", "))
        }
        Value::Sequence(items) => format!("[{}]", items.iter().map(flow).collect::<Vec<_>>().join(", ")),
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Tagged(t) => flow(&t.value),
        Value::Null => "null".into(),
    }
}

/// `truth:`: the device, every value held, parsed as the rig parses `--device`.
fn truth(doc: &Doc, v: &Value) -> Result<Truth, SpecError> {
    let device = crate::identify::rig::parse_device_value(v)
        .map_err(|e| doc.error(&p(&["truth"]), false, format!("the rig's device: {e}")))?;
    Ok(Truth { text: flow(v), device })
}

pub(crate) fn parse(
    doc: &Doc,
    f: &BTreeMap<String, &Value>,
    presets: &Presets,
) -> Result<IdentificationStudy, SpecError> {
    let (files, records) = data(doc, doc.required(f, "data")?, &presets.root)?;
    let models = match (f.get("device"), f.get("models")) {
        (Some(v), None) => vec![model(doc, DEVICE_LABEL, v, &p(&["device"]), presets)?],
        (None, Some(v)) => {
            let mpath = p(&["models"]);
            let entries = doc.entries(v, &mpath, "a map of model labels to devices")?;
            if entries.is_empty() {
                return Err(doc.error(&mpath, false, "no models: give at least one"));
            }
            entries
                .iter()
                .map(|(label, v)| model(doc, label, v, &join(&mpath, label), presets))
                .collect::<Result<Vec<_>, _>>()?
        }
        (Some(_), Some(_)) => {
            return Err(doc.error(&p(&["models"]), true, "give `device` or `models`, not both"))
        }
        (None, None) => {
            return Err(doc.error(&[], false, "missing the model: give `device` (one) or `models` (several)"))
        }
    };
    if let Some(m) = models.iter().find(|m| m.series) {
        let frequencies: Vec<f64> = records.iter().map(|r| r.frequency).collect();
        let distinct = frequencies.iter().any(|f| (f / frequencies[0] - 1.0).abs() > 0.01);
        if !distinct {
            let at = if f.contains_key("models") { p(&["models", &m.label]) } else { p(&["device"]) };
            return Err(doc.error(
                &at,
                false,
                "a series spring and inerter needs records at two drive frequencies at least: its start is the line 1/b_app = 1/b − ω²/k through them",
            ));
        }
    }
    let truth = f.get("truth").map(|v| truth(doc, v)).transpose()?;
    Ok(IdentificationStudy { files, records: Arc::new(records), models, truth })
}

/// The folder a spec's relative paths start from: the spec file's own.
fn spec_folder(doc: &Doc, root: &Path) -> PathBuf {
    let file = Path::new(doc.file());
    let dir = file.parent().unwrap_or(Path::new(""));
    let under_root = root.join(dir);
    if file.is_absolute() || under_root.is_dir() {
        under_root
    } else {
        dir.to_path_buf()
    }
}

/// `data:`: every record read and checked, with its blake3 and drive frequency.
fn data(doc: &Doc, v: &Value, root: &Path) -> Result<(Vec<String>, Vec<KeyedRecord>), SpecError> {
    let dpath = p(&["data"]);
    let items = match v {
        Value::Sequence(items) if !items.is_empty() => items,
        other => {
            return Err(doc.error(
                &dpath,
                false,
                format!("expected a list of record files (CSV), got {}", describe(other)),
            ))
        }
    };
    let folder = spec_folder(doc, root);
    let (mut files, mut records) = (Vec::new(), Vec::new());
    for (i, item) in items.iter().enumerate() {
        let at = join(&dpath, &i.to_string());
        let file = doc.string(item, &at)?;
        if files.contains(&file) {
            return Err(doc.error(&at, false, format!("`{file}` is listed twice")));
        }
        let path = folder.join(&file);
        let record = read_record(&path).map_err(|e| {
            let line = if e.line > 0 { format!(":{}", e.line) } else { String::new() };
            doc.error(&at, false, format!("record {file}{line}: {}", e.message))
        })?;
        let bytes = std::fs::read(&path).map_err(|e| doc.error(&at, false, format!("record {file}: {e}")))?;
        let blake3 = blake3::hash(&bytes).to_hex().to_string();
        doc.read_file(&file, &blake3);
        let Some(frequency) = crate::identify::apparent::drive_frequency(&record.time, &record.displacement)
        else {
            return Err(doc.error(
                &at,
                false,
                format!(
                    "record {file}: its displacement crosses its mean fewer than three times: less than one period of a drive, too short to fit or to read a fundamental from"
                ),
            ));
        };
        files.push(file);
        records.push(KeyedRecord { record, blake3, frequency });
    }
    Ok((files, records))
}

/// One candidate device at `path`.
fn model(doc: &Doc, label: &str, v: &Value, path: &[String], presets: &Presets) -> Result<Model, SpecError> {
    if let Value::Mapping(m) = v {
        if m.contains_key("series") && !is_backlash_series(v) {
            return series_model(doc, label, v, path);
        }
    }
    let mut parameters = Vec::new();
    let mut texts: Vec<String> = Vec::new();
    let elements: Vec<(Value, Vec<String>)> = match v {
        Value::Mapping(m) if m.contains_key("parallel") => {
            if m.len() != 1 {
                return Err(doc.error(path, false, "a `parallel` node has no other keys"));
            }
            let ppath = join(path, "parallel");
            match v.get("parallel").unwrap_or(&Value::Null) {
                Value::Sequence(items) if !items.is_empty() => items
                    .iter()
                    .enumerate()
                    .map(|(i, item)| (item.clone(), join(&ppath, &i.to_string())))
                    .collect(),
                other => {
                    return Err(doc.error(
                        &ppath,
                        false,
                        format!("expected a non-empty list of device maps, got {}", describe(other)),
                    ))
                }
            }
        }
        other => vec![(other.clone(), path.to_vec())],
    };
    // Every element is also kept as a part of a simulated device, which a model with a
    // simulated element is fitted as.
    let (mut parts, mut free): (Vec<Part>, Vec<Free>) = (Vec::new(), Vec::new());
    for (element, at) in &elements {
        let unique = |name: &str, free: &[Free], parameters: &[Guess]| {
            if free.iter().any(|f| f.name == name) || parameters.iter().any(|g| g.parameter.name == name) {
                let message = format!("a second parameter named `{name}`: give each element its own `name:`");
                return Err(doc.error(at, false, message));
            }
            Ok(())
        };
        let before = free.len();
        if let Some((part, text)) = simulated_element(doc, element, at, presets, &mut free)? {
            for i in before..free.len() {
                unique(&free[i].name, &free[..i], &parameters)?;
            }
            parts.push(part);
            texts.push(text);
            continue;
        }
        let (guess, text) = element_of(doc, element, at)?;
        unique(&guess.parameter.name, &free, &parameters)?;
        let value = slot_of(&guess, &mut free);
        parts.push(Part::Term { term: guess.parameter.term, value });
        parameters.push(guess);
        texts.push(text);
    }
    if free.is_empty() {
        return Err(doc.error(path, false, "nothing to fit: write `fit` for at least one value"));
    }
    let description =
        if texts.len() == 1 { texts.remove(0) } else { format!("parallel({})", texts.join(", ")) };
    let device = Device { parts, free };
    if device.is_linear() {
        return Ok(Model { label: label.to_string(), description, parameters, series: false, device: None });
    }
    Ok(Model {
        label: label.to_string(),
        description,
        parameters: Vec::new(),
        series: false,
        device: Some(device),
    })
}

/// A `variable_inerter`, `dahl` or `bouc_wen` element as a part of a simulated device, its
/// fitted values appended to `free`; `None` for any other element.
fn simulated_element(
    doc: &Doc,
    v: &Value,
    path: &[String],
    presets: &Presets,
    free: &mut Vec<Free>,
) -> Result<Option<(Part, String)>, SpecError> {
    let Value::Mapping(m) = v else { return Ok(None) };
    if is_backlash_series(v) {
        return backlash_series(doc, v, path, free).map(Some);
    }
    let Some(&keyword) = SIMULATED.iter().find(|k| m.contains_key(**k)) else { return Ok(None) };
    let keys: Vec<&Key> =
        KEYS.iter().filter(|k| k.group == "device" && (k.key == keyword || k.key == "name")).collect();
    let fields = doc.strict_in(v, path, "device element", &keys)?;
    let given = fields.get("name").map(|n| parameter_name(doc, n, &join(path, "name"))).transpose()?;
    let vpath = join(path, keyword);
    let value = fields[keyword];
    // A fitted value: held, or the next fitted parameter, named `<name or element>_<key>`.
    let mut slot = |doc: &Doc, v: &Value, key: &str, at: &[String], rule: Rule, unit: &'static str| {
        let (held, initial, bounds) = fit_value(doc, v, at, rule, unit)?;
        let shown = match held {
            Some(x) => format!("{key} = {} {unit}", format_value(x)),
            None => format!("{key} = fit"),
        };
        Ok::<_, SpecError>(match held {
            Some(x) => (Slot::Held(x), shown),
            None => {
                let prefix = given.clone().unwrap_or_else(|| keyword.to_string());
                free.push(Free { name: format!("{prefix}_{key}"), unit, initial, bounds });
                (Slot::Free(free.len() - 1), shown)
            }
        })
    };
    let (part, text) = match keyword {
        "dahl" | "bouc_wen" => {
            let group_keys: Vec<&Key> = KEYS.iter().filter(|k| k.group == keyword).collect();
            let f = doc.strict_in(value, &vpath, keyword, &group_keys)?;
            let mut shown = Vec::new();
            let mut get = |key: &str, default: Option<f64>| -> Result<Slot, SpecError> {
                let unit = crate::spec::schema::unit(keyword, key);
                let at = join(&vpath, key);
                match (f.get(key), default) {
                    (Some(x), _) => {
                        let rule = if key == "stiffness" || key == "force" || key == "n" {
                            Rule::Positive
                        } else {
                            Rule::Any
                        };
                        let (s, text) = slot(doc, x, key, &at, rule, unit)?;
                        shown.push(text);
                        Ok(s)
                    }
                    (None, Some(d)) => Ok(Slot::Held(d)),
                    (None, None) => Err(doc.error(&vpath, false, format!("missing `{key}`"))),
                }
            };
            let part = if keyword == "dahl" {
                Part::Dahl { stiffness: get("stiffness", None)?, force: get("force", None)? }
            } else {
                Part::BoucWen {
                    stiffness: get("stiffness", None)?,
                    a: get("a", Some(1.0))?,
                    beta: get("beta", None)?,
                    gamma: get("gamma", None)?,
                    n: get("n", Some(1.0))?,
                }
            };
            (part, format!("{keyword}({})", shown.join(", ")))
        }
        _ => variable_inerter(doc, value, &vpath, presets, given.as_deref(), free)?,
    };
    Ok(Some((part, text)))
}

/// A linear element's slot in a simulated device: its held value, or its parameter appended
/// to `free`.
fn slot_of(guess: &Guess, free: &mut Vec<Free>) -> Slot {
    match guess.parameter.value {
        Some(x) => Slot::Held(x),
        None => {
            free.push(Free {
                name: guess.parameter.name.clone(),
                unit: guess.parameter.term.unit(),
                initial: guess.initial,
                bounds: guess.bounds,
            });
            Slot::Free(free.len() - 1)
        }
    }
}

/// A `series` of a `backlash` and the device behind it (an `inerter`, or a `parallel` of one
/// inerter with a `damper` and a `spring`), its fitted values appended to `free`: the gap and
/// the contact's stiffness and damping named `<name or backlash>_gap`, `_stiffness`,
/// `_damping`, the others by their elements.
fn backlash_series(
    doc: &Doc,
    v: &Value,
    path: &[String],
    free: &mut Vec<Free>,
) -> Result<(Part, String), SpecError> {
    if v.as_mapping().is_some_and(|m| m.len() != 1) {
        return Err(doc.error(path, false, "a `series` node has no other keys"));
    }
    let spath = join(path, "series");
    let items = match v.get("series") {
        Some(Value::Sequence(items)) if items.len() == 2 => items,
        _ => {
            return Err(doc.error(
                &spath,
                false,
                "a backlash in series is a list of two: the `backlash` and the device behind it (an `inerter`, or a `parallel` of an inerter, a damper and a spring)",
            ))
        }
    };
    let bpath = join(&spath, "0");
    let keys: Vec<&Key> =
        KEYS.iter().filter(|k| k.group == "device" && (k.key == "backlash" || k.key == "name")).collect();
    let fields = doc.strict_in(&items[0], &bpath, "device element", &keys)?;
    let prefix = match fields.get("name") {
        Some(n) => parameter_name(doc, n, &join(&bpath, "name"))?,
        None => "backlash".to_string(),
    };
    let gpath = join(&bpath, "backlash");
    let group: Vec<&Key> = KEYS.iter().filter(|k| k.group == "backlash").collect();
    let f = doc.strict_in(fields["backlash"], &gpath, "backlash", &group)?;
    let mut shown = Vec::new();
    let mut slot = |key: &str, rule: Rule, at: &[String], v: &Value, name: String, unit: &'static str| {
        let (held, initial, bounds) = fit_value(doc, v, at, rule, unit)?;
        Ok::<_, SpecError>(match held {
            Some(x) => {
                shown.push(format!("{key} = {} {unit}", format_value(x)));
                Slot::Held(x)
            }
            None => {
                shown.push(format!("{key} = fit"));
                free.push(Free { name, unit, initial, bounds });
                Slot::Free(free.len() - 1)
            }
        })
    };
    let mut contact = [Slot::Held(0.0); 3];
    for (i, key) in ["gap", "stiffness", "damping"].into_iter().enumerate() {
        let value = f.get(key).ok_or_else(|| doc.error(&gpath, false, format!("missing `{key}`")))?;
        let rule = if key == "stiffness" { Rule::Positive } else { Rule::NonNegative };
        let unit = crate::spec::schema::unit("backlash", key);
        contact[i] = slot(key, rule, &join(&gpath, key), value, format!("{prefix}_{key}"), unit)?;
    }
    // The device behind the play: its elements, each an inerter, a damper or a spring.
    let dpath = join(&spath, "1");
    let behind: Vec<(Value, Vec<String>)> = match items[1].get("parallel") {
        Some(Value::Sequence(list)) if items[1].as_mapping().is_some_and(|m| m.len() == 1) => list
            .iter()
            .enumerate()
            .map(|(i, e)| (e.clone(), join(&join(&dpath, "parallel"), &i.to_string())))
            .collect(),
        _ => vec![(items[1].clone(), dpath.clone())],
    };
    let mut node = [None::<Slot>; 3];
    let mut texts = Vec::new();
    for (element, at) in &behind {
        let (guess, text) = element_of(doc, element, at)?;
        let place = match guess.parameter.term {
            Term::Inertance => 0,
            Term::Damping => 1,
            Term::Stiffness => 2,
            Term::Coulomb { .. } => {
                return Err(doc.error(
                    at,
                    false,
                    "behind a backlash: an inerter, a damper and a spring, one each",
                ))
            }
        };
        if node[place].is_some() {
            return Err(doc.error(
                at,
                false,
                "behind a backlash: an inerter, a damper and a spring, one each",
            ));
        }
        if free.iter().any(|f| f.name == guess.parameter.name) {
            let message = format!(
                "a second parameter named `{}`: give each element its own `name:`",
                guess.parameter.name
            );
            return Err(doc.error(at, false, message));
        }
        node[place] = Some(slot_of(&guess, free));
        texts.push(text);
    }
    let Some(inertance) = node[0] else {
        return Err(doc.error(&dpath, false, "behind a backlash: an inerter is needed (the node's mass)"));
    };
    if matches!(inertance, Slot::Held(b) if b <= 0.0) {
        return Err(doc.error(&dpath, false, "behind a backlash: the inerter must be > 0 kg"));
    }
    let part = Part::Backlash {
        gap: contact[0],
        contact: contact[1],
        contact_damping: contact[2],
        inertance,
        damping: node[1].unwrap_or(Slot::Held(0.0)),
        stiffness: node[2].unwrap_or(Slot::Held(0.0)),
    };
    let text = format!("series(backlash({}), {})", shown.join(", "), texts.join(", "));
    Ok((part, text))
}

/// A `variable_inerter` element: its map as the strut language's, any of its flywheel's values
/// written `fit` (started from `initial`, else the flywheel's `preset`), in the quasi-static
/// (the paper's) or the momentum model.
fn variable_inerter(
    doc: &Doc,
    v: &Value,
    path: &[String],
    presets: &Presets,
    name: Option<&str>,
    free: &mut Vec<Free>,
) -> Result<(Part, String), SpecError> {
    use crate::model::flywheel::FlywheelDesign;
    use crate::model::variable_inerter::VariableModel;
    let keys: Vec<&Key> = crate::spec::strut::KEYS.iter().filter(|k| k.group == "variable_inerter").collect();
    let fields = doc.strict_in(v, path, "variable_inerter", &keys)?;
    let fpath = join(path, "flywheel");
    let flywheel = fields.get("flywheel").ok_or_else(|| doc.error(path, false, "missing `flywheel`"))?;
    let mut given = (*flywheel).clone();
    let mut fitted = Vec::new();
    let mut shown = Vec::new();
    if let Value::Mapping(map) = flywheel {
        let preset =
            map.get("preset").and_then(Value::as_str).and_then(|n| presets.flywheels.get(n)).copied();
        for (key, value) in map {
            let Some(key) = key.as_str() else { continue };
            let is_fit = matches!(value, Value::String(s) if s == "fit")
                || matches!(value, Value::Mapping(m) if m.contains_key("fit"));
            if !is_fit || !FlywheelDesign::PARAMETERS.contains(&key) {
                continue;
            }
            let at = join(&fpath, key);
            if key == "slot_count" {
                return Err(doc.error(&at, false, "a whole number of slots is held, not fitted"));
            }
            let unit = crate::spec::schema::unit("flywheel", key);
            let (_, initial, bounds) = fit_value(doc, value, &at, Rule::Positive, unit)?;
            let start = initial.or_else(|| preset.and_then(|d| d.get(key))).ok_or_else(|| {
                doc.error(
                    &at,
                    false,
                    "give `{ fit: { initial: x } }` or the flywheel's `preset` to start from",
                )
            })?;
            if let Some(m) = given.as_mapping_mut() {
                m.insert(Value::String(key.into()), Value::Number(start.into()));
            }
            let id = name.map_or(key.to_string(), |n| format!("{n}_{key}"));
            free.push(Free { name: id, unit, initial: Some(start), bounds });
            fitted.push((key.to_string(), free.len() - 1));
            shown.push(format!("{key} = fit"));
        }
    }
    let mut element = v.clone();
    if let Some(m) = element.as_mapping_mut() {
        m.insert(Value::String("flywheel".into()), given);
    }
    let (inerter, preset, _) = doc.variable_inerter(&element, path, ("variable_inerter", &keys), presets)?;
    if inerter.model == VariableModel::SliderDynamics {
        return Err(doc.error(
            &join(path, "model"),
            true,
            "the slider-dynamics model is not fitted (its sliders' states under a measured motion are ahead): use `quasi-static` (the paper's) or `momentum`",
        ));
    }
    let base = preset.map_or("its map".to_string(), |p| p.to_string());
    let text = format!(
        "variable_inerter({}, flywheel {base}{}{})",
        inerter.model.name(),
        if shown.is_empty() { "" } else { ", " },
        shown.join(", ")
    );
    Ok((Part::VariableInerter { inerter, free: fitted }, text))
}

/// A series model: a spring and an inerter, both fitted (an inerter with a series parasitic
/// spring, `identify::series`).
fn series_model(doc: &Doc, label: &str, v: &Value, path: &[String]) -> Result<Model, SpecError> {
    let spath = join(path, "series");
    let refuse = |message: &str| {
        Err(doc.error(
            &spath,
            false,
            format!("{message}: a series model is one spring and one inerter, both `fit` (an inerter with a series parasitic spring); other series networks are not fitted yet"),
        ))
    };
    if v.as_mapping().is_some_and(|m| m.len() != 1) {
        return Err(doc.error(path, false, "a `series` node has no other keys"));
    }
    let items = match v.get("series") {
        Some(Value::Sequence(items)) if items.len() == 2 => items,
        _ => return refuse("expected a list of two elements"),
    };
    let mut parameters = Vec::new();
    let mut parts = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let at = join(&spath, &i.to_string());
        let (guess, text) = element_of(doc, item, &at)?;
        if !matches!(guess.parameter.term, Term::Stiffness | Term::Inertance) {
            let message = format!(
                "`{}` in a series: only a spring and an inerter are fitted in series",
                guess.parameter.term.name()
            );
            return Err(doc.error(&at, false, message));
        }
        if guess.parameter.value.is_some() {
            return Err(doc.error(
                &at,
                false,
                "both values of a series spring and inerter are fitted: write `fit`",
            ));
        }
        parameters.push(guess);
        parts.push(text);
    }
    if parameters[0].parameter.term == parameters[1].parameter.term {
        return refuse("two elements of one kind");
    }
    if parameters[0].parameter.name == parameters[1].parameter.name {
        let message = format!(
            "a second parameter named `{}`: give each element its own `name:`",
            parameters[0].parameter.name
        );
        return Err(doc.error(&spath, false, message));
    }
    let description = format!("series({})", parts.join(", "));
    Ok(Model { label: label.to_string(), description, parameters, series: true, device: None })
}

/// One element: its parameter and its text ("inerter b = fit in [0, 500] kg").
fn element_of(doc: &Doc, v: &Value, path: &[String]) -> Result<(Guess, String), SpecError> {
    if let Value::Mapping(m) = v {
        if m.contains_key("backlash") {
            return Err(doc.error(
                &join(path, "backlash"),
                true,
                "a `backlash` is fitted first in a `series` with the device behind it: `series: [ { backlash: { gap: fit, stiffness: fit } }, { inerter: fit } ]`",
            ));
        }
        if let Some(key) = WITH_STATES.iter().find(|k| m.contains_key(**k)) {
            return Err(doc.error(
                &join(path, key),
                true,
                format!(
                    "`{key}` has internal states and is not fitted yet: the identification fits a top-level `series` of a spring and an inerter, or a parallel of {} and {}",
                    ELEMENTS.join(", "),
                    SIMULATED.join(", ")
                ),
            ));
        }
    }
    let keys: Vec<&Key> =
        KEYS.iter().filter(|k| k.group == "device" && !matches!(k.key, "parallel" | "series")).collect();
    let fields = doc.strict_in(v, path, "device element", &keys)?;
    let kinds: Vec<(&String, &&Value)> = fields.iter().filter(|(k, _)| k.as_str() != "name").collect();
    let [(keyword, value)] = kinds[..] else {
        return Err(doc.error(
            path,
            false,
            format!(
                "a device element is exactly one of {} (a `parallel` only at the top)",
                ELEMENTS.join(", ")
            ),
        ));
    };
    let vpath = join(path, keyword);
    let name = match fields.get("name") {
        None => keyword.clone(),
        Some(n) => parameter_name(doc, n, &join(path, "name"))?,
    };
    let (term, value_at, value) = match keyword.as_str() {
        "inerter" => (Term::Inertance, vpath.clone(), *value),
        "damper" => (Term::Damping, vpath.clone(), *value),
        "spring" => (Term::Stiffness, vpath.clone(), *value),
        _ => coulomb(doc, value, &vpath)?,
    };
    let unit = term.unit();
    let rule = if term == Term::Stiffness { Rule::Any } else { Rule::NonNegative };
    let (held, initial, bounds) = fit_value(doc, value, &value_at, rule, unit)?;
    let shown = match (held, bounds) {
        (Some(x), _) => format!("{} {unit}", format_value(x)),
        (None, Some((lo, hi))) => format!("fit in [{}, {}] {unit}", format_value(lo), format_value(hi)),
        (None, None) => format!("fit ({unit})"),
    };
    let smoothing = match term {
        Term::Coulomb { smoothing } => format!(", tanh(v / {} m/s)", format_value(smoothing)),
        _ => String::new(),
    };
    let text = format!("{keyword} {name} = {shown}{smoothing}");
    Ok((Guess { parameter: Parameter { name, term, value: held }, initial, bounds }, text))
}

/// A `name:`: a-z, 0-9 and `_`, starting with a letter.
fn parameter_name(doc: &Doc, n: &Value, npath: &[String]) -> Result<String, SpecError> {
    let name = doc.string(n, npath)?;
    let ok = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !ok {
        return Err(doc.error(
            npath,
            false,
            format!("must be a name of a-z, 0-9 and `_` starting with a letter, got \"{name}\""),
        ));
    }
    Ok(name)
}

/// A `coulomb` element's term and where its force value is.
fn coulomb<'v>(
    doc: &Doc,
    v: &'v Value,
    path: &[String],
) -> Result<(Term, Vec<String>, &'v Value), SpecError> {
    let is_fit_map = matches!(v, Value::Mapping(m) if m.contains_key("fit"));
    if !matches!(v, Value::Mapping(_)) || is_fit_map {
        return Ok((Term::Coulomb { smoothing: DEFAULT_SMOOTHING }, path.to_vec(), v));
    }
    let keys: Vec<&Key> = KEYS.iter().filter(|k| k.group == "coulomb").collect();
    let fields = doc.strict_in(v, path, "coulomb", &keys)?;
    let force = fields.get("force").copied().ok_or_else(|| doc.error(path, false, "missing `force`"))?;
    let smoothing = match fields.get("smoothing") {
        Some(s) => doc.quantity(s, &join(path, "smoothing"), Rule::Positive, "m/s")?,
        None => DEFAULT_SMOOTHING,
    };
    Ok((Term::Coulomb { smoothing }, join(path, "force"), force))
}

/// A value: held (a number), or fitted (`fit`, or `{ fit: { initial, bounds } }`).
#[allow(clippy::type_complexity)]
fn fit_value(
    doc: &Doc,
    v: &Value,
    path: &[String],
    rule: Rule,
    unit: &str,
) -> Result<(Option<f64>, Option<f64>, Option<(f64, f64)>), SpecError> {
    match v {
        Value::String(s) if s == "fit" => Ok((None, None, None)),
        Value::String(s) => Err(doc.error(path, false, format!("expected a number or `fit`, got \"{s}\""))),
        Value::Mapping(_) => {
            let entries = doc.entries(v, path, "a fit map")?;
            let [(key, inner)] = &entries[..] else {
                return Err(doc.error(path, false, "expected `{ fit: { initial: x, bounds: [lo, hi] } }`"));
            };
            if key != "fit" {
                return Err(doc.error(&join(path, key), true, unknown("key", key, ["fit"])));
            }
            let fpath = join(path, "fit");
            if inner.is_null() || matches!(inner, Value::String(s) if s == "fit") {
                return Ok((None, None, None));
            }
            let keys: Vec<&Key> = KEYS.iter().filter(|k| k.group == "fit").collect();
            let fields = doc.strict_in(inner, &fpath, "fit", &keys)?;
            let initial =
                fields.get("initial").map(|x| doc.number(x, &join(&fpath, "initial"))).transpose()?;
            let bounds = match fields.get("bounds") {
                None => None,
                Some(b) => {
                    let bpath = join(&fpath, "bounds");
                    let pair = match b {
                        Value::Sequence(xs) if xs.len() == 2 => {
                            (doc.number(&xs[0], &join(&bpath, "0"))?, doc.number(&xs[1], &join(&bpath, "1"))?)
                        }
                        other => {
                            return Err(doc.error(
                                &bpath,
                                false,
                                format!("expected [low, high], got {}", describe(other)),
                            ))
                        }
                    };
                    if pair.0 >= pair.1 {
                        return Err(doc.error(
                            &bpath,
                            false,
                            format!(
                                "low {} must be below high {}",
                                format_value(pair.0),
                                format_value(pair.1)
                            ),
                        ));
                    }
                    Some(pair)
                }
            };
            if let (Some(x), Some((lo, hi))) = (initial, bounds) {
                if x < lo || x > hi {
                    return Err(doc.error(
                        &join(&fpath, "initial"),
                        false,
                        format!(
                            "{} is outside the bounds [{}, {}]",
                            format_value(x),
                            format_value(lo),
                            format_value(hi)
                        ),
                    ));
                }
            }
            Ok((None, initial, bounds))
        }
        number => Ok((Some(doc.quantity(number, path, rule, unit)?), None, None)),
    }
}

impl IdentificationStudy {
    fn input(&self, model: &Model) -> Identification {
        Identification {
            records: Arc::clone(&self.records),
            parameters: model.parameters.clone(),
            series: model.series,
            device: model.device.clone(),
        }
    }

    /// The rig's truth as the report shows it: its values by `<model>/<parameter>`, and its
    /// apparent inertance and damping at each record (`task::apparent_of`).
    fn rig_truth(&self, truth: &Truth) -> Result<RigTruth, String> {
        let values = truth.values();
        let mut parameters = BTreeMap::new();
        for m in &self.models {
            for (free, role) in m.free().iter().zip(m.roles()) {
                if let Some(v) = values.get(&role) {
                    parameters.insert(format!("{}/{}", m.label, free.name), *v);
                }
            }
        }
        let apparent = self
            .records
            .iter()
            .zip(&self.files)
            .map(|(r, file)| {
                crate::identify::task::apparent_of(&truth.device, r)
                    .map_err(|e| format!("truth: the rig's device under {file}: {e}"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(RigTruth { device: truth.text.clone(), parameters, apparent })
    }

    /// The record names: their files as the spec gives them.
    fn record_names(&self) -> &[String] {
        &self.files
    }
}

/// The label of a model's samples series.
pub fn samples_label(model: &str) -> String {
    format!("{model}: samples")
}

impl super::StudyKind for IdentificationStudy {
    /// Per model, its statistics, then its fitted samples.
    fn tasks(&self) -> Vec<Planned> {
        let mut out = Vec::new();
        for (m, model) in self.models.iter().enumerate() {
            out.push(Planned {
                label: model.label.clone(),
                series: 2 * m,
                kind: crate::compute::IDENTIFICATION,
                input: TaskInput::Identification(self.input(model)),
            });
            out.push(Planned {
                label: samples_label(&model.label),
                series: 2 * m + 1,
                kind: crate::compute::IDENTIFICATION_SERIES,
                input: TaskInput::Identification(self.input(model)),
            });
        }
        out
    }

    /// A series per task (statistics, then samples, per model). The tidy table has a row per
    /// model and fitted parameter: `study`, `model`, `parameter`, `estimate`, `std_error`,
    /// `ci95_low`, `ci95_high` (SI; the interval null where the records cannot identify the
    /// parameter) and `identifiable`.
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        _source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String> {
        let mut series = Vec::with_capacity(tasks.len());
        for t in tasks {
            let configuration = self.models[t.series / 2].label.clone();
            let frame = frame(t)?;
            let mut warnings = Vec::new();
            if t.series % 2 == 0 {
                let s = Statistics::new(
                    &super::column(&frame, "statistic")?,
                    &super::column(&frame, "row")?,
                    &super::column(&frame, "column")?,
                    &super::column(&frame, "value")?,
                );
                if let Some(failure) = failure_of(&s) {
                    warnings.push(format!("model `{configuration}` was not fitted: {}", failure.reason()));
                }
            }
            series.push(Series {
                label: t.label.clone(),
                configuration,
                parameters: BTreeMap::new(),
                keys: vec![t.key.clone()],
                warnings,
                frame,
                source: None,
            });
        }
        let mut records = serde_json::Map::new();
        for (file, r) in self.files.iter().zip(self.records.iter()) {
            records.insert(
                file.clone(),
                format!(
                    "{} samples at {} Hz, drive {} Hz, blake3 {}",
                    r.record.time.len(),
                    format_value((1.0 / r.record.interval() * 1e6).round() / 1e6),
                    crate::format::significant(r.frequency, 6),
                    &r.blake3[..16]
                )
                .into(),
            );
        }
        let models: serde_json::Map<String, serde_json::Value> =
            self.models.iter().map(|m| (m.label.clone(), m.description.clone().into())).collect();
        let (mut bounds, mut units) = (serde_json::Map::new(), serde_json::Map::new());
        for m in &self.models {
            for f in m.free() {
                let id = format!("{}/{}", m.label, f.name);
                if let Some((lo, hi)) = f.bounds {
                    bounds.insert(id.clone(), serde_json::json!([lo, hi]));
                }
                units.insert(id, f.unit.into());
            }
        }
        let mut inputs = serde_json::json!({ "data": self.files, "records": records, "models": models });
        if let Some(truth) = &self.truth {
            inputs["truth"] = truth.text.clone().into();
        }
        if !bounds.is_empty() {
            inputs["bounds"] = bounds.into();
        }
        inputs["units"] = units.into();
        let summary = parameter_rows(name, &self.models, &series)?;
        Ok(Assembled {
            inputs,
            summary,
            views: vec![IdentificationViews {
                models: self.models.iter().map(|m| m.label.clone()).collect(),
                records: self.record_names().to_vec(),
                truth: self.truth.as_ref().map(|t| self.rig_truth(t)).transpose()?,
            }
            .into()],
            series,
            varied: Vec::new(),
            companions: Vec::new(),
        })
    }
}

/// A model's statistics, read back from its series' frame.
pub fn statistics_of(s: &Series) -> Result<Statistics, String> {
    let c = |name: &str| super::column(&s.frame, name);
    Ok(Statistics::new(&c("statistic")?, &c("row")?, &c("column")?, &c("value")?))
}

/// Why a model was not fitted, from its statistics; `None` when it was.
pub fn failure_of(stats: &Statistics) -> Option<Failure> {
    stats.get(Statistic::Failure, 0, 0).and_then(Failure::from_code)
}

/// One fitted parameter as the tidy table and the report give it.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParameter {
    pub name: String,
    pub unit: &'static str,
    pub estimate: f64,
    /// (standard error, interval) where identifiable.
    pub interval: Option<(f64, (f64, f64))>,
    pub inflation: f64,
    pub bounds: Option<(f64, f64)>,
}

/// The fitted parameters of `model`, in its order, from its statistics.
pub fn fitted_parameters(model: &Model, stats: &Statistics) -> Result<Vec<FittedParameter>, String> {
    model
        .free()
        .into_iter()
        .enumerate()
        .map(|(j, Free { name, unit, bounds, .. })| {
            let get = |s: Statistic| stats.get(s, j, 0).ok_or_else(|| format!("no {s:?} for `{name}`"));
            let identifiable = get(Statistic::Identifiable)? == 1.0;
            let interval = identifiable
                .then(|| {
                    Ok::<_, String>((
                        get(Statistic::StdError)?,
                        (get(Statistic::Ci95Low)?, get(Statistic::Ci95High)?),
                    ))
                })
                .transpose()?;
            Ok(FittedParameter {
                estimate: get(Statistic::Estimate)?,
                interval,
                inflation: get(Statistic::Inflation)?,
                name,
                unit,
                bounds,
            })
        })
        .collect()
}

fn parameter_rows(study: &str, models: &[Model], series: &[Series]) -> Result<DataFrame, String> {
    let (mut model, mut parameter, mut estimate, mut se, mut lo, mut hi, mut ok) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (m, s) in models.iter().zip(series.iter().step_by(2)) {
        let stats = statistics_of(s)?;
        // A model not fitted has no parameter rows (the report and the run's warnings say why).
        if failure_of(&stats).is_some() {
            continue;
        }
        for f in fitted_parameters(m, &stats)? {
            model.push(m.label.clone());
            parameter.push(f.name);
            estimate.push(f.estimate);
            se.push(f.interval.map(|i| i.0));
            lo.push(f.interval.map(|i| i.1 .0));
            hi.push(f.interval.map(|i| i.1 .1));
            ok.push(f.interval.is_some());
        }
    }
    let height = model.len();
    DataFrame::new(
        height,
        vec![
            Column::new("study".into(), vec![study.to_string(); height]),
            Column::new("model".into(), model),
            Column::new("parameter".into(), parameter),
            Column::new("estimate".into(), estimate),
            Column::new("std_error".into(), se),
            Column::new("ci95_low".into(), lo),
            Column::new("ci95_high".into(), hi),
            Column::new("identifiable".into(), ok),
        ],
    )
    .map_err(|e| e.to_string())
}

/// `results STUDY --fits`: a row per record and model: `study`, `model`, `record` (its file),
/// `residual_rms` [N], `nrmse`, `aic`, `bic`.
pub fn fit_rows(out: &StudyOutput) -> Result<DataFrame, String> {
    let records: Vec<String> = out
        .inputs
        .get("records")
        .and_then(|r| r.as_object())
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    // The spec's order, as the statistics number them (the map above is sorted).
    let files = record_order(out).unwrap_or(records);
    let (mut model, mut record, mut rms, mut nrmse, mut aic, mut bic) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for s in out.series.iter().step_by(2) {
        let stats = statistics_of(s)?;
        if failure_of(&stats).is_some() {
            continue;
        }
        for (r, file) in files.iter().enumerate() {
            let get =
                |st: Statistic| stats.get(st, r, 0).ok_or_else(|| format!("no {st:?} for record {file}"));
            model.push(s.label.clone());
            record.push(file.clone());
            rms.push(get(Statistic::ResidualRms)?);
            nrmse.push(get(Statistic::Nrmse)?);
            aic.push(get(Statistic::Aic)?);
            bic.push(get(Statistic::Bic)?);
        }
    }
    let height = model.len();
    DataFrame::new(
        height,
        vec![
            Column::new("study".into(), vec![out.name.clone(); height]),
            Column::new("model".into(), model),
            Column::new("record".into(), record),
            Column::new("residual_rms".into(), rms),
            Column::new("nrmse".into(), nrmse),
            Column::new("aic".into(), aic),
            Column::new("bic".into(), bic),
        ],
    )
    .map_err(|e| e.to_string())
}

/// The record files in the spec's order (`inputs.data`).
pub fn record_order(out: &StudyOutput) -> Option<Vec<String>> {
    let list = out.inputs.get("data")?.as_array()?;
    list.iter().map(|v| v.as_str().map(str::to_string)).collect()
}
