//! The report data: what the templates receive. Built from `StudyOutput`s; plain, serializable,
//! every number already a string at its printed precision. Templates lay this out and compute
//! nothing, so a copied template can change the look but never the numbers.

use super::figures::{first_seen, Chart, Curve, Key, Panel, PALETTE_COLOURS};
use super::format::{fixed, input, slug};
use super::glossary;
use super::ReportError;
use crate::model::flywheel::FlywheelDesign;
use crate::model::metrics::{MetricSettings, SignalMetrics};
use crate::results::{Series, StudyOutput, View};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// Everything one report prints.
#[derive(Debug, Clone, Serialize)]
pub struct ReportData {
    /// The report's name: its files are `<name>.html`, `<name>.md` and `<name>/*.svg`.
    pub name: String,
    /// Which template renders it: `paper` or `study` (`<template>.html.j2`, `<template>.md.j2`).
    pub template: String,
    pub title: String,
    /// The paper's own sections; only in the `paper` report.
    pub paper: Option<super::paper::PaperSections>,
    /// One section per study (in the paper report: the studies the paper sections do not cover).
    pub studies: Vec<StudySection>,
    pub provenance: Provenance,
    pub glossary: Vec<glossary::Entry>,
}

/// A table of preformatted cells.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    /// HTML anchor.
    pub id: String,
    /// "Table 5" for the paper's tables, empty otherwise.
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
    /// "Fig. 2" for the paper's figures, empty otherwise.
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
    /// Every figure, in page order (the SVG files written beside the Markdown).
    pub fn figures(&self) -> Vec<&Figure> {
        let mut sections: Vec<&StudySection> = Vec::new();
        if let Some(p) = &self.paper {
            sections.extend(&p.flywheel);
            sections.extend(&p.suspension);
            sections.extend(&p.step_response);
        }
        sections.extend(&self.studies);
        sections.iter().flat_map(|s| s.figures.iter()).collect()
    }
}

/// Display metadata of a design parameter.
pub(crate) struct Param {
    pub name: &'static str,
    pub label: &'static str,
    pub symbol: &'static str,
    /// SI unit, as the specs and the paper's tables give it.
    pub unit: &'static str,
    /// Unit on plot axes and in study tables, and the factor from SI.
    pub display_unit: &'static str,
    pub display_scale: f64,
    pub display_decimals: usize,
}

