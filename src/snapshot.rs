//! Snapshot tests of a user's own numbers: `inerterlab snapshot` writes every number a report
//! prints to `reports/<report>.numbers.json` (meant to be committed), and `inerterlab check`
//! recomputes them and lists what moved, the way `dvc metrics diff` or insta do, so a CI job
//! catches a model or input change that moves a published number.
//!
//! The numbers are the cells of the report data's tables, which are already strings at their
//! printed precision, so a snapshot holds exactly what a reader sees. Each is filed under an id
//! `<section>/<table>/<row>/<column>`: the study section (the report's name for tables outside
//! any study), the table's id without the section's prefix, the row's identifying cells (its
//! leading text cells, else its first cell; a number among them as `<column>=<value>`; more
//! cells when those do not tell the rows apart) and the column's id (its header text unless the
//! table gives `column_ids`). The report data is read through its serde form and only tables
//! (`header` + `rows`) are looked at, so a change in how sections are laid out does not change
//! the ids. Provenance (spec hashes, tool version) and the
//! glossary are left out: they are not results, and a comment edited in a spec must not fail a
//! check.
//!
//! `check` runs the pipeline as `run` does, computing whatever is not cached (a fresh CI
//! checkout has no cache, and a model change gives new cache keys, which is exactly what a check
//! must see), but writes no reports.

use crate::report::{self, data::ReportData, ReportError};
use crate::run::{self, Paths, RunError};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// Id -> printed text.
pub type Numbers = BTreeMap<String, String>;

/// The suffix of a snapshot file beside the report's other files.
pub const SUFFIX: &str = ".numbers.json";

#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error("reports: {0}")]
    Report(#[from] ReportError),
    #[error("no report `{name}` in this run (reports: {known})")]
    UnknownReport { name: String, known: String },
    #[error("no snapshot to check against: `{}` does not exist (write one with `inerterlab snapshot`)", path.display())]
    NoSnapshot { path: PathBuf },
    #[error("`{}`: {reason}", path.display())]
    Malformed { path: PathBuf, reason: String },
    #[error("`{}`: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("--{name}: must be a finite number >= 0, got {value}")]
    Tolerance { name: &'static str, value: f64 },
}

impl SnapshotError {
    /// As `run`: 2 for what the user must fix (specs, names, the snapshot file), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            SnapshotError::Run(e) => e.exit_code(),
            SnapshotError::UnknownReport { .. }
            | SnapshotError::NoSnapshot { .. }
            | SnapshotError::Malformed { .. }
            | SnapshotError::Tolerance { .. } => 2,
            SnapshotError::Report(_) | SnapshotError::Io { .. } => 1,
        }
    }
}

/// Every number a report prints, by id, from the report data's serde form.
pub fn numbers(report: &Value) -> Numbers {
    let name = report.get("name").and_then(Value::as_str).unwrap_or("report");
    let mut out = Numbers::new();
    collect(report, name, &mut out);
    out
}

/// [`numbers`] of the report data itself.
pub fn numbers_of(report: &ReportData) -> Numbers {
    // The report data is plain strings, lists and maps: serializing it cannot fail.
    serde_json::to_value(report).map(|v| numbers(&v)).unwrap_or_default()
}

/// Sub-trees that are not results.
const SKIPPED: [&str; 3] = ["provenance", "glossary", "svg"];

