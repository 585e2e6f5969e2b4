//! The variable inerter's three models (model::variable_inerter) against independent truths:
//! db/domega against finite differences of b(omega); the models agreeing where the sliders cannot
//! move; the momentum model's force against finite differences of the angular momentum of a
//! run; energy balances (work in = flywheel and slider energy + what damping and impacts take);
//! the strut's parallel layout against the quarter car; convergence as tolerances tighten; the
//! paper's model keeping its cache key.

use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::ode::{self, HybridSystem, Tolerances};
use inerterlab::model::quarter_car::{
    simulate, Inerter, QuarterCar, Response, Simulation, SliderMode, VariableInerter, VariableModel, Vehicle,
};
use inerterlab::model::road::Road;
use inerterlab::model::strut::{Element, Strut};
use inerterlab::{plan, spec, study};
use std::cell::RefCell;
use std::f64::consts::PI;
use std::path::Path;

fn model(flywheel: FlywheelDesign, model: VariableModel, slider_damping: f64) -> VariableInerter {
    VariableInerter { flywheel, model, slider_damping }
}

fn tolerances(rtol: f64) -> Tolerances {
    Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 }
}

fn run(inerter: Inerter, duration: f64, rtol: f64) -> Response {
    let sim = Simulation { duration, tolerances: tolerances(rtol), ..Simulation::paper(inerter) };
    simulate(&sim).unwrap()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Trapezoidal integral of samples `f` at spacing `dt`.
fn integral(f: &[f64], dt: f64) -> f64 {
    f.windows(2).map(|w| 0.5 * (w[0] + w[1]) * dt).sum()
}

#[test]
fn inertance_rate_is_the_derivative_of_b_and_never_negative() {
    for d in [FlywheelDesign::TABLE2, FlywheelDesign::TABLE4] {
        let stop = d.stop_speed();
        assert_eq!(d.inertance_rate(0.0), 0.0, "at rest");
        for i in 1..40 {
            let w = stop * i as f64 / 40.0;
            let h = 1e-5 * stop;
            let fd = (d.inertance(w + h) - d.inertance(w - h)) / (2.0 * h);
            let exact = d.inertance_rate(w);
            assert!(exact > 0.0, "omega = {w}: {exact}");
            assert!((exact - fd).abs() <= 1e-6 * exact, "omega = {w}: {exact} against {fd}");
        }
        for w in [stop, 1.01 * stop, 3.0 * stop] {
            assert_eq!(d.inertance_rate(w), 0.0, "at and past the stop, omega = {w}");
        }
        // Odd in omega: v db/dv = omega db/domega >= 0 on either side.
        assert_eq!(d.inertance_rate(-0.5 * stop), -d.inertance_rate(0.5 * stop));
    }
}

#[test]
fn the_three_models_are_one_passive_inerter_when_the_sliders_cannot_move() {
    // A slot as long as half a slider: no travel, so J is constant at b(0).
    let d = FlywheelDesign { slot_length: FlywheelDesign::TABLE4.thickness / 2.0, ..FlywheelDesign::TABLE4 };
    let passive = run(Inerter::Passive { inertance: d.inertance(0.0) }, 2.0, 1e-10);
    let peak = max_abs(&passive.body_acceleration);
    for m in VariableModel::ALL {
        let r = run(Inerter::Variable(model(d, m, 0.3)), 2.0, 1e-10);
        let err = max_diff(&r.body_acceleration, &passive.body_acceleration);
        assert!(err < 1e-7 * peak, "{m:?}: {err:e} m/s^2 from the passive inerter");
        assert!(r.inertance.iter().all(|&b| (b - d.inertance(0.0)).abs() < 1e-9 * b), "{m:?}");
    }
}

#[test]
fn the_three_models_agree_with_a_very_stiff_slider_spring() {
    // k = 1e7 N/m: the sliders move by about a micrometre, so b barely changes.
    let d = FlywheelDesign { spring_constant: 1e7, ..FlywheelDesign::TABLE4 };
    let paper = run(Inerter::variable(d), 1.0, 1e-9);
    let peak = max_abs(&paper.body_acceleration);
    for m in [VariableModel::Momentum, VariableModel::SliderDynamics] {
        let r = run(Inerter::Variable(model(d, m, 0.0)), 1.0, 1e-9);
        let err = max_diff(&r.body_acceleration, &paper.body_acceleration);
        assert!(err < 1e-5 * peak, "{m:?}: {err:e} m/s^2 from the paper's model");
    }
    // The Table 4 sliders do move: the models then differ by far more than that.
    let paper = run(Inerter::variable(FlywheelDesign::TABLE4), 1.0, 1e-9);
    let sliders = run(Inerter::Variable(model(FlywheelDesign::TABLE4, VariableModel::SliderDynamics, 0.0)), 1.0, 1e-9);
    assert!(max_diff(&sliders.body_acceleration, &paper.body_acceleration) > 1e-3 * peak);
}

/// Samples of a run of `car` every `dt` up to `duration`: (t, state, mode).
fn trajectory<const N: usize, S: HybridSystem<N, Mode = SliderMode>>(
    car: &S,
    duration: f64,
    dt: f64,
    rtol: f64,
) -> Vec<(f64, [f64; N], SliderMode)> {
    let times: Vec<f64> = (0..=(duration / dt).round() as usize).map(|i| i as f64 * dt).collect();
    let mut out = Vec::new();
    ode::integrate(car, 0.0, [0.0; N], &times, &tolerances(rtol), |t, y, mode| out.push((t, *y, mode))).unwrap();
    out
}

/// The inerter's force on the sprung mass from Newton's law for it: m_s z_s'' minus the spring
/// and damper.
fn inerter_force<const N: usize>(car: &QuarterCar<N>, v: &Vehicle, t: f64, y: &[f64; N], mode: SliderMode) -> f64 {
    let body = car.accelerations(t, y, mode).0;
    v.sprung_mass * body - v.suspension_stiffness * (y[2] - y[0]) - v.suspension_damping * (y[3] - y[1])
}

#[test]
fn the_momentum_force_is_the_rate_of_the_flywheels_angular_momentum() {
    let d = FlywheelDesign::TABLE4;
    let v = Vehicle::TABLE3;
    let screw = 2.0 * PI / d.pitch;
    let dt = 1e-5;
    let residual = |m: VariableModel| {
        let car = QuarterCar::<4>::new(v, Inerter::Variable(model(d, m, 0.0)), Road::step(0.1).track(1.0).unwrap());
        let path = trajectory(&car, 0.6, dt, 1e-11);
        // (2 pi / p) L = (2 pi / p)^2 J(omega) v = b(omega) v, omega = (2 pi / p) |v| signed by v.
        let momentum: Vec<f64> = path
            .iter()
            .map(|(_, y, _)| {
                let rel = y[3] - y[1];
                d.inertance(screw * rel.abs()) * rel
            })
            .collect();
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for i in 1..path.len() - 1 {
            let (t, y, mode) = path[i];
            let force = inerter_force(&car, &v, t, &y, mode);
            peak = peak.max(force.abs());
            // Central differences are second order only where the mode holds on both sides.
            if path[i - 1].2 != mode || path[i + 1].2 != mode {
                continue;
            }
            let rate = (momentum[i + 1] - momentum[i - 1]) / (2.0 * dt);
            worst = worst.max((force - rate).abs());
        }
        worst / peak
    };
    let momentum = residual(VariableModel::Momentum);
    assert!(momentum < 1e-5, "momentum model: F - d(bv)/dt is {momentum:e} of the peak force");
    // The paper's F = b dv/dt leaves out v db/dt: the same check fails it, by far.
    let paper = residual(VariableModel::QuasiStatic);
    assert!(paper > 1e-2, "the paper's model: {paper:e}");
}

/// Work done on the inerter, F v integrated, against its stored energy on a step: the momentum
/// model stores it all (flywheel 1/2 J omega^2 + springs 1/2 n k e^2); the paper's does not.
#[test]
fn the_momentum_model_stores_the_work_done_on_it() {
    let d = FlywheelDesign::TABLE4;
    let v = Vehicle::TABLE3;
    let screw = 2.0 * PI / d.pitch;
    let n = d.slot_count as f64;
    let dt = 1e-5;
    let mismatch = |m: VariableModel| {
        let car = QuarterCar::<4>::new(v, Inerter::Variable(model(d, m, 0.0)), Road::step(0.1).track(1.0).unwrap());
        let path = trajectory(&car, 1.0, dt, 1e-11);
        let power: Vec<f64> =
            path.iter().map(|(t, y, mode)| inerter_force(&car, &v, *t, y, *mode) * (y[3] - y[1])).collect();
        let throughput = integral(&power.iter().map(|p| p.abs()).collect::<Vec<_>>(), dt);
        let (mut worst, mut work) = (0.0f64, 0.0);
        for i in 1..path.len() {
            work += 0.5 * (power[i - 1] + power[i]) * dt;
            let y = path[i].1;
            let omega = screw * (y[3] - y[1]).abs();
            let e = d.slider_position(omega);
            let stored = 0.5 * d.inertance(omega) * (y[3] - y[1]).powi(2) + 0.5 * n * d.spring_constant * e * e;
            worst = worst.max((work - stored).abs());
        }
        worst / throughput
    };
    let momentum = mismatch(VariableModel::Momentum);
    assert!(momentum < 1e-6, "momentum model: work - stored energy is {momentum:e} of the work through it");
    let paper = mismatch(VariableModel::QuasiStatic);
    assert!(paper > 1e-2, "the paper's model: {paper:e}");
}

/// The slider-dynamics car, logging the energy each impact takes (n m e'^2 / 2 of the lost
/// radial velocity).
struct Logged<'a> {
    car: &'a QuarterCar<6>,
    slider_mass: f64,
    sliders: f64,
    losses: RefCell<Vec<(f64, f64)>>,
}

