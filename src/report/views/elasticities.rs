//! `View::Elasticities`: each input's elasticity on each output: the outputs of each configuration's
//! base design and each input's elasticity on them, with the inputs that matter most said in
//! words. Read from the tidy table's columns only (`configuration`, `input`, `value`, each
//! output and `<output>.elasticity`), whatever kind made it.

use crate::report::data::{data_err, input_axis, input_display, summary_numbers, summary_strings, table};
use crate::report::format::{fixed, signed, slug};
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};

/// Each row's `<output>.elasticity` for each of `outputs`, beside the row's `input`, its base
/// `value` and the outputs' base values.
#[derive(Debug, Clone, PartialEq)]
pub struct Elasticities {
    pub outputs: Vec<String>,
    /// How far apart the one-sided elasticities may be, relative to the larger and absolutely,
    /// for their mean to be given (the study's test of them, said in the table's note).
    pub one_sided: (f64, f64),
}

impl ViewType for Elasticities {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        elasticities(cx.output, &self.outputs, self.one_sided)
    }
}


/// An elasticity smaller than this in size is not called a response: a 1 % change of the
/// input moves the output less than 0.01 %, which the sentence (two decimals) would print as
/// 0.00, and which solver noise can reach.
pub const RESPONSE_RESOLUTION: f64 = 0.01;

/// Decimals of an elasticity, in the table and in the sentences that quote it.
const ELASTICITY_DECIMALS: usize = 3;

