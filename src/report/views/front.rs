//! The section of an optimisation study: the Pareto front with the dominated cloud faded
//! (pairwise panels for three or more objectives), the hypervolume per generation, the table of
//! the front, the step responses of the front's extremes and knee beside the paper's Table 4
//! design and its passive optimum, and a paragraph saying what the front shows. With
//! `for_each:`, the optimum against the swept input instead. Plain data in, as `data.rs`.

use crate::report::data::{self, Figure, StudySection};
use crate::report::figures::{Chart, Curve, Panel};
use crate::report::format::{fixed, lower_first, slug};
use crate::report::ReportError;
use crate::optimise::hypervolume::{common_scale, first_at};
use crate::results::{Series, StudyOutput};
use crate::results::{ALL_EVALUATIONS, HYPERVOLUME, LINEAR_REFERENCE, OPTIMA, PARETO_SET};
use plotters::prelude::*;
use super::{Context, Shown, ViewType};

/// A search's result: its Pareto front (or per-point optima), convergence and the responses
/// of its designs.
#[derive(Debug, Clone, PartialEq)]
pub struct Front;

impl ViewType for Front {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        front(cx.output, cx.report)
    }
}


/// A column of a study series' frame, nulls as NaN.
fn col(o: &StudyOutput, s: &Series, name: &str) -> Result<Vec<f64>, ReportError> {
    let c = s.frame.column(name).map_err(|e| data::data_err(o, format!("{}: {e}", s.label)))?;
    let c = c.f64().map_err(|e| data::data_err(o, format!("{}: {e}", s.label)))?;
    Ok(c.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn series<'o>(o: &'o StudyOutput, label: &str) -> Result<&'o Series, ReportError> {
    o.series
        .iter()
        .find(|s| s.label == label)
        .ok_or_else(|| data::data_err(o, format!("no `{label}` series")))
}

/// The objectives as (metric, maximised) from the resolved inputs.
fn objectives(o: &StudyOutput) -> Vec<(String, bool)> {
    let list = o.inputs.get("objectives").and_then(|v| v.as_array()).cloned().unwrap_or_default();
    list.iter()
        .filter_map(|v| v.as_str())
        .filter_map(|t| t.split_once(' '))
        .map(|(sense, m)| (m.to_string(), sense == "maximise"))
        .collect()
}

/// The designs an NSGA-II search started from (`inputs.convergence.seeded`).
fn seeded(o: &StudyOutput) -> Vec<String> {
    let list =
        o.inputs.pointer("/convergence/seeded").and_then(|v| v.as_array()).cloned().unwrap_or_default();
    list.iter().filter_map(|v| v.as_str().map(String::from)).collect()
}

/// Whether an NSGA-II front stopped growing before its generation cap; a study that does not
/// say (run before the stop existed) counts as not converged.
fn converged(o: &StudyOutput) -> bool {
    o.inputs.pointer("/convergence/converged").and_then(|v| v.as_bool()).unwrap_or(false)
}

fn variables(o: &StudyOutput) -> Vec<String> {
    o.inputs
        .get("variables")
        .and_then(|v| v.as_object())
        .map_or_else(Vec::new, |m| m.keys().cloned().collect())
}

/// A metric's axis label and factor from SI to its printed unit.
fn metric_axis(name: &str) -> (String, f64, usize) {
    crate::quantity::metric(name).map_or((name.to_string(), 1.0, 4), |q| (q.axis(), q.scale, q.decimals))
}

/// The points in drawing order, without those that fall in the cell of an earlier one on a
/// grid of two pixels of a `size` image spanning `xr` x `yr` (the plot area is a little
/// smaller, so a cell is under two of its pixels): a dot of radius 5 all but hides such a
/// point. A 100,000-evaluation optimisation drew 100,000 dots, a 9.5 MB figure.
fn one_per_cell<'a>(
    points: impl Iterator<Item = &'a (f64, f64)>,
    xr: &std::ops::Range<f64>,
    yr: &std::ops::Range<f64>,
    size: (u32, u32),
) -> Vec<(f64, f64)> {
    let cell = |v: f64, r: &std::ops::Range<f64>, pixels: u32| {
        ((v - r.start) / (r.end - r.start) * f64::from(pixels) / 2.0).floor() as i64
    };
    let mut seen = std::collections::HashSet::new();
    points.filter(|p| seen.insert((cell(p.0, xr, size.0), cell(p.1, yr, size.1)))).copied().collect()
}

