//! The section of a search without `for_each`: the Pareto front with the dominated cloud
//! faded (pairwise panels for three or more objectives), the hypervolume per generation, the
//! table of the front, the responses of the front's extremes and knee beside the reference
//! designs, and a paragraph saying what the front shows; for one objective, the one optimum.

use super::search::{col, converged, metric_axis, minimised, objectives, seeded, series, variables, SearchBacking};
use super::{Context, Shown, ViewType};
use crate::report::data::{self, Figure, Table};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, slug};
use crate::report::ReportError;
use crate::results::{Series, StudyOutput};
use crate::results::{ALL_EVALUATIONS, HYPERVOLUME, LINEAR_REFERENCE, PARETO_SET};
use plotters::prelude::*;

/// A search's result: its Pareto front (or its one optimum), convergence and the responses of
/// its designs.
#[derive(Debug, Clone, PartialEq)]
pub struct Front;

impl ViewType for Front {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        front(cx.output, cx.report)
    }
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
                points_only: false,
                key: None,
            }],
            markers: gens.len() <= 30,
        }],
        layered: false,
        log_axes: false,
        x_ticks: Vec::new(),
    };
    let mut fig =
        data::figure(report, &hv_id, "", "Convergence: hypervolume of the feasible front per generation".into(), chart)?;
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

/// The responses of a front's simulated designs (`designs`: its extremes and knee, labelled
/// `Front: ...`, beside the reference designs, dashed) in the first 1.5 s: a figure each of
/// the body acceleration and the dynamic tyre load, ids after `base`, captions naming `whose`
/// front ("the front's"). A design's label is read after any `<configuration>: ` its series
/// carries in a comparison of configurations. None without designs.
pub(crate) fn design_responses(
    o: &StudyOutput,
    report: &str,
    base: &str,
    designs: &[&Series],
    whose: &str,
) -> Result<Vec<Figure>, ReportError> {
    let mut figures = Vec::new();
    if designs.is_empty() {
        return Ok(figures);
    }
    let own_label = |s: &Series| -> String {
        match s.label.strip_prefix(&format!("{}: ", s.configuration)) {
            Some(rest) => rest.to_string(),
            None => s.label.clone(),
        }
    };
    for (signal, y_label) in [
        ("body_acceleration", "Body acceleration z̈_s (m/s²)"),
        ("dynamic_tire_load", "Dynamic tire load (N)"),
    ] {
        let curves = designs
            .iter()
            .map(|s| {
                let t = col(o, s, "time")?;
                let y = col(o, s, signal)?;
                let label = own_label(s);
                Ok(Curve {
                    reference: !label.starts_with("Front"),
                    label,
                    points: t.into_iter().zip(y).filter(|(t, _)| *t <= 1.5).collect(),
                    points_only: false,
                    key: None,
                })
            })
            .collect::<Result<Vec<_>, ReportError>>()?;
        let id = format!("{base}-step-{}", slug(signal));
        let chart = Chart {
            id: id.clone(),
            x_label: "Time t (s)".into(),
            panels: vec![Panel { title: "First 1.5 s".into(), y_label: y_label.into(), curves, markers: false }],
            layered: true,
            log_axes: false,
            x_ticks: Vec::new(),
        };
        let on_step = o.inputs.get("road").is_some_and(|r| r.get("step").is_some());
        let what = if on_step { "Step responses" } else { "Responses on the study's road" };
        let references: Vec<String> =
            designs.iter().map(|s| own_label(s)).filter(|l| !l.starts_with("Front")).collect();
        let dashed =
            if references.is_empty() { String::new() } else { format!(" (dashed: {})", references.join(", ")) };
        let caption = format!("{what} of {whose} extremes and knee{dashed}: {y_label}");
        figures.push(data::figure(report, &id, "", caption, chart)?);
    }
    Ok(figures)
}

/// A search's result (`View::Front`): its Pareto front, or its one optimum.
pub fn front(o: &StudyOutput, report: &str) -> Result<Shown, ReportError> {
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
    // Step responses of the extremes and the knee, beside the reference designs.
    figures.extend(design_responses(o, report, &base, &designs, "the front's")?);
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
                .map(|(k, (v, c))| backing.variable(k, data::input_display(o, v, c[i]), i))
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
    // The references' objectives, then the words, which quote the two tables' cells.
    let ref_rows: Vec<Vec<String>> = reference_objectives
        .iter()
        .map(|(label, v)| {
            let cells = metric_names.iter().zip(v).map(|(m, x)| {
                let (_, scale, decimals) = metric_axis(m);
                fixed(x * scale, decimals)
            });
            std::iter::once(label.clone()).chain(cells).collect()
        })
        .collect();
    let mut h = vec!["Design".to_string()];
    h.extend(metric_names.iter().map(|m| metric_axis(m).0));
    let h: Vec<&str> = h.iter().map(String::as_str).collect();
    let mut refs =
        data::table(&format!("{base}-references"), "", "Reference designs, same vehicle and road", &h, ref_rows);
    let columns: Option<Vec<usize>> =
        metric_names.iter().map(|m| front_table.header.iter().position(|c| *c == metric_axis(m).0)).collect();
    if let (Some(columns), true) = (columns, metric_names.len() >= 2) {
        let standing: Vec<Standing> = reference_objectives
            .iter()
            .map(|(label, v)| {
                // Front designs at least as good in every objective, and those the reference
                // dominates (no worse in every objective, better in one).
                let minimised_at = |i: usize| -> Vec<f64> {
                    (0..metric_names.len()).map(|k| minimised(objs[k].1, front_values[k][i])).collect()
                };
                let theirs: Vec<f64> = (0..metric_names.len()).map(|k| minimised(objs[k].1, v[k])).collect();
                let n = front_values[0].len();
                Standing {
                    beating: (0..n).filter(|&i| minimised_at(i).iter().zip(&theirs).all(|(m, t)| m <= t)).count(),
                    dominated: (0..n).filter(|&i| crate::optimise::dominates(&theirs, &minimised_at(i))).count(),
                    seeded: seeded(o).iter().any(|s| s == label),
                }
            })
            .collect();
        let units: Vec<&str> =
            metric_names.iter().map(|m| crate::quantity::metric(m).map_or("", |q| q.unit)).collect();
        refs.notes.extend(front_words(&front_table, &front_values, &columns, &refs, &standing, &units));
    }
    let mut tables = vec![front_table];
    if !refs.rows.is_empty() {
        tables.push(refs);
    }
    Ok((figures, tables))
}

