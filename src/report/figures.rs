//! Line charts as SVG strings (plotters' SVG backend).
//!
//! No font feature is needed: the SVG backend writes `<text>` elements and leaves the glyphs
//! to the browser; plotters only estimates text extents to size the label areas. The legend is
//! drawn in a strip below the plot so it can never hide a curve.

use super::ReportError;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One curve.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed in black: a reference (the paper's values), not a result.
    pub reference: bool,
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
/// Above this many points a curve is thinned (per-bucket min and max kept, so peaks survive).
const MAX_POINTS: usize = 2400;

impl Chart {
    /// Draws the chart and returns the SVG document.
    pub fn to_svg(&self) -> Result<String, ReportError> {
        let labels: Vec<&str> = self
            .panels
            .iter()
            .flat_map(|p| p.curves.iter().map(|c| c.label.as_str()))
            .fold(Vec::new(), |mut seen, l| {
                if !seen.contains(&l) {
                    seen.push(l);
                }
                seen
            });
        let legend_rows = legend_layout(&labels).last().map_or(0, |(row, _)| row + 1);
        let legend_height = if labels.len() > 1 || labels.iter().any(|l| !l.is_empty()) {
            (12 + 24 * legend_rows as u32) * S
        } else {
            0
        };
        let height = PANEL_HEIGHT * self.panels.len().max(1) as u32 + legend_height;
        let mut svg = String::new();
        self.draw(&mut svg, height, legend_height, &labels)
            .map_err(|reason| ReportError::Plot { figure: self.id.clone(), reason })?;
        // Drawn at S units per pixel: the root element gets the size in CSS pixels, the viewBox
        // keeps the drawing units, so viewers that honour width/height show it at report width.
        let opening = format!("<svg width=\"{WIDTH}\" height=\"{height}\" ");
        let sized = format!("<svg width=\"{}\" height=\"{}\" ", WIDTH / S, height / S);
        match svg.strip_prefix(&opening) {
            Some(rest) => Ok(sized + rest),
            None => {
                Err(ReportError::Plot { figure: self.id.clone(), reason: "unexpected SVG header".into() })
            }
        }
    }

    fn draw(&self, svg: &mut String, height: u32, legend_height: u32, labels: &[&str]) -> Result<(), String> {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        let references: Vec<&str> = self
            .panels
            .iter()
            .flat_map(|p| &p.curves)
            .filter(|c| c.reference)
            .map(|c| c.label.as_str())
            .collect();
        // Log axes: the panels are drawn in log10 coordinates, ticks labelled with 10^v.
        let logged: Vec<Panel>;
        let panels = if self.log_axes {
            logged = self.panels.iter().map(log10_panel).collect();
            &logged
        } else {
            &self.panels
        };
        let root = SVGBackend::with_string(svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (plots, legend) = root.split_vertically(height - legend_height);
        let areas = plots.split_evenly((self.panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            let (x_range, y_range) = ranges(panel)?;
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
                .axis_desc_style((FONT, 17 * S))
                .light_line_style(RGBColor(244, 244, 244))
                .bold_line_style(RGBColor(220, 220, 220))
                .max_light_lines(4)
                .x_labels(10)
                .y_labels(8)
                .x_label_formatter(&|v| if self.log_axes { log_tick(*v, &xr) } else { tick(*v, x_decimals) })
                .y_label_formatter(&|v| if self.log_axes { log_tick(*v, &yr) } else { tick(*v, y_decimals) })
                .draw()
                .map_err(|e| err(&e))?;
            for curve in &panel.curves {
                let index = labels.iter().position(|l| *l == curve.label).unwrap_or(0);
                if curve.reference {
                    let dash = DashedLineSeries::new(
                        visible(&curve.points, &xr, &yr),
                        8 * SI,
                        6 * SI,
                        reference_style(),
                    );
                    chart.draw_series(dash).map_err(|e| err(&e))?;
                    continue;
                }
                let style =
                    PALETTE[index % PALETTE.len()].stroke_width(stroke(index, labels.len(), self.layered));
                let points = visible(&curve.points, &xr, &yr);
                chart.draw_series(LineSeries::new(thin(&points), style)).map_err(|e| err(&e))?;
                if panel.markers {
                    let color = PALETTE[index % PALETTE.len()];
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 4 * S, color.filled())))
                        .map_err(|e| err(&e))?;
                }
            }
        }
        if legend_height > 0 {
            for (i, (row, x)) in legend_layout(labels).into_iter().enumerate() {
                let y = (14 + 24 * row as i32) * SI;
                if references.contains(&labels[i]) {
                    for (x0, x1) in [(x, x + 10 * SI), (x + 16 * SI, x + 26 * SI)] {
                        let dash = PathElement::new(vec![(x0, y), (x1, y)], reference_style());
                        legend.draw(&dash).map_err(|e| err(&e))?;
                    }
                } else {
                    let style =
                        PALETTE[i % PALETTE.len()].stroke_width(stroke(i, labels.len(), self.layered) + S);
                    legend
                        .draw(&PathElement::new(vec![(x, y), (x + 28 * SI, y)], style))
                        .map_err(|e| err(&e))?;
                }
                legend
                    .draw(&Text::new(
                        labels[i].to_string(),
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

/// A panel in log10 coordinates (points with x or y <= 0 have no place on it).
fn log10_panel(panel: &Panel) -> Panel {
    let curves = panel
        .curves
        .iter()
        .map(|c| Curve {
            points: c
                .points
                .iter()
                .filter(|(x, y)| *x > 0.0 && *y > 0.0)
                .map(|(x, y)| (x.log10(), y.log10()))
                .collect(),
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
/// on top, so curves that coincide (Fig 8's three configurations near t = 1 s) stay visible.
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
    let s = super::format::fixed(v, decimals);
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
            panels: vec![Panel {
                title: String::new(),
                y_label: "y".into(),
                curves: vec![Curve {
                    label: "<script>".into(),
                    points: vec![(0.0, 1.0), (1.0, 2.0)],
                    reference: false,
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
                    panels: vec![Panel {
                        title: String::new(),
                        y_label: "y".into(),
                        markers: true,
                        curves: vec![Curve {
                            label: String::new(),
                            points: xs.iter().zip(ys.iter()).map(|(&x, &y)| (x, y)).collect(),
                            reference: false,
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
            panels: vec![Panel { title: String::new(), y_label: "y".into(), curves: vec![], markers: false }],
        };
        assert!(matches!(chart.to_svg(), Err(ReportError::Plot { .. })));
    }
}
