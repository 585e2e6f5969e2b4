//! Struts in the time domain (model::strut_car) against independent truths: a series network's
//! steady state on a sine road against the same network's frequency response, the paper's
//! parallel layout as a strut against the quarter car of Eqs 9-10, and a variable inerter whose
//! sliders cannot move against the constant inerter it then is.

use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::ode::{self, Tolerances};
use inerterlab::model::quarter_car::{simulate, Inerter, Response, Simulation, Vehicle};
use inerterlab::model::strut::{Element, Strut};
use inerterlab::model::strut_car::{StrutCar, STATES};
use nalgebra::Complex;
use std::f64::consts::PI;

fn spring(k: f64) -> Strut {
    Strut::new(Element::Spring(k))
}
fn damper(c: f64) -> Strut {
    Strut::new(Element::Damper(c))
}
fn inerter(b: f64) -> Strut {
    Strut::new(Element::Inerter(b))
}
fn parallel(c: Vec<Strut>) -> Strut {
    Strut::new(Element::Parallel(c))
}
fn series(c: Vec<Strut>) -> Strut {
    Strut::new(Element::Series(c))
}

/// The complex amplitude of x(t) at angular frequency w over whole periods (least squares on
/// sin and cos, which are orthogonal there): x ~ Re(X e^{j w t}).
fn phasor(t: &[f64], x: &[f64], w: f64) -> Complex<f64> {
    let n = t.len() as f64;
    let c: f64 = t.iter().zip(x).map(|(t, x)| x * (w * t).cos()).sum::<f64>() * 2.0 / n;
    let s: f64 = t.iter().zip(x).map(|(t, x)| x * (w * t).sin()).sum::<f64>() * 2.0 / n;
    Complex::new(c, -s)
}

#[test]
fn series_networks_settle_to_their_frequency_response_on_a_sine_road() {
    let v = Vehicle::TABLE3;
    let networks = [
        parallel(vec![spring(22000.0), series(vec![damper(1500.0), inerter(300.0)])]),
        parallel(vec![spring(22000.0), series(vec![damper(1500.0), parallel(vec![inerter(100.0), spring(10000.0)])])]),
    ];
    let amplitude = 0.01;
    for strut in &networks {
        let linear = LinearQuarterCar::with_strut(&v, strut).unwrap();
        for f in [2.0, 7.0] {
            let w = 2.0 * PI * f;
            let car = StrutCar::new(v, strut, move |t: f64| amplitude * (w * t).sin()).unwrap();
            // 12 s from rest: the slowest transient (body bounce, ~1.5 /s) is down by e^-15 over
            // the last 2 s, which hold whole periods at both frequencies.
            let rate = 200.0 * f;
            let times: Vec<f64> = (0..=(12.0 * rate) as usize).map(|i| i as f64 / rate).collect();
            let tol = Tolerances { rtol: 1e-10, atol: 1e-13, max_step: 0.0 };
            let (mut t, mut body, mut tire, mut travel) = (vec![], vec![], vec![], vec![]);
            ode::integrate(&car, 0.0, [0.0; STATES], &times, &tol, |ti, y, mode| {
                if ti >= 10.0 - 1e-12 && ti < 12.0 - 1e-9 {
                    t.push(ti);
                    body.push(car.accelerations(ti, y, mode).0);
                    tire.push(car.dynamic_tire_load(ti, y));
                    travel.push(y[0] - y[2]);
                }
            })
            .unwrap();
            let fr = linear.response(f);
            // The road is Im(A e^{jwt}): its phasor in the Re convention is -j A.
            let road = Complex::new(0.0, -amplitude);
            for (name, x, gain) in [
                ("body acceleration", &body, fr.body_acceleration),
                ("tyre load", &tire, fr.dynamic_tire_load),
                ("travel", &travel, fr.suspension_travel),
            ] {
                let got = phasor(&t, x, w);
                let want = gain * road;
                assert!((got - want).norm() <= 1e-5 * want.norm(), "{strut} at {f} Hz, {name}: {got} vs {want}");
            }
        }
    }
}

