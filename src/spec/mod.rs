//! Study specs: `experiments/*.yaml` (one study a file) and the presets of
//! `experiments/presets/*.yaml`, parsed strictly into typed, fully resolved studies.
//!
//! Parsing goes through `serde_yaml::Value` for structure; every key is checked against
//! [`schema`] (unknown keys get a did-you-mean), every number against its unit's sign rule,
//! and every error names file, line, column and the field's path (positions come from
//! [`locate`]). Nothing here computes physics; designs are checked with the model's own
//! `check()` so the rules live in one place.

pub mod guard;
pub mod half_car;
pub mod locate;
mod road;
pub mod schema;
pub mod strut;

pub use crate::format::format_value;
use crate::model::flywheel::{DesignError, FlywheelDesign, SliderStop};
use crate::model::ode::Tolerances;
use crate::model::quarter_car::{self, Inerter, Simulation, Vehicle};
use crate::model::road::Road;
use crate::model::variable_inerter::{VariableInerter, VariableModel, SLIDER_DAMPING};
use serde_yaml::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

/// A spec or preset that cannot be used: where, which field, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct SpecError {
    /// The file as the user named it (relative to the project root when inside it).
    pub file: String,
    /// 1-based line and column, when the problem is at a node of the document.
    pub location: Option<(usize, usize)>,
    /// Dotted path of the field, e.g. `configurations.Passive inerter.inerter.passive.inertance`.
    pub path: String,
    pub message: String,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, column)) = self.location {
            write!(f, ":{line}:{column}")?;
        }
        if !self.path.is_empty() {
            write!(f, ": {}", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Named flywheels and vehicles, from `presets/flywheels.yaml` and `presets/vehicles.yaml`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Presets {
    pub flywheels: BTreeMap<String, FlywheelDesign>,
    pub vehicles: BTreeMap<String, Vehicle>,
    /// The project root, which files a spec names (a road's `profile.file`) are relative to.
    pub root: PathBuf,
}

/// A preset as a reader names it: the presets named after the paper's tables ("table4")
/// as those ("Table 4"); any other preset name as it is.
pub fn preset_title(preset: &str) -> String {
    match preset.strip_prefix("table") {
        Some(n) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => format!("Table {n}"),
        _ => format!("preset `{preset}`"),
    }
}

/// A flywheel after presets and overrides, with the preset it started from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NamedFlywheel<'p> {
    pub design: FlywheelDesign,
    pub preset: Option<&'p str>,
}

/// One flywheel design of a sweep or of a suspension study.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub label: String,
    /// The varied parameters and their values here.
    pub parameters: BTreeMap<String, f64>,
    pub design: FlywheelDesign,
    /// `FlywheelDesign::check` warnings, as sentences.
    pub warnings: Vec<String>,
}

/// What every simulation of a study shares.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    pub vehicle: Vehicle,
    pub vehicle_preset: Option<String>,
    pub road: Road,
    /// [s]
    pub duration: f64,
    /// [Hz]
    pub sample_rate: f64,
    pub solver: Tolerances,
}

impl SimSettings {
    pub fn simulation(&self, inerter: Inerter) -> Simulation {
        Simulation {
            vehicle: self.vehicle,
            inerter,
            strut: None,
            road: self.road.clone(),
            duration: self.duration,
            sample_rate: self.sample_rate,
            tolerances: self.solver,
        }
    }
}

/// A road map given as text (`simulate --road`), `what` naming it in errors; files it names
/// are relative to `root`.
pub fn road_from_text(what: &str, text: &str, root: &Path, duration: f64) -> Result<Road, SpecError> {
    let doc = Doc::parse(what, text)?;
    doc.road_map(&doc.root, &[], root, duration)
}

/// A vehicle written as a spec's `vehicle:` is (a preset's name, or a map with or without
/// `preset:`), for the one-shot commands' `--vehicle`; `what` names it in errors (the option
/// or the file). With `strut`, the spring and damper may be left out: the strut replaces them.
pub fn vehicle_from_text(
    what: &str,
    text: &str,
    presets: &Presets,
    strut: bool,
) -> Result<Vehicle, SpecError> {
    let doc = Doc::parse(what, text)?;
    let v = match &doc.root {
        Value::String(name) => {
            let mut map = serde_yaml::Mapping::new();
            map.insert("preset".into(), name.as_str().into());
            Value::Mapping(map)
        }
        Value::Mapping(map) if strut && !map.contains_key("preset") => {
            // Unused under a strut (never read): any valid value stands in for a missing one.
            let mut map = map.clone();
            for (name, value) in [
                ("suspension_stiffness", Vehicle::TABLE3.suspension_stiffness),
                ("suspension_damping", Vehicle::TABLE3.suspension_damping),
            ] {
                map.entry(name.into()).or_insert(value.into());
            }
            Value::Mapping(map)
        }
        other => other.clone(),
    };
    doc.vehicle_map(&v, &[], Some(presets))
}