/// Scatter of two objectives: every feasible evaluation faded, the infeasible ones fainter
/// still, the front drawn as joined points, and labelled reference designs as black marks.
#[allow(clippy::too_many_arguments)]
fn front_svg(
    id: &str,
    x_label: &str,
    y_label: &str,
    cloud: &[(f64, f64)],
    infeasible: &[(f64, f64)],
    front: &[(f64, f64)],
    references: &[(String, (f64, f64))],
) -> Result<String, ReportError> {
    let err = |e: &dyn std::fmt::Display| ReportError::Plot { figure: id.to_string(), reason: e.to_string() };
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    // The axes frame the front and the references, and the feasible designs near them (within
    // the front's own extent on every side): a far design, feasible or not, would squash the
    // front into a corner (a flywheel front at 2.5 m/s² drawn on axes to 20 m/s²).
    let core: Vec<(f64, f64)> =
        front.iter().chain(references.iter().map(|r| &r.1)).filter(finite).copied().collect();
    let (lo, hi) = core
        .iter()
        .fold(((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY)), |(lo, hi), q| {
            ((lo.0.min(q.0), lo.1.min(q.1)), (hi.0.max(q.0), hi.1.max(q.1)))
        });
    let (w, h) = (hi.0 - lo.0, hi.1 - lo.1);
    let near = |p: &&(f64, f64)| {
        core.is_empty() || (p.0 >= lo.0 - w && p.0 <= hi.0 + w && p.1 >= lo.1 - h && p.1 <= hi.1 + h)
    };
    let framed: Vec<(f64, f64)> =
        core.iter().chain(cloud.iter().filter(finite).filter(near)).copied().collect();
    if framed.is_empty() {
        return Err(err(&"no feasible design to draw"));
    }
    let span = |v: Vec<f64>| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
        let pad = if hi > lo { 0.05 * (hi - lo) } else { lo.abs().max(1e-9) * 0.05 };
        (lo - pad)..(hi + pad)
    };
    let xr = span(framed.iter().map(|p| p.0).collect());
    let yr = span(framed.iter().map(|p| p.1).collect());
    let inside = |p: &&(f64, f64)| finite(p) && xr.contains(&p.0) && yr.contains(&p.1);
    const SIZE: (u32, u32) = (1720, 1000);
    let cloud = one_per_cell(cloud.iter().filter(inside), &xr, &yr, SIZE);
    let infeasible = one_per_cell(infeasible.iter().filter(inside), &xr, &yr, SIZE);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .margin(24)
            .margin_right(48)
            .x_label_area_size(104)
            .y_label_area_size(168)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 30))
            .axis_desc_style(("sans-serif", 34))
            .light_line_style(RGBColor(244, 244, 244))
            .bold_line_style(RGBColor(220, 220, 220))
            .draw()
            .map_err(|e| err(&e))?;
        let faint = RGBColor(200, 200, 200);
        chart
            .draw_series(infeasible.iter().map(|&p| Cross::new(p, 5, faint.stroke_width(2))))
            .map_err(|e| err(&e))?
            .label("Infeasible (a constraint fails)")
            .legend(move |(x, y)| Cross::new((x + 14, y), 6, faint.stroke_width(2)));
        let cloud_colour = RGBColor(150, 170, 190);
        chart
            .draw_series(cloud.iter().map(|&p| Circle::new(p, 5, cloud_colour.mix(0.45).filled())))
            .map_err(|e| err(&e))?
            .label("Feasible, dominated")
            .legend(move |(x, y)| Circle::new((x + 14, y), 7, cloud_colour.mix(0.45).filled()));
        let blue = RGBColor(0, 114, 178);
        let mut sorted: Vec<(f64, f64)> = front.iter().filter(finite).copied().collect();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart.draw_series(LineSeries::new(sorted.clone(), blue.stroke_width(3))).map_err(|e| err(&e))?;
        chart
            .draw_series(sorted.iter().map(|&p| Circle::new(p, 8, blue.filled())))
            .map_err(|e| err(&e))?
            .label("Pareto front")
            .legend(move |(x, y)| Circle::new((x + 14, y), 8, blue.filled()));
        let marks = [RGBColor(213, 94, 0), RGBColor(0, 158, 115), RGBColor(204, 121, 167), RGBColor(0, 0, 0)];
        for (i, (label, p)) in references.iter().enumerate() {
            let c = marks[i % marks.len()];
            chart
                .draw_series([TriangleMarker::new(*p, 14, c.filled())])
                .map_err(|e| err(&e))?
                .label(label.as_str())
                .legend(move |(x, y)| TriangleMarker::new((x + 14, y), 10, c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 28))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    // Drawn at 2 units a pixel, as the line charts are.
    Ok(svg.replacen("<svg width=\"1720\" height=\"1000\" ", "<svg width=\"860\" height=\"500\" ", 1))
}

fn plain_figure(report: &str, id: &str, caption: String, svg: String, notes: Vec<String>) -> Figure {
    Figure {
        id: id.to_string(),
        number: String::new(),
        caption,
        file: format!("{report}/{id}.svg"),
        svg,
        notes,
    }
}

/// The objectives of one designed simulation, from its time series (the same summary the
/// evaluations computed: `quantity::summary`).
fn objectives_of(o: &StudyOutput, s: &Series, metrics: &[String]) -> Result<Vec<f64>, ReportError> {
    let vehicle =
        o.inputs.get("vehicle").cloned().map(serde_json::from_value::<crate::model::quarter_car::Vehicle>);
    let static_load = vehicle.and_then(Result::ok).map_or(f64::NAN, |v| v.static_tire_load());
    let row = s
        .summary(static_load, &Default::default())
        .map_err(|e| data::data_err(o, format!("{}: {e}", s.label)))?;
    let names = crate::quantity::metric_names();
    Ok(metrics.iter().map(|m| names.iter().position(|n| n == m).map_or(f64::NAN, |i| row[i])).collect())
}

