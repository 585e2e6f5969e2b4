//! Inertance against rotational speed, a curve per flywheel design, and its range; with the
//! curve a `paper:` block states beside it.

use crate::report::data::{column, figure, number, points, preset_title, series_design, table};
use crate::report::figures::{Chart, Curve, Panel};
use crate::report::format::{fixed, input, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};
use serde_json::Value;

/// Inertance against rotational speed, a curve per flywheel design.
#[derive(Debug, Clone, PartialEq)]
pub struct InertanceCurves;

impl ViewType for InertanceCurves {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        inertance_curves(cx.output, cx.report, cx.paper_numbering)
    }
}

// ---------------------------------------------------------------- inertance sweep

/// "Table 2 flywheel" for a study's base flywheel, from its preset name.
pub(crate) fn design_name(o: &StudyOutput) -> String {
    match o.inputs.get("flywheel_preset").and_then(Value::as_str) {
        Some(p) => format!("{} flywheel", preset_title(p)),
        None => "Flywheel".into(),
    }
}

/// Paper value for one series: a number (applies when the study has one series) or a map by label.
pub(crate) fn paper_for(o: &StudyOutput, key: &str, label: &str) -> Option<f64> {
    match o.paper.get(key)? {
        Value::Object(map) => number(map.get(label)),
        v if o.series.len() == 1 => v.as_f64(),
        _ => None,
    }
}

pub(crate) fn inertance_curves(o: &StudyOutput, report: &str, paper_numbering: bool) -> Result<Shown, ReportError> {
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
