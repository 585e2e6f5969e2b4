//! Beyond the linear gains: the RMS responses predicted on an ISO 8608 road from its spectrum
//! (`LinearQuarterCar::random_response`), and the describing function of the variable inerter
//! (`model::describing`), each against what is known independently: the H2 norms of a
//! Lyapunov equation, a long time simulation on a generated road, and the linear frequency
//! response where the flywheel's sliders cannot move.

use crate::support;

use inerterlab::model::comfort;
use inerterlab::model::describing::DescribingSweep;
use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::metrics::rms;
use inerterlab::model::ode::Tolerances;
use inerterlab::model::quarter_car::{simulate, Inerter, Simulation, Vehicle};
use inerterlab::model::road::iso8608::{RandomRoad, DEFAULT_BAND, N0};
use inerterlab::model::road::{Profile, Road};
use inerterlab::model::strut::{Element, Strut, Suspension};
use inerterlab::model::variable_inerter::VariableInerter;
use serde_json::Value;
use support::Project;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

fn class_c(band: [f64; 2]) -> RandomRoad {
    RandomRoad { roughness: 256e-6, waviness: 2.0, seed: 7, band, length: None }
}

#[test]
fn random_road_predictions_over_a_wide_band_are_the_h2_measures() {
    // Gd(n) = Gd(n0) (n0 / n)^2 one-sided is Smith & Wang's two-sided kappa n^-2 with
    // kappa = Gd(n0) n0^2 / 2: road velocity white noise, whose responses are the J measures.
    // Wide enough that the tyre load's 1/f^2 tail beyond it is below 1e-7 of the whole.
    let road = class_c([1e-6, 1e6]);
    let kappa = road.roughness * N0 * N0 / 2.0;
    let v = Vehicle::TABLE3;
    let speed = 20.0;
    // A 5 kg inerter in series with the damper leaves the body mode nearly undamped (damping
    // ratio about 1e-4): a resonance 1e-4 of its frequency wide, which the quadrature must find.
    let undamped = Strut::new(Element::Parallel(vec![
        Strut::new(Element::Spring(22000.0)),
        Strut::new(Element::Series(vec![
            Strut::new(Element::Damper(1500.0)),
            Strut::new(Element::Inerter(5.0)),
        ])),
    ]));
    let cars = [Inerter::None, Inerter::Passive { inertance: 6.0 }, Inerter::Passive { inertance: 200.0 }]
        .map(|i| (format!("{i:?}"), LinearQuarterCar::with_inerter(&v, &i).unwrap()));
    let series = ("series 5 kg".to_string(), LinearQuarterCar::with_strut(&v, &undamped).unwrap());
    assert!(series.1.modes()[0].damping_ratio < 1e-3);
    for (inerter, car) in cars.into_iter().chain([series]) {
        let h2 = car.h2(kappa, speed).unwrap();
        let r = car.random_response(&road, speed).unwrap();
        for (name, got, want) in [
            ("J1", r.body_acceleration, h2.j1),
            ("J3", r.dynamic_tire_load, h2.j3),
            ("J5", r.suspension_travel, h2.j5),
        ] {
            assert!(close(got, want, 1e-6), "{inerter:?} {name}: quadrature {got} against Lyapunov {want}");
        }
        // ISO's band [0.011, 2.83] cycles/m leaves out part of the spectrum: less, not more.
        let banded = car.random_response(&class_c(DEFAULT_BAND), speed).unwrap();
        assert!(banded.body_acceleration < r.body_acceleration);
    }
}

