//! Time plots of named configurations, their transient measures and RMS values (the form of
//! the paper's Figs 8-9 and Tables 5-6, with its columns when a `paper:` block gives them).

use crate::report::data::{Table, data_err, metric_settings, number, summary_numbers, table};
use crate::report::format::{fixed, input, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};
use super::time_plots::time_figures;
use crate::model::metrics::SignalMetrics;
use serde_json::Value;

/// Time plots, transient and RMS measures of named configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse;

impl ViewType for StepResponse {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        step_response(cx.output, cx.report, cx.paper_numbering)
    }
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

pub(crate) fn paper_cell(v: Option<&Value>, scale: f64, decimals: usize) -> String {
    number(v).map_or_else(|| "-".into(), |x| fixed(x * scale, decimals))
}

/// Named configurations' time plots and road, then their transient and RMS tables.
pub(crate) fn step_response(o: &StudyOutput, report: &str, paper_numbering: bool) -> Result<Shown, ReportError> {
    let mut figures = time_figures(o, report, o.figure.filter(|_| paper_numbering))?;
    figures.extend(super::road::road_figures(o, report)?);
    Ok((figures, transient_and_rms_tables(o, paper_numbering)?))
}

/// Whether a road (the resolved `road` input; none is the paper's step) makes a transient
/// that rise time, overshoot and settling time measure: a step or a bump.
pub(crate) fn has_transient(road: Option<&Value>) -> bool {
    road.is_none_or(|r| r.get("step").is_some() || r.get("bump").is_some())
}

/// Table 5 (transient measures) and Table 6 (RMS and improvements) of named configurations,
/// with the paper's columns when the spec's `paper:` block has them.
pub(crate) fn transient_and_rms_tables(o: &StudyOutput, paper_numbering: bool) -> Result<Vec<Table>, ReportError> {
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
    // Metrics fit the road: rise, overshoot and settling measure a transient, which a step or
    // a bump has and a sweep or a random road does not (its RMS, weighted RMS, VDV and crest
    // factor are in Table 6 and the ride table).
    let mut tables = if has_transient(o.inputs.get("road")) { vec![table5, table6] } else { vec![table6] };
    tables.extend(super::ride_comfort::ride_table(o)?);
    Ok(tables)
}

#[cfg(test)]
mod tests {
    use super::has_transient;
    use serde_json::json;

    #[test]
    fn transient_measures_only_on_a_step_or_a_bump() {
        assert!(has_transient(None));
        assert!(has_transient(Some(&json!({ "step": { "height": 0.1 } }))));
        assert!(has_transient(Some(&json!({ "speed": 10, "bump": { "height": 0.05 } }))));
        assert!(!has_transient(Some(&json!({ "sweep": { "amplitude": 0.005 } }))));
        assert!(!has_transient(Some(&json!({ "speed": 20, "iso8608": { "class": "C" } }))));
    }
}
