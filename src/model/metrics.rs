//! Performance measures of a sampled response. Each definition lives here once; the report's
//! glossary quotes these doc comments.
//!
//! The paper does not define Table 5's metrics. The signals it measures (body acceleration,
//! dynamic tyre load) start and end at zero, so the textbook step-response measures, which are
//! relative to a final value (MATLAB `stepinfo`: levels of |y_final - y_0|), are taken relative
//! to the signal's *peak* instead (as `stepinfo` does for settling with its "peak error"
//! reference, which for a signal ending at zero is the peak). Thresholds are parameters
//! (`MetricSettings`); README "Table 5 metric definitions" records which choice comes closest to
//! the paper: 10-90 % rise with the step just after the first sample gives the paper's ~0.79 ms
//! dynamic-tyre-load rise (0.800 ms); a 0.2 % settling band gives its 2.43 s settling of the body
//! acceleration without inerter; no standard overshoot definition gives its ~0.7 %.

/// Thresholds of the transient measures.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSettings {
    /// Rise time starts when |x| first reaches this fraction of its peak.
    pub rise_low: f64,
    /// ... and ends when |x| first reaches this fraction of its peak.
    pub rise_high: f64,
    /// Settling band, a fraction of the peak |x|.
    pub settling_band: f64,
    /// Whether the transient measures (rise time, settling time, overshoot) see the first
    /// sample as the rest value 0 from before the step, i.e. the step arriving just *after* the
    /// first sample, as a logger that samples the input at t = 0- records it. The simulation's
    /// own first sample already sees the step (`Road::displacement`), so by default (false) a
    /// signal that jumps at t = 0, like the dynamic tyre load, has a rise time of 0. RMS and
    /// peak always use the samples as they are.
    #[serde(default)]
    pub step_after_first_sample: bool,
    /// `[from, to]` [s]: every metric over the samples in this window only (to leave out a
    /// start-up transient); `None`: the whole run. The Wk filter still runs from t = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
}

/// Defaults: MATLAB `stepinfo`'s 10-90 % rise and 2 % settling thresholds, samples as simulated.
impl Default for MetricSettings {
    fn default() -> Self {
        MetricSettings {
            rise_low: 0.1,
            rise_high: 0.9,
            settling_band: 0.02,
            step_after_first_sample: false,
            window: None,
        }
    }
}

/// The five measures of one signal.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SignalMetrics {
    pub rms: f64,
    pub peak: f64,
    pub rise_time: f64,
    pub settling_time: f64,
    pub overshoot: f64,
}

impl SignalMetrics {
    pub fn of(time: &[f64], x: &[f64], settings: &MetricSettings) -> SignalMetrics {
        let range = window_range(time, settings.window);
        let (time, x) = (&time[range.clone()], &x[range]);
        let from_rest;
        let transient = if settings.step_after_first_sample && !x.is_empty() {
            from_rest = std::iter::once(0.0).chain(x[1..].iter().copied()).collect::<Vec<f64>>();
            &from_rest[..]
        } else {
            x
        };
        SignalMetrics {
            rms: rms(x),
            peak: peak(x),
            rise_time: rise_time(time, transient, settings.rise_low, settings.rise_high),
            settling_time: settling_time(time, transient, settings.settling_band),
            overshoot: overshoot(transient),
        }
    }
}

/// The indices of the samples whose times lie in `window` ([from, to], both included); all
/// of them for `None`.
pub fn window_range(time: &[f64], window: Option<[f64; 2]>) -> std::ops::Range<usize> {
    match window {
        None => 0..time.len(),
        Some([from, to]) => {
            let start = time.partition_point(|&t| t < from);
            let end = time.partition_point(|&t| t <= to).max(start);
            start..end
        }
    }
}

/// Why a metrics window cannot be used for a run of `duration` [s], if it cannot.
pub fn window_error([from, to]: [f64; 2], duration: f64) -> Option<String> {
    if !(from.is_finite() && to.is_finite() && from >= 0.0) {
        return Some(format!("must be [from, to] with 0 <= from, got [{from}, {to}]"));
    }
    if from >= to {
        return Some(format!("is reversed or empty: from {from} s must be below to {to} s"));
    }
    if to > duration {
        return Some(format!("ends at {to} s, after the run's {duration} s"));
    }
    None
}