impl HybridSystem<6> for Logged<'_> {
    type Mode = SliderMode;
    fn mode(&self, t: f64, y: &[f64; 6]) -> SliderMode {
        self.car.mode(t, y)
    }
    fn derivative(&self, t: f64, y: &[f64; 6], mode: SliderMode) -> [f64; 6] {
        self.car.derivative(t, y, mode)
    }
    fn switching(&self, t: f64, y: &[f64; 6], mode: SliderMode) -> f64 {
        self.car.switching(t, y, mode)
    }
    fn next_kink(&self, t: f64) -> f64 {
        self.car.next_kink(t)
    }
    fn reset(&self, t: f64, y: &[f64; 6], mode: SliderMode) -> [f64; 6] {
        let after = self.car.reset(t, y, mode);
        let loss = 0.5 * self.sliders * self.slider_mass * (y[5] * y[5] - after[5] * after[5]);
        self.losses.borrow_mut().push((t, loss));
        after
    }
}

#[test]
fn slider_dynamics_balance_work_with_energy_damping_and_impacts() {
    let d = FlywheelDesign::TABLE4;
    let v = Vehicle::TABLE3;
    let screw = 2.0 * PI / d.pitch;
    let n = d.slot_count as f64;
    let m = d.slider_mass();
    let dt = 1e-5;
    for damping in [0.0, 1.7] {
        let car = QuarterCar::<6>::new(
            v,
            Inerter::Variable(model(d, VariableModel::SliderDynamics, damping)),
            Road::step(0.1).track(1.0).unwrap(),
        );
        let logged = Logged { car: &car, slider_mass: m, sliders: n, losses: RefCell::new(Vec::new()) };
        let path = trajectory(&logged, 1.0, dt, 1e-11);
        let losses = logged.losses.into_inner();
        let impacts: f64 = losses.iter().map(|(_, l)| l).sum();
        assert!(losses.iter().all(|&(_, l)| l >= 0.0), "an impact cannot give energy: {losses:?}");
        assert!(losses.len() >= 2, "the step drives the sliders onto their stop and back: {losses:?}");
        let power: Vec<f64> =
            path.iter().map(|(t, y, mode)| inerter_force(&car, &v, *t, y, *mode) * (y[3] - y[1])).collect();
        let dissipation: Vec<f64> = path.iter().map(|(_, y, _)| n * damping * y[5] * y[5]).collect();
        let throughput = integral(&power.iter().map(|p| p.abs()).collect::<Vec<_>>(), dt);
        let energy = |y: &[f64; 6]| {
            let rel = y[3] - y[1];
            0.5 * d.inertance_at_position(y[4]) * rel * rel
                + 0.5 * n * m * y[5] * y[5]
                + 0.5 * n * d.spring_constant * y[4] * y[4]
        };
        let work = integral(&power, dt);
        let balance = work - energy(&path.last().unwrap().1) - integral(&dissipation, dt) - impacts;
        assert!(
            balance.abs() < 1e-5 * throughput,
            "slider damping {damping}: work {work} J, unbalanced {balance:e} J of {throughput} J through"
        );
        // The energy check sees the slider term: without the force's v dJ/dt part it fails.
        let omega_max = path.iter().map(|(_, y, _)| screw * (y[3] - y[1]).abs()).fold(0.0, f64::max);
        assert!(omega_max > d.stop_speed(), "the step should spin the flywheel past its stop speed");
    }
}

