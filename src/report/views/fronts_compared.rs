//! The fronts of a report's NSGA-II searches that share their objectives, vehicle, road and
//! record, set side by side in a section of their own; and the fronts of one optimisation's
//! `configurations:` (`study::optimisation::comparison`), each configuration's read from the
//! study's stacked tables as a study of it alone.

use super::search::{col, converged, metric_axis, minimised, objectives, series};
use super::{Context, Shown, ViewType};
use crate::report::data::{self, StudySection};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, lower_first};
use crate::report::ReportError;
use crate::optimise::hypervolume::{common_scale, first_at};
use crate::results::StudyOutput;
use crate::results::{ALL_EVALUATIONS, HYPERVOLUME, PARETO_SET};
use polars::prelude::{BooleanChunked, NewChunkedArray};

/// The fronts of a report's NSGA-II studies that share their objectives, vehicle, road and
/// record, set side by side: one figure of every front, and a table of each front's reach, its
/// hypervolume on one common scale, and its first objective where all fronts reach the same
/// second objective (interpolated linearly between neighbouring front designs). The first study
/// of a group (in report order) is the baseline the others are measured against.
/// The fronts compared (`View::FrontsCompared`): shown as sections of their own, after the
/// studies', each by its group's first study.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontsCompared;

impl ViewType for FrontsCompared {
    /// A study comparing its own configurations' fronts shows each configuration's simulated
    /// designs (its front's extremes and knee, beside the references) as a study of it alone
    /// does; the fronts themselves are in the section.
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let o = cx.output;
        if !compares_configurations(o) {
            return Ok((Vec::new(), Vec::new()));
        }
        let mut figures = Vec::new();
        let simulated = o.series.iter().filter(|s| s.frame.column("time").is_ok() && s.configuration != s.label);
        let mut labels: Vec<&String> = Vec::new();
        for s in simulated {
            if !labels.contains(&&s.configuration) {
                labels.push(&s.configuration);
            }
        }
        for label in labels {
            let designs: Vec<&crate::results::Series> = o
                .series
                .iter()
                .filter(|s| s.configuration == *label && s.frame.column("time").is_ok())
                .collect();
            let base = format!("{}-{}", crate::report::format::slug(&o.name), crate::report::format::slug(label));
            let whose = format!("the {label} front's");
            figures.extend(super::front::design_responses(o, cx.report, &base, &designs, &whose)?);
        }
        Ok((figures, Vec::new()))
    }

    fn sections(&self, cx: &Context<'_>) -> Result<Vec<StudySection>, ReportError> {
        let mut out = Vec::new();
        let shared = groups(cx.group).into_iter().filter(|m| m.len() >= 2).collect::<Vec<_>>();
        for (i, members) in shared.iter().enumerate() {
            if std::ptr::eq(members[0], cx.output) {
                out.push(comparison(members, cx.report, i + 1)?);
            }
        }
        // A study comparing its own configurations' fronts: numbered after the shared ones.
        let own = cx.group.iter().filter(|o| compares_configurations(o));
        if let Some(i) = own.clone().position(|o| std::ptr::eq(*o, cx.output)) {
            let members = configuration_fronts(cx.output)?;
            if members.len() >= 2 {
                let members: Vec<&StudyOutput> = members.iter().collect();
                out.push(comparison(&members, cx.report, shared.len() + i + 1)?);
            }
        }
        Ok(out)
    }
}

/// Whether `o` is an optimisation comparing the Pareto fronts of its `configurations:`: its
/// front has a row per design of each, under their labels.
fn compares_configurations(o: &StudyOutput) -> bool {
    o.inputs.get("configurations").is_some_and(|c| c.is_object())
        && o.series.iter().any(|s| s.label == PARETO_SET)
        && o.views.contains(&super::View::FrontsCompared(FrontsCompared))
        && objectives(o).len() == 2
}

