//! The report data: what the templates receive. Built from `StudyOutput`s; plain, serializable,
//! every number already a string at its printed precision. Templates lay this out and compute
//! nothing, so a copied template can change the look but never the numbers.

use super::format::{input, slug};
use super::glossary;
use super::ReportError;
use crate::chart::Chart;
use crate::model::metrics::MetricSettings;
use crate::results::{Series, StudyOutput};
use serde::Serialize;
use serde_json::Value;

/// Everything one report prints.
#[derive(Debug, Clone, Serialize)]
pub struct ReportData {
    /// The report's name: its files are `<name>.html`, `<name>.md` and `<name>/*.svg`.
    pub name: String,
    /// Which template renders it (`<template>.html.j2`, `<template>.md.j2`): `study`, unless an
    /// add-on brings its own.
    pub template: String,
    pub title: String,
    /// The parts an add-on arranges before the studies; none in a generic report.
    pub parts: Vec<Part>,
    /// One section per study (with an add-on: the studies its parts do not hold).
    pub studies: Vec<StudySection>,
    pub provenance: Provenance,
    pub glossary: Vec<glossary::Entry>,
}

/// A part of a report as an add-on ([`super::AddOn`]) arranges it: a heading, paragraphs,
/// tables and study sections the generic layout fits like any other, and any data of the
/// add-on's own (plain and preformatted) that only its template lays out.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Part {
    /// HTML anchor.
    pub id: String,
    pub title: String,
    /// The line of the table of contents.
    pub contents: String,
    pub paragraphs: Vec<String>,
    pub tables: Vec<Table>,
    pub sections: Vec<StudySection>,
    /// Null when it has none.
    pub extra: Value,
}

/// A table of preformatted cells.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    /// HTML anchor.
    pub id: String,
    /// Its number where a report numbers its tables (an add-on's), empty otherwise.
    pub number: String,
    pub caption: String,
    pub header: Vec<String>,
    /// Per column: true when every cell is a number (or a placeholder), so it is right-aligned.
    pub numeric: Vec<bool>,
    pub rows: Vec<Vec<String>>,
    pub notes: Vec<String>,
    /// A long table's whole rows, when `rows` shows a summary of them ([`super::layout`]);
    /// empty otherwise (and then not serialized, so the data `snapshot` reads keeps its form).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub all_rows: Vec<Vec<String>>,
    /// What the summary shows, when there is one ("12 of its 200 rows, ..."); empty otherwise.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub summary: String,
}

/// A figure: the SVG inline (HTML) and as a file beside the Markdown.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    pub id: String,
    /// Its number where a report numbers its figures (an add-on's), empty otherwise.
    pub number: String,
    pub caption: String,
    /// Path of the SVG file relative to the report's directory.
    pub file: String,
    pub svg: String,
    pub notes: Vec<String>,
}

/// One study: its inputs, figures and tables.
#[derive(Debug, Clone, Serialize)]
pub struct StudySection {
    pub id: String,
    pub name: String,
    pub title: String,
    pub kind: String,
    pub spec_file: String,
    pub note: Option<String>,
    pub warnings: Vec<String>,
    /// What the warnings are, above them.
    pub warnings_heading: String,
    /// False when the warnings are many enough to be shown folded.
    pub warnings_open: bool,
    pub inputs: Table,
    pub figures: Vec<Figure>,
    pub tables: Vec<Table>,
}

/// How the report was made.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    pub tool: String,
    pub model_version: String,
    pub specs: Table,
    pub solver: Option<Table>,
}

impl ReportData {
    /// Every study section, in page order: the parts' then the studies'.
    pub fn sections(&self) -> impl Iterator<Item = &StudySection> {
        self.parts.iter().flat_map(|p| &p.sections).chain(&self.studies)
    }

    /// Every figure, in page order (the SVG files written beside the Markdown).
    pub fn figures(&self) -> Vec<&Figure> {
        self.sections().flat_map(|s| s.figures.iter()).collect()
    }
}

// Each input's printing (label, symbol, units, precision) has one home: `quantity::INPUTS`.
pub(crate) use crate::quantity::{
    input_param, param_axis, param_display, param_info, readable_label, tidy_point,
};