/// What backs a one-objective search's answer, from its own columns (absent from older
/// results): whether each variable sits on its bound, how many polished starts agreed, and
/// whether it converged. One reading for the per-point optima and the single optimum.
struct SearchBacking {
    on_bound: Vec<Option<Vec<f64>>>,
    starts: Option<Vec<f64>>,
    agreed: Option<Vec<f64>>,
    converged: Option<Vec<f64>>,
}

impl SearchBacking {
    fn of(o: &StudyOutput, s: &Series, vars: &[String]) -> SearchBacking {
        let backing = |name: &str| col(o, s, name).ok();
        SearchBacking {
            on_bound: vars.iter().map(|v| backing(&format!("{v}.on_bound"))).collect(),
            starts: backing("starts"),
            agreed: backing("starts_agreed"),
            converged: backing("converged"),
        }
    }

    /// Variable `k`'s value `shown` in row `i`, "(on its bound)" where the box decides it.
    fn variable(&self, k: usize, shown: String, i: usize) -> String {
        if self.on_bound[k].as_ref().is_some_and(|b| b[i] == 1.0) {
            format!("{shown} (on its bound)")
        } else {
            shown
        }
    }

    fn headers(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.agreed.is_some() && self.starts.is_some() {
            out.push("Starts agreed".into());
        }
        if self.converged.is_some() {
            out.push("Converged".into());
        }
        out
    }

    /// Row `i`'s cells under [`Self::headers`]: "3 of 4", "yes".
    fn cells(&self, i: usize) -> Vec<String> {
        let mut out = Vec::new();
        if let (Some(a), Some(s)) = (&self.agreed, &self.starts) {
            out.push(format!("{:.0} of {:.0}", a[i], s[i]));
        }
        if let Some(c) = &self.converged {
            out.push(if c[i] == 1.0 { "yes" } else { "no" }.into());
        }
        out
    }
}

/// A front's convergence: the hypervolume of its feasible front per generation, and whether
/// the search stopped converged or at its cap.
fn hypervolume_figure(o: &StudyOutput, report: &str, base: &str, hv: &Series) -> Result<Figure, ReportError> {
    let gens = col(o, hv, "generation")?;
    let hvs = col(o, hv, "hypervolume")?;
    let hv_id = format!("{base}-hypervolume");
    let chart = Chart {
        id: hv_id.clone(),
        x_label: "Generation".into(),
        panels: vec![Panel {
            title: String::new(),
            y_label: "Hypervolume (normalised)".into(),
            curves: vec![Curve {
                label: String::new(),
                points: gens.iter().copied().zip(hvs.iter().copied()).collect(),
                reference: false,
                key: None,
            }],
            markers: gens.len() <= 30,
        }],
        layered: false,
        log_axes: false,
    };
    let mut fig = plain_figure(
        report,
        &hv_id,
        "Convergence: hypervolume of the feasible front per generation".into(),
        chart.to_svg()?,
        Vec::new(),
    );
    fig.notes.push("Each objective scaled to [0, 1] over every feasible evaluation of the run (0 the best seen); reference point 1.1 in each.".into());
    if let Some(c) = o.inputs.get("convergence") {
        let run = c.get("generations").and_then(|v| v.as_u64()).unwrap_or(0);
        let cap = c.get("generation_cap").and_then(|v| v.as_u64()).unwrap_or(0);
        let gain = c.get("hypervolume_gain").and_then(|v| v.as_f64());
        let window = o.inputs.pointer("/algorithm/nsga2/window").and_then(|v| v.as_u64()).unwrap_or(0);
        let gained = gain
            .map_or_else(|| "no feasible front to measure".to_string(), |g| format!("{:.3} %", 100.0 * g));
        fig.notes.push(if converged(o) {
            format!("Converged: the search stopped at generation {run} of at most {cap}, its front's hypervolume having gained {gained} over the last {window} generations (each pair of fronts on their own common scale).")
        } else if gain.is_some() {
            format!("Not converged: the search reached its cap of {cap} generations with its front's hypervolume still gaining ({gained} over the last {window} generations).")
        } else if run < window {
            // The stop's measure needs a front `window` generations back: none was made yet.
            format!("Not converged: the cap of {cap} generations came before a full window of {window} generations could be measured, so whether the front still grows is not known.")
        } else {
            format!("Not converged: the search reached its cap of {cap} generations with no feasible front {window} generations back to measure its gain against.")
        });
    }
    Ok(fig)
}

