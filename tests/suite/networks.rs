//! Suspension networks (model::strut) against independent truths. The linear quarter car
//! (model::linear): transfer functions written out by hand here, a brute-force integral of
//! |T(j w)|^2 for H2, the roots of the characteristic polynomial for the modes, and the J5
//! invariant of the parallel layout. The time model (model::strut_car): a series network's
//! steady state on a sine road against its frequency response, the paper's parallel layout as a
//! strut against the quarter car of Eqs 9-10, and a variable inerter whose sliders cannot move
//! against the constant inerter it then is.

use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::linear::{LinearError, LinearQuarterCar, StrutRealisation};
use inerterlab::model::ode::{self, Tolerances};
use inerterlab::model::quarter_car::{simulate, Inerter, Response, Simulation, VariableInerter, Vehicle};
use inerterlab::model::strut::{Element, Strut, StrutError};
use inerterlab::model::strut_car::{StrutCar, STATES};
use nalgebra::Complex;
use std::f64::consts::PI;

type C = Complex<f64>;

pub(crate) fn spring(k: f64) -> Strut {
    Strut::new(Element::Spring(k))
}
pub(crate) fn damper(c: f64) -> Strut {
    Strut::new(Element::Damper(c))
}
pub(crate) fn inerter(b: f64) -> Strut {
    Strut::new(Element::Inerter(b))
}
pub(crate) fn parallel(c: Vec<Strut>) -> Strut {
    Strut::new(Element::Parallel(c))
}
pub(crate) fn series(c: Vec<Strut>) -> Strut {
    Strut::new(Element::Series(c))
}

/// The admittance Y(s) (force per relative velocity) by the textbook rules, for comparison.
pub(crate) fn admittance(strut: &Strut, s: C) -> C {
    match &strut.element {
        Element::Spring(k) => C::new(*k, 0.0) / s,
        Element::Damper(c) => C::new(*c, 0.0),
        Element::Inerter(b) => s * *b,
        Element::Parallel(children) => children.iter().map(|c| admittance(c, s)).sum(),
        Element::Series(children) => {
            let ys: Vec<C> = children.iter().map(|c| admittance(c, s)).collect();
            if ys.iter().any(|y| y.norm() == 0.0) {
                C::new(0.0, 0.0)
            } else {
                C::new(1.0, 0.0) / ys.iter().map(|y| C::new(1.0, 0.0) / y).sum::<C>()
            }
        }
        Element::VariableInerter(_) => unreachable!(),
    }
}

/// The three gains per unit road displacement [body acceleration, tyre load, travel] of the
/// quarter car whose strut force is S(s) (z_u - z_s) (S = s Y):
/// Delta = (m_u s^2 + k_t)(m_s s^2 + S) + S m_s s^2, z_u/z_g = k_t (m_s s^2 + S)/Delta,
/// z_s/z_g = k_t S / Delta.
fn hand_gains(v: &Vehicle, stiffness_operator: C, s: C) -> [C; 3] {
    let (ms, mu, kt, sop) = (v.sprung_mass, v.unsprung_mass, v.tire_stiffness, stiffness_operator);
    let delta = (s * s * mu + kt) * (s * s * ms + sop) + sop * s * s * ms;
    let zu = (s * s * ms + sop) * kt / delta;
    let zs = sop * kt / delta;
    [s * s * zs, (C::new(1.0, 0.0) - zu) * kt, zs - zu]
}

fn gains(car: &LinearQuarterCar, f: f64) -> [C; 3] {
    let r = car.response(f);
    [r.body_acceleration, r.dynamic_tire_load, r.suspension_travel]
}

fn close(a: C, b: C, rtol: f64) -> bool {
    (a - b).norm() <= rtol * b.norm().max(1e-300)
}

fn frequencies() -> Vec<f64> {
    (0..60).map(|i| 0.05 * 1.13f64.powi(i)).collect()
}

#[test]
fn parallel_layout_matches_the_transfer_functions_by_hand() {
    let v = Vehicle::TABLE3;
    for b in [0.0, 6.0, 150.0] {
        let car = LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: b }).unwrap();
        for f in frequencies() {
            let s = C::new(0.0, 2.0 * PI * f);
            // S(s) = k + c s + b s^2, written out for the paper's layout.
            let sop = s * s * b + s * v.suspension_damping + v.suspension_stiffness;
            let hand = hand_gains(&v, sop, s);
            for (got, want) in gains(&car, f).iter().zip(hand) {
                assert!(close(*got, want, 1e-9), "b = {b}, f = {f}: {got} vs {want}");
            }
        }
    }
}