#[test]
fn random_road_predictions_match_a_long_simulation_on_a_generated_road() {
    let v = Vehicle::TABLE3;
    let speed = 20.0;
    let road = class_c(DEFAULT_BAND);
    let inerter = Inerter::Passive { inertance: 6.0 };
    let sim = Simulation {
        vehicle: v,
        inerter,
        strut: None,
        road: Road { speed: Some(speed), profile: Profile::Iso8608(road.clone()) },
        duration: 100.0,
        sample_rate: 1000.0,
        tolerances: Tolerances::default(),
    };
    let r = simulate(&sim).unwrap();
    // After the fade-in (10 m, half a second) and the transient.
    let from = 10_000;
    let weighted = comfort::weighted(&r.body_acceleration, 1e-3);
    let simulated = [
        rms(&r.body_acceleration[from..]),
        rms(&weighted[from..]),
        rms(&r.dynamic_tire_load[from..]),
        rms(&r.suspension_travel[from..]),
    ];
    let p = LinearQuarterCar::with_inerter(&v, &inerter).unwrap().random_response(&road, speed).unwrap();
    let predicted =
        [p.body_acceleration, p.weighted_body_acceleration, p.dynamic_tire_load, p.suspension_travel];
    // One 2 km road is one sample of the random process: its harmonics 1/L apart, its phases
    // from one seed, 90 s of it measured: within 1.3 % here (seed 7); issue 10 asks 2 %.
    for (name, (s, q)) in
        ["acceleration", "weighted", "tyre load", "travel"].iter().zip(simulated.iter().zip(predicted))
    {
        eprintln!("{name}: simulated {s}, predicted {q}, {:+.2} %", 100.0 * (s - q) / q);
        assert!(close(*s, q, 0.02), "{name}: simulated {s}, predicted {q}");
    }
}

fn table4_frozen() -> FlywheelDesign {
    // A spring this stiff holds the sliders at rest: b(omega) = b(0).
    FlywheelDesign { spring_constant: 1e12, ..FlywheelDesign::TABLE4 }
}

fn describing(suspension: Suspension, amplitude: f64, frequency: Vec<f64>) -> DescribingSweep {
    DescribingSweep {
        vehicle: Vehicle::TABLE3,
        suspension,
        amplitude,
        frequency,
        tolerances: Tolerances::default(),
    }
}

#[test]
fn the_describing_function_of_a_flywheel_whose_sliders_cannot_move_is_the_linear_response() {
    let flywheel = table4_frozen();
    let b0 = flywheel.inertance(0.0);
    let v = Vehicle::TABLE3;
    let frequencies = vec![0.7, 1.6, 9.0];
    let linear = LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: b0 }).unwrap();
    // A damper across as well: the series branch alone barely damps a 3 kg inerter.
    let strut = |b: Element| {
        Strut::new(Element::Parallel(vec![
            Strut::new(Element::Spring(22000.0)),
            Strut::new(Element::Damper(1000.0)),
            Strut::new(Element::Series(vec![Strut::new(Element::Damper(1500.0)), Strut::new(b)])),
        ]))
    };
    let series = LinearQuarterCar::with_strut(&v, &strut(Element::Inerter(b0))).unwrap();
    for (suspension, want) in [
        (Suspension::Inerter(Inerter::variable(flywheel)), &linear),
        (Suspension::Strut(strut(Element::VariableInerter(VariableInerter::paper(flywheel)))), &series),
    ] {
        let got = describing(suspension, 0.01, frequencies.clone()).compute().unwrap();
        for g in got {
            let w = want.response(g.frequency);
            for (name, a, b) in [
                ("acceleration", g.body_acceleration, w.body_acceleration),
                ("tyre load", g.dynamic_tire_load, w.dynamic_tire_load),
                ("travel", g.suspension_travel, w.suspension_travel),
            ] {
                assert!(
                    (a - b).norm() <= 1e-4 * b.norm(),
                    "{} Hz {name}: simulated {a}, linear {b}",
                    g.frequency
                );
            }
        }
    }
}

