//! Time plots of a study's series (every series when few, else each configuration's
//! extremes), with a close-up of a step's or bump's transient; on a random road its response
//! PSDs and a few seconds instead (`road::random_road_response_figures`).

use crate::report::data::{Figure, data_err, figure, points};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{input, slug};
use crate::report::ReportError;
use crate::results::{Series, StudyOutput};
use super::{Context, Shown, ViewType};
use serde_json::Value;

/// Time plots of the series.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePlots;

impl ViewType for TimePlots {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        Ok((time_figures(cx.output, cx.report)?, vec![]))
    }
}

/// Length of the close-up panel of the time plots [s].
const ZOOM_SECONDS: f64 = 0.3;
/// The close-up of a bump: from this long before the tyre meets it [s] ...
const BUMP_LEAD: f64 = 0.1;
/// ... to this long after [s] (the bump's transient, not the body's slow settling).
const BUMP_ZOOM_SECONDS: f64 = 1.0;

/// Time plots of body acceleration, tyre load and inertance: every series when they are few,
/// else each configuration's first and last run.
pub(crate) fn time_figures(o: &StudyOutput, report: &str) -> Result<Vec<Figure>, ReportError> {
    if let Some(figures) = super::road::random_road_response_figures(o, report)? {
        return Ok(figures);
    }
    let base = slug(&o.name);
    let mut figures = Vec::new();
    let configurations: Vec<&String> = o.series.iter().map(|s| &s.configuration).collect();
    let shown: Vec<&Series> =
        crate::results::time_plot_runs(&configurations).into_iter().map(|i| &o.series[i]).collect();
    if let Some(s) = shown.iter().find(|s| !s.has_time_series()) {
        return Err(data_err(o, format!("series `{}` is drawn but has no time series", s.label)));
    }
    let extremes_note = (shown.len() < o.series.len()).then(|| {
        format!(
            "{} of the {} simulations: the first and last grid point of each configuration.",
            shown.len(),
            o.series.len()
        )
    });
    let plots = [
        ("body_acceleration", "Body acceleration z̈_s (m/s²)", "Vertical body acceleration against time"),
        ("dynamic_tire_load", "Dynamic tire load k_t (z_g - z_u) (N)", "Dynamic tire load against time"),
        ("inertance", "Inertance b (kg)", "Inertance of the inerter against time"),
    ];
    for (col, y_label, caption) in plots {
        let curves = shown
            .iter()
            .map(|s| {
                Ok(Curve {
                    label: s.label.clone(),
                    points: points(o, s, "time", col, 1.0, 1.0)?,
                    reference: false,
                    points_only: false,
                    key: None,
                })
            })
            .collect::<Result<Vec<_>, ReportError>>()?;
        let id = format!("{base}-{}", slug(col));
        let duration = curves.iter().flat_map(|c| c.points.last()).map(|p| p.0).fold(0.0, f64::max);
        // The step's transient is over in a fraction of a second, a bump's within about a second
        // of the tyre meeting it: a second panel shows it close up. A random road has none.
        let road = o.inputs.get("road");
        let step_road = road.is_none_or(|r| r.get("step").is_some());
        let bump_start =
            road.and_then(|r| r.get("bump")).and_then(|b| b.get("start")).and_then(Value::as_f64);
        let zoom = match bump_start {
            Some(start) => Some(((start - BUMP_LEAD).max(0.0), start + BUMP_ZOOM_SECONDS)),
            None => step_road.then_some((0.0, ZOOM_SECONDS)),
        }
        .filter(|(from, to)| duration > 2.0 * (to - from));
        let zoomed: Option<Vec<Curve>> = zoom.map(|(from, to)| {
            curves
                .iter()
                .map(|c| Curve {
                    label: c.label.clone(),
                    points: c.points.iter().copied().filter(|(t, _)| *t >= from && *t <= to).collect(),
                    reference: false,
                    points_only: false,
                    key: None,
                })
                .collect()
        });
        let mut panels =
            vec![Panel { title: "Whole run".into(), y_label: y_label.to_string(), curves, markers: false }];
        match (zoom, zoomed) {
            (Some((from, to)), Some(curves)) => panels.push(Panel {
                title: if from == 0.0 {
                    format!("First {} s", input(to))
                } else {
                    format!("From {} s to {} s, the bump", input(from), input(to))
                },
                y_label: y_label.to_string(),
                curves,
                markers: false,
            }),
            _ => panels[0].title.clear(),
        }
        let chart =
            Chart {
                id: id.clone(),
                x_label: "Time t (s)".into(),
                panels,
                layered: true,
                log_axes: false,
                x_ticks: Vec::new(),
            };
        let mut fig = figure(report, &id, "", format!("{caption}: {}", o.title), chart)?;
        fig.notes.extend(extremes_note.clone());
        figures.push(fig);
    }
    Ok(figures)
}
