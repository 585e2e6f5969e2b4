//! The linear half car (model::half_car) against truths written here: the decoupled car
//! (I = m a b) as two quarter cars, the coupled car's gains from its impedance form solved by
//! hand (a 4 x 4 complex system in heave, pitch and the wheels), and its H2 norms, the rear
//! wheel's delay included, against a brute-force integral of |T(jω)|² of those hand gains.

use crate::networks::{admittance, damper, inerter, parallel, series, spring};
use crate::support::Project;
use inerterlab::model::half_car::{Axle, HalfCar, LinearHalfCar, HALF_CAR_OUTPUTS};
use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::quarter_car::Vehicle;
use inerterlab::model::strut::Strut;
use nalgebra::{Complex, Matrix4, Vector4};
use std::f64::consts::PI;

type C = Complex<f64>;

/// A car whose axles carry different networks: a series damper-inerter beside the front
/// spring, a spring-inerter series branch beside the rear spring and damper.
fn networked_car(pitch_inertia: f64) -> HalfCar {
    HalfCar {
        sprung_mass: 1100.0,
        pitch_inertia,
        front_distance: 1.1,
        rear_distance: 1.5,
        front: Axle {
            unsprung_mass: 40.0,
            tire_stiffness: 210_000.0,
            strut: parallel(vec![spring(24_000.0), series(vec![damper(1600.0), inerter(180.0)])]),
        },
        rear: Axle {
            unsprung_mass: 36.0,
            tire_stiffness: 190_000.0,
            strut: parallel(vec![
                spring(20_000.0),
                damper(1200.0),
                series(vec![spring(8000.0), inerter(90.0)]),
            ]),
        },
    }
}

fn close(a: C, b: C, rtol: f64) -> bool {
    (a - b).norm() <= rtol * b.norm().max(1e-12)
}

/// The quarter car of one axle with sprung mass `ms` (its spring and damper unused: the strut
/// replaces them).
fn quarter_car(ms: f64, axle: &Axle) -> LinearQuarterCar {
    let vehicle = Vehicle {
        sprung_mass: ms,
        unsprung_mass: axle.unsprung_mass,
        suspension_stiffness: 1.0,
        suspension_damping: 1.0,
        tire_stiffness: axle.tire_stiffness,
    };
    LinearQuarterCar::with_strut(&vehicle, &axle.strut).unwrap()
}

const FREQUENCIES: [f64; 9] = [0.2, 0.7, 1.3, 2.9, 5.0, 8.5, 11.0, 17.0, 40.0];

#[test]
fn a_decoupled_half_car_is_two_quarter_cars() {
    let base = networked_car(0.0);
    let (m, a, b) = (base.sprung_mass, base.front_distance, base.rear_distance);
    let car = HalfCar { pitch_inertia: m * a * b, ..base };
    let speed = 20.0;
    let half = LinearHalfCar::new(&car, speed).unwrap();
    let l = a + b;
    let front = quarter_car(m * b / l, &car.front);
    let rear = quarter_car(m * a / l, &car.rear);
    let tau = l / speed;
    let index = |key: &str| HALF_CAR_OUTPUTS.iter().position(|k| *k == key).unwrap();
    for f in FREQUENCIES {
        let g = half.response(f).gains;
        let (qf, qr) = (front.response(f), rear.response(f));
        // The rear wheel meets the road tau later.
        let lag = C::from_polar(1.0, -2.0 * PI * f * tau);
        let pairs = [
            ("front.body_acceleration", qf.body_acceleration),
            ("front.suspension_travel", qf.suspension_travel),
            ("front.dynamic_tire_load", qf.dynamic_tire_load),
            ("rear.body_acceleration", qr.body_acceleration * lag),
            ("rear.suspension_travel", qr.suspension_travel * lag),
            ("rear.dynamic_tire_load", qr.dynamic_tire_load * lag),
        ];
        for (key, want) in pairs {
            let got = g[index(key)];
            assert!(close(got, want, 1e-9), "{key} at {f} Hz: half car {got}, quarter car {want}");
        }
    }
    // Its modes are the two quarter cars' together.
    let mut want: Vec<f64> = front.pairs().iter().chain(rear.pairs().iter()).map(|m| m.frequency).collect();
    want.sort_by(f64::total_cmp);
    let got: Vec<f64> = half.pairs().iter().map(|m| m.frequency).collect();
    assert_eq!(got.len(), want.len(), "modes {got:?} against {want:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-9 * w, "mode {g} Hz against {w} Hz");
    }
    // Each axle's H2 norms are its quarter car's (a delay changes no norm).
    let norms = half.h2_norms().unwrap();
    let [qa, qt, qs] = front.h2_norms().unwrap();
    let [ra, rt, rs] = rear.h2_norms().unwrap();
    let pairs = [
        ("front.body_acceleration", qa),
        ("front.dynamic_tire_load", qt),
        ("front.suspension_travel", qs),
        ("rear.body_acceleration", ra),
        ("rear.dynamic_tire_load", rt),
        ("rear.suspension_travel", rs),
    ];
    for (key, want) in pairs {
        let got = norms[index(key)];
        assert!((got - want).abs() <= 1e-9 * want, "H2 of {key}: half car {got}, quarter car {want}");
    }
}

