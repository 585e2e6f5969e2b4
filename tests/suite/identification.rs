//! Identifying a device from test-rig records (`inerterlab::identify`), on records made here
//! by an independent formula: the device's force written out for a sine drive, with the
//! drive's velocity and acceleration in closed form, and seeded Gaussian noise on the force.

use inerterlab::identify::apparent::inertance_and_damping;
use inerterlab::identify::derivatives::velocity_and_acceleration;
use inerterlab::identify::fit::{chi_square_95, fit, student_t_975, Parameter, Term, MAX_VIF};
use inerterlab::identify::records::{parse, Record};
use std::f64::consts::PI;

/// The device of the recovery tests: an inerter with parasitic damping, stiffness and
/// Coulomb friction.
pub const B: f64 = 300.0;
pub const C: f64 = 150.0;
pub const K: f64 = 2000.0;
pub const FC: f64 = 20.0;
pub const SMOOTHING: f64 = 1e-3;

/// A deterministic normal generator (splitmix64, then Box-Muller): the test's own, so its
/// noise does not depend on the tool.
pub struct Noise(pub u64);
impl Noise {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

/// A sine record of the device: x = A sin(wt), 2 kHz, `noise` N of force noise.
pub fn record(frequency: f64, seconds: f64, noise: f64, rng: &mut Noise, with_derivatives: bool) -> Record {
    let (amplitude, rate) = (0.005, 2000.0);
    let w = 2.0 * PI * frequency;
    let n = (seconds * rate) as usize;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let x: Vec<f64> = time.iter().map(|t| amplitude * (w * t).sin()).collect();
    let v: Vec<f64> = time.iter().map(|t| amplitude * w * (w * t).cos()).collect();
    let a: Vec<f64> = time.iter().map(|t| -amplitude * w * w * (w * t).sin()).collect();
    let force = (0..n)
        .map(|i| B * a[i] + C * v[i] + K * x[i] + FC * (v[i] / SMOOTHING).tanh() + noise * rng.normal())
        .collect();
    let (velocity, acceleration) = if with_derivatives { (Some(v), Some(a)) } else { (None, None) };
    Record { time, displacement: x, force, velocity, acceleration }
}

fn device() -> Vec<Parameter> {
    let p = |name: &str, term| Parameter { name: name.into(), term, value: None };
    vec![
        p("b", Term::Inertance),
        p("c", Term::Damping),
        p("k", Term::Stiffness),
        p("Fc", Term::Coulomb { smoothing: SMOOTHING }),
    ]
}

#[test]
fn derivatives_by_local_polynomial_follow_a_sine_and_average_noise() {
    let (rate, f, amplitude) = (2000.0, 3.0, 0.005);
    let w = 2.0 * PI * f;
    let time: Vec<f64> = (0..6000).map(|i| i as f64 / rate).collect();
    let x: Vec<f64> = time.iter().map(|t| amplitude * (w * t).sin()).collect();
    let (v, a) = velocity_and_acceleration(&x, 1.0 / rate, None);
    // Worst error over the samples from `from` to the end less `from`.
    let worst = |got: &[f64], want: &dyn Fn(f64) -> f64, scale: f64, from: usize| {
        let inner = got.iter().zip(&time).take(got.len() - from).skip(from);
        inner.map(|(g, &t)| (g - want(t)).abs() / scale).fold(0.0, f64::max)
    };
    let m = inerterlab::identify::derivatives::half_width(&x);
    for from in [0, m] {
        let ev = worst(&v, &|t| amplitude * w * (w * t).cos(), amplitude * w, from);
        let ea = worst(&a, &|t| -amplitude * w * w * (w * t).sin(), amplitude * w * w, from);
        // Measured: 7e-9 and 3.4e-7 over the whole record, 4e-11 and 3.4e-8 away from its ends.
        let (bv, ba) = if from == 0 { (1e-7, 2e-6) } else { (1e-9, 2e-7) };
        assert!(ev < bv && ea < ba, "from {from}: velocity {ev:e}, acceleration {ea:e} of their amplitudes");
    }
    // 1 um of noise on the displacement: raw central differences would put 1.4 mm/s on the
    // velocity and 5.7 m/s^2 on the acceleration (sigma sqrt(2)/2h and sigma sqrt(6)/h^2).
    let mut rng = Noise(7);
    let noisy: Vec<f64> = x.iter().map(|x| x + 1e-6 * rng.normal()).collect();
    let (v, a) = velocity_and_acceleration(&noisy, 1.0 / rate, None);
    let rms = |e: Vec<f64>| (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt();
    let ev = rms(v.iter().zip(&time).map(|(g, &t)| g - amplitude * w * (w * t).cos()).collect());
    let ea = rms(a.iter().zip(&time).map(|(g, &t)| g + amplitude * w * w * (w * t).sin()).collect());
    assert!(ev < 0.1 * 1.4e-3 && ea < 0.01 * 5.7, "velocity {ev:e} m/s, acceleration {ea:e} m/s^2");
}

#[test]
fn an_inerter_with_parasitic_damping_stiffness_and_friction_is_recovered_within_its_intervals() {
    let mut rng = Noise(1);
    let records: Vec<Record> =
        [1.0, 3.0, 6.0].iter().map(|&f| record(f, 3.0, 2.0, &mut rng, false)).collect();
    let fitted = fit(&records, &device()).unwrap();
    for (e, truth) in fitted.estimates.iter().zip([B, C, K, FC]) {
        let (lo, hi) = e.ci95.unwrap();
        assert!(lo <= truth && truth <= hi, "{}: {} [{lo}, {hi}] misses {truth}", e.name, e.estimate);
        assert!(e.inflation < 10.0, "{}: inflation {}", e.name, e.inflation);
    }
    for r in &fitted.records {
        assert!(
            (r.residual_rms / 2.0 - 1.0).abs() < 0.05,
            "residual RMS {} against the 2 N noise",
            r.residual_rms
        );
    }
}

#[test]
fn the_intervals_cover_the_truth_95_times_in_100() {
    // 200 seeds; each interval covers its true value with probability 0.95, so the count of
    // 200 is binomial (mean 190, standard deviation 3.1): within 3 deviations, 181 to 199.
    let mut covered = [0usize; 4];
    for seed in 0..200 {
        let mut rng = Noise(1000 + seed);
        // Velocity and acceleration derived from the displacement, as from a rig that records
        // displacement and force alone.
        let records: Vec<Record> =
            [1.0, 3.0, 6.0].iter().map(|&f| record(f, 1.0, 2.0, &mut rng, false)).collect();
        let fitted = fit(&records, &device()).unwrap();
        for ((e, truth), count) in fitted.estimates.iter().zip([B, C, K, FC]).zip(&mut covered) {
            let (lo, hi) = e.ci95.unwrap();
            *count += usize::from(lo <= truth && truth <= hi);
        }
    }
    for (count, name) in covered.iter().zip(["b", "c", "k", "Fc"]) {
        assert!((181..=199).contains(count), "{name}: covered {count} times of 200");
    }
}

#[test]
fn a_parameter_the_records_cannot_tell_apart_is_said_to_be_so() {
    // One frequency only: an inertance and a (negative) stiffness give the same force,
    // k - b w^2, so the two are not identifiable from it; a friction-free device has no
    // friction to find either.
    let mut rng = Noise(3);
    let one = [record(3.0, 3.0, 2.0, &mut rng, true)];
    let mut parameters = device();
    parameters.truncate(3);
    // Its force without the friction term (the device fitted has none).
    let velocity = one[0].velocity.clone().unwrap();
    let force = one[0].force.iter().zip(&velocity).map(|(f, v)| f - FC * (v / SMOOTHING).tanh()).collect();
    let one_frequency = Record { force, ..one[0].clone() };
    let fitted = fit(&[one_frequency], &parameters).unwrap();
    let (b, k) = (&fitted.estimates[0], &fitted.estimates[2]);
    assert!(b.inflation > MAX_VIF && k.inflation > MAX_VIF, "{} {}", b.inflation, k.inflation);
    assert!(b.std_error.is_none() && b.ci95.is_none() && k.ci95.is_none());
    // The damping is still told apart (its column is in quadrature).
    assert!(fitted.estimates[1].ci95.is_some());
}

#[test]
fn the_apparent_inertance_of_a_noise_free_sine_is_the_devices_admittance() {
    let mut rng = Noise(0);
    for f in [1.0, 3.0, 6.0] {
        // Without friction: the device is linear, F/X = k - b w^2 + j c w exactly.
        let r = record(f, 3.0, 0.0, &mut rng, true);
        let w = 2.0 * PI * f;
        let force: Vec<f64> = r
            .force
            .iter()
            .zip(r.velocity.as_ref().unwrap())
            .map(|(force, v)| force - FC * (v / SMOOTHING).tanh())
            .collect();
        let (b_app, c_app) = inertance_and_damping(&r.time, &r.displacement, &force, f);
        let want_b = B - K / (w * w);
        assert!((b_app / want_b - 1.0).abs() < 1e-6, "{f} Hz: b_app {b_app} against {want_b}");
        assert!((c_app / C - 1.0).abs() < 1e-6, "{f} Hz: c_app {c_app} against {C}");
    }
}

#[test]
fn bad_records_are_located_errors() {
    let good = "time,displacement,force\n".to_string()
        + &(0..40)
            .map(|i| format!("{},{},{}\n", i as f64 / 1000.0, 1e-3 * (i as f64 * 0.1).sin(), i))
            .collect::<String>();
    assert!(parse(&good).is_ok());
    let line_of = |text: &str| parse(text).unwrap_err();
    // A sample out of order (line 12 holds the 11th sample).
    let swapped = good.replacen("0.011,", "0.009,", 1);
    let (line, message) = line_of(&swapped);
    assert_eq!(line, 13, "{message}");
    assert!(message.contains("does not rise"), "{message}");
    let (line, message) = line_of(&good.replacen(",5\n", ",NaN\n", 1));
    assert_eq!(line, 7, "{message}");
    assert!(message.contains("not finite"), "{message}");
    let (line, message) = line_of("time,displacement\n0,0\n");
    assert_eq!(line, 1);
    assert!(message.contains("no `force` column"), "{message}");
    let (_, message) = line_of(&good.lines().take(10).map(|l| format!("{l}\n")).collect::<String>());
    assert!(message.contains("fewer than the 32"), "{message}");
    // Millimetres written as metres.
    let mm = good.replacen(&format!(",{},", 1e-3 * (0.5f64).sin()), ",4.79,", 1);
    let (line, message) = line_of(&mm);
    assert_eq!(line, 7, "{message}");
    assert!(message.contains("is it in millimetres"), "{message}");
    let (_, message) = line_of(&good.replacen("0.02,", "0.0205,", 1));
    assert!(message.contains("sample interval"), "{message}");
    assert!(
        (student_t_975(10.0) - 2.228_138_85).abs() < 2e-3 && (student_t_975(1e6) - 1.959_966).abs() < 1e-5
    );
    // χ² quantiles at 0.95 as tabled (Abramowitz & Stegun Table 26.8): 3.841459 on 1, 9.487729 on 4.
    assert!(
        (chi_square_95(1.0) / 3.841_459 - 1.0).abs() < 0.03
            && (chi_square_95(4.0) / 9.487_729 - 1.0).abs() < 0.006
    );
}

#[test]
fn rig_records_read_back_and_fit_to_the_device_that_made_them() {
    let p = crate::support::Project::with(&[]);
    let written = "{parallel: [{inerter: 300}, {damper: 150}, {spring: 2000}, {coulomb: {force: 20, smoothing: 0.001}}]}";
    let args = [
        "rig",
        "--device",
        written,
        "--frequency",
        "1,3,6",
        "--amplitude",
        "0.005",
        "--duration",
        "3",
        "--sample-rate",
        "2000",
        "--noise",
        "2",
        "--seed",
        "1",
        "--output",
        "records",
    ];
    let (code, out, err) = p.oneshot_within(&args, std::time::Duration::from_secs(60));
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 3, "{out}");
    let records: Vec<Record> = ["1", "3", "6"]
        .iter()
        .map(|f| {
            inerterlab::identify::read_record(&p.path("records").join(format!("rig-{f}hz.csv"))).unwrap()
        })
        .collect();
    assert!(records.iter().all(|r| r.time.len() == 6001 && r.velocity.is_none()));
    let fitted = fit(&records, &device()).unwrap();
    // Within four standard errors: the round trip is what this checks (a 95 % interval misses
    // one time in twenty; their coverage is the coverage test's).
    for (e, truth) in fitted.estimates.iter().zip([B, C, K, FC]) {
        let z = (e.estimate - truth) / e.std_error.unwrap();
        assert!(z.abs() < 4.0, "{}: {} is {z:.1} standard errors from {truth}", e.name, e.estimate);
    }
    // The same seed, the same records; a series the rig does not simulate (a spring and an
    // inerter) is refused, named.
    let (_, again, _) = p.oneshot_within(&args, std::time::Duration::from_secs(60));
    assert_eq!(again, out);
    let mut series = args;
    series[2] = "{series: [{spring: 1e5}, {inerter: 300}]}";
    let (code, _, err) = p.oneshot_within(&series, std::time::Duration::from_secs(60));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--device: series: the rig simulates one series, a backlash"), "{err}");
    let mut nyquist = args;
    nyquist[4] = "1,300";
    let (code, _, err) = p.oneshot_within(&nyquist, std::time::Duration::from_secs(60));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--frequency 300: needs 0 < f <= sample rate / 8"), "{err}");
}