/// The study files of `experiments_dir`: its `*.yaml` files, sorted, not recursing (so
/// `presets/` is not taken for a study).
pub fn default_spec_files(experiments_dir: &Path) -> Result<Vec<PathBuf>, SpecError> {
    let io = |e: std::io::Error| SpecError {
        file: experiments_dir.display().to_string(),
        location: None,
        path: String::new(),
        message: e.to_string(),
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(experiments_dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let is_yaml = path.extension().is_some_and(|e| e == "yaml" || e == "yml");
        if is_yaml && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// Whether two paths name one folder (compared canonically when both exist).
pub fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// How a file is named in messages: relative to `root` when inside it.
pub fn display_path(file: &Path, root: &Path) -> String {
    file.strip_prefix(root).unwrap_or(file).display().to_string()
}

pub(crate) fn read(file: &Path, root: &Path) -> Result<String, SpecError> {
    let name = display_path(file, root);
    let bytes = guard::read_spec(file).map_err(|e| SpecError {
        file: name.clone(),
        location: None,
        path: String::new(),
        message: e.to_string(),
    })?;
    decode(&name, bytes)
}

/// A spec file's bytes as text; a non-UTF-8 file is an error at its first bad byte, and one
/// too large or nested too deep for the YAML parser an error at once (see [`guard`]).
pub(crate) fn decode(file: &str, bytes: Vec<u8>) -> Result<String, SpecError> {
    let error = |location, message: String| SpecError {
        file: file.to_string(),
        location,
        path: String::new(),
        message,
    };
    if bytes.len() as u64 > guard::MAX_SPEC_BYTES {
        return Err(error(
            None,
            format!("larger than {} bytes; specs are limited to 1 MiB", guard::MAX_SPEC_BYTES),
        ));
    }
    let text = decode_utf8(file, bytes)?;
    if let Some(at) = guard::too_deep(&text) {
        return Err(error(
            Some(at),
            format!("nested more than {} levels deep; specs are limited to that", guard::MAX_DEPTH),
        ));
    }
    Ok(text)
}

fn decode_utf8(file: &str, bytes: Vec<u8>) -> Result<String, SpecError> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|b| **b == b'\n').count() + 1;
        let column = good.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        SpecError {
            file: file.to_string(),
            location: Some((line, column)),
            path: String::new(),
            message: "not UTF-8 text".into(),
        }
    })
}

/// A YAML syntax error. serde_yaml's message ends with its own "at line L column C" (we put
/// the location in front) and starts with its path; a duplicate key's path gets the key.
fn syntax_error(file: &str, src: &str, e: &serde_yaml::Error) -> SpecError {
    let mut location = e.location().map(|l| (l.line(), l.column()));
    let mut message = e.to_string();
    if let Some(at) = message.rfind(" at line ") {
        if message[at..].contains(" column ") && !message[at..].contains(',') {
            message.truncate(at);
        }
    }
    let mut path = String::new();
    const DUPLICATE: &str = "duplicate entry with key \"";
    if let Some(i) = message.find(DUPLICATE) {
        let parent = message[..i].trim_end_matches(": ").to_string();
        let key = message[i + DUPLICATE.len()..].trim_end_matches('"').to_string();
        path = if parent.is_empty() || parent == "." { key.clone() } else { format!("{parent}.{key}") };
        message = format!("`{key}` appears twice; keys and labels must be unique");
        location = location.map(|at| second_key_line(src, at, &key).unwrap_or(at));
    }
    SpecError { file: file.to_string(), location, path, message }
}

/// Where a block-style key is written the second time, looking from the map's position
/// `at` on (serde_yaml points at the map, and the first time is not the mistake).
fn second_key_line(src: &str, at: (usize, usize), key: &str) -> Option<(usize, usize)> {
    // The first time fixes the indentation: the same key nested deeper is another map's.
    let mut first_indent = None;
    for (i, line) in src.lines().enumerate().skip(at.0.saturating_sub(1)) {
        let body = line.trim_start();
        let indent = line.len() - body.len();
        let unquoted = body.strip_prefix(key);
        let quoted =
            body.strip_prefix(&format!("\"{key}\"")).or_else(|| body.strip_prefix(&format!("'{key}'")));
        if unquoted.or(quoted).is_some_and(|rest| rest.trim_start().starts_with(':')) {
            match first_indent {
                None => first_indent = Some(indent),
                Some(first) if first == indent => return Some((i + 1, indent + 1)),
                Some(_) => {}
            }
        }
    }
    None
}

