//! The metric definitions of `metrics.rs` on signals whose measures are known in closed form,
//! and the Table 5 finding that is a definition rather than a tuning.

use inerterlab::model::metrics::{overshoot, rise_time, rms, settling_time, MetricSettings, SignalMetrics};
use inerterlab::model::quarter_car::{simulate, Inerter, Simulation};
use std::f64::consts::PI;

fn sampled(t_end: f64, n: usize, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let time: Vec<f64> = (0..=n).map(|i| t_end * i as f64 / n as f64).collect();
    let x = time.iter().map(|&t| f(t)).collect();
    (time, x)
}

#[test]
fn rise_time_of_a_ramp_and_a_first_order_lag() {
    let (t, x) = sampled(1.0, 1000, |t| t);
    assert!((rise_time(&t, &x, 0.1, 0.9) - 0.8).abs() < 1e-12);
    assert!((rise_time(&t, &x, 0.05, 0.95) - 0.9).abs() < 1e-12);
    // 1 - e^{-t/tau}: the levels are fractions of the peak p = 1 - e^{-10}.
    let tau = 0.3;
    let (t, x) = sampled(10.0 * tau, 200_000, |t| 1.0 - (-t / tau).exp());
    let p = 1.0 - (-10.0f64).exp();
    let exact = tau * ((1.0 - 0.1 * p) / (1.0 - 0.9 * p)).ln();
    assert!((rise_time(&t, &x, 0.1, 0.9) - exact).abs() < 1e-9, "{}", rise_time(&t, &x, 0.1, 0.9));
    // A negative signal rises towards its negative peak the same way.
    let neg: Vec<f64> = x.iter().map(|v| -v).collect();
    assert!((rise_time(&t, &neg, 0.1, 0.9) - exact).abs() < 1e-9);
}

#[test]
fn settling_time_of_an_exponential_decay() {
    let tau = 0.5;
    let (t, x) = sampled(10.0, 1_000_000, |t| 3.0 * (-t / tau).exp());
    let last = *x.last().unwrap();
    for band in [0.01, 0.02, 0.05] {
        // Last time |x - x_final| > band * peak: 3 e^{-t/tau} - x_final = 3 band.
        let exact = -tau * ((3.0 * band + last) / 3.0).ln();
        let got = settling_time(&t, &x, band);
        assert!((got - exact).abs() < 1e-8, "band {band}: {got} vs {exact}");
    }
}

#[test]
fn overshoot_of_a_damped_sine() {
    // e^{-a t} sin(b t): successive extrema are pi/b apart and shrink by e^{-a pi / b}.
    for (a, b) in [(1.0, 2.0 * PI), (3.0, 20.0), (0.2, 5.0)] {
        let (_, x) = sampled(20.0, 400_000, |t| (-a * t).exp() * (b * t).sin());
        let exact = 100.0 * (-a * PI / b).exp();
        let got = overshoot(&x);
        assert!((got - exact).abs() < 1e-4 * exact, "a {a}, b {b}: {got} vs {exact}");
    }
}

#[test]
fn rms_of_a_sine_over_whole_periods() {
    let n = 10_000;
    let x: Vec<f64> = (0..n).map(|i| 2.0 * (2.0 * PI * 5.0 * i as f64 / n as f64).sin()).collect();
    assert!((rms(&x) - 2.0 / 2f64.sqrt()).abs() < 1e-12);
}

/// With `step_after_first_sample`, a signal that jumps at t = 0 rises across the first sample
/// interval (10-90 % of the jump: 0.8 of it); RMS and peak do not change.
#[test]
fn step_after_first_sample_moves_the_jump_into_the_first_interval() {
    let (t, x) = sampled(5.0, 5000, |t| 19200.0 * (-t).exp() * (30.0 * t).cos());
    let sampled_as_is = SignalMetrics::of(&t, &x, &MetricSettings::default());
    let settings = MetricSettings { step_after_first_sample: true, ..MetricSettings::default() };
    let from_rest = SignalMetrics::of(&t, &x, &settings);
    assert_eq!(sampled_as_is.rise_time, 0.0);
    assert!((from_rest.rise_time - 0.8e-3).abs() < 1e-15);
    assert_eq!((from_rest.rms, from_rest.peak), (sampled_as_is.rms, sampled_as_is.peak));
    assert!(from_rest.settling_time > 0.0 && from_rest.overshoot > 0.0);
}

#[test]
fn metric_settings_yaml_keeps_old_specs_and_rejects_unknown_fields() {
    let old: MetricSettings =
        serde_yaml::from_str("rise_low: 0.1\nrise_high: 0.9\nsettling_band: 0.02\n").unwrap();
    assert_eq!(old, MetricSettings::default());
    let new: MetricSettings = serde_yaml::from_str(
        "rise_low: 0.1\nrise_high: 0.9\nsettling_band: 0.002\nstep_after_first_sample: true\n",
    )
    .unwrap();
    assert!(new.step_after_first_sample && new.settling_band == 0.002);
    assert!(serde_yaml::from_str::<MetricSettings>(
        "rise_low: 0.1\nrise_high: 0.9\nsettling_band: 0.02\nfoo: 1\n"
    )
    .is_err());
}

