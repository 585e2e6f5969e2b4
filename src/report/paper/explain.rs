//! "Paper against computed": every number the paper states beside ours, and, where they differ
//! by more than 1 %, an explanation worked out from the model: what the printed equations give,
//! term by term, and what would be needed to give the paper's value. Nothing here tunes the
//! model; it only evaluates it.

use super::{deviation_text, ComparisonRow, Explanation};
use crate::model::flywheel::FlywheelDesign;
use crate::model::metrics::{self, SignalMetrics};
use crate::report::data::{column, data_err, metric_settings, number};
use crate::report::format::{fixed, input};
use crate::report::views::inertance_curves::{flywheel, series_design};
use crate::report::views::step_response::{signal_metrics, SIGNALS};
use crate::report::ReportError;
use crate::results::StudyOutput;
use serde_json::Value;

/// Rows and explanations as they accumulate; explanations are numbered E1, E2, ... in order.
#[derive(Default)]
struct Book {
    rows: Vec<ComparisonRow>,
    explanations: Vec<Explanation>,
}

impl Book {
    fn explain(&mut self, title: &str, paragraphs: Vec<String>) -> String {
        let id = format!("E{}", self.explanations.len() + 1);
        self.explanations.push(Explanation {
            id: id.clone(),
            anchor: id.clone(),
            title: title.to_string(),
            paragraphs,
        });
        id
    }

    /// Adds a row and returns its index. `decimals`: (the paper's, ours) as printed.
    fn row(
        &mut self,
        quantity: String,
        source: &str,
        unit: &str,
        paper: f64,
        ours: f64,
        decimals: (usize, usize),
    ) -> usize {
        let (deviation, exceeds) = deviation_text(ours, paper);
        let (paper_decimals, decimals) = decimals;
        self.rows.push(ComparisonRow {
            quantity,
            source: source.to_string(),
            unit: unit.to_string(),
            paper: fixed(paper, paper_decimals),
            computed: fixed(ours, decimals),
            deviation,
            exceeds,
            explanation: None,
        });
        self.rows.len() - 1
    }

    /// Points the rows that exceed the threshold at an explanation.
    fn attach(&mut self, rows: &[usize], id: &str) {
        for &r in rows {
            if self.rows[r].exceeds {
                self.rows[r].explanation = Some(id.to_string());
            }
        }
    }

    fn any_exceeds(&self, rows: &[usize]) -> bool {
        rows.iter().any(|&r| self.rows[r].exceeds)
    }
}

/// The comparison rows and explanations of the paper report.
pub(crate) fn compare(
    sweeps: &[&StudyOutput],
    step: Option<&StudyOutput>,
) -> Result<(Vec<ComparisonRow>, Vec<Explanation>), ReportError> {
    let mut book = Book::default();
    for o in sweeps {
        sweep_rows(&mut book, o)?;
    }
    if let Some(o) = step {
        table6_rows(&mut book, o)?;
        table5_rows(&mut book, o)?;
    }
    Ok((book.rows, book.explanations))
}

/// Inertance contributions of one design, in kg (J times the ball-screw gain).
struct Parts {
    gain: f64,
    disc: f64,
    slots: f64,
    sliders_rest: f64,
    sliders_stop: f64,
}

impl Parts {
    fn of(d: &FlywheelDesign) -> Parts {
        let n = d.slot_count as f64;
        let gain = d.ball_screw_gain();
        Parts {
            gain,
            disc: gain * d.disc_inertia(),
            slots: gain * n * d.slot_inertia(),
            sliders_rest: gain * n * d.slider_inertia(0.0),
            sliders_stop: gain * n * d.slider_inertia(d.slider_travel().max(0.0)),
        }
    }
    fn rest(&self) -> f64 {
        self.disc - self.slots + self.sliders_rest
    }
    fn stop(&self) -> f64 {
        self.disc - self.slots + self.sliders_stop
    }
}

/// An inertance of ours, at the precision the tables print it (the inertance quantity's).
fn kg(x: f64) -> String {
    format!("{} kg", crate::quantity::param_display("inertance", x))
}

/// An inertance the paper states, as it states it.
fn paper_kg(x: f64) -> String {
    format!("{} kg", input(x))
}

/// An overshoot of ours, at the precision Table 5 prints it (the metric's).
fn overshoot(x: f64) -> String {
    let decimals = crate::quantity::metric("body_acceleration.overshoot").map_or(1, |q| q.decimals);
    format!("{} %", fixed(x, decimals))
}

