//! Performance measures of a sampled response. Each definition lives here once; the report's
//! glossary quotes these doc comments.
//!
//! The paper does not define Table 5's metrics. The signals measured (body acceleration,
//! dynamic tyre load) start and end at zero, so the textbook step-response measures, which are
//! relative to a final value (MATLAB `stepinfo`: levels of |y_final - y_0|), are taken relative
//! to the signal's *peak* instead (as `stepinfo` does for settling with its "peak error"
//! reference, which for a signal ending at zero is the peak). Thresholds are parameters
//! (`MetricSettings`); src/model/README.md, "Table 5 metric definitions", records which choice comes closest to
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
        let mut first = SignalStream::new(settings);
        time.iter().zip(x).for_each(|(&t, &v)| first.push(t, v));
        first.second_pass().over(time, x)
    }
}

/// The measures of one signal over its samples fed in order, without holding them: a first
/// pass ([`SignalStream::push`] every sample) finds the RMS, the peak, the overshoot and the
/// final value; rise and settling times are relative to those, so a second pass over the same
/// samples ([`SignalStream::second_pass`]) finds them. The numbers are those of
/// [`rise_time`], [`settling_time`] and [`overshoot`] over the whole series, bit for bit (the
/// same operations in the same order): those are this computed over one slice.
#[derive(Debug, Clone)]
pub struct SignalStream {
    window: Option<[f64; 2]>,
    step_after_first_sample: bool,
    rise: [f64; 2],
    settling_band: f64,
    first_time: Option<f64>,
    running: Running,
}

/// What the first pass keeps of the samples in the window so far, a sample at a time
/// ([`Running::take`]).
#[derive(Debug, Clone, Copy)]
struct Running {
    /// Samples in the window so far.
    count: usize,
    rms: Rms,
    peak: f64,
    /// Of the transient (the samples, the first one taken as 0 if `step_after_first_sample`):
    /// the first largest |x|, its index, the largest -x and x since it, its peak and last value.
    best: Option<(usize, f64)>,
    best_abs: f64,
    since_best: [f64; 2],
    transient_peak: f64,
    last: f64,
}

impl Running {
    /// One sample in the window, as sampled (`x`) and as the transient sees it (`v`). A
    /// largest |x| is kept with `>` rather than `f64::max`: the same for values that are never
    /// -0, and a NaN is never kept by either.
    #[inline]
    fn take(&mut self, x: f64, v: f64) {
        self.rms.push(x);
        if x.abs() > self.peak {
            self.peak = x.abs();
        }
        let size = v.abs();
        if size > self.best_abs {
            self.best_abs = size;
            self.best = Some((self.count, v));
            self.since_best = [0.0; 2];
        }
        let [below, above] = EXCURSIONS;
        self.since_best = [self.since_best[0].max(below(v)), self.since_best[1].max(above(v))];
        if size > self.transient_peak {
            self.transient_peak = size;
        }
        self.last = v;
        self.count += 1;
    }

    /// [`Running::take`] of each sample of `x` in turn, each taken as sampled (`v` = `x`), to
    /// the same bits, in passes that need not wait on one another sample by sample: the sum
    /// of squares in order (its bits depend on the order); the largest |x| in any order (a
    /// magnitude is never -0 and a NaN is never kept, so the largest is one value whatever the
    /// order), its first place the best; the largest excursions since the best likewise,
    /// except when that largest is a zero, whose sign may depend on the order: then in order.
    fn take_run(&mut self, x: &[f64]) {
        let Some(&last) = x.last() else { return };
        let mut rms = self.rms;
        x.iter().for_each(|&v| rms.push(v));
        self.rms = rms;
        let largest = order_free_max(f64::NEG_INFINITY, x, f64::abs);
        if largest > self.peak {
            self.peak = largest;
        }
        if largest > self.transient_peak {
            self.transient_peak = largest;
        }
        let mut since_best = x;
        if largest > self.best_abs {
            let k = x.iter().position(|v| v.abs() == largest).unwrap_or(0);
            self.best_abs = largest;
            self.best = Some((self.count + k, x[k]));
            self.since_best = [0.0; 2];
            since_best = &x[k..];
        }
        let excursion = |from: f64, f: fn(f64) -> f64| {
            let m = order_free_max(from, since_best, f);
            if m == 0.0 {
                since_best.iter().fold(from, |m, &v| m.max(f(v)))
            } else {
                m
            }
        };
        let [below, above] = EXCURSIONS;
        self.since_best = [excursion(self.since_best[0], below), excursion(self.since_best[1], above)];
        self.last = last;
        self.count += x.len();
    }
}

