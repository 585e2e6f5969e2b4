//! Roads against independent truths: a bump against a fixed-step RK4 integration written here,
//! a sine road's steady state against the car's transfer function written here, an ISO 8608
//! road's long-record RMS against the integral of |H|^2 times the class PSD, and the generated
//! profile's PSD against the class line (ISO 8608's numbers written here, not imported).

use inerterlab::model::metrics::{rms, window_range};
use inerterlab::model::ode::Tolerances;
use inerterlab::model::quarter_car::{simulate, Inerter, Simulation, Vehicle};
use inerterlab::model::road::iso8608::SplitMix64;
use inerterlab::model::road::{Bump, BumpShape, Profile, RandomRoad, Road, Sine};
use inerterlab::model::spectral::Complex;
use std::f64::consts::PI;

const B: f64 = 6.0;

fn car(road: Road, duration: f64, sample_rate: f64) -> Simulation {
    Simulation {
        vehicle: Vehicle::TABLE3,
        inerter: Inerter::Passive { inertance: B },
        strut: None,
        road,
        duration,
        sample_rate,
        tolerances: Tolerances { rtol: 1e-9, atol: 1e-12, max_step: 0.0 },
    }
}

/// Body acceleration over road displacement, s^2 Zs / Zg, of the linear quarter car with a
/// parallel inerter b (Eqs 9-10 in the frequency domain), at f [Hz].
fn body_acceleration_gain(v: &Vehicle, b: f64, f: f64) -> f64 {
    let s = Complex::new(0.0, 2.0 * PI * f);
    let link = s * v.suspension_damping + v.suspension_stiffness + s * s * b;
    let a11 = s * s * v.sprung_mass + link;
    let a22 = s * s * v.unsprung_mass + link + v.tire_stiffness;
    // [a11 -link; -link a22] [Zs; Zu] = [0; kt Zg]
    let zs = link * v.tire_stiffness / (a11 * a22 - link * link);
    (s * s * zs).norm()
}

/// The body acceleration of the linear car by classic RK4 with step h, input z_g(t).
fn rk4_body_acceleration(
    v: &Vehicle,
    b: f64,
    zg: &dyn Fn(f64) -> f64,
    h: f64,
    steps: usize,
    every: usize,
) -> Vec<f64> {
    let acc = |t: f64, y: [f64; 4]| -> [f64; 4] {
        let fs = v.suspension_stiffness * (y[2] - y[0]) + v.suspension_damping * (y[3] - y[1]);
        let ft = v.tire_stiffness * (zg(t) - y[2]);
        // (m_s + b) a_s - b a_u = fs; -b a_s + (m_u + b) a_u = ft - fs
        let (m11, m22) = (v.sprung_mass + b, v.unsprung_mass + b);
        let det = m11 * m22 - b * b;
        let a_s = (m22 * fs + b * (ft - fs)) / det;
        let a_u = (b * fs + m11 * (ft - fs)) / det;
        [y[1], a_s, y[3], a_u]
    };
    let mut y = [0.0; 4];
    let mut out = vec![acc(0.0, y)[1]];
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = acc(t, y);
        let p = |k: &[f64; 4], c: f64| [y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2], y[3] + c * k[3]];
        let k2 = acc(t + h / 2.0, p(&k1, h / 2.0));
        let k3 = acc(t + h / 2.0, p(&k2, h / 2.0));
        let k4 = acc(t + h, p(&k3, h));
        for (i, yi) in y.iter_mut().enumerate() {
            *yi += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if (k + 1) % every == 0 {
            out.push(acc(t + h, y)[1]);
        }
    }
    out
}