fn step_run(strut: Option<Strut>, inerter: Inerter) -> Response {
    let sim = Simulation { strut, duration: 2.0, ..Simulation::paper(inerter) };
    simulate(&sim).unwrap()
}

fn assert_close(a: &Response, b: &Response, rtol: f64, what: &str) {
    for (x, y, name) in [
        (&a.body_acceleration, &b.body_acceleration, "body acceleration"),
        (&a.dynamic_tire_load, &b.dynamic_tire_load, "tyre load"),
        (&a.suspension_travel, &b.suspension_travel, "travel"),
    ] {
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(worst <= rtol * scale, "{what}, {name}: differs by {worst:e} of {scale:e}");
    }
}

#[test]
fn the_parallel_layout_as_a_strut_is_the_quarter_car_of_eqs_9_10() {
    let v = Vehicle::TABLE3;
    let strut = Strut::parallel_layout(v.suspension_stiffness, v.suspension_damping, 6.0);
    let a = step_run(Some(strut), Inerter::None);
    let b = step_run(None, Inerter::Passive { inertance: 6.0 });
    assert_close(&a, &b, 1e-6, "passive 6 kg");
    // The paper's variable inerter straight across the masses, as a strut node.
    let flywheel = FlywheelDesign::TABLE4;
    let strut = parallel(vec![
        spring(v.suspension_stiffness),
        damper(v.suspension_damping),
        Strut::new(Element::VariableInerter(flywheel)),
    ]);
    let a = step_run(Some(strut), Inerter::None);
    let b = step_run(None, Inerter::Variable { flywheel });
    assert_close(&a, &b, 1e-6, "variable, Table 4");
    let b_max = b.inertance.iter().copied().fold(0.0, f64::max);
    assert!((a.inertance.iter().copied().fold(0.0, f64::max) - b_max).abs() < 1e-6 * b_max);
}

#[test]
fn a_variable_inerter_in_series_with_a_damper_is_the_constant_one_when_its_sliders_cannot_move() {
    let v = Vehicle::TABLE3;
    // A spring this stiff holds the sliders at rest: b(omega) = b(0) to about 1e-9.
    let flywheel = FlywheelDesign { spring_constant: 1e12, ..FlywheelDesign::TABLE2 };
    let b0 = flywheel.inertance(0.0);
    let variable = parallel(vec![spring(22000.0), series(vec![damper(1500.0), Strut::new(Element::VariableInerter(flywheel))])]);
    let constant = parallel(vec![spring(22000.0), series(vec![damper(1500.0), inerter(b0)])]);
    let a = step_run(Some(variable), Inerter::None);
    let b = step_run(Some(constant), Inerter::None);
    assert_close(&a, &b, 1e-6, "series, stiff sliders");
    // ... and with the Table 2 springs the sliders move, so it differs (the check can fail).
    let moving = parallel(vec![
        spring(22000.0),
        series(vec![damper(1500.0), Strut::new(Element::VariableInerter(FlywheelDesign::TABLE2))]),
    ]);
    let c = step_run(Some(moving), Inerter::None);
    let scale = b.body_acceleration.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = c.body_acceleration.iter().zip(&b.body_acceleration).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst > 1e-3 * scale, "moving sliders changed nothing");
    assert!(c.flywheel_speed.iter().any(|w| *w > 0.0));
}

#[test]
fn unsupported_places_of_the_variable_inerter_are_refused() {
    let v = Vehicle::TABLE3;
    let fw = || Strut::new(Element::VariableInerter(FlywheelDesign::TABLE4));
    let odd = parallel(vec![spring(22000.0), series(vec![spring(5000.0), fw()])]);
    assert!(StrutCar::new(v, &odd, |_| 0.0).is_err());
    let two = parallel(vec![spring(22000.0), fw(), series(vec![damper(1000.0), fw()])]);
    let e = StrutCar::new(v, &two, |_| 0.0).err().unwrap();
    assert!(e.to_string().contains("more than one"), "{e}");
}