/// Overshoot: the excursions opposite to a positive and to a negative peak, whose largest from
/// the peak on (`Running::since_best`) each sign of peak reads.
const EXCURSIONS: [fn(f64) -> f64; 2] = [|v| -v * 1.0, |v| -v * -1.0];

/// The largest of `from` and `f` of each of `x` by `f64::max`, in eight lanes (which the
/// compiler makes vector instructions, and enough that no lane waits on its previous maximum),
/// so not in sample order: the same value as the fold in order except in the sign of a zero.
#[inline]
fn order_free_max(from: f64, x: &[f64], f: fn(f64) -> f64) -> f64 {
    const LANES: usize = 8;
    let mut lanes = [from; LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (lane, &v) in lanes.iter_mut().zip(chunk) {
            *lane = lane.max(f(v));
        }
    }
    let lanes_max = lanes.iter().fold(from, |m, &l| m.max(l));
    rest.iter().fold(lanes_max, |m, &v| m.max(f(v)))
}

/// A sample's time and its distance from the final value.
type TimedDistance = (f64, f64);

/// The second pass of a [`SignalStream`]: rise and settling times.
#[derive(Debug, Clone)]
pub struct SignalSecondPass {
    first: SignalStream,
    count: usize,
    /// Rise: (level, crossing time once found) for the low and high levels; the previous
    /// transient sample (time, sign x).
    levels: [(f64, Option<f64>); 2],
    previous: Option<(f64, f64)>,
    until_time: Option<f64>,
    /// Settling: the last sample outside the band (time, |x - x_final|) and the one after it.
    outside: Option<(TimedDistance, Option<TimedDistance>)>,
}

impl SignalStream {
    pub fn new(settings: &MetricSettings) -> SignalStream {
        SignalStream {
            window: settings.window,
            step_after_first_sample: settings.step_after_first_sample,
            rise: [settings.rise_low, settings.rise_high],
            settling_band: settings.settling_band,
            first_time: None,
            running: Running {
                count: 0,
                rms: Rms::default(),
                peak: 0.0,
                best: None,
                best_abs: -1.0,
                since_best: [0.0; 2],
                transient_peak: 0.0,
                last: 0.0,
            },
        }
    }

    /// The sample as the measures see it: `None` outside the window; else its transient value.
    fn transient(&self, t: f64, x: f64, count: usize) -> Option<f64> {
        if !in_window(t, self.window) {
            return None;
        }
        Some(if self.step_after_first_sample && count == 0 { 0.0 } else { x })
    }

    /// The next sample (time [s], value), in order.
    pub fn push(&mut self, t: f64, x: f64) {
        let Some(v) = self.transient(t, x, self.running.count) else { return };
        self.first_time.get_or_insert(t);
        self.running.take(x, v);
    }

    /// [`SignalStream::push`] of each sample in turn (the same numbers, to the bit): the
    /// window cut once, the first sample (which may stand for the rest value) pushed alone,
    /// then the rest taken as a run ([`Running::take_run`]).
    pub fn push_slice(&mut self, time: &[f64], x: &[f64]) {
        let n = time.len().min(x.len());
        let measured = window_range(&time[..n], self.window);
        let t0 = time.get(measured.start).copied();
        let x = &x[measured];
        let (Some((&x0, rest)), Some(t0)) = (x.split_first(), t0) else { return };
        let rest = if self.running.count == 0 {
            self.push(t0, x0);
            rest
        } else {
            x
        };
        self.running.take_run(rest);
    }

