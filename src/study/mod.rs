//! Study kinds, the unit of extension: each kind is one module here that owns its spec keys,
//! their parsing, its task planning, the assembly of its results and the views it offers the
//! report. A module gives the registry a [`Kind`] (name, keys, parser) and its parsed study
//! implements [`StudyKind`]; adding a kind is a new file beside these and one line in
//! [`KINDS`] (ripgrep's `Flag` trait and `FLAGS` list are the model). Nothing outside this
//! module names a kind.

pub mod described;
pub mod frequency_response;
pub mod identification;
pub mod inertance_sweep;
pub mod optimisation;
pub mod paper;
pub mod quarter_car;
pub mod sensitivity;
pub mod suspension_study;
pub mod vary;

pub use frequency_response::FrequencyResponseStudy;
pub use inertance_sweep::InertanceSweep;
pub use optimisation::OptimisationStudy;
pub use quarter_car::{Configuration, FigureChoice, QuarterCarStudy, Run};
pub use suspension_study::{ParameterSweep, SuspensionStudy};

use crate::compute::{TaskInput, TaskKind};
use crate::plan::{self, Task};
use crate::results::{Series, View};
use crate::spec::schema::{self, Key};
use crate::spec::{decode, display_path, p, read, unknown, Doc, Presets, SpecError};
use polars::prelude::{Column, DataFrame};
use serde_yaml::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The inputs of a study its computations do not use, as its `inputs` list them for the
/// report (`unused: <path> | <why>`): the vehicle's spring and damper when every configuration
/// is a strut (`plan::used`), and `more` besides. `None` when there are none.
pub(crate) fn unused_inputs(every_one_a_strut: bool, more: &[(&str, &str)]) -> Option<serde_json::Value> {
    let vehicle = crate::compute::used::unused(every_one_a_strut).iter().map(|u| (u.path, u.because));
    let map: serde_json::Map<String, serde_json::Value> =
        vehicle.chain(more.iter().copied()).map(|(path, why)| (path.to_string(), why.into())).collect();
    (!map.is_empty()).then(|| map.into())
}

/// One fully resolved study of one spec file.
#[derive(Debug)]
pub struct Study {
    pub name: String,
    pub title: String,
    pub report: String,
    /// `report_title:`: the title of the report when several studies share it.
    pub report_title: Option<String>,
    pub figure: Option<u32>,
    pub note: Option<String>,
    /// `budget:`: seconds of estimated work this study may take, above the run's limit.
    pub budget: Option<f64>,
    /// The `paper:` block, verbatim (JSON null when absent).
    pub paper: serde_json::Value,
    pub spec_file: String,
    /// The spec file as it was given (relative to the working folder, or absolute): where
    /// `results` finds the spec again from the cache's index.
    pub spec_path: PathBuf,
    /// blake3 of the spec file's bytes and of the files it reads (a road profile;
    /// `Doc::inputs_hash`), hex.
    pub spec_hash: String,
    /// The `study:` value: the name of one of [`KINDS`].
    pub kind_name: &'static str,
    /// What that kind parsed.
    pub kind: Box<dyn StudyKind>,
}

impl Study {
    /// The parsed study as its kind's own type, if it is of that kind (for tests and tools
    /// that know the kind they asked for).
    pub fn kind_as<T: 'static>(&self) -> Option<&T> {
        // Through the trait object, not the box (which is `Any` itself).
        (*self.kind).as_any().downcast_ref()
    }
}

/// A kind of study as the registry lists it: the `study:` value a spec names, its keys (its
/// rows of the reference) and its parser. Adding a kind is a module beside these with a
/// `KIND` of this type and a study type implementing [`StudyKind`], and one line in [`KINDS`].
pub struct Kind {
    /// The `study:` value.
    pub name: &'static str,
    /// The spec keys of the kind, grouped under its name.
    pub keys: &'static [Key],
    /// Parses the kind's keys (the shared ones are parsed already). The last argument is the
    /// spec's `paper:` block, for a kind that plans simulations for the paper add-on.
    pub parse: ParseFn,
}