impl Presets {
    /// The presets a spec in `spec_dir` names: those of `spec_dir/presets/` first, then those
    /// of each of `fallbacks/presets/` in turn (a name found earlier wins). A spec written
    /// outside the project (`run ../specs/x.yaml`) thus finds the presets beside it and the
    /// project's `experiments/presets`.
    pub fn load_chain(spec_dir: &Path, fallbacks: &[&Path], root: &Path) -> Result<Presets, SpecError> {
        let mut dirs: Vec<PathBuf> = Vec::new();
        for dir in std::iter::once(spec_dir).chain(fallbacks.iter().copied()) {
            // The same folder named two ways (`experiments` and `./experiments/`) is read once.
            let same = |d: &PathBuf| same_dir(d, dir);
            if !dirs.iter().any(same) {
                dirs.push(dir.to_path_buf());
            }
        }
        let mut presets = Presets { root: root.to_path_buf(), ..Presets::default() };
        for dir in dirs.iter().rev() {
            let more = Presets::load(dir, root)?;
            presets.flywheels.extend(more.flywheels);
            presets.vehicles.extend(more.vehicles);
        }
        Ok(presets)
    }

    /// Loads `experiments_dir/presets/{flywheels,vehicles}.yaml`; a missing file is no presets.
    pub fn load(experiments_dir: &Path, root: &Path) -> Result<Presets, SpecError> {
        let mut presets = Presets { root: root.to_path_buf(), ..Presets::default() };
        let dir = experiments_dir.join("presets");
        let flywheels = dir.join("flywheels.yaml");
        if flywheels.exists() {
            let src = read(&flywheels, root)?;
            let file = display_path(&flywheels, root);
            let doc = Doc::parse(&file, &src)?;
            for (name, v) in doc.entries(&doc.root, &[], "a map of flywheel presets")? {
                let path = [name.clone()];
                let design = doc.flywheel_map(v, &path, None)?;
                doc.check_design(&design, |field| vec![name.clone(), field.to_string()])?;
                presets.flywheels.insert(name, design);
            }
        }
        let vehicles = dir.join("vehicles.yaml");
        if vehicles.exists() {
            let src = read(&vehicles, root)?;
            let file = display_path(&vehicles, root);
            let doc = Doc::parse(&file, &src)?;
            for (name, v) in doc.entries(&doc.root, &[], "a map of vehicle presets")? {
                let vehicle = doc.vehicle_map(v, std::slice::from_ref(&name), None)?;
                presets.vehicles.insert(name, vehicle);
            }
        }
        Ok(presets)
    }
}

pub(crate) fn p(segments: &[&str]) -> Vec<String> {
    segments.iter().map(|s| s.to_string()).collect()
}

pub(crate) fn join(path: &[String], segment: &str) -> Vec<String> {
    let mut out = path.to_vec();
    out.push(segment.to_string());
    out
}

pub(crate) fn unknown<'a>(
    what: &str,
    word: &str,
    known: impl IntoIterator<Item = &'a str> + Clone,
) -> String {
    let list: Vec<&str> = known.clone().into_iter().collect();
    match schema::did_you_mean(word, known) {
        Some(s) => format!("unknown {what} `{word}`; did you mean `{s}`? (known: {})", list.join(", ")),
        None => format!("unknown {what} `{word}`; known: {}", list.join(", ")),
    }
}

/// What a YAML node is, for "expected X, got Y" messages.
pub(crate) fn describe(v: &Value) -> String {
    match v {
        Value::Null => "nothing (null)".into(),
        Value::Bool(b) => format!("`{b}`"),
        Value::Number(n) => format!("{n}"),
        Value::String(s) => format!("\"{s}\""),
        Value::Sequence(_) => "a list".into(),
        Value::Mapping(_) => "a map".into(),
        Value::Tagged(t) => format!("a value tagged {}", t.tag),
    }
}

