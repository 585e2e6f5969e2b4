//! Study specs: `experiments/*.yaml` (one study a file) and the presets of
//! `experiments/presets/*.yaml`, parsed strictly into typed, fully resolved studies.
//!
//! Parsing goes through `serde_yaml::Value` for structure; every key is checked against
//! [`schema`] (unknown keys get a did-you-mean), every number against its unit's sign rule,
//! and every error names file, line, column and the field's path (positions come from
//! [`locate`]). Nothing here computes physics; designs are checked with the model's own
//! `check()` so the rules live in one place.

pub mod guard;
pub mod locate;
pub mod schema;

use crate::model::flywheel::{DesignError, FlywheelDesign};
use crate::model::metrics::MetricSettings;
use crate::model::ode::Tolerances;
use crate::model::quarter_car::{self, Inerter, Simulation, Vehicle};
use crate::model::road::Road;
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
}

/// A flywheel after presets and overrides, with the preset it started from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NamedFlywheel<'p> {
    pub design: FlywheelDesign,
    pub preset: Option<&'p str>,
}

/// One fully resolved study of one spec file.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    pub name: String,
    pub title: String,
    pub report: String,
    pub figure: Option<u32>,
    pub note: Option<String>,
    /// The `paper:` block, verbatim (JSON null when absent).
    pub paper: serde_json::Value,
    pub spec_file: String,
    /// blake3 of the spec file's bytes (hex).
    pub spec_hash: String,
    pub kind: StudyKind,
}

#[derive(Debug, Clone, PartialEq)]
pub enum StudyKind {
    InertanceSweep(InertanceSweep),
    QuarterCar(QuarterCarStudy),
    SuspensionStudy(SuspensionStudy),
}

impl StudyKind {
    /// The `study:` value.
    pub fn name(&self) -> &'static str {
        match self {
            StudyKind::InertanceSweep(_) => "inertance-sweep",
            StudyKind::QuarterCar(_) => "quarter-car",
            StudyKind::SuspensionStudy(_) => "suspension-study",
        }
    }
}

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
            road: self.road,
            duration: self.duration,
            sample_rate: self.sample_rate,
            tolerances: self.solver,
        }
    }
}

/// Time responses of named inerter configurations (paper Fig 8, Tables 5-6).
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterCarStudy {
    pub sim: SimSettings,
    pub metrics: MetricSettings,
    pub configurations: Vec<Configuration>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    pub label: String,
    pub inerter: Inerter,
    pub flywheel_preset: Option<String>,
    pub warnings: Vec<String>,
}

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

/// How a file is named in messages: relative to `root` when inside it.
pub fn display_path(file: &Path, root: &Path) -> String {
    file.strip_prefix(root).unwrap_or(file).display().to_string()
}