/// A kind's parser: the document, its top-level fields, the presets, the `paper:` block.
pub type ParseFn = fn(
    &Doc,
    &BTreeMap<String, &Value>,
    &Presets,
    &serde_json::Value,
) -> Result<Box<dyn StudyKind>, SpecError>;

/// The registry: every kind, in the order the reference lists them.
pub const KINDS: &[Kind] = &[
    inertance_sweep::KIND,
    quarter_car::KIND,
    suspension_study::KIND,
    optimisation::KIND,
    frequency_response::KIND,
    sensitivity::KIND,
    identification::KIND,
];

/// A study as its kind parsed it: what it computes, and how its results assemble.
pub trait StudyKind: AsAny + std::fmt::Debug + Send + Sync {
    /// What the kind computes, task by task, in series order ([`tasks`] keys them).
    fn tasks(&self) -> Vec<Planned>;

    /// The study's results from its tasks' frames (`frame` gives a task's, read back from the
    /// cache; for a long time series only its plot subsample, `source` where all of it is).
    fn assemble(
        &self,
        name: &str,
        tasks: &[Task],
        frame: &dyn Fn(&Task) -> Result<DataFrame, String>,
        source: &dyn Fn(&Task) -> Option<crate::results::SeriesSource>,
    ) -> Result<Assembled, String>;

    /// Runs an iterative kind (an optimisation) through `batch`, one generation a call, so its
    /// tasks become known; the other kinds' tasks are known from the spec alone.
    fn drive(&mut self, _name: &str, _batch: &mut Batch<'_>) {}

    /// An iterative kind's search sized before it runs, for the budgets
    /// (`budget::check_searches`) and `plan`.
    fn search_size(&self, _name: &str) -> Option<SearchSize> {
        None
    }

    /// `Some((missing, total))` evaluations of an iterative kind not yet driven to its end.
    fn pending(&self) -> Option<(usize, usize)> {
        None
    }

    /// An iterative kind's evaluations seen while it was driven, and the first batch it still
    /// needs: `(driven, pending)` of [`StudyTasks`].
    fn into_evaluation_tasks(self: Box<Self>) -> (Vec<Task>, Vec<Task>) {
        Default::default()
    }
}

/// How big a search is before it runs: how many evaluations it makes, and the task of its
/// costliest candidate (what each evaluation is costed as).
#[derive(Debug, Clone)]
pub struct SearchSize {
    pub evaluations: usize,
    /// `evaluations` is the search's cap (NSGA-II's population times its generations, a
    /// pattern search's polls); otherwise a generous typical size, the cap being far larger.
    pub capped: bool,
    /// At most how many full simulations of the report's designs follow the search (a
    /// front's extremes and knee, the references).
    pub designs: usize,
    pub like: Task,
}

/// For [`Study::kind_as`]: any study type as `Any`, without a line in each kind.
pub trait AsAny {
    fn as_any(&self) -> &dyn std::any::Any;
}

impl<T: std::any::Any> AsAny for T {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// What an iterative kind asks of its caller: each task's one row of values
/// (`plan::task_columns` order), or why its model gave none, for a batch of tasks, in order;
/// or `None` to stop there (nothing more is cached, or the caller failed and keeps its error).
pub type Batch<'a> = dyn FnMut(&[Task]) -> Option<Vec<TaskOutcome>> + 'a;

/// One task's answer in a [`Batch`]: its row, or why its model gave none.
pub type TaskOutcome = Result<Vec<f64>, Failure>;

/// Why a candidate's model gave no result. A search takes it as an infeasible candidate
/// (Deb's rules), not as its own error; the cache keeps it as a one-value entry
/// ([`Failure::COLUMNS`]), so a rerun or a read-only replay meets the same failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Failure {
    /// A mode of the car that does not decay: the H2 norm is infinite.
    Unstable,
    /// The model or its solver gave up (an ODE step that would not converge, a singular system).
    Solver,
    /// A metric came out NaN or infinite.
    NonFinite,
}

impl Failure {
    /// The columns of a failure's cache entry: its code.
    pub const COLUMNS: [&'static str; 1] = ["failure"];
    pub const ALL: [Failure; 3] = [Failure::Unstable, Failure::Solver, Failure::NonFinite];

    pub fn code(self) -> f64 {
        match self {
            Failure::Unstable => 1.0,
            Failure::Solver => 2.0,
            Failure::NonFinite => 3.0,
        }
    }

    pub fn from_code(code: f64) -> Option<Failure> {
        Failure::ALL.into_iter().find(|f| f.code() == code)
    }

    /// The word a count of failures takes ("12 of 4,800 candidates unstable").
    pub fn word(self) -> &'static str {
        match self {
            Failure::Unstable => "unstable",
            Failure::Solver => "failed in the solver",
            Failure::NonFinite => "with a non-finite metric",
        }
    }

