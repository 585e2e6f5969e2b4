//! Summary metrics against each flywheel parameter's value, a figure and a table per parameter,
//! and the effect of each in one table.

use crate::report::data::{column, figure, param_axis, param_display, param_info, table};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};
use std::collections::BTreeMap;

/// Summary metrics against each parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterCurves;

impl ViewType for ParameterCurves {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        parameter_curves(cx.output, cx.report)
    }
}

pub(crate) fn parameter_curves(o: &StudyOutput, report: &str) -> Result<Shown, ReportError> {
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
            points_only: false,
            key: None,
        };
        let id = format!("{base}-{}", slug(&s.label));
        let chart = Chart {
            id: id.clone(),
            x_label: param_axis(&s.label),
            layered: false,
            log_axes: false,
            x_ticks: Vec::new(),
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
