//! Line charts as SVG strings (plotters' SVG backend): panels of curves, their legend, log axes
//! where data span decades, and the sentence on curves drawn over each other. It knows nothing
//! of reports: a chart is drawn from the labels and points it is given (the report makes the
//! labels readable, `report::data::figure`, and places the SVG).
//!
//! No font feature is needed: the SVG backend writes `<text>` elements and leaves the glyphs
//! to the browser; plotters only estimates text extents to size the label areas. The legend is
//! drawn in a strip below the plot so it can never hide a curve.

use crate::format::{lower_first, significant};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// plotters could not draw a chart.
#[derive(Debug, thiserror::Error)]
#[error("figure `{figure}`: {reason}")]
pub struct ChartError {
    pub figure: String,
    pub reason: String,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed in black: a reference (stated values to read ours against), not a result.
    pub reference: bool,
    /// Drawn as a marker at each point, not joined: samples (measured points beside a fitted
    /// line), at most [`MAX_MARKED`] of them, evenly spaced.
    pub points_only: bool,
    /// A colour per group and a dash and marker per variant, for more curves than colours.
    pub key: Option<Key>,
}

/// Tells curves apart when one colour each would repeat (15 curves, 7 colours): a colour per
/// `group` (a configuration), a dash pattern and marker shape per `variant` (a value of another
/// varied input). The legend then lists the groups and the variants, not every combination.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    pub group: String,
    pub variant: String,
}

/// One panel: a y axis and its curves (panels share the x axis label).
#[derive(Debug, Clone)]
pub struct Panel {
    /// Drawn above the panel when not empty (e.g. "First 0.3 s").
    pub title: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    /// Marks each point: for sweeps over a few discrete values.
    pub markers: bool,
}

/// A figure of one or more stacked panels.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Names the figure in error messages.
    pub id: String,
    pub x_label: String,
    pub panels: Vec<Panel>,
    /// Curves lie on top of each other (time responses): draw them in decreasing widths.
    pub layered: bool,
    /// Both axes logarithmic (gains against frequency): points with a coordinate <= 0 are left out.
    pub log_axes: bool,
    /// Labels of the x values 0, 1, 2, ... (a labelled input drawn against its labels, in
    /// order of value: ISO 8608 classes); empty for a numeric x axis.
    pub x_ticks: Vec<String>,
}

/// Drawing units per CSS pixel. plotters' SVG backend rounds coordinates to whole units, so
/// drawing at twice the size (the viewBox scales it to the page) halves the staircase of
/// nearly flat curves.
const S: u32 = 2;
/// Report width in CSS pixels times S; the SVG scales with the page (viewBox).
const WIDTH: u32 = 860 * S;
const PANEL_HEIGHT: u32 = 400 * S;
const SI: i32 = S as i32;
const FONT: &str = "sans-serif";
/// Okabe-Ito: distinguishable with the common colour-vision deficiencies.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];
/// How many curves get a colour each before colours would repeat.
pub const PALETTE_COLOURS: usize = PALETTE.len();
/// (dash, gap) in CSS pixels of a keyed curve's variant; the first is solid.
const DASHES: [(u32, u32); 5] = [(0, 0), (14, 6), (5, 5), (2, 4), (24, 5)];
/// (dash, gap) in CSS pixels of the n-th reference curve of a figure (all black).
const REFERENCE_DASHES: [(i32, i32); 4] = [(8, 6), (2, 4), (16, 4), (8, 3)];
/// Marker shapes, one per variant (the first the plain dot of unkeyed curves).
const MARKERS: usize = 5;
/// How many variants of a keyed chart its dashes and markers tell apart.
pub const VARIANT_LOOKS: usize = if DASHES.len() < MARKERS { DASHES.len() } else { MARKERS };

/// How one curve, or one legend entry, is drawn.
#[derive(Debug, Clone, Copy)]
struct Look {
    colour: RGBColor,
    width: u32,
    /// Index into DASHES.
    dash: usize,
    /// Marker shape index.
    marker: usize,
    reference: bool,
    points_only: bool,
}

/// The most markers a points-only curve draws (evenly taken): beyond it the markers merge.
pub const MAX_MARKED: usize = 240;

/// One legend entry: its text, how it is drawn, and whether it shows a marker.
struct Entry {
    label: String,
    look: Look,
    marker: bool,
}

/// Above this many points a curve is thinned (per-bucket min and max kept, so peaks survive).
const MAX_POINTS: usize = 2400;