/// How a front stands to one reference design: front designs at least as good in every
/// objective, front designs it dominates, and whether the search started from it.
struct Standing {
    beating: usize,
    dominated: usize,
    seeded: bool,
}

/// What the front shows, in words that quote the tables: its reach in the first two objectives
/// (the cells of the front's extreme rows, `columns` its objectives' columns) and how each
/// reference (a row of `refs`) stands to it. `values` are the objectives' values, by objective.
fn front_words(
    front: &Table,
    values: &[Vec<f64>],
    columns: &[usize],
    refs: &Table,
    standing: &[Standing],
    units: &[&str],
) -> Vec<String> {
    let n = front.rows.len();
    let (Some(a0), Some(a1)) = (front.header.get(columns[0]), front.header.get(columns[1])) else {
        return Vec::new();
    };
    // The rows where an objective is lowest and highest, by value, and their printed cells.
    let reach = |k: usize| {
        let order = |i: &usize, j: &usize| values[k][*i].total_cmp(&values[k][*j]);
        let finite = || (0..n).filter(|&i| values[k][i].is_finite());
        let (lo, hi) = (finite().min_by(order), finite().max_by(order));
        let cell = |i: Option<usize>| i.map_or("-", |i| front.rows[i][columns[k]].as_str());
        (cell(lo), cell(hi))
    };
    let ((lo0, hi0), (lo1, hi1)) = (reach(0), reach(1));
    let mut words = vec![format!(
        "The front holds {n} designs. Along it, {a0} runs from {lo0} to {hi0} while {a1} runs from {lo1} to {hi1}: improving one costs the other, which is the trade-off a designer chooses on."
    )];
    for (row, s) in refs.rows.iter().zip(standing) {
        let label = &row[0];
        let at = format!("({} {}, {} {})", row[1], units[0], row[2], units[1]);
        let dominated = s.dominated;
        words.push(if dominated > 0 {
            format!(
                "Search failure: the {label} {at} dominates {dominated} of the {n} front designs{}. A design that another beats in every objective is not Pareto-optimal, so these {dominated} show where the search fell short, not what the model can do.",
                if s.seeded { ", though the search started from it" } else { " (it is not a point of this study's variables, so the box may also exclude it)" }
            )
        } else {
            format!(
                "{} of the {n} front designs are at least as good as the {label} {at} in every objective{}.",
                s.beating,
                if s.beating == 0 { ": none improves on it in both, and none is dominated by it" } else { "" }
            )
        });
    }
    words
}

#[cfg(test)]
mod tests {
    use super::{front_words, one_per_cell, Standing};
    use crate::report::data::table;
    use crate::report::views::numbers_not_quoted;

    #[test]
    fn the_words_quote_the_front_and_reference_tables() {
        let front = table(
            "f",
            "",
            "front",
            &["c (N s/m)", "RMS body acceleration (m/s²)", "RMS dynamic tire load (N)"],
            vec![
                vec!["800".into(), "1.2345".into(), "812.40".into()],
                vec!["1500".into(), "1.3012".into(), "790.07".into()],
                vec!["3000".into(), "1.4100".into(), "771.96".into()],
            ],
        );
        // The unrounded values the cells print.
        let values = vec![vec![1.23449, 1.30121, 1.41004], vec![812.4012, 790.0688, 771.9561]];
        let refs = table(
            "r",
            "",
            "references",
            &["Design", "RMS body acceleration (m/s²)", "RMS dynamic tire load (N)"],
            vec![vec!["Passive 6 kg".into(), "1.3500".into(), "801.25".into()]],
        );
        let standing = [Standing { beating: 1, dominated: 0, seeded: false }];
        let words = front_words(&front, &values, &[1, 2], &refs, &standing, &["m/s²", "N"]);
        assert_eq!(words.len(), 2);
        assert!(words[0].contains("from 1.2345 to 1.4100") && words[0].contains("from 771.96 to 812.40"), "{words:?}");
        for sentence in &words {
            assert_eq!(numbers_not_quoted(sentence, &[&front, &refs]), Vec::<String>::new(), "{sentence}");
        }
        // A sentence that printed a number of its own would fail the check.
        assert_eq!(numbers_not_quoted("runs from 1.23 to 1.41", &[&front]), ["1.23", "1.41"]);
    }

    #[test]
    fn a_dot_stands_for_the_points_within_two_pixels_and_the_rest_are_kept_in_order() {
        // A 100 x 10 pixel image over [0, 1] x [0, 1]: cells are 0.02 wide and 0.2 high.
        let points = [(0.001, 0.5), (0.019, 0.55), (0.021, 0.5), (0.001, 0.61), (0.001, 0.79), (0.5, 0.5)];
        let kept = one_per_cell(points.iter(), &(0.0..1.0), &(0.0..1.0), (100, 10));
        assert_eq!(kept, vec![(0.001, 0.5), (0.021, 0.5), (0.001, 0.61), (0.5, 0.5)]);
    }
}
