//! Figures of a study's road itself: the profile the tyre met (height against distance, or
//! against time for roads defined in time), and for an ISO 8608 road the periodogram of the
//! generated profile against its class line and the class boundaries, the picture by which a
//! user checks the generator. Each run's road is rebuilt from the study's resolved `road` with
//! the run's varied `road.*` inputs applied; nothing is simulated.

use crate::report::data::{data_err, figure};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{input, slug};
use crate::report::ReportError;
use crate::model::road::{iso8608, Profile, Road};
use crate::model::spectral::Welch;
use crate::results::{Series, StudyOutput};
use super::{Context, Shown, ViewType};

/// The road each run met (and an ISO 8608 road's spectrum against its class).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadFigures;

impl ViewType for RoadFigures {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        Ok((road_figures(cx.output, cx.report)?, vec![]))
    }
}


/// Most roads drawn in one figure.
const MAX_ROADS: usize = 6;
/// Distance shown of a long profile [m].
const SHOWN_DISTANCE: f64 = 100.0;

/// The study's road with a series' varied `road.*` inputs applied, and those inputs as
/// "road.speed = 20" parts of a label.
fn series_road(o: &StudyOutput, base: &Road, s: &Series) -> Result<(Road, Vec<String>), ReportError> {
    let mut road = base.clone();
    let mut parts = Vec::new();
    for (path, &value) in &s.parameters {
        if let Some(p) = path.strip_prefix("road.") {
            road.set(p, value).map_err(|e| data_err(o, e))?;
            parts.push(format!("{path} = {}", crate::format::format_value(value)));
        }
    }
    Ok((road, parts))
}

/// The study's resolved road, a measured profile's points those its simulations ran on.
fn base_road(o: &StudyOutput) -> Result<Road, ReportError> {
    let base: Road = serde_json::from_value(o.inputs["road"].clone())
        .map_err(|e| data_err(o, format!("inputs: road: {e}")))?;
    Ok(match base.profile {
        // The points are not in the inputs: the profile by its digest, as simulated (a file
        // read again could be another, or not be found from this working directory).
        Profile::Profile(p) => {
            let ran = o.measured_profiles.iter().find(|q| q.blake3 == p.blake3).ok_or_else(|| {
                data_err(
                    o,
                    format!("the measured road profile {} is not among its simulations' roads", p.file),
                )
            })?;
            Road { profile: Profile::Profile(ran.clone()), ..base }
        }
        _ => base,
    })
}

/// The study's distinct roads (with a label of their varied inputs), at most `MAX_ROADS`.
fn roads(o: &StudyOutput) -> Result<Vec<(String, Road)>, ReportError> {
    let base = base_road(o)?;
    let mut out: Vec<(String, Road)> = Vec::new();
    for s in &o.series {
        let (road, parts) = series_road(o, &base, s)?;
        // An ISO road per roughness is enough to see (its other speeds only stretch it).
        let same = |r: &Road| match (&r.profile, &road.profile) {
            (Profile::Iso8608(a), Profile::Iso8608(b)) => a.roughness == b.roughness,
            _ => *r == road,
        };
        if !out.iter().any(|(_, r)| same(r)) {
            out.push((road_label(&road, &parts), road));
        }
        if out.len() == MAX_ROADS {
            break;
        }
    }
    Ok(out)
}

/// "class C, 20 m/s" for a class's ISO road, else the varied road inputs (`parts`).
fn road_label(road: &Road, parts: &[String]) -> String {
    match road.profile {
        Profile::Iso8608(ref r) if r.class().is_some() => {
            let class = r.class().map(String::from).unwrap_or_default();
            let speed = road.speed.map(|v| format!(", {} m/s", input(v))).unwrap_or_default();
            // The class and speed say the roughness and speed; any other varied input (a
            // seed, the length) is said as it is, so two roads are never labelled alike.
            let others: String = parts
                .iter()
                .filter(|p| {
                    !["road.speed ", "road.iso8608.roughness ", "road.iso8608.waviness "]
                        .iter()
                        .any(|k| p.starts_with(k))
                })
                .map(|p| format!(", {p}"))
                .collect();
            format!("class {class}{speed}{others}")
        }
        _ if parts.is_empty() => "road".to_string(),
        _ => parts.join(", "),
    }
}

