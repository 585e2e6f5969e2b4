//! Verification of the physics core against independent truths (issue 2, "Must show").
//!
//! Every check compares the model with something it does not share code with: textbook
//! inertias and quadratures for the flywheel, the force balance for the slider, a matrix
//! exponential of the linear quarter car, closed-form ODE solutions, and the paper's Table 6.

use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::metrics::rms;
use inerterlab::model::ode::{self, HybridSystem, Method, SolverStats, Tolerances};
use inerterlab::model::quarter_car::{
    simulate, simulate_with, Inerter, QuarterCar, Response, Simulation, Solver, Vehicle,
};
use inerterlab::model::road::Road;
use proptest::prelude::*;
use std::f64::consts::{LN_2, PI};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn assert_rel(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        rel(actual, expected) <= tol,
        "{what}: {actual:e} vs {expected:e} (relative error {:e} > {tol:e})",
        rel(actual, expected)
    );
}

fn tolerances(rtol: f64) -> Tolerances {
    Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 }
}

// ---------------------------------------------------------------------------------------------
// Flywheel (Eqs 2-8)
// ---------------------------------------------------------------------------------------------

fn plain_disc(
    density: f64,
    outer_diameter: f64,
    inner_diameter: f64,
    thickness: f64,
    pitch: f64,
) -> FlywheelDesign {
    FlywheelDesign {
        density,
        outer_diameter,
        inner_diameter,
        thickness,
        pitch,
        slot_count: 0,
        ..FlywheelDesign::TABLE2
    }
}

/// Eq 4 for a plain annulus: J = m (r_o^2 + r_i^2) / 2 with m = rho pi (d_o^2 - d_i^2) t / 4, and
/// the inertance of Eq 2, independent of speed.
#[test]
fn plain_disc_inertia_is_the_annulus_textbook_value() {
    for (rho, d_o, d_i, t, p) in
        [(2700.0, 0.15, 0.02, 0.04, 0.025), (1240.0, 0.10, 0.02, 0.03, 0.05), (8000.0, 0.3, 0.2, 0.01, 0.01)]
    {
        let d = plain_disc(rho, d_o, d_i, t, p);
        let m = rho * PI * (d_o * d_o - d_i * d_i) / 4.0 * t;
        let (r_o, r_i) = (d_o / 2.0, d_i / 2.0);
        let j = m * (r_o * r_o + r_i * r_i) / 2.0;
        assert_rel(d.disc_inertia(), j, 1e-14, "disc_inertia");
        for omega in [0.0, 1.0, 75.0, 1e4] {
            let s = d.state_at(omega);
            assert_rel(s.moment_of_inertia, j, 1e-14, "J_overall of a plain disc");
            assert_rel(s.inertance, (2.0 * PI / p).powi(2) * j, 1e-14, "b = (2 pi / p)^2 J");
        }
    }
}

/// With the centre hole closing, Eq 4 tends to Eq 2's solid disc m r^2 / 2 (relative gap
/// (d_i/d_o)^4), and equals it at d_i = 0.
#[test]
fn plain_disc_tends_to_solid_disc_of_eq2() {
    let (rho, d_o, t) = (2700.0, 0.15, 0.04);
    let r = d_o / 2.0;
    let solid = rho * PI * r * r * t * r * r / 2.0;
    for d_i in [0.02, 1e-3, 1e-5, 0.0] {
        let j = plain_disc(rho, d_o, d_i, t, 0.025).disc_inertia();
        let gap = (d_i / d_o).powi(4);
        assert!((rel(j, solid) - gap).abs() <= 1e-14, "d_i = {d_i}: J = {j:e}, solid disc {solid:e}");
    }
}

/// Simpson's rule on [a, b] with n (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// Eq 5 (cuboid slot, parallel-axis form) and Eq 6 (sphere, parallel-axis form) against direct
/// integration of r^2 dm over the solid.
#[test]
fn slot_and_slider_inertia_match_direct_integration() {
    for d in [FlywheelDesign::TABLE2, FlywheelDesign::TABLE4] {
        let (rho, l, t) = (d.density, d.slot_length, d.thickness);
        let l_o = d.inner_diameter / 2.0 + d.slot_offset;
        // Slot: radial extent [L_o, L_o + L], tangential width t, axial depth t.
        // J = rho t * int_{L_o}^{L_o+L} int_{-t/2}^{t/2} (x^2 + y^2) dy dx.
        let slot = rho * t * simpson(|x| t * x * x + t.powi(3) / 12.0, l_o, l_o + l, 200);
        assert_rel(d.slot_inertia(), slot, 1e-13, "Eq 5 slot inertia");
        // Slider: a sphere of radius t/2 centred at R = d_i/2 + a + e + t/2; slice along the
        // axis into discs of radius s: dJ = rho pi s^2 dz (s^2 / 2 + R^2).
        let a = t / 2.0;
        for e in [0.0, 0.3 * d.slider_travel(), d.slider_travel()] {
            let big_r = d.inner_diameter / 2.0 + d.slot_offset + e + t / 2.0;
            let sphere = simpson(
                |z| {
                    let s2 = a * a - z * z;
                    rho * PI * s2 * (s2 / 2.0 + big_r * big_r)
                },
                -a,
                a,
                2000,
            );
            assert_rel(d.slider_inertia(e), sphere, 1e-12, "Eq 6 slider inertia");
        }
        // Eq 3 composition.
        let s = d.state_at(60.0);
        let n = d.slot_count as f64;
        let j = d.disc_inertia() - n * d.slot_inertia() + n * d.slider_inertia(s.slider_position);
        assert_rel(s.moment_of_inertia, j, 1e-14, "Eq 3");
    }
}