impl Chart {
    /// Whether the x axis and each panel's y axis are logarithmic: when the chart asks for log
    /// axes, or where its positive data span more than [`LOG_DECADES`] (a linear axis would
    /// press all but the largest values onto its floor).
    fn log_scales(&self) -> (bool, Vec<bool>) {
        let points = || self.panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| &c.points));
        let log_x = self.x_ticks.is_empty() && (self.log_axes || spans_decades(points().map(|p| p.0)));
        let log_y = self
            .panels
            .iter()
            .map(|p| {
                self.log_axes || spans_decades(p.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)))
            })
            .collect();
        (log_x, log_y)
    }

    /// Where curves are drawn over each other, panel by panel: the curves whose values at the
    /// same x differ by less than [`COINCIDE_PX`] of a pixel of the panel's height, everywhere
    /// (a group) or, in a panel of marked points, over a run of at least [`PARTIAL_POINTS`] of
    /// them (a pair, the first curve hidden under the second there).
    fn overlaps(&self) -> Vec<Overlap<'_>> {
        let (_, log_y) = self.log_scales();
        let mut out = Vec::new();
        for (panel, &log_y) in self.panels.iter().zip(&log_y) {
            // On a log axis, a pixel is a ratio: curves compared in log10 of their values.
            let on_axis = |c: &Curve| -> Vec<(f64, f64)> {
                c.points.iter().map(|&(x, y)| (x, if log_y { y.log10() } else { y })).collect()
            };
            let curves: Vec<(&Curve, Vec<(f64, f64)>)> = panel
                .curves
                .iter()
                .filter(|c| !c.reference && !c.points.is_empty())
                .map(|c| (c, on_axis(c)))
                .collect();
            let ys = || curves.iter().flat_map(|(_, p)| p.iter().map(|p| p.1)).filter(|y| y.is_finite());
            let span = ys().fold(f64::NEG_INFINITY, f64::max) - ys().fold(f64::INFINITY, f64::min);
            if !span.is_finite() || span <= 0.0 {
                continue;
            }
            let pixel = COINCIDE_PX * span / (PANEL_HEIGHT / S) as f64;
            // Groups of curves coinciding everywhere: (members, largest difference from the first).
            let mut groups: Vec<(Vec<usize>, f64)> = Vec::new();
            for (i, (_, c)) in curves.iter().enumerate() {
                let within = |(g, _): &(Vec<usize>, f64)| {
                    let diffs = differences(&curves[g[0]].1, c)?;
                    let largest = diffs.iter().copied().filter(|d| d.is_finite()).fold(0.0, f64::max);
                    (largest < pixel).then_some(largest)
                };
                match groups.iter().position(|g| within(g).is_some()) {
                    Some(g) => {
                        let diff = within(&groups[g]).unwrap_or(0.0);
                        groups[g].0.push(i);
                        groups[g].1 = groups[g].1.max(diff);
                    }
                    None => groups.push((vec![i], 0.0)),
                }
            }
            let rounding = 1e-9 * span;
            for (members, diff) in &groups {
                if members.len() > 1 {
                    let members = members.iter().map(|&i| curves[i].0).collect();
                    out.push(Overlap {
                        panel,
                        log_y,
                        members,
                        run: None,
                        diff: *diff,
                        same: *diff <= rounding,
                    });
                }
            }
            // Pairs of curves of different groups that coincide over a run of their marked points
            // only: a sweep's values, each computed on its own (dense curves that merge where
            // every response tends to one limit, or a layered chart's curves drawn each in a
            // width of its own, are not said to).
            if self.layered || !panel.markers {
                continue;
            }
            // Pairs of curves of different groups that coincide over a run of x values only.
            let leaders: Vec<usize> = groups.iter().map(|(g, _)| g[0]).collect();
            for (n, &i) in leaders.iter().enumerate() {
                for &j in &leaders[n + 1..] {
                    let Some(diffs) = differences(&curves[i].1, &curves[j].1) else { continue };
                    let Some((from, to)) = longest_run(&diffs, pixel) else { continue };
                    let diff = diffs[from..=to].iter().copied().filter(|d| d.is_finite()).fold(0.0, f64::max);
                    let xs = (curves[i].1[from].0, curves[i].1[to].0);
                    let at_end = (from == 0, to + 1 == diffs.len());
                    out.push(Overlap {
                        panel,
                        log_y,
                        members: vec![curves[i].0, curves[j].0],
                        run: Some(Run { xs, at_end }),
                        diff,
                        same: diff <= rounding,
                    });
                }
            }
        }
        out
    }

    /// The caption's word on curves drawn over each other ([`Chart::overlaps`]): which, where,
    /// and their largest difference (in the panel's unit), which the figure cannot show.
    pub fn coincidences(&self) -> Vec<String> {
        self.overlaps()
            .into_iter()
            .map(|o| {
                let panel = o.panel;
                let unit = panel.y_label.rsplit_once('(').map_or("", |(_, u)| u.trim_end_matches(')'));
                let names: Vec<&str> = o.members.iter().map(|c| c.label.as_str()).collect();
                let (last, rest) = names.split_last().expect("two at least");
                let y = lower_first(panel.y_label.split(" (").next().unwrap_or(""));
                let difference = if o.log_y {
                    format!("{} %", significant(100.0 * (10f64.powf(o.diff) - 1.0), 2))
                } else {
                    format!("{} {unit}", significant(o.diff, 2)).trim_end().to_string()
                };
                let sentence = match &o.run {
                    // Differences at rounding level are no difference: the curves are the same.
                    None if o.same => format!("the {y} of {} and {last} are the same", rest.join(", ")),
                    None => format!(
                        "the {y} of {} and {last} coincide to within a pixel (largest difference {difference})",
                        rest.join(", ")
                    ),
                    Some(run) => {
                        let how = if o.same { "are the same".to_string() } else { "coincide".to_string() };
                        let there = if o.same { String::new() } else { format!(" (largest difference there {difference})") };
                        format!(
                            "the {y} of {} and {last} {how} {}{there}; {last} is drawn dashed over it",
                            rest.join(", "),
                            self.where_(run)
                        )
                    }
                };
                let sentence = match o.run {
                    None => format!("{sentence}, so one curve hides the others."),
                    Some(_) => format!("{sentence}."),
                };
                match panel.title.is_empty() {
                    true => sentence[..1].to_uppercase() + &sentence[1..],
                    false => format!("{}: {sentence}", panel.title),
                }
            })
            .collect()
    }

    /// "from k = 40000 N/m", "up to ...", "from ... to ...": a run of x values in the x axis'
    /// symbol and unit (its label "<name> (<unit>)"), or its tick labels.
    fn where_(&self, run: &Run) -> String {
        let (name, unit) = match self.x_label.rsplit_once(" (") {
            Some((name, unit)) => (name, format!(" {}", unit.trim_end_matches(')'))),
            None => (self.x_label.as_str(), String::new()),
        };
        let symbol = name.rsplit(' ').next().unwrap_or(name);
        let at = |x: f64| match self.x_ticks.get(x.round().max(0.0) as usize) {
            Some(label) if !self.x_ticks.is_empty() => label.clone(),
            // The x value as the axis' data give it (40000, 0.25), not padded to a precision.
            _ => format!("{symbol} = {}{unit}", format!("{x:.5e}").parse::<f64>().unwrap_or(x)),
        };
        match run.at_end {
            (false, true) => format!("from {}", at(run.xs.0)),
            (true, false) => format!("up to {}", at(run.xs.1)),
            _ => format!("from {} to {}", at(run.xs.0), at(run.xs.1)),
        }
    }

    /// Draws the chart and returns the SVG document.
    pub fn to_svg(&self) -> Result<String, ChartError> {
        let entries = self.legend();
        let labels: Vec<&str> = entries.iter().map(|e| e.label.as_str()).collect();
        let legend_rows = legend_layout(&labels).last().map_or(0, |(row, _)| row + 1);
        let legend_height = if labels.len() > 1 || labels.iter().any(|l| !l.is_empty()) {
            (12 + 24 * legend_rows as u32) * S
        } else {
            0
        };
        let height = PANEL_HEIGHT * self.panels.len().max(1) as u32 + legend_height;
        let mut svg = String::new();
        self.draw(&mut svg, height, legend_height, &entries)
            .map_err(|reason| ChartError { figure: self.id.clone(), reason })?;
        // Drawn at S units per pixel: the root element gets the size in CSS pixels, the viewBox
        // keeps the drawing units, so viewers that honour width/height show it at report width.
        let opening = format!("<svg width=\"{WIDTH}\" height=\"{height}\" ");
        let sized = format!("<svg width=\"{}\" height=\"{}\" ", WIDTH / S, height / S);
        match svg.strip_prefix(&opening) {
            Some(rest) => Ok(sized + rest),
            None => Err(ChartError { figure: self.id.clone(), reason: "unexpected SVG header".into() }),
        }
    }

    /// The distinct labels of unkeyed curves, and the groups and variants of keyed ones, each in
    /// order of first appearance.
    fn names(&self) -> Names<'_> {
        let curves = || self.panels.iter().flat_map(|p| &p.curves);
        let keys = || curves().filter_map(|c| c.key.as_ref());
        Names {
            labels: first_seen(curves().filter(|c| c.key.is_none()).map(|c| c.label.as_str())),
            references: first_seen(curves().filter(|c| c.reference).map(|c| c.label.as_str())),
            groups: first_seen(keys().map(|k| k.group.as_str())),
            variants: first_seen(keys().map(|k| k.variant.as_str())),
            // A curve drawn over another over part of the x axis is dashed, so the one under
            // shows through (a keyed curve's dash is its variant's, and stays).
            dashed: self
                .overlaps()
                .into_iter()
                .filter(|o| o.run.is_some())
                .filter_map(|o| o.members.last().filter(|c| c.key.is_none()).map(|c| c.label.as_str()))
                .collect(),
        }
    }

    /// How `curve` is drawn: its label's colour, or its group's colour and its variant's dash
    /// and marker.
    fn look(&self, curve: &Curve, names: &Names) -> Look {
        let at = |list: &[&str], s: &str| list.iter().position(|l| *l == s).unwrap_or(0);
        let (colour, variant, count) = match &curve.key {
            Some(k) => (at(&names.groups, &k.group), at(&names.variants, &k.variant), names.groups.len()),
            // References are black; each its own dash, so two are told apart.
            None if curve.reference => (0, at(&names.references, &curve.label), 1),
            None => {
                let dashed = names.dashed.contains(&curve.label.as_str());
                (at(&names.labels, &curve.label), usize::from(dashed), names.labels.len())
            }
        };
        Look {
            colour: PALETTE[colour % PALETTE.len()],
            width: stroke(colour, count, self.layered),
            dash: variant % DASHES.len(),
            marker: variant % MARKERS,
            reference: curve.reference,
            points_only: curve.points_only,
        }
    }

    /// The legend: each unkeyed label with its curve's look, then each group in its colour and
    /// each variant in black with its dash (and marker, when the panels mark points).
    fn legend(&self) -> Vec<Entry> {
        let names = self.names();
        let marked = self.panels.iter().any(|p| p.markers);
        let curves = || self.panels.iter().flat_map(|p| &p.curves);
        let mut entries = Vec::new();
        for label in &names.labels {
            if let Some(c) = curves().find(|c| c.key.is_none() && c.label == *label) {
                entries.push(Entry {
                    label: label.to_string(),
                    look: self.look(c, &names),
                    marker: c.points_only,
                });
            }
        }
        for (g, group) in names.groups.iter().enumerate() {
            let look = Look {
                colour: PALETTE[g % PALETTE.len()],
                width: stroke(g, names.groups.len(), self.layered),
                dash: 0,
                marker: 0,
                reference: false,
                points_only: false,
            };
            entries.push(Entry { label: group.to_string(), look, marker: false });
        }
        for (v, variant) in names.variants.iter().enumerate() {
            let look = Look {
                colour: BLACK,
                width: 2 * S,
                dash: v % DASHES.len(),
                marker: v % MARKERS,
                reference: false,
                points_only: false,
            };
            entries.push(Entry { label: variant.to_string(), look, marker: marked });
        }
        entries
    }

    fn draw(
        &self,
        svg: &mut String,
        height: u32,
        legend_height: u32,
        entries: &[Entry],
    ) -> Result<(), String> {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        let names = self.names();
        let labels: Vec<&str> = entries.iter().map(|e| e.label.as_str()).collect();
        // Log axes (asked for, or over more than LOG_DECADES of positive data): the panels are
        // drawn in log10 coordinates, ticks labelled with 10^v.
        let (log_x, log_y) = self.log_scales();
        let panels: Vec<Panel> =
            self.panels.iter().zip(&log_y).map(|(p, &log_y)| log10_panel(p, log_x, log_y)).collect();
        let root = SVGBackend::with_string(svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plots, legend) = root.split_vertically(height - legend_height);
        let areas = plots.split_evenly((self.panels.len().max(1), 1));
        for ((area, panel), &log_y) in areas.iter().zip(&panels).zip(&log_y) {
            let (mut x_range, y_range) = ranges(panel)?;
            if !self.x_ticks.is_empty() {
                // Room each side for the first and last label.
                x_range = -0.25..(self.x_ticks.len() as f64 - 0.75);
            }
            let (xr, yr) = (x_range.clone(), y_range.clone());
            let (x_decimals, y_decimals) = (tick_decimals(&x_range), tick_decimals(&y_range));
            let mut builder = ChartBuilder::on(area);
            if !panel.title.is_empty() {
                builder.caption(panel.title.as_str(), (FONT, 17 * S));
            }
            let mut chart = builder
                .margin_top(12 * S)
                .margin_right(24 * S)
                .margin_left(8 * S)
                .x_label_area_size(52 * S)
                .y_label_area_size(84 * S)
                .build_cartesian_2d(x_range, y_range)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style((FONT, 15 * S))
                .axis_desc_style((FONT, axis_title_size(&panel.y_label, !panel.title.is_empty())))
                .light_line_style(RGBColor(244, 244, 244))
                .bold_line_style(RGBColor(220, 220, 220))
                .max_light_lines(4)
                .x_labels(10)
                .y_labels(8)
                .x_label_formatter(&|v| match self.x_ticks.is_empty() {
                    // A labelled axis names its values at 0, 1, 2, ... and nothing between.
                    false if (v - v.round()).abs() < 1e-9 && *v >= 0.0 => {
                        self.x_ticks.get(v.round() as usize).cloned().unwrap_or_default()
                    }
                    false => String::new(),
                    true if log_x => log_tick(*v, &xr),
                    true => tick(*v, x_decimals),
                })
                .y_label_formatter(&|v| if log_y { log_tick(*v, &yr) } else { tick(*v, y_decimals) })
                .draw()
                .map_err(|e| err(&e))?;
            for curve in &panel.curves {
                let look = self.look(curve, &names);
                if curve.reference {
                    let (dash, gap) = REFERENCE_DASHES[look.dash % REFERENCE_DASHES.len()];
                    let dash = DashedLineSeries::new(
                        visible(&curve.points, &xr, &yr),
                        dash * SI,
                        gap * SI,
                        reference_style(),
                    );
                    chart.draw_series(dash).map_err(|e| err(&e))?;
                    continue;
                }
                let style = look.colour.stroke_width(look.width);
                let points = visible(&curve.points, &xr, &yr);
                if curve.points_only {
                    let every = points.len().div_ceil(MAX_MARKED).max(1);
                    for &p in points.iter().step_by(every) {
                        draw_marker(chart.plotting_area(), p, &look)?;
                    }
                    continue;
                }
                match DASHES[look.dash] {
                    (0, _) => chart.draw_series(LineSeries::new(thin(&points), style)).map(|_| ()),
                    (dash, gap) => chart
                        .draw_series(DashedLineSeries::new(thin(&points), dash * S, gap * S, style))
                        .map(|_| ()),
                }
                .map_err(|e| err(&e))?;
                if panel.markers {
                    for &p in &points {
                        draw_marker(chart.plotting_area(), p, &look)?;
                    }
                }
            }
        }
        if legend_height > 0 {
            for (entry, (row, x)) in entries.iter().zip(legend_layout(&labels)) {
                let y = (14 + 24 * row as i32) * SI;
                let pattern = if entry.look.reference {
                    let (dash, gap) = REFERENCE_DASHES[entry.look.dash % REFERENCE_DASHES.len()];
                    (dash as u32, gap as u32)
                } else {
                    DASHES[entry.look.dash]
                };
                let segments: Vec<(i32, i32)> = match pattern {
                    _ if entry.look.points_only => Vec::new(),
                    (0, _) => vec![(x, x + 28 * SI)],
                    (dash, gap) => (0..)
                        .map(|k| x + k * (dash + gap) as i32 * SI)
                        .take_while(|x0| *x0 < x + 28 * SI)
                        .map(|x0| (x0, (x0 + dash as i32 * SI).min(x + 28 * SI)))
                        .collect(),
                };
                let style = if entry.look.reference {
                    reference_style()
                } else {
                    entry.look.colour.stroke_width(entry.look.width + S)
                };
                for (x0, x1) in segments {
                    legend.draw(&PathElement::new(vec![(x0, y), (x1, y)], style)).map_err(|e| err(&e))?;
                }
                if entry.marker {
                    draw_marker(&legend, (x + 14 * SI, y), &entry.look)?;
                }
                legend
                    .draw(&Text::new(
                        entry.label.clone(),
                        (x + 36 * SI, y),
                        (FONT, 16 * S).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center)),
                    ))
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }
}