/// Keys are text; a scalar key such as `1240:` is read as its text.
fn key_text(k: &Value) -> Option<String> {
    match k {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
}

/// Sign rules of quantities.
#[derive(Clone, Copy)]
pub(crate) enum Rule {
    Positive,
    NonNegative,
    /// Any finite number (a road may step down).
    Any,
}

/// The flywheel key of the sliders' stop (`SliderStop`), beside its numeric parameters.
pub(crate) const SLIDER_STOP: &str = "slider_stop";

/// The sign rule of each flywheel parameter (`slot_count`'s wholeness is the model's rule).
pub(crate) fn flywheel_rule(name: &str) -> Rule {
    match name {
        "slot_offset" | "slot_count" => Rule::NonNegative,
        _ => Rule::Positive,
    }
}

/// Why the settings of `sim` (duration, sampling, solver) cannot be used: the field at fault
/// as a path (`solver.rtol` is `["solver", "rtol"]`) and why
/// (`Simulation::settings_error`, the rules' one home).
pub(crate) fn settings_error(sim: &Simulation) -> Option<(Vec<String>, String)> {
    sim.settings_error().map(|(field, message)| (field.split('.').map(String::from).collect(), message))
}

/// The most tasks one study may plan (designs of a sweep, points of a suspension study): far
/// past any study of the paper, and few enough that planning never exhausts memory.
pub const MAX_TASKS: usize = 100_000;

/// The most b(omega) values one inertance sweep may compute (designs x speeds): a few hundred
/// MB of frames.
pub const MAX_SWEEP_VALUES: usize = 20_000_000;

/// Why an input list refuses `path`: `earlier` names the same input (`inputs::same_input`).
pub(crate) fn same_input_twice(path: &str, earlier: &str) -> String {
    if path == earlier {
        format!("`{path}` is listed twice")
    } else {
        format!(
            "`{path}` is `{earlier}` again (one strut element by name and by position): list each input once"
        )
    }
}

pub(crate) fn too_many(what: &str, n: usize, max: usize) -> String {
    format!("{n} {what} is too many (at most {max})")
}

/// One parsed document and its text, to locate errors in.
pub struct Doc<'a> {
    file: &'a str,
    src: &'a str,
    pub(crate) root: Value,
    /// The files the spec reads besides itself (a road profile), each with the blake3 of its
    /// bytes: with the spec's own bytes they are what the study is made from.
    read: std::cell::RefCell<Vec<(String, String)>>,
}

/// `vary: { vehicle.preset: [...] }`: the vehicle presets by name (`Doc::vehicle_presets`).
pub const VEHICLE_PRESET: &str = "vehicle.preset";

/// A value of a `vary`/`parameters` entry with its label (labelled maps) and its path.
pub(crate) struct Point {
    pub(crate) label: Option<String>,
    pub(crate) value: f64,
    pub(crate) path: Vec<String>,
}

