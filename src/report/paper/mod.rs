//! The paper add-on ([`AddOn`], as an mdBook preprocessor): it receives the generic report
//! `paper` (one section per study, from the generic interpreter of views) and rearranges it
//! into the paper's order and numbering (Tables 2-4, Figs 2-9, Tables 5-6), sets the values the
//! specs' `paper:` blocks state beside ours, and adds the part that compares every number the
//! paper states with ours, with explanations (`explain`). It reads only the pipeline's
//! outputs: every simulation it needs is a planned, cached task (`study::paper`).

mod explain;

use super::data::{
    design_rows, is_numeric_column, preset_title, table, Figure, Part, ReportData, StudySection, Table,
};
use super::format::{fixed, input, signed, slug};
use super::views::inertance_curves::inertance_curves;
use super::views::step_response::SIGNALS;
use super::AddOn;
use super::{glossary, ReportError};
use crate::chart::Curve;
use crate::model::flywheel::FlywheelDesign;
use crate::results::{StudyOutput, View};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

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

/// The add-on: it takes part in the report named `paper`.
pub struct Paper;

/// The report it takes part in.
pub const REPORT: &str = "paper";

impl AddOn for Paper {
    fn applies(&self, name: &str, _group: &[&StudyOutput]) -> bool {
        name == REPORT
    }

    /// Tables 2-4, Figs 2-7, the suspension study, Figs 8-9 with Tables 5-6, and the
    /// comparison with the paper, as parts; the studies the paper has no place for stay after.
    fn run(&self, report: &mut ReportData, group: &[&StudyOutput]) -> Result<(), ReportError> {
        let name = report.name.clone();
        let mut generic = std::mem::take(&mut report.studies);
        let mut take = |o: &StudyOutput| -> Result<StudySection, ReportError> {
            let at = generic.iter().position(|s| s.name == o.name && s.kind == o.kind);
            at.map(|i| generic.remove(i)).ok_or_else(|| super::data::data_err(o, "no section of its own"))
        };
        let (mut flywheel, mut suspension, mut step_response) = (Vec::new(), Vec::new(), Vec::new());
        let (mut sweeps, mut step) = (Vec::new(), None);
        // Each study goes where the paper has its kind of figure: by the view it offers, never by
        // its kind's name.
        for o in group {
            match o.views.first() {
                Some(View::InertanceCurves(v)) if o.figure.is_some() => {
                    flywheel.push(flywheel_section(take(o)?, o, &name, &v.base)?);
                    sweeps.push(*o);
                }
                Some(View::ParameterCurves(_)) if suspension.is_empty() => suspension.push(take(o)?),
                Some(View::StepResponse(_)) if step.is_none() && o.paper.get("table6").is_some() => {
                    step_response.push(step_section(take(o)?, o, &name));
                    step = Some(*o);
                }
                _ => {}
            }
        }
        // The paper's designs are flywheels: their warnings say what Fig 1's drawing cannot build.
        let placed = flywheel.iter_mut().chain(&mut suspension).chain(&mut step_response);
        placed.chain(generic.iter_mut().filter(|s| group.iter().any(|o| o.name == s.name))).for_each(|s| {
            s.warnings_heading = GEOMETRY_WARNINGS.into();
        });
        let (comparison, explanations) = explain::compare(&sweeps, step)?;
        let none = |what: &str| vec![format!("No {what} study in this run.")];
        report.parts = vec![
            Part {
                id: "inputs".into(),
                title: "Inputs".into(),
                contents: "Inputs: Tables 2, 3 and 4".into(),
                paragraphs: vec!["The designs below are the paper's Tables 2, 3 and 4, rendered from the \
                    resolved inputs of the spec files that use them (SI units)."
                    .into()],
                tables: input_tables(group),
                ..Part::default()
            },
            Part {
                id: "flywheel".into(),
                title: "Inertance against rotational speed".into(),
                contents: "Inertance against speed: Figs 2-7".into(),
                paragraphs: vec!["Fig 2 is the Table 2 flywheel; Figs 3-7 vary one design parameter at a \
                    time around it. The paper gives no values for the ball-screw pitch (Fig 6) and the spring \
                    constant (Fig 7); the values used here were chosen around Table 2 and each figure's note \
                    says so."
                    .into()],
                sections: flywheel,
                ..Part::default()
            },
            Part {
                id: "suspension".into(),
                title: "Design parameters and suspension performance".into(),
                contents: "Design parameters and suspension performance".into(),
                paragraphs: if suspension.is_empty() { none("suspension") } else { Vec::new() },
                sections: suspension,
                ..Part::default()
            },
            Part {
                id: "step".into(),
                title: "Step response".into(),
                contents: "Step response: Figs 8-9, Tables 5-6".into(),
                paragraphs: if step_response.is_empty() {
                    none("step-response")
                } else {
                    vec!["The Table 3 quarter car over a 0.1 m step, without an inerter, with a passive \
                        6 kg inerter and with the variable inerter of Table 4."
                        .into()]
                },
                sections: step_response,
                ..Part::default()
            },
            Part {
                id: "comparison".into(),
                title: "Paper against computed".into(),
                contents: "Paper against computed".into(),
                extra: serde_json::json!({ "comparison": comparison, "explanations": explanations }),
                ..Part::default()
            },
        ];
        report.studies = generic;
        report.template = REPORT.into();
        report.title = format!("Reproduction: {PAPER_TITLE}");
        // Every term, as the paper's reader meets them all, and the paper's own.
        report.glossary = glossary::entries();
        for e in report.glossary.iter_mut().filter(|e| e.term == "Why relative to the peak") {
            e.definition = format!("The paper does not define Table 5's metrics. {}", e.definition);
        }
        report.glossary.push(glossary::Entry {
            term: "Deviation (%)".into(),
            definition: "100 x (computed - paper) / |paper|, from the unrounded computed value. Deviations \
                above 1 % are explained in the section \"Paper against computed\"."
                .into(),
            source: None,
        });
        Ok(())
    }