fn networks() -> Vec<(&'static str, Strut, usize)> {
    let k = 22000.0;
    vec![
        ("conventional", parallel(vec![spring(k), damper(1500.0)]), 1),
        ("series damper-inerter", parallel(vec![spring(k), series(vec![damper(1500.0), inerter(300.0)])]), 2),
        (
            "spring across the inerter",
            parallel(vec![
                spring(k),
                series(vec![damper(1500.0), parallel(vec![inerter(300.0), spring(8000.0)])]),
            ]),
            3,
        ),
        (
            "relaxation spring",
            parallel(vec![spring(k), series(vec![spring(30000.0), damper(2000.0), inerter(50.0)])]),
            3,
        ),
        (
            "nested",
            series(vec![
                parallel(vec![spring(40000.0), damper(900.0)]),
                parallel(vec![spring(50000.0), series(vec![damper(3000.0), inerter(80.0)]), damper(200.0)]),
            ]),
            3,
        ),
        // Same kinds merge: two springs and two dampers side by side need one state.
        ("merged", parallel(vec![spring(10000.0), spring(12000.0), damper(700.0), damper(800.0)]), 1),
    ]
}

#[test]
fn strut_realisations_equal_the_textbook_admittance_with_minimal_states() {
    for (name, strut, states) in networks() {
        let r = StrutRealisation::of(&strut).unwrap();
        assert_eq!(r.states(), states, "{name}");
        for f in frequencies() {
            let s = C::new(0.0, 2.0 * PI * f);
            let n = r.states();
            let m = nalgebra::DMatrix::from_fn(n, n, |i, j| {
                (if i == j { s } else { C::new(0.0, 0.0) }) - C::new(r.a[(i, j)], 0.0)
            });
            let bb = nalgebra::DVector::from_fn(n, |i, _| C::new(r.b[i], 0.0));
            let x = m.lu().solve(&bb).unwrap();
            let y = s * r.e + r.d + (0..n).map(|i| x[i] * r.c[i]).sum::<C>();
            let want = admittance(&strut, s);
            assert!(close(y, want, 1e-9), "{name} at {f} Hz: {y} vs {want}");
        }
    }
}

#[test]
fn any_network_matches_its_hand_transfer_functions() {
    let v = Vehicle::TABLE3;
    for (name, strut, _) in networks() {
        let car = LinearQuarterCar::with_strut(&v, &strut).unwrap();
        for f in frequencies() {
            let s = C::new(0.0, 2.0 * PI * f);
            let hand = hand_gains(&v, s * admittance(&strut, s), s);
            for (got, want) in gains(&car, f).iter().zip(hand) {
                assert!(close(*got, want, 1e-8), "{name}, f = {f}: {got} vs {want}");
            }
        }
    }
}

#[test]
fn modes_are_roots_of_the_characteristic_polynomial() {
    let v = Vehicle::TABLE3;
    for (name, strut, _) in networks() {
        let car = LinearQuarterCar::with_strut(&v, &strut).unwrap();
        let eig = car.eigenvalues();
        // One spring state repeats the masses' relative position and is eliminated.
        assert_eq!(eig.len(), 3 + StrutRealisation::of(&strut).unwrap().states(), "{name}");
        for l in eig {
            // Delta(s) / (scale) with S = s Y(s): zero at every eigenvalue.
            let (ms, mu, kt) = (v.sprung_mass, v.unsprung_mass, v.tire_stiffness);
            let sop = l * admittance(&strut, l);
            let delta = (l * l * mu + kt) * (l * l * ms + sop) + sop * l * l * ms;
            let scale = (l.norm().powi(2) * mu + kt) * (l.norm().powi(2) * ms + sop.norm());
            assert!(delta.norm() <= 1e-7 * scale, "{name}: Delta({l}) = {delta}");
        }
        let modes = car.modes();
        // Body bounce near 1-1.5 Hz and wheel hop near 10-12 Hz are the oscillating pair.
        assert!(modes[0].frequency > 0.5 && modes[0].frequency < 2.5, "{name}: {modes:?}");
        assert!(modes.iter().any(|m| m.frequency > 8.0 && m.frequency < 14.0), "{name}: {modes:?}");
        assert!(modes.iter().all(|m| m.damping_ratio > 0.0 && m.damping_ratio <= 1.0), "{name}: {modes:?}");
    }
}

