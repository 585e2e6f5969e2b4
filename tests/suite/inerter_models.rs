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

/// `flywheel` in `model`; `slider_damping` only where it acts (zero in the other models).
fn model(flywheel: FlywheelDesign, model: VariableModel, slider_damping: f64) -> VariableInerter {
    let slider_damping = if model == VariableModel::SliderDynamics { slider_damping } else { 0.0 };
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
fn the_models_meet_the_papers_as_the_slider_spring_stiffens() {
    // The sliders move by e = m omega^2 r_0 / (k - m omega^2), about 1/k: so do b - b(0), the
    // momentum model's v db/dv, and the sliders' own motion.
    let gap = |k: f64, m: VariableModel| {
        let d = FlywheelDesign { spring_constant: k, ..FlywheelDesign::TABLE4 };
        let paper = run(Inerter::variable(d), 1.0, 1e-10);
        let other = run(Inerter::Variable(model(d, m, 0.0)), 1.0, 1e-10);
        max_diff(&other.body_acceleration, &paper.body_acceleration) / max_abs(&paper.body_acceleration)
    };
    for m in [VariableModel::Momentum, VariableModel::SliderDynamics] {
        let table4 = gap(FlywheelDesign::TABLE4.spring_constant, m);
        let (stiff, stiffer) = (gap(1e6, m), gap(1e7, m));
        assert!(table4 > 1e-2, "{m:?}: the Table 4 sliders do move: {table4:e}");
        assert!(stiffer < 1e-4, "{m:?}: k = 1e7 N/m: {stiffer:e}");
        let ratio = stiff / stiffer;
        assert!((5.0..20.0).contains(&ratio), "{m:?}: ten times stiffer, {ratio} times closer");
    }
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
    ode::integrate(car, 0.0, [0.0; N], &times, &tolerances(rtol), |t, y, mode| out.push((t, *y, mode)))
        .unwrap();
    out
}

/// The inerter's force on the sprung mass from Newton's law for it: m_s z_s'' minus the spring
/// and damper.
fn inerter_force<const N: usize>(
    car: &QuarterCar<N>,
    v: &Vehicle,
    t: f64,
    y: &[f64; N],
    mode: SliderMode,
) -> f64 {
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
        let car =
            QuarterCar::<4>::new(v, Inerter::Variable(model(d, m, 0.0)), Road::step(0.1).track(1.0).unwrap());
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

/// A car that logs each located switch: the time, the state and mode just before it and just
/// after (an impact makes e' jump).
struct Logged<'a, const N: usize> {
    car: &'a QuarterCar<N>,
    vehicle: Vehicle,
    switches: RefCell<Vec<Switch<N>>>,
}

struct Switch<const N: usize> {
    t: f64,
    before: ([f64; N], SliderMode),
    after: ([f64; N], SliderMode),
}

impl<const N: usize> Logged<'_, N> {
    fn new(car: &QuarterCar<N>, vehicle: Vehicle) -> Logged<'_, N> {
        Logged { car, vehicle, switches: RefCell::new(Vec::new()) }
    }

    /// The inerter's power F v.
    fn power(&self, t: f64, y: &[f64; N], mode: SliderMode) -> f64 {
        inerter_force(self.car, &self.vehicle, t, y, mode) * (y[3] - y[1])
    }

    /// The integral of `f(t, y, mode)` from the start to each sample of `path`, trapezoids
    /// split at the logged switches (where F jumps, and e' at an impact), and the whole
    /// integral of |f|.
    fn integral(
        &self,
        path: &[(f64, [f64; N], SliderMode)],
        f: impl Fn(f64, &[f64; N], SliderMode) -> f64,
    ) -> (Vec<f64>, f64) {
        let switches = self.switches.borrow();
        let values: Vec<f64> = path.iter().map(|(t, y, mode)| f(*t, y, *mode)).collect();
        // (integral of f, integral of |f|), one trapezoid at a time.
        let mut acc = (0.0, 0.0);
        let piece = |acc: &mut (f64, f64), from: f64, to: f64, dt: f64| {
            acc.0 += 0.5 * (from + to) * dt;
            acc.1 += 0.5 * (from.abs() + to.abs()) * dt;
        };
        let mut running = vec![0.0];
        for i in 1..path.len() {
            let (a, b) = (path[i - 1].0, path[i].0);
            let (mut at, mut from) = (a, values[i - 1]);
            for s in switches.iter().filter(|s| s.t > a && s.t <= b) {
                piece(&mut acc, from, f(s.t, &s.before.0, s.before.1), s.t - at);
                (at, from) = (s.t, f(s.t, &s.after.0, s.after.1));
            }
            piece(&mut acc, from, values[i], b - at);
            running.push(acc.0);
        }
        let abs = acc.1;
        (running, abs)
    }
}

impl<const N: usize> HybridSystem<N> for Logged<'_, N> {
    type Mode = SliderMode;
    fn mode(&self, t: f64, y: &[f64; N]) -> SliderMode {
        self.car.mode(t, y)
    }
    fn derivative(&self, t: f64, y: &[f64; N], mode: SliderMode) -> [f64; N] {
        self.car.derivative(t, y, mode)
    }
    fn switching(&self, t: f64, y: &[f64; N], mode: SliderMode) -> f64 {
        self.car.switching(t, y, mode)
    }
    fn next_kink(&self, t: f64) -> f64 {
        self.car.next_kink(t)
    }
    fn reset(&self, t: f64, y: &[f64; N], mode: SliderMode) -> [f64; N] {
        let after = self.car.reset(t, y, mode);
        let switch = Switch { t, before: (*y, mode), after: (after, self.car.mode(t, &after)) };
        self.switches.borrow_mut().push(switch);
        after
    }
}