fn read(file: &Path, root: &Path) -> Result<String, SpecError> {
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
fn decode(file: &str, bytes: Vec<u8>) -> Result<String, SpecError> {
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

/// Everything `run` does to one spec file before computing: decode, parse, validate, expand
/// to tasks and key them. Returns the task count. No physics runs, so the fuzz target
/// (`tests/fuzz/`) and its replay test can call it on arbitrary bytes.
pub fn check_bytes(file: &str, bytes: &[u8], presets: &Presets) -> Result<usize, SpecError> {
    let src = decode(file, bytes.to_vec())?;
    let study = parse_study(file, &src, presets)?;
    let tasks = crate::plan::tasks(&study);
    // Keys are 64 hex digits of blake3; anything else would break the cache's file names.
    debug_assert!(tasks.iter().all(|t| t.key.len() == 64 && t.key.bytes().all(|b| b.is_ascii_hexdigit())));
    Ok(tasks.len())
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
    /// Loads `experiments_dir/presets/{flywheels,vehicles}.yaml`; a missing file is no presets.
    pub fn load(experiments_dir: &Path, root: &Path) -> Result<Presets, SpecError> {
        let mut presets = Presets::default();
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

/// Loads the presets of `experiments_dir` and every spec of `files`, validating all of them
/// before anything is computed. Study names must be unique (they name cache rows and reports).
pub fn load_studies(experiments_dir: &Path, files: &[PathBuf], root: &Path) -> Result<Vec<Study>, SpecError> {
    let presets = Presets::load(experiments_dir, root)?;
    let mut studies: Vec<Study> = Vec::new();
    for file in files {
        let src = read(file, root)?;
        let study = parse_study(&display_path(file, root), &src, &presets)?;
        if let Some(first) = studies.iter().find(|s| s.name == study.name) {
            let doc = Doc::parse(&study.spec_file, &src)?;
            return Err(doc.error(
                &["name".into()],
                false,
                format!("study `{}` is already defined in {}", study.name, first.spec_file),
            ));
        }
        studies.push(study);
    }
    Ok(studies)
}

/// Parses one spec file's text. `file` is only for messages.
pub fn parse_study(file: &str, src: &str, presets: &Presets) -> Result<Study, SpecError> {
    let doc = Doc::parse(file, src)?;
    let top = doc.entries(&doc.root, &[], "a study map")?;
    let get = |key: &str| top.iter().find(|(k, _)| k == key).map(|(_, v)| *v);
    let kind_name = match get("study") {
        Some(v) => doc.string(v, &p(&["study"]))?,
        None => return Err(doc.error(&[], false, "missing required key `study`")),
    };
    let kinds = ["inertance-sweep", "quarter-car", "suspension-study"];
    if !kinds.contains(&kind_name.as_str()) {
        return Err(doc.error(&p(&["study"]), false, unknown("study kind", &kind_name, kinds)));
    }
    let fields = doc.strict(&doc.root, &[], &["study", &kind_name])?;
    let required = |key: &str| -> Result<&Value, SpecError> {
        fields.get(key).copied().ok_or_else(|| doc.error(&[], false, format!("missing required key `{key}`")))
    };
    let name = doc.slug(required("name")?, &p(&["name"]))?;
    let report = match fields.get("report") {
        Some(v) => doc.slug(v, &p(&["report"]))?,
        None => name.clone(),
    };
    let title = match fields.get("title") {
        Some(v) => doc.string(v, &p(&["title"]))?,
        None => name.clone(),
    };
    let figure = match fields.get("figure") {
        Some(v) => {
            let f = doc.number(v, &p(&["figure"]))?;
            if !(f >= 0.0 && f.fract() == 0.0 && f <= u32::MAX as f64) {
                return Err(doc.error(&p(&["figure"]), false, format!("must be a whole number, got {f}")));
            }
            Some(f as u32)
        }
        None => None,
    };
    let note = fields.get("note").map(|v| doc.string(v, &p(&["note"]))).transpose()?;
    let paper = match fields.get("paper") {
        Some(v) => serde_json::to_value(v)
            .map_err(|e| doc.error(&p(&["paper"]), false, format!("cannot be read as data: {e}")))?,
        None => serde_json::Value::Null,
    };
    let kind = match kind_name.as_str() {
        "inertance-sweep" => StudyKind::InertanceSweep(doc.inertance_sweep(&fields, presets)?),
        "quarter-car" => StudyKind::QuarterCar(doc.quarter_car(&fields, presets)?),
        _ => StudyKind::SuspensionStudy(doc.suspension_study(&fields, presets)?),
    };
    Ok(Study {
        name,
        title,
        report,
        figure,
        note,
        paper,
        spec_file: file.to_string(),
        spec_hash: blake3::hash(src.as_bytes()).to_hex().to_string(),
        kind,
    })
}

fn p(segments: &[&str]) -> Vec<String> {
    segments.iter().map(|s| s.to_string()).collect()
}

fn join(path: &[String], segment: &str) -> Vec<String> {
    let mut out = path.to_vec();
    out.push(segment.to_string());
    out
}

fn unknown<'a>(what: &str, word: &str, known: impl IntoIterator<Item = &'a str> + Clone) -> String {
    let list: Vec<&str> = known.clone().into_iter().collect();
    match schema::did_you_mean(word, known) {
        Some(s) => format!("unknown {what} `{word}`; did you mean `{s}`? (known: {})", list.join(", ")),
        None => format!("unknown {what} `{word}`; known: {}", list.join(", ")),
    }
}

/// What a YAML node is, for "expected X, got Y" messages.
fn describe(v: &Value) -> String {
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
enum Rule {
    Positive,
    NonNegative,
}

/// The sign rule of each flywheel parameter (`slot_count`'s wholeness is the model's rule).
fn flywheel_rule(name: &str) -> Rule {
    match name {
        "slot_offset" | "slot_count" => Rule::NonNegative,
        _ => Rule::Positive,
    }
}

/// Shortest round-trip text of a number: `700.0` as `700`, `0.045` as `0.045`, and very
/// small or large magnitudes in exponent form (`1e-9`, not `0.000000001`).
pub fn format_value(v: f64) -> String {
    let magnitude = v.abs();
    if magnitude != 0.0 && magnitude.is_finite() && !(1e-4..1e15).contains(&magnitude) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The most tasks one study may plan (designs of a sweep, points of a suspension study): far
/// past any study of the paper, and few enough that planning never exhausts memory.
pub const MAX_TASKS: usize = 100_000;

/// The most b(omega) values one inertance sweep may compute (designs x speeds): a few hundred
/// MB of frames.
pub const MAX_SWEEP_VALUES: usize = 20_000_000;

fn too_many(what: &str, n: usize, max: usize) -> String {
    format!("{n} {what} is too many (at most {max})")
}

/// One design of a `vary` grid: each varied parameter's value and the path it came from.
type GridPoint = BTreeMap<String, (f64, Vec<String>)>;

/// One parsed document and its text, to locate errors in.
struct Doc<'a> {
    file: &'a str,
    src: &'a str,
    root: Value,
}

/// A value of a `vary`/`parameters` entry with its label (labelled maps) and its path.
struct Point {
    label: Option<String>,
    value: f64,
    path: Vec<String>,
}

impl<'a> Doc<'a> {
    fn parse(file: &'a str, src: &'a str) -> Result<Doc<'a>, SpecError> {
        let root: Value = serde_yaml::from_str(src).map_err(|e| syntax_error(file, src, &e))?;
        Ok(Doc { file, src, root })
    }

    /// An error at `path` (at its key when `at_key`), located at the deepest part of the path
    /// present in the document (a missing key is reported at the map that lacks it).
    fn error(&self, path: &[String], at_key: bool, message: impl Into<String>) -> SpecError {
        let mut location = locate::locate(self.src, path, at_key);
        let mut n = path.len();
        while location.is_none() && n > 0 {
            n -= 1;
            location = locate::locate(self.src, &path[..n], false);
        }
        SpecError { file: self.file.to_string(), location, path: path.join("."), message: message.into() }
    }

    fn entries<'v>(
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

    /// A map whose keys must all belong to `groups` of the schema.
    fn strict<'v>(
        &self,
        v: &'v Value,
        path: &[String],
        groups: &[&str],
    ) -> Result<BTreeMap<String, &'v Value>, SpecError> {
        let what = format!("a {} map", groups.last().copied().unwrap_or("study"));
        let mut out = BTreeMap::new();
        for (key, value) in self.entries(v, path, &what)? {
            if !groups.iter().any(|g| schema::key(g, &key).is_some()) {
                let known: Vec<&str> =
                    groups.iter().flat_map(|g| schema::keys_of(g)).map(|k| k.key).collect();
                return Err(self.error(&join(path, &key), true, unknown("key", &key, known.iter().copied())));
            }
            out.insert(key, value);
        }
        Ok(out)
    }

    fn number(&self, v: &Value, path: &[String]) -> Result<f64, SpecError> {
        match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(self.error(path, false, format!("expected a number, got {}", describe(v)))),
        }
    }

    /// A number obeying `rule`, in `unit` (for the message).
    fn quantity(&self, v: &Value, path: &[String], rule: Rule, unit: &str) -> Result<f64, SpecError> {
        let x = self.number(v, path)?;
        let (ok, bound) = match rule {
            Rule::Positive => (x > 0.0, "> 0"),
            Rule::NonNegative => (x >= 0.0, ">= 0"),
        };
        if ok {
            return Ok(x);
        }
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        Err(self.error(path, false, format!("must be {bound}{unit}, got {}", format_value(x))))
    }

    fn string(&self, v: &Value, path: &[String]) -> Result<String, SpecError> {
        match v {
            Value::String(s) => Ok(s.clone()),
            _ => Err(self.error(path, false, format!("expected text, got {}", describe(v)))),
        }
    }

    /// Names that become file names: nothing that could leave cache/ or reports/.
    fn slug(&self, v: &Value, path: &[String]) -> Result<String, SpecError> {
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

    fn flywheel_preset<'p>(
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
    fn flywheel_map(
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
        Ok(design)
    }

    fn design_error(&self, e: DesignError, field_path: impl Fn(&str) -> Vec<String>) -> SpecError {
        match e {
            DesignError::Invalid { field, reason } => self.error(&field_path(field), false, reason),
            other => self.error(&field_path(""), false, other.to_string()),
        }
    }

    /// `FlywheelDesign::check`, its errors located at the offending field.
    fn check_design(
        &self,
        d: &FlywheelDesign,
        field_path: impl Fn(&str) -> Vec<String>,
    ) -> Result<Vec<String>, SpecError> {
        d.check()
            .map(|w| w.iter().map(|w| w.to_string()).collect())
            .map_err(|e| self.design_error(e, field_path))
    }

    /// A flywheel given by preset name or inline map.
    fn flywheel<'p>(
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

    fn vehicle_map(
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

    /// Values of one `vary`/`parameters` entry: a list, a labelled map, or a from/to/step range.
    fn points(&self, v: &Value, path: &[String], unit: &str) -> Result<Vec<Point>, SpecError> {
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
    fn range(&self, v: &Value, path: &[String], unit: &str) -> Result<Vec<f64>, SpecError> {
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

    fn inertance_sweep(
        &self,
        f: &BTreeMap<String, &Value>,
        presets: &Presets,
    ) -> Result<InertanceSweep, SpecError> {
        let base = self.flywheel(self.required(f, "flywheel")?, &p(&["flywheel"]), presets)?;
        let base_warnings = self.check_design(&base.design, |field| p(&["flywheel", field]))?;
        let opath = p(&["omega"]);
        let omega = match self.required(f, "omega")? {
            Value::Sequence(items) => items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    self.quantity(item, &join(&opath, &i.to_string()), Rule::NonNegative, "rad/s")
                })
                .collect::<Result<Vec<_>, _>>()?,
            v @ Value::Mapping(_) => {
                let w = self.range(v, &opath, "rad/s")?;
                if w[0] < 0.0 {
                    return Err(self.error(
                        &join(&opath, "from"),
                        false,
                        format!("must be >= 0 rad/s, got {}", format_value(w[0])),
                    ));
                }
                w
            }
            other => {
                return Err(self.error(
                    &opath,
                    false,
                    format!("expected a range map or a list of speeds, got {}", describe(other)),
                ))
            }
        };
        if omega.is_empty() {
            return Err(self.error(&opath, false, "no speeds: give at least one"));
        }
        // The grid of every vary value, built up one parameter at a time.
        let mut vary = Vec::new();
        let mut grid: Vec<(Vec<String>, GridPoint)> = vec![(Vec::new(), BTreeMap::new())];
        if let Some(v) = f.get("vary") {
            let vpath = p(&["vary"]);
            let entries = self.entries(v, &vpath, "a map of flywheel parameters to values")?;
            if entries.is_empty() {
                return Err(self.error(&vpath, false, "nothing to vary: give at least one parameter"));
            }
            for (param, values) in entries {
                let ppath = join(&vpath, &param);
                if !FlywheelDesign::PARAMETERS.contains(&param.as_str()) {
                    return Err(self.error(
                        &ppath,
                        true,
                        unknown("flywheel parameter", &param, FlywheelDesign::PARAMETERS),
                    ));
                }
                let points = self.points(values, &ppath, schema::unit("flywheel", &param))?;
                vary.push((param.clone(), points.iter().map(|pt| pt.value).collect()));
                let designs = grid.len().saturating_mul(points.len());
                if designs > MAX_TASKS {
                    return Err(self.error(&ppath, false, too_many("designs", designs, MAX_TASKS)));
                }
                let values = designs.saturating_mul(omega.len());
                if values > MAX_SWEEP_VALUES {
                    let what = format!("values ({designs} designs x {} speeds)", omega.len());
                    return Err(self.error(&opath, false, too_many(&what, values, MAX_SWEEP_VALUES)));
                }
                let mut next = Vec::with_capacity(grid.len() * points.len());
                for (labels, params) in &grid {
                    for pt in &points {
                        let mut labels = labels.clone();
                        labels.push(
                            pt.label
                                .clone()
                                .unwrap_or_else(|| format!("{param} = {}", format_value(pt.value))),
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
        for (labels, params) in grid {
            let mut design = base.design;
            for (param, (value, vpath)) in &params {
                let unit = schema::unit("flywheel", param);
                self.quantity(&Value::from(*value), vpath, flywheel_rule(param), unit)?;
                design.set(param, *value).map_err(|e| self.design_error(e, |_| vpath.clone()))?;
            }
            let warnings = self.check_design(&design, |field| match params.get(field) {
                Some((_, vpath)) => vpath.clone(),
                None => p(&["flywheel"]),
            })?;
            let label = if labels.is_empty() {
                base.preset.map_or_else(|| "flywheel".to_string(), str::to_string)
            } else {
                labels.join(", ")
            };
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

    fn required<'v>(&self, f: &BTreeMap<String, &'v Value>, key: &str) -> Result<&'v Value, SpecError> {
        f.get(key).copied().ok_or_else(|| self.error(&[], false, format!("missing required key `{key}`")))
    }

    fn sim_settings(
        &self,
        f: &BTreeMap<String, &Value>,
        presets: &Presets,
    ) -> Result<SimSettings, SpecError> {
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
        let road = match f.get("road") {
            None => Road::Step { height: 0.1 },
            Some(v) => {
                let rf = self.strict(v, &p(&["road"]), &["road"])?;
                let spath = p(&["road", "step"]);
                let step =
                    rf.get("step").ok_or_else(|| self.error(&p(&["road"]), false, "missing `step`"))?;
                let sf = self.strict(step, &spath, &["step"])?;
                let hpath = p(&["road", "step", "height"]);
                let height = sf.get("height").ok_or_else(|| self.error(&spath, false, "missing `height`"))?;
                let road = Road::Step { height: self.number(height, &hpath)? };
                road.check().map_err(|e| self.error(&hpath, false, e))?;
                road
            }
        };
        let duration = match f.get("duration") {
            None => quarter_car::DEFAULT_DURATION,
            Some(v) => self.quantity(v, &p(&["duration"]), Rule::Positive, "s")?,
        };
        let sample_rate = match f.get("sample_rate") {
            None => quarter_car::DEFAULT_SAMPLE_RATE,
            Some(v) => self.quantity(v, &p(&["sample_rate"]), Rule::Positive, "Hz")?,
        };
        // The sample count first: with a huge rate it is the rate that is wrong.
        if duration * sample_rate > 1e8 {
            let (d, r) = (format_value(duration), format_value(sample_rate));
            return Err(self.error(
                &p(&["sample_rate"]),
                false,
                format!("{d} s at {r} Hz is more than 1e8 samples"),
            ));
        }
        if duration > 1e4 {
            let d = format_value(duration);
            return Err(self.error(&p(&["duration"]), false, format!("must be at most 10000 s, got {d}")));
        }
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
        Ok(SimSettings { vehicle, vehicle_preset, road, duration, sample_rate, solver })
    }

    fn quarter_car(
        &self,
        f: &BTreeMap<String, &Value>,
        presets: &Presets,
    ) -> Result<QuarterCarStudy, SpecError> {
        let sim = self.sim_settings(f, presets)?;
        let mut metrics = MetricSettings::default();
        if let Some(v) = f.get("metrics") {
            let mpath = p(&["metrics"]);
            let mf = self.strict(v, &mpath, &["metrics"])?;
            for (key, slot) in [
                ("rise_low", &mut metrics.rise_low),
                ("rise_high", &mut metrics.rise_high),
                ("settling_band", &mut metrics.settling_band),
            ] {
                if let Some(x) = mf.get(key) {
                    let kpath = join(&mpath, key);
                    let x = self.number(x, &kpath)?;
                    if !(x > 0.0 && x < 1.0) {
                        return Err(self.error(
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
                        return Err(self.error(
                            &path,
                            false,
                            format!("expected true or false, got {}", describe(other)),
                        ));
                    }
                };
            }
            if metrics.rise_low >= metrics.rise_high {
                return Err(self.error(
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
        let cpath = p(&["configurations"]);
        let entries =
            self.entries(self.required(f, "configurations")?, &cpath, "a map of labelled configurations")?;
        if entries.is_empty() {
            return Err(self.error(&cpath, false, "no configurations: give at least one"));
        }
        let mut configurations = Vec::new();
        for (label, v) in entries {
            let lpath = join(&cpath, &label);
            let cf = self.strict(v, &lpath, &["configuration"])?;
            let ipath = join(&lpath, "inerter");
            let iv = cf
                .get("inerter")
                .ok_or_else(|| self.error(&lpath, false, "missing `inerter` (none, passive or variable)"))?;
            let (inerter, flywheel_preset, warnings) = match iv {
                Value::String(s) if s == "none" => (Inerter::None, None, Vec::new()),
                Value::String(s) => {
                    return Err(self.error(&ipath, false, format!("`{s}` is not an inerter: write `none`, `{{ passive: {{ inertance: .. }} }}` or `{{ variable: {{ flywheel: .. }} }}`")))
                }
                other => {
                    let inf = self.strict(other, &ipath, &["inerter"])?;
                    if inf.len() != 1 {
                        return Err(self.error(&ipath, false, "give exactly one of `passive`, `variable`"));
                    }
                    if let Some(pv) = inf.get("passive") {
                        let ppath = join(&ipath, "passive");
                        let pf = self.strict(pv, &ppath, &["passive"])?;
                        let bpath = join(&ppath, "inertance");
                        let b = pf.get("inertance").ok_or_else(|| self.error(&ppath, false, "missing `inertance`"))?;
                        let inertance = self.quantity(b, &bpath, Rule::NonNegative, "kg")?;
                        (Inerter::Passive { inertance }, None, Vec::new())
                    } else {
                        let vpath = join(&ipath, "variable");
                        let variable = inf.get("variable").copied().unwrap_or(&Value::Null);
                        let vf = self.strict(variable, &vpath, &["variable"])?;
                        let fpath = join(&vpath, "flywheel");
                        let fv = vf.get("flywheel").ok_or_else(|| self.error(&vpath, false, "missing `flywheel`"))?;
                        let fw = self.flywheel(fv, &fpath, presets)?;
                        let warnings = self.check_design(&fw.design, |field| join(&fpath, field))?;
                        (Inerter::Variable { flywheel: fw.design }, fw.preset.map(str::to_string), warnings)
                    }
                }
            };
            configurations.push(Configuration { label, inerter, flywheel_preset, warnings });
        }
        Ok(QuarterCarStudy { sim, metrics, configurations })
    }

    fn suspension_study(
        &self,
        f: &BTreeMap<String, &Value>,
        presets: &Presets,
    ) -> Result<SuspensionStudy, SpecError> {
        let sim = self.sim_settings(f, presets)?;
        let base = self.flywheel(self.required(f, "flywheel")?, &p(&["flywheel"]), presets)?;
        self.check_design(&base.design, |field| p(&["flywheel", field]))?;
        let ppath = p(&["parameters"]);
        let entries =
            self.entries(self.required(f, "parameters")?, &ppath, "a map of flywheel parameters to values")?;
        if entries.is_empty() {
            return Err(self.error(&ppath, false, "no parameters: give at least one"));
        }
        let mut parameters = Vec::new();
        let mut tasks = 0usize;
        for (param, v) in entries {
            let path = join(&ppath, &param);
            if !FlywheelDesign::PARAMETERS.contains(&param.as_str()) {
                return Err(self.error(
                    &path,
                    true,
                    unknown("flywheel parameter", &param, FlywheelDesign::PARAMETERS),
                ));
            }
            let unit = schema::unit("flywheel", &param);
            let mut points = Vec::new();
            let values = self.points(v, &path, unit)?;
            tasks += values.len();
            if tasks > MAX_TASKS {
                return Err(self.error(&path, false, too_many("points in all", tasks, MAX_TASKS)));
            }
            for pt in values {
                let mut design = base.design;
                self.quantity(&Value::from(pt.value), &pt.path, flywheel_rule(&param), unit)?;
                design.set(&param, pt.value).map_err(|e| self.design_error(e, |_| pt.path.clone()))?;
                let warnings = self.check_design(&design, |field| {
                    if field == param {
                        pt.path.clone()
                    } else {
                        p(&["flywheel"])
                    }
                })?;
                points.push(Design {
                    label: format!("{param} = {}", format_value(pt.value)),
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
}