fn collect(v: &Value, section: &str, out: &mut Numbers) {
    match v {
        Value::Object(map) => {
            if let (Some(Value::Array(header)), Some(Value::Array(rows))) =
                (map.get("header"), map.get("rows"))
            {
                table(map, header, rows, section, out);
                return;
            }
            // A study section (anything with a name) scopes the tables inside it.
            let section = map.get("name").and_then(Value::as_str).unwrap_or(section);
            for (key, x) in map {
                if !SKIPPED.contains(&key.as_str()) {
                    collect(x, section, out);
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|x| collect(x, section, out)),
        _ => {}
    }
}

fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn table(
    map: &serde_json::Map<String, Value>,
    header: &[Value],
    rows: &[Value],
    section: &str,
    out: &mut Numbers,
) {
    let header: Vec<String> = header.iter().map(text).collect();
    let width = header.len();
    // A table may name its columns by id (`column_ids`, e.g. `body_acceleration.rms`); else
    // the header text is the column's id.
    let columns: Vec<String> = match map.get("column_ids") {
        Some(Value::Array(ids)) if ids.len() == width => ids.iter().map(text).collect(),
        _ => header,
    };
    let column = |c: usize| columns.get(c).cloned().unwrap_or_else(|| format!("column {}", c + 1));
    let numeric =
        |c: usize| map.get("numeric").and_then(|n| n.get(c)).and_then(Value::as_bool).unwrap_or(false);
    let rows: Vec<Vec<String>> = rows
        .iter()
        .filter_map(|r| match r {
            Value::Array(cells) => Some(cells.iter().map(text).collect()),
            _ => None,
        })
        .collect();
    // The leading text columns name a row (a label, a parameter); at least the first does, and
    // never all of them: an all-text table (inputs, "317.5 kg" beside "passive, b = 6 kg") still
    // prints numbers in its last column.
    let most = width.saturating_sub(1).max(1);
    let mut keys = (0..width).take_while(|c| !numeric(*c)).count().clamp(1, most);
    // A number among a row's names is said with its column (`vehicle.suspension_damping=1500`).
    let row_name = |cells: &[String], keys: usize| -> String {
        let name = |(c, cell): (usize, &String)| {
            if numeric(c) {
                format!("{}={cell}", column(c))
            } else {
                cell.clone()
            }
        };
        cells.iter().take(keys).enumerate().map(name).collect::<Vec<_>>().join("/")
    };
    // Rows that the text columns do not tell apart (a configuration at each value of a swept
    // input) are named by the next columns too, until they are told apart.
    let distinct = |keys: usize| {
        let names: std::collections::BTreeSet<String> = rows.iter().map(|r| row_name(r, keys)).collect();
        names.len() == rows.len()
    };
    while keys < most && !distinct(keys) {
        keys += 1;
    }
    let id = map.get("id").and_then(Value::as_str).unwrap_or("table");
    let id =
        id.strip_prefix(section).and_then(|s| s.strip_prefix('-')).filter(|s| !s.is_empty()).unwrap_or(id);
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for cells in &rows {
        let mut row_id = row_name(cells, keys);
        // Rows still named alike stay apart, in page order.
        let n = seen.entry(row_id.clone()).or_insert(0);
        *n += 1;
        if *n > 1 {
            row_id = format!("{row_id}#{n}");
        }
        for (c, cell) in cells.iter().enumerate().skip(keys) {
            if cell.chars().any(|ch| ch.is_ascii_digit()) {
                out.insert(format!("{section}/{id}/{row_id}/{}", column(c)), cell.clone());
            }
        }
    }
}

/// When two printed numbers count as equal: |after - before| <= atol + rtol * |before|.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Tolerance {
    pub fn new(rtol: f64, atol: f64) -> Result<Tolerance, SnapshotError> {
        for (name, value) in [("rtol", rtol), ("atol", atol)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SnapshotError::Tolerance { name, value });
            }
        }
        Ok(Tolerance { rtol, atol })
    }

    fn close(&self, before: f64, after: f64) -> bool {
        (after - before).abs() <= self.atol + self.rtol * before.abs()
    }
}

/// One id that differs between a snapshot and the current numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum Difference {
    Changed { id: String, before: String, after: String, relative: Option<f64> },
    Added { id: String, value: String },
    Removed { id: String, value: String },
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Difference::Changed { id, before, after, relative } => {
                write!(f, "changed  {id}: {before} -> {after}")?;
                match relative {
                    Some(r) => write!(f, " ({:+.3} %)", r * 100.0),
                    None => Ok(()),
                }
            }
            Difference::Added { id, value } => write!(f, "new      {id}: {value}"),
            Difference::Removed { id, value } => write!(f, "removed  {id}: {value}"),
        }
    }
}