    /// What it means, for an error naming the reason.
    pub fn meaning(self) -> &'static str {
        match self {
            Failure::Unstable => "a mode of the car does not decay, so its H2 norm is infinite",
            Failure::Solver => "the model or its solver gave no result",
            Failure::NonFinite => "a metric came out NaN or infinite",
        }
    }
}

/// The kind named `name`, if the registry has one.
pub fn kind(name: &str) -> Option<&'static Kind> {
    KINDS.iter().find(|k| k.name == name)
}

/// The names of every kind, in registry order.
pub fn kind_names() -> Vec<&'static str> {
    KINDS.iter().map(|k| k.name).collect()
}

/// Every key a spec or preset may hold: the shared schema's, then each kind's.
pub fn all_keys() -> Vec<Key> {
    let mut out = schema::KEYS.to_vec();
    for kind in KINDS {
        out.extend_from_slice(kind.keys);
    }
    out.extend_from_slice(crate::spec::strut::KEYS);
    out.extend_from_slice(crate::spec::half_car::KEYS);
    out
}

/// The rows of one map (`group`) among a kind's keys.
pub(crate) fn group<'k>(keys: &'k [Key], group: &str) -> Vec<&'k Key> {
    keys.iter().filter(|k| k.group == group).collect()
}

/// One task as a kind plans it: the label of the series or point it feeds, the series' index,
/// what it computes and from what. [`tasks`] keys it.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    pub label: String,
    pub series: usize,
    pub kind: TaskKind,
    pub input: TaskInput,
}

/// What a kind makes of its tasks' frames, for `results::StudyOutput`.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// The resolved inputs (JSON; shapes as `results.rs` documents).
    pub inputs: serde_json::Value,
    pub series: Vec<Series>,
    /// The tidy table (`StudyOutput::summary`).
    pub summary: DataFrame,
    /// The varied input paths (quarter-car studies) and the views the kind offers.
    pub varied: Vec<String>,
    pub views: Vec<View>,
    /// Simulations planned for the paper add-on (`paper`), not part of the study's own views.
    pub companions: Vec<Series>,
}

/// The tasks of a study, keyed, in series order (within a series, point order).
pub fn tasks(study: &Study) -> Vec<Task> {
    study
        .kind
        .tasks()
        .into_iter()
        .map(|t| plan::task(&study.name, t.label, t.series, t.kind, t.input))
        .collect()
}

/// [`tasks`], and the evaluations an iterative kind has seen (and the first batch it still
/// needs): what `plan` lists and `cache gc` keeps.
pub fn tasks_and_evaluations(study: Study) -> Vec<Task> {
    let StudyTasks { mut own, driven, pending } = study_tasks(study);
    own.extend(driven);
    own.extend(pending);
    own
}

/// A study's tasks in the order `plan` lists them.
pub struct StudyTasks {
    /// [`tasks`]: what the kind plans from its spec.
    pub own: Vec<Task>,
    /// The evaluations an iterative kind read from the cache (or computed) while it was driven:
    /// known good, they need no second look.
    pub driven: Vec<Task>,
    /// The first batch an iterative kind still needs.
    pub pending: Vec<Task>,
}