/// Ride measures of a run (ISO 2631-1 comfort and road holding), over the metrics window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RideMetrics {
    /// RMS of the Wk-weighted body acceleration [m/s^2] (ISO 2631-1 Eq 1).
    pub weighted_rms: f64,
    /// Vibration dose value of the weighted body acceleration [m/s^1.75] (ISO 2631-1 Eq 9).
    pub vdv: f64,
    /// Peak over RMS of the weighted body acceleration.
    pub crest_factor: f64,
    /// RMS dynamic tyre load over the static tyre load (m_s + m_u) g: road holding.
    pub rms_ratio: f64,
}

/// Standard gravity [m/s^2].
pub const GRAVITY: f64 = 9.80665;

impl RideMetrics {
    /// From uniformly sampled body acceleration and dynamic tyre load; `static_load` [N] is
    /// (m_s + m_u) g. The Wk filter runs over the whole record from rest, then the window
    /// selects samples.
    pub fn of(
        time: &[f64],
        body_acceleration: &[f64],
        dynamic_tire_load: &[f64],
        static_load: f64,
        settings: &MetricSettings,
    ) -> RideMetrics {
        let dt = if time.len() > 1 { time[1] - time[0] } else { 1.0 };
        let weighted = super::comfort::weighted(body_acceleration, dt);
        let range = window_range(time, settings.window);
        let aw = &weighted[range.clone()];
        RideMetrics {
            weighted_rms: rms(aw),
            vdv: super::comfort::vibration_dose_value(aw, dt),
            crest_factor: super::comfort::crest_factor(aw),
            rms_ratio: rms(&dynamic_tire_load[range]) / static_load,
        }
    }
}

/// RMS: sqrt(mean of x_i^2) over the samples, as a logged signal's RMS is computed.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Peak: the largest |x_i|.
pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// Index of the sample with the largest |x|.
fn peak_index(x: &[f64]) -> Option<usize> {
    let mut best = None;
    let mut best_abs = -1.0;
    for (i, v) in x.iter().enumerate() {
        if v.abs() > best_abs {
            best_abs = v.abs();
            best = Some(i);
        }
    }
    best
}

/// First time at which x (taken with the sign of its peak) reaches `level`, interpolating
/// linearly between samples; searched up to the peak.
fn first_crossing(time: &[f64], x: &[f64], sign: f64, level: f64, until: usize) -> f64 {
    for i in 0..=until {
        let v = sign * x[i];
        if v >= level {
            if i == 0 {
                return time[0];
            }
            let u = sign * x[i - 1];
            return time[i - 1] + (level - u) / (v - u) * (time[i] - time[i - 1]);
        }
    }
    time[until]
}

/// Rise time: from the first time |x| reaches `low` x peak to the first time it reaches
/// `high` x peak (sign of the peak, linear interpolation between samples). Zero for an empty or
/// all-zero signal.
pub fn rise_time(time: &[f64], x: &[f64], low: f64, high: f64) -> f64 {
    let Some(p) = peak_index(x) else { return 0.0 };
    let sign = x[p].signum();
    let pk = x[p].abs();
    if pk == 0.0 {
        return 0.0;
    }
    first_crossing(time, x, sign, high * pk, p) - first_crossing(time, x, sign, low * pk, p)
}

/// Settling time: the last time |x - x_final| exceeds `band` x peak |x|, measured from the first
/// sample (interpolated to the band crossing); x_final is the last sample.
pub fn settling_time(time: &[f64], x: &[f64], band: f64) -> f64 {
    let (Some(&last), Some(&t0)) = (x.last(), time.first()) else { return 0.0 };
    let tol = band * peak(x);
    for i in (0..x.len()).rev() {
        let d = (x[i] - last).abs();
        if d > tol {
            if i + 1 >= x.len() {
                return time[i] - t0;
            }
            let dn = (x[i + 1] - last).abs();
            let frac = if d == dn { 0.0 } else { (d - tol) / (d - dn) };
            return time[i] + frac * (time[i + 1] - time[i]) - t0;
        }
    }
    0.0
}

/// Overshoot [%]: how far the signal swings past zero after its peak, as a percentage of the
/// peak: 100 x (largest excursion of opposite sign after the peak) / |peak|.
pub fn overshoot(x: &[f64]) -> f64 {
    let Some(p) = peak_index(x) else { return 0.0 };
    let pk = x[p];
    if pk == 0.0 {
        return 0.0;
    }
    let opposite = x[p..].iter().fold(0.0_f64, |m, v| m.max(-v * pk.signum()));
    100.0 * opposite / pk.abs()
}
