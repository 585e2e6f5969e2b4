//! The summary metrics of a simulation, by name (`body_acceleration.rms`, `inertance.max`):
//! what `inerterlab results` calls its columns, what a spec's `figures:` names, and how the
//! report prints each (unit, scale from SI, decimals). One list, so the three agree.

/// The sampled signals whose metrics are summarised, with their reading names and SI units.
pub const SIGNALS: [(&str, &str, &str); 3] = [
    ("body_acceleration", "Body acceleration", "m/s²"),
    ("dynamic_tire_load", "Dynamic tire load", "N"),
    ("suspension_travel", "Suspension travel", "m"),
];

/// The measures of each signal (`model::metrics::SignalMetrics`' fields).
pub const METRICS: [&str; 5] = ["rms", "peak", "rise_time", "settling_time", "overshoot"];

/// The ride measures (`model::metrics::RideMetrics`' fields) by their metric names.
pub const RIDE_METRICS: [&str; 4] = [
    "body_acceleration.weighted_rms",
    "body_acceleration.vdv",
    "body_acceleration.crest_factor",
    "dynamic_tire_load.rms_ratio",
];

/// A metric's value as a result, or `None` where the stored number stands for a measure that
/// is not defined. The cache holds only finite numbers, so the crest factor of a signal that
/// is zero throughout (peak / RMS = 0 / 0) is stored as 0, which no defined crest factor is
/// (peak >= RMS, so it is at least 1); it is shown as missing, never as 0.
pub fn defined(name: &str, value: f64) -> Option<f64> {
    let undefined = name == "body_acceleration.crest_factor" && value == 0.0;
    (!undefined).then_some(value)
}

/// How a summary metric is printed.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// `body_acceleration.rms`
    pub name: String,
    /// "RMS body acceleration"
    pub label: String,
    /// Printed unit ("m/s²", "ms", "%"), after `scale`.
    pub unit: &'static str,
    /// Factor from the SI value to the printed one.
    pub scale: f64,
    pub decimals: usize,
}

impl Quantity {
    /// "RMS body acceleration (m/s²)", for axes and column headers.
    pub fn axis(&self) -> String {
        if self.unit.is_empty() {
            self.label.clone()
        } else {
            format!("{} ({})", self.label, self.unit)
        }
    }
}

/// Every summary metric's name, in column order: each signal's five measures, the ride
/// measures, then the inerter's lowest and highest inertance over the run.
pub fn metric_names() -> Vec<String> {
    let mut out: Vec<String> =
        SIGNALS.iter().flat_map(|(s, _, _)| METRICS.iter().map(move |m| format!("{s}.{m}"))).collect();
    out.extend(RIDE_METRICS.map(String::from));
    out.extend(["inertance.min".to_string(), "inertance.max".to_string()]);
    out
}

/// Every summary metric of one response, in [`metric_names`] order: each signal of
/// [`SIGNALS`] (body acceleration, dynamic tyre load, suspension travel, in that order) by
/// `model::metrics::SignalMetrics`, then the ride measures ([`RIDE_METRICS`], the tyre-load
/// ratio against `static_load` [N]), then the lowest and highest inertance.
pub fn summary(
    time: &[f64],
    signals: [&[f64]; 3],
    inertance: &[f64],
    static_load: f64,
    settings: &crate::model::metrics::MetricSettings,
) -> Vec<f64> {
    let mut first = SummaryStream::new(static_load, settings);
    first.push_columns(time, signals, inertance);
    first.second_pass().finish_over(time, signals)
}

/// [`summary`] over samples fed in order, without holding them: every sample once
/// ([`SummaryStream::push_columns`]), then again for the transient measures that are relative to the
/// peak and the final value ([`SummaryStream::second_pass`]).
#[derive(Debug, Clone)]
pub struct SummaryStream {
    signals: [crate::model::metrics::SignalStream; 3],
    ride: crate::model::metrics::RideStream,
    inertance: (f64, f64),
}

/// The second pass of a [`SummaryStream`].
#[derive(Debug, Clone)]
pub struct SummarySecondPass {
    signals: [crate::model::metrics::SignalSecondPass; 3],
    ride: crate::model::metrics::RideMetrics,
    inertance: (f64, f64),
}

