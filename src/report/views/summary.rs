//! Every row of the tidy table: its configuration, each varied input, then the metrics.

use crate::report::data::{Table, data_err, input_axis, input_display, summary_numbers, table};
use crate::report::format::{fixed, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};

/// Every row of the table: its configuration, each varied input, then these metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub metrics: Vec<String>,
}

impl ViewType for Summary {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let t = cx.tabular()?;
        Ok((vec![], vec![summary_table(cx.output, &t.configs, &t.inputs, &self.metrics)?]))
    }
}

/// Each of `metrics` with its printing and its column of the tidy table.
pub(crate) type MetricColumns = (Vec<crate::quantity::Quantity>, Vec<Vec<Option<f64>>>);

pub(crate) fn metric_columns(o: &StudyOutput, metrics: &[String]) -> Result<MetricColumns, ReportError> {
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
pub(crate) fn summary_table(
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
                cells.push(values[row].map_or_else(|| "-".into(), |v| input_display(o, path, v)));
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