fn pct(x: f64) -> String {
    format!("{} %", fixed(x, 1))
}

fn paper_value(o: &StudyOutput, key: &str, label: &str) -> Option<f64> {
    match o.paper.get(key)? {
        Value::Object(map) => number(map.get(label)),
        v if o.series.len() == 1 => v.as_f64(),
        _ => None,
    }
}

fn sweep_rows(book: &mut Book, o: &StudyOutput) -> Result<(), ReportError> {
    let source = o.figure.map_or_else(|| o.name.clone(), |n| format!("Fig {n}"));
    let mut rest_rows = Vec::new();
    let mut stop_rows = Vec::new();
    let mut stops = Vec::new();
    for s in &o.series {
        let b = column(o, s, "inertance")?;
        let b_min = b.iter().copied().fold(f64::INFINITY, f64::min);
        let b_max = b.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let design = series_design(o, s)?;
        let name =
            |what: &str| if o.series.len() == 1 { what.to_string() } else { format!("{what}, {}", s.label) };
        if let Some(p) = paper_value(o, "min_inertance", &s.label) {
            rest_rows.push((book.row(name("Lowest inertance"), &source, "kg", p, b_min, (0, 2)), design, p));
        }
        if let Some(p) = paper_value(o, "max_inertance", &s.label) {
            stop_rows.push((book.row(name("Highest inertance"), &source, "kg", p, b_max, (0, 2)), design, p));
            stops.push(Stop { label: s.label.clone(), density: design.density, paper: p, ours: b_max });
        }
    }
    for (row, design, paper) in &rest_rows {
        if book.rows[*row].exceeds {
            let id = book.explain(&format!("{source}: inertance at rest"), rest_paragraphs(design, *paper));
            book.attach(&[*row], &id);
        }
    }
    let varies_density =
        o.series.len() > 1 && o.series.iter().all(|s| s.parameters.keys().all(|k| k == "density"));
    let stop_indices: Vec<usize> = stop_rows.iter().map(|r| r.0).collect();
    if varies_density && book.any_exceeds(&stop_indices) {
        let id = book.explain(
            &format!("{source}: highest inertance against density"),
            density_paragraphs(&stops, flywheel(o, o.inputs.get("flywheel"))?.density),
        );
        book.attach(&stop_indices, &id);
    } else {
        for (row, design, paper) in &stop_rows {
            if book.rows[*row].exceeds {
                let rest_paper = rest_rows.first().map(|r| r.2);
                let id = book.explain(
                    &format!("{source}: inertance with the sliders at their stop"),
                    stop_paragraphs(design, *paper, rest_paper),
                );
                book.attach(&[*row], &id);
            }
        }
    }
    if let [s] = o.series.as_slice() {
        let start = number(o.paper.get("rise_start_speed"));
        let end = number(o.paper.get("rise_end_speed"));
        if start.is_some() || end.is_some() {
            let design = series_design(o, s)?;
            let omega = column(o, s, "omega")?;
            let e = column(o, s, "slider_position")?;
            // The last speed of the sweep at which the slider is still at rest.
            let leaves_rest =
                omega.iter().zip(&e).filter(|(_, e)| **e <= 0.0).map(|(w, _)| *w).fold(0.0, f64::max);
            let mut rows = Vec::new();
            if let Some(p) = start {
                rows.push(book.row(
                    "Speed where inertance starts to rise".into(),
                    &source,
                    "rad/s",
                    p,
                    leaves_rest,
                    (0, 2),
                ));
            }
            if let Some(p) = end {
                rows.push(book.row(
                    "Speed where inertance reaches its maximum".into(),
                    &source,
                    "rad/s",
                    p,
                    design.stop_speed(),
                    (0, 2),
                ));
            }
            if book.any_exceeds(&rows) {
                let id = book.explain(
                    &format!("{source}: where the inertance rises"),
                    speed_paragraphs(&design, start, end),
                );
                book.attach(&rows, &id);
            }
        }
    }
    Ok(())
}