/// The distinct names a chart's curves are told apart by (`Chart::names`).
struct Names<'a> {
    labels: Vec<&'a str>,
    /// The labels of reference curves (also in `labels`): each gets its own dash.
    references: Vec<&'a str>,
    groups: Vec<&'a str>,
    variants: Vec<&'a str>,
    /// Unkeyed curves drawn dashed: over another curve over part of the x axis.
    dashed: Vec<&'a str>,
}

/// The distinct items in order of first appearance.
pub(crate) fn first_seen<'a>(items: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    items.fold(Vec::new(), |mut seen, l| {
        if !seen.contains(&l) {
            seen.push(l);
        }
        seen
    })
}

/// The axis titles' font size of a panel: 17 px, or less for a y title too long for the panel.
/// The title runs along the plot's height, centred on it, and may reach into the margin above
/// and as far below; past that it is cut at the panel's top. Glyphs are taken as 0.5 em wide
/// on average (sans-serif text measures about 0.46 em in Chromium).
fn axis_title_size(y_label: &str, titled: bool) -> u32 {
    let room = PANEL_HEIGHT - 52 * S + 12 * S - if titled { 28 * S } else { 0 };
    let chars = y_label.chars().count().max(1) as f64;
    let fits = (f64::from(room) / (0.5 * chars)) as u32;
    fits.clamp(12 * S, 17 * S)
}