#[test]
fn a_strut_of_the_parallel_layout_simulates_each_model_as_the_quarter_car_does() {
    let v = Vehicle::TABLE3;
    for m in VariableModel::ALL {
        let inerter = model(FlywheelDesign::TABLE4, m, 0.5);
        let car = run(Inerter::Variable(inerter), 1.0, 1e-10);
        let strut = Strut::new(Element::Parallel(vec![
            Strut::new(Element::Spring(v.suspension_stiffness)),
            Strut::new(Element::Damper(v.suspension_damping)),
            Strut::new(Element::VariableInerter(inerter)),
        ]));
        let sim = Simulation {
            strut: Some(strut),
            duration: 1.0,
            tolerances: tolerances(1e-10),
            ..Simulation::paper(Inerter::None)
        };
        let through_strut = simulate(&sim).unwrap();
        let peak = max_abs(&car.body_acceleration);
        let err = max_diff(&car.body_acceleration, &through_strut.body_acceleration);
        assert!(err < 1e-6 * peak, "{m:?}: strut and quarter car differ by {err:e} m/s^2");
        let db = max_diff(&car.inertance, &through_strut.inertance);
        assert!(db < 1e-6 * max_abs(&car.inertance), "{m:?}: inertance differs by {db:e} kg");
    }
}