/// A printed cell as its text with the numbers taken out (`"# to # kg"`) and the numbers.
fn split_numbers(cell: &str) -> (String, Vec<f64>) {
    let chars: Vec<char> = cell.chars().collect();
    let mut skeleton = String::new();
    let mut values = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts_sign = matches!(chars[i], '+' | '-')
            && chars.get(i + 1).is_some_and(char::is_ascii_digit)
            && (i == 0 || !chars[i - 1].is_alphanumeric());
        if chars[i].is_ascii_digit() || starts_sign {
            let start = i;
            i += 1;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            // An exponent only when digits follow it (`1e-9`, not `1 e`).
            if i < chars.len() && matches!(chars[i], 'e' | 'E') {
                let mut j = i + 1;
                if j < chars.len() && matches!(chars[j], '+' | '-') {
                    j += 1;
                }
                if chars.get(j).is_some_and(char::is_ascii_digit) {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let token: String = chars[start..i].iter().collect();
            match token.parse::<f64>() {
                Ok(v) => {
                    values.push(v);
                    skeleton.push('#');
                }
                Err(_) => skeleton.push_str(&token),
            }
        } else {
            skeleton.push(chars[i]);
            i += 1;
        }
    }
    (skeleton, values)
}

/// Whether a cell's text holds a number that is no number: one that overflows to infinity
/// (`1e999`) or a word a float prints as (`NaN`, `inf`). A report never prints one, so a
/// snapshot or a report holding one is a difference under any tolerance (|x - inf| <= rtol inf
/// would pass it).
fn non_finite(cell: &str) -> bool {
    let (skeleton, values) = split_numbers(cell);
    values.iter().any(|v| !v.is_finite())
        || skeleton
            .split(|c: char| !c.is_ascii_alphabetic())
            .any(|w| ["nan", "inf", "infinity"].contains(&w.to_ascii_lowercase().as_str()))
}

/// Whether two printed cells are equal within `tol`, and the largest relative change of their
/// numbers (None when the text around the numbers differs, or a number moved from 0). A
/// non-finite number on either side is never equal, not even to itself.
fn cell_change(before: &str, after: &str, tol: &Tolerance) -> (bool, Option<f64>) {
    if non_finite(before) || non_finite(after) {
        return (false, None);
    }
    if before == after {
        return (true, Some(0.0));
    }
    let (sb, vb) = split_numbers(before);
    let (sa, va) = split_numbers(after);
    if sb != sa || vb.len() != va.len() {
        return (false, None);
    }
    let close = vb.iter().zip(&va).all(|(b, a)| tol.close(*b, *a));
    let mut relative: Option<f64> = Some(0.0);
    for (b, a) in vb.iter().zip(&va) {
        if a == b {
            continue;
        }
        let r = if *b == 0.0 { None } else { Some((a - b) / b.abs()) };
        relative = match (relative, r) {
            (Some(x), Some(y)) => Some(if y.abs() > x.abs() { y } else { x }),
            _ => None,
        };
    }
    (close, relative)
}

/// What differs between a snapshot (`before`) and the current numbers, in id order.
pub fn compare(before: &Numbers, after: &Numbers, tol: &Tolerance) -> Vec<Difference> {
    let mut out = Vec::new();
    for (id, b) in before {
        match after.get(id) {
            None => out.push(Difference::Removed { id: id.clone(), value: b.clone() }),
            Some(a) => {
                let (close, relative) = cell_change(b, a, tol);
                if !close {
                    out.push(Difference::Changed {
                        id: id.clone(),
                        before: b.clone(),
                        after: a.clone(),
                        relative,
                    });
                }
            }
        }
    }
    for (id, a) in after {
        if !before.contains_key(id) {
            out.push(Difference::Added { id: id.clone(), value: a.clone() });
        }
    }
    out.sort_by(|x, y| id_of(x).cmp(id_of(y)));
    out
}

fn id_of(d: &Difference) -> &str {
    match d {
        Difference::Changed { id, .. } | Difference::Added { id, .. } | Difference::Removed { id, .. } => id,
    }
}

/// `reports/<report>.numbers.json`.
pub fn path_of(reports_dir: &Path, report: &str) -> PathBuf {
    reports_dir.join(format!("{report}{SUFFIX}"))
}

/// Far above any real snapshot (the largest shipped is under 0.1 MB).
pub const MAX_SNAPSHOT_BYTES: u64 = 64 << 20;

/// Reads a snapshot file: one JSON object of id -> printed text. Read as the reports' files
/// are (a regular file, no link followed, never blocking on a FIFO), at most
/// [`MAX_SNAPSHOT_BYTES`] of it.
pub fn read(path: &Path) -> Result<Numbers, SnapshotError> {
    let bytes = match crate::safe_fs::read_capped(path, crate::safe_fs::Links::Refuse, MAX_SNAPSHOT_BYTES) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(SnapshotError::NoSnapshot { path: path.to_path_buf() })
        }
        // Not a regular file, or over the cap: the user's to fix, as a malformed one is.
        Err(e) if matches!(e.kind(), std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData) => {
            let text = e.to_string();
            let reason = text.strip_prefix(&format!("{} ", path.display())).unwrap_or(&text).to_string();
            return Err(SnapshotError::Malformed { path: path.to_path_buf(), reason });
        }
        Err(source) => return Err(SnapshotError::Io { path: path.to_path_buf(), source }),
    };
    serde_json::from_slice::<Unique>(&bytes).map(|u| u.0).map_err(|e| SnapshotError::Malformed {
        path: path.to_path_buf(),
        reason: format!("{e} (expected one JSON object of id -> printed number, each id once)"),
    })
}