/// Each configuration's front as a study of it alone: its rows of the stacked front,
/// evaluations and hypervolume history, its own convergence, named by its label; in the
/// study's order (the first is the baseline; `compare_to` puts the reference first).
fn configuration_fronts(o: &StudyOutput) -> Result<Vec<StudyOutput>, ReportError> {
    let front = series(o, PARETO_SET)?;
    let labels = front.frame.column("configuration").and_then(|c| c.str().cloned()).map_err(|e| data::data_err(o, e.to_string()))?;
    let mut order: Vec<String> = Vec::new();
    for l in labels.iter().flatten() {
        if !order.iter().any(|o| o == l) {
            order.push(l.to_string());
        }
    }
    if let Some(reference) = o.inputs.get("compare_to").and_then(|r| r.as_str()) {
        if let Some(i) = order.iter().position(|l| l == reference) {
            let first = order.remove(i);
            order.insert(0, first);
        }
    }
    order
        .iter()
        .map(|label| {
            let rows = |s: &crate::results::Series| -> Result<crate::results::Series, ReportError> {
                let own = s.frame.column("configuration").and_then(|c| c.str().cloned());
                let own = own.map_err(|e| data::data_err(o, format!("{}: {e}", s.label)))?;
                let keep: Vec<bool> = own.iter().map(|l| l == Some(label.as_str())).collect();
                let frame = s.frame.filter(&BooleanChunked::from_slice("keep".into(), &keep));
                let frame = frame.map_err(|e| data::data_err(o, e.to_string()))?;
                Ok(crate::results::Series { frame, ..s.clone() })
            };
            let mut one = StudyOutput { name: label.clone(), series: Vec::new(), ..o.clone() };
            for name in [PARETO_SET, ALL_EVALUATIONS, HYPERVOLUME] {
                one.series.push(rows(series(o, name)?)?);
            }
            let convergence = o.inputs.pointer(&format!("/convergence/{}", label.replace('~', "~0").replace('/', "~1")));
            one.inputs["convergence"] = convergence.cloned().unwrap_or_default();
            Ok(one)
        })
        .collect()
}

/// The report's fronted two-objective studies that offer this view, grouped by what they
/// share, each group in report order.
fn groups<'a>(group: &[&'a StudyOutput]) -> Vec<Vec<&'a StudyOutput>> {
    let mut groups: Vec<(String, Vec<&StudyOutput>)> = Vec::new();
    for o in group.iter().copied() {
        let fronted = o.series.iter().any(|s| s.label == PARETO_SET);
        let offered = o.views.contains(&super::View::FrontsCompared(FrontsCompared));
        if !fronted || !offered || objectives(o).len() != 2 || compares_configurations(o) {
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
    groups.into_iter().map(|(_, members)| members).collect()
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
    // The same names inside a sentence ("reaches weighted RMS body acceleration 1.0399").
    let (w0, w1) = (lower_first(&n0), lower_first(&n1));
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
    // The section, its figure and its table each have an anchor of their own.
    let mut table = data::table(&format!("{id}-table"), "", "The fronts side by side", &header_refs, rows);
    if let [low, middle, high] = levels[..] {
        table.notes.push(format!(
            "The {w1} that every front reaches runs from {} to {} {}: 25 %, 50 % and 75 % of it are {}, {} and {} {}.",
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
                "At the same {w1} of {} {} (the middle of the range every front reaches), {} reaches {w0} {} {}; {}.",
                shown(1, y),
                unit(1),
                members[0].name,
                shown(0, b),
                unit(0),
                parts.join(", ")
            ));
        }
    } else {
        words.push(format!("The fronts reach no common {w1}, so they are compared by hypervolume only."));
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
                    Curve { label: o.name.clone(), points, reference: false, points_only: false, key: None }
                })
                .collect(),
            markers: true,
        }],
        layered: false,
        log_axes: false,
        x_ticks: Vec::new(),
    };
    let caption =
        format!("The Pareto fronts of {} studies on one set of axes: {a1} against {a0}", members.len());
    let figure = data::figure(report, &format!("{id}-fronts"), "", caption, chart)?;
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
        warnings_heading: "Warnings: what these searches' numbers do not support".into(),
        inputs: data::table("", "", "", &[], Vec::new()),
        figures: vec![figure],
        tables: vec![table],
    })
}