/// Marks one point in `look`'s colour and shape: dot, triangle, square, cross, ring.
fn draw_marker<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    look: &Look,
) -> Result<(), String> {
    let (filled, line) = (look.colour.filled(), look.colour.stroke_width(S));
    let r = 4 * SI;
    match look.marker {
        0 => area.draw(&Circle::new(at, 4 * S, filled)),
        1 => area.draw(&TriangleMarker::new(at, 5 * SI, filled)),
        2 => area.draw(&(EmptyElement::at(at) + Rectangle::new([(-r, -r), (r, r)], filled))),
        3 => area.draw(&Cross::new(at, r, line)),
        _ => area.draw(&Circle::new(at, 4 * S, line)),
    }
    .map_err(|e| e.to_string())
}

/// Curves closer than this fraction of a pixel everywhere are said to coincide.
const COINCIDE_PX: f64 = 1.0;

/// Curves that coincide over fewer x values than this are not said to (they cross).
const PARTIAL_POINTS: usize = 3;

/// Curves of a panel drawn over each other (`Chart::overlaps`).
struct Overlap<'a> {
    panel: &'a Panel,
    log_y: bool,
    /// In drawing order: the last is drawn over the others.
    members: Vec<&'a Curve>,
    /// Where they coincide, when not everywhere.
    run: Option<Run>,
    /// Their largest difference there, in axis units (log10 on a log axis).
    diff: f64,
    /// The difference is rounding: the curves are the same there.
    same: bool,
}