/// The eight gains per unit front road displacement, from the car's equations of motion in
/// heave z, pitch θ and the wheels, solved here: strut forces F = s Y(s) (z_u - z_b),
/// z_bf = z + a θ, z_br = z - b θ, the rear road e^(-s τ):
///
/// ```text
/// m s² z = F_f + F_r                      I s² θ = a F_f - b F_r
/// m_uf s² z_uf = -F_f + k_tf (1 - z_uf)    m_ur s² z_ur = -F_r + k_tr (e^(-sτ) - z_ur)
/// ```
fn hand_gains(car: &HalfCar, speed: f64, f: f64) -> [C; 8] {
    let s = C::new(0.0, 2.0 * PI * f);
    let (m, i, a, b) = (car.sprung_mass, car.pitch_inertia, car.front_distance, car.rear_distance);
    let sf = s * admittance(&car.front.strut, s);
    let sr = s * admittance(&car.rear.strut, s);
    let (kf, kr) = (car.front.tire_stiffness, car.rear.tire_stiffness);
    let (muf, mur) = (car.front.unsprung_mass, car.rear.unsprung_mass);
    let s2 = s * s;
    let z = C::new(0.0, 0.0);
    let matrix = Matrix4::new(
        s2 * m + sf + sr,
        sf * a - sr * b,
        -sf,
        -sr,
        sf * a - sr * b,
        s2 * i + sf * (a * a) + sr * (b * b),
        -sf * a,
        sr * b,
        -sf,
        -sf * a,
        s2 * muf + sf + kf,
        z,
        -sr,
        sr * b,
        z,
        s2 * mur + sr + kr,
    );
    let rear_road = (-s * ((a + b) / speed)).exp();
    let rhs = Vector4::new(z, z, C::new(kf, 0.0), rear_road * kr);
    let x = matrix.lu().solve(&rhs).unwrap();
    let (heave, pitch, uf, ur) = (x[0], x[1], x[2], x[3]);
    let (bf, br) = (heave + pitch * a, heave - pitch * b);
    [
        s2 * heave,
        s2 * pitch,
        s2 * bf,
        s2 * br,
        bf - uf,
        br - ur,
        (C::new(1.0, 0.0) - uf) * kf,
        (rear_road - ur) * kr,
    ]
}

#[test]
fn a_coupled_half_cars_gains_are_its_impedance_forms() {
    for (pitch_inertia, speed) in [(1400.0, 20.0), (2300.0, 7.5)] {
        let car = networked_car(pitch_inertia);
        let half = LinearHalfCar::new(&car, speed).unwrap();
        for f in FREQUENCIES {
            let got = half.response(f).gains;
            let want = hand_gains(&car, speed, f);
            for k in 0..8 {
                assert!(
                    close(got[k], want[k], 1e-8),
                    "{} at {f} Hz, I = {pitch_inertia}, V = {speed}: state space {}, by hand {}",
                    HALF_CAR_OUTPUTS[k],
                    got[k],
                    want[k]
                );
            }
        }
    }
}

