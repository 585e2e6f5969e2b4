//! The section of a search with `for_each:`: the optimum and the optimal variables against
//! the swept input, and the table of each value's optimum with what backs it.

use super::search::{col, metric_axis, objectives, series, variables, SearchBacking};
use super::{Context, Shown, ViewType};
use crate::report::data;
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, lower_first, slug};
use crate::report::ReportError;
use crate::results::{StudyOutput, OPTIMA};

/// Per-point optima against the swept input.
#[derive(Debug, Clone, PartialEq)]
pub struct Optima;

impl ViewType for Optima {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        optima(cx.output, cx.report)
    }
}

/// Legend of the designs that meet the constraints, when some values have none that does.
const OPTIMUM_LABEL: &str = "optimum (meets the constraints)";
/// Legend of a value's least violating design, drawn apart from the optima.
const INFEASIBLE_LABEL: &str = "infeasible: least violating design (violation in the table)";

/// What a per-point row is: an optimum, the least violating design of a value where none meets
/// the constraints, or nothing (every candidate at that value failed, so no violation either).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Standing {
    Meets,
    Violates(f64),
    NoResult,
}

impl Standing {
    /// From the row's `feasible` and `violation` cells (a study without them meets them).
    fn of(feasible: Option<&f64>, violation: Option<&f64>) -> Standing {
        match (feasible, violation) {
            (Some(&f), Some(&v)) if f != 1.0 && v.is_finite() => Standing::Violates(v),
            (Some(&f), _) if f != 1.0 => Standing::NoResult,
            _ => Standing::Meets,
        }
    }
}