pub(crate) fn elasticities(o: &StudyOutput, outputs: &[String], one_sided: (f64, f64)) -> Result<Shown, ReportError> {
    let quantities = outputs
        .iter()
        .map(|name| {
            crate::quantity::metric(name).ok_or_else(|| data_err(o, format!("unknown metric `{name}`")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let configs = summary_strings(o, "configuration")?;
    let inputs = summary_strings(o, "input")?;
    let values = summary_numbers(o, "value")?;
    let base: Vec<Vec<Option<f64>>> =
        outputs.iter().map(|n| summary_numbers(o, n)).collect::<Result<_, _>>()?;
    let e: Vec<Vec<Option<f64>>> =
        outputs.iter().map(|n| summary_numbers(o, &format!("{n}.elasticity"))).collect::<Result<_, _>>()?;
    // The one-sided elasticities, for the cells where they disagree (no central value).
    let sided = |side: &str| -> Result<Vec<Vec<Option<f64>>>, ReportError> {
        outputs.iter().map(|n| summary_numbers(o, &format!("{n}.elasticity_{side}"))).collect()
    };
    let (below, above) = (sided("below")?, sided("above")?);
    let step = summary_numbers(o, "step")?.into_iter().flatten().next().unwrap_or(f64::NAN);

    // The base design's outputs, a row per configuration (its first row of the table).
    let mut seen: Vec<(&String, usize)> = Vec::new();
    for (row, c) in configs.iter().enumerate() {
        if !seen.iter().any(|(s, _)| *s == c) {
            seen.push((c, row));
        }
    }
    let mut header: Vec<String> = vec!["Configuration".into()];
    header.extend(quantities.iter().map(|q| q.axis()));
    let rows = seen
        .iter()
        .map(|(c, row)| {
            let mut cells = vec![c.to_string()];
            for (q, column) in quantities.iter().zip(&base) {
                cells.push(column[*row].map_or_else(|| "-".into(), |v| fixed(v * q.scale, q.decimals)));
            }
            cells
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let base_table =
        table(&format!("{}-base", slug(&o.name)), "", "The base design's outputs", &header_refs, rows);

    let mut header: Vec<String> = vec!["Configuration".into(), "Input".into(), "Base value".into()];
    header.extend(quantities.iter().map(|q| format!("E, {}", q.label)));
    let mut disagree = false;
    let rows = (0..configs.len())
        .map(|row| {
            let mut cells = vec![
                configs[row].clone(),
                input_axis(o, &inputs[row]),
                values[row].map_or_else(|| "-".into(), |v| input_display(o, &inputs[row], v)),
            ];
            for (o, column) in e.iter().enumerate() {
                cells.push(match (column[row], below[o][row], above[o][row]) {
                    (Some(v), ..) => signed(v, ELASTICITY_DECIMALS),
                    (None, Some(lo), Some(hi)) => {
                        disagree = true;
                        format!("disagree: {} below, {} above", signed(lo, ELASTICITY_DECIMALS), signed(hi, ELASTICITY_DECIMALS))
                    }
                    _ => "-".into(),
                });
            }
            cells
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let caption = "Elasticity of each output with respect to each input, E = (x / y) ∂y/∂x";
    let mut t = table(&format!("{}-elasticities", slug(&o.name)), "", caption, &header_refs, rows);
    t.notes.push(format!(
        "A 1 % rise in the input moves the output by about E %. Central differences at x (1 ± {}): \
         E = (y(x (1 + h)) - y(x (1 - h))) / (2 h y(x)), each a simulation of its own. \
         \"-\": the output is zero at the base, where a relative change is not defined.",
        crate::format::format_value(step)
    ));
    if disagree {
        t.notes.push(format!(
            "\"disagree\": the one-sided elasticities, (y(x) - y(x (1 - h))) / (h y(x)) below and \
             (y(x (1 + h)) - y(x)) / (h y(x)) above, differ by more than {} % of the larger (plus {}): \
             solver noise, a kink at the base design or a step too large for the output's curvature, \
             so their mean is no derivative and none is given.",
            crate::format::format_value(one_sided.0 * 100.0),
            crate::format::format_value(one_sided.1)
        ));
    }
    t.notes.extend(responds_most(o, &seen, &configs, &inputs, &quantities, &e, &below, &above));
    t.notes.push(format!(
        "The same numbers, unrounded: `inerterlab results {}` (CSV, JSON or Parquet).",
        o.name
    ));
    Ok((vec![], vec![base_table, t]))
}

/// The notes saying which input each output responds to most, per configuration: only from an
/// elasticity of at least [`RESPONSE_RESOLUTION`], and saying how many inputs were left out
/// and why (their one-sided differences disagree, or the output is zero at the base).
#[allow(clippy::too_many_arguments)]
fn responds_most(
    o: &StudyOutput,
    seen: &[(&String, usize)],
    configs: &[String],
    inputs: &[String],
    quantities: &[crate::quantity::Quantity],
    e: &[Vec<Option<f64>>],
    below: &[Vec<Option<f64>>],
    above: &[Vec<Option<f64>>],
) -> Vec<String> {
    let mut notes = Vec::new();
    for (c, _) in seen {
        let rows: Vec<usize> = (0..configs.len()).filter(|&r| configs[r] == **c).collect();
        let (mut strongest, mut flat, mut none) = (Vec::new(), Vec::new(), Vec::new());
        for (k, (q, column)) in quantities.iter().zip(e).enumerate() {
            let defined: Vec<(usize, f64)> = rows.iter().filter_map(|&r| Some((r, column[r]?))).collect();
            let disagree = rows
                .iter()
                .filter(|&&r| column[r].is_none() && below[k][r].is_some() && above[k][r].is_some())
                .count();
            let undefined = rows.len() - defined.len() - disagree;
            let mut why = Vec::new();
            if disagree > 0 {
                why.push(format!("{disagree} whose one-sided differences disagree"));
            }
            if undefined > 0 {
                why.push(format!("{undefined} without one (\"-\")"));
            }
            let left =
                format!("{} of {} inputs left out: {}", disagree + undefined, rows.len(), why.join(", "));
            let left = if why.is_empty() { String::new() } else { left };
            let paren = if left.is_empty() { String::new() } else { format!(" ({left})") };
            match defined.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) {
                None => none.push(format!("{} ({})", q.label, why.join(", "))),
                Some(&(_, v)) if v.abs() < RESPONSE_RESOLUTION => flat.push(format!("{}{paren}", q.label)),
                Some(&(row, v)) => {
                    let input = input_axis(o, &inputs[row]);
                    let name = input.split(" (").next().unwrap_or(&input);
                    let mut chars = name.chars();
                    let name: String =
                        chars.next().map(|f| f.to_lowercase().chain(chars).collect()).unwrap_or_default();
                    let left = if left.is_empty() { left } else { format!("; {left}") };
                    strongest.push(format!("{} to {name} ({}{left})", q.label, signed(v, ELASTICITY_DECIMALS)));
                }
            }
        }
        if !strongest.is_empty() {
            notes.push(format!("\"{c}\" responds most: {}.", strongest.join("; ")));
        }
        if !flat.is_empty() {
            notes.push(format!(
                "\"{c}\": no input moves these measurably: {}. Every elasticity defined for them is under {} in \
                 size (a 1 % change of the input moving the output less than {} %), which is not called a response.",
                flat.join("; "),
                crate::format::format_value(RESPONSE_RESOLUTION),
                crate::format::format_value(RESPONSE_RESOLUTION)
            ));
        }
        if !none.is_empty() {
            notes.push(format!("\"{c}\": no input has an elasticity of {}.", none.join("; ")));
        }
    }
    notes
}
