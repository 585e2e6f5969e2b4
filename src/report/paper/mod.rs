//! The paper add-on: what the paper report adds to the generic one for the specs with a
//! `paper:` block or a paper figure number (mdBook's preprocessors are the model). It places
//! the studies in the paper's order and numbering (Tables 2-4, Figs 2-9, Tables 5-6), and adds
//! the section that sets every number the paper states beside ours, with explanations
//! (`explain`). It reads only the pipeline's outputs: every simulation it needs is a planned,
//! cached task (`study::paper`), and the studies' own sections come from the generic
//! interpreter of views (`data::study_section`).

mod explain;

use super::data::{
    design_rows, preset_title, provenance, study_section, table, ReportData, StudySection, Table,
};
use super::format::{fixed, signed, slug};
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
        if matches!(o.views.first(), Some(View::InertanceCurves(_))) && o.figure.is_some() {
            flywheel.push(study_section(o, group, name, true)?);
            sweeps.push(*o);
        } else if matches!(o.views.first(), Some(View::ParameterCurves(_))) && suspension.is_none() {
            suspension = Some(study_section(o, group, name, true)?);
        } else if matches!(o.views.first(), Some(View::StepResponse(_)))
            && step_response.is_none()
            && o.paper.get("table6").is_some()
        {
            step_response = Some(study_section(o, group, name, true)?);
            step = Some(*o);
        } else {
            studies.push(study_section(o, group, name, false)?);
        }
    }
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

/// Signed deviation text "+1.23 %", or "-" when the paper value is zero.
pub(crate) fn deviation_text(ours: f64, paper: f64) -> (String, bool) {
    match super::format::deviation_percent(ours, paper) {
        Some(d) => (format!("{} %", signed(d, 2)), d.abs() > super::format::EXPLAIN_ABOVE_PERCENT),
        None => ("-".into(), ours != paper),
    }
}
