//! The exact discretisation of linear cars (model::exact) against the adaptive solver at
//! rtol 1e-12 and against the frequency response written independently (model::linear): for
//! no inerter, a passive inerter and a series network, on the step, bumps, a sine, an ISO 8608
//! road (also sampled at 200 Hz, three knots to a sample interval, over many of the solver's
//! blocks of samples) and a measured profile.

use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::metrics::{MetricSettings, SignalMetrics};
use inerterlab::model::ode::Tolerances;
use inerterlab::model::quarter_car::{simulate_with, Inerter, Response, Simulation, Solver, Vehicle};
use inerterlab::model::road::{iso8608, Bump, BumpShape, MeasuredProfile, Profile, RandomRoad, Road, Sine};
use inerterlab::model::strut::{Element, Strut};
use std::f64::consts::PI;
use std::sync::Arc;

fn cars() -> Vec<(&'static str, Inerter, Option<Strut>)> {
    let s = Strut::new;
    // Spring and damper beside a spring, an inerter and a damper in series (three internal
    // states: two deflections and the inerter's velocity).
    let series = s(Element::Parallel(vec![
        s(Element::Spring(22000.0)),
        s(Element::Damper(1200.0)),
        s(Element::Series(vec![
            s(Element::Spring(40000.0)),
            s(Element::Inerter(25.0)),
            s(Element::Damper(3000.0)),
        ])),
    ]));
    vec![
        ("none", Inerter::None, None),
        ("passive 6 kg", Inerter::Passive { inertance: 6.0 }, None),
        ("series network", Inerter::None, Some(series)),
    ]
}

fn roads() -> Vec<(&'static str, Road, f64, f64)> {
    let bump = |shape, start| Road {
        speed: Some(10.0),
        profile: Profile::Bump(Bump { height: 0.05, length: 1.3, shape, start }),
    };
    let iso = Road {
        speed: Some(20.0),
        profile: Profile::Iso8608(RandomRoad {
            roughness: iso8608::class_roughness('C').unwrap(),
            waviness: 2.0,
            seed: 7,
            band: iso8608::DEFAULT_BAND,
            length: None,
        }),
    };
    // Rows at uneven spacing, none on the sample grid at 10 m/s.
    let points: Vec<(f64, f64)> = (0..200)
        .map(|i| (i as f64 * 0.173 + (i % 3) as f64 * 0.031, 0.01 * (i as f64 * 0.37).sin()))
        .collect();
    let profile = Road {
        speed: Some(10.0),
        profile: Profile::Profile(MeasuredProfile {
            file: "synthetic.csv".into(),
            blake3: String::new(),
            points: Arc::new(points),
        }),
    };
    // Name, road, duration [s], sample rate [Hz]. At 200 Hz the ISO road's knots (every
    // 1.53 ms at 20 m/s) fall three to a sample interval.
    vec![
        ("step", Road::step(0.1), 5.0, 1000.0),
        ("cosine bump", bump(BumpShape::Cosine, 0.2537), 3.0, 1000.0),
        ("half-sine bump", bump(BumpShape::HalfSine, 0.50071), 3.0, 1000.0),
        (
            "sine",
            Road { speed: None, profile: Profile::Sine(Sine { amplitude: 0.01, frequency: 3.3 }) },
            4.0,
            1000.0,
        ),
        ("iso C", iso.clone(), 8.0, 1000.0),
        ("iso C at 200 Hz", iso, 20.0, 200.0),
        ("profile", profile, 3.0, 1000.0),
    ]
}

fn simulation(inerter: Inerter, strut: &Option<Strut>, road: &Road, duration: f64, rtol: f64) -> Simulation {
    let mut sim = Simulation::paper(inerter);
    sim.strut = strut.clone();
    sim.road = road.clone();
    sim.duration = duration;
    sim.tolerances = Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 };
    sim
}

