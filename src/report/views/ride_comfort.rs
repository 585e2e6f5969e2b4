//! Ride comfort (ISO 2631-1) and road holding of every run, on roads that call for them.

use crate::report::format::{input, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};

/// Ride comfort and road holding of every run.
#[derive(Debug, Clone, PartialEq)]
pub struct RideComfort;

impl ViewType for RideComfort {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        Ok((vec![], ride_table(cx.output)?))
    }
}

/// Ride comfort and road holding of every run (ISO 2631-1 weighted RMS with its Annex C band,
/// VDV, crest factor, tyre-load ratio), for studies on any road but a step.
pub(crate) fn ride_table(o: &StudyOutput) -> Result<Vec<crate::report::data::Table>, ReportError> {
    use crate::report::data::{input_axis, input_display, summary_numbers, summary_strings, table};
    use crate::report::format::fixed;
    if o.inputs.get("road").is_none_or(|r| r.get("step").is_some()) {
        return Ok(Vec::new());
    }
    let configs = summary_strings(o, "configuration")?;
    let inputs: Vec<(&String, Vec<Option<f64>>)> =
        o.varied.iter().map(|p| Ok((p, super::varied_numbers(o, p)?))).collect::<Result<_, ReportError>>()?;
    let quantities: Vec<crate::quantity::Quantity> =
        crate::quantity::RIDE_METRICS.iter().filter_map(|n| crate::quantity::metric(n)).collect();
    let values: Vec<Vec<Option<f64>>> =
        crate::quantity::RIDE_METRICS.iter().map(|n| summary_numbers(o, n)).collect::<Result<_, _>>()?;
    let rows = configs
        .iter()
        .enumerate()
        .map(|(row, config)| {
            let mut cells = vec![config.clone()];
            for (path, v) in &inputs {
                cells.push(v[row].map_or_else(|| "-".into(), |x| input_display(o, path, x)));
            }
            for (i, (q, v)) in quantities.iter().zip(&values).enumerate() {
                cells.push(v[row].map_or_else(|| "-".into(), |x| fixed(x * q.scale, q.decimals)));
                if i == 0 {
                    cells.push(v[row].map_or_else(|| "-".into(), crate::model::comfort::comfort_band));
                }
            }
            cells
        })
        .collect();
    let mut header: Vec<String> = vec!["Configuration".into()];
    header.extend(inputs.iter().map(|(p, _)| input_axis(o, p)));
    for (i, q) in quantities.iter().enumerate() {
        header.push(q.axis());
        if i == 0 {
            header.push("ISO 2631-1 comfort (Annex C)".into());
        }
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let window = o.inputs["metrics"]["window"]
        .as_array()
        .map(|w| {
            let at = |i: usize| w.get(i).and_then(|v| v.as_f64()).map_or("?".into(), input);
            format!(" over t = {} to {} s", at(0), at(1))
        })
        .unwrap_or_default();
    let mut t = table(
        &format!("{}-ride", slug(&o.name)),
        "",
        format!("Ride comfort and road holding{window}"),
        &header,
        rows,
    );
    t.notes.push(
        "Weighted RMS: the body acceleration through ISO 2631-1's Wk weighting (exact discretisation of Annex A's filter). Comfort: Annex C's likely reactions, below 0.315 m/s² not uncomfortable, 0.315-0.63 a little, 0.5-1 fairly, 0.8-1.6 uncomfortable, 1.25-2.5 very, above 2 extremely uncomfortable (the bands overlap). Tyre-load ratio: RMS dynamic tyre load over the static load (m_s + m_u) g."
            .into(),
    );
    // A missing crest factor is the 0/0 of a signal that never moves (`quantity::defined`).
    let crest = crate::quantity::RIDE_METRICS.iter().position(|n| *n == "body_acceleration.crest_factor");
    if crest.is_some_and(|i| values[i].iter().any(Option::is_none)) {
        t.notes.push(
            "Crest factor \"-\": the weighted body acceleration is zero throughout, so its peak over its RMS is not defined."
                .into(),
        );
    }
    Ok(vec![t])
}