#[test]
fn the_variable_inerter_is_linear_at_small_amplitudes_and_not_at_large_ones() {
    let flywheel = FlywheelDesign::TABLE4;
    let v = Vehicle::TABLE3;
    let (b_rest, b_stop) = flywheel.inertance_range();
    let at_rest = LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: b_rest }).unwrap();
    let suspension = Suspension::Inerter(Inerter::variable(flywheel));
    // At 10 Hz a 5 cm road spins the flywheel well past the sliders' critical speed.
    let f = 10.0;
    let small = describing(suspension.clone(), 1e-5, vec![f]).compute().unwrap()[0];
    let large = describing(suspension.clone(), 0.05, vec![f]).compute().unwrap()[0];
    let linear = at_rest.response(f).body_acceleration.norm();
    let stop = LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: b_stop })
        .unwrap()
        .response(f)
        .body_acceleration
        .norm();
    assert!(
        close(small.body_acceleration.norm(), linear, 1e-3),
        "{} against {linear}",
        small.body_acceleration.norm()
    );
    let g = large.body_acceleration.norm();
    assert!(!close(g, linear, 1e-2), "a 5 cm road left the sliders at rest: {g} against {linear}");
    // The gain of a road that moves the sliders lies between the frozen extremes' gains.
    let (lo, hi) = if linear < stop { (linear, stop) } else { (stop, linear) };
    assert!(g > 0.98 * lo && g < 1.02 * hi, "{g} outside [{lo}, {hi}]");
    // A nearly undamped car (the inerter only in series with the damper) never settles: an
    // error naming why, not a number.
    let undamped = Strut::new(Element::Parallel(vec![
        Strut::new(Element::Spring(22000.0)),
        Strut::new(Element::Series(vec![
            Strut::new(Element::Damper(1500.0)),
            Strut::new(Element::VariableInerter(VariableInerter::paper(flywheel))),
        ])),
    ]));
    let e = describing(Suspension::Strut(undamped), 0.01, vec![f]).compute().unwrap_err();
    assert!(e.to_string().contains("nearly undamped"), "{e}");
}