fn signals(r: &Response) -> [(&'static str, &[f64]); 3] {
    [
        ("body acceleration", &r.body_acceleration),
        ("dynamic tyre load", &r.dynamic_tire_load),
        ("suspension travel", &r.suspension_travel),
    ]
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Every metric of every signal within 1e-9 relative of the adaptive solver at rtol 1e-12,
/// and every sample within 1e-9 of the signal's peak; the exact runs take no adaptive step.
#[test]
fn exact_discretisation_matches_the_adaptive_solver_at_rtol_1e12() {
    let settings = MetricSettings::default();
    for (car, inerter, strut) in cars() {
        for (road_name, road, duration, rate) in roads() {
            let case = format!("{car} on the {road_name}");
            let run =
                |rtol| Simulation { sample_rate: rate, ..simulation(inerter, &strut, &road, duration, rtol) };
            let exact = simulate_with(&run(1e-9), Solver::Auto).unwrap();
            let adaptive = simulate_with(&run(1e-12), Solver::Adaptive).unwrap();
            assert_eq!(exact.stats.evaluations, 0, "{case}: the exact path ran the adaptive solver");
            assert!(adaptive.stats.evaluations > 0, "{case}");
            assert_eq!(exact.time, adaptive.time, "{case}: sample times");
            for ((name, x), (_, y)) in signals(&exact).into_iter().zip(signals(&adaptive)) {
                let scale = peak(y);
                let worst = x.iter().zip(y).fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
                assert!(
                    worst <= 1e-9 * scale,
                    "{case}, {name}: samples differ by {worst:e} (peak {scale:e})"
                );
                let (m, n) = (
                    SignalMetrics::of(&exact.time, x, &settings),
                    SignalMetrics::of(&adaptive.time, y, &settings),
                );
                for (metric, a, b) in [
                    ("rms", m.rms, n.rms),
                    ("peak", m.peak, n.peak),
                    ("rise time", m.rise_time, n.rise_time),
                    ("settling time", m.settling_time, n.settling_time),
                    ("overshoot", m.overshoot, n.overshoot),
                ] {
                    let rel = (a - b).abs() / b.abs().max(1e-300);
                    assert!(rel <= 1e-9 || a == b, "{case}, {name} {metric}: {a:e} against {b:e} ({rel:e})");
                }
            }
        }
    }
}

/// On a sine road the steady state is the frequency response, built independently from the
/// strut's realisation in relative coordinates (model::linear): amplitude and phase of every
/// signal over the last second of 30 s, to 1e-9 of the amplitude.
#[test]
fn exact_discretisation_reaches_the_frequency_response_on_a_sine() {
    let (amplitude, frequency) = (0.01, 2.7);
    let road = Road { speed: None, profile: Profile::Sine(Sine { amplitude, frequency }) };
    for (car, inerter, strut) in cars() {
        let linear = match &strut {
            Some(s) => LinearQuarterCar::with_strut(&Vehicle::TABLE3, s).unwrap(),
            None => LinearQuarterCar::with_inerter(&Vehicle::TABLE3, &inerter).unwrap(),
        };
        let h = linear.response(frequency);
        let r = simulate_with(&simulation(inerter, &strut, &road, 30.0, 1e-9), Solver::Auto).unwrap();
        for ((name, x), gain) in
            signals(&r).into_iter().zip([h.body_acceleration, h.dynamic_tire_load, h.suspension_travel])
        {
            let scale = gain.norm() * amplitude;
            let worst = r.time.iter().zip(x).filter(|(t, _)| **t >= 29.0).fold(0.0, |m: f64, (t, v)| {
                // z_g = A sin(w t) = Im(A e^{i w t}); the response is Im(H A e^{i w t}).
                let expected =
                    (gain * amplitude * nalgebra::Complex::from_polar(1.0, 2.0 * PI * frequency * t)).im;
                m.max((v - expected).abs())
            });
            assert!(worst <= 1e-9 * scale, "{car}, {name}: {worst:e} off the frequency response ({scale:e})");
        }
    }
}

/// The step's solution needs one exact step per sample: no substeps for the Table 3 car.
#[test]
fn exact_discretisation_takes_one_step_per_sample() {
    for (car, inerter, strut) in cars() {
        let r =
            simulate_with(&simulation(inerter, &strut, &Road::step(0.1), 5.0, 1e-9), Solver::Auto).unwrap();
        assert_eq!(r.stats.accepted, 5000, "{car}");
    }
}