impl<'a> Doc<'a> {
    pub(crate) fn parse(file: &'a str, src: &'a str) -> Result<Doc<'a>, SpecError> {
        // A UTF-8 byte-order mark (some Windows editors write one) is not text: serde_yaml
        // would read it as a second document.
        let src = src.strip_prefix('\u{feff}').unwrap_or(src);
        let root: Value = serde_yaml::from_str(src).map_err(|e| syntax_error(file, src, &e))?;
        Ok(Doc { file, src, root, read: Default::default() })
    }

    /// The spec file's name as messages give it (relative to the project root when inside it).
    pub(crate) fn file(&self) -> &str {
        self.file
    }

    /// Notes that parsing read `file`, whose bytes have blake3 `digest`.
    pub(crate) fn read_file(&self, file: &str, digest: &str) {
        self.read.borrow_mut().push((file.to_string(), digest.to_string()));
    }

    /// The blake3 of the spec's bytes and of every file it read while parsing (in the order
    /// read): an edited road profile is an edited study, as an edited spec is.
    pub fn inputs_hash(&self) -> String {
        let mut h = blake3::Hasher::new();
        h.update(self.src.as_bytes());
        for (file, digest) in self.read.borrow().iter() {
            h.update(format!("\0read {file:?} {digest}").as_bytes());
        }
        h.finalize().to_hex().to_string()
    }

    /// An error at `path` (at its key when `at_key`), located at the deepest part of the path
    /// present in the document (a missing key is reported at the map that lacks it).
    pub(crate) fn error(&self, path: &[String], at_key: bool, message: impl Into<String>) -> SpecError {
        let mut location = locate::locate(self.src, path, at_key);
        let mut n = path.len();
        while location.is_none() && n > 0 {
            n -= 1;
            location = locate::locate(self.src, &path[..n], false);
        }
        SpecError { file: self.file.to_string(), location, path: path.join("."), message: message.into() }
    }

    pub(crate) fn entries<'v>(
        &self,
        v: &'v Value,
        path: &[String],
        what: &str,
    ) -> Result<Vec<(String, &'v Value)>, SpecError> {
        let Value::Mapping(m) = v else {
            return Err(self.error(path, false, format!("expected {what}, got {}", describe(v))));
        };
        m.iter()
            .map(|(k, v)| match key_text(k) {
                Some(text) => Ok((text, v)),
                None => Err(self.error(path, false, format!("keys must be text, got {}", describe(k)))),
            })
            .collect()
    }

    /// A map whose keys must all belong to `groups` of the shared schema.
    pub(crate) fn strict<'v>(
        &self,
        v: &'v Value,
        path: &[String],
        groups: &[&str],
    ) -> Result<BTreeMap<String, &'v Value>, SpecError> {
        let keys: Vec<&schema::Key> = groups.iter().flat_map(|g| schema::keys_of(g)).collect();
        self.strict_in(v, path, groups.last().copied().unwrap_or("study"), &keys)
    }

    /// A map whose keys must all be among `keys` (a study kind's own rows, say); `what` names
    /// the map in messages.
    pub(crate) fn strict_in<'v>(
        &self,
        v: &'v Value,
        path: &[String],
        what: &str,
        keys: &[&schema::Key],
    ) -> Result<BTreeMap<String, &'v Value>, SpecError> {
        let mut out = BTreeMap::new();
        for (key, value) in self.entries(v, path, &format!("a {what} map"))? {
            if !keys.iter().any(|k| k.key == key) {
                let known = keys.iter().map(|k| k.key);
                return Err(self.error(&join(path, &key), true, unknown("key", &key, known)));
            }
            out.insert(key, value);
        }
        Ok(out)
    }

    pub(crate) fn number(&self, v: &Value, path: &[String]) -> Result<f64, SpecError> {
        match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(self.error(path, false, format!("expected a number, got {}", describe(v)))),
        }
    }

    /// A number obeying `rule`, in `unit` (for the message).
    pub(crate) fn quantity(
        &self,
        v: &Value,
        path: &[String],
        rule: Rule,
        unit: &str,
    ) -> Result<f64, SpecError> {
        let x = self.number(v, path)?;
        let (ok, bound) = match rule {
            Rule::Positive => (x > 0.0, "> 0"),
            Rule::NonNegative => (x >= 0.0, ">= 0"),
            Rule::Any => (true, ""),
        };
        if ok {
            return Ok(x);
        }
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        Err(self.error(path, false, format!("must be {bound}{unit}, got {}", format_value(x))))
    }

    pub(crate) fn string(&self, v: &Value, path: &[String]) -> Result<String, SpecError> {
        match v {
            Value::String(s) => Ok(s.clone()),
            _ => Err(self.error(path, false, format!("expected text, got {}", describe(v)))),
        }
    }

    /// Names that become file names: nothing that could leave cache/ or reports/.
    pub(crate) fn slug(&self, v: &Value, path: &[String]) -> Result<String, SpecError> {
        let s = self.string(v, path)?;
        let ok = !s.is_empty()
            && s.len() <= 100
            && s.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
        if ok {
            Ok(s)
        } else {
            Err(self.error(
                path,
                false,
                format!("must be a slug of a-z, 0-9, `-` and `_` (1-100 characters), got \"{s}\""),
            ))
        }
    }

    pub(crate) fn flywheel_preset<'p>(
        &self,
        name: &str,
        path: &[String],
        presets: &'p Presets,
    ) -> Result<&'p FlywheelDesign, SpecError> {
        presets.flywheels.get(name).ok_or_else(|| {
            self.error(
                path,
                false,
                unknown("flywheel preset", name, presets.flywheels.keys().map(|k| k.as_str())),
            )
        })
    }

    /// A flywheel map: every parameter, or a `preset` (when `presets` is given) and overrides.
    pub(crate) fn flywheel_map(
        &self,
        v: &Value,
        path: &[String],
        presets: Option<&Presets>,
    ) -> Result<FlywheelDesign, SpecError> {
        let fields = self.strict(v, path, &["flywheel"])?;
        let base = match (fields.get("preset"), presets) {
            (Some(pv), Some(presets)) => {
                let ppath = join(path, "preset");
                Some(*self.flywheel_preset(&self.string(pv, &ppath)?, &ppath, presets)?)
            }
            (Some(_), None) => {
                return Err(self.error(
                    &join(path, "preset"),
                    true,
                    "a preset cannot start from another preset",
                ))
            }
            (None, _) => None,
        };
        let mut design = base.unwrap_or(FlywheelDesign::TABLE2);
        for name in FlywheelDesign::PARAMETERS {
            let fpath = join(path, name);
            match fields.get(name) {
                Some(fv) => {
                    let x = self.quantity(fv, &fpath, flywheel_rule(name), schema::unit("flywheel", name))?;
                    design.set(name, x).map_err(|e| self.design_error(e, |_| fpath.clone()))?;
                }
                None if base.is_none() => {
                    return Err(self.error(
                        path,
                        false,
                        format!("missing `{name}` (give it, or a `preset` to start from)"),
                    ))
                }
                None => {}
            }
        }
        if let Some(sv) = fields.get(SLIDER_STOP) {
            let spath = join(path, SLIDER_STOP);
            let name = self.string(sv, &spath)?;
            let names = SliderStop::ALL.map(SliderStop::name);
            design.slider_stop = SliderStop::from_name(&name)
                .ok_or_else(|| self.error(&spath, false, unknown("slider stop", &name, names)))?;
        }
        Ok(design)
    }

    pub(crate) fn design_error(&self, e: DesignError, field_path: impl Fn(&str) -> Vec<String>) -> SpecError {
        match e {
            DesignError::Invalid { field, reason } => self.error(&field_path(field), false, reason),
            other => self.error(&field_path(""), false, other.to_string()),
        }
    }

    /// `FlywheelDesign::check`, its errors located at the offending field.
    pub(crate) fn check_design(
        &self,
        d: &FlywheelDesign,
        field_path: impl Fn(&str) -> Vec<String>,
    ) -> Result<Vec<String>, SpecError> {
        d.check()
            .map(|w| w.iter().map(|w| w.to_string()).collect())
            .map_err(|e| self.design_error(e, field_path))
    }

    /// A variable inerter's map (`inerter.variable`, a strut's `variable_inerter`), its keys
    /// `keys` of the group `group`: its flywheel, `model` and `slider_damping`, each error at
    /// its own key. Returns the inerter, its flywheel's preset and its geometry warnings.
    pub(crate) fn variable_inerter<'p>(
        &self,
        v: &Value,
        path: &[String],
        (group, keys): (&str, &[&schema::Key]),
        presets: &'p Presets,
    ) -> Result<(VariableInerter, Option<&'p str>, Vec<String>), SpecError> {
        let vf = self.strict_in(v, path, group, keys)?;
        let fpath = join(path, "flywheel");
        let fv = vf.get("flywheel").ok_or_else(|| self.error(path, false, "missing `flywheel`"))?;
        let fw = self.flywheel(fv, &fpath, presets)?;
        let warnings = self.check_design(&fw.design, |field| join(&fpath, field))?;
        let mut inerter = VariableInerter::paper(fw.design);
        if let Some(m) = vf.get("model") {
            let mpath = join(path, "model");
            let name = self.string(m, &mpath)?;
            let names = VariableModel::ALL.map(VariableModel::name);
            inerter.model = VariableModel::from_name(&name)
                .ok_or_else(|| self.error(&mpath, false, unknown("model", &name, names)))?;
        }
        if let Some(c) = vf.get(SLIDER_DAMPING) {
            let cpath = join(path, SLIDER_DAMPING);
            if inerter.model != VariableModel::SliderDynamics {
                return Err(self.error(
                    &cpath,
                    true,
                    format!(
                        "acts only on sliders with their own dynamics: give `model: slider-dynamics` (the model here is {})",
                        inerter.model.name()
                    ),
                ));
            }
            inerter.slider_damping = self.quantity(c, &cpath, Rule::NonNegative, "N s/m")?;
        }
        Ok((inerter, fw.preset, warnings))
    }

    /// A flywheel given by preset name or inline map.
    pub(crate) fn flywheel<'p>(
        &self,
        v: &Value,
        path: &[String],
        presets: &'p Presets,
    ) -> Result<NamedFlywheel<'p>, SpecError> {
        if let Value::String(name) = v {
            let (key, design) = presets.flywheels.get_key_value(name.as_str()).ok_or_else(|| {
                self.error(
                    path,
                    false,
                    unknown("flywheel preset", name, presets.flywheels.keys().map(|k| k.as_str())),
                )
            })?;
            return Ok(NamedFlywheel { design: *design, preset: Some(key.as_str()) });
        }
        let design = self.flywheel_map(v, path, Some(presets))?;
        let preset = match v.get("preset").and_then(Value::as_str) {
            Some(name) => presets.flywheels.get_key_value(name).map(|(k, _)| k.as_str()),
            None => None,
        };
        Ok(NamedFlywheel { design, preset })
    }

    pub(crate) fn vehicle_map(
        &self,
        v: &Value,
        path: &[String],
        presets: Option<&Presets>,
    ) -> Result<Vehicle, SpecError> {
        let fields = self.strict(v, path, &["vehicle"])?;
        let base = match (fields.get("preset"), presets) {
            (Some(pv), Some(presets)) => {
                let ppath = join(path, "preset");
                let name = self.string(pv, &ppath)?;
                Some(*presets.vehicles.get(&name).ok_or_else(|| {
                    self.error(
                        &ppath,
                        false,
                        unknown("vehicle preset", &name, presets.vehicles.keys().map(|k| k.as_str())),
                    )
                })?)
            }
            (Some(_), None) => {
                return Err(self.error(
                    &join(path, "preset"),
                    true,
                    "a preset cannot start from another preset",
                ))
            }
            (None, _) => None,
        };
        let mut vehicle = base.unwrap_or(Vehicle::TABLE3);
        for name in Vehicle::PARAMETERS {
            let fpath = join(path, name);
            match fields.get(name) {
                Some(fv) => {
                    let rule = if name == "suspension_damping" { Rule::NonNegative } else { Rule::Positive };
                    let x = self.quantity(fv, &fpath, rule, schema::unit("vehicle", name))?;
                    vehicle.set(name, x).map_err(|e| self.error(&fpath, false, e))?;
                }
                None if base.is_none() => {
                    return Err(self.error(
                        path,
                        false,
                        format!("missing `{name}` (give it, or a `preset` to start from)"),
                    ))
                }
                None => {}
            }
        }
        Ok(vehicle)
    }

    /// `vary: { vehicle.preset: [a, b] }`: each named preset's vehicle with the keys the spec's
    /// own `vehicle:` writes over it (as `vehicle: { preset: a, ... }` has them), each point
    /// labelled by its name and valued by its place in the list. An unknown or repeated name
    /// is an error at its entry.
    pub(crate) fn vehicle_presets(
        &self,
        f: &BTreeMap<String, &Value>,
        values: &Value,
        path: &[String],
        presets: &Presets,
    ) -> Result<Vec<(Point, Vehicle)>, SpecError> {
        let names =
            self.preset_names(values, path, presets.vehicles.keys().map(String::as_str), "vehicle")?;
        // The spec's own keys, without the preset the list replaces.
        let mut written = match f.get("vehicle") {
            Some(Value::Mapping(map)) => map.clone(),
            _ => serde_yaml::Mapping::new(),
        };
        written.remove("preset");
        let mut out: Vec<(Point, Vehicle)> = Vec::new();
        for point in names {
            let mut map = written.clone();
            map.insert("preset".into(), point.label.clone().unwrap_or_default().into());
            let vehicle = self.vehicle_map(&Value::Mapping(map), &p(&["vehicle"]), Some(presets))?;
            out.push((point, vehicle));
        }
        Ok(out)
    }

    /// A list of `what` preset names (`vehicle`, `flywheel`), each known and listed once, as
    /// points labelled by their name and valued by their place in the list. An unknown or
    /// repeated name is an error at its entry.
    pub(crate) fn preset_names<'k>(
        &self,
        values: &Value,
        path: &[String],
        known: impl IntoIterator<Item = &'k str> + Clone,
        what: &str,
    ) -> Result<Vec<Point>, SpecError> {
        let Value::Sequence(items) = values else {
            let some: Vec<&str> = known.into_iter().take(2).collect();
            return Err(self.error(
                path,
                false,
                format!(
                    "expected a list of {what} preset names such as [{}], got {}",
                    some.join(", "),
                    describe(values)
                ),
            ));
        };
        if items.is_empty() {
            return Err(self.error(path, false, "no values: give at least one"));
        }
        let mut out: Vec<Point> = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let ipath = join(path, &i.to_string());
            let name = self.string(item, &ipath)?;
            if !known.clone().into_iter().any(|k| k == name) {
                return Err(self.error(&ipath, false, unknown(&format!("{what} preset"), &name, known)));
            }
            if out.iter().any(|p| p.label.as_deref() == Some(name.as_str())) {
                return Err(self.error(&ipath, false, format!("preset `{name}` appears twice")));
            }
            out.push(Point { label: Some(name), value: i as f64, path: ipath });
        }
        Ok(out)
    }

    /// Values of one `vary`/`parameters` entry: a list, a labelled map, or a from/to/step range.
    pub(crate) fn points(&self, v: &Value, path: &[String], unit: &str) -> Result<Vec<Point>, SpecError> {
        let points: Vec<Point> = match v {
            Value::Sequence(items) => items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    let ipath = join(path, &i.to_string());
                    Ok(Point { label: None, value: self.number(item, &ipath)?, path: ipath })
                })
                .collect::<Result<_, SpecError>>()?,
            Value::Mapping(m) if m.keys().any(|k| matches!(k.as_str(), Some("from" | "to" | "step"))) => {
                let values = self.range(v, path, unit)?;
                // Each value becomes a task: refuse before building a point for each.
                if values.len() > MAX_TASKS {
                    return Err(self.error(path, false, too_many("values", values.len(), MAX_TASKS)));
                }
                values.into_iter().map(|value| Point { label: None, value, path: path.to_vec() }).collect()
            }
            Value::Mapping(_) => self
                .entries(v, path, "a labelled map")?
                .into_iter()
                .map(|(label, item)| {
                    let ipath = join(path, &label);
                    Ok(Point { label: Some(label), value: self.number(item, &ipath)?, path: ipath })
                })
                .collect::<Result<_, SpecError>>()?,
            other => {
                return Err(self.error(
                    path,
                    false,
                    format!(
                        "expected a list, a labelled map or a from/to/step range, got {}",
                        describe(other)
                    ),
                ))
            }
        };
        if points.is_empty() {
            return Err(self.error(path, false, "no values: give at least one"));
        }
        let mut seen = BTreeSet::new();
        for pt in &points {
            if !seen.insert(pt.value.to_bits()) {
                return Err(self.error(
                    &pt.path,
                    false,
                    format!("value {} appears twice", format_value(pt.value)),
                ));
            }
        }
        Ok(points)
    }

    /// A `{from, to, step}` map expanded with `grid::range` (both ends included).
    pub(crate) fn range(&self, v: &Value, path: &[String], unit: &str) -> Result<Vec<f64>, SpecError> {
        let fields = self.strict(v, path, &["range"])?;
        let get = |key: &str| -> Result<f64, SpecError> {
            match fields.get(key) {
                Some(x) => self.number(x, &join(path, key)),
                None => Err(self.error(
                    path,
                    false,
                    format!("a range needs `from`, `to` and `step`; `{key}` is missing"),
                )),
            }
        };
        let (from, to, step) = (get("from")?, get("to")?, get("step")?);
        if step <= 0.0 {
            let u = if unit.is_empty() { String::new() } else { format!(" {unit}") };
            return Err(self.error(
                &join(path, "step"),
                false,
                format!("must be > 0{u}, got {}", format_value(step)),
            ));
        }
        if from > to {
            return Err(self.error(
                &join(path, "to"),
                false,
                format!("must not be below `from` ({}), got {}", format_value(from), format_value(to)),
            ));
        }
        crate::grid::range(from, to, step).map_err(|e| self.error(path, false, e))
    }

    pub(crate) fn required<'v>(
        &self,
        f: &BTreeMap<String, &'v Value>,
        key: &str,
    ) -> Result<&'v Value, SpecError> {
        f.get(key).copied().ok_or_else(|| self.error(&[], false, format!("missing required key `{key}`")))
    }

    pub(crate) fn sim_settings(
        &self,
        f: &BTreeMap<String, &Value>,
        presets: &Presets,
    ) -> Result<SimSettings, SpecError> {
        // A spec that varies the preset (`vary: { vehicle.preset: [...] }`) starts from the
        // first: its `vehicle:` may then write only the keys it holds fixed.
        let varied = f.get("vary").and_then(|v| v.get(VEHICLE_PRESET));
        if let Some(values) = varied {
            let vpath = p(&["vary", VEHICLE_PRESET]);
            if let Some((_, vehicle)) = self.vehicle_presets(f, values, &vpath, presets)?.into_iter().next() {
                return self.settings_after_vehicle(f, presets, vehicle, None);
            }
        }
        let (vehicle, vehicle_preset) = match f.get("vehicle") {
            None => (
                presets.vehicles.get("table3").copied().unwrap_or(Vehicle::TABLE3),
                Some("table3".to_string()),
            ),
            Some(Value::String(name)) => match presets.vehicles.get(name) {
                Some(v) => (*v, Some(name.clone())),
                None => {
                    let known = presets.vehicles.keys().map(|k| k.as_str());
                    return Err(self.error(&p(&["vehicle"]), false, unknown("vehicle preset", name, known)));
                }
            },
            Some(v) => {
                let vehicle = self.vehicle_map(v, &p(&["vehicle"]), Some(presets))?;
                (vehicle, v.get("preset").and_then(Value::as_str).map(str::to_string))
            }
        };
        self.settings_after_vehicle(f, presets, vehicle, vehicle_preset)
    }

    /// The settings other than the vehicle, which is resolved.
    fn settings_after_vehicle(
        &self,
        f: &BTreeMap<String, &Value>,
        presets: &Presets,
        vehicle: Vehicle,
        vehicle_preset: Option<String>,
    ) -> Result<SimSettings, SpecError> {
        let duration = match f.get("duration") {
            None => quarter_car::DEFAULT_DURATION,
            Some(v) => self.quantity(v, &p(&["duration"]), Rule::Positive, "s")?,
        };
        let sample_rate = match f.get("sample_rate") {
            None => quarter_car::DEFAULT_SAMPLE_RATE,
            Some(v) => self.quantity(v, &p(&["sample_rate"]), Rule::Positive, "Hz")?,
        };
        let mut solver = Tolerances::default();
        if let Some(v) = f.get("solver") {
            let spath = p(&["solver"]);
            let sf = self.strict(v, &spath, &["solver"])?;
            for (key, slot, rule) in [
                ("rtol", &mut solver.rtol, Rule::Positive),
                ("atol", &mut solver.atol, Rule::Positive),
                ("max_step", &mut solver.max_step, Rule::NonNegative),
            ] {
                if let Some(x) = sf.get(key) {
                    *slot = self.quantity(x, &join(&spath, key), rule, schema::unit("solver", key))?;
                }
            }
        }
        // Before the road, which is built over the duration.
        let mut settings =
            SimSettings { vehicle, vehicle_preset, road: Road::step(0.1), duration, sample_rate, solver };
        if let Some((field, message)) = settings_error(&settings.simulation(Inerter::None)) {
            return Err(self.error(&field, false, message));
        }
        if let Some(v) = f.get("road") {
            settings.road = self.road_map(v, &p(&["road"]), &presets.root, duration)?;
        }
        Ok(settings)
    }
}