/// A snapshot's object read refusing a repeated id: a plain map keeps the last of two, so an
/// edited first copy would be checked against nothing (serde_json has no option for this).
struct Unique(Numbers);

impl<'de> serde::Deserialize<'de> for Unique {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Unique, D::Error> {
        struct Ids;
        impl<'de> serde::de::Visitor<'de> for Ids {
            type Value = Unique;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a JSON object of id -> printed number")
            }
            fn visit_map<M: serde::de::MapAccess<'de>>(self, mut map: M) -> Result<Unique, M::Error> {
                let mut out = Numbers::new();
                while let Some((id, text)) = map.next_entry::<String, String>()? {
                    if out.contains_key(&id) {
                        return Err(serde::de::Error::custom(format!(
                            "the id `{id}` appears more than once"
                        )));
                    }
                    out.insert(id, text);
                }
                Ok(Unique(out))
            }
        }
        d.deserialize_map(Ids)
    }
}

/// Writes a snapshot file: sorted, one id a line, so that its diff in review is readable.
pub fn write(path: &Path, numbers: &Numbers) -> Result<(), SnapshotError> {
    let io = |source| SnapshotError::Io { path: path.to_path_buf(), source };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    let mut text = serde_json::to_string_pretty(numbers).unwrap_or_default();
    text.push('\n');
    // As the reports are written: never half-written, never through a link.
    crate::safe_fs::replace(path, text.as_bytes()).map_err(io)
}

/// What a run's reports are made of: every study's output, and for a run of some specs the
/// other studies of their reports (from `experiments/`, read back from the cache) too, so a
/// shared report is compared whole. Only the reports of the specs run count then.
fn run_outputs(summary: &run::RunSummary, specs: &[PathBuf]) -> Vec<crate::results::StudyOutput> {
    if specs.is_empty() {
        return summary.outputs.clone();
    }
    summary.outputs.iter().chain(&summary.companions).cloned().collect()
}

/// The numbers of each report of a run, by report name; only `only` when given.
fn current(
    outputs: &[crate::results::StudyOutput],
    only: Option<&str>,
) -> Result<BTreeMap<String, Numbers>, SnapshotError> {
    let reports = report::build_reports(outputs)?;
    if let Some(name) = only {
        if !reports.iter().any(|r| r.name == name) {
            let known: Vec<&str> = reports.iter().map(|r| r.name.as_str()).collect();
            return Err(SnapshotError::UnknownReport { name: name.to_string(), known: known.join(", ") });
        }
    }
    Ok(reports
        .iter()
        .filter(|r| only.is_none_or(|name| r.name == name))
        .map(|r| (r.name.clone(), numbers_of(r)))
        .collect())
}

/// `inerterlab snapshot`: a full run (reports rendered as by `run`), then
/// `reports/<report>.numbers.json` for each report (or just `only`). Returns (file, count).
pub fn snapshot(
    paths: &Paths,
    only: Option<&str>,
    specs: &[PathBuf],
    progress: bool,
) -> Result<Vec<(PathBuf, usize)>, SnapshotError> {
    let summary = run::run(paths, specs, progress)?;
    let mut written = Vec::new();
    for (name, numbers) in current(&run_outputs(&summary, specs), only)? {
        let path = path_of(&paths.reports, &name);
        write(&path, &numbers)?;
        written.push((path, numbers.len()));
    }
    Ok(written)
}