fn rest_paragraphs(d: &FlywheelDesign, paper: f64) -> Vec<String> {
    let p = Parts::of(d);
    let needed_j = paper / p.gain;
    let slot_factor = (p.disc + p.sliders_rest - paper) / p.slots;
    vec![
        format!(
            "Eq 2 turns the moment of inertia into inertance with (2π/p)² = {} rad²/m² (p = {} m). With the sliders at rest (e = 0), \
             Eq 4 gives the solid disc {} of inertance (J = {} kg m²), the {} slots of Eq 5 remove {} and the {} sliders of Eq 6 add {}: \
             b = {} (Eq 3).",
            fixed(p.gain, 0),
            input(d.pitch),
            kg(p.disc),
            fixed(d.disc_inertia() * 1e3, 4).to_string() + "e-3",
            d.slot_count,
            kg(p.slots),
            d.slot_count,
            kg(p.sliders_rest),
            kg(p.rest()),
        ),
        format!(
            "The paper's {} needs J = {}e-3 kg m², {} more than Eqs 3-6 give. No omission of one printed term gives it: the disc \
             alone gives {} ({}), the disc and sliders without the slots {} ({}). Keeping Eqs 4 and 6 as printed, the slots would \
             have to remove {} instead of {} ({} times what Eq 5 gives).",
            paper_kg(paper),
            fixed(needed_j * 1e3, 4),
            pct(100.0 * (paper - p.rest()) / p.rest()),
            kg(p.disc),
            signed_pct(p.disc, paper),
            kg(p.disc + p.sliders_rest),
            signed_pct(p.disc + p.sliders_rest, paper),
            kg(p.disc + p.sliders_rest - paper),
            kg(p.slots),
            fixed(slot_factor, 3),
        ),
    ]
}

/// "+6.2 % from the paper" style text: deviation of `x` from `paper`.
fn signed_pct(x: f64, paper: f64) -> String {
    format!("{} % from the paper", crate::report::format::signed(100.0 * (x - paper) / paper, 1))
}

fn stop_paragraphs(d: &FlywheelDesign, paper: f64, paper_rest: Option<f64>) -> Vec<String> {
    let p = Parts::of(d);
    let travel = d.slider_travel().max(0.0);
    let mut out = vec![format!(
        "At the stop (e = {} = {} mm, {}) the {} sliders of Eq 6 add {} instead of {} at rest, so b rises by {} to {}.",
        d.slider_stop.formula(),
        fixed(travel * 1e3, 1),
        d.slider_stop.source(),
        d.slot_count,
        kg(p.sliders_stop),
        kg(p.sliders_rest),
        kg(p.sliders_stop - p.sliders_rest),
        kg(p.stop()),
    )];
    if let Some(rest) = paper_rest {
        let rise = paper - rest;
        // Travel e' for which the sliders add the paper's rise: n m [(r0 + e')² - r0²] gain = rise.
        let n = d.slot_count as f64;
        let r0 = d.slider_rest_radius();
        let inside = r0 * r0 + rise / (p.gain * n * d.slider_mass());
        let e_needed = inside.sqrt() - r0;
        out.push(format!(
            "The paper's rise is {} ({} to {}), {} of ours. With Eq 6 as printed that rise needs a slider travel of {} mm, not the \
             {} mm that {} allows for L = {} m.",
            paper_kg(rise),
            paper_kg(rest),
            paper_kg(paper),
            pct(100.0 * rise / (p.sliders_stop - p.sliders_rest)),
            fixed(e_needed * 1e3, 1),
            fixed(travel * 1e3, 1),
            d.slider_stop.source(),
            input(d.slot_length),
        ));
    }
    out
}

fn speed_paragraphs(d: &FlywheelDesign, start: Option<f64>, end: Option<f64>) -> Vec<String> {
    let m = d.slider_mass();
    let r0 = d.slider_rest_radius();
    let travel = d.slider_travel().max(0.0);
    let stop = d.stop_speed();
    let (b0, b1) = d.inertance_range();
    // Speed at which b is halfway between rest and stop (bisection on the monotone b(ω)).
    let half = bisect(0.0, stop, |w| d.inertance(w) - 0.5 * (b0 + b1));
    let mut out = vec![format!(
        "Eq 7 has no spring preload: the spring force k e balances the centrifugal force m ω² (r₀ + e) at every speed, so \
         e = m ω² r₀ / (k - m ω²) grows like ω² from ω = 0 (m = {} kg, r₀ = {} mm, k = {} N/m) and Eq 8's first case \
         (e = 0 while F_c < F_k) never applies. The inertance rises gradually: halfway ({}) at ω = {} rad/s, and the sliders \
         reach their stop (e = {} mm, b = {}) at ω = {} rad/s. There is no flat stretch below the rise.",
        fixed(m, 4),
        fixed(r0 * 1e3, 1),
        input(d.spring_constant),
        kg(0.5 * (b0 + b1)),
        fixed(half, 1),
        fixed(travel * 1e3, 1),
        kg(b1),
        fixed(stop, 2),
    )];
    if let Some(w2) = end {
        out.push(format!(
            "Without a preload, the stop would be at {} rad/s with k = {} N/m ({} × (ω_paper / ω_ours)²), but b would still rise from ω = 0.",
            input(w2),
            fixed(d.spring_constant * (w2 / stop).powi(2), 0),
            input(d.spring_constant),
        ));
    }
    if let (Some(w1), Some(w2)) = (start, end) {
        // Preload F0 holds the slider until w1; then k e + F0 = m ω² (r0 + e) reaches e_max at w2.
        let f0 = m * w1 * w1 * r0;
        let k = (m * w2 * w2 * (r0 + travel) - f0) / travel;
        let stable = k > m * w2 * w2;
        out.push(format!(
            "The paper's shape (flat to {} rad/s, at the stop from {} rad/s) needs a spring preload F₀ = m ω₁² r₀ = {} N, and then a \
             stiffness k = (m ω₂² (r₀ + e_max) - F₀) / e_max = {} N/m instead of {} N/m{}. Neither is in Eqs 7-8 or Table 2.",
            input(w1),
            input(w2),
            fixed(f0, 2),
            fixed(k, 0),
            input(d.spring_constant),
            if stable { "" } else { " (and the balance would be unstable)" },
        ));
    }
    out
}