#[test]
fn a_variable_inerter_in_series_with_a_damper_runs_in_every_model() {
    let v = Vehicle::TABLE3;
    let mut rms_by_model = Vec::new();
    for m in VariableModel::ALL {
        let strut = Strut::new(Element::Parallel(vec![
            Strut::new(Element::Spring(v.suspension_stiffness)),
            Strut::new(Element::Damper(v.suspension_damping)),
            Strut::new(Element::Series(vec![
                Strut::new(Element::Damper(3000.0)),
                Strut::new(Element::VariableInerter(model(FlywheelDesign::TABLE4, m, 0.0))),
            ])),
        ]));
        let sim = Simulation { strut: Some(strut), ..Simulation::paper(Inerter::None) };
        let r = simulate(&sim).unwrap();
        assert!(r.body_acceleration.iter().all(|x| x.is_finite()), "{m:?}");
        rms_by_model.push(rms(&r.body_acceleration));
    }
    // Each model is a different force law, so the three runs differ.
    assert!(rms_by_model.windows(2).all(|w| w[0] != w[1]), "{rms_by_model:?}");
}

#[test]
fn every_model_converges_as_the_tolerances_tighten() {
    for m in VariableModel::ALL {
        let inerter = Inerter::Variable(model(FlywheelDesign::TABLE4, m, 0.0));
        let reference = rms(&run(inerter, 2.0, 1e-12).body_acceleration);
        let errors: Vec<f64> =
            [1e-5, 1e-7, 1e-9].iter().map(|&rtol| (rms(&run(inerter, 2.0, rtol).body_acceleration) - reference).abs()).collect();
        assert!(errors[0] > errors[2], "{m:?}: {errors:?}");
        assert!(errors[1] <= errors[0] && errors[2] <= errors[1].max(1e-13 * reference), "{m:?}: {errors:?}");
        assert!(errors[2] < 1e-7 * reference, "{m:?}: rtol 1e-9 is {:e} off", errors[2] / reference);
    }
}

#[test]
fn slider_damping_is_refused_where_it_cannot_act() {
    let quasi = Inerter::Variable(model(FlywheelDesign::TABLE4, VariableModel::Momentum, 0.5));
    let err = simulate(&Simulation::paper(quasi)).unwrap_err().to_string();
    assert!(err.contains("slider_damping"), "{err}");
    let negative = Inerter::Variable(model(FlywheelDesign::TABLE4, VariableModel::SliderDynamics, -1.0));
    let err = simulate(&Simulation::paper(negative)).unwrap_err().to_string();
    assert!(err.contains("slider_damping"), "{err}");
}

fn spec_key(config: &str) -> (String, plan::Fields) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = spec::Presets::load(&root.join("experiments"), root).unwrap();
    let text = format!(
        "name: models\nstudy: quarter-car\nduration: 1\nconfigurations:\n  A: {{ inerter: {{ variable: {config} }} }}\n"
    );
    let s = study::parse_study("models.yaml", &text, &presets).unwrap();
    let task = study::tasks(&s).remove(0);
    (task.key, task.fields)
}

#[test]
fn the_papers_model_keeps_its_cache_key_and_the_others_name_theirs() {
    let (default, fields) = spec_key("{ flywheel: table4 }");
    assert!(fields.keys().all(|k| !k.contains("model") && !k.contains("slider")), "{fields:?}");
    assert_eq!(spec_key("{ flywheel: table4, model: quasi-static }").0, default);
    let (momentum, fields) = spec_key("{ flywheel: table4, model: momentum }");
    assert_ne!(momentum, default);
    assert_eq!(fields["inerter.variable.model"], plan::Field::Text("momentum".into()));
    let (undamped, fields) = spec_key("{ flywheel: table4, model: slider-dynamics }");
    assert!(fields.contains_key("inerter.variable.slider_damping"));
    let (damped, _) = spec_key("{ flywheel: table4, model: slider-dynamics, slider_damping: 0.5 }");
    assert!(undamped != momentum && damped != undamped);
}
