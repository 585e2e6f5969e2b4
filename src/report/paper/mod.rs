//! The paper add-on: what the paper report adds to the generic one for the specs with a
//! `paper:` block or a paper figure number (mdBook's preprocessors are the model). It places
//! the studies in the paper's order and numbering (Tables 2-4, Figs 2-9, Tables 5-6), and adds
//! the section that sets every number the paper states beside ours, with explanations
//! (`explain`). It reads only the pipeline's outputs: every simulation it needs is a planned,
//! cached task (`study::paper`), and the studies' own sections come from the generic
//! interpreter of views (`data::study_section`).

mod explain;

use super::data::{
    design_rows, inputs_table, is_numeric_column, preset_title, provenance, section, study_section, table,
    Figure, ReportData, StudySection, Table,
};
use super::figures::Curve;
use super::format::{fixed, input, signed, slug};
use super::views::inertance_curves::inertance_curves;
use super::views::step_response::SIGNALS;
use super::{glossary, ReportError};
use crate::model::flywheel::FlywheelDesign;
use crate::results::{StudyOutput, View};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// The reproduction of the paper, section by section.
#[derive(Debug, Clone, Serialize)]
pub struct PaperSections {
    pub paper_title: String,
    /// Tables 2, 3 and 4 (and any other design the specs use), from the resolved inputs.
    pub inputs: Vec<Table>,
    /// Figs 2-7: inertance against speed.
    pub flywheel: Vec<StudySection>,
    /// The effect of each design parameter on suspension performance.
    pub suspension: Option<StudySection>,
    /// Figs 8-9 and Tables 5-6.
    pub step_response: Option<StudySection>,
    /// Every number the paper states, ours, and the deviation.
    pub comparison: Vec<ComparisonRow>,
    pub explanations: Vec<Explanation>,
}

/// One number the paper states, set beside ours.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonRow {
    pub quantity: String,
    /// Where the paper states it ("Fig 2 text", "Table 6").
    pub source: String,
    pub unit: String,
    pub paper: String,
    pub computed: String,
    pub deviation: String,
    /// True when |deviation| exceeds 1 %.
    pub exceeds: bool,
    /// Id of the explanation (`E1` ...), when one applies.
    pub explanation: Option<String>,
}

/// Why a computed value differs from the paper's, worked out from the model.
#[derive(Debug, Clone, Serialize)]
pub struct Explanation {
    pub id: String,
    pub anchor: String,
    pub title: String,
    pub paragraphs: Vec<String>,
}

/// The heading of the paper's studies' warnings.
const GEOMETRY_WARNINGS: &str =
    "Geometry warnings: designs that the printed equations accept but that could not be built as drawn in Fig 1";

pub const PAPER_TITLE: &str =
    "Design and Characterization of a Non-Linear Variable Inerter in Vehicle Suspension System";