/// One series' highest inertance, the paper's and ours.
struct Stop {
    label: String,
    density: f64,
    paper: f64,
    ours: f64,
}

/// The ratios are taken against the series with the base flywheel's density (Table 2's).
fn density_paragraphs(stops: &[Stop], base_density: f64) -> Vec<String> {
    let Some(reference) = stops.iter().find(|s| s.density == base_density).or(stops.first()) else {
        return Vec::new();
    };
    let list = |f: &dyn Fn(&Stop) -> String| {
        stops.iter().map(|s| format!("{} {}", s.label, f(s))).collect::<Vec<_>>().join(", ")
    };
    let factors: Vec<f64> = stops.iter().map(|s| s.paper / s.ours).collect();
    let spread = factors.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        / factors.iter().copied().fold(f64::INFINITY, f64::min);
    let verdict = if spread > 1.01 {
        "One error in the printed equations that keeps one material for disc and sliders would scale every material by \
         the same factor; the paper's factors differ, so its curves cannot all come from Eqs 2-8 with only ρ changed."
    } else {
        "The factors agree, so one common difference (a term or a constant of Eqs 2-6) would explain all three."
    };
    vec![
        format!(
            "Every term of Eqs 4-6 is proportional to ρ, and the stop position e = L - t/2 does not depend on ρ, so the highest \
             inertance is proportional to density: {}, in the ratio {} against {} (the densities' ratio: {}).",
            list(&|s| kg(s.ours)),
            list(&|s| fixed(s.ours / reference.ours, 3)),
            reference.label,
            list(&|s| fixed(s.density / reference.density, 3)),
        ),
        format!(
            "The paper's maxima are in the ratio {} against {}; the factor paper/ours is {}. {verdict}",
            list(&|s| fixed(s.paper / reference.paper, 3)),
            reference.label,
            list(&|s| fixed(s.paper / s.ours, 3)),
        ),
    ]
}

/// Root of a function that changes sign on [lo, hi] (60 halvings).
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let f_lo = f(lo);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

// ---------------------------------------------------------------- quarter car

/// RMS body acceleration and dynamic tire load with a constant inertance `b`, from the
/// companion simulation the plan made for it (`study::paper`): the report simulates nothing.
fn passive_rms(o: &StudyOutput, b: f64) -> Result<(f64, f64), ReportError> {
    let s = o
        .companions
        .iter()
        .find(|s| s.parameters.get("inerter.passive.inertance").is_some_and(|x| x.to_bits() == b.to_bits()))
        .ok_or_else(|| data_err(o, format!("no companion simulation with a constant inertance of {b} kg")))?;
    Ok((metrics::rms(&column(o, s, "body_acceleration")?), metrics::rms(&column(o, s, "dynamic_tire_load")?)))
}

/// The variable configuration's flywheel, if the study has one.
fn variable_flywheel(o: &StudyOutput) -> Option<(String, FlywheelDesign)> {
    let Value::Object(configs) = o.inputs.get("configurations")? else { return None };
    configs.iter().find_map(|(label, c)| {
        (c.get("inerter")?.as_str()? == "variable")
            .then(|| serde_json::from_value(c.get("flywheel")?.clone()).ok().map(|d| (label.clone(), d)))?
    })
}