/// A run of x values where two curves coincide: its first and last x, and whether it starts at
/// the first x and ends at the last.
struct Run {
    xs: (f64, f64),
    at_end: (bool, bool),
}

/// |a - b| at each x of two curves over the same x values; `None` when their x values differ.
fn differences(a: &[(f64, f64)], b: &[(f64, f64)]) -> Option<Vec<f64>> {
    if a.len() != b.len() || a.iter().zip(b).any(|(p, q)| p.0 != q.0) {
        return None;
    }
    Some(a.iter().zip(b).map(|(p, q)| (p.1 - q.1).abs()).collect())
}

/// The longest run of consecutive differences below `pixel` (NaN counts as apart), as its
/// first and last index, when it is at least [`PARTIAL_POINTS`] long and not everything.
fn longest_run(diffs: &[f64], pixel: f64) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    let mut start = None;
    for (i, d) in diffs.iter().enumerate() {
        if *d < pixel {
            let from = *start.get_or_insert(i);
            if best.is_none_or(|(a, b)| i - from > b - a) {
                best = Some((from, i));
            }
        } else {
            start = None;
        }
    }
    best.filter(|(a, b)| b - a + 1 >= PARTIAL_POINTS && b - a + 1 < diffs.len())
}

/// Positive data spanning more than this many decades get a log axis.
const LOG_DECADES: f64 = 2.0;

/// Whether finite `values` are all positive and span more than [`LOG_DECADES`].
pub(crate) fn spans_decades(values: impl Iterator<Item = f64>) -> bool {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for v in values.filter(|v| v.is_finite()) {
        if v <= 0.0 {
            return false;
        }
        (lo, hi) = (lo.min(v), hi.max(v));
    }
    hi > 0.0 && (hi / lo).log10() > LOG_DECADES
}

/// A panel with its log axes in log10 coordinates (points <= 0 on one have no place on it).
fn log10_panel(panel: &Panel, log_x: bool, log_y: bool) -> Panel {
    let on = |v: f64, log: bool| if log { (v > 0.0).then(|| v.log10()) } else { Some(v) };
    let curves = panel
        .curves
        .iter()
        .map(|c| Curve {
            points: c.points.iter().filter_map(|&(x, y)| Some((on(x, log_x)?, on(y, log_y)?))).collect(),
            ..c.clone()
        })
        .collect();
    Panel { curves, ..panel.clone() }
}