pub(crate) fn data_err(o: &StudyOutput, reason: impl Into<String>) -> ReportError {
    ReportError::Data { study: o.name.clone(), reason: reason.into() }
}

/// A column of every row of a series as f64 values (nulls as NaN): a long time series' read
/// from its cache entry (`Series::whole_column`), for the paragraphs that compute from samples.
pub(crate) fn column(o: &StudyOutput, s: &Series, name: &str) -> Result<Vec<f64>, ReportError> {
    if s.source.is_some() {
        return s.whole_column(name).map_err(|e| data_err(o, format!("series `{}`: {e}", s.label)));
    }
    plot_column(o, s, name)
}

/// A column of a series' frame (a long series' plot subsample), nulls as NaN: what plots draw.
pub(crate) fn plot_column(o: &StudyOutput, s: &Series, name: &str) -> Result<Vec<f64>, ReportError> {
    let col = s
        .frame
        .column(name)
        .map_err(|e| data_err(o, format!("series `{}`: missing column `{name}`: {e}", s.label)))?;
    let values = col.f64().map_err(|e| data_err(o, format!("series `{}`: column `{name}`: {e}", s.label)))?;
    Ok(values.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

pub(crate) fn points(
    o: &StudyOutput,
    s: &Series,
    x: &str,
    y: &str,
    x_scale: f64,
    y_scale: f64,
) -> Result<Vec<(f64, f64)>, ReportError> {
    let xs = plot_column(o, s, x)?;
    let ys = plot_column(o, s, y)?;
    Ok(xs.into_iter().zip(ys).map(|(x, y)| (x * x_scale, y * y_scale)).collect())
}

pub(crate) fn metric_settings(o: &StudyOutput) -> Result<MetricSettings, ReportError> {
    match o.inputs.get("metrics") {
        None | Some(Value::Null) => Ok(MetricSettings::default()),
        Some(v) => serde_json::from_value(v.clone()).map_err(|e| data_err(o, format!("inputs.metrics: {e}"))),
    }
}

/// A number from JSON, also when written as an integer.
pub(crate) fn number(v: Option<&Value>) -> Option<f64> {
    v.and_then(Value::as_f64)
}

/// A view's chart as the report's figure `<report>/<id>.svg`: its curves' labels made
/// readable ([`readable_label`]), drawn, and the curves it cannot tell apart said to coincide.
pub(crate) fn figure(
    report: &str,
    id: &str,
    number: &str,
    caption: String,
    mut chart: Chart,
) -> Result<Figure, ReportError> {
    for curve in chart.panels.iter_mut().flat_map(|p| &mut p.curves) {
        curve.label = readable_label(&curve.label);
        if let Some(key) = &mut curve.key {
            key.group = readable_label(&key.group);
            key.variant = readable_label(&key.variant);
        }
    }
    let svg = chart.to_svg().map_err(|e| ReportError::Plot { figure: e.figure, reason: e.reason })?;
    Ok(Figure {
        id: id.to_string(),
        number: number.to_string(),
        caption,
        file: format!("{report}/{id}.svg"),
        svg,
        notes: chart.coincidences(),
    })
}

pub(crate) fn table(
    id: &str,
    number: &str,
    caption: impl Into<String>,
    header: &[&str],
    rows: Vec<Vec<String>>,
) -> Table {
    let numeric = (0..header.len()).map(|c| is_numeric_column(&rows, c)).collect();
    Table {
        id: id.to_string(),
        number: number.to_string(),
        caption: caption.into(),
        header: header.iter().map(|h| h.to_string()).collect(),
        numeric,
        rows,
        notes: Vec::new(),
        all_rows: Vec::new(),
        summary: String::new(),
    }
}

/// True when every cell of column `c` is a number (optionally followed by its unit: "317.5
/// kg", "1500 N s/m", "+0.31 %") or a placeholder, and one at least is a number: the column
/// is right-aligned.
pub(crate) fn is_numeric_column(rows: &[Vec<String>], c: usize) -> bool {
    let cells = || rows.iter().filter_map(|r| r.get(c));
    let is_number = |cell: &String| {
        cell.split_whitespace().next().unwrap_or("").trim_start_matches('+').parse::<f64>().is_ok()
    };
    let placeholder = |cell: &String| matches!(cell.as_str(), "-" | "n/a" | "Reference" | "none");
    cells().any(is_number) && cells().all(|c| is_number(c) || placeholder(c))
}

/// The study's geometry warnings, each sentence once, followed by the series (and points) it
/// applies to unless it applies to all of them.
///
/// A series of several points (a parameter's values) carries each point's warnings
/// as `<label> = <value>: <sentence>`; the point is split off here so that a sentence shared by
/// many points is said once with the list of its points, rather than once per point.
pub(crate) fn warnings(o: &StudyOutput) -> Vec<String> {
    /// A series and its points with one sentence (empty when the series has no points).
    type Where<'a> = (&'a Series, Vec<String>);
    // sentence -> where it is said, in first-seen order
    let mut grouped: Vec<(String, Vec<Where>)> = Vec::new();
    for s in &o.series {
        for w in &s.warnings {
            let (point, text) = split_point(&s.label, w);
            let at = match grouped.iter_mut().find(|(t, _)| t == text) {
                Some((_, at)) => at,
                None => {
                    grouped.push((text.to_string(), Vec::new()));
                    &mut grouped.last_mut().expect("just pushed").1
                }
            };
            let entry = match at.iter_mut().position(|(series, _)| std::ptr::eq(*series, s)) {
                Some(i) => &mut at[i],
                None => {
                    at.push((s, Vec::new()));
                    at.last_mut().expect("just pushed")
                }
            };
            if let Some(p) = point.map(tidy_point) {
                if !entry.1.contains(&p) {
                    entry.1.push(p);
                }
            }
        }
    }
    grouped
        .into_iter()
        .map(|(text, at)| {
            // A series' points all share the sentence when it was said at each row of its frame.
            let whole = |s: &Series, points: &[String]| points.is_empty() || points.len() == s.frame.height();
            let everywhere = at.len() == o.series.len() && at.iter().all(|(s, p)| whole(s, p));
            // Said once for all series, or when the sentence already names its series.
            let named = at.iter().all(|(s, p)| p.is_empty() && text.contains(s.label.as_str()));
            if everywhere || named {
                return text;
            }
            let mut parts: Vec<String> = Vec::new();
            for (s, points) in &at {
                // Every run of a configuration of a `vary:` grid: said once for the configuration.
                let runs = o.series.iter().filter(|x| x.configuration == s.configuration).count();
                let here =
                    at.iter().filter(|(x, p)| x.configuration == s.configuration && whole(x, p)).count();
                if runs > 1 && here == runs {
                    let part = format!("every run of {}", s.configuration);
                    if !parts.contains(&part) {
                        parts.push(part);
                    }
                    continue;
                }
                parts.push(match points.len() {
                    0 => s.label.clone(),
                    n if n == s.frame.height() && n > 1 => format!("every {}", s.label),
                    _ => format!("{} = {}", s.label, points.join(", ")),
                });
            }
            format!("{text} ({})", parts.join("; "))
        })
        .collect()
}

/// `("1000", "slots run past ...")` from `"density = 1000: slots run past ..."` in series
/// `density`; `(None, warning)` for a warning that does not name a point of its series.
pub(crate) fn split_point<'a>(series: &str, warning: &'a str) -> (Option<&'a str>, &'a str) {
    let point = warning
        .strip_prefix(series)
        .and_then(|rest| rest.strip_prefix(" = "))
        .and_then(|rest| rest.split_once(": "))
        .filter(|(value, _)| !value.is_empty() && !value.contains(' '));
    match point {
        Some((value, text)) => (Some(value), text),
        None => (None, warning),
    }
}