    /// Ready for the second pass, over the same samples.
    pub fn second_pass(self) -> SignalSecondPass {
        let pk = self.running.best.map_or(0.0, |(_, v)| v.abs());
        let levels = self.rise.map(|f| (f * pk, None));
        SignalSecondPass { first: self, count: 0, levels, previous: None, until_time: None, outside: None }
    }
}

/// One sample `sv` (the transient in the peak's sign) at time `t`, up to the peak: the first
/// crossing of each rise level, linear between samples, and the sample kept as the previous.
fn rise_sample(levels: &mut [(f64, Option<f64>); 2], previous: &mut Option<(f64, f64)>, t: f64, sv: f64) {
    for (level, crossing) in levels.iter_mut() {
        if crossing.is_none() && sv >= *level {
            *crossing = Some(match *previous {
                None => t,
                Some((tp, u)) => tp + (*level - u) / (sv - u) * (t - tp),
            });
        }
    }
    *previous = Some((t, sv));
}

impl SignalSecondPass {
    /// The next sample, as given to the first pass.
    pub fn push(&mut self, t: f64, x: f64) {
        let Some(v) = self.first.transient(t, x, self.count) else { return };
        let i = self.count;
        self.count += 1;
        if let Some((p, peak_value)) = self.first.running.best {
            if i <= p {
                rise_sample(&mut self.levels, &mut self.previous, t, peak_value.signum() * v);
                if i == p {
                    self.until_time = Some(t);
                }
            }
        }
        let tol = self.first.settling_band * self.first.running.transient_peak;
        let d = (v - self.first.running.last).abs();
        if let Some((_, next @ None)) = &mut self.outside {
            *next = Some((t, d));
        }
        if d > tol {
            self.outside = Some(((t, d), None));
        }
    }

    /// The measures after every sample of the run (`time`, `x` whole, the first pass having
    /// seen them all), the same to the bit as [`SignalSecondPass::push`] of each in turn: the
    /// rise crossings are searched from the start up to the peak, the settling from the end
    /// backwards, so only the samples they depend on are read.
    pub fn over(mut self, time: &[f64], x: &[f64]) -> SignalMetrics {
        let window = self.first.window;
        let start = time.iter().position(|&t| in_window(t, window)).unwrap_or(time.len());
        let end = time.iter().rposition(|&t| in_window(t, window)).map_or(start, |k| k + 1);
        let first = &self.first;
        let v = |k: usize| if first.step_after_first_sample && k == start { 0.0 } else { x[k] };
        if let Some((p, peak_value)) = first.running.best {
            for (k, &t) in time.iter().enumerate().take(start + p + 1).skip(start) {
                rise_sample(&mut self.levels, &mut self.previous, t, peak_value.signum() * v(k));
                if self.levels.iter().all(|(_, c)| c.is_some()) {
                    break;
                }
            }
            self.until_time = Some(time[start + p]);
        }
        let tol = first.settling_band * first.running.transient_peak;
        let distance = |u: f64| (u - first.running.last).abs();
        let d = |k: usize| distance(v(k));
        // Whole blocks of eight inside the band are passed over first (a test the compiler
        // makes vector compares); the first sample, which may stand for the rest value, is
        // never in a block.
        const BLOCK: usize = 8;
        let mut searched_to = end;
        while searched_to >= start + 1 + BLOCK {
            let block = &x[searched_to - BLOCK..searched_to];
            if block.iter().fold(false, |out, &u| out | (distance(u) > tol)) {
                break;
            }
            searched_to -= BLOCK;
        }
        self.outside = (start..searched_to).rev().find(|&k| d(k) > tol).map(|k| {
            let next = (k + 1 < end).then(|| (time[k + 1], d(k + 1)));
            ((time[k], d(k)), next)
        });
        self.finish()
    }

