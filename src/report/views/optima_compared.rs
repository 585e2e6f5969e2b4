//! The per-point optima of a report's searches that sweep the same input for the same one
//! objective, set side by side: a curve per study (three suspension layouts' optimal J1 against
//! static stiffness) and a table of each study's optimum and its difference from the first.
//! Shown once, in the section of the last such study, after each study's own optima.

use super::{Context, Shown, View, ViewType};
use crate::report::data::{column, figure, input_axis, param_info, table};
use crate::report::figures::{Chart, Curve, Panel};
use crate::report::format::{fixed, signed, slug};
use crate::report::ReportError;
use crate::results::{StudyOutput, OPTIMA};

/// The optima of the report's studies that share this one's swept input and objective.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimaCompared;

/// What studies must share to be compared: the swept input's path and the objective's metric.
fn sweep_of(o: &StudyOutput) -> Option<(String, String)> {
    if !o.views.contains(&View::OptimaCompared(OptimaCompared)) || !o.series.iter().any(|s| s.label == OPTIMA) {
        return None;
    }
    let swept = o.inputs.get("for_each")?.as_object()?.keys().next()?.clone();
    let objectives = o.inputs.get("objectives")?.as_array()?;
    let [objective] = &objectives[..] else { return None };
    let (_, metric) = objective.as_str()?.split_once(' ')?;
    Some((swept, metric.to_string()))
}

/// Each title without the words every title of `titles` starts with ("Optimal J1 against
/// static stiffness: "), so a legend names what tells the studies apart.
fn distinct_titles(titles: &[&str]) -> Vec<String> {
    let words: Vec<Vec<&str>> = titles.iter().map(|t| t.split(' ').collect()).collect();
    let shortest = words.iter().map(Vec::len).min().unwrap_or(0);
    let shared = (0..shortest).take_while(|&i| words.iter().all(|w| w[i] == words[0][i])).count();
    words
        .iter()
        .zip(titles)
        .map(|(w, t)| if shared < w.len() { w[shared..].join(" ") } else { t.to_string() })
        .collect()
}

impl ViewType for OptimaCompared {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let Some(sweep) = sweep_of(cx.output) else { return Ok((vec![], vec![])) };
        let members: Vec<&StudyOutput> =
            cx.group.iter().copied().filter(|o| sweep_of(o).as_ref() == Some(&sweep)).collect();
        let last = members.last().is_some_and(|o| std::ptr::eq(*o, cx.output));
        if members.len() < 2 || !last {
            return Ok((vec![], vec![]));
        }
        let (swept, objective) = sweep;
        let q = crate::quantity::metric(&objective).ok_or_else(|| cx.error(format!("unknown metric `{objective}`")))?;
        let p = param_info(crate::inputs::leaf(&swept));
        // Each study's feasible optima as (swept value, objective) in printed units.
        let optima = members
            .iter()
            .map(|o| {
                let s = o.series.iter().find(|s| s.label == OPTIMA).expect("sweep_of checked it");
                let x = column(o, s, &swept)?;
                let y = column(o, s, &objective)?;
                let feasible = column(o, s, "feasible").unwrap_or_else(|_| vec![1.0; x.len()]);
                Ok(x.iter()
                    .zip(&y)
                    .zip(&feasible)
                    .filter(|((_, y), f)| y.is_finite() && **f == 1.0)
                    .map(|((x, y), _)| (x * p.display_scale, y * q.scale))
                    .collect::<Vec<(f64, f64)>>())
            })
            .collect::<Result<Vec<_>, ReportError>>()?;
        let titles: Vec<&str> = members.iter().map(|o| o.title.as_str()).collect();
        let labels = distinct_titles(&titles);
        let axis = input_axis(cx.output, &swept);
        let id = format!("{}-compared", slug(&cx.output.name));
        let curves = labels
            .iter()
            .zip(&optima)
            .map(|(label, points)| Curve { label: label.clone(), points: points.clone(), reference: false, key: None })
            .collect();
        let chart = Chart {
            id: id.clone(),
            x_label: axis.clone(),
            panels: vec![Panel { title: String::new(), y_label: format!("Optimal {}", q.axis()), curves, markers: true }],
            layered: false,
            log_axes: false,
            x_ticks: Vec::new(),
        };
        let caption = format!("Optimal {} against {axis}: the {} studies compared", q.label, members.len());
        let fig = figure(cx.report, &id, "", caption, chart)?;
        // A row per swept value of the first study; each study's optimum and, after the first,
        // its difference from the first in percent.
        let mut header = vec![axis.clone()];
        for (i, label) in labels.iter().enumerate() {
            header.push(format!("{label}: {}", q.axis()));
            if i > 0 {
                header.push(format!("{label}: difference (%)"));
            }
        }
        let rows = optima[0]
            .iter()
            .map(|&(x, first)| {
                let mut row = vec![p.show_input(x)];
                for (i, points) in optima.iter().enumerate() {
                    let y = points.iter().find(|(px, _)| *px == x).map(|&(_, y)| y);
                    row.push(y.map_or_else(|| "-".into(), |y| fixed(y, q.decimals)));
                    if i > 0 {
                        row.push(match y {
                            Some(y) if first != 0.0 => signed(100.0 * (y - first) / first.abs(), 2),
                            _ => "-".into(),
                        });
                    }
                }
                row
            })
            .collect();
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut t = table(&format!("{id}-table"), "", format!("Optimal {} of each study", q.label), &h, rows);
        t.notes.push(format!(
            "Difference (%) = 100 (x - x₁) / |x₁|, x₁ the optimum of \"{}\" at the same {axis}; only values whose optimum meets the constraints.",
            labels[0]
        ));
        Ok((vec![fig], vec![t]))
    }
}

#[cfg(test)]
mod tests {
    use super::distinct_titles;

    #[test]
    fn legends_name_what_tells_studies_apart() {
        let titles = ["Optimal J1 against k: conventional", "Optimal J1 against k: inerter in parallel"];
        assert_eq!(distinct_titles(&titles), ["conventional", "inerter in parallel"]);
        // Titles with nothing in common stay whole; a title that is the shared part stays whole.
        assert_eq!(distinct_titles(&["A b", "C d"]), ["A b", "C d"]);
        assert_eq!(distinct_titles(&["A b", "A b c"]), ["A b", "c"]);
    }
}