fn table6_rows(book: &mut Book, o: &StudyOutput) -> Result<(), ReportError> {
    let Some(t6) = o.paper.get("table6") else { return Ok(()) };
    let metrics = signal_metrics(o)?;
    let Some((ref_label, reference)) = metrics.first().cloned() else { return Ok(()) };
    let mut improvement_rows = Vec::new();
    let mut rms_rows = Vec::new();
    for (label, m) in &metrics {
        let Some(p) = t6.get(label) else { continue };
        for (si, (key, unit, decimals)) in
            [("rms_body_acceleration", "m/s²", (4, 5)), ("rms_dynamic_tire_load", "N", (2, 2))]
                .into_iter()
                .enumerate()
        {
            if let Some(pv) = number(p.get(key)) {
                rms_rows.push(book.row(
                    format!("RMS {}, {label}", SIGNALS[si].1.to_lowercase()),
                    "Table 6",
                    unit,
                    pv,
                    m[si].rms,
                    decimals,
                ));
            }
            let ikey = key.replace("rms_", "improvement_");
            if let Some(pv) = number(p.get(&ikey)) {
                let ours = 100.0 * (reference[si].rms - m[si].rms) / reference[si].rms;
                let row = book.row(
                    format!("Improvement in {}, {label}", SIGNALS[si].1.to_lowercase()),
                    "Table 6",
                    "%",
                    pv,
                    ours,
                    (1, 2),
                );
                improvement_rows.push((row, label.clone(), si, pv));
            }
        }
    }
    let rows: Vec<usize> = improvement_rows.iter().map(|r| r.0).chain(rms_rows.iter().copied()).collect();
    if !book.any_exceeds(&rows) {
        return Ok(());
    }
    let mut paragraphs = vec![format!(
        "An improvement is 100 × (RMS of \"{ref_label}\" - RMS) / RMS of \"{ref_label}\": a small difference of two nearly equal \
         numbers, so a 0.4 % difference in an RMS value moves a 2 % improvement by about a fifth."
    )];
    let paper_ref = t6.get(&ref_label);
    for (row, label, si, pv) in &improvement_rows {
        if !book.rows[*row].exceeds {
            continue;
        }
        let key = if *si == 0 { "rms_body_acceleration" } else { "rms_dynamic_tire_load" };
        let (Some(pr), Some(pc)) =
            (number(paper_ref.and_then(|p| p.get(key))), number(t6.get(label).and_then(|p| p.get(key))))
        else {
            continue;
        };
        let ours = metrics.iter().find(|(l, _)| l == label).map(|(_, m)| m[*si].rms).unwrap_or(f64::NAN);
        paragraphs.push(format!(
            "{}, {label}: the paper's own RMS values ({} and {}) give {} %, consistent with its {} %. Ours are {} and {}: our RMS \
             for \"{label}\" is {} from the paper's while our reference is {} from it.",
            SIGNALS[*si].1,
            input(pr),
            input(pc),
            fixed(100.0 * (pr - pc) / pr, 1),
            input(*pv),
            fixed(reference[*si].rms, 5),
            fixed(ours, 5),
            crate::report::format::signed(100.0 * (ours - pc) / pc, 2) + " %",
            crate::report::format::signed(100.0 * (reference[*si].rms - pr) / pr, 2) + " %",
        ));
    }
    if let Some((label, design)) = variable_flywheel(o) {
        let (b_lo, b_hi) = design.inertance_range();
        let (ba_lo, dtl_lo) = passive_rms(o, b_lo)?;
        let (ba_hi, dtl_hi) = passive_rms(o, b_hi)?;
        // The lowest RMS body acceleration any constant inertance gives (0 to 20 kg in 0.25 kg steps).
        let mut best = (f64::INFINITY, 0.0);
        for b in crate::study::paper::scan() {
            let (ba, _) = passive_rms(o, b)?;
            if ba < best.0 {
                best = (ba, b);
            }
        }
        let paper_var = number(t6.get(&label).and_then(|p| p.get("rms_body_acceleration")));
        paragraphs.push(format!(
            "The variable inerter's flywheel gives b between {} (at rest) and {} (sliders at their stop, from ω = {} rad/s). Constant \
             inertances at those two ends give RMS body acceleration {} and {} m/s² and RMS dynamic tire load {} and {} N; our \
             variable inerter ({} and {}) lies between them, as an inertance that moves within that range should.",
            kg(b_lo),
            kg(b_hi),
            fixed(design.stop_speed(), 1),
            fixed(ba_lo, 5),
            fixed(ba_hi, 5),
            fixed(dtl_lo, 2),
            fixed(dtl_hi, 2),
            metrics.iter().find(|(l, _)| *l == label).map_or("-".into(), |(_, m)| fixed(m[0].rms, 5)),
            metrics.iter().find(|(l, _)| *l == label).map_or("-".into(), |(_, m)| fixed(m[1].rms, 2)),
        ));
        if let Some(pv) = paper_var {
            paragraphs.push(format!(
                "Scanning constant inertances from 0 to 20 kg, the lowest RMS body acceleration is {} m/s² at b = {} kg. The paper's \
                 {} m/s² for the variable inerter {}",
                fixed(best.0, 5),
                input(best.1),
                input(pv),
                if pv < best.0 {
                    format!(
                        "is below what any constant inertance gives, so no inertance between {} and {} can reach it in this model.",
                        kg(b_lo),
                        kg(b_hi)
                    )
                } else {
                    "is within reach of a constant inertance.".to_string()
                }
            ));
        }
    }
    let id = book.explain("Table 6: the variable inerter", paragraphs);
    book.attach(&rows, &id);
    Ok(())
}