#[test]
fn a_frequency_response_study_gives_describing_functions_and_random_road_predictions() {
    let spec = "name: df
study: frequency-response
vehicle: table3
frequency: [0.8, 1.5, 6]
amplitudes: [0.005, 0.04]
road: { speed: 20, iso8608: { class: C, seed: 1 } }
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
  Variable: { inerter: { variable: { flywheel: table4 } } }
";
    let p = Project::with(&[("df.yaml", spec)]);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = p.cli(&["results", "df", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Value> = serde_json::from_str::<Value>(&out).unwrap().as_array().unwrap().clone();
    assert_eq!(rows.len(), 3, "{out}");
    // The passive run: its random-road prediction is the model's.
    let car = LinearQuarterCar::with_inerter(&Vehicle::TABLE3, &Inerter::Passive { inertance: 6.0 }).unwrap();
    let want = car.random_response(&class_c(DEFAULT_BAND), 20.0).unwrap();
    let got = rows[0]["random.body_acceleration.weighted_rms"].as_f64().unwrap();
    assert!(close(got, want.weighted_body_acceleration, 1e-12), "{got}");
    assert!(rows[0]["amplitude"].is_null());
    // The variable runs: one per amplitude, no linear measures.
    assert_eq!(rows[1]["amplitude"].as_f64(), Some(0.005));
    assert_eq!(rows[2]["amplitude"].as_f64(), Some(0.04));
    assert!(rows[1]["h2.J1"].is_null() && rows[1]["random.body_acceleration.rms"].is_null());
    let (code, out, err) = p.cli(&["results", "df", "--frequencies"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 1 + 3 * 3, "{out}");
    let html = std::fs::read_to_string(p.root().join("reports/df.html")).unwrap();
    assert!(html.contains("describing function") && html.contains("ISO 8608"), "report says neither");

    for (body, at, message) in [
        ("amplitudes: [0]\n", "7:14", "must be > 0"),
        ("amplitudes: [2]\n", "7:14", "at most 1 m"),
        ("road: { speed: 20, step: { height: 0.1 } }\n", "7:7", "`iso8608` road only"),
        ("road: { iso8608: { class: C, seed: 1 } }\n", "7:7", "speed"),
    ] {
        let text = format!(
            "name: e\nstudy: frequency-response\nvehicle: table3\nconfigurations:\n  X: {{ inerter: none }}\nfrequency: [1]\n{body}"
        );
        let p = Project::with(&[("e.yaml", &text)]);
        let (code, out, err) = p.cli(&["plan"]);
        assert_eq!(code, 2, "{body}: {out}{err}");
        assert!(err.contains(&format!("e.yaml:{at}:")) && err.contains(message), "{body}: {err}");
    }
}

#[test]
fn response_gives_a_variable_inerters_describing_function() {
    let p = Project::with(&[]);
    let args = ["response", "--inerter", "variable:table4", "--frequency", "1.2", "--amplitude", "0.05"];
    let (code, out, err) = p.oneshot_within(&args, std::time::Duration::from_secs(120));
    assert_eq!(code, 0, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    let want = describing(Suspension::Inerter(Inerter::variable(FlywheelDesign::TABLE4)), 0.05, vec![1.2])
        .compute()
        .unwrap()[0];
    let got = json["rows"][0]["body_acceleration"].as_f64().unwrap();
    assert!(close(got, want.body_acceleration.norm(), 1e-12), "{got}");
    assert_eq!(json["amplitude"].as_f64(), Some(0.05));
    assert!(json["h2"].is_null() && json["modes"].as_array().is_some_and(|m| m.is_empty()));
    assert!(json["real_poles"].as_array().is_some_and(|m| m.is_empty()));
    let (code, _, err) = p.oneshot_within(
        &["response", "--inerter", "variable:table4", "--amplitude", "0"],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(code, 2);
    assert!(err.contains("--amplitude"), "{err}");
    // Held to the budgets before it simulates (it had none): hours of simulation (each of
    // these frequencies settles over 10^5 periods and more) are refused at once, as is a
    // memory budget it cannot meet.
    let days =
        ["response", "--inerter", "variable:table4", "--frequency", "20000:100000:200", "--memory", "64G"];
    let (code, _, err) = p.oneshot_within(&days, std::time::Duration::from_secs(60));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("over 60 min") && err.contains("--yes"), "{err}");
    let small = ["response", "--inerter", "variable:table4", "--frequency", "1.2", "--memory", "1K"];
    let (code, _, err) = p.oneshot_within(&small, std::time::Duration::from_secs(60));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("over the budget of 1.0 KiB"), "{err}");
}

#[test]
fn the_budget_counts_a_describing_sweeps_solver_steps() {
    // plan estimated a describing-function sweep from one solver step a sample: about 1 s for
    // 13.5 s of work on small amplitudes. Its steps are now counted from what the solver
    // takes, and checked here against the solver's own counters, on the variable inerter and
    // on a strut holding one, at a small and a large amplitude.
    let flywheel = FlywheelDesign::TABLE4;
    let variable = Suspension::Inerter(Inerter::variable(flywheel));
    let strut = Strut::new(Element::Parallel(vec![
        Strut::new(Element::Spring(22000.0)),
        Strut::new(Element::Damper(300.0)),
        Strut::new(Element::VariableInerter(VariableInerter::paper(flywheel))),
    ]));
    for suspension in [variable, Suspension::Strut(strut)] {
        for amplitude in [0.001, 0.01] {
            let sweep = describing(suspension.clone(), amplitude, vec![0.1, 1.0, 5.0, 20.0]);
            let taken: usize = sweep
                .simulations()
                .unwrap()
                .iter()
                .map(|sim| {
                    let stats = simulate(sim).unwrap().stats;
                    stats.accepted + stats.rejected
                })
                .sum();
            let estimated = inerterlab::compute::cost::describing_cost(&sweep).steps;
            let ratio = estimated / taken as f64;
            // One rate for every car: within a factor of three of what each takes.
            let within = (1.0 / 3.0..=3.0).contains(&ratio);
            assert!(within, "{suspension:?} at {amplitude} m: {taken} steps taken, {estimated} estimated");
        }
    }
}