/// An optimisation's result (`View::Front`): the Pareto front, or the per-point optima.
pub fn front(o: &StudyOutput, report: &str) -> Result<Shown, ReportError> {
    if o.series.iter().any(|s| s.label == OPTIMA) {
        return optima(o, report);
    }
    let base = slug(&o.name);
    let objs = objectives(o);
    let metric_names: Vec<String> = objs.iter().map(|(m, _)| m.clone()).collect();
    let front = series(o, PARETO_SET)?;
    let all = series(o, ALL_EVALUATIONS)?;
    let hv = series(o, HYPERVOLUME)?;
    let feasible = col(o, all, "feasible")?;
    // Feasibility is a column only where a design fails it; convergence is said above the section.
    let front_feasible = col(o, front, "feasible").unwrap_or_default();
    let none_feasible = !front_feasible.is_empty() && front_feasible.iter().all(|&f| f != 1.0);
    let some_infeasible = front_feasible.iter().any(|&f| f != 1.0);
    let mut figures = Vec::new();
    let designs: Vec<&Series> = o.series.iter().filter(|s| s.frame.column("time").is_ok()).collect();
    let reference_objectives: Vec<(String, Vec<f64>)> = designs
        .iter()
        .filter(|s| !s.label.starts_with("Front"))
        .map(|s| Ok((s.label.clone(), objectives_of(o, s, &metric_names)?)))
        .collect::<Result<Vec<_>, ReportError>>()?
        .into_iter()
        // A reference is placed by its simulation's metrics: none for the linear model's
        // objectives (h2.*, random.*), which a time response does not give; those come from
        // the reference's own linear evaluation, where it is linear.
        .filter(|(_, v)| v.iter().all(|x| x.is_finite()))
        .chain(o.series.iter().filter_map(|s| {
            let label = s.label.strip_suffix(LINEAR_REFERENCE)?;
            let values: Option<Vec<f64>> =
                metric_names.iter().map(|m| col(o, s, m).ok()?.first().copied()).collect();
            Some((label.to_string(), values?))
        }))
        .collect();
    let front_values: Vec<Vec<f64>> =
        metric_names.iter().map(|m| col(o, front, m)).collect::<Result<_, _>>()?;
    let all_values: Vec<Vec<f64>> = metric_names.iter().map(|m| col(o, all, m)).collect::<Result<_, _>>()?;
    for a in 0..metric_names.len() {
        for b in a + 1..metric_names.len() {
            let (xa, sa, _) = metric_axis(&metric_names[a]);
            let (yb, sb, _) = metric_axis(&metric_names[b]);
            let point = |vals: &[Vec<f64>], i: usize| (vals[a][i] * sa, vals[b][i] * sb);
            let cloud: Vec<(f64, f64)> =
                (0..feasible.len()).filter(|&i| feasible[i] == 1.0).map(|i| point(&all_values, i)).collect();
            let infeasible: Vec<(f64, f64)> =
                (0..feasible.len()).filter(|&i| feasible[i] != 1.0).map(|i| point(&all_values, i)).collect();
            let pts: Vec<(f64, f64)> = (0..front_values[0].len()).map(|i| point(&front_values, i)).collect();
            let refs: Vec<(String, (f64, f64))> =
                reference_objectives.iter().map(|(l, v)| (l.clone(), (v[a] * sa, v[b] * sb))).collect();
            let id = format!("{base}-front-{}", a * metric_names.len() + b);
            let svg = front_svg(&id, &xa, &yb, &cloud, &infeasible, &pts, &refs)?;
            let caption = if none_feasible {
                format!("Infeasible: no design meets the constraints; the least violating designs, {} against {} (not a Pareto front)", yb, xa)
            } else {
                format!("Pareto front: {} against {}", yb, xa)
            };
            let notes = vec![format!(
                "{} evaluations: {} feasible, {} infeasible (not all inside the axes; one dot is drawn for all that fall within two pixels); {} designs on the front.",
                feasible.len(),
                cloud.len(),
                infeasible.len(),
                pts.len()
            )];
            figures.push(plain_figure(report, &id, caption, svg, notes));
        }
    }
    // One objective (a global or pattern search without `for_each`): its answer is one design,
    // so there is no front, nor a hypervolume to converge.
    let one_objective = metric_names.len() < 2;
    if !one_objective {
        figures.push(hypervolume_figure(o, report, &base, hv)?);
    }
    // Step responses of the extremes and the knee, beside the paper's designs.
    if !designs.is_empty() {
        for (signal, y_label) in [
            ("body_acceleration", "Body acceleration z̈_s (m/s²)"),
            ("dynamic_tire_load", "Dynamic tire load (N)"),
        ] {
            let curves = designs
                .iter()
                .map(|s| {
                    let t = col(o, s, "time")?;
                    let y = col(o, s, signal)?;
                    Ok(Curve {
                        label: s.label.clone(),
                        points: t.into_iter().zip(y).filter(|(t, _)| *t <= 1.5).collect(),
                        reference: !s.label.starts_with("Front"),
                        key: None,
                    })
                })
                .collect::<Result<Vec<_>, ReportError>>()?;
            let id = format!("{base}-step-{}", slug(signal));
            let chart = Chart {
                id: id.clone(),
                x_label: "Time t (s)".into(),
                panels: vec![Panel {
                    title: "First 1.5 s".into(),
                    y_label: y_label.into(),
                    curves,
                    markers: false,
                }],
                layered: true,
                log_axes: false,
            };
            let on_step = o.inputs.get("road").is_some_and(|r| r.get("step").is_some());
            let what = if on_step { "Step responses" } else { "Responses on the study's road" };
            let caption = format!("{what} of the front's extremes and knee (dashed: the paper's Table 4 design and passive optimum): {}", y_label);
            figures.push(plain_figure(report, &id, caption, chart.to_svg()?, Vec::new()));
        }
    }
    // The table of the front.
    let vars = variables(o);
    let mut header: Vec<String> = vars.iter().map(|v| data::input_axis(o, v)).collect();
    let mut extra: Vec<String> = Vec::new();
    for name in front.frame.get_column_names() {
        let name = name.as_str();
        // A one-objective search's own columns (its starts, and whether each value sits on
        // its bound) are said in words beside the values below, as for per-point optima.
        let search_columns = name == "starts" || name == "starts_agreed" || name.ends_with(".on_bound");
        let bookkeeping = name == "converged"
            || search_columns
            || (!some_infeasible && (name == "feasible" || name == "violation"));
        if name != "study" && name != "configuration" && !vars.iter().any(|v| v == name) && !bookkeeping {
            extra.push(name.to_string());
        }
    }
    header.extend(extra.iter().map(|m| match m.as_str() {
        "flywheel.buildable" => "Buildable".to_string(),
        "feasible" => "Meets the constraints".to_string(),
        "violation" => "Constraint violation".to_string(),
        _ => metric_axis(m).0,
    }));
    let var_cols: Vec<Vec<f64>> = vars.iter().map(|v| col(o, front, v)).collect::<Result<_, _>>()?;
    let extra_cols: Vec<Vec<f64>> = extra.iter().map(|m| col(o, front, m)).collect::<Result<_, _>>()?;
    let backing = SearchBacking::of(o, front, &vars);
    if one_objective {
        header.extend(backing.headers());
    }
    let rows: Vec<Vec<String>> = (0..front.frame.height())
        .map(|i| {
            let mut row: Vec<String> = vars
                .iter()
                .zip(&var_cols)
                .enumerate()
                .map(|(k, (v, c))| backing.variable(k, data::input_display(v, c[i]), i))
                .collect();
            for (m, c) in extra.iter().zip(&extra_cols) {
                row.push(if m == "flywheel.buildable" || m == "feasible" {
                    (if c[i] == 1.0 { "yes" } else { "no" }).to_string()
                } else if m == "violation" {
                    if c[i].is_finite() {
                        format!("{:.4}", c[i])
                    } else {
                        "-".into()
                    }
                } else {
                    let (_, scale, decimals) = metric_axis(m);
                    if c[i].is_finite() {
                        fixed(c[i] * scale, decimals)
                    } else {
                        "-".into()
                    }
                });
            }
            if one_objective {
                row.extend(backing.cells(i));
            }
            row
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let front_table = data::table(
        &format!("{base}-front"),
        "",
        match (none_feasible, one_objective) {
            (true, false) => format!("Infeasible: no design meets the constraints; the {} least violating, sorted by the first objective (not a Pareto set)", rows.len()),
            (false, false) => format!("The Pareto set: {} designs, sorted by the first objective", rows.len()),
            (true, true) => "Infeasible: no design meets the constraints; the least violating design the search found (not an optimum)".to_string(),
            (false, true) if backing.converged.as_ref().is_some_and(|c| c.iter().any(|&c| c != 1.0)) => {
                "Not converged: the best design the search found before its cap, not shown to be an optimum"
                    .to_string()
            }
            (false, true) => "The optimum: the best design the search found, converged".to_string(),
        },
        &header_refs,
        rows,
    );
    let mut tables = vec![front_table];
    // The references' objectives, and the words.
    let mut ref_rows = Vec::new();
    for (label, v) in &reference_objectives {
        let mut row = vec![label.clone()];
        for (m, x) in metric_names.iter().zip(v) {
            let (_, scale, decimals) = metric_axis(m);
            row.push(fixed(x * scale, decimals));
        }
        ref_rows.push(row);
    }
    let mut words = Vec::new();
    if let (Some(first), true) = (front_values.first(), metric_names.len() >= 2) {
        let n = first.len();
        let (m0, m1) = (&metric_names[0], &metric_names[1]);
        let (a0, s0, d0) = metric_axis(m0);
        let (a1, s1, d1) = metric_axis(m1);
        let range =
            |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
        let (lo0, hi0) = range(&front_values[0]);
        let (lo1, hi1) = range(&front_values[1]);
        words.push(format!(
            "The front holds {n} designs. Along it, {a0} runs from {} to {} while {a1} runs from {} to {}: improving one costs the other, which is the trade-off a designer chooses on.",
            fixed(lo0 * s0, d0), fixed(hi0 * s0, d0), fixed(lo1 * s1, d1), fixed(hi1 * s1, d1)
        ));
        for (label, v) in &reference_objectives {
            let beating = (0..n)
                .filter(|&i| {
                    (0..metric_names.len()).all(|k| {
                        let (mine, theirs) = (front_values[k][i], v[k]);
                        if objs[k].1 {
                            mine >= theirs
                        } else {
                            mine <= theirs
                        }
                    })
                })
                .count();
            // Front designs the reference dominates (no worse in every objective, better in one).
            let as_minimised = |k: usize, x: f64| minimised(objs[k].1, x);
            let dominated = (0..n)
                .filter(|&i| {
                    let mine: Vec<f64> =
                        (0..metric_names.len()).map(|k| as_minimised(k, front_values[k][i])).collect();
                    let theirs: Vec<f64> = (0..metric_names.len()).map(|k| as_minimised(k, v[k])).collect();
                    crate::optimise::dominates(&theirs, &mine)
                })
                .count();
            let seeded = seeded(o).iter().any(|s| s == label);
            let at = format!(
                "({} {}, {} {})",
                fixed(v[0] * s0, d0),
                crate::quantity::metric(m0).map_or("", |q| q.unit),
                fixed(v[1] * s1, d1),
                crate::quantity::metric(m1).map_or("", |q| q.unit),
            );
            if dominated > 0 {
                words.push(format!(
                    "Search failure: the {label} {at} dominates {dominated} of the {n} front designs{}. A design that another beats in every objective is not Pareto-optimal, so these {dominated} show where the search fell short, not what the model can do.",
                    if seeded { ", though the search started from it" } else { " (it is not a point of this study's variables, so the box may also exclude it)" }
                ));
            } else {
                words.push(format!(
                    "{beating} of the {n} front designs are at least as good as the {label} {at} in every objective{}.",
                    if beating == 0 { ": none improves on it in both, and none is dominated by it" } else { "" }
                ));
            }
        }
    }
    if !ref_rows.is_empty() {
        let mut h = vec!["Design".to_string()];
        h.extend(metric_names.iter().map(|m| metric_axis(m).0));
        let h: Vec<&str> = h.iter().map(String::as_str).collect();
        let mut t = data::table(
            &format!("{base}-references"),
            "",
            "Reference designs, same vehicle and road",
            &h,
            ref_rows,
        );
        t.notes.extend(words);
        tables.push(t);
    }
    Ok((figures, tables))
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
                key: None,
            }];
        }
        [
            (OPTIMUM_LABEL, pick(|s| *s == Standing::Meets)),
            (INFEASIBLE_LABEL, pick(|s| matches!(s, Standing::Violates(_)))),
        ]
        .into_iter()
        .filter(|(_, points)| !points.is_empty())
        .map(|(label, points)| Curve { label: label.into(), points, reference: false, key: None })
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
    let id = format!("{base}-optima");
    let chart = Chart {
        id: id.clone(),
        x_label: data::input_axis(o, &swept),
        panels,
        layered: false,
        log_axes: false,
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
    let figures = vec![plain_figure(report, &id, caption, chart.to_svg()?, Vec::new())];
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
                    backing.variable(k, data::input_display(v, c[i]), i)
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

/// The fronts of a report's NSGA-II studies that share their objectives, vehicle, road and
/// record, set side by side: one figure of every front, and a table of each front's reach, its
/// hypervolume on one common scale, and its first objective where all fronts reach the same
/// second objective (interpolated linearly between neighbouring front designs). The first study
/// of a group (in report order) is the baseline the others are measured against.
pub fn comparisons(group: &[&StudyOutput], report: &str) -> Result<Vec<StudySection>, ReportError> {
    let mut groups: Vec<(String, Vec<&StudyOutput>)> = Vec::new();
    for o in group.iter().copied() {
        let fronted = o.series.iter().any(|s| s.label == PARETO_SET);
        if !fronted || objectives(o).len() != 2 {
            continue;
        }
        let what = ["objectives", "vehicle", "road", "duration", "metrics"]
            .map(|k| o.inputs.get(k).map_or_else(String::new, |v| v.to_string()));
        let key = what.join("|");
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(o),
            None => groups.push((key, vec![o])),
        }
    }
    let mut out = Vec::new();
    for (i, (_, members)) in groups.iter().filter(|(_, m)| m.len() >= 2).enumerate() {
        out.push(comparison(members, report, i + 1)?);
    }
    Ok(out)
}