/// The heading of a study's warnings, which say what they are about: its designs' (a flywheel
/// that cannot be built as specified) or its search's (what an unconverged search does not show).
pub(crate) const WARNINGS: &str = "Warnings";

pub(crate) fn section(
    o: &StudyOutput,
    inputs: Table,
    figures: Vec<Figure>,
    tables: Vec<Table>,
) -> StudySection {
    let warnings = warnings(o);
    StudySection {
        id: slug(&o.name),
        name: o.name.clone(),
        title: o.title.clone(),
        kind: o.kind.clone(),
        spec_file: o.spec_file.clone(),
        // A folded YAML scalar (`note: >`) ends in a newline that is not part of the text.
        note: o.note.as_deref().map(|n| n.trim().to_string()),
        warnings_open: warnings.len() <= 3,
        warnings,
        warnings_heading: WARNINGS.into(),
        inputs,
        figures,
        tables,
    }
}

/// Rows "name (symbol) | value unit" of a design map.
pub(crate) fn design_rows(map: Option<&Value>, prefix: &str) -> Vec<Vec<String>> {
    let Some(Value::Object(map)) = map else { return Vec::new() };
    // The inputs list's order (a design's parameters as a designer reads them), not the JSON
    // map's alphabetical one; unknown names last.
    let mut entries: Vec<(&String, &Value)> = map.iter().collect();
    entries.sort_by_key(|(name, _)| {
        crate::quantity::INPUTS.iter().position(|p| p.name == name.as_str()).unwrap_or(usize::MAX)
    });
    entries
        .into_iter()
        .map(|(name, v)| {
            let p = param_info(name);
            let label = if p.label.is_empty() { name.clone() } else { format!("{}, {}", p.label, p.symbol) };
            let value = match v.as_str() {
                Some(word) => word.to_string(),
                None => v.as_f64().map_or_else(|| v.to_string(), input),
            };
            let value = if p.unit.is_empty() { value } else { format!("{value} {}", p.unit) };
            vec![format!("{prefix}{label}"), value]
        })
        .collect()
}

