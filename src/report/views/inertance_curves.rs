//! Inertance against rotational speed, a curve per flywheel design, and each design's range;
//! with any reference curves beside them (dashed, black), as an add-on gives them.

use super::{Context, Shown, ViewType};
use crate::model::flywheel::FlywheelDesign;
use crate::report::data::{column, data_err, figure, points, table};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, slug};
use crate::report::ReportError;
use crate::results::{Series, StudyOutput};
use serde_json::Value;

/// Inertance against rotational speed, a curve per flywheel design.
#[derive(Debug, Clone, PartialEq)]
pub struct InertanceCurves {
    /// What the base design (the series that varies nothing) is called, as its preset names it.
    pub base: String,
}

impl ViewType for InertanceCurves {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        inertance_curves(cx.output, cx.report, &self.base, |_| Vec::new())
    }
}

/// The figure (id: the study's slug) and the range table (`<id>-summary`). `references` gives
/// the reference curves to draw beside the designs, from the speeds the sweep spans.
pub(crate) fn inertance_curves(
    o: &StudyOutput,
    report: &str,
    base: &str,
    references: impl FnOnce((f64, f64)) -> Vec<Curve>,
) -> Result<Shown, ReportError> {
    let mut curves = Vec::new();
    let mut rows = Vec::new();
    let mut omega_span = (f64::INFINITY, f64::NEG_INFINITY);
    // e_max of each series' slider stop (`SliderStop`), for the table's note.
    let mut stops = std::collections::BTreeSet::new();
    for s in &o.series {
        // A series varying nothing is the base design, which the pipeline labels by its preset's
        // key (or `flywheel`).
        let preset = o.inputs.get("flywheel_preset").and_then(Value::as_str);
        let is_base = s.parameters.is_empty() && (Some(s.label.as_str()) == preset || s.label == "flywheel");
        let label = if s.label.is_empty() || is_base { base.to_string() } else { s.label.clone() };
        let curve = points(o, s, "omega", "inertance", 1.0, 1.0)?;
        for (w, _) in &curve {
            omega_span = (omega_span.0.min(*w), omega_span.1.max(*w));
        }
        curves.push(Curve { label: label.clone(), points: curve, reference: false, points_only: false, key: None });
        let b = column(o, s, "inertance")?;
        let b_min = b.iter().copied().fold(f64::INFINITY, f64::min);
        let b_max = b.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let design = series_design(o, s)?;
        stops.insert(design.slider_stop.formula());
        rows.push(vec![label, fixed(b_min, 2), fixed(b_max, 2), fixed(design.stop_speed(), 2)]);
    }
    curves.extend(references(omega_span));
    let id = slug(&o.name);
    let chart = Chart {
        id: id.clone(),
        x_label: "Rotational speed ω (rad/s)".into(),
        layered: false,
        log_axes: false,
        x_ticks: Vec::new(),
        panels: vec![Panel { title: String::new(), y_label: "Inertance b (kg)".into(), curves, markers: false }],
    };
    let fig = figure(report, &id, "", o.title.clone(), chart)?;
    let header = ["Design", "b, lowest (kg)", "b, highest (kg)", "Sliders at stop from ω (rad/s)"];
    let mut summary = table(&format!("{id}-summary"), "", format!("{}: inertance range", o.title), &header, rows);
    let stops: Vec<&str> = stops.into_iter().collect();
    summary.notes.push(format!(
        "Lowest and highest b are taken over the sweep; the stop speed solves m ω² (r₀ + e_max) = k e_max \
         (the slider's centrifugal force against its spring at the stop, e = {}).",
        stops.join(" or ")
    ));
    Ok((vec![fig], vec![summary]))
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