    fn templates(&self) -> &'static [(&'static str, &'static str)] {
        &[
            ("paper.html.j2", include_str!("../../../templates/paper.html.j2")),
            ("paper.md.j2", include_str!("../../../templates/paper.md.j2")),
        ]
    }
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
fn flywheel_section(
    mut section: StudySection,
    o: &StudyOutput,
    report: &str,
    base: &str,
) -> Result<StudySection, ReportError> {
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
    // The generic figure again, with the paper's curve beside ours.
    (section.figures, _) = inertance_curves(o, report, base, reference)?;
    let n = o.figure.unwrap_or_default();
    section.figures.iter_mut().for_each(|f| number_figure(f, report, n));
    for t in &mut section.tables {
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
    Ok(section)
}

/// Figs 8-9 and Tables 5-6: the step responses under the paper's numbers, the values its
/// `table5` and `table6` state beside ours.
fn step_section(mut s: StudySection, o: &StudyOutput, report: &str) -> StudySection {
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
            t.notes.extend(tire_load_rise_note(o, &t.rows));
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
    s
}

/// Why Table 5's tyre-load rise times print 0: said when every configuration's does, and its
/// tyre load is at its peak from the first sample after the step (so both rise thresholds are
/// crossed there), which the series are checked for.
fn tire_load_rise_note(o: &StudyOutput, rows: &[Vec<String>]) -> Option<String> {
    let (_, name, _) = SIGNALS[1];
    let rises: Vec<&String> = rows.iter().filter(|r| r[0] == name).map(|r| &r[2]).collect();
    let zero = |cell: &&String| cell.parse::<f64>().is_ok_and(|x| x == 0.0);
    if rises.is_empty() || !rises.iter().all(zero) {
        return None;
    }
    let at_once = o.series.iter().all(|s| {
        let load = super::data::column(o, s, SIGNALS[1].0).unwrap_or_default();
        let peak = load.iter().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
        peak.is_some_and(|(i, _)| i <= 1)
    });
    at_once.then(|| {
        format!(
            "{name}: a rise time of 0 in every configuration is right for this road. The step lifts the \
             tyre's contact at t = 0 before the wheel can move, so k_t (z_r - z_u) jumps with it to its \
             peak at the first sample, where both rise thresholds are crossed."
        )
    })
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