/// The road figures of a study on any road but a step (none for it: its profile is one edge).
pub(crate) fn road_figures(o: &StudyOutput, report: &str) -> Result<Vec<crate::report::data::Figure>, ReportError> {
    let Some(road) = o.inputs.get("road") else { return Ok(Vec::new()) };
    if road.get("step").is_some() {
        return Ok(Vec::new());
    }
    let duration = o.inputs["duration"].as_f64().unwrap_or(1.0);
    let roads = roads(o)?;
    let base = slug(&o.name);
    let mut figures = Vec::new();
    let in_space = roads
        .iter()
        .all(|(_, r)| r.speed.is_some() && !matches!(r.profile, Profile::Sine(_) | Profile::Sweep(_)));
    // A bump is a metre or so of a long run: the figure ends at twice the farthest bump's end
    // (at most SHOWN_DISTANCE), so it is drawn wide enough to see its shape.
    let bump_end = |road: &Road| match &road.profile {
        Profile::Bump(b) => Some(b.start * road.speed.unwrap_or(1.0) + b.length),
        _ => None,
    };
    let shown = match roads.iter().map(|(_, r)| bump_end(r)).collect::<Option<Vec<f64>>>() {
        Some(ends) if in_space => (2.0 * ends.iter().copied().fold(0.0, f64::max)).min(SHOWN_DISTANCE),
        _ => SHOWN_DISTANCE,
    };
    let curves = roads
        .iter()
        .map(|(label, road)| {
            let track = road.track(duration).map_err(|e| data_err(o, e.to_string()))?;
            let speed = road.speed.unwrap_or(1.0);
            let end = if in_space { duration.min(shown / speed) } else { duration };
            let n = 4000;
            let points = (0..=n)
                .map(|i| {
                    let t = end * i as f64 / n as f64;
                    let x = if in_space { t * speed } else { t };
                    (x, 1e3 * track.displacement(t))
                })
                .collect();
            Ok(Curve { label: label.clone(), points, reference: false, points_only: false, key: None })
        })
        .collect::<Result<Vec<_>, ReportError>>()?;
    let x_label = if in_space { "Distance along the road x (m)" } else { "Time t (s)" };
    let id = format!("{base}-road");
    let chart = Chart {
        id: id.clone(),
        x_label: x_label.into(),
        panels: vec![Panel {
            title: String::new(),
            y_label: "Road height z_g (mm)".into(),
            curves,
            markers: false,
        }],
        layered: true,
        log_axes: false,
        x_ticks: Vec::new(),
    };
    let what = if in_space { format!("over its first {} m", input(shown)) } else { "over the run".into() };
    figures.push(figure(report, &id, "", format!("The road under the tyre {what}: {}", o.title), chart)?);
    if let Some(psd) = psd_figure(o, report, &roads, duration)? {
        figures.push(psd);
    }
    Ok(figures)
}

