//! A comparison's per-point optima side by side (`configurations:` of an optimisation, or
//! several objectives at each `for_each` value; `study::optimisation::comparison`): for each
//! objective, one figure of every configuration's optimum against the swept input and, with
//! `compare_to`, each one's improvement over the reference (as Smith & Wang 2004 draw J1 and J3
//! against static stiffness for their layouts), and a table of them; then each configuration's
//! own optima, as a study of it alone shows them ([`super::optima::optima`]). Read from the
//! study's own tidy table: its `configuration`, `objective` and `<objective>.improvement`
//! columns.

use super::{Context, Shown, View, ViewType};
use crate::report::data::{data_err, figure, input_axis, param_info, summary_strings, table};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, signed, slug};
use crate::report::ReportError;
use crate::results::{improvement_column, Series, StudyOutput, OBJECTIVE, OPTIMA};
use polars::prelude::{BooleanChunked, DataFrame, NewChunkedArray};
use serde_json::Value;

/// Every configuration's optima against the swept input, per objective.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimaCompared;

/// The rows of `frame` of one configuration and objective.
fn rows_of(frame: &DataFrame, labels: &[String], objectives: &[String], label: &str, metric: &str) -> DataFrame {
    let keep: Vec<bool> = labels.iter().zip(objectives).map(|(l, m)| l == label && m == metric).collect();
    let mask = BooleanChunked::from_slice("keep".into(), &keep);
    frame.filter(&mask).unwrap_or_else(|_| frame.clear())
}

impl ViewType for OptimaCompared {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let o = cx.output;
        let Some(configurations) = o.inputs.get("configurations").and_then(Value::as_object) else {
            return Ok((vec![], vec![]));
        };
        let swept = o
            .inputs
            .get("for_each")
            .and_then(Value::as_object)
            .and_then(|m| m.keys().next().cloned())
            .ok_or_else(|| cx.error("a comparison without `for_each`"))?;
        let optima = o.series.iter().find(|s| s.label == OPTIMA).ok_or_else(|| cx.error("no optima"))?;
        let labels = summary_strings(o, "configuration")?;
        let objectives = summary_strings(o, OBJECTIVE)?;
        // Spec order: the table's, objective by objective and configuration by configuration.
        let mut order: Vec<String> = Vec::new();
        for l in &labels {
            if !order.contains(l) {
                order.push(l.clone());
            }
        }
        let reference = o.inputs.get("compare_to").and_then(Value::as_str);
        let listed: Vec<(String, bool)> = o
            .inputs
            .get("objectives")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_str).filter_map(|t| t.split_once(' ')))
            .into_iter()
            .flatten()
            .map(|(sense, m)| (m.to_string(), sense == "maximise"))
            .collect();
        let p = param_info(crate::inputs::leaf(&swept));
        let axis = input_axis(o, &swept);
        let base = slug(&o.name);
        let (mut figures, mut tables) = (Vec::new(), Vec::new());
        for (metric, _) in &listed {
            let q = crate::quantity::metric(metric).ok_or_else(|| cx.error(format!("unknown metric `{metric}`")))?;
            let part = |label: &str| rows_of(&optima.frame, &labels, &objectives, label, metric);
            let read = |frame: &DataFrame, name: &str| crate::results::column(frame, name).map_err(|e| cx.error(e));
            // Each configuration's optima that meet the constraints, and its improvements,
            // as (swept value, value) in printed units.
            let mut curves = Vec::new();
            let mut gains = Vec::new();
            for label in &order {
                let rows = part(label);
                let x = read(&rows, &swept)?;
                let y = read(&rows, metric)?;
                let feasible = read(&rows, "feasible")?;
                let points = |values: &[f64]| -> Vec<(f64, f64)> {
                    x.iter()
                        .zip(values)
                        .zip(&feasible)
                        .filter(|((_, v), f)| v.is_finite() && **f == 1.0)
                        .map(|((x, v), _)| (x * p.display_scale, *v))
                        .collect()
                };
                curves.push((label.clone(), points(&y.iter().map(|v| v * q.scale).collect::<Vec<_>>())));
                if reference.is_some_and(|r| r != label) {
                    gains.push((label.clone(), points(&read(&rows, &improvement_column(metric))?)));
                }
            }
            let id = format!("{base}-{}-compared", slug(metric));
            let curve = |(label, points): &(String, Vec<(f64, f64)>)| Curve {
                label: label.clone(),
                points: points.clone(),
                reference: false,
                points_only: false,
                key: None,
            };
            let mut panels = vec![Panel {
                title: String::new(),
                y_label: format!("Optimal {}", q.axis()),
                curves: curves.iter().map(curve).collect(),
                markers: true,
            }];
            if let Some(r) = reference {
                panels.push(Panel {
                    title: String::new(),
                    y_label: format!("Improvement in {} over {r} (%)", q.label),
                    curves: gains.iter().map(curve).collect(),
                    markers: true,
                });
            }
            let chart = Chart { id: id.clone(), x_label: axis.clone(), panels, layered: false, log_axes: false, x_ticks: Vec::new() };
            let caption = match reference {
                Some(r) => format!(
                    "Optimal {} of each configuration against {axis}, and each one's improvement over {r}'s optimum",
                    q.label
                ),
                None => format!("Optimal {} of each configuration against {axis}", q.label),
            };
            figures.push(figure(cx.report, &id, "", caption, chart)?);
            // A row per swept value: each configuration's optimum, then each one's improvement.
            let mut header = vec![axis.clone()];
            header.extend(order.iter().map(|l| format!("{l}: {}", q.axis())));
            header.extend(gains.iter().map(|(l, _)| format!("{l}: improvement (%)")));
            let xs: Vec<f64> = read(&part(&order[0]), &swept)?.iter().map(|x| x * p.display_scale).collect();
            let cell = |points: &[(f64, f64)], x: f64, show: &dyn Fn(f64) -> String| {
                points.iter().find(|(px, _)| *px == x).map_or_else(|| "-".to_string(), |&(_, v)| show(v))
            };
            let rows = xs
                .iter()
                .map(|&x| {
                    let mut row = vec![p.show_input(x)];
                    row.extend(curves.iter().map(|(_, pts)| cell(pts, x, &|v| fixed(v, q.decimals))));
                    row.extend(gains.iter().map(|(_, pts)| cell(pts, x, &|v| signed(v, 2))));
                    row
                })
                .collect();
            let h: Vec<&str> = header.iter().map(String::as_str).collect();
            let mut t = table(&format!("{id}-table"), "", format!("Optimal {} of each configuration", q.label), &h, rows);
            if let Some(r) = reference {
                t.notes.push(format!(
                    "Improvement (%) = 100 (J_ref - J) / J_ref, J_ref the optimum of {r} at the same {axis} (positive: better than {r}); only values whose optima meet the constraints."
                ));
            }
            tables.push(t);
            // Each configuration's optima and optimal design, as a study of it alone shows them.
            for label in &order {
                let own = part_output(o, configurations, label, metric, part(label));
                let (f, t) = super::optima::optima(&own, cx.report)?;
                figures.extend(f.into_iter().map(|mut f| {
                    f.caption = format!("{label}: {}", f.caption);
                    f
                }));
                tables.extend(t.into_iter().map(|mut t| {
                    t.caption = format!("{label}: {}", t.caption);
                    t
                }));
            }
        }
        if listed.is_empty() {
            return Err(data_err(o, "a comparison without objectives"));
        }
        Ok((figures, tables))
    }
}