const fn param(
    name: &'static str,
    label: &'static str,
    symbol: &'static str,
    unit: &'static str,
    display: (&'static str, f64, usize),
) -> Param {
    Param {
        name,
        label,
        symbol,
        unit,
        display_unit: display.0,
        display_scale: display.1,
        display_decimals: display.2,
    }
}

const PARAMS: &[Param] = &[
    param("density", "Density", "ρ", "kg/m³", ("kg/m³", 1.0, 0)),
    param("outer_diameter", "Outer diameter", "d_o", "m", ("mm", 1e3, 1)),
    param("inner_diameter", "Inner diameter", "d_i", "m", ("mm", 1e3, 1)),
    param("slot_offset", "Distance between centre hole and slots", "a", "m", ("mm", 1e3, 1)),
    param("slot_length", "Length of slots", "L", "m", ("mm", 1e3, 1)),
    param("thickness", "Thickness", "t", "m", ("mm", 1e3, 1)),
    param("pitch", "Ball-screw pitch", "p", "m", ("mm", 1e3, 1)),
    param("spring_constant", "Spring constant", "k", "N/m", ("N/m", 1.0, 0)),
    param("slot_count", "Number of slots", "n", "", ("", 1.0, 0)),
    param("slider_stop", "Slider stop", "e_max", "", ("", 1.0, 0)),
    param("sprung_mass", "Sprung mass", "m_s", "kg", ("kg", 1.0, 1)),
    param("unsprung_mass", "Unsprung mass", "m_u", "kg", ("kg", 1.0, 1)),
    param("suspension_stiffness", "Suspension stiffness", "k", "N/m", ("N/m", 1.0, 0)),
    param("suspension_damping", "Suspension damping", "c", "N s/m", ("N s/m", 1.0, 0)),
    param("tire_stiffness", "Tire stiffness", "k_t", "N/m", ("N/m", 1.0, 0)),
    // Inputs a quarter-car study may vary besides the designs'.
    param("inertance", "Passive inertance", "b", "kg", ("kg", 1.0, 2)),
    param("height", "Road step height", "h", "m", ("mm", 1e3, 1)),
    param("duration", "Duration", "T", "s", ("s", 1.0, 3)),
    param("sample_rate", "Sample rate", "f_s", "Hz", ("Hz", 1.0, 0)),
    param("rtol", "Solver rtol", "", "", ("", 1.0, 12)),
    param("atol", "Solver atol", "", "", ("", 1.0, 15)),
    param("max_step", "Largest solver step", "", "s", ("s", 1.0, 6)),
    // Roads (`road.<kind>.<parameter>`, `road.speed`).
    param("speed", "Vehicle speed", "v", "m/s", ("m/s", 1.0, 1)),
    param("roughness", "Road roughness", "Gd(n0)", "m³", ("1e-6 m³", 1e6, 0)),
    param("waviness", "Road waviness", "w", "", ("", 1.0, 2)),
    param("seed", "Road seed", "", "", ("", 1.0, 0)),
    param("amplitude", "Road amplitude", "A", "m", ("mm", 1e3, 1)),
    param("frequency", "Road frequency", "f", "Hz", ("Hz", 1.0, 2)),
    param("length", "Road length", "L", "m", ("m", 1.0, 2)),
    param("start", "Bump start", "", "s", ("s", 1.0, 3)),
];

/// Metadata for a parameter name; unknown names are shown as they are, in SI.
pub(crate) fn param_info(name: &str) -> Param {
    PARAMS.iter().find(|p| p.name == name).map_or(
        Param {
            name: "",
            label: "",
            symbol: "",
            unit: "",
            display_unit: "",
            display_scale: 1.0,
            display_decimals: 4,
        },
        |p| param(p.name, p.label, p.symbol, p.unit, (p.display_unit, p.display_scale, p.display_decimals)),
    )
}

/// "Density ρ (kg/m³)" in display units, for axes and column headers.
fn param_axis(name: &str) -> String {
    let p = param_info(name);
    if p.label.is_empty() {
        return name.to_string();
    }
    if p.display_unit.is_empty() {
        format!("{} {}", p.label, p.symbol)
    } else {
        format!("{} {} ({})", p.label, p.symbol, p.display_unit)
    }
}

/// A curve's label as a reader wants it: each `<input path> = <value>` part (as `vary:` names
/// runs: "vehicle.suspension_damping = 500") becomes the quantity's symbol, value and unit
/// ("c = 500 N s/m"); parts that are not a known input path stay as they are.
pub(crate) fn readable_label(label: &str) -> String {
    let readable = |part: &str| -> Option<String> {
        let (path, value) = part.split_once(" = ")?;
        let (_, name) = path.rsplit_once('.')?;
        let x: f64 = value.trim().parse().ok()?;
        let p = param_info(name);
        if p.label.is_empty() {
            return None;
        }
        let symbol = if p.symbol.is_empty() { p.label } else { p.symbol };
        // A display unit with a factor in it ("1e-6 m³") reads worse than SI.
        let (scale, unit) = match p.display_unit.chars().next() {
            Some(c) if c.is_ascii_digit() => (1.0, p.unit),
            _ => (p.display_scale, p.display_unit),
        };
        let shown = tidy_point(&input(x * scale));
        Some(if unit.is_empty() {
            format!("{symbol} = {shown}")
        } else {
            format!("{symbol} = {shown} {unit}")
        })
    };
    label
        .split(", ")
        .map(|part| readable(part).unwrap_or_else(|| part.to_string()))
        .collect::<Vec<_>>()
        .join(", ")
}

fn param_display(name: &str, si: f64) -> String {
    let p = param_info(name);
    fixed(si * p.display_scale, p.display_decimals)
}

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
fn plot_column(o: &StudyOutput, s: &Series, name: &str) -> Result<Vec<f64>, ReportError> {
    let col = s
        .frame
        .column(name)
        .map_err(|e| data_err(o, format!("series `{}`: missing column `{name}`: {e}", s.label)))?;
    let values = col.f64().map_err(|e| data_err(o, format!("series `{}`: column `{name}`: {e}", s.label)))?;
    Ok(values.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn points(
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

/// A resolved flywheel from the inputs JSON.
pub(crate) fn flywheel(o: &StudyOutput, value: Option<&Value>) -> Result<FlywheelDesign, ReportError> {
    let value = value.ok_or_else(|| data_err(o, "inputs have no `flywheel`"))?;
    serde_json::from_value(value.clone()).map_err(|e| data_err(o, format!("inputs.flywheel: {e}")))
}

/// The base flywheel of a sweep with one series' parameters applied.
pub(crate) fn series_design(o: &StudyOutput, s: &Series) -> Result<FlywheelDesign, ReportError> {
    let mut design = flywheel(o, o.inputs.get("flywheel"))?;
    for (name, value) in &s.parameters {
        design.set(name, *value).map_err(|e| data_err(o, format!("series `{}`: {e}", s.label)))?;
    }
    Ok(design)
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

pub(crate) fn figure(
    report: &str,
    id: &str,
    number: &str,
    caption: String,
    chart: Chart,
) -> Result<Figure, ReportError> {
    Ok(Figure {
        id: id.to_string(),
        number: number.to_string(),
        caption,
        file: format!("{report}/{id}.svg"),
        svg: chart.to_svg()?,
        notes: Vec::new(),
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
/// A series of several points (a suspension study's parameter) carries each point's warnings
/// as `<label> = <value>: <sentence>`; the point is split off here so that a sentence shared by
/// many points is said once with the list of its points, rather than once per point.
fn warnings(o: &StudyOutput) -> Vec<String> {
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

/// A point's value as a reader wants it: grid points carry rounding noise
/// (`0.037500000000000006`), shown to 12 significant digits (`0.0375`).
fn tidy_point(value: &str) -> String {
    match value.parse::<f64>() {
        Ok(x) if x.is_finite() => {
            format!("{x:.11e}").parse::<f64>().map_or_else(|_| value.to_string(), |x| x.to_string())
        }
        _ => value.to_string(),
    }
}

/// `("1000", "slots run past ...")` from `"density = 1000: slots run past ..."` in series
/// `density`; `(None, warning)` for a warning that does not name a point of its series.
fn split_point<'a>(series: &str, warning: &'a str) -> (Option<&'a str>, &'a str) {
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

/// What a view shows: its figures and its tables, in order.
pub(crate) type Shown = (Vec<Figure>, Vec<Table>);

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
        inputs,
        figures,
        tables,
    }
}

/// Rows "name (symbol) | value unit" of a design map.
pub(crate) fn design_rows(map: Option<&Value>, prefix: &str) -> Vec<Vec<String>> {
    let Some(Value::Object(map)) = map else { return Vec::new() };
    // The paper's order (Table 1), not the JSON map's alphabetical one; unknown names last.
    let mut entries: Vec<(&String, &Value)> = map.iter().collect();
    entries
        .sort_by_key(|(name, _)| PARAMS.iter().position(|p| p.name == name.as_str()).unwrap_or(PARAMS.len()));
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
fn values_summary(v: &Value) -> String {
    let Some(values) = v.as_array() else { return v.to_string() };
    let nums: Vec<String> = values.iter().map(|x| x.as_f64().map_or_else(|| x.to_string(), input)).collect();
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
                    rows.push(vec![format!("configuration: {label}"), inerter_summary(c)]);
                }
            }
            (_, Value::Object(_)) => flatten(key, v, &mut rows),
            (_, x) => rows.push(vec![key.clone(), x.as_f64().map_or_else(|| compact(x), input)]),
        }
    }
    table(&format!("{}-inputs", slug(&o.name)), "", "Inputs (resolved, SI units)", &["Input", "Value"], rows)
}

/// Nested maps as "road: step: height | 0.1" rows.
fn flatten(prefix: &str, v: &Value, rows: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                flatten(&format!("{prefix}: {k}"), x, rows);
            }
        }
        x => rows.push(vec![prefix.to_string(), x.as_f64().map_or_else(|| compact(x), input)]),
    }
}

fn param_axis_si(name: &str) -> String {
    let p = param_info(name);
    if p.label.is_empty() || p.unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({})", p.unit)
    }
}