/// Table 5's dynamic-tyre-load rise times (0.7949 / 0.7943 / 0.7909 ms) are the 10-90 % rise
/// across the first 1 ms sample interval, i.e. with the step just after the first sample.
#[test]
fn table5_tyre_load_rise_time_is_the_first_sample_interval() {
    let settings = MetricSettings { step_after_first_sample: true, ..MetricSettings::default() };
    for (inerter, paper) in [(Inerter::None, 0.7949e-3), (Inerter::Passive { inertance: 6.0 }, 0.7943e-3)] {
        let r = simulate(&Simulation::paper(inerter)).unwrap();
        let m = SignalMetrics::of(&r.time, &r.dynamic_tire_load, &settings);
        assert!((m.rise_time - 0.8e-3).abs() < 1e-9, "{inerter:?}: {}", m.rise_time);
        assert!((m.rise_time - paper).abs() < 0.01 * paper, "{inerter:?}: {} vs paper {paper}", m.rise_time);
    }
}

/// The measures over runs of samples (`push_slice`, `push_columns`) are those of `push` on
/// every sample in turn, to the bit, however the samples are cut: a first run of one sample
/// (the Wk filter learns its interval from two), empty runs, a window that opens in a later
/// run, the first sample taken as the rest value, exact zeros and -0 among the samples.
#[test]
fn measures_over_runs_of_samples_equal_those_sample_by_sample_to_the_bit() {
    use inerterlab::model::comfort::WkStream;
    use inerterlab::model::metrics::{RideStream, SignalStream};
    let n = 3001;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let signal = |phase: f64, zeros: bool| -> Vec<f64> {
        time.iter()
            .enumerate()
            .map(|(i, &t)| match i % 97 {
                13 if zeros => 0.0,
                14 if zeros => -0.0,
                _ => (-1.3 * t).exp() * (2.0 * PI * 1.7 * t + phase).sin() + 0.01 * ((i * 7919) % 13) as f64,
            })
            .collect()
    };
    // A third that never swings below zero, with exact zeros of either sign: its overshoot's
    // largest opposite excursion is a zero, whose sign depends on the order it is taken in.
    let rectified: Vec<f64> = signal(1.1, false)
        .iter()
        .enumerate()
        .map(|(i, v)| match i % 89 {
            5 | 40 => 0.0,
            6 | 41 | 42 => -0.0,
            _ => v.abs(),
        })
        .collect();
    let (a, f) = (signal(0.3, true), signal(2.1, false));
    let mut state = 7u64;
    let mut random_cuts = Vec::new();
    let mut at = 0;
    while at < n {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let len = ((state >> 33) % 400) as usize;
        random_cuts.push(len.min(n - at));
        at += len;
    }
    let cuttings = [vec![n], vec![1, 0, 1, 3, 0, 700, n - 705], random_cuts, vec![1; n]];
    let windows = [None, Some([0.0, 3.0]), Some([0.25, 0.9]), Some([1.2345, 2.5])];
    for window in windows {
        for step_after_first_sample in [false, true] {
            let settings = MetricSettings { window, step_after_first_sample, ..MetricSettings::default() };
            let mut one =
                [SignalStream::new(&settings), SignalStream::new(&settings), SignalStream::new(&settings)];
            let mut ride_one = RideStream::new(3559.0, &settings);
            let mut wk_one = WkStream::default();
            let mut weighted_one = Vec::new();
            for i in 0..n {
                one[0].push(time[i], a[i]);
                one[1].push(time[i], f[i]);
                one[2].push(time[i], rectified[i]);
                ride_one.push(time[i], a[i], f[i]);
                weighted_one.push(wk_one.push(time[i], a[i]));
            }
            let signals = [&a, &f, &rectified];
            let expected: Vec<SignalMetrics> =
                one.into_iter().zip(signals).map(|(s, x)| s.second_pass().over(&time, x)).collect();
            for cuts in &cuttings {
                let what = format!(
                    "window {window:?}, step {step_after_first_sample}, cuts {:?}",
                    &cuts[..cuts.len().min(8)]
                );
                let mut runs = [
                    SignalStream::new(&settings),
                    SignalStream::new(&settings),
                    SignalStream::new(&settings),
                ];
                let mut ride = RideStream::new(3559.0, &settings);
                let mut wk = WkStream::default();
                let mut weighted = Vec::new();
                let mut start = 0;
                for &len in cuts {
                    let r = start..start + len;
                    runs[0].push_slice(&time[r.clone()], &a[r.clone()]);
                    runs[1].push_slice(&time[r.clone()], &f[r.clone()]);
                    runs[2].push_slice(&time[r.clone()], &rectified[r.clone()]);
                    ride.push_columns(&time[r.clone()], &a[r.clone()], &f[r.clone()]);
                    wk.push_slice(&time[r.clone()], &a[r.clone()], &mut weighted);
                    start += len;
                }
                assert_eq!(start, n);
                let bits = |m: &SignalMetrics| {
                    [m.rms, m.peak, m.rise_time, m.settling_time, m.overshoot].map(f64::to_bits)
                };
                for ((run, x), e) in runs.into_iter().zip(signals).zip(&expected) {
                    assert_eq!(bits(&run.second_pass().over(&time, x)), bits(e), "{what}");
                }
                let ride_bits = |m: inerterlab::model::metrics::RideMetrics| {
                    [m.weighted_rms, m.vdv, m.crest_factor, m.rms_ratio].map(f64::to_bits)
                };
                assert_eq!(ride_bits(ride.finish()), ride_bits(ride_one.finish()), "{what}");
                let w: Vec<u64> = weighted.iter().map(|v| v.to_bits()).collect();
                let w_one: Vec<u64> = weighted_one.iter().map(|v| v.to_bits()).collect();
                assert_eq!(w, w_one, "{what}");
            }
        }
    }
}