/// An objective's value as minimised (a maximised one negated); its own inverse.
fn minimised(maximise: bool, v: f64) -> f64 {
    if maximise {
        -v
    } else {
        v
    }
}

/// One front as (first objective, second objective), both [`minimised`], sorted by the second.
fn front_points(o: &StudyOutput) -> Result<Vec<(f64, f64)>, ReportError> {
    let objs = objectives(o);
    let front = series(o, PARETO_SET)?;
    let (a, b) = (col(o, front, &objs[0].0)?, col(o, front, &objs[1].0)?);
    let mut points: Vec<(f64, f64)> = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (minimised(objs[0].1, *x), minimised(objs[1].1, *y)))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    points.sort_by(|p, q| p.1.total_cmp(&q.1));
    Ok(points)
}

fn comparison(members: &[&StudyOutput], report: &str, number: usize) -> Result<StudySection, ReportError> {
    let objs = objectives(members[0]);
    let (a0, s0, d0) = metric_axis(&objs[0].0);
    let (a1, s1, d1) = metric_axis(&objs[1].0);
    let unit = |k: usize| crate::quantity::metric(&objs[k].0).map_or("", |q| q.unit);
    // Plain names for sentences and column heads that print the unit beside the value.
    let name = |k: usize| crate::quantity::metric(&objs[k].0).map_or_else(|| objs[k].0.clone(), |q| q.label);
    let (n0, n1) = (name(0), name(1));
    let fronts: Vec<Vec<(f64, f64)>> = members.iter().map(|o| front_points(o)).collect::<Result<_, _>>()?;
    // Printed in the objectives' own sense again.
    let shown = |k: usize, v: f64| {
        let (scale, decimals) = if k == 0 { (s0, d0) } else { (s1, d1) };
        fixed(minimised(objs[k].1, v) * scale, decimals)
    };
    let hypervolumes = common_scale(&fronts);
    // Where every front reaches the same second objective: its quartiles and middle.
    let reach_lo = fronts.iter().filter_map(|f| f.first().map(|p| p.1)).fold(f64::NEG_INFINITY, f64::max);
    let reach_hi = fronts.iter().filter_map(|f| f.last().map(|p| p.1)).fold(f64::INFINITY, f64::min);
    let levels: Vec<f64> = if reach_lo < reach_hi {
        [0.25, 0.5, 0.75].iter().map(|t| reach_lo + t * (reach_hi - reach_lo)).collect()
    } else {
        Vec::new()
    };
    let baseline = &fronts[0];
    let change = |v: f64, base: f64| format!("{:+.1} %", 100.0 * (v - base) / base.abs());
    // Verdicts only between fronts that converged: a front still growing at its cap says
    // nothing about its model yet.
    let done: Vec<bool> = members.iter().map(|o| converged(o)).collect();
    let mut warnings = Vec::new();
    let unfinished: Vec<&str> =
        members.iter().zip(&done).filter(|(_, d)| !**d).map(|(o, _)| o.name.as_str()).collect();
    if !unfinished.is_empty() {
        warnings.push(format!(
            "Not converged: {}. A front still growing at its generation cap is drawn and tabled, but no verdict is printed for or against it.",
            unfinished.join(", ")
        ));
    }
    // Every feasible design each study evaluated, as minimised objectives.
    let evaluated: Vec<Vec<Vec<f64>>> = members
        .iter()
        .map(|o| {
            let all = series(o, ALL_EVALUATIONS)?;
            let feasible = col(o, all, "feasible")?;
            let (a, b) = (col(o, all, &objs[0].0)?, col(o, all, &objs[1].0)?);
            Ok((0..feasible.len())
                .filter(|&i| feasible[i] == 1.0 && a[i].is_finite() && b[i].is_finite())
                .map(|i| vec![minimised(objs[0].1, a[i]), minimised(objs[1].1, b[i])])
                .collect())
        })
        .collect::<Result<_, ReportError>>()?;
    for (j, (o, f)) in members.iter().zip(&fronts).enumerate() {
        let mut parts = Vec::new();
        for (i, other) in members.iter().enumerate().filter(|&(i, _)| i != j) {
            // Each dominated member's largest relative shortfall in one objective.
            let shortfalls: Vec<f64> = f
                .iter()
                .filter_map(|p| {
                    let p = [p.0, p.1];
                    evaluated[i]
                        .iter()
                        .filter(|q| crate::optimise::dominates(q, &p))
                        .map(|q| (0..2).map(|k| (p[k] - q[k]) / p[k].abs()).fold(0.0, f64::max))
                        .reduce(f64::max)
                })
                .collect();
            if let Some(most) = shortfalls.iter().copied().reduce(f64::max) {
                parts.push(format!(
                    "{} are dominated by designs the search of {} evaluated (by up to {:.2} % in one objective)",
                    shortfalls.len(),
                    other.name,
                    100.0 * most
                ));
            }
        }
        if !parts.is_empty() {
            warnings.push(format!(
                "Of the {} designs on the front of {}, {}.",
                f.len(),
                o.name,
                parts.join("; ")
            ));
        }
    }
    if warnings.iter().any(|w| w.starts_with("Of the ")) {
        warnings.push("A front member that a design inside its own box beats in every objective is not Pareto-optimal. Where a front's box holds the dominating designs (its model contains the other's, as a passive inerter from 0 kg contains damping alone), the domination is a search failure, not a finding, and the comparison understates that front; where it does not, the other model is better there.".to_string());
    }
    let mut header = vec!["Study".to_string(), "Designs on the front".into()];
    header.push(format!("Best {a0}"));
    header.push(format!("Best {a1}"));
    for share in ["25 %", "50 %", "75 %"].iter().take(levels.len()) {
        header.push(format!("{a0} at {share} of the common {n1} range"));
    }
    header.push("Hypervolume (common scale)".into());
    let mut rows = Vec::new();
    for (((o, f), hv), &finished) in members.iter().zip(&fronts).zip(&hypervolumes).zip(&done) {
        let best0 = f.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let best1 = f.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let label = if finished { o.name.clone() } else { format!("{} (not converged)", o.name) };
        let mut row = vec![label, f.len().to_string(), shown(0, best0), shown(1, best1)];
        for y in &levels {
            row.push(match (first_at(f, *y), first_at(baseline, *y)) {
                (Some(v), Some(base)) if !std::ptr::eq(f, baseline) && finished && done[0] => {
                    format!("{} ({})", shown(0, v), change(v, base))
                }
                (Some(v), _) => shown(0, v),
                (None, _) => "-".into(),
            });
        }
        row.push(format!("{hv:.4}"));
        rows.push(row);
    }
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let id = format!("comparison-{number}");
    let mut table = data::table(&id, "", "The fronts side by side", &header_refs, rows);
    if let [low, middle, high] = levels[..] {
        table.notes.push(format!(
            "The {n1} that every front reaches runs from {} to {} {}: 25 %, 50 % and 75 % of it are {}, {} and {} {}.",
            shown(1, reach_lo), shown(1, reach_hi), unit(1), shown(1, low), shown(1, middle), shown(1, high), unit(1)
        ));
    }
    table.notes.push(format!(
        "Hypervolume: each objective scaled to [0, 1] over all {} fronts together, reference point 1.1 in each, so the numbers compare across studies (a larger one dominates more). The middle columns interpolate each front linearly between its neighbouring designs; changes are against {}, the first study of the group.",
        members.len(),
        members[0].name
    ));
    // The words: what the table says, computed.
    let mut words = Vec::new();
    if let Some(&y) = levels.get(1) {
        let base = first_at(baseline, y);
        let mut parts = Vec::new();
        for ((o, f), _) in members.iter().zip(&fronts).zip(&done).skip(1).filter(|(_, d)| **d) {
            if let (Some(v), Some(b)) = (first_at(f, y), base) {
                parts.push(format!("{} {} {} ({})", o.name, shown(0, v), unit(0), change(v, b)));
            }
        }
        if !done[0] {
            words.push(format!(
                "{} did not converge, and the others are measured against it, so no change is printed.",
                members[0].name
            ));
        } else if parts.is_empty() {
            words.push("No other front converged, so none is measured against the first.".to_string());
        } else if let Some(b) = base {
            words.push(format!(
                "At the same {n1} of {} {} (the middle of the range every front reaches), {} reaches {n0} {} {}; {}.",
                shown(1, y),
                unit(1),
                members[0].name,
                shown(0, b),
                unit(0),
                parts.join(", ")
            ));
        }
    } else {
        words.push(format!("The fronts reach no common {n1}, so they are compared by hypervolume only."));
    }
    let finished: Vec<usize> = (0..members.len()).filter(|&i| done[i]).collect();
    if let (Some(&best), true) =
        (finished.iter().max_by(|&&i, &&j| hypervolumes[i].total_cmp(&hypervolumes[j])), finished.len() >= 2)
    {
        let other = finished.iter().copied().find(|&i| i != best).unwrap_or(best);
        words.push(format!(
            "Among the converged fronts, by hypervolume on the common scale {} dominates the most ({:.4}, against {:.4} for {}).",
            members[best].name, hypervolumes[best], hypervolumes[other], members[other].name
        ));
    }
    let chart = Chart {
        id: id.clone(),
        x_label: a0.clone(),
        panels: vec![Panel {
            title: String::new(),
            y_label: a1.clone(),
            curves: members
                .iter()
                .zip(&fronts)
                .map(|(o, f)| {
                    let mut points: Vec<(f64, f64)> = f
                        .iter()
                        .map(|p| (minimised(objs[0].1, p.0) * s0, minimised(objs[1].1, p.1) * s1))
                        .collect();
                    points.sort_by(|p, q| p.0.total_cmp(&q.0));
                    Curve { label: o.name.clone(), points, reference: false, key: None }
                })
                .collect(),
            markers: true,
        }],
        layered: false,
        log_axes: false,
    };
    let caption =
        format!("The Pareto fronts of {} studies on one set of axes: {a1} against {a0}", members.len());
    let figure = plain_figure(report, &id, caption, chart.to_svg()?, Vec::new());
    let names: Vec<&str> = members.iter().map(|o| o.name.as_str()).collect();
    Ok(StudySection {
        id: id.clone(),
        name: id,
        title: format!("Comparing the fronts: {}", names.join(", ")),
        kind: "comparison".into(),
        spec_file: String::new(),
        note: Some(words.join(" ")),
        warnings_open: warnings.len() <= 3,
        warnings,
        inputs: data::table("", "", "", &[], Vec::new()),
        figures: vec![figure],
        tables: vec![table],
    })
}

#[cfg(test)]
mod tests {
    use super::one_per_cell;

    #[test]
    fn a_dot_stands_for_the_points_within_two_pixels_and_the_rest_are_kept_in_order() {
        // A 100 x 10 pixel image over [0, 1] x [0, 1]: cells are 0.02 wide and 0.2 high.
        let points = [(0.001, 0.5), (0.019, 0.55), (0.021, 0.5), (0.001, 0.61), (0.001, 0.79), (0.5, 0.5)];
        let kept = one_per_cell(points.iter(), &(0.0..1.0), &(0.0..1.0), (100, 10));
        assert_eq!(kept, vec![(0.001, 0.5), (0.021, 0.5), (0.001, 0.61), (0.5, 0.5)]);
    }
}