/// The generated profile's periodogram of each ISO road against its class line and the class
/// boundaries, log-log (as log10 of both).
fn psd_figure(
    o: &StudyOutput,
    report: &str,
    roads: &[(String, Road)],
    duration: f64,
) -> Result<Option<crate::report::data::Figure>, ReportError> {
    let mut curves = Vec::new();
    let mut seen = Vec::new();
    let mut band = iso8608::DEFAULT_BAND;
    for (_, road) in roads {
        let Profile::Iso8608(r) = &road.profile else { continue };
        if seen.contains(&r.roughness) {
            continue;
        }
        seen.push(r.roughness);
        band = r.band;
        let generated = r.generate(r.length_for(road.speed.unwrap_or(1.0), duration));
        // About 60 harmonics, evenly spaced on the log axis (every one lies on its line, and
        // thousands of dots would hide it).
        let all = generated.periodogram(r.band);
        let points = log_spaced(&all, 60);
        let class = iso8608::class_of(r.roughness, r.waviness).map(String::from);
        let label = class.map_or_else(|| format!("Gd(n0) = {:e} m³", r.roughness), |c| format!("class {c}"));
        curves.push(Curve { label: format!("{label}: generated"), points, reference: false, points_only: false, key: None });
    }
    if curves.is_empty() {
        return Ok(None);
    }
    let line = |g0: f64| -> Vec<(f64, f64)> {
        [band[0], band[1]].iter().map(|&n| (n, iso8608::displacement_psd(g0, 2.0, n))).collect()
    };
    // The class boundaries, dashed: a class's band lies between its lower bound and the next's.
    for class in iso8608::CLASSES.iter().take(6) {
        let (lo, _) = iso8608::class_bounds(*class).unwrap_or((1.0, 1.0));
        curves.push(Curve {
            label: "class boundaries (A to F, lower)".into(),
            points: line(lo),
            reference: true,
            points_only: false,
            key: None,
        });
    }
    let id = format!("{}-psd", slug(&o.name));
    let chart = Chart {
        id: id.clone(),
        x_label: "Spatial frequency n (cycles/m)".into(),
        panels: vec![Panel {
            title: String::new(),
            y_label: "Displacement PSD Gd(n) (m³)".into(),
            curves,
            markers: true,
        }],
        layered: false,
        log_axes: true,
        x_ticks: Vec::new(),
    };
    let mut fig = figure(
        report,
        &id,
        "",
        format!(
            "Periodogram of each generated road (dots, a harmonic each, on the line of its class mean) between the ISO 8608 class boundaries (dashed), log-log: {}",
            o.title
        ),
        chart,
    )?;
    fig.notes.push(
        "Each harmonic's amplitude is sqrt(2 Gd(n) dn), so every point of the generated road's periodogram lies on its class line; the phases are what the seed picks.".into(),
    );
    Ok(Some(fig))
}

/// At most about `count` of `points` (x > 0, increasing), evenly spaced in log x, the last kept.
fn log_spaced(points: &[(f64, f64)], count: usize) -> Vec<(f64, f64)> {
    let (Some(first), Some(last)) = (points.first(), points.last()) else { return Vec::new() };
    let step = (last.0 / first.0).ln() / count.max(1) as f64;
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &p in points {
        if out.last().is_none_or(|q| (p.0 / q.0).ln() >= step) || p == *last {
            out.push(p);
        }
    }
    out
}


/// Of a random road's response, the time plots show this many seconds [s].
const WINDOW_SECONDS: f64 = 2.0;
/// The lowest response PSD drawn, relative to its panel's peak: six decades.
const PSD_FLOOR: f64 = 1e-6;

/// Welch segment of the response PSDs [samples]: 4.1 s at 1 kHz, 0.24 Hz apart.
const PSD_SEGMENT: usize = 4096;
/// The response PSDs are drawn over this band [Hz]: below the body mode to past the wheel hop
/// and the top of the road band at the usual speeds.
const PSD_BAND: [f64; 2] = [0.3, 100.0];

