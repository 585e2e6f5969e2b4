//! Metrics of every row beside each one's difference in percent from the row of the first
//! configuration at the same varied inputs (the reference).

use crate::report::data::{Table, input_axis, input_display, table};
use crate::report::format::{fixed, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};
use super::summary::metric_columns;

/// These metrics and their differences from the reference configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Differences {
    pub metrics: Vec<String>,
}

impl ViewType for Differences {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let t = cx.tabular()?;
        Ok((vec![], vec![differences_table(cx.output, &t.configs, &t.inputs, &self.metrics)?]))
    }
}

/// `metrics` of every row, each beside its difference in percent from the reference row: the
/// first configuration's row at the same varied inputs.
pub(crate) fn differences_table(
    o: &StudyOutput,
    configs: &[String],
    inputs: &[(&String, Vec<Option<f64>>)],
    metrics: &[String],
) -> Result<Table, ReportError> {
    let (quantities, metric_values) = metric_columns(o, metrics)?;
    let reference_config = configs.first().cloned().unwrap_or_default();
    let at = |row: usize| -> Vec<Option<u64>> {
        inputs.iter().map(|(_, values)| values[row].map(f64::to_bits)).collect()
    };
    let reference_of =
        |row: usize| (0..configs.len()).find(|&r| configs[r] == reference_config && at(r) == at(row));
    let rows = configs
        .iter()
        .enumerate()
        .map(|(row, config)| {
            let mut cells = vec![config.clone()];
            for (path, values) in inputs {
                cells.push(values[row].map_or_else(|| "-".into(), |v| input_display(o, path, v)));
            }
            let reference = reference_of(row);
            for (q, values) in quantities.iter().zip(&metric_values) {
                cells.push(values[row].map_or_else(|| "-".into(), |v| fixed(v * q.scale, q.decimals)));
                cells.push(match (reference, values[row]) {
                    (Some(r), _) if r == row => "Reference".into(),
                    (Some(r), Some(v)) => match values[r] {
                        Some(base) if base != 0.0 => format!("{:+.2}", 100.0 * (v - base) / base.abs()),
                        _ => "-".into(),
                    },
                    _ => "-".into(),
                });
            }
            cells
        })
        .collect();
    let mut header: Vec<String> = vec!["Configuration".into()];
    header.extend(inputs.iter().map(|(p, _)| input_axis(o, p)));
    for q in &quantities {
        header.push(q.axis());
        header.push("Difference (%)".into());
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let caption =
        format!("Each configuration against \"{reference_config}\": summary metrics and differences");
    let mut t = table(&format!("{}-differences", slug(&o.name)), "", caption, &header, rows);
    t.notes.push(format!(
        "Difference (%) = 100 (x - x_ref) / |x_ref|, x_ref the value of \"{reference_config}\"{}.",
        if inputs.is_empty() { "" } else { " at the same varied inputs" }
    ));
    t.notes.push(format!(
        "The same numbers, unrounded: `inerterlab results {}` (CSV, JSON or Parquet).",
        o.name
    ));
    Ok(t)
}