pub fn study_tasks(study: Study) -> StudyTasks {
    let own = tasks(&study);
    let (driven, pending) = study.kind.into_evaluation_tasks();
    StudyTasks { own, driven, pending }
}

/// A tidy table built row by row: `study`, `configuration`, then number columns (and text
/// columns, a categorical input such as `vehicle.preset`) in the order they were first
/// declared or set; a column a row does not set is null there (an input that does not apply
/// to that simulation).
#[derive(Default)]
pub struct Tidy {
    configuration: Vec<String>,
    columns: Vec<(String, Cells)>,
}

/// One column of a [`Tidy`] table.
enum Cells {
    Numbers(Vec<Option<f64>>),
    Texts(Vec<Option<String>>),
}

impl Tidy {
    /// Fixes a column's place before any row sets it.
    pub fn declare(&mut self, name: &str) {
        if !self.columns.iter().any(|(n, _)| n == name) {
            self.columns.push((name.to_string(), Cells::Numbers(Vec::new())));
        }
    }

    /// Fixes a text column's place before any row sets it.
    pub fn declare_text(&mut self, name: &str) {
        if !self.columns.iter().any(|(n, _)| n == name) {
            self.columns.push((name.to_string(), Cells::Texts(Vec::new())));
        }
    }

    /// Starts a row of `configuration`; returns its index for [`Tidy::set`].
    pub fn row(&mut self, configuration: &str) -> usize {
        self.configuration.push(configuration.to_string());
        self.configuration.len() - 1
    }

    /// Sets a cell; a metric's value that stands for "undefined" ([`crate::quantity::defined`])
    /// is set null, so every view of the table (report, `results`) shows it as missing.
    pub fn set(&mut self, row: usize, name: &str, value: Option<f64>) {
        let value = value.and_then(|v| crate::quantity::defined(name, v));
        self.declare(name);
        if let Some((_, Cells::Numbers(column))) = self.columns.iter_mut().find(|(n, _)| n == name) {
            column.resize(row, None);
            column.push(value);
        }
    }

    /// Sets a cell of a text column (declared by [`Tidy::declare_text`] or here).
    pub fn set_text(&mut self, row: usize, name: &str, value: Option<&str>) {
        self.declare_text(name);
        if let Some((_, Cells::Texts(column))) = self.columns.iter_mut().find(|(n, _)| n == name) {
            column.resize(row, None);
            column.push(value.map(str::to_string));
        }
    }

    pub fn finish(self, study: &str) -> Result<DataFrame, String> {
        let height = self.configuration.len();
        let mut columns = vec![
            Column::new("study".into(), vec![study.to_string(); height]),
            Column::new("configuration".into(), self.configuration),
        ];
        for (name, cells) in self.columns {
            columns.push(match cells {
                Cells::Numbers(mut values) => {
                    values.resize(height, None);
                    Column::new(name.into(), values)
                }
                Cells::Texts(mut values) => {
                    values.resize(height, None);
                    Column::new(name.into(), values)
                }
            });
        }
        DataFrame::new(height, columns).map_err(|e| e.to_string())
    }
}

pub use crate::results::column;

/// Everything `run` does to one spec file before computing: decode, parse, validate, expand
/// to tasks and key them (`file` names the spec in messages, and an identification's records
/// are read relative to its folder, under the presets' root). Returns the task count. No physics runs, so the fuzz target
/// (`tests/fuzz/`) and its replay test can call it on arbitrary bytes.
pub fn check_bytes(file: &str, bytes: &[u8], presets: &Presets) -> Result<usize, SpecError> {
    let src = decode(file, bytes.to_vec())?;
    let mut study = parse_study(file, &src, presets)?;
    // Without a cache an iterative kind knows its first batch only, as `plan` lists it.
    let name = study.name.clone();
    study.kind.drive(&name, &mut |_| None);
    let tasks = tasks_and_evaluations(study);
    // Keys are 64 hex digits of blake3; anything else would break the cache's file names.
    debug_assert!(tasks.iter().all(|t| t.key.len() == 64 && t.key.bytes().all(|b| b.is_ascii_hexdigit())));
    Ok(tasks.len())
}