/// The slider's quasi-static balance m omega^2 (r_0 + e) = k e below the stop; the clamp to
/// L - t/2 at and above `stop_speed()`, continuity there; inertance non-decreasing in omega.
fn check_slider_balance(d: &FlywheelDesign) {
    let m = d.density * PI * d.thickness.powi(3) / 6.0;
    let r0 = d.inner_diameter / 2.0 + d.slot_offset + d.thickness / 2.0;
    let travel = d.slot_length - d.thickness / 2.0;
    let stop = d.stop_speed();
    assert!(stop.is_finite() && stop > 0.0 && stop < d.critical_speed(), "stop speed {stop}");
    for frac in [1e-3, 0.1, 0.5, 0.9, 0.999, 1.0 - 1e-9] {
        let omega = frac * stop;
        let e = d.slider_position(omega);
        assert!(e > 0.0 && e <= travel, "e({omega}) = {e} outside (0, {travel}]");
        let centrifugal = m * omega * omega * (r0 + e);
        let spring = d.spring_constant * e;
        assert!(rel(centrifugal, spring) <= 1e-11, "balance at {frac} x stop: {centrifugal:e} vs {spring:e}");
    }
    // The balance holds at the stop itself with e = L - t/2.
    let balance_at_stop = m * stop * stop * (r0 + travel) / (d.spring_constant * travel);
    assert!((balance_at_stop - 1.0).abs() <= 1e-12, "balance at stop: {balance_at_stop}");
    for factor in [1.0, 1.0 + 1e-12, 1.5, 10.0, 1e3] {
        assert_eq!(d.slider_position(stop * factor), travel, "clamped at {factor} x stop");
    }
    // Continuity: e approaches the travel from below; |de/domega| near the stop is
    // 2 k m omega r_0 / (k - m omega^2)^2.
    let slope = 2.0 * d.spring_constant * m * stop * r0 / (d.spring_constant - m * stop * stop).powi(2);
    for delta in [1e-6, 1e-9] {
        let gap = travel - d.slider_position(stop * (1.0 - delta));
        assert!(
            gap >= 0.0 && gap <= 1.01 * slope * stop * delta + 1e-15 * travel,
            "gap {gap:e} at delta {delta}"
        );
    }
    // Monotone inertance across the free range and past the stop.
    let mut previous = d.inertance(0.0);
    for i in 1..=400 {
        let b = d.inertance(stop * 1.5 * i as f64 / 400.0);
        assert!(b >= previous * (1.0 - 1e-15), "inertance decreased at step {i}: {previous} -> {b}");
        previous = b;
    }
    assert_rel(previous, d.inertance_range().1, 1e-15, "max inertance");
}

/// Table 2's square slots overlap near the hub (t/2 = 20 mm > L_o = 15 mm); Table 4's just
/// touch (t/2 = L_o = 15 mm), which is no overlap.
#[test]
fn slot_overlap_warning_only_for_real_overlap() {
    use inerterlab::model::flywheel::GeometryWarning;
    let overlaps = |d: FlywheelDesign| {
        d.check().unwrap().iter().any(|w| matches!(w, GeometryWarning::SlotsOverlap { .. }))
    };
    assert!(overlaps(FlywheelDesign::TABLE2));
    assert!(!overlaps(FlywheelDesign::TABLE4));
}

#[test]
fn slider_position_balances_centrifugal_and_spring_force() {
    let mut soft = FlywheelDesign::TABLE2;
    soft.spring_constant = 50.0;
    let mut steel = FlywheelDesign::TABLE2;
    steel.density = 8000.0;
    steel.pitch = 0.01;
    for d in [FlywheelDesign::TABLE2, FlywheelDesign::TABLE4, soft, steel] {
        check_slider_balance(&d);
    }
}