#[test]
fn the_half_cars_h2_norms_with_the_wheelbase_delay_are_the_integral_of_its_gains() {
    // ||T||² = (1/π) ∫_0^∞ |G(jω)|² / ω² dω for T from road velocity and G from displacement,
    // by Simpson's rule on a fine grid (the delay makes |G|² ripple with period 2π/τ in ω);
    // beyond Ω the accelerations and travels fall as 1/ω⁴ or faster, and a tyre load tends
    // to k_t (its tail k_t²/(πΩ) added).
    let car = networked_car(1500.0);
    let speed = 15.0;
    let norms = LinearHalfCar::new(&car, speed).unwrap().h2_norms().unwrap();
    let (omega, steps) = (3000.0, 600_000);
    let h = omega / steps as f64;
    let mut sums = [0.0; 8];
    for k in 1..=steps {
        let w = k as f64 * h;
        let weight = if k == steps {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let g = hand_gains(&car, speed, w / (2.0 * PI));
        for (sum, gain) in sums.iter_mut().zip(g) {
            *sum += weight * gain.norm_sqr() / (w * w);
        }
    }
    let tails =
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, car.front.tire_stiffness.powi(2), car.rear.tire_stiffness.powi(2)];
    for k in 0..8 {
        let integral = (sums[k] * h / 3.0 + tails[k] / omega) / PI;
        let want = integral.sqrt();
        let rtol = if tails[k] > 0.0 { 1e-4 } else { 1e-6 };
        assert!(
            (norms[k] - want).abs() <= rtol * want,
            "H2 of {}: Bartels-Stewart with the delay's cross term {}, integral {want}",
            HALF_CAR_OUTPUTS[k],
            norms[k]
        );
    }
}

#[test]
fn a_half_car_without_static_stiffness_on_an_axle_is_refused() {
    let mut car = networked_car(1500.0);
    car.rear.strut = Strut::new(inerterlab::model::strut::Element::Damper(1000.0));
    assert!(LinearHalfCar::new(&car, 20.0).is_err());
}

const CAR_FILE: &str = "\
half_car:
  sprung_mass: 1100
  pitch_inertia: 1400
  front_distance: 1.1
  rear_distance: 1.5
  front:
    unsprung_mass: 40
    tire_stiffness: 210000
    strut: { parallel: [ { spring: 24000 }, { series: [ { damper: 1600 }, { inerter: 180 } ] } ] }
  rear:
    unsprung_mass: 36
    tire_stiffness: 190000
    strut:
      parallel: [ { spring: 20000 }, { damper: 1200 }, { series: [ { spring: 8000 }, { inerter: 90 } ] } ]
";

#[test]
fn response_prints_a_half_cars_gains_with_exactly_its_keys() {
    let p = Project::with(&[]);
    let file = p.path("car.yaml");
    std::fs::write(&file, CAR_FILE).unwrap();
    let file = file.to_str().unwrap();
    let args =
        ["response", "--vehicle", file, "--speed", "20", "--frequency", "0.7,5,11", "--format", "json"];
    let (code, out, err) = p.oneshot_within(&args, std::time::Duration::from_secs(60));
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let car = networked_car(1400.0);
    for (row, f) in rows.iter().zip([0.7, 5.0, 11.0]) {
        let keys: Vec<&str> = row.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        let mut want_keys: Vec<&str> = std::iter::once("frequency").chain(HALF_CAR_OUTPUTS).collect();
        want_keys.sort();
        let mut sorted = keys.clone();
        sorted.sort();
        assert_eq!(sorted, want_keys);
        assert_eq!(row["frequency"].as_f64(), Some(f));
        let want = hand_gains(&car, 20.0, f);
        for (k, key) in HALF_CAR_OUTPUTS.iter().enumerate() {
            let got = row[key].as_f64().unwrap();
            assert!(
                (got - want[k].norm()).abs() <= 1e-8 * want[k].norm(),
                "{key} at {f} Hz: {got} against {}",
                want[k].norm()
            );
        }
    }
    // A misspelt key is located, exit 2; a strut beside a half car is refused.
    std::fs::write(p.path("bad.yaml"), CAR_FILE.replace("tire_stiffness: 190000", "tire_stifness: 190000"))
        .unwrap();
    let bad = p.path("bad.yaml");
    let (code, _, err) = p.oneshot_within(
        &["response", "--vehicle", bad.to_str().unwrap()],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.yaml:12:") && err.contains("tire_stifness") && err.contains("tire_stiffness"),
        "{err}"
    );
    let (code, _, err) = p.oneshot_within(
        &["response", "--vehicle", file, "--strut", "{spring: 1}"],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("half car"), "{err}");
}