/// The response plots of a study on a random road (ISO 8608 or a measured profile), instead of
/// the whole-run time plots: a random response drawn over tens of seconds, several on one axis,
/// is a band of ink. A vehicle-dynamics reader judges it by its PSD (where the body mode and
/// the wheel hop are, and what each suspension does to them) and looks at a few seconds of the
/// signal for its character; both are drawn one panel per road, the configurations compared
/// within a panel. `None` for any other road.
pub(crate) fn random_road_response_figures(
    o: &StudyOutput,
    report: &str,
) -> Result<Option<Vec<crate::report::data::Figure>>, ReportError> {
    // A sine sweep too: over its whole run it is as much a band of ink, and its response PSD
    // reads as the gains it sweeps through.
    let random = o.inputs.get("road").is_some_and(|r| {
        r.get("iso8608").is_some() || r.get("profile").is_some() || r.get("sweep").is_some()
    });
    if !random {
        return Ok(None);
    }
    let base = base_road(o)?;
    // The panels by the rule the run kept the samples by (`results::road_panel_of`): distinct
    // roads, not distinct labels, each labelled by its first run.
    let roads: Vec<(Road, Vec<String>)> =
        o.series.iter().map(|s| series_road(o, &base, s)).collect::<Result<_, _>>()?;
    let just_roads: Vec<&Road> = roads.iter().map(|(r, _)| r).collect();
    let mut distinct: Vec<&Road> = Vec::new();
    let mut picked: Vec<(String, Vec<&Series>)> = Vec::new();
    for ((s, (road, parts)), panel) in
        o.series.iter().zip(&roads).zip(crate::results::road_panel_of(&just_roads))
    {
        if !distinct.contains(&road) {
            distinct.push(road);
        }
        let Some(panel) = panel else { continue };
        // Panels are numbered in the order their roads are first seen.
        if picked.len() == panel {
            picked.push((road_label(road, parts), Vec::new()));
        }
        picked[panel].1.push(s);
    }
    let distinct = distinct.len();
    if let Some(s) = picked.iter().flat_map(|(_, members)| members).find(|s| !s.has_time_series()) {
        return Err(data_err(o, format!("series `{}` is drawn but has no time series", s.label)));
    }
    let duration = o.inputs["duration"].as_f64().unwrap_or(1.0);
    let rate = o.inputs["sample_rate"].as_f64().unwrap_or(1000.0);
    let window = o.inputs["metrics"]["window"]
        .as_array()
        .and_then(|w| Some([w.first()?.as_f64()?, w.get(1)?.as_f64()?]));
    let [from, to] = window.unwrap_or([0.0, duration]);
    let shown = [from, (from + WINDOW_SECONDS).min(to)];
    let which = if distinct > picked.len() {
        format!(" (the first, middle and last of {distinct} roads)")
    } else {
        String::new()
    };
    let base_id = slug(&o.name);
    let mut figures = Vec::new();
    let signals = [
        ("body_acceleration", "Body acceleration z̈_s (m/s²)", "Body acceleration", "(m/s²)²/Hz"),
        ("dynamic_tire_load", "Dynamic tire load k_t (z_g - z_u) (N)", "Dynamic tire load", "N²/Hz"),
        ("inertance", "Inertance b (kg)", "Inertance of the inerter", ""),
    ];
    // Each drawn run read once (a long record is streamed from the cache), every signal's
    // shown seconds and spectrum taken in that one pass: per panel, per run, per signal.
    let columns: Vec<&str> = signals.iter().map(|s| s.0).collect();
    let mut traces: Vec<Vec<Vec<Trace>>> = Vec::new();
    for (_, members) in &picked {
        let mut panel = Vec::new();
        for s in members {
            let mut points = vec![Vec::new(); signals.len()];
            // The inertance has a time plot only: no spectrum to estimate.
            let mut welch: Vec<Option<Welch>> = signals
                .iter()
                .map(|sig| (!sig.3.is_empty()).then(|| Welch::new(PSD_SEGMENT, rate)))
                .collect();
            each_row(o, s, &columns, &mut |t, ys| {
                for ((y, points), welch) in ys.iter().zip(&mut points).zip(&mut welch) {
                    if t >= shown[0] && t <= shown[1] {
                        points.push((t, *y));
                    }
                    if let Some(w) = welch.as_mut().filter(|_| t >= from && t <= to) {
                        w.push(*y);
                    }
                }
            })?;
            let psd = welch.into_iter().map(|w| {
                w.map(|w| w.psd())
                    .unwrap_or_default()
                    .into_iter()
                    .filter(|&(f, g)| (PSD_BAND[0]..=PSD_BAND[1]).contains(&f) && g > 0.0)
                    .collect::<Vec<_>>()
            });
            panel.push(points.into_iter().zip(psd).collect());
        }
        traces.push(panel);
    }
    // One road needs no panel title (its label would only say "road").
    let titled = |label: &String| if picked.len() > 1 { label.clone() } else { String::new() };
    for (k, (column, y_label, name, psd_unit)) in signals.into_iter().enumerate() {
        let mut time_panels = Vec::new();
        let mut psd_panels = Vec::new();
        for ((label, members), panel) in picked.iter().zip(&mut traces) {
            let mut time_curves = Vec::new();
            let mut psd_curves = Vec::new();
            for (s, run) in members.iter().zip(panel.iter_mut()) {
                let (points, psd) = std::mem::take(&mut run[k]);
                let curve =
                    |points| Curve { label: s.configuration.clone(), points, reference: false, points_only: false, key: None };
                time_curves.push(curve(points));
                if !psd.is_empty() {
                    psd_curves.push(curve(psd));
                }
            }
            time_panels.push(Panel {
                title: titled(label),
                y_label: y_label.into(),
                curves: time_curves,
                markers: false,
            });
            // Above the road's band the responses fall by ten decades or more: drawn whole, they
            // squeeze the band where the suspensions differ into the top of the panel.
            let peak = psd_curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).fold(0.0, f64::max);
            for c in &mut psd_curves {
                c.points.retain(|p| p.1 >= peak * PSD_FLOOR);
            }
            if !psd_unit.is_empty() {
                let y = format!("PSD of {} ({psd_unit})", name.to_lowercase());
                psd_panels.push(Panel {
                    title: titled(label),
                    y_label: y,
                    curves: psd_curves,
                    markers: false,
                });
            }
        }
        let id = format!("{base_id}-{}", slug(column));
        let chart = Chart {
            id: id.clone(),
            x_label: "Time t (s)".into(),
            panels: time_panels,
            layered: true,
            log_axes: false,
            x_ticks: Vec::new(),
        };
        let caption = format!(
            "{name} against time over {} s from t = {} s{which}: {}",
            input(shown[1] - shown[0]),
            input(shown[0]),
            o.title
        );
        let mut fig = figure(report, &id, "", caption, chart)?;
        fig.notes.push(format!(
            "A few seconds of the response, to see its character; the whole record from t = {} to {} s is what the metrics{} measure.",
            input(from),
            input(to),
            if psd_unit.is_empty() { "" } else { " and the PSD below" }
        ));
        figures.push(fig);
        if psd_panels.iter().any(|p| !p.curves.is_empty()) {
            let id = format!("{base_id}-{}-psd", slug(column));
            let chart = Chart {
                id: id.clone(),
                x_label: "Frequency f (Hz)".into(),
                panels: psd_panels,
                layered: true,
                log_axes: true,
                x_ticks: Vec::new(),
            };
            let caption = format!(
                "Power spectral density of the {} from t = {} to {} s{which}, log-log: {}",
                name.to_lowercase(),
                input(from),
                input(to),
                o.title
            );
            let mut fig = figure(report, &id, "", caption, chart)?;
            fig.notes.push(format!(
                "Welch's estimate: Hann-windowed segments of {PSD_SEGMENT} samples ({} s, {} Hz apart), half overlapping, averaged, drawn down to six decades below each panel's peak. Its integral over frequency is the signal's variance, so where the curves part is where a suspension changes the RMS; the body mode is near 1 Hz, the wheel hop near 10 Hz.",
                input(PSD_SEGMENT as f64 / rate),
                input(rate / PSD_SEGMENT as f64)
            ));
            figures.push(fig);
        }
    }
    Ok(Some(figures))
}