/// Per-point optima: the optimum and the optimal variables against the swept input.
pub(crate) fn optima(o: &StudyOutput, report: &str) -> Result<Shown, ReportError> {
    let base = slug(&o.name);
    let optima = series(o, OPTIMA)?;
    let swept = o
        .inputs
        .get("for_each")
        .and_then(|v| v.as_object())
        .and_then(|m| m.keys().next().cloned())
        .ok_or_else(|| data::data_err(o, "no for_each"))?;
    let objective =
        objectives(o).first().map(|(m, _)| m.clone()).ok_or_else(|| data::data_err(o, "no objective"))?;
    let p = data::param_info(crate::inputs::leaf(&swept));
    let x: Vec<f64> = col(o, optima, &swept)?.iter().map(|v| v * p.display_scale).collect();
    let (y_axis, scale, decimals) = metric_axis(&objective);
    let y = col(o, optima, &objective)?;
    let vars = variables(o);
    let var_cols: Vec<Vec<f64>> = vars.iter().map(|v| col(o, optima, v)).collect::<Result<_, _>>()?;
    let feasible = col(o, optima, "feasible").unwrap_or_default();
    let violation = col(o, optima, "violation").unwrap_or_default();
    let standing: Vec<Standing> =
        (0..x.len()).map(|i| Standing::of(feasible.get(i), violation.get(i))).collect();
    let at = |which: fn(&Standing) -> bool| -> Vec<String> {
        (0..x.len()).filter(|&i| which(&standing[i])).map(|i| p.show_input(x[i])).collect()
    };
    let (violating, no_result) =
        (at(|s| matches!(s, Standing::Violates(_))), at(|s| *s == Standing::NoResult));
    let all_violate = !x.is_empty() && violating.len() == x.len();
    // Every panel draws the designs that meet the constraints apart from the least violating
    // ones (labelled so); a value with no result at all is not drawn.
    let split = |values: Vec<f64>| -> Vec<Curve> {
        let pick = |keep: fn(&Standing) -> bool| -> Vec<(f64, f64)> {
            (0..x.len()).filter(|&i| keep(&standing[i])).map(|i| (x[i], values[i])).collect()
        };
        if violating.is_empty() {
            return vec![Curve {
                label: String::new(),
                points: pick(|s| *s == Standing::Meets),
                reference: false,
                points_only: false,
                key: None,
            }];
        }
        [
            (OPTIMUM_LABEL, pick(|s| *s == Standing::Meets)),
            (INFEASIBLE_LABEL, pick(|s| matches!(s, Standing::Violates(_)))),
        ]
        .into_iter()
        .filter(|(_, points)| !points.is_empty())
        .map(|(label, points)| Curve { label: label.into(), points, reference: false, points_only: false, key: None })
        .collect()
    };
    let what = if all_violate {
        "Least violating"
    } else if violating.is_empty() {
        "Optimal"
    } else {
        "Best found"
    };
    let mut panels = vec![Panel {
        title: String::new(),
        y_label: format!("{what} {}", lower_first(&y_axis)),
        curves: split(y.iter().map(|v| v * scale).collect()),
        markers: true,
    }];
    for (v, c) in vars.iter().zip(&var_cols) {
        let vp = data::param_info(crate::inputs::leaf(v));
        panels.push(Panel {
            title: String::new(),
            y_label: data::input_axis(o, v),
            curves: split(c.iter().map(|v| v * vp.display_scale).collect()),
            markers: true,
        });
    }
    // Not `<study>-optima`: that is the table's anchor.
    let id = format!("{base}-optima-figure");
    let chart = Chart {
        id: id.clone(),
        x_label: data::input_axis(o, &swept),
        panels,
        layered: false,
        log_axes: false,
        x_ticks: Vec::new(),
    };
    let axis = data::input_axis(o, &swept);
    let mut caption = if all_violate {
        format!(
            "Infeasible: no design meets the constraints at any {axis}; the least violating design found at each, \
             and its {} (not optima)",
            lower_first(&y_axis)
        )
    } else {
        format!("Optimum of {} at each {axis}, and the optimal design", lower_first(&y_axis))
    };
    if !violating.is_empty() && !all_violate {
        caption.push_str(&format!(
            "; infeasible at {axis} = {}: no design there meets the constraints, and the point drawn apart is the least violating design found, not an optimum",
            violating.join(", ")
        ));
    }
    if !no_result.is_empty() {
        caption.push_str(&format!(
            "; no result at {axis} = {}: no candidate there gave a finite value (see the warnings), so nothing is drawn",
            no_result.join(", ")
        ));
    }
    let figures = vec![data::figure(report, &id, "", caption, chart)?];
    // What backs each optimum (the search's own columns; absent from older results).
    let backing = SearchBacking::of(o, optima, &vars);
    let mut header = vec![data::input_axis(o, &swept)];
    header.extend(vars.iter().map(|v| data::input_axis(o, v)));
    header.push(y_axis.clone());
    header.extend(backing.headers());
    let rows: Vec<Vec<String>> = (0..x.len())
        .map(|i| {
            let mut row = vec![p.show_input(x[i])];
            row.extend(vars.iter().zip(&var_cols).enumerate().map(|(k, (v, c))| {
                if standing[i] == Standing::NoResult {
                    // No candidate at this value gave a result: none of them is its design.
                    "-".into()
                } else {
                    backing.variable(k, data::input_display(o, v, c[i]), i)
                }
            }));
            let value = if y[i].is_finite() { fixed(y[i] * scale, decimals) } else { "-".into() };
            // A value with no design that meets the constraints: its least violating one, said so.
            row.push(match standing[i] {
                Standing::Violates(v) => format!("{value} (infeasible: violation {v:.4})"),
                Standing::NoResult => "- (no result: every candidate failed)".into(),
                Standing::Meets => value,
            });
            row.extend(backing.cells(i));
            row
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    let global = o.inputs.get("algorithm").and_then(|a| a.get("global_search"));
    let how = if global.is_some() { "global search" } else { "pattern search" };
    let title = if all_violate {
        format!("The least violating design at each value ({how}): none meets the constraints (infeasible, not optima)")
    } else if violating.is_empty() {
        format!("The optimum at each value ({how})")
    } else {
        format!(
            "The optimum at each value ({how}); infeasible at {axis} = {}: the least violating design found, not an optimum",
            violating.join(", ")
        )
    };
    let mut t = data::table(&format!("{base}-optima"), "", title, &h, rows);
    t.notes.push(match global {
        Some(g) => format!(
            "Each value's optimum by a global search over the box: a Sobol sample of {} designs (a variable \
             whose bounds span more than a decade sampled on a log scale), differential evolution from it, \
             then a Nelder-Mead polish from {} starts (the evolution's best and the best distinct sample \
             points), each stopped when its objective settles to a relative {}. Starts agreed: the polished \
             starts that reached the best value within 1e-4; on its bound: the box, not the design, limits \
             that value.",
            g["population"], g["starts"], g["tolerance"]
        ),
        None => "Each value's optimum by compass search from the best of a 3-level grid over the box; deterministic."
            .into(),
    });
    if let Some(c) = &backing.converged {
        let unconverged: Vec<String> =
            (0..x.len()).filter(|&i| c[i] != 1.0).map(|i| p.show_input(x[i])).collect();
        if !unconverged.is_empty() {
            t.notes.push(format!(
                "Not converged (stopped by the iteration cap; the value is the best found, not an optimum) at {}: {}.",
                data::input_axis(o, &swept),
                unconverged.join(", ")
            ));
        }
    }
    Ok((figures, vec![t]))
}