/// The optima of configuration `label` for objective `metric` as a study of that one
/// configuration and objective would give them: its rows, its variables, its objective.
fn part_output(
    o: &StudyOutput,
    configurations: &serde_json::Map<String, Value>,
    label: &str,
    metric: &str,
    rows: DataFrame,
) -> StudyOutput {
    let mut inputs = o.inputs.clone();
    let own: Vec<&str> = configurations
        .get(label)
        .and_then(|c| c.get("variables"))
        .and_then(Value::as_array)
        .map(|v| v.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    if let Some(v) = inputs.get_mut("variables").and_then(Value::as_object_mut) {
        v.retain(|path, _| own.contains(&path.as_str()));
    }
    let sense = o
        .inputs
        .get("objectives")
        .and_then(Value::as_array)
        .and_then(|a| a.iter().filter_map(Value::as_str).find(|t| t.ends_with(&format!(" {metric}"))))
        .unwrap_or("minimise")
        .split(' ')
        .next()
        .unwrap_or("minimise")
        .to_string();
    inputs["objectives"] = vec![Value::from(format!("{sense} {metric}"))].into();
    if let Some(algorithm) = configurations.get(label).and_then(|c| c.get("algorithm")) {
        inputs["algorithm"] = algorithm.clone();
    }
    let series = Series {
        label: OPTIMA.to_string(),
        configuration: label.to_string(),
        parameters: Default::default(),
        keys: Vec::new(),
        warnings: Vec::new(),
        frame: rows.clone(),
        source: None,
    };
    StudyOutput {
        name: format!("{}-{}-{}", o.name, slug(label), slug(metric)),
        inputs,
        series: vec![series],
        summary: rows,
        views: vec![View::OptimaCompared(OptimaCompared)],
        ..o.clone()
    }
}