/// (1/2 pi) integral over all w of |T_{w -> y}(j w)|^2 = (1/pi) integral over w > 0 of
/// |T_disp(j w) / (j w)|^2, on a log grid by Simpson's rule (w from 1e-4 to 1e7 rad/s).
fn brute_force_h2(car: &LinearQuarterCar) -> [f64; 3] {
    let n = 40_000;
    let (lo, hi) = (1e-4f64.ln(), 1e7f64.ln());
    let h = (hi - lo) / n as f64;
    let mut sums = [0.0; 3];
    for i in 0..=n {
        let w = (lo + h * i as f64).exp();
        let weight = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        for (sum, g) in sums.iter_mut().zip(gains(car, w / (2.0 * PI))) {
            *sum += weight * (g.norm_sqr() / (w * w)) * w;
        }
    }
    sums.map(|s| (s * h / 3.0 / PI).sqrt())
}

#[test]
fn h2_norms_equal_the_integral_of_the_squared_gain() {
    let v = Vehicle::TABLE3;
    for (name, strut, _) in networks() {
        let car = LinearQuarterCar::with_strut(&v, &strut).unwrap();
        let exact = car.h2_norms().unwrap();
        let brute = brute_force_h2(&car);
        for (e, b) in exact.iter().zip(brute) {
            assert!((e - b).abs() <= 1e-5 * e, "{name}: Lyapunov {e} vs integral {b}");
        }
    }
}

/// The Gramian by the Kronecker form (I (x) A + A (x) I) vec P = -vec(B B^T), solved by LU
/// here: a route to the norms independent of the model's Schur form and back substitution.
fn kronecker_h2(car: &LinearQuarterCar) -> [f64; 3] {
    use nalgebra::{DMatrix, DVector};
    let n = car.states();
    let id = DMatrix::<f64>::identity(n, n);
    let k = id.kronecker(&car.a) + car.a.kronecker(&id);
    let q = &car.b * car.b.transpose();
    let p = k.lu().solve(&DVector::from_iterator(n * n, q.iter().map(|v| -v))).unwrap();
    let p = DMatrix::from_column_slice(n, n, p.as_slice());
    car.outputs.clone().map(|c| (c.transpose() * &p * &c)[(0, 0)].sqrt())
}

#[test]
fn h2_norms_equal_the_kronecker_form_of_the_lyapunov_equation() {
    let v = Vehicle::TABLE3;
    let mut cars: Vec<(String, LinearQuarterCar)> = networks()
        .into_iter()
        .map(|(name, strut, _)| (name.to_string(), LinearQuarterCar::with_strut(&v, &strut).unwrap()))
        .collect();
    for b in [0.0, 6.0, 300.0] {
        let car = LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: b }).unwrap();
        cars.push((format!("parallel layout, b = {b}"), car));
    }
    for (name, car) in cars {
        let ours = car.h2_norms().unwrap();
        for (o, k) in ours.iter().zip(kronecker_h2(&car)) {
            assert!((o - k).abs() <= 1e-10 * k, "{name}: Schur {o} vs Kronecker {k}");
        }
    }
}

#[test]
fn h2_measures_follow_smith_and_wang_scaling() {
    let car = LinearQuarterCar::with_inerter(&Vehicle::TABLE3, &Inerter::None).unwrap();
    let n = car.h2_norms().unwrap();
    let j = car.h2(5e-7, 25.0).unwrap();
    let scale = 2.0 * PI * (5e-7f64 * 25.0).sqrt();
    assert!((j.j1 - scale * n[0]).abs() < 1e-12 * j.j1);
    assert!((j.j3 - scale * n[1]).abs() < 1e-12 * j.j3);
    assert!((j.j5 - scale * n[2]).abs() < 1e-12 * j.j5);
    // J scales as sqrt(kappa V).
    let j4 = car.h2(4.0 * 5e-7, 25.0).unwrap();
    assert!((j4.j1 / j.j1 - 2.0).abs() < 1e-12);
}

#[test]
fn suspension_travel_j5_of_the_parallel_layout_is_independent_of_k_and_b() {
    // A known invariant of the quarter car under white-noise road velocity: the suspension
    // travel's variance depends on the masses and the damping alone.
    let base =
        LinearQuarterCar::with_inerter(&Vehicle::TABLE3, &Inerter::None).unwrap().h2(5e-7, 25.0).unwrap();
    for k in [8000.0, 22000.0, 60000.0] {
        for b in [0.0, 5.0, 40.0, 300.0] {
            let v = Vehicle { suspension_stiffness: k, ..Vehicle::TABLE3 };
            let j = LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: b })
                .unwrap()
                .h2(5e-7, 25.0)
                .unwrap();
            assert!((j.j5 - base.j5).abs() <= 1e-8 * base.j5, "k = {k}, b = {b}: J5 {} vs {}", j.j5, base.j5);
        }
    }
    // ... but not of the damping (so the check can fail).
    let v = Vehicle { suspension_damping: 3000.0, ..Vehicle::TABLE3 };
    let j = LinearQuarterCar::with_inerter(&v, &Inerter::None).unwrap().h2(5e-7, 25.0).unwrap();
    assert!((j.j5 - base.j5).abs() > 0.1 * base.j5);
}