/// The designs (flywheels, vehicles) the paper's studies use, one table each, keyed by preset.
fn input_tables(group: &[&StudyOutput]) -> Vec<Table> {
    // (preset or inline, kind) -> (resolved values, spec files using it)
    let mut designs: BTreeMap<(String, &str), (Value, Vec<String>)> = BTreeMap::new();
    let mut add = |preset: Option<&Value>, value: Option<&Value>, kind: &'static str, file: &str| {
        let Some(value) = value.filter(|v| v.is_object()) else { return };
        let key =
            preset.and_then(Value::as_str).map_or_else(|| format!("inline {kind}: {value}"), str::to_string);
        let entry = designs.entry((key, kind)).or_insert_with(|| (value.clone(), Vec::new()));
        if !entry.1.iter().any(|f| f == file) {
            entry.1.push(file.to_string());
        }
    };
    for o in group {
        let i = &o.inputs;
        add(i.get("flywheel_preset"), i.get("flywheel"), "flywheel", &o.spec_file);
        add(i.get("vehicle_preset"), i.get("vehicle"), "vehicle", &o.spec_file);
        if let Some(Value::Object(configs)) = i.get("configurations") {
            for c in configs.values() {
                add(c.get("flywheel_preset"), c.get("flywheel"), "flywheel", &o.spec_file);
            }
        }
    }
    let mut tables: Vec<(String, Table)> = designs
        .into_iter()
        .map(|((preset, kind), (value, files))| {
            let named = !preset.starts_with("inline ");
            let number = if named { preset_title(&preset) } else { String::new() };
            let number = if number.starts_with("Table ") { number } else { String::new() };
            let what = match (kind, preset.as_str()) {
                ("flywheel", "table2") => "Reference design parameters of the variable inertia flywheel".to_string(),
                ("flywheel", "table4") => "Flywheel design parameters for the quarter car".to_string(),
                ("vehicle", "table3") => "Quarter vehicle parameters of a passenger car".to_string(),
                (k, p) if named => format!("{} {k}", preset_title(p)),
                (k, _) => format!("Inline {k}"),
            };
            let rows = design_rows(Some(&value), "");
            let mut t = table(&format!("input-{}", slug(&preset)), &number, what, &["Parameter", "Value"], rows);
            t.notes.push(format!("Used by {}.", files.join(", ")));
            if kind == "flywheel" {
                if let Ok(design) = serde_json::from_value::<FlywheelDesign>(value.clone()) {
                    let (lo, hi) = design.inertance_range();
                    t.notes.push(format!(
                        "Eqs 2-8 give b = {} kg at rest and {} kg with the sliders at their stop, reached at ω = {} rad/s.",
                        fixed(lo, 2),
                        fixed(hi, 2),
                        fixed(design.stop_speed(), 2)
                    ));
                    if let Ok(ws) = design.check() {
                        t.notes.extend(ws.iter().map(|w| format!("Geometry warning: {w}.")));
                    }
                }
            }
            (number, t)
        })
        .collect();
    // Paper tables in their numbering, then anything else.
    tables.sort_by(|a, b| (a.0.is_empty(), a.0.len(), &a.0).cmp(&(b.0.is_empty(), b.0.len(), &b.0)));
    tables.into_iter().map(|(_, t)| t).collect()
}

/// The paper report: Tables 2-4, Figs 2-9, Tables 5-6, the comparison with the paper.
pub fn build_paper(name: &str, group: &[&StudyOutput]) -> Result<ReportData, ReportError> {
    let mut flywheel = Vec::new();
    let mut suspension = None;
    let mut step_response = None;
    let mut studies = Vec::new();
    let mut sweeps = Vec::new();
    let mut step = None;
    // Each study goes where the paper has its kind of figure: by the view it offers, never by
    // its kind's name.
    for o in group {
        match o.views.first() {
            Some(View::InertanceCurves(v)) if o.figure.is_some() => {
                flywheel.push(flywheel_section(o, name, &v.base)?);
                sweeps.push(*o);
            }
            Some(View::ParameterCurves(_)) if suspension.is_none() => {
                suspension = Some(study_section(o, group, name)?);
            }
            Some(View::StepResponse(_)) if step_response.is_none() && o.paper.get("table6").is_some() => {
                step_response = Some(step_section(o, group, name)?);
                step = Some(*o);
            }
            _ => studies.push(study_section(o, group, name)?),
        }
    }
    // The paper's designs are flywheels: their warnings say what Fig 1's drawing cannot build.
    let placed = flywheel.iter_mut().chain(&mut suspension).chain(&mut step_response).chain(&mut studies);
    placed.for_each(|s| s.warnings_heading = GEOMETRY_WARNINGS.into());
    studies.extend(crate::report::views::sections_all(group, name)?);
    let (comparison, explanations) = explain::compare(&sweeps, step)?;
    Ok(ReportData {
        name: name.to_string(),
        template: "paper".into(),
        title: format!("Reproduction: {PAPER_TITLE}"),
        paper: Some(PaperSections {
            paper_title: PAPER_TITLE.to_string(),
            inputs: input_tables(group),
            flywheel,
            suspension,
            step_response,
            comparison,
            explanations,
        }),
        studies,
        provenance: provenance(group),
        glossary: glossary::entries(),
    })
}