impl SummaryStream {
    pub fn new(static_load: f64, settings: &crate::model::metrics::MetricSettings) -> SummaryStream {
        SummaryStream {
            signals: std::array::from_fn(|_| crate::model::metrics::SignalStream::new(settings)),
            ride: crate::model::metrics::RideStream::new(static_load, settings),
            inertance: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    /// The next samples, as columns: time, the [`SIGNALS`] in order, the inertance. Taken a
    /// measure at a time, which keeps each one's state in registers; each measure still sees
    /// its samples in order, so chunks fed one after another give the numbers of the whole.
    pub fn push_columns(&mut self, time: &[f64], signals: [&[f64]; 3], inertance: &[f64]) {
        for (stream, x) in self.signals.iter_mut().zip(signals) {
            stream.push_slice(time, x);
        }
        self.ride.push_columns(time, signals[0], signals[1]);
        self.inertance = inertance.iter().fold(self.inertance, |(lo, hi), &b| (lo.min(b), hi.max(b)));
    }

    /// Every sample of a chunk of a simulation.
    pub fn push_samples(&mut self, s: &crate::model::quarter_car::Samples) {
        self.push_columns(
            &s.time,
            [&s.body_acceleration, &s.dynamic_tire_load, &s.suspension_travel],
            &s.inertance,
        );
    }

    pub fn second_pass(self) -> SummarySecondPass {
        SummarySecondPass {
            signals: self.signals.map(|s| s.second_pass()),
            ride: self.ride.finish(),
            inertance: self.inertance,
        }
    }
}

impl SummarySecondPass {
    /// [`SummaryStream::push_columns`] of the second pass.
    pub fn push_columns(&mut self, time: &[f64], signals: [&[f64]; 3]) {
        for (stream, x) in self.signals.iter_mut().zip(signals) {
            time.iter().zip(x).for_each(|(&t, &v)| stream.push(t, v));
        }
    }

    pub fn push_samples(&mut self, s: &crate::model::quarter_car::Samples) {
        self.push_columns(&s.time, [&s.body_acceleration, &s.dynamic_tire_load, &s.suspension_travel]);
    }

    /// The metrics in [`metric_names`] order.
    pub fn finish(self) -> Vec<f64> {
        self.finish_with(|_, s| s.finish())
    }

    /// [`SummarySecondPass::finish`] after every sample of the run given whole
    /// (`SignalSecondPass::over`), instead of pushed.
    pub fn finish_over(self, time: &[f64], signals: [&[f64]; 3]) -> Vec<f64> {
        self.finish_with(|i, s| s.over(time, signals[i]))
    }

    fn finish_with(
        self,
        measure: impl Fn(usize, crate::model::metrics::SignalSecondPass) -> crate::model::metrics::SignalMetrics,
    ) -> Vec<f64> {
        let mut out = Vec::with_capacity(21);
        for (i, s) in self.signals.into_iter().enumerate() {
            let m = measure(i, s);
            out.extend([m.rms, m.peak, m.rise_time, m.settling_time, m.overshoot]);
        }
        let ride = self.ride;
        out.extend([ride.weighted_rms, ride.vdv, ride.crest_factor, ride.rms_ratio]);
        out.extend([self.inertance.0, self.inertance.1]);
        out
    }
}

/// [`metric_names`] for the lifetime of the program (a task kind's frame columns).
pub fn metric_names_static() -> &'static [&'static str] {
    static NAMES: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    NAMES.get_or_init(|| metric_names().into_iter().map(|n| &*Box::leak(n.into_boxed_str())).collect())
}

/// The printing of a summary metric, or `None` for a name that is not one.
pub fn metric(name: &str) -> Option<Quantity> {
    // RMS responses predicted on a random road (frequency-response studies): the time metric's
    // label, unit and precision, so the two compare at a glance (captions say "predicted").
    if let Some(time_metric) = name.strip_prefix("random.") {
        let q = metric(time_metric)?;
        return Some(Quantity { name: name.to_string(), ..q });
    }
    // A metric's elasticity (sensitivity studies): relative change per relative change of an
    // input, without a unit.
    if let Some(of) = name.strip_suffix(".elasticity") {
        let q = metric(of)?;
        let label = format!("Elasticity of {}", q.label);
        return Some(Quantity { name: name.to_string(), label, unit: "", scale: 1.0, decimals: 3 });
    }
    let (signal, measure) = name.split_once('.')?;
    let q = |label: String, unit, scale, decimals| Quantity {
        name: name.to_string(),
        label,
        unit,
        scale,
        decimals,
    };
    // Smith & Wang's H2 measures and the modes of a frequency-response study.
    match (signal, measure) {
        ("h2", "J1") => return Some(q("J1, body acceleration".into(), "m/s²", 1.0, 4)),
        ("h2", "J3") => return Some(q("J3, dynamic tire load".into(), "N", 1.0, 2)),
        ("h2", "J5") => return Some(q("J5, suspension travel".into(), "mm", 1e3, 3)),
        (m, "frequency") if mode_number(m).is_some() => {
            return Some(q(format!("Mode {} frequency", mode_number(m)?), "Hz", 1.0, 3))
        }
        (m, "damping_ratio") if mode_number(m).is_some() => {
            return Some(q(format!("Mode {} damping ratio", mode_number(m)?), "", 1.0, 3))
        }
        (p, "time_constant") if pole_number(p).is_some() => {
            return Some(q(format!("Real pole {} time constant", pole_number(p)?), "ms", 1e3, 2))
        }
        _ => {}
    }
    if signal == "inertance" {
        return match measure {
            "min" => Some(q("Lowest inertance".into(), "kg", 1.0, 2)),
            "max" => Some(q("Highest inertance".into(), "kg", 1.0, 2)),
            _ => None,
        };
    }
    match name {
        "body_acceleration.weighted_rms" => {
            return Some(q("Weighted RMS body acceleration (ISO 2631-1 Wk)".into(), "m/s²", 1.0, 4))
        }
        "body_acceleration.vdv" => return Some(q("Vibration dose value (Wk)".into(), "m/s^1.75", 1.0, 4)),
        "body_acceleration.crest_factor" => {
            return Some(q("Crest factor of weighted body acceleration".into(), "", 1.0, 2))
        }
        "dynamic_tire_load.rms_ratio" => {
            return Some(q("RMS dynamic tire load / static load".into(), "", 1.0, 4))
        }
        _ => {}
    }
    let &(_, reading, unit) = SIGNALS.iter().find(|(s, _, _)| *s == signal)?;
    let lower = reading.to_lowercase();
    // Amplitudes print as the paper's Table 6 does (4 decimals of m/s², 2 of N); travel in mm.
    let (unit, scale, decimals) = match unit {
        "m" => ("mm", 1e3, 2),
        "N" => ("N", 1.0, 2),
        u => (u, 1.0, 4),
    };
    match measure {
        "rms" => Some(q(format!("RMS {lower}"), unit, scale, decimals)),
        "peak" => Some(q(format!("Peak {lower}"), unit, scale, decimals)),
        // A tyre load rises in a few ms: a tenth of a µs more (the precision the paper prints).
        "rise_time" => Some(q(format!("Rise time of {lower}"), "ms", 1e3, if unit == "N" { 4 } else { 3 })),
        "settling_time" => Some(q(format!("Settling time of {lower}"), "s", 1.0, 2)),
        "overshoot" => Some(q(format!("Overshoot of {lower}"), "%", 1.0, 3)),
        _ => None,
    }
}

/// `mode3` -> 3.
fn mode_number(signal: &str) -> Option<usize> {
    signal.strip_prefix("mode")?.parse().ok().filter(|n| *n > 0)
}

/// `pole3` -> 3 (a real eigenvalue's column, `pole3.time_constant`).
fn pole_number(signal: &str) -> Option<usize> {
    signal.strip_prefix("pole")?.parse().ok().filter(|n| *n > 0)
}

// ---------------------------------------------------------------- inputs

/// How an input is printed: a design parameter, a road's, the solver's (the `vary:` paths'
/// leaves, the paper's table rows).
pub struct Param {
    pub name: &'static str,
    pub label: &'static str,
    pub symbol: &'static str,
    /// SI unit, as the specs and the paper's tables give it.
    pub unit: &'static str,
    /// Unit on plot axes and in study tables, and the factor from SI.
    pub display_unit: &'static str,
    pub display_scale: f64,
    pub display_decimals: usize,
}

const fn param(
    name: &'static str,
    label: &'static str,
    symbol: &'static str,
    unit: &'static str,
    display: (&'static str, f64, usize),
) -> Param {
    Param {
        name,
        label,
        symbol,
        unit,
        display_unit: display.0,
        display_scale: display.1,
        display_decimals: display.2,
    }
}

pub const INPUTS: &[Param] = &[
    param("density", "Density", "ρ", "kg/m³", ("kg/m³", 1.0, 0)),
    param("outer_diameter", "Outer diameter", "d_o", "m", ("mm", 1e3, 1)),
    param("inner_diameter", "Inner diameter", "d_i", "m", ("mm", 1e3, 1)),
    param("slot_offset", "Distance between centre hole and slots", "a", "m", ("mm", 1e3, 1)),
    param("slot_length", "Length of slots", "L", "m", ("mm", 1e3, 1)),
    param("thickness", "Thickness", "t", "m", ("mm", 1e3, 1)),
    param("pitch", "Ball-screw pitch", "p", "m", ("mm", 1e3, 1)),
    param("spring_constant", "Spring constant", "k", "N/m", ("N/m", 1.0, 0)),
    param("slot_count", "Number of slots", "n", "", ("", 1.0, 0)),
    param("slider_stop", "Slider stop", "e_max", "", ("", 1.0, 0)),
    param("sprung_mass", "Sprung mass", "m_s", "kg", ("kg", 1.0, 1)),
    param("unsprung_mass", "Unsprung mass", "m_u", "kg", ("kg", 1.0, 1)),
    param("suspension_stiffness", "Suspension stiffness", "k", "N/m", ("N/m", 1.0, 0)),
    param("suspension_damping", "Suspension damping", "c", "N s/m", ("N s/m", 1.0, 0)),
    param("tire_stiffness", "Tire stiffness", "k_t", "N/m", ("N/m", 1.0, 0)),
    // Inputs a quarter-car study may vary besides the designs'.
    param("inertance", "Passive inertance", "b", "kg", ("kg", 1.0, 2)),
    param("height", "Road step height", "h", "m", ("mm", 1e3, 1)),
    param("duration", "Duration", "T", "s", ("s", 1.0, 3)),
    param("sample_rate", "Sample rate", "f_s", "Hz", ("Hz", 1.0, 0)),
    param("rtol", "Solver rtol", "", "", ("", 1.0, 12)),
    param("atol", "Solver atol", "", "", ("", 1.0, 15)),
    param("max_step", "Largest solver step", "", "s", ("s", 1.0, 6)),
    // Roads (`road.<kind>.<parameter>`, `road.speed`).
    param("speed", "Vehicle speed", "v", "m/s", ("m/s", 1.0, 1)),
    param("roughness", "Road roughness", "Gd(n0)", "m³", ("1e-6 m³", 1e6, 0)),
    param("waviness", "Road waviness", "w", "", ("", 1.0, 2)),
    param("seed", "Road seed", "", "", ("", 1.0, 0)),
    param("amplitude", "Road amplitude", "A", "m", ("mm", 1e3, 1)),
    param("frequency", "Road frequency", "f", "Hz", ("Hz", 1.0, 2)),
    param("length", "Road length", "L", "m", ("m", 1.0, 2)),
    param("start", "Bump start", "", "s", ("s", 1.0, 3)),
];

impl Param {
    /// An SI value at the input's printed precision, in display units ("96.6" for a pitch of
    /// 0.0966 m).
    pub fn display(&self, si: f64) -> String {
        crate::format::fixed(si * self.display_scale, self.display_decimals)
    }

    /// An input value the spec wrote (a `for_each` value), already in display units: at the
    /// parameter's printed precision, or an unknown parameter's (a strut element's) as written
    /// ("10000", "0.05"), not at a guessed precision ("10000.0000").
    pub fn show_input(&self, shown: f64) -> String {
        if self.label.is_empty() {
            crate::format::input(shown)
        } else {
            crate::format::fixed(shown, self.display_decimals)
        }
    }
}

/// Metadata for a parameter name; unknown names are shown as they are, in SI.
pub fn param_info(name: &str) -> Param {
    INPUTS.iter().find(|p| p.name == name).map_or(
        Param {
            name: "",
            label: "",
            symbol: "",
            unit: "",
            display_unit: "",
            display_scale: 1.0,
            display_decimals: 4,
        },
        |p| param(p.name, p.label, p.symbol, p.unit, (p.display_unit, p.display_scale, p.display_decimals)),
    )
}

/// "Density ρ (kg/m³)" in display units, for axes and column headers.
pub fn param_axis(name: &str) -> String {
    let p = param_info(name);
    if p.label.is_empty() {
        return name.to_string();
    }
    if p.display_unit.is_empty() {
        format!("{} {}", p.label, p.symbol)
    } else {
        format!("{} {} ({})", p.label, p.symbol, p.display_unit)
    }
}

pub fn param_display(name: &str, si: f64) -> String {
    let p = param_info(name);
    p.display(si)
}

/// A strut element's value is printed as the vehicle's input of its unit is: an inerter's
/// inertance as `inertance`, a spring's stiffness as `suspension_stiffness`, a damper's
/// coefficient as `suspension_damping` ("435 N s/m", not "434.8104").
const ELEMENT_AS: [(&str, &str); 3] =
    [("kg", "inertance"), ("N/m", "suspension_stiffness"), ("N s/m", "suspension_damping")];

/// The printing of the input at `path`, whose unit the study recorded as `unit` when the path
/// does not say it (a strut's element, `strut.c`): a known parameter of that unit as itself
/// (a variable inerter's `strut.vi.pitch`), an element by [`ELEMENT_AS`], anything else as
/// written. A for_each value keeps being shown as written (`Param::show_input`).
pub fn input_param(path: &str, unit: Option<&str>) -> Param {
    let p = param_info(crate::inputs::leaf(path));
    let Some(unit) = unit else { return p };
    if !p.label.is_empty() && p.unit == unit {
        return p;
    }
    let unknown = param_info("");
    match ELEMENT_AS.iter().find(|(u, _)| *u == unit) {
        Some(&(unit, name)) => {
            let as_input = param_info(name);
            Param { unit, display_unit: unit, display_decimals: as_input.display_decimals, ..unknown }
        }
        None => unknown,
    }
}

/// A curve's label as a reader wants it: each `<input path> = <value>` part (as `vary:` names
/// runs: "vehicle.suspension_damping = 500") becomes the quantity's symbol, value and unit
/// ("c = 500 N s/m"); parts that are not a known input path stay as they are.
pub fn readable_label(label: &str) -> String {
    let readable = |part: &str| -> Option<String> {
        let (path, value) = part.split_once(" = ")?;
        let (_, name) = path.rsplit_once('.')?;
        let x: f64 = value.trim().parse().ok()?;
        let p = param_info(name);
        if p.label.is_empty() {
            return None;
        }
        let symbol = if p.symbol.is_empty() { p.label } else { p.symbol };
        // A display unit with a factor in it ("1e-6 m³") reads worse than SI.
        let (scale, unit) = match p.display_unit.chars().next() {
            Some(c) if c.is_ascii_digit() => (1.0, p.unit),
            _ => (p.display_scale, p.display_unit),
        };
        let shown = tidy_point(&crate::format::input(x * scale));
        Some(if unit.is_empty() {
            format!("{symbol} = {shown}")
        } else {
            format!("{symbol} = {shown} {unit}")
        })
    };
    label
        .split(", ")
        .map(|part| readable(part).unwrap_or_else(|| part.to_string()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A point's value as a reader wants it: grid points carry rounding noise
/// (`0.037500000000000006`), shown to 12 significant digits (`0.0375`).
pub fn tidy_point(value: &str) -> String {
    match value.parse::<f64>() {
        Ok(x) if x.is_finite() => {
            format!("{x:.11e}").parse::<f64>().map_or_else(|_| value.to_string(), |x| x.to_string())
        }
        _ => value.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_metric_has_a_printing() {
        let names = metric_names();
        assert_eq!(names.len(), 21);
        for name in &names {
            assert!(metric(name).is_some(), "{name}");
        }
        assert_eq!(metric("body_acceleration.rms").unwrap().axis(), "RMS body acceleration (m/s²)");
        assert_eq!(metric("suspension_travel.peak").unwrap().unit, "mm");
        assert!(metric("body_acceleration.mean").is_none());
    }
}