/// Work done on the inerter, F v integrated, against its stored energy on a step at every
/// instant: the momentum model stores it all (flywheel 1/2 J omega^2 + springs 1/2 n k e^2);
/// the paper's does not (its F = b(v) dv/dt stores the integral of b v dv instead).
#[test]
fn the_momentum_model_stores_the_work_done_on_it() {
    let d = FlywheelDesign::TABLE4;
    let v = Vehicle::TABLE3;
    let screw = 2.0 * PI / d.pitch;
    let n = d.slot_count as f64;
    let mismatch = |m: VariableModel| {
        let car =
            QuarterCar::<4>::new(v, Inerter::Variable(model(d, m, 0.0)), Road::step(0.1).track(1.0).unwrap());
        let logged = Logged::new(&car, v);
        let path = trajectory(&logged, 1.0, 1e-5, 1e-11);
        let (work, throughput) = logged.integral(&path, |t, y, mode| logged.power(t, y, mode));
        assert!(logged.switches.borrow().len() >= 2, "{m:?}: the step reaches the stop");
        let stored = |y: &[f64; 4]| {
            let omega = screw * (y[3] - y[1]).abs();
            let e = d.slider_position(omega);
            0.5 * d.inertance(omega) * (y[3] - y[1]).powi(2) + 0.5 * n * d.spring_constant * e * e
        };
        let worst = path.iter().zip(&work).map(|((_, y, _), w)| (w - stored(y)).abs()).fold(0.0, f64::max);
        worst / throughput
    };
    let momentum = mismatch(VariableModel::Momentum);
    assert!(momentum < 1e-6, "momentum model: work - stored energy is {momentum:e} of the work through it");
    let paper = mismatch(VariableModel::QuasiStatic);
    assert!(paper > 1e-2, "the paper's model: {paper:e}");
}

#[test]
fn slider_dynamics_balance_work_with_energy_damping_and_impacts() {
    let d = FlywheelDesign::TABLE4;
    let v = Vehicle::TABLE3;
    let screw = 2.0 * PI / d.pitch;
    let n = d.slot_count as f64;
    let m = d.slider_mass();
    for damping in [0.0, 1.7] {
        let car = QuarterCar::<6>::new(
            v,
            Inerter::Variable(model(d, VariableModel::SliderDynamics, damping)),
            Road::step(0.1).track(1.0).unwrap(),
        );
        let logged = Logged::new(&car, v);
        let path = trajectory(&logged, 1.0, 1e-5, 1e-11);
        let (work, throughput) = logged.integral(&path, |t, y, mode| logged.power(t, y, mode));
        let (dissipation, _) = logged.integral(&path, |_, y, _| n * damping * y[5] * y[5]);
        let (work, dissipation) = (*work.last().unwrap(), *dissipation.last().unwrap());
        // Each impact takes the sliders' radial kinetic energy n m e'^2 / 2 of the velocity lost.
        let losses: Vec<f64> = logged
            .switches
            .borrow()
            .iter()
            .map(|s| 0.5 * n * m * (s.before.0[5].powi(2) - s.after.0[5].powi(2)))
            .collect();
        let impacts: f64 = losses.iter().sum();
        assert!(losses.iter().all(|&l| l >= 0.0), "an impact cannot give energy: {losses:?}");
        assert!(impacts > 0.0, "the step throws the sliders onto their ends");
        let energy = |y: &[f64; 6]| {
            let rel = y[3] - y[1];
            0.5 * d.inertance_at_position(y[4]) * rel * rel
                + 0.5 * n * m * y[5] * y[5]
                + 0.5 * n * d.spring_constant * y[4] * y[4]
        };
        let balance = work - energy(&path.last().unwrap().1) - dissipation - impacts;
        assert!(
            balance.abs() < 1e-6 * throughput,
            "slider damping {damping}: work {work} J, unbalanced {balance:e} J of {throughput} J through"
        );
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
        let errors: Vec<f64> = [1e-5, 1e-7, 1e-9]
            .iter()
            .map(|&rtol| (rms(&run(inerter, 2.0, rtol).body_acceleration) - reference).abs())
            .collect();
        assert!(errors[0] > errors[2], "{m:?}: {errors:?}");
        assert!(errors[1] <= errors[0] && errors[2] <= errors[1].max(1e-13 * reference), "{m:?}: {errors:?}");
        assert!(errors[2] < 1e-7 * reference, "{m:?}: rtol 1e-9 is {:e} off", errors[2] / reference);
    }
}

#[test]
fn slider_damping_is_refused_where_it_cannot_act() {
    let quasi = Inerter::Variable(VariableInerter {
        slider_damping: 0.5,
        ..model(FlywheelDesign::TABLE4, VariableModel::Momentum, 0.0)
    });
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
    let fields = task.fields();
    (task.key, fields)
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