/// A figure under the paper's number: `fig<n>`, "Fig. n".
fn number_figure(figure: &mut Figure, report: &str, n: u32) {
    figure.id = format!("fig{n}");
    figure.number = format!("Fig. {n}");
    figure.file = format!("{report}/fig{n}.svg");
}

/// A "Paper" column after each of the table's columns `after` (ascending), its cells from
/// `cell(row, column)`.
fn paper_columns(t: &mut Table, after: &[usize], cell: impl Fn(usize, usize) -> String) {
    for &c in after.iter().rev() {
        t.header.insert(c + 1, "Paper".into());
        for (r, row) in t.rows.iter_mut().enumerate() {
            row.insert(c + 1, cell(r, c));
        }
    }
    t.numeric = (0..t.header.len()).map(|c| is_numeric_column(&t.rows, c)).collect();
}

/// A value the paper states, at `decimals` after `scale` ("-" where it states none).
fn paper_cell(v: Option<&Value>, scale: f64, decimals: usize) -> String {
    v.and_then(Value::as_f64).map_or_else(|| "-".into(), |x| fixed(x * scale, decimals))
}

/// Decimals of a signal's rise time in ms, as Table 5 prints them (the quantity's).
pub(crate) fn rise_decimals(si: usize) -> usize {
    crate::quantity::metric(&format!("{}.rise_time", SIGNALS[si].0)).map_or(3, |q| q.decimals)
}

/// Figs 2-7: a flywheel's inertance against speed as Fig. n, with the curve the paper's text
/// describes (flat, a rise between two speeds, flat) and the ranges it states beside ours.
fn flywheel_section(o: &StudyOutput, report: &str, base: &str) -> Result<StudySection, ReportError> {
    let stated = ["min_inertance", "rise_start_speed", "rise_end_speed", "max_inertance"]
        .map(|k| o.paper.get(k).and_then(Value::as_f64).filter(|_| o.series.len() == 1));
    let reference = |(from, to): (f64, f64)| match stated {
        [Some(lo), Some(w1), Some(w2), Some(hi)] => vec![Curve {
            label: format!(
                "Paper, as its text describes it: {} kg below {} rad/s, {} kg above {} rad/s",
                input(lo),
                input(w1),
                input(hi),
                input(w2)
            ),
            points: vec![(from, lo), (w1, lo), (w2, hi), (to, hi)],
            reference: true,
            points_only: false,
            key: None,
        }],
        _ => Vec::new(),
    };
    let (mut figures, mut tables) = inertance_curves(o, report, base, reference)?;
    let n = o.figure.unwrap_or_default();
    figures.iter_mut().for_each(|f| number_figure(f, report, n));
    for t in &mut tables {
        t.id = format!("fig{n}-summary");
        // The paper's columns only for the quantities it states for this figure: a number
        // (when the figure has one design) or a map by design.
        for (key, head) in
            [("min_inertance", "Paper: b lowest (kg)"), ("max_inertance", "Paper: b highest (kg)")]
        {
            let Some(stated) = o.paper.get(key) else { continue };
            t.header.push(head.into());
            for (row, s) in t.rows.iter_mut().zip(&o.series) {
                let v = match stated {
                    Value::Object(map) => map.get(&s.label).and_then(Value::as_f64),
                    v if o.series.len() == 1 => v.as_f64(),
                    _ => None,
                };
                row.push(v.map_or_else(|| "-".into(), |v| fixed(v, 0)));
            }
        }
        t.numeric = (0..t.header.len()).map(|c| is_numeric_column(&t.rows, c)).collect();
        // The paper's own words for the stop speed: its equations.
        let generic = "(the slider's centrifugal force against its spring at the stop, e = ";
        t.notes.iter_mut().for_each(|n| *n = n.replace(generic, "(Eqs 7-8 with e = "));
    }
    Ok(section(o, inputs_table(o), figures, tables))
}