#[test]
fn networks_without_static_stiffness_or_coupling_are_refused() {
    let v = Vehicle::TABLE3;
    let no_spring = parallel(vec![damper(1500.0), inerter(300.0)]);
    assert_eq!(
        LinearQuarterCar::with_strut(&v, &no_spring).unwrap_err(),
        LinearError::Strut(StrutError::NoStaticStiffness)
    );
    let spring_behind_damper = series(vec![spring(22000.0), damper(1500.0)]);
    assert_eq!(
        LinearQuarterCar::with_strut(&v, &spring_behind_damper).unwrap_err(),
        LinearError::Strut(StrutError::NoStaticStiffness)
    );
    let open = series(vec![spring(22000.0), inerter(0.0)]);
    assert_eq!(
        LinearQuarterCar::with_strut(&v, &open).unwrap_err(),
        LinearError::Strut(StrutError::Decoupled)
    );
    // A zero branch in parallel is just absent.
    let with_zero =
        parallel(vec![spring(22000.0), damper(1500.0), series(vec![damper(1000.0), inerter(0.0)])]);
    let a = LinearQuarterCar::with_strut(&v, &with_zero).unwrap().h2(5e-7, 25.0).unwrap();
    let b = LinearQuarterCar::with_inerter(&v, &Inerter::None).unwrap().h2(5e-7, 25.0).unwrap();
    assert!((a.j1 - b.j1).abs() < 1e-9 * b.j1);
    // Zero damping: modes fine, H2 infinite, said so.
    let undamped = parallel(vec![spring(22000.0)]);
    let car = LinearQuarterCar::with_strut(&v, &undamped).unwrap();
    assert!(matches!(car.h2(5e-7, 25.0), Err(LinearError::NotStable { .. })));
}

#[test]
fn strut_paths_read_back_what_they_set() {
    let mut s = parallel(vec![
        spring(22000.0),
        series(vec![damper(1500.0), Strut { name: Some("b1".into()), ..inerter(300.0) }]),
    ]);
    assert_eq!(
        s.paths(),
        ["parallel.0.spring", "parallel.1.series.0.damper", "parallel.1.series.1.inerter", "b1"]
    );
    assert_eq!(s.get("parallel.1.series.1.inerter"), Some(300.0));
    assert_eq!(s.get("b1"), Some(300.0));
    assert_eq!(s.set("b1", 50.0), Ok(true));
    assert_eq!(s.get("parallel.1.series.1.inerter"), Some(50.0));
    assert_eq!(s.set("parallel.0.spring", 1.0), Ok(true));
    assert_eq!(s.get("parallel.0.spring"), Some(1.0));
    assert_eq!(s.get("parallel.0.damper"), None);
    assert_eq!(s.get("parallel.2.spring"), None);
    assert_eq!(s.set("nonsense", 1.0), Ok(false));
}

// ---------------------------------------------------------------- time domain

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
    // (A spring across the inerter leaves a body mode with damping ratio ~0.06 here, whose
    // transient outlasts a short test; its gains are checked against the hand formulas above.)
    let networks = [parallel(vec![spring(22000.0), series(vec![damper(1500.0), inerter(300.0)])])];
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
                if (10.0 - 1e-12..12.0 - 1e-9).contains(&ti) {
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
                assert!(
                    (got - want).norm() <= 1e-5 * want.norm(),
                    "{strut} at {f} Hz, {name}: {got} vs {want}"
                );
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
        Strut::new(Element::VariableInerter(VariableInerter::paper(flywheel))),
    ]);
    let a = step_run(Some(strut), Inerter::None);
    let b = step_run(None, Inerter::variable(flywheel));
    assert_close(&a, &b, 1e-6, "variable, Table 4");
    let b_max = b.inertance.iter().copied().fold(0.0, f64::max);
    assert!((a.inertance.iter().copied().fold(0.0, f64::max) - b_max).abs() < 1e-6 * b_max);
}