    pub fn finish(self) -> SignalMetrics {
        let first = &self.first;
        let rise_time = match first.running.best {
            Some((_, v)) if v.abs() != 0.0 => {
                let until = self.until_time.unwrap_or(0.0);
                let [low, high] = self.levels.map(|(_, c)| c.unwrap_or(until));
                high - low
            }
            _ => 0.0,
        };
        let t0 = first.first_time.unwrap_or(0.0);
        let settling_time = match self.outside {
            None => 0.0,
            Some(((ti, _), None)) => ti - t0,
            Some(((ti, d), Some((tn, dn)))) => {
                let tol = first.settling_band * first.running.transient_peak;
                let frac = if d == dn { 0.0 } else { (d - tol) / (d - dn) };
                ti + frac * (tn - ti) - t0
            }
        };
        let overshoot = match first.running.best {
            Some((_, pk)) if pk != 0.0 => {
                let opposite =
                    if pk.signum() > 0.0 { first.running.since_best[0] } else { first.running.since_best[1] };
                100.0 * opposite / pk.abs()
            }
            _ => 0.0,
        };
        SignalMetrics {
            rms: first.running.rms.value(),
            peak: first.running.peak,
            rise_time,
            settling_time,
            overshoot,
        }
    }
}

/// RMS accumulated a sample at a time: sqrt(mean of x_i^2), summed in sample order.
///
/// Squares below 1e-308 underflow to 0 and above 1e308 overflow, so a signal of 1e-300 m had
/// RMS 0 beside a nonzero peak. Beside the plain sum, the sum is also kept scaled by the
/// largest |x_i| so far (LAPACK's dnrm2 update: Blue 1978, ACM TOMS 4(1)), and taken when
/// the plain sum is out of the range where it is exact to rounding: the plain one elsewhere,
/// so every RMS of a signal of ordinary size is bit for bit what it was.
#[derive(Debug, Clone, Copy, Default)]
pub struct Rms {
    sum: f64,
    count: usize,
    /// The largest |x_i| so far, and the sum of (x_i / scale)^2.
    scale: f64,
    scaled: f64,
}

/// Below this the plain sum of squares may have lost terms to underflow (each square under
/// 2.2e-308 is subnormal or 0), so the scaled sum is taken.
const PLAIN_SUM_FLOOR: f64 = 1e-290;

impl Rms {
    pub fn push(&mut self, x: f64) {
        self.sum += x * x;
        self.count += 1;
        let a = x.abs();
        if a > self.scale {
            self.scaled = 1.0 + self.scaled * (self.scale / a) * (self.scale / a);
            self.scale = a;
        } else if a > 0.0 {
            self.scaled += (a / self.scale) * (a / self.scale);
        } else if a.is_nan() {
            self.scaled = f64::NAN;
        }
    }