/// The label of a log axis tick at log10 value `v` on an axis spanning `range` (log10). An axis
/// over a decade or more labels the decades only (0.1, 1, 10, ..., 10⁴ and beyond as powers),
/// as log paper does: plotters' ticks fall at 10^0.5 steps too, and "3.16" reads as data.
/// A narrower axis labels every tick with three significant figures.
fn log_tick(v: f64, range: &std::ops::Range<f64>) -> String {
    if range.end - range.start >= 1.0 {
        let k = v.round();
        if (v - k).abs() > 1e-6 {
            return String::new();
        }
        return decade(k as i32);
    }
    let x = 10f64.powf(v);
    let decimals = (2.0 - x.log10().floor()).clamp(0.0, 12.0) as usize;
    tick(x, decimals)
}

/// 10^k as printed on an axis: plain from 0.001 to 1000, else 10 with a superscript power.
fn decade(k: i32) -> String {
    if (-3..=3).contains(&k) {
        return tick(10f64.powi(k), (-k).max(0) as usize);
    }
    const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let power: String =
        k.unsigned_abs().to_string().chars().map(|d| SUPERSCRIPT[d as usize - '0' as usize]).collect();
    format!("10{}{power}", if k < 0 { "⁻" } else { "" })
}

fn reference_style() -> ShapeStyle {
    BLACK.stroke_width(2 * S)
}

/// Line width of curve `index` of `count`. In a layered chart later curves are drawn thinner,
/// on top, so curves that coincide (three step responses near t = 1 s) stay visible.
fn stroke(index: usize, count: usize, layered: bool) -> u32 {
    S * if layered && count > 1 { (4 - index.min(2)) as u32 } else { 2 }
}

/// Decimals that tell ticks about a tenth of the axis apart: 0 for a 70 kg span, 2 for 0.3 s.
fn tick_decimals(range: &std::ops::Range<f64>) -> usize {
    let step = (range.end - range.start).abs() / 10.0;
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (-step.log10()).ceil().clamp(0.0, 9.0) as usize
}

/// A tick label: fixed decimals, then trailing zeros dropped ("20", "0.05", "1.965").
fn tick(v: f64, decimals: usize) -> String {
    let s = crate::format::fixed(v, decimals);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// (row, x) of each legend entry: entries flow left to right and wrap at the figure width.
fn legend_layout(labels: &[&str]) -> Vec<(usize, i32)> {
    let mut out = Vec::with_capacity(labels.len());
    let left = 92 * SI;
    let (mut row, mut x) = (0, left);
    for label in labels {
        // ~8 px per character at 16 px sans-serif, plus the swatch and a gap.
        let width = (36 + 8 * label.chars().count() as i32 + 28) * SI;
        if x + width > WIDTH as i32 && x > left {
            row += 1;
            x = left;
        }
        out.push((row, x));
        x += width;
    }
    out
}

/// The data's extent with a little room, never empty.
fn ranges(panel: &Panel) -> Result<(std::ops::Range<f64>, std::ops::Range<f64>), String> {
    let points =
        || panel.curves.iter().flat_map(|c| c.points.iter()).filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in points() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(format!("panel `{}` has no finite points", panel.y_label));
    }
    let (x0, x1) = axis(x0, x1, 0.0);
    let (y0, y1) = axis(y0, y1, 0.05);
    Ok((x0..x1, y0..y1))
}

/// The largest magnitude an axis reaches; a value beyond it is drawn at the edge. Far enough
/// from f64::MAX that the span, the padding and plotters' tick search cannot overflow (an
/// infinite span sends that search into an endless loop).
const AXIS_LIMIT: f64 = 1e300;
/// The smallest span an axis has: plotters divides its tick scale by ten until the ticks are
/// dense enough, and a span near the subnormal range divides it to zero (another endless
/// loop). No quantity the reports plot comes near it.
const MIN_SPAN: f64 = 1e-200;

/// An axis from the data's extent `lo..=hi` (finite) with `pad` of room each side: finite,
/// clamped to +-AXIS_LIMIT, and at least MIN_SPAN (and a billionth of its magnitude, below
/// which ticks would not differ) wide, centred on a flat line.
fn axis(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    let (lo, hi) = (lo.clamp(-AXIS_LIMIT, AXIS_LIMIT), hi.clamp(-AXIS_LIMIT, AXIS_LIMIT));
    let magnitude = lo.abs().max(hi.abs());
    let span = hi - lo;
    if span > MIN_SPAN && span > magnitude * 1e-9 {
        return (lo - pad * span, hi + pad * span);
    }
    let mid = lo / 2.0 + hi / 2.0;
    let half = (mid.abs() * 0.05).max(MIN_SPAN);
    (mid - half, mid + half)
}

/// The points of a curve that can be drawn, each held inside the panel's ranges (a value
/// clamped off the axis is drawn at its edge, not outside the plot).
fn visible(points: &[(f64, f64)], x: &std::ops::Range<f64>, y: &std::ops::Range<f64>) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter(|(px, py)| px.is_finite() && py.is_finite())
        .map(|&(px, py)| (px.clamp(x.start, x.end), py.clamp(y.start, y.end)))
        .collect()
}