fn compact(v: &Value) -> String {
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
const LONG_LIST: usize = 12;

fn inerter_summary(c: &Value) -> String {
    if let Some(strut) = c.get("strut").and_then(Value::as_str) {
        return format!("strut {strut} (replaces the vehicle's spring and damper)");
    }
    match c.get("inerter").and_then(Value::as_str) {
        Some("none") => "no inerter".into(),
        Some("passive") => format!(
            "passive inerter, b = {} kg",
            number(c.get("inertance")).map_or_else(|| "?".into(), input)
        ),
        Some("variable") => {
            let flywheel = match c.get("flywheel_preset").and_then(Value::as_str) {
                Some(preset) => format!("variable inerter, flywheel {}", preset_title(preset)),
                None => "variable inerter, inline flywheel".into(),
            };
            let model = match c.get("model").and_then(Value::as_str) {
                Some("momentum") => ", momentum-consistent force".to_string(),
                Some(_) => format!(
                    ", sliders with their own dynamics (slider damping {} N s/m)",
                    number(c.get("slider_damping")).map_or_else(|| "?".into(), input)
                ),
                None => String::new(),
            };
            flywheel + &model
        }
        _ => compact(c),
    }
}

/// "table4" -> "Table 4"; any other preset name as it is.
pub(crate) fn preset_title(preset: &str) -> String {
    match preset.strip_prefix("table") {
        Some(n) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => format!("Table {n}"),
        _ => format!("preset `{preset}`"),
    }
}

// ---------------------------------------------------------------- inertance sweep

/// "Table 2 flywheel" for a study's base flywheel, from its preset name.
fn design_name(o: &StudyOutput) -> String {
    match o.inputs.get("flywheel_preset").and_then(Value::as_str) {
        Some(p) => format!("{} flywheel", preset_title(p)),
        None => "Flywheel".into(),
    }
}

/// Paper value for one series: a number (applies when the study has one series) or a map by label.
fn paper_for(o: &StudyOutput, key: &str, label: &str) -> Option<f64> {
    match o.paper.get(key)? {
        Value::Object(map) => number(map.get(label)),
        v if o.series.len() == 1 => v.as_f64(),
        _ => None,
    }
}

fn inertance_curves(o: &StudyOutput, report: &str, paper_numbering: bool) -> Result<Shown, ReportError> {
    let mut curves = Vec::new();
    let mut rows = Vec::new();
    // Paper columns only for the quantities the paper states for this figure.
    let paper_keys: Vec<&str> =
        ["min_inertance", "max_inertance"].into_iter().filter(|k| o.paper.get(k).is_some()).collect();
    let mut omega_span = (f64::INFINITY, f64::NEG_INFINITY);
    // e_max of each series' slider stop (`SliderStop`), for the table's note.
    let mut stops = std::collections::BTreeSet::new();
    for s in &o.series {
        // A series varying nothing is the base design, which the pipeline labels by its preset's
        // key (or `flywheel`): named here by the preset's table instead.
        let preset = o.inputs.get("flywheel_preset").and_then(Value::as_str);
        let base = s.parameters.is_empty() && (Some(s.label.as_str()) == preset || s.label == "flywheel");
        let label = if s.label.is_empty() || base { design_name(o) } else { s.label.clone() };
        let curve = points(o, s, "omega", "inertance", 1.0, 1.0)?;
        for (w, _) in &curve {
            omega_span = (omega_span.0.min(*w), omega_span.1.max(*w));
        }
        curves.push(Curve { label: label.clone(), points: curve, reference: false, key: None });
        let b = column(o, s, "inertance")?;
        let b_min = b.iter().copied().fold(f64::INFINITY, f64::min);
        let b_max = b.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let design = series_design(o, s)?;
        stops.insert(design.slider_stop.formula());
        let mut row = vec![label, fixed(b_min, 2), fixed(b_max, 2), fixed(design.stop_speed(), 2)];
        for k in &paper_keys {
            row.push(paper_for(o, k, &s.label).map_or_else(|| "-".into(), |v| fixed(v, 0)));
        }
        rows.push(row);
    }
    // The curve the paper's text describes (flat, a rise between two speeds, flat), to read ours against.
    let stated = ["min_inertance", "rise_start_speed", "rise_end_speed", "max_inertance"]
        .map(|k| number(o.paper.get(k)).filter(|_| o.series.len() == 1));
    if let [Some(lo), Some(w1), Some(w2), Some(hi)] = stated {
        curves.push(Curve {
            label: format!(
                "Paper, as its text describes it: {} kg below {} rad/s, {} kg above {} rad/s",
                input(lo),
                input(w1),
                input(hi),
                input(w2)
            ),
            points: vec![(omega_span.0, lo), (w1, lo), (w2, hi), (omega_span.1, hi)],
            reference: true,
            key: None,
        });
    }
    let (id, number) = match (paper_numbering, o.figure) {
        (true, Some(n)) => (format!("fig{n}"), format!("Fig. {n}")),
        _ => (slug(&o.name), String::new()),
    };
    let chart = Chart {
        id: id.clone(),
        x_label: "Rotational speed ω (rad/s)".into(),
        layered: false,
        log_axes: false,
        panels: vec![Panel {
            title: String::new(),
            y_label: "Inertance b (kg)".into(),
            curves,
            markers: false,
        }],
    };
    let fig = figure(report, &id, &number, o.title.clone(), chart)?;
    let mut header = vec!["Design", "b, lowest (kg)", "b, highest (kg)", "Sliders at stop from ω (rad/s)"];
    for k in &paper_keys {
        header.push(if *k == "min_inertance" { "Paper: b lowest (kg)" } else { "Paper: b highest (kg)" });
    }
    let mut summary =
        table(&format!("{id}-summary"), "", format!("{}: inertance range", o.title), &header, rows);
    let stops: Vec<&str> = stops.into_iter().collect();
    summary.notes.push(format!(
        "Lowest and highest b are taken over the sweep; the stop speed solves m ω² (r₀ + e_max) = k e_max \
         (Eqs 7-8 with e = {}).",
        stops.join(" or ")
    ));
    Ok((vec![fig], vec![summary]))
}

// ---------------------------------------------------------------- quarter car

/// The two signals the paper measures.
pub(crate) const SIGNALS: [(&str, &str, &str); 2] =
    [("body_acceleration", "Body acceleration", "m/s²"), ("dynamic_tire_load", "Dynamic tire load", "N")];

/// Decimals of rise times in ms, per signal, as Table 5 prints them.
pub(crate) const RISE_DECIMALS: [usize; 2] = [3, 4];

/// Metrics of both signals of every configuration, in series order.
/// Read from the study's tidy table, where the pipeline measured them once (row i is series i).
pub(crate) fn quarter_car_metrics(o: &StudyOutput) -> Result<Vec<(String, [SignalMetrics; 2])>, ReportError> {
    // Each signal's five columns (`quantity::METRICS` order), read once: [signal][metric][row].
    let columns = SIGNALS[..2]
        .iter()
        .map(|(signal, _, _)| {
            crate::quantity::METRICS
                .iter()
                .map(|metric| summary_numbers(o, &format!("{signal}.{metric}")))
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let measure = |si: usize, row: usize| -> Result<SignalMetrics, ReportError> {
        let get =
            |m: usize| {
                columns[si][m].get(row).copied().flatten().ok_or_else(|| {
                    data_err(o, format!("summary: no `{}` metrics in row {row}", SIGNALS[si].0))
                })
            };
        Ok(SignalMetrics {
            rms: get(0)?,
            peak: get(1)?,
            rise_time: get(2)?,
            settling_time: get(3)?,
            overshoot: get(4)?,
        })
    };
    o.series
        .iter()
        .enumerate()
        .map(|(row, s)| Ok((s.label.clone(), [measure(0, row)?, measure(1, row)?])))
        .collect()
}

fn paper_cell(v: Option<&Value>, scale: f64, decimals: usize) -> String {
    number(v).map_or_else(|| "-".into(), |x| fixed(x * scale, decimals))
}

/// Length of the close-up panel of the time plots [s].
const ZOOM_SECONDS: f64 = 0.3;
/// The close-up of a bump: from this long before the tyre meets it [s] ...
const BUMP_LEAD: f64 = 0.1;
/// ... to this long after [s] (the bump's transient, not the body's slow settling).
const BUMP_ZOOM_SECONDS: f64 = 1.0;

/// A summary column as f64 values (nulls, where an input does not apply, as None).
pub(crate) fn summary_numbers(o: &StudyOutput, name: &str) -> Result<Vec<Option<f64>>, ReportError> {
    let col =
        o.summary.column(name).map_err(|e| data_err(o, format!("summary: missing column `{name}`: {e}")))?;
    let values = col.f64().map_err(|e| data_err(o, format!("summary: column `{name}`: {e}")))?;
    Ok(values.iter().collect())
}

/// A text column of the tidy table (`configuration`, a sensitivity study's `input`).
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

pub(crate) fn input_display(path: &str, si: f64) -> String {
    param_display(crate::inputs::leaf(path), si)
}

/// "Passive 6 kg, c = 1500 N s/m": a configuration with the values of the varied inputs
/// other than the figure's x.
fn curve_label(configuration: &str, others: &[(&String, Option<f64>)]) -> String {
    let mut label = configuration.to_string();
    for (path, value) in others {
        if let Some(v) = value {
            let p = param_info(crate::inputs::leaf(path));
            let symbol = if p.symbol.is_empty() { crate::inputs::leaf(path) } else { p.symbol };
            label.push_str(&format!(", {symbol} = {} {}", input_display(path, *v), p.display_unit));
        }
    }
    label.trim_end().to_string()
}

/// The section of a study that offers views (`results::View`): each interpreted over its tidy
/// table and series, whatever the study's kind.
fn view_section(o: &StudyOutput, report: &str, paper_numbering: bool) -> Result<StudySection, ReportError> {
    // The views of the tidy table read its configurations and varied inputs; the others their
    // series.
    let tabular = o
        .views
        .iter()
        .any(|v| matches!(v, View::Against { .. } | View::Summary { .. } | View::Differences { .. }));
    let configs: Vec<String> = if tabular { summary_strings(o, "configuration")? } else { Vec::new() };
    // Each varied input's column, in `vary:` order.
    let inputs: Vec<(&String, Vec<Option<f64>>)> = if tabular {
        o.varied.iter().map(|p| Ok((p, summary_numbers(o, p)?))).collect::<Result<_, ReportError>>()?
    } else {
        Vec::new()
    };
    let (mut figures, mut tables) = (Vec::new(), Vec::new());
    for view in &o.views {
        let (f, t): Shown = match view {
            View::Against { x, y } => (vec![against_figure(o, report, &configs, &inputs, x, y)?], vec![]),
            View::Summary { metrics } => (vec![], vec![summary_table(o, &configs, &inputs, metrics)?]),
            View::Differences { metrics } => {
                (vec![], vec![differences_table(o, &configs, &inputs, metrics)?])
            }
            View::TimePlots => (time_figures(o, report, None)?, vec![]),
            View::Road => (super::roads::road_figures(o, report)?, vec![]),
            View::RideComfort => (vec![], super::roads::ride_table(o)?.into_iter().collect()),
            View::InertanceCurves => inertance_curves(o, report, paper_numbering)?,
            View::StepResponse => step_response(o, report, paper_numbering)?,
            View::ParameterCurves => parameter_curves(o, report)?,
            View::Front => super::optimisation::front(o, report)?,
            View::FrequencyResponse => super::frequency::frequency_response(o, report)?,
            View::Elasticities { outputs } => super::sensitivity::elasticities(o, outputs)?,
        };
        figures.extend(f);
        tables.extend(t);
    }
    Ok(section(o, inputs_table(o), figures, tables))
}

/// Metrics `ys` against the input `x`, one panel per metric, one curve per configuration and
/// value of the other varied inputs (rows grouped first seen first).
pub(crate) fn against_figure(
    o: &StudyOutput,
    report: &str,
    configs: &[String],
    inputs: &[(&String, Vec<Option<f64>>)],
    x: &String,
    ys: &[String],
) -> Result<Figure, ReportError> {
    let input = |path: &String| inputs.iter().find(|(p, _)| *p == path).map_or(&[][..], |(_, v)| &v[..]);
    // A varied input, or any other column of the table.
    let own;
    let xs = match inputs.iter().find(|(p, _)| *p == x) {
        Some((_, v)) => &v[..],
        None => {
            own = summary_numbers(o, x)?;
            &own[..]
        }
    };
    // (label, key, rows) of each curve.
    let mut groups: Vec<(String, Key, Vec<usize>)> = Vec::new();
    for (row, config) in configs.iter().enumerate() {
        if xs.get(row).copied().flatten().is_none() {
            continue;
        }
        let others: Vec<(&String, Option<f64>)> =
            o.varied.iter().filter(|p| *p != x).map(|p| (p, input(p).get(row).copied().flatten())).collect();
        let label = curve_label(config, &others);
        match groups.iter_mut().find(|(l, _, _)| *l == label) {
            Some((_, _, rows)) => rows.push(row),
            None => {
                let variant = curve_label("", &others).trim_start_matches(", ").to_string();
                groups.push((label, Key { group: config.clone(), variant }, vec![row]))
            }
        }
    }
    // More curves than colours (3 configurations on 5 roads): a colour per configuration and a
    // dash and marker per value of the other inputs, or colours would repeat.
    let distinct = |f: fn(&Key) -> &str| first_seen(groups.iter().map(|(_, k, _)| f(k))).len();
    let keyed = groups.len() > PALETTE_COLOURS
        && distinct(|k| k.group.as_str()) > 1
        && distinct(|k| k.variant.as_str()) > 1;
    let x_scale = param_info(crate::inputs::leaf(x)).display_scale;
    let mut panels = Vec::new();
    let mut labels = Vec::new();
    for y in ys {
        let q = crate::quantity::metric(y).ok_or_else(|| data_err(o, format!("unknown metric `{y}`")))?;
        let values = summary_numbers(o, y)?;
        let curves = groups
            .iter()
            .map(|(label, key, rows)| {
                let mut points: Vec<(f64, f64)> =
                    rows.iter().filter_map(|&r| Some((xs[r]? * x_scale, values[r]? * q.scale))).collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Curve { label: label.clone(), points, reference: false, key: keyed.then(|| key.clone()) }
            })
            .collect();
        panels.push(Panel { title: String::new(), y_label: q.axis(), curves, markers: true });
        labels.push(q.label.clone());
    }
    let id = format!("{}-{}", slug(&o.name), slug(&format!("{}-{x}", ys.join("-"))));
    let chart = Chart { id: id.clone(), x_label: input_axis(o, x), panels, layered: false, log_axes: false };
    let axis = input_axis(o, x);
    let lower = axis.chars().next().map_or(String::new(), |c| c.to_lowercase().collect())
        + &axis[axis.chars().next().map_or(0, char::len_utf8)..];
    let caption = match labels.split_last() {
        Some((last, [])) => format!("{last} against {lower}"),
        Some((last, rest)) => format!("{} and {last} against {lower}", rest.join(", ")),
        None => String::new(),
    };
    figure(report, &id, "", caption, chart)
}

/// Each of `metrics` with its printing and its column of the tidy table.
type MetricColumns = (Vec<crate::quantity::Quantity>, Vec<Vec<Option<f64>>>);

fn metric_columns(o: &StudyOutput, metrics: &[String]) -> Result<MetricColumns, ReportError> {
    let quantities = metrics
        .iter()
        .map(|name| {
            crate::quantity::metric(name).ok_or_else(|| data_err(o, format!("unknown metric `{name}`")))
        })
        .collect::<Result<_, _>>()?;
    let values = metrics.iter().map(|name| summary_numbers(o, name)).collect::<Result<_, _>>()?;
    Ok((quantities, values))
}

/// Every row of the tidy table: configuration, varied inputs, then `metrics` at their printed
/// precision.
fn summary_table(
    o: &StudyOutput,
    configs: &[String],
    inputs: &[(&String, Vec<Option<f64>>)],
    metrics: &[String],
) -> Result<Table, ReportError> {
    let (quantities, metric_values) = metric_columns(o, metrics)?;
    let rows = configs
        .iter()
        .enumerate()
        .map(|(row, config)| {
            let mut cells = vec![config.clone()];
            for (path, values) in inputs {
                cells.push(values[row].map_or_else(|| "-".into(), |v| input_display(path, v)));
            }
            for (q, values) in quantities.iter().zip(&metric_values) {
                cells.push(values[row].map_or_else(|| "-".into(), |v| fixed(v * q.scale, q.decimals)));
            }
            cells
        })
        .collect();
    let mut header: Vec<String> = vec!["Configuration".into()];
    header.extend(inputs.iter().map(|(p, _)| input_axis(o, p)));
    header.extend(quantities.iter().map(|q| q.axis()));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let caption = format!("Every simulation ({} in all): summary metrics", configs.len());
    let mut t = table(&format!("{}-summary", slug(&o.name)), "", caption, &header, rows);
    t.notes.push(format!(
        "The same numbers, unrounded: `inerterlab results {}` (CSV, JSON or Parquet).",
        o.name
    ));
    Ok(t)
}

/// `metrics` of every row, each beside its difference in percent from the reference row: the
/// first configuration's row at the same varied inputs.
fn differences_table(
    o: &StudyOutput,
    configs: &[String],
    inputs: &[(&String, Vec<Option<f64>>)],
    metrics: &[String],
) -> Result<Table, ReportError> {
    let (quantities, metric_values) = metric_columns(o, metrics)?;
    let reference_config = configs.first().cloned().unwrap_or_default();
    let at = |row: usize| -> Vec<Option<u64>> {
        inputs.iter().map(|(_, values)| values[row].map(f64::to_bits)).collect()
    };
    let reference_of =
        |row: usize| (0..configs.len()).find(|&r| configs[r] == reference_config && at(r) == at(row));
    let rows = configs
        .iter()
        .enumerate()
        .map(|(row, config)| {
            let mut cells = vec![config.clone()];
            for (path, values) in inputs {
                cells.push(values[row].map_or_else(|| "-".into(), |v| input_display(path, v)));
            }
            let reference = reference_of(row);
            for (q, values) in quantities.iter().zip(&metric_values) {
                cells.push(values[row].map_or_else(|| "-".into(), |v| fixed(v * q.scale, q.decimals)));
                cells.push(match (reference, values[row]) {
                    (Some(r), _) if r == row => "Reference".into(),
                    (Some(r), Some(v)) => match values[r] {
                        Some(base) if base != 0.0 => format!("{:+.2}", 100.0 * (v - base) / base.abs()),
                        _ => "-".into(),
                    },
                    _ => "-".into(),
                });
            }
            cells
        })
        .collect();
    let mut header: Vec<String> = vec!["Configuration".into()];
    header.extend(inputs.iter().map(|(p, _)| input_axis(o, p)));
    for q in &quantities {
        header.push(q.axis());
        header.push("Difference (%)".into());
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let caption =
        format!("Each configuration against \"{reference_config}\": summary metrics and differences");
    let mut t = table(&format!("{}-differences", slug(&o.name)), "", caption, &header, rows);
    t.notes.push(format!(
        "Difference (%) = 100 (x - x_ref) / |x_ref|, x_ref the value of \"{reference_config}\"{}.",
        if inputs.is_empty() { "" } else { " at the same varied inputs" }
    ));
    t.notes.push(format!(
        "The same numbers, unrounded: `inerterlab results {}` (CSV, JSON or Parquet).",
        o.name
    ));
    Ok(t)
}

/// Named configurations' time plots and road, then their transient and RMS tables.
fn step_response(o: &StudyOutput, report: &str, paper_numbering: bool) -> Result<Shown, ReportError> {
    let mut figures = time_figures(o, report, o.figure.filter(|_| paper_numbering))?;
    figures.extend(super::roads::road_figures(o, report)?);
    Ok((figures, transient_and_rms_tables(o, paper_numbering)?))
}

/// Time plots of body acceleration, tyre load and inertance: every series when they are few,
/// else each configuration's first and last run.
fn time_figures(
    o: &StudyOutput,
    report: &str,
    first_figure: Option<u32>,
) -> Result<Vec<Figure>, ReportError> {
    if let Some(figures) = super::roads::random_road_response_figures(o, report)? {
        return Ok(figures);
    }
    let base = slug(&o.name);
    let mut figures = Vec::new();
    let configurations: Vec<&String> = o.series.iter().map(|s| &s.configuration).collect();
    let shown: Vec<&Series> =
        crate::results::time_plot_runs(&configurations).into_iter().map(|i| &o.series[i]).collect();
    if let Some(s) = shown.iter().find(|s| !s.has_time_series()) {
        return Err(data_err(o, format!("series `{}` is drawn but has no time series", s.label)));
    }
    let extremes_note = (shown.len() < o.series.len()).then(|| {
        format!(
            "{} of the {} simulations: the first and last grid point of each configuration.",
            shown.len(),
            o.series.len()
        )
    });
    let plots = [
        ("body_acceleration", "Body acceleration z̈_s (m/s²)", "Vertical body acceleration against time"),
        ("dynamic_tire_load", "Dynamic tire load k_t (z_g - z_u) (N)", "Dynamic tire load against time"),
        ("inertance", "Inertance b (kg)", "Inertance of the inerter against time (not in the paper)"),
    ];
    for (i, (col, y_label, caption)) in plots.iter().enumerate() {
        let curves = shown
            .iter()
            .map(|s| {
                Ok(Curve {
                    label: s.label.clone(),
                    points: points(o, s, "time", col, 1.0, 1.0)?,
                    reference: false,
                    key: None,
                })
            })
            .collect::<Result<Vec<_>, ReportError>>()?;
        let (id, number) = match first_figure {
            Some(n) if i < 2 => (format!("fig{}", n + i as u32), format!("Fig. {}", n + i as u32)),
            _ => (format!("{base}-{}", slug(col)), String::new()),
        };
        let duration = curves.iter().flat_map(|c| c.points.last()).map(|p| p.0).fold(0.0, f64::max);
        // The step's transient is over in a fraction of a second, a bump's within about a second
        // of the tyre meeting it: a second panel shows it close up. A random road has none.
        let road = o.inputs.get("road");
        let step_road = road.is_none_or(|r| r.get("step").is_some());
        let bump_start =
            road.and_then(|r| r.get("bump")).and_then(|b| b.get("start")).and_then(Value::as_f64);
        let zoom = match bump_start {
            Some(start) => Some(((start - BUMP_LEAD).max(0.0), start + BUMP_ZOOM_SECONDS)),
            None => step_road.then_some((0.0, ZOOM_SECONDS)),
        }
        .filter(|(from, to)| duration > 2.0 * (to - from));
        let zoomed: Option<Vec<Curve>> = zoom.map(|(from, to)| {
            curves
                .iter()
                .map(|c| Curve {
                    label: c.label.clone(),
                    points: c.points.iter().copied().filter(|(t, _)| *t >= from && *t <= to).collect(),
                    reference: false,
                    key: None,
                })
                .collect()
        });
        let mut panels =
            vec![Panel { title: "Whole run".into(), y_label: y_label.to_string(), curves, markers: false }];
        match (zoom, zoomed) {
            (Some((from, to)), Some(curves)) => panels.push(Panel {
                title: if from == 0.0 {
                    format!("First {} s", input(to))
                } else {
                    format!("From {} s to {} s, the bump", input(from), input(to))
                },
                y_label: y_label.to_string(),
                curves,
                markers: false,
            }),
            _ => panels[0].title.clear(),
        }
        let chart =
            Chart { id: id.clone(), x_label: "Time t (s)".into(), panels, layered: true, log_axes: false };
        let mut fig = figure(report, &id, &number, format!("{caption}: {}", o.title), chart)?;
        fig.notes.extend(extremes_note.clone());
        figures.push(fig);
    }
    Ok(figures)
}

/// Table 5 (transient measures) and Table 6 (RMS and improvements) of named configurations,
/// with the paper's columns when the spec's `paper:` block has them.
fn transient_and_rms_tables(o: &StudyOutput, paper_numbering: bool) -> Result<Vec<Table>, ReportError> {
    let base = slug(&o.name);
    let metrics = quarter_car_metrics(o)?;
    let settings = metric_settings(o)?;
    let t5 = o.paper.get("table5");
    let with5 = t5.is_some();
    let mut rows5 = Vec::new();
    for (si, (signal, name, _)) in SIGNALS.iter().enumerate() {
        for (label, m) in &metrics {
            let p = t5.and_then(|t| t.get(signal)).and_then(|t| t.get(label));
            let get = |k: &str| p.and_then(|p| p.get(k));
            // The paper prints body-acceleration rise times to 3 decimals (ms), tire-load ones to 4.
            let rise_decimals = RISE_DECIMALS[si];
            let mut row = vec![name.to_string(), label.clone(), fixed(m[si].rise_time * 1e3, rise_decimals)];
            if with5 {
                row.push(paper_cell(get("rise_time"), 1e3, rise_decimals));
            }
            row.push(fixed(m[si].overshoot, 3));
            if with5 {
                row.push(paper_cell(get("overshoot"), 1.0, 3));
            }
            row.push(fixed(m[si].settling_time, 2));
            if with5 {
                row.push(paper_cell(get("settling_time"), 1.0, 2));
            }
            rows5.push(row);
        }
    }
    let header5: &[&str] = if with5 {
        &[
            "Signal",
            "Configuration",
            "Rise time (ms)",
            "Paper",
            "Overshoot (%)",
            "Paper",
            "Settling time (s)",
            "Paper",
        ]
    } else {
        &["Signal", "Configuration", "Rise time (ms)", "Overshoot (%)", "Settling time (s)"]
    };
    let (n5, n6) = if paper_numbering && with5 { ("Table 5", "Table 6") } else { ("", "") };
    let mut table5 =
        table(&format!("{base}-transient"), n5, "Rise time, overshoot and settling time", header5, rows5);
    table5.notes.push(format!(
        "Rise time from {} % to {} % of the peak; settling band {} % of the peak (see the glossary).",
        input(settings.rise_low * 100.0),
        input(settings.rise_high * 100.0),
        input(settings.settling_band * 100.0)
    ));
    let t6 = o.paper.get("table6");
    let with6 = t6.is_some();
    let reference = metrics.first().map(|(l, m)| (l.clone(), m[0].rms, m[1].rms));
    let mut rows6 = Vec::new();
    for (i, (label, m)) in metrics.iter().enumerate() {
        let p = t6.and_then(|t| t.get(label));
        let get = |k: &str| p.and_then(|p| p.get(k));
        let improvement = |si: usize, rms: f64| match (&reference, i) {
            (_, 0) => "Reference".to_string(),
            (Some((_, ba, dtl)), _) => {
                let r = if si == 0 { *ba } else { *dtl };
                fixed(100.0 * (r - rms) / r, 2)
            }
            (None, _) => "-".into(),
        };
        let paper_improvement =
            |k: &str| if i == 0 { "Reference".to_string() } else { paper_cell(get(k), 1.0, 1) };
        let mut row = vec![label.clone(), fixed(m[0].rms, 4)];
        if with6 {
            row.push(paper_cell(get("rms_body_acceleration"), 1.0, 4));
        }
        row.push(improvement(0, m[0].rms));
        if with6 {
            row.push(paper_improvement("improvement_body_acceleration"));
        }
        row.push(fixed(m[1].rms, 2));
        if with6 {
            row.push(paper_cell(get("rms_dynamic_tire_load"), 1.0, 2));
        }
        row.push(improvement(1, m[1].rms));
        if with6 {
            row.push(paper_improvement("improvement_dynamic_tire_load"));
        }
        rows6.push(row);
    }
    let header6: &[&str] = if with6 {
        &[
            "Configuration",
            "RMS BA (m/s²)",
            "Paper",
            "Improvement in BA (%)",
            "Paper",
            "RMS DTL (N)",
            "Paper",
            "Improvement in DTL (%)",
            "Paper",
        ]
    } else {
        &["Configuration", "RMS BA (m/s²)", "Improvement in BA (%)", "RMS DTL (N)", "Improvement in DTL (%)"]
    };
    let mut table6 = table(
        &format!("{base}-rms"),
        n6,
        "RMS body acceleration (BA) and dynamic tire load (DTL)",
        header6,
        rows6,
    );
    if let Some((label, _, _)) = &reference {
        table6.notes.push(format!("Improvements are relative to \"{label}\"."));
    }
    let mut tables = vec![table5, table6];
    tables.extend(super::roads::ride_table(o)?);
    Ok(tables)
}

// ---------------------------------------------------------------- suspension study

fn parameter_curves(o: &StudyOutput, report: &str) -> Result<Shown, ReportError> {
    let base = slug(&o.name);
    let mut figures = Vec::new();
    let mut tables = Vec::new();
    let mut summary = Vec::new();
    for s in &o.series {
        let p = param_info(&s.label);
        let value = column(o, s, "value")?;
        let cols: BTreeMap<&str, Vec<f64>> = [
            "rms_body_acceleration",
            "rms_dynamic_tire_load",
            "peak_suspension_travel",
            "min_inertance",
            "max_inertance",
        ]
        .into_iter()
        .map(|c| Ok((c, column(o, s, c)?)))
        .collect::<Result<_, ReportError>>()?;
        let x: Vec<f64> = value.iter().map(|v| v * p.display_scale).collect();
        let curve = |c: &str| Curve {
            label: String::new(),
            points: x.iter().copied().zip(cols[c].iter().copied()).collect(),
            reference: false,
            key: None,
        };
        let id = format!("{base}-{}", slug(&s.label));
        let chart = Chart {
            id: id.clone(),
            x_label: param_axis(&s.label),
            layered: false,
            log_axes: false,
            panels: vec![
                Panel {
                    title: String::new(),
                    y_label: "RMS body acceleration (m/s²)".into(),
                    curves: vec![curve("rms_body_acceleration")],
                    markers: true,
                },
                Panel {
                    title: String::new(),
                    y_label: "RMS dynamic tire load (N)".into(),
                    curves: vec![curve("rms_dynamic_tire_load")],
                    markers: true,
                },
            ],
        };
        let caption = format!("RMS body acceleration and dynamic tire load against {}", param_axis(&s.label));
        figures.push(figure(report, &id, "", caption, chart)?);
        let rows = (0..value.len())
            .map(|i| {
                vec![
                    param_display(&s.label, value[i]),
                    fixed(cols["min_inertance"][i], 2),
                    fixed(cols["max_inertance"][i], 2),
                    fixed(cols["rms_body_acceleration"][i], 4),
                    fixed(cols["rms_dynamic_tire_load"][i], 2),
                    fixed(cols["peak_suspension_travel"][i] * 1e3, 2),
                ]
            })
            .collect();
        let axis = param_axis(&s.label);
        let t = table(
            &format!("{id}-table"),
            "",
            format!("Varying {axis}"),
            &[
                axis.as_str(),
                "b, lowest (kg)",
                "b, highest (kg)",
                "RMS BA (m/s²)",
                "RMS DTL (N)",
                "Peak suspension travel (mm)",
            ],
            rows,
        );
        tables.push(t);
        let best = |c: &str| {
            let v = &cols[c];
            let (i, lo) =
                v.iter()
                    .copied()
                    .enumerate()
                    .fold((0, f64::INFINITY), |b, (i, x)| if x < b.1 { (i, x) } else { b });
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo, hi, value.get(i).copied().unwrap_or(f64::NAN))
        };
        let (ba_lo, ba_hi, ba_at) = best("rms_body_acceleration");
        let (dtl_lo, dtl_hi, dtl_at) = best("rms_dynamic_tire_load");
        let range = match (value.first(), value.last()) {
            (Some(a), Some(b)) => {
                format!("{} to {}", param_display(&s.label, *a), param_display(&s.label, *b))
            }
            _ => "-".into(),
        };
        summary.push(vec![
            param_axis(&s.label),
            range,
            format!("{} to {}", fixed(ba_lo, 4), fixed(ba_hi, 4)),
            param_display(&s.label, ba_at),
            format!("{} to {}", fixed(dtl_lo, 2), fixed(dtl_hi, 2)),
            param_display(&s.label, dtl_at),
        ]);
    }
    let summary = table(
        &format!("{base}-summary"),
        "",
        "Effect of each design parameter (the others held at the base flywheel's values)",
        &["Parameter", "Range", "RMS BA (m/s²)", "Lowest RMS BA at", "RMS DTL (N)", "Lowest RMS DTL at"],
        summary,
    );
    tables.insert(0, summary);
    Ok((figures, tables))
}

/// The section of any study: its views, in the order its kind offers them. `paper_numbering`:
/// the paper add-on places it, so its figures and tables take the paper's numbers.
pub fn study_section(
    o: &StudyOutput,
    report: &str,
    paper_numbering: bool,
) -> Result<StudySection, ReportError> {
    view_section(o, report, paper_numbering)
}

// ---------------------------------------------------------------- reports

pub(crate) fn provenance(group: &[&StudyOutput]) -> Provenance {
    let specs =
        group.iter().map(|o| vec![o.spec_file.clone(), o.name.clone(), o.spec_hash.clone()]).collect();
    let specs =
        table("provenance-specs", "", "Spec files", &["Spec file", "Study", "blake3 of the file"], specs);
    let solver_rows: Vec<Vec<String>> = group
        .iter()
        .filter_map(|o| {
            let solver = o.inputs.get("solver")?;
            let get = |k| number(solver.get(k)).map_or_else(|| "-".into(), input);
            let max_step = match number(solver.get("max_step")) {
                Some(0.0) | None => "none".to_string(),
                Some(h) => input(h),
            };
            let metrics = o.inputs.get("metrics").filter(|m| !m.is_null()).map_or_else(
                || "-".into(),
                |m| {
                    let g = |k| number(m.get(k)).map_or_else(|| "?".into(), input);
                    format!(
                        "rise {} to {}, settling band {}",
                        g("rise_low"),
                        g("rise_high"),
                        g("settling_band")
                    )
                },
            );
            let g = |k| number(o.inputs.get(k)).map_or_else(|| "-".into(), input);
            Some(vec![
                o.name.clone(),
                get("rtol"),
                get("atol"),
                max_step,
                g("duration"),
                g("sample_rate"),
                metrics,
            ])
        })
        .collect();
    let solver = (!solver_rows.is_empty()).then(|| {
        let mut t = table(
            "provenance-solver",
            "",
            "Solver and sampling (Dormand-Prince 5(4), adaptive steps, dense output at the sample times)",
            &[
                "Study",
                "rtol",
                "atol",
                "Largest step (s)",
                "Duration (s)",
                "Sample rate (Hz)",
                "Metric thresholds (fraction of peak)",
            ],
            solver_rows,
        );
        t.notes.push("Samples run from t = 0 to the end of the run, both included.".into());
        t
    });
    Provenance {
        tool: format!("inerterlab {}", env!("CARGO_PKG_VERSION")),
        model_version: crate::model::MODEL_VERSION.to_string(),
        specs,
        solver,
    }
}

/// The report of a group that is not the paper: one generic section per study.
pub fn build_study_report(name: &str, group: &[&StudyOutput]) -> Result<ReportData, ReportError> {
    let mut studies = group.iter().map(|o| study_section(o, name, false)).collect::<Result<Vec<_>, _>>()?;
    studies.extend(super::optimisation::comparisons(group, name)?);
    // Never the slug: the spec's own words (`report_title`, else the first study's title).
    let title = group
        .iter()
        .find_map(|o| o.report_title.clone())
        .or_else(|| group.first().map(|o| o.title.clone()))
        .unwrap_or_else(|| name.to_string());
    Ok(ReportData {
        name: name.to_string(),
        template: "study".into(),
        title,
        paper: None,
        studies,
        provenance: provenance(group),
        glossary: glossary::entries(),
    })
}