    /// 0 for no samples.
    pub fn value(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let n = self.count as f64;
        if self.sum.is_finite() && (self.sum >= PLAIN_SUM_FLOOR || self.scale == 0.0) || self.sum.is_nan() {
            return (self.sum / n).sqrt();
        }
        self.scale * (self.scaled / n).sqrt()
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

/// Whether a sample at `t` lies in `window` (as [`window_range`] selects it from sorted times).
pub fn in_window(t: f64, window: Option<[f64; 2]>) -> bool {
    window.is_none_or(|[from, to]| t >= from && t <= to)
}

/// How many of the samples of a run of `duration` [s] at `sample_rate` [Hz] (at i /
/// sample_rate, i = 0 ..= round(duration x sample_rate)) lie in `[from, to]`, counted as
/// [`window_range`] selects them.
pub fn samples_in_window([from, to]: [f64; 2], duration: f64, sample_rate: f64) -> usize {
    let last = (duration * sample_rate).round();
    if !(last.is_finite() && from <= to) {
        return 0;
    }
    let t = |i: f64| i / sample_rate;
    // First index at or after `from`, last at or before `to`, each settled on the times
    // themselves (the products round).
    let mut first = (from * sample_rate).ceil().max(0.0);
    while first > 0.0 && t(first - 1.0) >= from {
        first -= 1.0;
    }
    while t(first) < from {
        first += 1.0;
    }
    let mut end = (to * sample_rate).floor().min(last);
    while end < last && t(end + 1.0) <= to {
        end += 1.0;
    }
    while end >= 0.0 && t(end) > to {
        end -= 1.0;
    }
    if end < first {
        0
    } else {
        (end - first) as usize + 1
    }
}

/// The fewest samples a metrics window holds: an RMS, a peak-to-peak, a settling time are
/// taken over at least two (of one, a window holds no signal; of none, every metric was 0).
pub const MIN_WINDOW_SAMPLES: usize = 2;

/// Why a metrics window cannot be used for a run of `duration` [s] sampled at `sample_rate`
/// [Hz], if it cannot.
pub fn window_error([from, to]: [f64; 2], duration: f64, sample_rate: f64) -> Option<String> {
    if !(from.is_finite() && to.is_finite() && from >= 0.0) {
        return Some(format!("must be [from, to] with 0 <= from, got [{from}, {to}]"));
    }
    if from >= to {
        return Some(format!("is reversed or empty: from {from} s must be below to {to} s"));
    }
    if to > duration {
        return Some(format!("ends at {to} s, after the run's {duration} s"));
    }
    // A rate the settings refuse is theirs to name.
    if sample_rate.is_finite() && sample_rate > 0.0 {
        let n = samples_in_window([from, to], duration, sample_rate);
        if n < MIN_WINDOW_SAMPLES {
            return Some(format!(
                "[{from}, {to}] s holds {n} sample(s) at {} Hz (one every {} s); it must hold at least \
                 {MIN_WINDOW_SAMPLES}: widen it or raise sample_rate",
                crate::format::format_value(sample_rate),
                crate::format::format_value(1.0 / sample_rate)
            ));
        }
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
        let mut stream = RideStream::new(static_load, settings);
        for ((&t, &a), &f) in time.iter().zip(body_acceleration).zip(dynamic_tire_load) {
            stream.push(t, a, f);
        }
        stream.finish()
    }
}

/// [`RideMetrics`] over samples fed in order, in one pass and without holding them.
#[derive(Debug, Clone)]
pub struct RideStream {
    static_load: f64,
    window: Option<[f64; 2]>,
    wk: super::comfort::WkStream,
    sums: RideSums,
}

/// The ride measures' running sums over the weighted samples in the window.
#[derive(Debug, Clone, Copy, Default)]
struct RideSums {
    weighted_rms: Rms,
    weighted_peak: f64,
    dose: super::comfort::DoseSum,
    tire_rms: Rms,
}

impl RideSums {
    /// One measured sample: weighted body acceleration, dynamic tyre load.
    #[inline]
    fn take(&mut self, weighted: f64, dynamic_tire_load: f64) {
        self.weighted_rms.push(weighted);
        self.weighted_peak = self.weighted_peak.max(weighted.abs());
        self.dose.push(weighted);
        self.tire_rms.push(dynamic_tire_load);
    }
}

impl RideStream {
    pub fn new(static_load: f64, settings: &MetricSettings) -> RideStream {
        RideStream { static_load, window: settings.window, wk: Default::default(), sums: RideSums::default() }
    }

    /// The next sample: time [s], body acceleration [m/s^2], dynamic tyre load [N].
    pub fn push(&mut self, t: f64, body_acceleration: f64, dynamic_tire_load: f64) {
        // The filter sees every sample from t = 0; the window only what is measured.
        let aw = self.wk.push(t, body_acceleration);
        if !in_window(t, self.window) {
            return;
        }
        self.sums.take(aw, dynamic_tire_load);
    }

    /// [`RideStream::push`] of each sample in turn: the filter over the run of samples first,
    /// then each measure over the weighted values (each still summed in sample order, so the
    /// numbers are the same to the bit), its state in registers rather than behind a call.
    pub fn push_columns(&mut self, time: &[f64], body_acceleration: &[f64], dynamic_tire_load: &[f64]) {
        const CHUNK: usize = 1024;
        let n = time.len().min(body_acceleration.len()).min(dynamic_tire_load.len());
        let mut weighted = Vec::with_capacity(CHUNK.min(n));
        for start in (0..n).step_by(CHUNK) {
            let end = (start + CHUNK).min(n);
            weighted.clear();
            self.wk.push_slice(&time[start..end], &body_acceleration[start..end], &mut weighted);
            let measured = window_range(&time[start..end], self.window);
            let mut sums = self.sums;
            for (&aw, &f) in weighted[measured.clone()].iter().zip(&dynamic_tire_load[start..end][measured]) {
                sums.take(aw, f);
            }
            self.sums = sums;
        }
    }

    pub fn finish(&self) -> RideMetrics {
        let sums = &self.sums;
        let weighted_rms = sums.weighted_rms.value();
        RideMetrics {
            weighted_rms,
            vdv: sums.dose.value(self.wk.dt()),
            crest_factor: super::comfort::crest_of(sums.weighted_peak, weighted_rms),
            rms_ratio: sums.tire_rms.value() / self.static_load,
        }
    }
}

/// RMS: sqrt(mean of x_i^2) over the samples, as a logged signal's RMS is computed.
pub fn rms(x: &[f64]) -> f64 {
    let mut r = Rms::default();
    x.iter().for_each(|&v| r.push(v));
    r.value()
}

/// Peak: the largest |x_i|.
pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// Crest factor (ISO 2631-1 6.2.1): peak |a_w| over the RMS of a_w; 0 for a zero signal, where
/// it is not defined (results show it as missing: `quantity::defined`).
pub fn crest_factor(weighted: &[f64]) -> f64 {
    super::comfort::crest_of(peak(weighted), rms(weighted))
}

/// The measures of samples `x` at `time`, whole run, the transient as sampled.
fn measures(time: &[f64], x: &[f64], rise_low: f64, rise_high: f64, settling_band: f64) -> SignalMetrics {
    let settings = MetricSettings { rise_low, rise_high, settling_band, ..MetricSettings::default() };
    SignalMetrics::of(time, x, &settings)
}

/// Rise time: from the first time |x| reaches `low` x peak to the first time it reaches
/// `high` x peak (sign of the peak, linear interpolation between samples). Zero for an empty or
/// all-zero signal.
pub fn rise_time(time: &[f64], x: &[f64], low: f64, high: f64) -> f64 {
    measures(time, x, low, high, MetricSettings::default().settling_band).rise_time
}

/// Settling time: the last time |x - x_final| exceeds `band` x peak |x|, measured from the first
/// sample (interpolated to the band crossing); x_final is the last sample.
pub fn settling_time(time: &[f64], x: &[f64], band: f64) -> f64 {
    let d = MetricSettings::default();
    measures(time, x, d.rise_low, d.rise_high, band).settling_time
}

/// Overshoot [%]: how far the signal swings past zero after its peak, as a percentage of the
/// peak: 100 x (largest excursion of opposite sign after the peak) / |peak|.
pub fn overshoot(x: &[f64]) -> f64 {
    let time: Vec<f64> = (0..x.len()).map(|i| i as f64).collect();
    let d = MetricSettings::default();
    measures(&time, x, d.rise_low, d.rise_high, d.settling_band).overshoot
}