/// Loads the presets of `experiments_dir` and every spec of `files`, validating all of them
/// before anything is computed. Study names must be unique (they name cache rows and reports).
pub fn load_studies(experiments_dir: &Path, files: &[PathBuf], root: &Path) -> Result<Vec<Study>, SpecError> {
    // A spec's presets: those beside it, then the experiments folder's, then the project's
    // (`root/experiments/presets`), each folder read once.
    let project = root.join("experiments");
    let mut presets_of: Vec<(PathBuf, Presets)> = Vec::new();
    let mut studies: Vec<Study> = Vec::new();
    for file in files {
        let dir = match file.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let at = match presets_of.iter().position(|(d, _)| *d == dir) {
            Some(i) => i,
            None => {
                let chain = Presets::load_chain(&dir, &[experiments_dir, &project], root)?;
                presets_of.push((dir, chain));
                presets_of.len() - 1
            }
        };
        let src = read(file, root)?;
        let mut study = parse_study(&display_path(file, root), &src, &presets_of[at].1)?;
        study.spec_path = file.clone();
        if let Some(first) = studies.iter().find(|s| s.name == study.name) {
            let doc = Doc::parse(&study.spec_file, &src)?;
            return Err(doc.error(
                &["name".into()],
                false,
                format!("study `{}` is already defined in {}", study.name, first.spec_file),
            ));
        }
        let titled = |s: &&Study| s.report == study.report && s.report_title.is_some();
        if let (Some(first), Some(title)) = (studies.iter().find(titled), &study.report_title) {
            if first.report_title.as_ref() != Some(title) {
                let doc = Doc::parse(&study.spec_file, &src)?;
                return Err(doc.error(
                    &["report_title".into()],
                    false,
                    format!("report `{}` is already titled differently in {}", study.report, first.spec_file),
                ));
            }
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
    let Some(kind) = kind(&kind_name) else {
        return Err(doc.error(&p(&["study"]), false, unknown("study kind", &kind_name, kind_names())));
    };
    let mut keys: Vec<&Key> = schema::keys_of("study").collect();
    keys.extend(group(kind.keys, kind.name));
    let fields = doc.strict_in(&doc.root, &[], "study", &keys)?;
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
    let report_title =
        fields.get("report_title").map(|v| doc.string(v, &p(&["report_title"]))).transpose()?;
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
    let budget = match fields.get("budget") {
        Some(v) => {
            let seconds = doc.number(v, &p(&["budget"]))?;
            if !(seconds.is_finite() && seconds > 0.0) {
                return Err(doc.error(
                    &p(&["budget"]),
                    false,
                    format!(
                        "must be a positive number of seconds, got {}",
                        crate::format::format_value(seconds)
                    ),
                ));
            }
            Some(seconds)
        }
        None => None,
    };
    let paper = match fields.get("paper") {
        Some(v) => serde_json::to_value(v)
            .map_err(|e| doc.error(&p(&["paper"]), false, format!("cannot be read as data: {e}")))?,
        None => serde_json::Value::Null,
    };
    let parsed = (kind.parse)(&doc, &fields, presets, &paper)?;
    Ok(Study {
        name,
        title,
        report,
        report_title,
        figure,
        note,
        budget,
        paper,
        spec_file: file.to_string(),
        spec_path: PathBuf::from(file),
        spec_hash: doc.inputs_hash(),
        kind_name: kind.name,
        kind: parsed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_within_their_group() {
        let keys = all_keys();
        for (i, a) in keys.iter().enumerate() {
            assert!(!keys[i + 1..].iter().any(|b| b.group == a.group && b.key == a.key), "{a:?}");
        }
    }

    #[test]
    fn every_kind_lists_its_own_keys() {
        for kind in KINDS {
            assert!(!group(kind.keys, kind.name).is_empty(), "{}", kind.name);
        }
    }
}