#[test]
fn a_bump_matches_an_independent_rk4_integration() {
    for shape in [BumpShape::Cosine, BumpShape::HalfSine] {
        // 50 mm over 1 m at 10 m/s: the tyre is on the bump from 0.1 s to 0.2 s.
        let bump = Bump { height: 0.05, length: 1.0, shape, start: 0.1 };
        let road = Road { speed: Some(10.0), profile: Profile::Bump(bump) };
        let r = simulate(&car(road, 1.0, 1000.0)).unwrap();
        let zg = move |t: f64| {
            let s = (t - 0.1) / 0.1;
            if !(0.0..=1.0).contains(&s) {
                0.0
            } else if shape == BumpShape::Cosine {
                0.025 * (1.0 - (2.0 * PI * s).cos())
            } else {
                0.05 * (PI * s).sin()
            }
        };
        // h = 10 us puts both kinks on the RK4 grid; samples every 1 ms.
        let truth = rk4_body_acceleration(&Vehicle::TABLE3, B, &zg, 1e-5, 100_000, 100);
        assert_eq!(truth.len(), r.body_acceleration.len());
        let peak = truth.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let worst = truth.iter().zip(&r.body_acceleration).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(peak > 1.0, "{shape:?}: the bump must shake the body, peak {peak}");
        assert!(worst < 1e-6 * peak, "{shape:?}: worst {worst:e} of peak {peak}");
        // The bump's two ends are located kinks, not found by rejected steps.
        assert!(r.stats.rejected < 20, "{shape:?}: {} rejected steps", r.stats.rejected);
    }
}

#[test]
fn a_sine_road_settles_to_the_transfer_function_amplitude() {
    let (amplitude, duration, window) = (0.01, 10.0, [5.0, 10.0]);
    for frequency in [1.2, 2.0, 9.0] {
        let road = Road { speed: None, profile: Profile::Sine(Sine { amplitude, frequency }) };
        let r = simulate(&car(road, duration, 1000.0)).unwrap();
        let range = window_range(&r.time, Some(window));
        let got = rms(&r.body_acceleration[range.clone()]);
        let want = body_acceleration_gain(&Vehicle::TABLE3, B, frequency) * amplitude / 2f64.sqrt();
        assert!((got / want - 1.0).abs() < 0.005, "{frequency} Hz: {got} vs {want}");
        // Weighted: |H| |Wk| A / sqrt 2, Wk written out here (ISO 2631-1 Annex A).
        let weighted = inerterlab::model::comfort::weighted(&r.body_acceleration, 1e-3);
        let got_w = rms(&weighted[range]);
        let want_w = want * wk_by_hand(frequency);
        assert!((got_w / want_w - 1.0).abs() < 0.005, "{frequency} Hz weighted: {got_w} vs {want_w}");
    }
}

/// |Wk(f)| from ISO 2631-1 Annex A, written independently of the library.
pub fn wk_by_hand(f: f64) -> f64 {
    let s = Complex::new(0.0, 2.0 * PI * f);
    let w = |f: f64| 2.0 * PI * f;
    let hh = s * s / (s * s + s * w(0.4) * 2f64.sqrt() + w(0.4).powi(2));
    let hl = w(100.0).powi(2) / (s * s + s * w(100.0) * 2f64.sqrt() + w(100.0).powi(2));
    let ht = (s / w(12.5) + 1.0) / (s * s / w(12.5).powi(2) + s / (0.63 * w(12.5)) + 1.0);
    let hs = (s * s + s * w(2.37) / 0.91 + w(2.37).powi(2)) / (s * s + s * w(3.35) / 0.91 + w(3.35).powi(2));
    (hh * hl * ht * hs).norm()
}

/// ISO 8608 class C, Gd(n) = 256e-6 (n / 0.1)^-2 m^3, written here.
fn class_c(n: f64) -> f64 {
    256e-6 * (n / 0.1).powi(-2)
}

