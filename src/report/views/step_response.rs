//! Time plots of named configurations, their transient measures and RMS values: each
//! configuration's rise time, overshoot and settling time of the two signals a designer weighs
//! (body acceleration and dynamic tyre load), on a road with a transient, and their RMS values
//! with the improvement over the first configuration.

use super::time_plots::time_figures;
use super::{Context, Shown, ViewType};
use crate::model::metrics::SignalMetrics;
use crate::quantity::{metric, Quantity};
use crate::report::data::{data_err, metric_settings, summary_numbers, table, Table};
use crate::report::format::{fixed, input, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use serde_json::Value;

/// Time plots, transient and RMS measures of named configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse;

impl ViewType for StepResponse {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let o = cx.output;
        let mut figures = time_figures(o, cx.report)?;
        figures.extend(super::road::road_figures(o, cx.report)?);
        Ok((figures, transient_and_rms_tables(o)?))
    }
}

/// The two signals measured, with their reading names and SI units.
pub(crate) const SIGNALS: [(&str, &str, &str); 2] =
    [("body_acceleration", "Body acceleration", "m/s²"), ("dynamic_tire_load", "Dynamic tire load", "N")];

/// Metrics of both signals of every configuration, in series order.
/// Read from the study's tidy table, where the pipeline measured them once (row i is series i).
pub(crate) fn signal_metrics(o: &StudyOutput) -> Result<Vec<(String, [SignalMetrics; 2])>, ReportError> {
    // Each signal's five columns (`quantity::METRICS` order), read once: [signal][metric][row].
    let columns = SIGNALS
        .iter()
        .map(|(signal, _, _)| {
            crate::quantity::METRICS
                .iter()
                .map(|m| summary_numbers(o, &format!("{signal}.{m}")))
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let measure = |si: usize, row: usize| -> Result<SignalMetrics, ReportError> {
        let get = |m: usize| {
            columns[si][m]
                .get(row)
                .copied()
                .flatten()
                .ok_or_else(|| data_err(o, format!("summary: no `{}` metrics in row {row}", SIGNALS[si].0)))
        };
        Ok(SignalMetrics {
            rms: get(0)?,
            peak: get(1)?,
            rise_time: get(2)?,
            settling_time: get(3)?,
            overshoot: get(4)?,
        })
    };
    o.series.iter().enumerate().map(|(row, s)| Ok((s.label.clone(), [measure(0, row)?, measure(1, row)?]))).collect()
}

/// Whether a road (the resolved `road` input; none is a step) makes a transient that rise
/// time, overshoot and settling time measure: a step or a bump.
pub(crate) fn has_transient(road: Option<&Value>) -> bool {
    road.is_none_or(|r| r.get("step").is_some() || r.get("bump").is_some())
}

/// `signal.measure` printed at its quantity's precision.
fn printed(signal: &str, measure: &str, si_value: f64) -> String {
    let q: Option<Quantity> = metric(&format!("{signal}.{measure}"));
    q.map_or_else(|| input(si_value), |q| fixed(si_value * q.scale, q.decimals))
}

/// The transient measures (on a road with a transient) and the RMS values with each
/// configuration's improvement over the first, then the ride table.
fn transient_and_rms_tables(o: &StudyOutput) -> Result<Vec<Table>, ReportError> {
    let base = slug(&o.name);
    let metrics = signal_metrics(o)?;
    let settings = metric_settings(o)?;
    let mut rows5 = Vec::new();
    for (si, (signal, name, _)) in SIGNALS.iter().enumerate() {
        for (label, m) in &metrics {
            rows5.push(vec![
                name.to_string(),
                label.clone(),
                printed(signal, "rise_time", m[si].rise_time),
                printed(signal, "overshoot", m[si].overshoot),
                printed(signal, "settling_time", m[si].settling_time),
            ]);
        }
    }
    let header5 = ["Signal", "Configuration", "Rise time (ms)", "Overshoot (%)", "Settling time (s)"];
    let mut transient =
        table(&format!("{base}-transient"), "", "Rise time, overshoot and settling time", &header5, rows5);
    transient.notes.push(format!(
        "Rise time from {} % to {} % of the peak; settling band {} % of the peak (see the glossary).",
        input(settings.rise_low * 100.0),
        input(settings.rise_high * 100.0),
        input(settings.settling_band * 100.0)
    ));
    let reference = metrics.first().map(|(l, m)| (l.clone(), [m[0].rms, m[1].rms]));
    let rows6 = metrics
        .iter()
        .enumerate()
        .map(|(i, (label, m))| {
            let mut row = vec![label.clone()];
            for (si, (signal, _, _)) in SIGNALS.iter().enumerate() {
                row.push(printed(signal, "rms", m[si].rms));
                row.push(match &reference {
                    _ if i == 0 => "Reference".to_string(),
                    Some((_, r)) => fixed(100.0 * (r[si] - m[si].rms) / r[si], 2),
                    None => "-".into(),
                });
            }
            row
        })
        .collect();
    let header6 = ["Configuration", "RMS BA (m/s²)", "Improvement in BA (%)", "RMS DTL (N)", "Improvement in DTL (%)"];
    let mut rms =
        table(&format!("{base}-rms"), "", "RMS body acceleration (BA) and dynamic tire load (DTL)", &header6, rows6);
    if let Some((label, _)) = &reference {
        rms.notes.push(format!("Improvements are relative to \"{label}\"."));
    }
    // Metrics fit the road: rise, overshoot and settling measure a transient, which a step or
    // a bump has and a sweep or a random road does not (its RMS, weighted RMS, VDV and crest
    // factor are in the RMS and ride tables).
    let mut tables = if has_transient(o.inputs.get("road")) { vec![transient, rms] } else { vec![rms] };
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