/// A list or grid of values, shortened: "0, 0.25, ... 150 (601 values)".
pub(crate) fn values_summary(v: &Value) -> String {
    let Some(values) = v.as_array() else { return v.to_string() };
    let word = |x: &Value| x.as_str().map_or_else(|| x.to_string(), str::to_string);
    let nums: Vec<String> = values.iter().map(|x| x.as_f64().map_or_else(|| word(x), input)).collect();
    if nums.len() <= 6 {
        nums.join(", ")
    } else {
        format!("{}, {}, ... {} ({} values)", nums[0], nums[1], nums[nums.len() - 1], nums.len())
    }
}

/// The inputs table of any study kind: every resolved input, flattened.
pub(crate) fn inputs_table(o: &StudyOutput) -> Table {
    let mut rows = Vec::new();
    let Value::Object(map) = &o.inputs else {
        return table(&format!("{}-inputs", slug(&o.name)), "", "Inputs", &["Input", "Value"], rows);
    };
    for (key, v) in map {
        match (key.as_str(), v) {
            ("flywheel" | "vehicle", _) => rows.extend(design_rows(Some(v), &format!("{key}: "))),
            // The units of strut paths are for the axes; the vary rows already show the values.
            (_, Value::Null) | ("units", _) => {}
            ("omega", _) => rows.push(vec!["Speeds ω (rad/s)".into(), values_summary(v)]),
            ("vary" | "parameters", Value::Object(params)) => {
                for (name, values) in params {
                    rows.push(vec![format!("{key}: {}", param_axis_si(name)), values_summary(values)]);
                }
            }
            ("configurations", Value::Object(configs)) => {
                for (label, c) in configs {
                    let words = crate::study::described::configuration(c).unwrap_or_else(|| compact(c));
                    rows.push(vec![format!("configuration: {label}"), words]);
                }
            }
            (_, Value::Object(_)) => flatten(key, v, &mut rows),
            (_, x) => rows.push(vec![key.clone(), x.as_f64().map_or_else(|| compact(x), input)]),
        }
    }
    table(&format!("{}-inputs", slug(&o.name)), "", "Inputs (resolved, SI units)", &["Input", "Value"], rows)
}

/// Nested maps as "road: step: height | 0.1" rows.
pub(crate) fn flatten(prefix: &str, v: &Value, rows: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                flatten(&format!("{prefix}: {k}"), x, rows);
            }
        }
        x => rows.push(vec![prefix.to_string(), x.as_f64().map_or_else(|| compact(x), input)]),
    }
}

pub(crate) fn param_axis_si(name: &str) -> String {
    let p = param_info(name);
    if p.label.is_empty() || p.unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({})", p.unit)
    }
}