/// Figs 8-9 and Tables 5-6: the step responses under the paper's numbers, the values its
/// `table5` and `table6` state beside ours.
fn step_section(o: &StudyOutput, group: &[&StudyOutput], report: &str) -> Result<StudySection, ReportError> {
    let mut s = study_section(o, group, report)?;
    let base = slug(&o.name);
    for f in &mut s.figures {
        match (f.id.strip_prefix(&format!("{base}-")), o.figure) {
            (Some("body-acceleration"), Some(n)) => number_figure(f, report, n),
            (Some("dynamic-tire-load"), Some(n)) => number_figure(f, report, n + 1),
            (Some("inertance"), _) => {
                f.caption = f.caption.replacen(" against time", " against time (not in the paper)", 1)
            }
            _ => {}
        }
    }
    let (t5, t6) = (o.paper.get("table5"), o.paper.get("table6"));
    let signal = |name: &str| SIGNALS.iter().position(|(_, n, _)| *n == name).unwrap_or(0);
    for t in &mut s.tables {
        if t.id == format!("{base}-transient") {
            let Some(t5) = t5 else { continue };
            t.number = "Table 5".into();
            let rows = t.rows.clone();
            // Columns: signal, configuration, rise time, overshoot, settling time.
            paper_columns(t, &[2, 3, 4], |r, c| {
                let si = signal(&rows[r][0]);
                let stated = t5.get(SIGNALS[si].0).and_then(|t| t.get(&rows[r][1]));
                let (key, scale, decimals) = match c {
                    2 => ("rise_time", 1e3, rise_decimals(si)),
                    3 => ("overshoot", 1.0, 3),
                    _ => ("settling_time", 1.0, 2),
                };
                paper_cell(stated.and_then(|p| p.get(key)), scale, decimals)
            });
        } else if t.id == format!("{base}-rms") {
            if t5.is_some() {
                t.number = "Table 6".into();
            }
            let Some(t6) = t6 else { continue };
            let rows = t.rows.clone();
            // Columns: configuration, RMS BA, improvement in BA, RMS DTL, improvement in DTL.
            paper_columns(t, &[1, 2, 3, 4], |r, c| {
                let stated = t6.get(&rows[r][0]);
                let (key, decimals) = match c {
                    1 => ("rms_body_acceleration", 4),
                    2 => ("improvement_body_acceleration", 1),
                    3 => ("rms_dynamic_tire_load", 2),
                    _ => ("improvement_dynamic_tire_load", 1),
                };
                if r == 0 && key.starts_with("improvement") {
                    return "Reference".into();
                }
                paper_cell(stated.and_then(|p| p.get(key)), 1.0, decimals)
            });
        }
    }
    Ok(s)
}

/// Relative deviation of `ours` from `paper`, in percent of |paper|. None when paper is zero.
pub fn deviation_percent(ours: f64, paper: f64) -> Option<f64> {
    if paper == 0.0 || !paper.is_finite() || !ours.is_finite() {
        return None;
    }
    Some(100.0 * (ours - paper) / paper.abs())
}

/// Deviations above this (in percent) get an explanation in the report.
pub const EXPLAIN_ABOVE_PERCENT: f64 = 1.0;

/// Signed deviation text "+1.23 %", or "-" when the paper value is zero.
pub(crate) fn deviation_text(ours: f64, paper: f64) -> (String, bool) {
    match deviation_percent(ours, paper) {
        Some(d) => (format!("{} %", signed(d, 2)), d.abs() > EXPLAIN_ABOVE_PERCENT),
        None => ("-".into(), ours != paper),
    }
}

#[cfg(test)]
mod tests {
    use super::deviation_percent;

    #[test]
    fn deviation_is_relative_to_the_paper() {
        assert_eq!(deviation_percent(110.0, 100.0), Some(10.0));
        assert_eq!(deviation_percent(-90.0, -100.0), Some(10.0));
        assert_eq!(deviation_percent(1.0, 0.0), None);
    }
}