/// One report's check.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    pub report: String,
    /// The snapshot file compared with.
    pub path: PathBuf,
    /// The run made this report but `path` does not exist: every number is unchecked (new).
    pub unsnapshotted: bool,
    /// Numbers in the snapshot or now, whichever has more.
    pub count: usize,
    pub differences: Vec<Difference>,
}

/// `inerterlab check`: recomputes (computing what is not cached) and compares each report with
/// its `reports/<report>.numbers.json`. Without `only`, every snapshot file in `reports/` is
/// checked, and there must be at least one. Writes no report.
pub fn check(
    paths: &Paths,
    (only, specs): (Option<&str>, &[PathBuf]),
    tol: &Tolerance,
    progress: bool,
) -> Result<Vec<Checked>, SnapshotError> {
    let names: Vec<String> = match only {
        Some(name) => vec![name.to_string()],
        // The reports of the specs given, each checked against its snapshot.
        None if !specs.is_empty() => {
            let mut names: Vec<String> =
                run::load(paths, specs).map_err(RunError::from)?.into_iter().map(|s| s.report).collect();
            names.sort();
            names.dedup();
            names
        }
        None => snapshot_names(&paths.reports)?,
    };
    if names.is_empty() {
        return Err(SnapshotError::NoSnapshot { path: path_of(&paths.reports, "<report>") });
    }
    // Read first: a missing or malformed snapshot is said before anything is computed.
    let before: Vec<(String, PathBuf, Numbers)> = names
        .into_iter()
        .map(|name| {
            let path = path_of(&paths.reports, &name);
            read(&path).map(|numbers| (name, path, numbers))
        })
        .collect::<Result<_, _>>()?;
    let scratch = Scratch::new()?;
    let mut scratch_paths = paths.clone();
    scratch_paths.reports = scratch.0.clone();
    let summary = run::run(&scratch_paths, specs, progress);
    // The scratch reports go with the scratch; the project's own reports stay fresh.
    crate::freshness::forget(&paths.cache, &scratch_paths.reports);
    let summary = summary?;
    // A report the specs no longer make has every id removed, rather than an error.
    let current = current(&run_outputs(&summary, specs), None)?;
    let checked: Vec<String> = before.iter().map(|(name, _, _)| name.clone()).collect();
    let mut out: Vec<Checked> = before
        .into_iter()
        .map(|(report, path, before)| {
            let after = current.get(&report).cloned().unwrap_or_default();
            let differences = compare(&before, &after, tol);
            Checked { report, path, unsnapshotted: false, count: before.len().max(after.len()), differences }
        })
        .collect();
    // Checking every snapshot checks every report: one the run makes without a snapshot is a
    // difference, never passed over in silence.
    if only.is_none() && specs.is_empty() {
        for (report, after) in current.iter().filter(|(name, _)| !checked.contains(name)) {
            let path = path_of(&paths.reports, report);
            let differences = compare(&Numbers::new(), after, tol);
            out.push(Checked {
                report: report.clone(),
                path,
                unsnapshotted: true,
                count: after.len(),
                differences,
            });
        }
        out.sort_by(|a, b| a.report.cmp(&b.report));
    }
    Ok(out)
}

/// Report names of the `*.numbers.json` files in `dir`, sorted.
fn snapshot_names(dir: &Path) -> Result<Vec<String>, SnapshotError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => return Err(SnapshotError::Io { path: dir.to_path_buf(), source }),
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|n| n.strip_suffix(SUFFIX).map(str::to_string))
        .collect();
    names.sort();
    Ok(names)
}

/// A directory for the reports `check` renders and throws away (the pipeline always renders).
struct Scratch(PathBuf);

impl Scratch {
    /// A new directory of its own: mkdir(2) never follows a link planted at the name, and a
    /// name someone else holds is passed over (never removed), so nothing but this directory
    /// is written or, when dropped, deleted.
    fn new() -> Result<Scratch, SnapshotError> {
        let mut tries = 0;
        loop {
            // Unique per process and call: two checks may run at once (tests, two terminals).
            let dir = std::env::temp_dir().join(format!("inerterlab-check-{}", crate::safe_fs::unique()));
            match std::fs::create_dir(&dir) {
                Ok(()) => return Ok(Scratch(dir)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && tries < 100 => tries += 1,
                Err(source) => return Err(SnapshotError::Io { path: dir, source }),
            }
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