pub(crate) fn compact(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        // A long list (a frequency grid, a study's inputs) as its ends and count, or its words:
        // as JSON it is one word thousands of characters long.
        Value::Array(items) if items.len() > LONG_LIST => {
            match items.iter().map(Value::as_str).collect::<Option<Vec<&str>>>() {
                Some(words) => words.join(", "),
                None => values_summary(v),
            }
        }
        other => other.to_string(),
    }
}

/// Lists longer than this are printed in short (shorter ones as JSON, as the spec has them).
pub(crate) const LONG_LIST: usize = 12;

pub(crate) use crate::spec::preset_title;

/// A summary column as f64 values (nulls, where an input does not apply, as None).
pub(crate) fn summary_numbers(o: &StudyOutput, name: &str) -> Result<Vec<Option<f64>>, ReportError> {
    let col =
        o.summary.column(name).map_err(|e| data_err(o, format!("summary: missing column `{name}`: {e}")))?;
    let values = col.f64().map_err(|e| data_err(o, format!("summary: column `{name}`: {e}")))?;
    Ok(values.iter().collect())
}

/// A text column of the tidy table (`configuration`, an elasticity's `input`).
pub(crate) fn summary_strings(o: &StudyOutput, name: &str) -> Result<Vec<String>, ReportError> {
    let col =
        o.summary.column(name).map_err(|e| data_err(o, format!("summary: missing column `{name}`: {e}")))?;
    let values = col.str().map_err(|e| data_err(o, format!("summary: column `{name}`: {e}")))?;
    Ok(values.iter().map(|v| v.unwrap_or("").to_string()).collect())
}

/// The axis label of a varied input path: its parameter's reading name and display unit, or
/// for a strut's element (whose unit its path does not say) its name and the unit the study
/// recorded under `inputs.units`.
pub(crate) fn input_axis(o: &StudyOutput, path: &str) -> String {
    if let Some(unit) = o.inputs.get("units").and_then(|u| u.get(path)).and_then(|u| u.as_str()) {
        let name = path.strip_prefix("strut.").unwrap_or(path);
        return if unit.is_empty() { name.to_string() } else { format!("{name} ({unit})") };
    }
    param_axis(crate::inputs::leaf(path))
}

/// The names a study varies an input by (`vary: { vehicle.preset: [a, b] }`), in the spec's
/// order: its `inputs.vary` list when that holds names rather than numbers.
pub(crate) fn varied_names(o: &StudyOutput, path: &str) -> Option<Vec<String>> {
    let listed = o.inputs.get("vary")?.get(path)?.as_array()?;
    listed.iter().map(|v| v.as_str().map(str::to_string)).collect()
}

/// An input's SI value at its printed precision ([`input_param`]: a strut element's by its
/// recorded unit).
pub(crate) fn input_display(o: &StudyOutput, path: &str, si: f64) -> String {
    if let Some(names) = varied_names(o, path) {
        return names.get(si as usize).cloned().unwrap_or_else(|| "-".into());
    }
    let unit = o.inputs.get("units").and_then(|u| u.get(path)).and_then(|u| u.as_str());
    input_param(path, unit).display(si)
}

// ---------------------------------------------------------------- reports

/// The spec files and hashes of the studies, and the solver settings of those that simulate
/// in time (`study::described`).
pub(crate) fn provenance(group: &[&StudyOutput]) -> Provenance {
    use crate::study::described::{solver_row, SOLVER_CAPTION, SOLVER_HEADER, SOLVER_NOTE};
    let specs =
        group.iter().map(|o| vec![o.spec_file.clone(), o.name.clone(), o.spec_hash.clone()]).collect();
    let specs =
        table("provenance-specs", "", "Spec files", &["Spec file", "Study", "blake3 of the file"], specs);
    let solver_rows: Vec<Vec<String>> =
        group.iter().filter_map(|o| Some([vec![o.name.clone()], solver_row(&o.inputs)?].concat())).collect();
    let solver = (!solver_rows.is_empty()).then(|| {
        let mut t = table("provenance-solver", "", SOLVER_CAPTION, &SOLVER_HEADER, solver_rows);
        t.notes.push(SOLVER_NOTE.into());
        t
    });
    Provenance {
        tool: format!("inerterlab {}", env!("CARGO_PKG_VERSION")),
        model_version: crate::compute::versions(),
        specs,
        solver,
    }
}
