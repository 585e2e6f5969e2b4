//! Metrics against an input (`vary:`'s path or any column of the tidy table): a panel per
//! metric, a curve per configuration and value of the other varied inputs.

use crate::report::data::{data_err, figure, input_axis, input_display, param_info, summary_numbers, Figure};
use crate::chart::{first_seen, Chart, Curve, Key, Panel, PALETTE_COLOURS};
use crate::report::format::slug;
use crate::report::ReportError;
use crate::results::StudyOutput;
use super::{Context, Shown, ViewType};

/// Metrics `y` against the input column `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Against {
    pub x: String,
    pub y: Vec<String>,
    /// The varied inputs whose values the spec labels (`vary: { road.iso8608.roughness: { A:
    /// 1.6e-5, ... } }`): each value's label, shown instead of the number: the x axis ticks
    /// the labels in order of value, evenly spaced, and legends name the label.
    pub labels: Labels,
}

/// Each labelled input's (value, label) pairs, in the spec's order.
pub type Labels = Vec<(String, Vec<(f64, String)>)>;

impl ViewType for Against {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let t = cx.tabular()?;
        let figure = against_figure(cx.output, cx.report, &t.configs, &t.inputs, &self.x, &self.y, &self.labels)?;
        Ok((vec![figure], vec![]))
    }
}

/// The label of `value` of the input at `path`, when the spec labels its values.
fn label_of<'l>(labels: &'l Labels, path: &str, value: f64) -> Option<&'l str> {
    let (_, values) = labels.iter().find(|(p, _)| p == path)?;
    values.iter().find(|(v, _)| *v == value).map(|(_, l)| l.as_str())
}

/// "Passive 6 kg, c = 1500 N s/m": a configuration with the values of the varied inputs
/// other than the figure's x (a labelled value by its label: "Passive 6 kg, class C").
pub(crate) fn curve_label(
    o: &StudyOutput,
    configuration: &str,
    others: &[(&String, Option<f64>)],
    labels: &Labels,
) -> String {
    let mut label = configuration.to_string();
    for (path, value) in others {
        let Some(v) = value else { continue };
        if let Some(named) = label_of(labels, path, *v) {
            label.push_str(&format!(", {named}"));
            continue;
        }
        let unit = o.inputs.get("units").and_then(|u| u.get(path.as_str())).and_then(|u| u.as_str());
        let p = crate::quantity::input_param(path, unit);
        let symbol = if p.symbol.is_empty() { crate::inputs::leaf(path) } else { p.symbol };
        label.push_str(&format!(", {symbol} = {} {}", input_display(o, path, *v), p.display_unit));
    }
    label.trim_end().to_string()
}

/// Metrics `ys` against the input `x`, one panel per metric, one curve per configuration and
/// value of the other varied inputs (rows grouped first seen first).
pub(crate) fn against_figure(
    o: &StudyOutput,
    report: &str,
    configs: &[String],
    inputs: &[(&String, Vec<Option<f64>>)],
    x: &String,
    ys: &[String],
    labels: &Labels,
) -> Result<Figure, ReportError> {
    let input = |path: &String| inputs.iter().find(|(p, _)| *p == path).map_or(&[][..], |(_, v)| &v[..]);
    // A varied input, or any other column of the table.
    let own;
    let xs = match inputs.iter().find(|(p, _)| *p == x) {
        Some((_, v)) => &v[..],
        None => {
            own = summary_numbers(o, x)?;
            &own[..]
        }
    };
    // (label, key, rows) of each curve.
    let mut groups: Vec<(String, Key, Vec<usize>)> = Vec::new();
    for (row, config) in configs.iter().enumerate() {
        if xs.get(row).copied().flatten().is_none() {
            continue;
        }
        let others: Vec<(&String, Option<f64>)> =
            o.varied.iter().filter(|p| *p != x).map(|p| (p, input(p).get(row).copied().flatten())).collect();
        let label = curve_label(o, config, &others, labels);
        match groups.iter_mut().find(|(l, _, _)| *l == label) {
            Some((_, _, rows)) => rows.push(row),
            None => {
                let variant = curve_label(o, "", &others, labels).trim_start_matches(", ").to_string();
                groups.push((label, Key { group: config.clone(), variant }, vec![row]))
            }
        }
    }
    // Several configurations at several values of the other inputs: a colour per configuration
    // and a dash and marker per value, so a colour means one configuration in every figure of
    // the study (as in its time plots and tables), not whichever curve came n-th; also when
    // there are more curves than colours (3 configurations on 5 roads), or colours would repeat.
    let distinct = |f: fn(&Key) -> &str| first_seen(groups.iter().map(|(_, k, _)| f(k))).len();
    let (configurations, values) = (distinct(|k| k.group.as_str()), distinct(|k| k.variant.as_str()));
    let keyed = configurations > 1
        && values > 1
        && (groups.len() > PALETTE_COLOURS || values <= crate::chart::VARIANT_LOOKS);
    // A labelled x is drawn against its labels, evenly spaced in order of value.
    let ticks: Vec<(f64, String)> = labels.iter().find(|(p, _)| p == x).map_or_else(Vec::new, |(_, v)| {
        let mut v = v.clone();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    });
    let x_scale = param_info(crate::inputs::leaf(x)).display_scale;
    let at = |value: f64| match ticks.iter().position(|(v, _)| *v == value) {
        Some(i) => i as f64,
        _ => value * x_scale,
    };
    let mut panels = Vec::new();
    let mut labels = Vec::new();
    for y in ys {
        let q = crate::quantity::metric(y).ok_or_else(|| data_err(o, format!("unknown metric `{y}`")))?;
        let values = summary_numbers(o, y)?;
        let curves = groups
            .iter()
            .map(|(label, key, rows)| {
                let mut points: Vec<(f64, f64)> =
                    rows.iter().filter_map(|&r| Some((at(xs[r]?), values[r]? * q.scale))).collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Curve { label: label.clone(), points, reference: false, points_only: false, key: keyed.then(|| key.clone()) }
            })
            .collect();
        panels.push(Panel { title: String::new(), y_label: q.axis(), curves, markers: true });
        labels.push(q.label.clone());
    }
    let id = format!("{}-{}", slug(&o.name), slug(&format!("{}-{x}", ys.join("-"))));
    let axis = if ticks.is_empty() { input_axis(o, x) } else { labelled_axis(x) };
    let x_ticks = ticks.into_iter().map(|(_, l)| l).collect();
    let chart = Chart { id: id.clone(), x_label: axis.clone(), panels, layered: false, log_axes: false, x_ticks };
    let lower = crate::report::format::lower_first(&axis);
    let caption = match labels.split_last() {
        Some((last, [])) => format!("{last} against {lower}"),
        Some((last, rest)) => format!("{} and {last} against {lower}", rest.join(", ")),
        None => String::new(),
    };
    figure(report, &id, "", caption, chart)
}

/// The axis of a labelled input: its reading name and symbol, without the unit its labels
/// do not show ("Road roughness Gd(n0)").
fn labelled_axis(path: &str) -> String {
    let p = param_info(crate::inputs::leaf(path));
    if p.label.is_empty() {
        crate::inputs::leaf(path).to_string()
    } else {
        format!("{} {}", p.label, p.symbol).trim_end().to_string()
    }
}