#[test]
fn a_variable_inerter_in_series_with_a_damper_is_the_constant_one_when_its_sliders_cannot_move() {
    // A spring this stiff holds the sliders at rest: b(omega) = b(0) to about 1e-9.
    let flywheel = FlywheelDesign { spring_constant: 1e12, ..FlywheelDesign::TABLE2 };
    let b0 = flywheel.inertance(0.0);
    let variable = parallel(vec![
        spring(22000.0),
        series(vec![damper(1500.0), Strut::new(Element::VariableInerter(VariableInerter::paper(flywheel)))]),
    ]);
    let constant = parallel(vec![spring(22000.0), series(vec![damper(1500.0), inerter(b0)])]);
    let a = step_run(Some(variable), Inerter::None);
    let b = step_run(Some(constant), Inerter::None);
    assert_close(&a, &b, 1e-6, "series, stiff sliders");
    // ... and with the Table 2 springs the sliders move, so it differs (the check can fail).
    let moving = parallel(vec![
        spring(22000.0),
        series(vec![
            damper(1500.0),
            Strut::new(Element::VariableInerter(VariableInerter::paper(FlywheelDesign::TABLE2))),
        ]),
    ]);
    let c = step_run(Some(moving), Inerter::None);
    let scale = b.body_acceleration.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst =
        c.body_acceleration.iter().zip(&b.body_acceleration).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst > 1e-3 * scale, "moving sliders changed nothing");
    assert!(c.flywheel_speed.iter().any(|w| *w > 0.0));
}

#[test]
fn unsupported_places_of_the_variable_inerter_are_refused() {
    let fw = || Strut::new(Element::VariableInerter(VariableInerter::paper(FlywheelDesign::TABLE4)));
    let odd = parallel(vec![spring(22000.0), series(vec![spring(5000.0), fw()])]);
    let v = Vehicle::TABLE3;
    assert!(StrutCar::new(v, &odd, |_| 0.0).is_err());
    let two = parallel(vec![spring(22000.0), fw(), series(vec![damper(1000.0), fw()])]);
    let e = StrutCar::new(v, &two, |_| 0.0).err().unwrap();
    assert!(e.to_string().contains("more than one"), "{e}");
}

/// The H2 norms are refused exactly when the eigenvalues say a mode does not decay
/// (Re l >= -1e-9 max(|l|, 1)), near the margin and far from it: a cheaper check in
/// `gramian` (Lyapunov's test on its own LU factors was tried) must give the same verdict.
#[test]
fn h2_is_refused_exactly_where_the_eigenvalues_say_a_mode_does_not_decay() {
    let v = Vehicle::TABLE3;
    let decays = |car: &LinearQuarterCar| {
        car.eigenvalues().iter().all(|l| !l.re.is_nan() && l.re < -1e-9 * l.norm().max(1.0))
    };
    let mut verdicts = [0, 0];
    let mut check = |car: &LinearQuarterCar, what: &str| {
        let expected = decays(car);
        assert_eq!(car.h2(5e-7, 25.0).is_ok(), expected, "{what}: eigenvalues {:?}", car.eigenvalues());
        verdicts[usize::from(expected)] += 1;
    };
    // Damping near zero: the body mode's damping ratio crosses the 1e-9 margin.
    for k in 0..=60 {
        let c = 10f64.powf(-9.0 + 7.0 * f64::from(k) / 60.0);
        let strut = parallel(vec![spring(22000.0), series(vec![damper(c), inerter(300.0)]), damper(c)]);
        check(&LinearQuarterCar::with_strut(&v, &strut).unwrap(), &format!("damping {c}"));
    }
    // Every eigenvalue moved by -s (A - s I): the shifted car decays exactly when s exceeds
    // the base car's largest real part, known without the shifted car's own eigenvalues.
    let base = LinearQuarterCar::with_strut(&v, &parallel(vec![spring(22000.0), damper(1500.0)])).unwrap();
    let abscissa = base.eigenvalues().iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(abscissa < -0.1, "the base car decays: {abscissa}");
    let n = base.states();
    for k in 0..=200 {
        let s = -60.0 + 65.0 * f64::from(k) / 200.0;
        let mut car = base.clone();
        car.a -= nalgebra::DMatrix::<f64>::identity(n, n) * s;
        check(&car, &format!("shift {s}"));
        if (s - abscissa).abs() > 1e-6 {
            assert_eq!(car.h2(5e-7, 25.0).is_ok(), s > abscissa, "shift {s}, base abscissa {abscissa}");
        }
    }
    assert!(verdicts[0] > 10 && verdicts[1] > 10, "both verdicts met: {verdicts:?}");
}