fn design_strategy() -> impl Strategy<Value = FlywheelDesign> {
    (
        500.0..9000.0f64,
        0.05..0.4f64,
        0.0..0.3f64,
        0.0..0.02f64,
        0.005..0.06f64,
        0.1..3.0f64,
        0.005..0.1f64,
        1.0..1e5f64,
        1u32..9,
    )
        .prop_map(|(density, d_o, hole, offset, t, slot_factor, pitch, k, n)| FlywheelDesign {
            density,
            outer_diameter: d_o,
            inner_diameter: hole * d_o,
            slot_offset: offset,
            slot_length: t / 2.0 + slot_factor * t,
            thickness: t,
            pitch,
            spring_constant: k,
            slot_count: n,
            ..FlywheelDesign::TABLE2
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn slider_balance_holds_over_valid_designs(d in design_strategy()) {
        prop_assume!(d.check().is_ok());
        check_slider_balance(&d);
    }
}

// ---------------------------------------------------------------------------------------------
// Quarter car (Eqs 9-10) against the exact linear solution
// ---------------------------------------------------------------------------------------------

type M5 = [[f64; 5]; 5];

fn matmul(a: &M5, b: &M5) -> M5 {
    let mut c = [[0.0; 5]; 5];
    for i in 0..5 {
        for k in 0..5 {
            for j in 0..5 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

/// e^A by scaling and squaring with a degree-24 Taylor polynomial (||A / 2^s||_1 <= 1/4).
fn expm(a: &M5) -> M5 {
    let norm = (0..5).map(|j| (0..5).map(|i| a[i][j].abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut s = 0;
    while norm / 2f64.powi(s) > 0.25 {
        s += 1;
    }
    let mut x = *a;
    x.iter_mut().flatten().for_each(|v| *v *= 2f64.powi(-s));
    let mut sum = [[0.0; 5]; 5];
    let mut term = [[0.0; 5]; 5];
    for i in 0..5 {
        sum[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for n in 1..=24 {
        term = matmul(&term, &x);
        term.iter_mut().flatten().for_each(|v| *v /= n as f64);
        for i in 0..5 {
            for j in 0..5 {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        sum = matmul(&sum, &sum);
    }
    sum
}

#[test]
fn matrix_exponential_of_a_rotation() {
    // Sanity of the test's own expm: [[0, w], [-w, 0]] gives a rotation by w.
    let w = 7.3;
    let mut a = [[0.0; 5]; 5];
    a[0][1] = w;
    a[1][0] = -w;
    a[2][2] = -2.0;
    let e = expm(&a);
    assert!((e[0][0] - w.cos()).abs() < 1e-14 && (e[0][1] - w.sin()).abs() < 1e-14);
    assert!((e[2][2] - (-2.0f64).exp()).abs() < 1e-15 && (e[4][4] - 1.0).abs() < 1e-15);
}

/// Eqs 9-10 with constant b assembled as M q'' = K q + C q' + g z_g and written as the affine
/// system [x; 1]' = [[A, B h], [0, 0]] [x; 1], x = [z_s, z_s', z_u, z_u'].
fn linear_quarter_car(v: &Vehicle, b: f64, h: f64) -> M5 {
    let (k, c, kt) = (v.suspension_stiffness, v.suspension_damping, v.tire_stiffness);
    let m = [[v.sprung_mass + b, -b], [-b, v.unsprung_mass + b]];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let inv = [[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]];
    let kq = [[-k, k], [k, -k - kt]];
    let cq = [[-c, c], [c, -c]];
    let g = [0.0, kt * h];
    let mut a = [[0.0; 5]; 5];
    a[0][1] = 1.0;
    a[2][3] = 1.0;
    for (row, i) in [(1, 0), (3, 1)] {
        for j in 0..2 {
            a[row][2 * j] = inv[i][0] * kq[0][j] + inv[i][1] * kq[1][j];
            a[row][2 * j + 1] = inv[i][0] * cq[0][j] + inv[i][1] * cq[1][j];
        }
        a[row][4] = inv[i][0] * g[0] + inv[i][1] * g[1];
    }
    a
}

/// The exact step response at n / rate: x_n = (e^{A / rate})^n x_0, which is
/// x(t) = e^{At} x_0 + A^{-1} (e^{At} - I) B h written through the augmented matrix.
/// Returns body acceleration, dynamic tyre load and suspension travel.
fn exact_step_response(v: &Vehicle, b: f64, h: f64, rate: f64, count: usize) -> [Vec<f64>; 3] {
    let a = linear_quarter_car(v, b, h);
    let mut a_dt = a;
    a_dt.iter_mut().flatten().for_each(|x| *x /= rate);
    let e = expm(&a_dt);
    let mut x = [0.0, 0.0, 0.0, 0.0, 1.0];
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..count {
        out[0].push((0..5).map(|j| a[1][j] * x[j]).sum());
        out[1].push(v.tire_stiffness * (h - x[2]));
        out[2].push(x[0] - x[2]);
        let mut next = [0.0; 5];
        for (i, n) in next.iter_mut().enumerate() {
            *n = (0..5).map(|j| e[i][j] * x[j]).sum();
        }
        x = next;
    }
    out
}

fn signals(r: &Response) -> [&[f64]; 3] {
    [&r.body_acceleration, &r.dynamic_tire_load, &r.suspension_travel]
}

/// Max over samples of |x - x_ref|, relative to each signal's peak |x_ref|; the worst signal.
fn worst_relative_gap(a: [&[f64]; 3], b: [&[f64]; 3]) -> f64 {
    let mut worst: f64 = 0.0;
    for (x, y) in a.iter().zip(b.iter()) {
        assert_eq!(x.len(), y.len());
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let gap = x.iter().zip(y.iter()).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        worst = worst.max(gap / peak);
    }
    worst
}

fn paper_run(inerter: Inerter, rtol: f64) -> Response {
    let mut sim = Simulation::paper(inerter);
    sim.tolerances = tolerances(rtol);
    simulate(&sim).expect("simulation runs")
}

/// The adaptive solver's run, also for a linear car (which `simulate` solves exactly).
fn adaptive_paper_run(inerter: Inerter, rtol: f64) -> Response {
    let mut sim = Simulation::paper(inerter);
    sim.tolerances = tolerances(rtol);
    simulate_with(&sim, Solver::Adaptive).expect("simulation runs")
}

#[test]
fn passive_quarter_car_matches_matrix_exponential() {
    for (inerter, b) in [
        (Inerter::None, 0.0),
        (Inerter::Passive { inertance: 0.0 }, 0.0),
        (Inerter::Passive { inertance: 6.0 }, 6.0),
        (Inerter::Passive { inertance: 50.0 }, 50.0),
    ] {
        let r = simulate(&Simulation::paper(inerter)).unwrap();
        let exact = exact_step_response(&Vehicle::TABLE3, b, 0.1, 1000.0, r.time.len());
        let gap = worst_relative_gap(signals(&r), [&exact[0], &exact[1], &exact[2]]);
        assert!(gap <= 1e-8, "{inerter:?}: worst relative gap {gap:e}");
        assert!(r.inertance.iter().all(|&x| x == b));
    }
}

/// Results converge as rtol tightens; each tightening by 100 shrinks the error by > 10.
#[test]
fn passive_results_converge_with_tolerance() {
    let exact = exact_step_response(&Vehicle::TABLE3, 6.0, 0.1, 1000.0, 5001);
    let mut previous = f64::INFINITY;
    for rtol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let r = adaptive_paper_run(Inerter::Passive { inertance: 6.0 }, rtol);
        let gap = worst_relative_gap(signals(&r), [&exact[0], &exact[1], &exact[2]]);
        assert!(gap < 100.0 * rtol, "rtol {rtol:e}: gap {gap:e}");
        assert!(gap < previous / 10.0, "rtol {rtol:e}: gap {gap:e} after {previous:e}");
        previous = gap;
    }
}

/// The exact discretisation (model::exact, which `simulate` runs for a linear car) is the
/// closed form above to rounding, whatever the tolerance asks.
#[test]
fn exact_discretisation_is_the_closed_form_step_response() {
    for b in [0.0, 6.0, 50.0] {
        let exact = exact_step_response(&Vehicle::TABLE3, b, 0.1, 1000.0, 5001);
        for rtol in [1e-5, 1e-9] {
            let r = paper_run(Inerter::Passive { inertance: b }, rtol);
            assert_eq!(r.stats.evaluations, 0, "b = {b}: the adaptive solver ran");
            let gap = worst_relative_gap(signals(&r), [&exact[0], &exact[1], &exact[2]]);
            assert!(gap < 1e-12, "b = {b}, rtol {rtol:e}: gap {gap:e}");
        }
    }
}

/// The variable inerter (Table 4, mode switches at the slider stop) converges to a very tight
/// reference geometrically, with the same switches found at every tolerance.
#[test]
fn variable_results_converge_with_tolerance() {
    let table4 = Inerter::variable(FlywheelDesign::TABLE4);
    let reference = paper_run(table4, 1e-13);
    // The flywheel passes its stop speed (163 rad/s) twice in the first 0.1 s: in and out twice.
    assert_eq!(reference.stats.switches, 4, "Table 4 enters and leaves its stop twice");
    let mut previous = f64::INFINITY;
    for rtol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let r = paper_run(table4, rtol);
        let gap = worst_relative_gap(signals(&r), signals(&reference));
        assert!(gap < 100.0 * rtol, "rtol {rtol:e}: gap {gap:e}");
        assert!(gap < previous / 10.0, "rtol {rtol:e}: gap {gap:e} after {previous:e}");
        assert_eq!(r.stats.switches, reference.stats.switches, "rtol {rtol:e}");
        previous = gap;
    }
}

/// Sliders that sit at their stop from (almost) the start make a passive inerter of the
/// flywheel's maximum inertance.
#[test]
fn variable_inerter_at_its_stop_is_a_passive_inerter() {
    // A spring so soft that the stop is reached below 1e-5 rad/s.
    let mut soft = FlywheelDesign::TABLE4;
    soft.spring_constant = 1e-12;
    assert!(soft.stop_speed() < 1e-5);
    // No travel at all: the slot just holds the slider (L = t/2), so b is constant.
    let mut no_travel = FlywheelDesign::TABLE4;
    no_travel.slot_length = no_travel.thickness / 2.0;
    for d in [soft, no_travel] {
        let b_max = d.inertance_range().1;
        let variable = paper_run(Inerter::variable(d), 1e-11);
        let passive = paper_run(Inerter::Passive { inertance: b_max }, 1e-11);
        // At t = 0 the flywheel is at rest, so the soft design's sliders sit at e = 0 and its
        // b is the minimum there; the body acceleration of that one sample differs. Compare
        // from the next sample on.
        let tail = |r: &Response| -> [Vec<f64>; 3] { signals(r).map(|x| x[1..].to_vec()) };
        let (v, p) = (tail(&variable), tail(&passive));
        let gap = worst_relative_gap([&v[0], &v[1], &v[2]], [&p[0], &p[1], &p[2]]);
        assert!(gap <= 1e-8, "{d:?}: gap {gap:e}");
        assert!(variable.inertance[1..].iter().all(|&b| b == b_max), "b below b_max after t = 0");
    }
}

// ---------------------------------------------------------------------------------------------
// Table 6 and energy
// ---------------------------------------------------------------------------------------------

/// Table 6: RMS body acceleration and RMS dynamic tyre load within 0.1 % of the paper for the
/// configurations with a constant inertance (5 s at 1 kHz).
#[test]
fn table6_rms_without_and_with_passive_inerter() {
    for (inerter, ba, dtl) in
        [(Inerter::None, 2.0046, 1178.81), (Inerter::Passive { inertance: 6.0 }, 1.9644, 1240.26)]
    {
        let r = simulate(&Simulation::paper(inerter)).unwrap();
        assert_eq!(r.time.len(), 5001);
        assert_rel(rms(&r.body_acceleration), ba, 1e-3, &format!("{inerter:?} RMS body acceleration"));
        assert_rel(rms(&r.dynamic_tire_load), dtl, 1e-3, &format!("{inerter:?} RMS dynamic tyre load"));
    }
}

/// Without damping, kinetic + spring + tyre + inerter (1/2 b v_rel^2) energy stays at its
/// initial 1/2 k_t h^2 (the road is fixed after t = 0).
#[test]
fn undamped_passive_quarter_car_conserves_energy() {
    let h = 0.1;
    for b in [0.0, 6.0, 50.0] {
        let vehicle = Vehicle { suspension_damping: 0.0, ..Vehicle::TABLE3 };
        let car =
            QuarterCar::new(vehicle, Inerter::Passive { inertance: b }, Road::step(h).track(5.0).unwrap());
        let e0 = 0.5 * vehicle.tire_stiffness * h * h;
        let times: Vec<f64> = (0..=500).map(|i| i as f64 / 100.0).collect();
        let mut worst: f64 = 0.0;
        ode::integrate(&car, 0.0, [0.0; 4], &times, &tolerances(1e-11), |_, y, _| {
            let v = &vehicle;
            let energy = 0.5 * v.sprung_mass * y[1] * y[1]
                + 0.5 * v.unsprung_mass * y[3] * y[3]
                + 0.5 * v.suspension_stiffness * (y[2] - y[0]).powi(2)
                + 0.5 * v.tire_stiffness * (h - y[2]).powi(2)
                + 0.5 * b * (y[3] - y[1]).powi(2);
            worst = worst.max(rel(energy, e0));
        })
        .unwrap();
        assert!(worst < 1e-8, "b = {b}: energy drift {worst:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// The ODE solver on problems with known solutions
// ---------------------------------------------------------------------------------------------

/// A smooth system without modes.
struct Smooth<F: Fn(f64, &[f64; 2]) -> [f64; 2]>(F);

impl<F: Fn(f64, &[f64; 2]) -> [f64; 2]> HybridSystem<2> for Smooth<F> {
    type Mode = ();
    fn mode(&self, _t: f64, _y: &[f64; 2]) {}
    fn derivative(&self, t: f64, y: &[f64; 2], _mode: ()) -> [f64; 2] {
        (self.0)(t, y)
    }
    fn switching(&self, _t: f64, _y: &[f64; 2], _mode: ()) -> f64 {
        1.0
    }
}

fn oscillator() -> Smooth<impl Fn(f64, &[f64; 2]) -> [f64; 2]> {
    Smooth(|_, y: &[f64; 2]| [y[1], -y[0]])
}

/// Solves y'' = -y, y(0) = 1, y'(0) = 0 at `times` with `method`; the worst error against
/// cos t, and stats.
fn oscillator_error_with(method: Method, times: &[f64], tol: &Tolerances) -> (f64, SolverStats) {
    let mut worst: f64 = 0.0;
    let stats = ode::integrate_with(method, &oscillator(), 0.0, [1.0, 0.0], times, tol, |t, y, _| {
        worst = worst.max((y[0] - t.cos()).abs()).max((y[1] + t.sin()).abs());
    })
    .unwrap();
    (worst, stats)
}

fn oscillator_error(times: &[f64], tol: &Tolerances) -> (f64, SolverStats) {
    oscillator_error_with(Method::DormandPrince54, times, tol)
}

/// Error follows the tolerance; step counts grow as tol^(-1/5) for the fifth-order pair and
/// as tol^(-1/8) for DOP853.
#[test]
fn harmonic_oscillator_error_follows_tolerance() {
    let times = [0.0, 20.0 * PI];
    // Tolerance 1e6 tighter -> 10^(6/5) = 15.8 times the steps (5th order), 10^(6/8) = 5.6 (8th).
    for (method, range) in [(Method::DormandPrince54, 10.0..25.0), (Method::DormandPrince853, 3.5..9.0)] {
        let mut steps = Vec::new();
        for rtol in [1e-5, 1e-7, 1e-9, 1e-11] {
            let (err, stats) = oscillator_error_with(method, &times, &tolerances(rtol));
            assert!(err < 100.0 * rtol && err > 1e-4 * rtol, "{method:?}, rtol {rtol:e}: error {err:e}");
            steps.push(stats.accepted as f64);
        }
        let ratio = steps[3] / steps[0];
        assert!(range.contains(&ratio), "{method:?}: step ratio {ratio} ({steps:?})");
    }
}

/// At rtol 1e-9 DOP853 needs far fewer evaluations than Dormand-Prince 5(4) on the oscillator,
/// and `integrate` picks it there (and the fifth-order pair at loose tolerances).
#[test]
fn dop853_is_chosen_at_tight_tolerances_and_needs_fewer_evaluations() {
    let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.02 * PI).collect();
    let (e5, s5) = oscillator_error_with(Method::DormandPrince54, &times, &tolerances(1e-9));
    let (e8, s8) = oscillator_error_with(Method::DormandPrince853, &times, &tolerances(1e-9));
    assert!(e5 < 1e-7 && e8 < 1e-7, "errors {e5:e}, {e8:e}");
    assert!(
        2 * s8.evaluations < s5.evaluations,
        "evaluations: DOP853 {}, DOPRI5 {}",
        s8.evaluations,
        s5.evaluations
    );
    assert_eq!(Method::for_tolerance(1e-9), Method::DormandPrince853);
    assert_eq!(Method::for_tolerance(1e-5), Method::DormandPrince54);
    let (_, chosen) = oscillator_error_with(Method::for_tolerance(1e-9), &times, &tolerances(1e-9));
    let auto =
        ode::integrate(&oscillator(), 0.0, [1.0, 0.0], &times, &tolerances(1e-9), |_, _, _| {}).unwrap();
    assert_eq!(auto, chosen);
}

/// DOP853's long steps must not pass a short excursion past the stop speed: with the Table 4
/// flywheel at 7,500 kg/m^3 the step meets the stop 8 times; DOP853 at rtol 1e-9 found 6 (RMS
/// body acceleration 0.3 % off) before it read the switching function inside its steps.
#[test]
fn dop853_finds_every_switch_of_a_long_step() {
    let mut flywheel = FlywheelDesign::TABLE4;
    flywheel.density = 7500.0;
    let run = |method, rtol: f64| {
        let mut sim = Simulation::paper(Inerter::variable(flywheel));
        sim.tolerances = Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 };
        simulate_with(&sim, Solver::Pair(method)).unwrap()
    };
    let reference = run(Method::DormandPrince54, 1e-13);
    let fast = run(Method::DormandPrince853, 1e-9);
    assert_eq!(reference.stats.switches, 8);
    assert_eq!(fast.stats.switches, reference.stats.switches);
    let gap = rel(rms(&fast.body_acceleration), rms(&reference.body_acceleration));
    assert!(gap < 1e-8, "RMS body acceleration {gap:e} off the reference");
}

/// DOP853 with steps forced to a fixed size: halving h divides the error by ~2^8 at step ends,
/// and its dense output (7th order) follows between them.
#[test]
fn dop853_fixed_step_error_shows_eighth_order() {
    let loose = |h: f64| Tolerances { rtol: 1e3, atol: 1e3, max_step: h };
    let between: Vec<f64> = (0..400).map(|i| (i as f64 * 0.0249 * 2f64.sqrt()).min(14.0)).collect();
    let mut previous: Option<(f64, f64)> = None;
    for h in [1.6f64, 0.8, 0.4] {
        let ends: Vec<f64> = (0..=(14.0 / h).round() as usize).map(|i| i as f64 * h).collect();
        let (at_ends, _) = oscillator_error_with(Method::DormandPrince853, &ends, &loose(h));
        let (dense, _) = oscillator_error_with(Method::DormandPrince853, &between, &loose(h));
        if let Some((e0, d0)) = previous {
            assert!((150.0..400.0).contains(&(e0 / at_ends)), "h {h}: step-end ratio {}", e0 / at_ends);
            assert!(d0 / dense > 64.0, "h {h}: dense ratio {}", d0 / dense);
        }
        previous = Some((at_ends, dense));
    }
}

/// With steps forced to a fixed size (loose tolerance, `max_step`), halving h divides the
/// error by ~2^5, at step ends and, through the dense output, between them.
#[test]
fn fixed_step_error_shows_fifth_order_also_between_steps() {
    let loose = |h: f64| Tolerances { rtol: 1e3, atol: 1e3, max_step: h };
    // Samples at irrational offsets, so almost none falls on a step end.
    let between: Vec<f64> = (0..400).map(|i| (i as f64 * 0.0249 * 2f64.sqrt()).min(14.0)).collect();
    let mut previous: Option<(f64, f64)> = None;
    for h in [0.2f64, 0.1, 0.05] {
        let ends: Vec<f64> = (0..=(14.0 / h).round() as usize).map(|i| i as f64 * h).collect();
        let (at_ends, _) = oscillator_error(&ends, &loose(h));
        let (dense, _) = oscillator_error(&between, &loose(h));
        if let Some((e0, d0)) = previous {
            assert!((24.0..40.0).contains(&(e0 / at_ends)), "h {h}: step-end ratio {}", e0 / at_ends);
            assert!(d0 / dense > 16.0, "h {h}: dense ratio {}", d0 / dense);
        }
        assert!(
            dense < 3.0 * at_ends.max(1e-15) + 1e-6 * h.powi(5),
            "h {h}: dense {dense:e}, ends {at_ends:e}"
        );
        previous = Some((at_ends, dense));
    }
}

/// Exponential decay, sampled densely at 1 kHz through the dense output.
#[test]
fn exponential_decay_with_dense_output() {
    let decay = Smooth(|_, y: &[f64; 2]| [-3.0 * y[0], -0.5 * y[1]]);
    let times: Vec<f64> = (0..=5000).map(|i| i as f64 / 1000.0).collect();
    for rtol in [1e-6, 1e-9, 1e-12] {
        let mut worst: f64 = 0.0;
        let mut count = 0;
        let stats = ode::integrate(&decay, 0.0, [1.0, 2.0], &times, &tolerances(rtol), |t, y, _| {
            let exact = [(-3.0 * t).exp(), 2.0 * (-0.5 * t).exp()];
            worst = worst.max((y[0] - exact[0]).abs()).max((y[1] - exact[1]).abs());
            count += 1;
        })
        .unwrap();
        assert_eq!(count, times.len());
        assert!(stats.accepted < 1000, "rtol {rtol:e}: {} steps", stats.accepted);
        assert!(worst < 100.0 * rtol, "rtol {rtol:e}: worst error {worst:e}");
    }
}

/// Every sample is delivered, the last one at exactly the end, for end times where
/// t + (t_end - t) rounds below t_end.
#[test]
fn integration_reaches_arbitrary_end_times() {
    let decay = Smooth(|_, y: &[f64; 2]| [-y[0], 0.0]);
    let mut t_end: f64 = 0.1;
    for _ in 0..1500 {
        t_end = t_end * 1.003 + 1e-4;
        let times = [0.0, 0.5 * t_end, t_end];
        let mut last = (0.0, 0.0);
        let mut count = 0;
        ode::integrate(&decay, 0.0, [1.0, 0.0], &times, &tolerances(1e-6), |t, y, _| {
            last = (t, y[0]);
            count += 1;
        })
        .unwrap_or_else(|e| panic!("t_end = {t_end:e}: {e}"));
        assert_eq!(count, 3);
        assert_eq!(last.0, t_end);
        assert!(rel(last.1, (-t_end).exp()) < 1e-4);
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Up,
    Down,
}

/// y' = f_up(y) until y reaches `top`, then y' = f_down(y).
struct Toggle<U: Fn(f64) -> f64, D: Fn(f64) -> f64> {
    top: f64,
    up: U,
    down: D,
}

impl<U: Fn(f64) -> f64, D: Fn(f64) -> f64> HybridSystem<1> for Toggle<U, D> {
    type Mode = Phase;
    fn mode(&self, _t: f64, y: &[f64; 1]) -> Phase {
        if y[0] < self.top {
            Phase::Up
        } else {
            Phase::Down
        }
    }
    fn derivative(&self, _t: f64, y: &[f64; 1], mode: Phase) -> [f64; 1] {
        match mode {
            Phase::Up => [(self.up)(y[0])],
            Phase::Down => [(self.down)(y[0])],
        }
    }
    fn switching(&self, _t: f64, y: &[f64; 1], mode: Phase) -> f64 {
        match mode {
            Phase::Up => y[0] - self.top,
            Phase::Down => 1.0,
        }
    }
}

/// Runs a toggle from y(0) = y0 and checks the mode either side of `t_switch` (within
/// `delta`) and the solution everywhere.
fn check_toggle<U: Fn(f64) -> f64, D: Fn(f64) -> f64>(
    system: &Toggle<U, D>,
    y0: f64,
    t_switch: f64,
    delta: f64,
    exact: impl Fn(f64) -> f64,
    tol: f64,
) {
    let mut times: Vec<f64> = (0..=300).map(|i| i as f64 / 100.0).collect();
    times.extend([t_switch - delta, t_switch + delta]);
    times.sort_by(f64::total_cmp);
    let mut seen = Vec::new();
    let stats = ode::integrate(system, 0.0, [y0], &times, &tolerances(1e-13), |t, y, mode| {
        seen.push((t, y[0], mode));
    })
    .unwrap();
    assert_eq!(stats.switches, 1);
    assert_eq!(seen.len(), times.len());
    for &(t, y, mode) in &seen {
        let expected = if t <= t_switch - delta {
            Phase::Up
        } else if t >= t_switch + delta {
            Phase::Down
        } else {
            mode
        };
        assert_eq!(mode, expected, "mode at t = {t}");
        assert!((y - exact(t)).abs() <= tol, "y({t}) = {y}, exact {}", exact(t));
    }
}

/// y' = 1 until y = 1, then y' = -1: the switch at t = 1 is located to 1e-12.
#[test]
fn hybrid_ramp_switches_at_known_time() {
    let ramp = Toggle { top: 1.0, up: |_| 1.0, down: |_| -1.0 };
    check_toggle(&ramp, 0.0, 1.0, 1e-12, |t| if t <= 1.0 { t } else { 2.0 - t }, 1e-12);
}

/// y' = y until y = 2 (t = ln 2), then y' = -y: the switch comes from the dense output of a
/// curved solution and is still located to ~1e-12.
#[test]
fn hybrid_exponential_switches_at_ln2() {
    let growth = Toggle { top: 2.0, up: |y| y, down: |y| -y };
    let exact = |t: f64| if t <= LN_2 { t.exp() } else { 2.0 * (LN_2 - t).exp() };
    check_toggle(&growth, 1.0, LN_2, 2e-12, exact, 1e-11);
}

/// A step limit that divides the span (1 ms over 5 s) must not leave a sliver of a last step
/// behind through rounding in t.
#[test]
fn max_step_dividing_the_span_reaches_the_end() {
    let mut sim = Simulation::paper(Inerter::Passive { inertance: 6.0 });
    for max_step in [1e-3, 0.1, 0.7] {
        sim.tolerances = Tolerances { max_step, ..Tolerances::default() };
        let r = simulate(&sim).unwrap_or_else(|e| panic!("max_step {max_step}: {e}"));
        let exact = exact_step_response(&Vehicle::TABLE3, 6.0, 0.1, 1000.0, r.time.len());
        let gap = worst_relative_gap(signals(&r), [&exact[0], &exact[1], &exact[2]]);
        assert!(gap <= 1e-8, "max_step {max_step}: gap {gap:e}");
    }
}
