//! A half car in a `frequency-response` study, through the whole pipeline (spec, plan, cache,
//! `results`), against truths written here: a decoupled car (I = m a b) is two quarter cars
//! of sprung mass m b / L and m a / L, each axle's gains and H2 measures those of its quarter
//! car (the rear's delayed, which leaves their magnitude), and the body's heave and pitch the
//! axles' motions combined with the rear wheel's delay τ = L / V:
//! heave = (b G_f + a G_r e^(-jωτ)) / L, pitch = (G_f - G_r e^(-jωτ)) / L.

use crate::networks::{damper, inerter, parallel, series, spring};
use crate::support::Project;
use inerterlab::model::half_car::HALF_CAR_OUTPUTS;
use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::quarter_car::Vehicle;
use inerterlab::model::strut::Strut;
use nalgebra::Complex;
use serde_json::Value;
use std::f64::consts::PI;

const M: f64 = 1100.0;
const A: f64 = 1.1;
const B: f64 = 1.5;

/// The decoupled car: pitch_inertia = m a b = 1815 kg m².
const SPEC: &str = "
name: hc
study: frequency-response
vehicle:
  half_car:
    sprung_mass: 1100
    pitch_inertia: 1815
    front_distance: 1.1
    rear_distance: 1.5
    front: { unsprung_mass: 40, tire_stiffness: 210000, suspension_stiffness: 24000, suspension_damping: 1600 }
    rear: { unsprung_mass: 36, tire_stiffness: 190000, suspension_stiffness: 20000, suspension_damping: 1200 }
frequency: [0.4, 1.3, 2.9, 7.0, 12.0]
kappa: 5e-7
configurations:
  Conventional: {}
  Series inerter front:
    front: { parallel: [ { spring: 24000 }, { series: [ { damper: 1600 }, { inerter: 180, name: b } ] } ] }
vary:
  speed: [15, 25]
";

/// The quarter car of an axle with sprung mass `ms` and strut `strut`.
fn quarter_car(ms: f64, unsprung: f64, tire: f64, strut: &Strut) -> LinearQuarterCar {
    let vehicle = Vehicle {
        sprung_mass: ms,
        unsprung_mass: unsprung,
        suspension_stiffness: 1.0,
        suspension_damping: 1.0,
        tire_stiffness: tire,
    };
    LinearQuarterCar::with_strut(&vehicle, strut).unwrap()
}

/// The two quarter cars of configuration `name`.
fn axles(name: &str) -> (LinearQuarterCar, LinearQuarterCar) {
    let l = A + B;
    let front = match name {
        "Conventional" => parallel(vec![spring(24_000.0), damper(1600.0)]),
        _ => parallel(vec![spring(24_000.0), series(vec![damper(1600.0), inerter(180.0)])]),
    };
    let rear = parallel(vec![spring(20_000.0), damper(1200.0)]);
    (quarter_car(M * B / l, 40.0, 210_000.0, &front), quarter_car(M * A / l, 36.0, 190_000.0, &rear))
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

fn close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() <= 1e-9 * want.abs().max(1e-12), "{what}: {got} against {want}");
}