/// One signal of one drawn run: its points over the shown seconds, and its PSD (empty for the
/// inertance).
type Trace = (Vec<(f64, f64)>, Vec<(f64, f64)>);

/// Calls `f(t, values)` for every sample of a series, the values of `columns` in order: from
/// its frame, or a chunk at a time from the cache for a long record (whose frame is only a plot
/// subsample).
fn each_row(
    o: &StudyOutput,
    s: &Series,
    columns: &[&str],
    f: &mut dyn FnMut(f64, &[f64]),
) -> Result<(), ReportError> {
    let mut read = |frame: &polars::prelude::DataFrame| -> Result<(), String> {
        let values = |name: &str| -> Result<Vec<f64>, String> {
            crate::results::column(frame, name).map_err(|e| format!("column `{name}`: {e}"))
        };
        let times = values("time")?;
        let ys: Vec<Vec<f64>> = columns.iter().map(|c| values(c)).collect::<Result<_, _>>()?;
        let mut row = vec![0.0; columns.len()];
        for (i, &t) in times.iter().enumerate() {
            for (slot, y) in row.iter_mut().zip(&ys) {
                *slot = y[i];
            }
            f(t, &row);
        }
        Ok(())
    };
    match &s.source {
        Some(source) => source.for_each(&mut read),
        None => read(&s.frame),
    }
    .map_err(|e| data_err(o, format!("series `{}`: {e}", s.label)))
}