/// Simpson's rule on a log grid of `f(n)` over [a, b].
fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let m = 20_000;
    let (la, lb) = (a.ln(), b.ln());
    let h = (lb - la) / m as f64;
    let g = |i: usize| {
        let n = (la + i as f64 * h).exp();
        f(n) * n
    };
    let mut s = g(0) + g(m);
    for i in 1..m {
        s += g(i) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn an_iso_road_gives_the_rms_the_class_psd_predicts() {
    // A 200 m road repeats every 10 s at 20 m/s; the window [5, 15] s is one whole period, long
    // after the fade-in and the start-up transient.
    let speed = 20.0;
    let iso =
        RandomRoad { roughness: 256e-6, waviness: 2.0, seed: 3, band: [0.011, 2.83], length: Some(200.0) };
    let road = Road { speed: Some(speed), profile: Profile::Iso8608(iso) };
    let mut sim = car(road, 15.0, 1000.0);
    sim.tolerances.rtol = 1e-7;
    let r = simulate(&sim).unwrap();
    let range = window_range(&r.time, Some([5.0, 15.0]));
    let got = rms(&r.body_acceleration[range.clone()]);
    let v = Vehicle::TABLE3;
    let h2 = |n: f64| body_acceleration_gain(&v, B, speed * n).powi(2);
    let want = integrate(|n| h2(n) * class_c(n), 0.011, 2.83).sqrt();
    assert!((got / want - 1.0).abs() < 0.02, "body acceleration RMS {got} vs {want}");
    let weighted = inerterlab::model::comfort::weighted(&r.body_acceleration, 1e-3);
    let got_w = rms(&weighted[range]);
    let want_w = integrate(|n| h2(n) * wk_by_hand(speed * n).powi(2) * class_c(n), 0.011, 2.83).sqrt();
    assert!((got_w / want_w - 1.0).abs() < 0.02, "weighted RMS {got_w} vs {want_w}");
}

#[test]
fn the_generated_profile_has_the_class_psd() {
    let length = 200.0;
    for (k, class) in ['A', 'C', 'E'].into_iter().enumerate() {
        let roughness = 16e-6 * 16f64.powi(k as i32); // A, C, E: 16, 256, 4096 x 1e-6 m^3
        assert_eq!(inerterlab::model::road::iso8608::class_roughness(class), Some(roughness));
        let iso =
            RandomRoad { roughness, waviness: 2.0, seed: 11, band: [0.011, 2.83], length: Some(length) };
        // At 1 m/s time is distance. Sample the second period (past the fade-in) on a grid
        // of its own, 4096 points (5 cm), and estimate the PSD by a DFT written here.
        let road = Road { speed: Some(1.0), profile: Profile::Iso8608(iso) };
        let track = road.track(length).unwrap();
        let m = 4096;
        let z: Vec<f64> = (0..m).map(|j| track.displacement(length + j as f64 * length / m as f64)).collect();
        let dn = 1.0 / length;
        let periodogram = |i: usize| {
            let c: Complex = z
                .iter()
                .enumerate()
                .map(|(j, &v)| v * Complex::from_polar(1.0, -2.0 * PI * (i * j) as f64 / m as f64))
                .sum();
            2.0 * c.norm_sqr() / (m as f64 * m as f64 * dn)
        };
        // Octave bands from 0.0125 to 1.6 cycles/m: the band-mean periodogram against the line.
        let mut lo = 0.0125;
        while lo < 1.6 {
            let bins: Vec<usize> =
                (1..m / 2).filter(|&i| (i as f64 * dn) >= lo && (i as f64 * dn) < 2.0 * lo).collect();
            let got: f64 = bins.iter().map(|&i| periodogram(i)).sum::<f64>() / bins.len() as f64;
            let want: f64 = bins.iter().map(|&i| roughness * (i as f64 * dn / 0.1).powi(-2)).sum::<f64>()
                / bins.len() as f64;
            assert!((got / want - 1.0).abs() < 0.03, "class {class}, {lo} cycles/m: {got:e} vs {want:e}");
            lo *= 2.0;
        }
        // Parseval: the variance is the sum of the cosines' variances G(n_i) dn, and that sum is
        // the PSD's integral over the harmonics' cells [i - 1/2, i + 1/2] dn.
        let var = z.iter().map(|v| v * v).sum::<f64>() / m as f64;
        let cells: f64 = (3..=566).map(|i| roughness * (i as f64 * dn / 0.1).powi(-2) * dn).sum();
        assert!((var / cells - 1.0).abs() < 1e-9, "class {class}: variance {var:e} vs {cells:e}");
        let want = integrate(|n| roughness * (n / 0.1).powi(-2), 2.5 * dn, 566.5 * dn);
        assert!((var / want - 1.0).abs() < 0.03, "class {class}: variance {var:e} vs {want:e}");
    }
}

#[test]
fn a_seed_is_one_road_everywhere_and_the_road_starts_at_zero() {
    let iso = |seed| RandomRoad {
        roughness: 256e-6,
        waviness: 2.0,
        seed,
        band: [0.011, 2.83],
        length: Some(100.0),
    };
    let track = |seed| Road { speed: Some(10.0), profile: Profile::Iso8608(iso(seed)) }.track(10.0).unwrap();
    let (a, b, c) = (track(1), track(1), track(2));
    let at = [0.0, 0.3, 1.7, 4.25, 9.9];
    for &t in &at {
        assert_eq!(a.displacement(t), b.displacement(t));
    }
    assert_eq!(a.displacement(0.0), 0.0);
    assert!(at[1..].iter().any(|&t| a.displacement(t) != c.displacement(t)));
    // The stream of seed 1 is part of the road's definition: pinned.
    let pinned = a.displacement(4.25);
    assert!((pinned - PINNED_SEED1_AT_42_5_M).abs() < 1e-12, "seed 1 at 42.5 m: {pinned:e}");
}

// 42.5 m lies between knots: the quintic B-spline's value since MODEL_VERSION 4 (the cubic
// spline of version 3 gave 7.804599176823237e-4, straight lines 7.822424894708478e-4).
const PINNED_SEED1_AT_42_5_M: f64 = 7.804577795600691e-4;

#[test]
fn the_road_between_knots_follows_the_summed_cosines() {
    // The module's definition written out: a_i cos(2 pi n_i x + phi_i) at n_i = i / L inside the
    // band, a_i = sqrt(2 Gd(n_i) / L), phi_i = 2 pi u_i with u_i the i-th SplitMix64 draw.
    let (length, seed, roughness) = (200.0, 5, 256e-6);
    let iso = RandomRoad { roughness, waviness: 2.0, seed, band: [0.011, 2.83], length: Some(length) };
    let mut stream = SplitMix64::new(seed);
    let cosines: Vec<(f64, f64, f64)> = (1..=566)
        .map(|i| (i as f64 / length, 2.0 * PI * stream.next_f64()))
        .filter(|&(n, _)| n >= 0.011)
        .map(|(n, phase)| (n, (2.0 * roughness * (n / 0.1).powi(-2) / length).sqrt(), phase))
        .collect();
    let summed =
        |x: f64| cosines.iter().map(|&(n, a, phase)| a * (2.0 * PI * n * x + phase).cos()).sum::<f64>();
    // At 1 m/s time is distance; the second period is past the fade-in.
    let track = Road { speed: Some(1.0), profile: Profile::Iso8608(iso) }.track(2.0 * length).unwrap();
    let mut draws = SplitMix64::new(99);
    let (mut worst, mut square) = (0.0f64, 0.0);
    let points = 1000;
    for _ in 0..points {
        let x = length * (1.0 + draws.next_f64());
        let exact = summed(x);
        worst = worst.max((track.displacement(x) - exact).abs());
        square += exact * exact;
    }
    let rms = (square / points as f64).sqrt();
    // The quintic spline's error on a unit cosine is 2.5e-7 at 16 knots per wavelength, and this
    // road has 14.5 at the band's top, where its amplitudes are smallest: measured 3.5e-8 rms.
    assert!(worst < 1e-7 * rms, "interpolant off the sum of cosines by {worst:e} m (rms {rms:e} m)");
}

#[test]
fn welch_finds_a_sine_and_the_level_of_white_noise() {
    use inerterlab::model::spectral::Welch;
    // 40 s at 1 kHz of A sin(2 pi f0 t) plus uniform noise of variance 1/12, whose one-sided
    // PSD is 2 (1/12) / fs.
    let (amplitude, f0, rate) = (0.3, 12.5, 1000.0);
    let mut noise = SplitMix64::new(4);
    let mut welch = Welch::new(4096, rate);
    for j in 0..40_000 {
        let t = j as f64 / rate;
        welch.push(amplitude * (2.0 * PI * f0 * t).sin() + noise.next_f64() - 0.5);
    }
    let psd = welch.psd();
    let df = rate / 4096.0;
    let variance: f64 = psd.iter().map(|(_, g)| g * df).sum();
    let want = amplitude * amplitude / 2.0 + 1.0 / 12.0;
    assert!((variance / want - 1.0).abs() < 0.02, "variance {variance} vs {want}");
    let peak = psd.iter().copied().fold((0.0, 0.0), |a, p| if p.1 > a.1 { p } else { a });
    assert!((peak.0 - f0).abs() <= df, "peak at {} Hz", peak.0);
    let mut floor: Vec<f64> = psd.iter().filter(|(f, _)| (f - f0).abs() > 5.0).map(|p| p.1).collect();
    floor.sort_by(f64::total_cmp);
    let median = floor[floor.len() / 2];
    let level = 2.0 / 12.0 / rate;
    assert!((median / level - 1.0).abs() < 0.2, "noise floor {median:e} vs {level:e}");
}

/// The road studies' tolerance (rtol 1e-7, atol 1e-10, `experiments/roads_iso.yaml`) is
/// converged for what they report: on 20 s of an ISO class C road at 20 m/s, passive and
/// variable inerters, every summary metric over the window [5, 20] s agrees with rtol 1e-10
/// (atol 1e-13) to 2e-6 relative, far below the 4-5 significant digits the reports print;
/// the one exception is the variable inerter's highest inertance, whose b(omega) is steep
/// near the stop (within 5e-3 there, printed to 0.01 kg).
#[test]
fn the_road_studies_tolerance_is_converged_for_their_metrics() {
    let iso = RandomRoad { roughness: 256e-6, waviness: 2.0, seed: 1, band: [0.011, 2.83], length: None };
    let road = Road { speed: Some(20.0), profile: Profile::Iso8608(iso) };
    let settings =
        inerterlab::model::metrics::MetricSettings { window: Some([5.0, 20.0]), ..Default::default() };
    let variable = Inerter::variable(inerterlab::model::flywheel::FlywheelDesign::TABLE4);
    for inerter in [Inerter::Passive { inertance: B }, variable] {
        let metrics = |rtol: f64, atol: f64| {
            let mut sim = car(road.clone(), 20.0, 1000.0);
            sim.inerter = inerter;
            sim.tolerances = Tolerances { rtol, atol, max_step: 0.0 };
            let r = simulate(&sim).unwrap();
            let signals = [&r.body_acceleration[..], &r.dynamic_tire_load[..], &r.suspension_travel[..]];
            inerterlab::quantity::summary(
                &r.time,
                signals,
                &r.inertance,
                sim.vehicle.static_tire_load(),
                &settings,
            )
        };
        let (studies, fine) = (metrics(1e-7, 1e-10), metrics(1e-10, 1e-13));
        for ((name, a), b) in inerterlab::quantity::metric_names().iter().zip(&studies).zip(&fine) {
            let bound = if name == "inertance.max" { 5e-3 } else { 2e-6 };
            let relative = (a - b).abs() / b.abs().max(1e-300);
            assert!(
                relative <= bound,
                "{inerter:?}: {name}: {a} at 1e-7 against {b} at 1e-10 ({relative:.1e})"
            );
        }
    }
}