#[test]
fn a_decoupled_half_car_study_reports_two_quarter_cars_and_the_wheelbase_delay() {
    let p = Project::with(&[("hc.yaml", SPEC)]);
    p.run_ok();
    assert!(p.path("reports/hc.html").exists());

    let (code, out, err) = p.cli(&["results", "hc", "--frequencies", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows = json(&out);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2 * 2 * 5, "two configurations at two speeds, five frequencies");
    for row in rows {
        let (name, speed, f) = (
            row["configuration"].as_str().unwrap(),
            row["speed"].as_f64().unwrap(),
            row["frequency"].as_f64().unwrap(),
        );
        for output in HALF_CAR_OUTPUTS {
            assert!(row[output].is_number() && row[format!("{output}_phase")].is_number(), "{row}");
        }
        let (front, rear) = axles(name);
        let (gf, gr) = (front.response(f), rear.response(f));
        let lag = Complex::from_polar(1.0, -2.0 * PI * f * (A + B) / speed);
        let at = format!("{name} at {speed} m/s, {f} Hz");
        close(row["front.body_acceleration"].as_f64().unwrap(), gf.body_acceleration.norm(), &at);
        close(row["front.suspension_travel"].as_f64().unwrap(), gf.suspension_travel.norm(), &at);
        close(row["front.dynamic_tire_load"].as_f64().unwrap(), gf.dynamic_tire_load.norm(), &at);
        close(row["rear.body_acceleration"].as_f64().unwrap(), gr.body_acceleration.norm(), &at);
        close(row["rear.dynamic_tire_load"].as_f64().unwrap(), gr.dynamic_tire_load.norm(), &at);
        let heave = (B * gf.body_acceleration + A * gr.body_acceleration * lag) / (A + B);
        let pitch = (gf.body_acceleration - gr.body_acceleration * lag) / (A + B);
        close(row["heave_acceleration"].as_f64().unwrap(), heave.norm(), &at);
        close(row["pitch_acceleration"].as_f64().unwrap(), pitch.norm(), &at);
    }

    // The H2 measures: each axle's, its quarter car's at the run's speed.
    let (code, out, err) = p.cli(&["results", "hc", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows = json(&out);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for row in rows {
        let (name, speed) = (row["configuration"].as_str().unwrap(), row["speed"].as_f64().unwrap());
        let (front, rear) = axles(name);
        let (jf, jr) = (front.h2(5e-7, speed).unwrap(), rear.h2(5e-7, speed).unwrap());
        let at = format!("{name} at {speed} m/s");
        close(row["h2.front.body_acceleration"].as_f64().unwrap(), jf.j1, &at);
        close(row["h2.front.dynamic_tire_load"].as_f64().unwrap(), jf.j3, &at);
        close(row["h2.front.suspension_travel"].as_f64().unwrap(), jf.j5, &at);
        close(row["h2.rear.body_acceleration"].as_f64().unwrap(), jr.j1, &at);
        assert!(row["mode1.frequency"].as_f64().unwrap() > 0.0, "{row}");
    }
    let md = std::fs::read_to_string(p.path("reports/hc.md")).unwrap();
    assert!(md.contains("gain per unit road displacement at the front wheel of heave acceleration"), "{md}");
    assert!(md.contains("V = each run's"), "the H2 caption names no single speed: {md}");
    // Each layout against the conventional car at its own speed, not at the first run's.
    assert!(md.contains("change from Conventional at the same `speed`"), "{md}");
    let references = md
        .lines()
        .filter(|l| l.starts_with("| Conventional, speed = 25 m/s |") && l.contains("| Reference |"))
        .count();
    assert_eq!(references, 3, "the body's, front and rear H2 tables: {md}");
}

#[test]
fn a_half_car_studys_bad_inputs_are_located_errors() {
    let cases: [(&str, &str, &[&str]); 4] = [
        (
            "kappa: 5e-7",
            "kappa: 5e-7\nroad: { speed: 20, iso8608: { class: C } }",
            &["hc.yaml:", "road", "half car"],
        ),
        ("  speed: [15, 25]", "  front.strut.c: [1, 2]", &["front.strut.c", "front.strut.b"]),
        (
            "  Conventional: {}",
            "  Conventional: { strut: { spring: 1 }, rear: { spring: 2 } }",
            &["rear", "both axles"],
        ),
        ("    pitch_inertia: 1815", "    pitch_inertia: -1", &["hc.yaml:", "pitch_inertia", "> 0"]),
    ];
    for (from, to, wants) in cases {
        let p = Project::with(&[("hc.yaml", &SPEC.replace(from, to))]);
        let (code, out, err) = p.cli(&["run"]);
        assert_eq!(code, 2, "{to}: {out}{err}");
        for want in wants {
            assert!(err.contains(want), "{to}: `{want}` not in {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
}