fn table5_rows(book: &mut Book, o: &StudyOutput) -> Result<(), ReportError> {
    let Some(t5) = o.paper.get("table5") else { return Ok(()) };
    let metrics = signal_metrics(o)?;
    let settings = metric_settings(o)?;
    // rows per (signal, measure)
    let mut rows: [[Vec<usize>; 3]; 2] = Default::default();
    for (si, (signal, name, _)) in SIGNALS.iter().enumerate() {
        for (label, m) in &metrics {
            let Some(p) = t5.get(signal).and_then(|t| t.get(label)) else { continue };
            let rise = super::rise_decimals(si);
            let measures = [
                ("rise_time", "Rise time", "ms", 1e3, m[si].rise_time, (rise, rise)),
                ("overshoot", "Overshoot", "%", 1.0, m[si].overshoot, (3, 3)),
                ("settling_time", "Settling time", "s", 1.0, m[si].settling_time, (2, 2)),
            ];
            for (mi, (key, what, unit, scale, ours, decimals)) in measures.into_iter().enumerate() {
                if let Some(pv) = number(p.get(key)) {
                    let pv = pv * scale;
                    rows[si][mi].push(book.row(
                        format!("{what}, {}, {label}", name.to_lowercase()),
                        "Table 5",
                        unit,
                        pv,
                        ours * scale,
                        decimals,
                    ));
                }
            }
        }
    }
    let series_signal = |label: &str, col: &str| -> Result<(Vec<f64>, Vec<f64>), ReportError> {
        let s = o
            .series
            .iter()
            .find(|s| s.label == label)
            .ok_or_else(|| data_err(o, format!("no series `{label}`")))?;
        Ok((column(o, s, "time")?, column(o, s, col)?))
    };
    // Rise time.
    for (si, (signal, name, _)) in SIGNALS.iter().enumerate() {
        if !book.any_exceeds(&rows[si][0]) {
            continue;
        }
        let mut paragraphs = vec![format!(
            "The paper does not define rise time. Ours runs from the first time |x| reaches {} % of its peak to the first time it \
             reaches {} % (linear interpolation between samples at {} Hz).",
            input(settings.rise_low * 100.0),
            input(settings.rise_high * 100.0),
            number(o.inputs.get("sample_rate")).map_or("-".into(), input),
        )];
        let mut delayed = Vec::new();
        // Each delayed rise time in sample intervals.
        let mut intervals: Vec<f64> = Vec::new();
        let mut at_zero = Vec::new();
        for (label, m) in &metrics {
            let (t, x) = series_signal(label, signal)?;
            let peak_at =
                t.iter().zip(&x).fold((0.0, -1.0), |b, (t, x)| if x.abs() > b.1 { (*t, x.abs()) } else { b });
            at_zero.push(format!(
                "{label}: peak {} at t = {} ms, x(0) = {}",
                fixed(m[si].peak, 2),
                fixed(peak_at.0 * 1e3, 1),
                fixed(x[0], 2)
            ));
            // The same signal one sample later, zero in the first sample (a road that rises just after t = 0).
            let dt = t.get(1).map_or(0.0, |t1| t1 - t[0]);
            let mut t2 = vec![t[0]];
            t2.extend(t.iter().map(|v| v + dt));
            let mut x2 = vec![0.0];
            x2.extend(&x);
            let rise = SignalMetrics::of(&t2, &x2, &settings).rise_time;
            delayed.push(format!("{label} {} ms", fixed(rise * 1e3, 4)));
            intervals.push(rise / dt);
        }
        paragraphs.push(format!("{}: {}.", name, at_zero.join("; ")));
        if metrics.iter().any(|(_, m)| m[si].rise_time == 0.0) {
            paragraphs.push(format!(
                "The step is already up in the t = 0 sample, and the tire load jumps to its peak k_t × step there, so both \
                 thresholds are met at t = 0 and our rise time is 0. If the signal were 0 at t = 0 and the road rose just after \
                 it (the same samples one interval later), the same definition gives {}: {} of a sample interval, close to the \
                 paper's values ({} ms). The paper's values look like this effect of its sampling, not a property of the \
                 suspension.",
                delayed.join(", "),
                {
                    let (lo, hi) = intervals.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
                    if fixed(lo, 2) == fixed(hi, 2) { fixed(lo, 2) } else { format!("{} to {}", fixed(lo, 2), fixed(hi, 2)) }
                },
                // As the comparison prints them.
                metrics
                    .iter()
                    .filter_map(|(l, _)| number(t5.get(signal)?.get(l)?.get("rise_time")))
                    .map(|p| fixed(p * 1e3, super::rise_decimals(si)))
                    .collect::<Vec<_>>()
                    .join(", "),
            ));
        } else {
            let order = |vals: Vec<(String, f64)>| {
                let mut v = vals;
                v.sort_by(|a, b| a.1.total_cmp(&b.1));
                v.into_iter().map(|(l, _)| l).collect::<Vec<_>>().join(" < ")
            };
            let paper_rise: Vec<(String, f64)> = metrics
                .iter()
                .filter_map(|(l, _)| Some((l.clone(), number(t5.get(signal)?.get(l)?.get("rise_time"))?)))
                .collect();
            let largest_gap = paper_rise
                .iter()
                .filter_map(|(l, p)| {
                    metrics.iter().find(|(ml, _)| ml == l).map(|(_, m)| (m[si].rise_time - p).abs())
                })
                .fold(0.0, f64::max);
            let dt = 1.0 / number(o.inputs.get("sample_rate")).unwrap_or(f64::NAN);
            let paper_order = order(paper_rise);
            let our_order = order(metrics.iter().map(|(l, m)| (l.clone(), m[si].rise_time)).collect());
            // The inertance each configuration has during the rise (up to its peak).
            let mut during = Vec::new();
            let mut mean_b = Vec::new();
            for (label, _) in &metrics {
                let (t, x) = series_signal(label, signal)?;
                let s = o
                    .series
                    .iter()
                    .find(|s| &s.label == label)
                    .ok_or_else(|| data_err(o, "series vanished"))?;
                let b = column(o, s, "inertance")?;
                let peak = x
                    .iter()
                    .enumerate()
                    .fold((0, -1.0), |m, (i, v)| if v.abs() > m.1 { (i, v.abs()) } else { m })
                    .0;
                let rise = &b[..=peak];
                let lo = rise.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = rise.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let range = if hi - lo < 1e-9 { kg(lo) } else { format!("{} to {}", kg(lo), kg(hi)) };
                during.push(format!("{label} {range} (peak at {} ms)", fixed(t[peak] * 1e3, 0)));
                mean_b.push((label.clone(), -rise.iter().sum::<f64>() / rise.len() as f64));
            }
            paragraphs.push(format!(
                "Ours and the paper's differ by at most {} ms, {} of the {} ms sample interval: within what an unstated \
                 definition and its interpolation can change. Order, fastest first: paper {paper_order}; ours {our_order}.",
                fixed(largest_gap * 1e3, 3),
                fixed(largest_gap / dt, 2),
                fixed(dt * 1e3, 0),
            ));
            let mut text = format!("The inertance up to the peak: {}.", during.join("; "));
            if order(mean_b) == our_order {
                text.push_str(
                    " Our rise times are in the order of these inertances (more inertance, faster rise), so for the \
                     variable inerter to rise fastest, as in the paper, it would need more inertance during the rise than \
                     the passive inerter.",
                );
            }
            paragraphs.push(text);
        }
        let id = book.explain(&format!("Table 5: rise time of the {}", name.to_lowercase()), paragraphs);
        book.attach(&rows[si][0], &id);
    }
    // Overshoot.
    let overshoot_rows: Vec<usize> = rows.iter().flat_map(|r| r[1].iter().copied()).collect();
    if book.any_exceeds(&overshoot_rows) {
        let ours: Vec<String> = SIGNALS
            .iter()
            .enumerate()
            .flat_map(|(si, (_, name, _))| {
                metrics
                    .iter()
                    .map(move |(l, m)| format!("{} {l} {}", name.to_lowercase(), overshoot(m[si].overshoot)))
            })
            .collect();
        let paper_os: Vec<(usize, String, f64)> = SIGNALS
            .iter()
            .enumerate()
            .flat_map(|(si, (signal, _, _))| {
                metrics.iter().filter_map(move |(l, _)| {
                    Some((si, l.clone(), number(t5.get(signal)?.get(l)?.get("overshoot"))?))
                })
            })
            .collect();
        let lo = paper_os.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
        let hi = paper_os.iter().map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
        let ours_lo =
            metrics.iter().flat_map(|(_, m)| m.iter().map(|x| x.overshoot)).fold(f64::INFINITY, f64::min);
        let mut paragraphs = vec![
            format!(
                "The paper does not define overshoot. Its values run from {} to {} %; ours, the largest swing of opposite \
                 sign after the peak in % of the peak (glossary), are at least {}: both signals swing well past zero \
                 after their first peak (Figs 8 and 9).",
                input(lo),
                input(hi),
                overshoot(ours_lo)
            ),
            format!("Ours: {}.", ours.join(", ")),
        ];
        // Same paper value for both signals of one configuration: no per-signal definition explains that.
        let same: Vec<String> = metrics
            .iter()
            .filter_map(|(l, _)| {
                let v: Vec<f64> = paper_os.iter().filter(|p| &p.1 == l).map(|p| p.2).collect();
                (v.len() == 2 && v[0] == v[1]).then(|| format!("{l} ({} %)", input(v[0])))
            })
            .collect();
        if !same.is_empty() {
            let ours_same: Vec<String> = metrics
                .iter()
                .map(|(l, m)| format!("{l} {} and {}", overshoot(m[0].overshoot), overshoot(m[1].overshoot)))
                .collect();
            paragraphs.push(format!(
                "The paper gives the body acceleration and the tire load the same overshoot for {}, although the two \
                 signals have different shapes (ours: {}). We found no definition that reproduces the paper's column, so we \
                 report ours with its definition stated.",
                same.join(", "),
                ours_same.join("; ")
            ));
        }
        let id = book.explain("Table 5: overshoot", paragraphs);
        book.attach(&overshoot_rows, &id);
    }
    // Settling time.
    let settling_rows: Vec<usize> = rows.iter().flat_map(|r| r[2].iter().copied()).collect();
    if book.any_exceeds(&settling_rows) {
        let mut needed = Vec::new();
        let mut bands = Vec::new();
        for (signal, name, _) in SIGNALS {
            for (label, _) in &metrics {
                let Some(pv) =
                    t5.get(signal).and_then(|t| t.get(label)).and_then(|p| number(p.get("settling_time")))
                else {
                    continue;
                };
                let (t, x) = series_signal(label, signal)?;
                let settle = |band: f64| metrics::settling_time(&t, &x, band);
                let text = if settle(1e-6) < pv || settle(0.999) > pv {
                    "no band gives it".to_string()
                } else {
                    let band = bisect(1e-6, 0.999, |b| settle(b) - pv);
                    bands.push(band);
                    format!("a band of {} % of the peak", fixed(band * 100.0, 3))
                };
                needed.push(format!("{} {label} {} s: {text}", name.to_lowercase(), input(pv)));
            }
        }
        let id = book.explain(
            "Table 5: settling time",
            vec![
                format!(
                    "The paper does not define settling time. Ours is the last time |x - x_final| exceeds {} % of the peak |x|. \
                     The settling band that would reproduce each of the paper's values with our signals:",
                    input(settings.settling_band * 100.0)
                ),
                format!("{}.", needed.join("; ")),
                if bands.is_empty() {
                    "No band reproduces the paper's values with our signals.".to_string()
                } else {
                    let lo = bands.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = bands.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    format!(
                        "The bands run from {} % to {} % of the peak: far tighter than the usual 2 % or 5 %, and not one band \
                         for the whole column.",
                        fixed(lo * 100.0, 3),
                        fixed(hi * 100.0, 3)
                    )
                },
            ],
        );
        book.attach(&settling_rows, &id);
    }
    Ok(())
}