/// Keeps at most about MAX_POINTS points: each bucket contributes its minimum and maximum in
/// their original order, so spikes (the step's first peak) are drawn at full height.
fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let finite = points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite());
    if points.len() <= MAX_POINTS {
        return finite.collect();
    }
    let finite: Vec<(f64, f64)> = finite.collect();
    let bucket = finite.len().div_ceil(MAX_POINTS / 2);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for chunk in finite.chunks(bucket) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        out.push(chunk[lo.min(hi)]);
        if lo != hi {
            out.push(chunk[lo.max(hi)]);
        }
    }
    if let (Some(last), Some(&end)) = (out.last(), finite.last()) {
        if *last != end {
            out.push(end);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_within_a_pixel_are_said_to_coincide() {
        let curve = |label: &str, ys: &[f64]| Curve {
            label: label.into(),
            points: ys.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect(),
            reference: false,
            points_only: false,
            key: None,
        };
        let chart = |curves: Vec<Curve>| Chart {
            id: "t".into(),
            x_label: String::new(),
            panels: vec![Panel {
                title: String::new(),
                y_label: "Body acceleration (m/s²)".into(),
                curves,
                markers: false,
            }],
            layered: true,
            log_axes: false,
            x_ticks: Vec::new(),
        };
        // A span of 4 over 400 px: a pixel is 0.01; A and B differ by 0.004 at most, C by 1.
        let c = chart(vec![
            curve("A", &[0.0, 4.0, 1.0]),
            curve("B", &[0.0, 4.004, 1.0]),
            curve("C", &[1.0, 3.0, 0.0]),
        ]);
        assert_eq!(
            c.coincidences(),
            ["The body acceleration of A and B coincide to within a pixel (largest difference 0.0040 m/s²), so one curve hides the others."]
        );
        // A curve joins the group it coincides with, not merely the first it can be compared to.
        let c = chart(vec![curve("A", &[0.0, 4.0]), curve("B", &[1.0, 3.0]), curve("C", &[1.0, 3.001])]);
        assert_eq!(c.coincidences().len(), 1);
        assert!(c.coincidences()[0].contains("of B and C coincide"), "{:?}", c.coincidences());
        // Equal curves are said to be the same, not to differ by a rounding error.
        let same = chart(vec![curve("A", &[0.0, 4.0]), curve("B", &[0.0, 4.0 + 1e-12])]);
        assert!(same.coincidences()[0].contains("of A and B are the same"), "{:?}", same.coincidences());
        // Curves at other x values are not compared; apart, nothing is said.
        let apart = chart(vec![curve("A", &[0.0, 4.0]), curve("C", &[1.0, 3.0])]);
        assert!(apart.coincidences().is_empty());
    }

    #[test]
    fn curves_coinciding_over_part_of_the_axis_are_said_and_the_upper_dashed() {
        let curve = |label: &str, ys: &[f64]| Curve {
            label: label.into(),
            points: ys.iter().enumerate().map(|(i, &y)| (10.0 * i as f64, y)).collect(),
            reference: false,
            points_only: false,
            key: None,
        };
        let chart = |curves: Vec<Curve>| Chart {
            id: "t".into(),
            x_label: "Spring stiffness k (N/m)".into(),
            panels: vec![Panel {
                title: String::new(),
                y_label: "Body acceleration (m/s²)".into(),
                curves,
                markers: true,
            }],
            layered: false,
            log_axes: false,
            x_ticks: Vec::new(),
        };
        // A span of 4 over 400 px: a pixel is 0.01. B lies on A from x = 20 on (differing by
        // 0.003 at most there), below it before; C is apart everywhere.
        let c = chart(vec![
            curve("A", &[1.0, 2.0, 3.0, 4.0, 5.0]),
            curve("B", &[1.5, 2.5, 3.003, 4.0, 5.0]),
            curve("C", &[2.0, 4.0, 1.0, 2.0, 1.0]),
        ]);
        assert_eq!(
            c.coincidences(),
            ["The body acceleration of A and B coincide from k = 20 N/m (largest difference there 0.0030 m/s²); B is drawn dashed over it."]
        );
        let names = c.names();
        assert_eq!(names.dashed, ["B"]);
        let look =
            |label: &str| c.look(c.panels[0].curves.iter().find(|x| x.label == label).unwrap(), &names);
        assert_eq!((look("A").dash, look("B").dash, look("C").dash), (0, 1, 0));
        assert_ne!(look("A").marker, look("B").marker);
        // Up to a value, and between two.
        let c = chart(vec![curve("A", &[1.0, 2.0, 3.0, 4.0, 5.0]), curve("B", &[1.0, 2.0, 3.0, 4.5, 5.5])]);
        assert!(c.coincidences()[0].contains("are the same up to k = 20 N/m;"), "{:?}", c.coincidences());
        let c = chart(vec![curve("A", &[1.0, 2.0, 3.0, 4.0, 5.0]), curve("B", &[0.0, 2.0, 3.0, 4.0, 5.5])]);
        assert!(c.coincidences()[0].contains("from k = 10 N/m to k = 30 N/m"), "{:?}", c.coincidences());
        // Crossing at one or two x values is not coinciding.
        let c = chart(vec![curve("A", &[1.0, 2.0, 3.0, 4.0, 5.0]), curve("B", &[0.0, 2.0, 3.0, 4.5, 5.5])]);
        assert!(c.coincidences().is_empty(), "{:?}", c.coincidences());
        assert!(c.names().dashed.is_empty());
    }

    #[test]
    fn a_long_y_title_gets_a_smaller_font_to_fit_its_panel() {
        assert_eq!(axis_title_size("Body acceleration (m/s²)", false), 17 * S);
        let long = "Improvement in J1, body acceleration over conventional (%)";
        let size = axis_title_size(long, false);
        assert!((12 * S..17 * S).contains(&size), "{size}");
        // Its estimated length fits the plot's height.
        assert!(0.5 * long.chars().count() as f64 * f64::from(size) <= f64::from(PANEL_HEIGHT - 40 * S));
        assert!(axis_title_size(long, true) <= size);
    }

    #[test]
    fn positive_data_over_more_than_two_decades_get_a_log_axis() {
        assert!(spans_decades([0.5, 3.0, 80.0].into_iter()));
        assert!(!spans_decades([0.5, 3.0, 40.0].into_iter()));
        // A zero or a negative value has no place on a log axis.
        assert!(!spans_decades([0.0, 1.0, 1e6].into_iter()));
        assert!(!spans_decades([-1.0, 1e6].into_iter()));
        assert!(!spans_decades(std::iter::empty()));
        let chart = |ys: Vec<f64>| Chart {
            id: "t".into(),
            x_label: String::new(),
            panels: vec![Panel {
                title: String::new(),
                y_label: String::new(),
                curves: vec![Curve {
                    label: String::new(),
                    points: ys.into_iter().enumerate().map(|(i, y)| (i as f64, y)).collect(),
                    reference: false,
                    points_only: false,
                    key: None,
                }],
                markers: false,
            }],
            layered: false,
            log_axes: false,
            x_ticks: Vec::new(),
        };
        assert_eq!(chart(vec![1.0, 10.0, 1000.0]).log_scales(), (false, vec![true]));
        assert_eq!(chart(vec![1.0, 10.0, 50.0]).log_scales(), (false, vec![false]));
        assert!(chart(vec![1.0, 10.0, 1000.0]).to_svg().is_ok());
    }

    #[test]
    fn thinning_keeps_spikes_and_ends() {
        let mut points: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, 0.0)).collect();
        points[5_001].1 = 7.0;
        let thinned = thin(&points);
        assert!(thinned.len() <= MAX_POINTS + 1, "{}", thinned.len());
        assert!(thinned.contains(&(5_001.0, 7.0)));
        assert_eq!(thinned.first(), Some(&(0.0, 0.0)));
        assert_eq!(thinned.last(), Some(&(9_999.0, 0.0)));
    }

    #[test]
    fn chart_escapes_labels_and_has_a_viewbox() {
        let chart = Chart {
            id: "t".into(),
            x_label: "x <m>".into(),
            layered: false,
            log_axes: false,
            x_ticks: Vec::new(),
            panels: vec![Panel {
                title: String::new(),
                y_label: "y".into(),
                curves: vec![Curve {
                    label: "<script>".into(),
                    points: vec![(0.0, 1.0), (1.0, 2.0)],
                    reference: false,
                    points_only: false,
                    key: None,
                }],
                markers: true,
            }],
        };
        let svg = chart.to_svg().unwrap();
        assert!(
            svg.starts_with(&format!(
                "<svg width=\"{}\" height=\"{}\" viewBox=\"0 0 {WIDTH} {}\"",
                WIDTH / S,
                (PANEL_HEIGHT + 36 * S) / S,
                PANEL_HEIGHT + 36 * S
            )),
            "{}",
            &svg[..120]
        );
        assert!(svg.contains("&lt;script&gt;"));
        assert!(!svg.contains("<script>"));
    }

    #[test]
    fn ticks_have_as_many_decimals_as_the_span_needs() {
        assert_eq!(tick(270.0, tick_decimals(&(260.0..335.0))), "270");
        assert_eq!(tick(0.05, tick_decimals(&(0.0..0.3))), "0.05");
        assert_eq!(tick(1.965, tick_decimals(&(1.96..1.98))), "1.965");
        assert_eq!(tick(-0.0, 2), "0");
    }

    #[test]
    fn extreme_ranges_on_both_axes_draw_quickly() {
        let extremes: [&[f64]; 9] = [
            &[f64::MAX, f64::MAX],
            &[-f64::MAX, f64::MAX],
            &[1.79e308, 1.0],
            &[5e-324, 5e-324],
            &[0.0, 5e-324],
            &[1e-300, 2e-300],
            &[1e20, 1e20 + 16384.0],
            &[0.0, 0.0],
            &[f64::NAN, 1.0, f64::INFINITY],
        ];
        let charts: Vec<Chart> = extremes
            .iter()
            .flat_map(|xs| {
                extremes.iter().map(move |ys| Chart {
                    id: "extreme".into(),
                    x_label: "x".into(),
                    layered: false,
                    log_axes: false,
                    x_ticks: Vec::new(),
                    panels: vec![Panel {
                        title: String::new(),
                        y_label: "y".into(),
                        markers: true,
                        curves: vec![Curve {
                            label: String::new(),
                            points: xs.iter().zip(ys.iter()).map(|(&x, &y)| (x, y)).collect(),
                            reference: false,
                            points_only: false,
                            key: None,
                        }],
                    }],
                })
            })
            .collect();
        // On a thread, so an endless tick search fails the test instead of hanging it.
        let (done, finished) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for chart in &charts {
                let (x, y) = match ranges(&chart.panels[0]) {
                    Ok(r) => r,
                    Err(_) => continue, // no finite point at all: an error, not a hang
                };
                for r in [&x, &y] {
                    assert!(r.start.is_finite() && r.end.is_finite() && r.end > r.start, "{r:?}");
                    assert!((r.end - r.start).is_finite(), "{r:?}");
                }
                assert!(chart.to_svg().is_ok(), "{:?}", chart.panels[0].curves[0].points);
            }
            done.send(()).unwrap();
        });
        let waited = finished.recv_timeout(std::time::Duration::from_secs(60));
        assert!(waited.is_ok(), "drawing extreme ranges hung or panicked");
    }

    #[test]
    fn empty_panel_is_an_error() {
        let chart = Chart {
            id: "t".into(),
            x_label: "x".into(),
            layered: false,
            log_axes: false,
            x_ticks: Vec::new(),
            panels: vec![Panel { title: String::new(), y_label: "y".into(), curves: vec![], markers: false }],
        };
        assert!(matches!(chart.to_svg(), Err(ChartError { .. })));
    }
}
