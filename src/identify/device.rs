//! A device of elements in parallel whose force is not linear in its parameters, or that has
//! internal states: the paper's variable inerter, Dahl and Bouc-Wen friction, beside any of the
//! linear terms (inerter, damper, spring, Coulomb friction). Its force is computed under a
//! record's motion ([`Device::force`]) and fitted by non-linear least squares ([`fit_device`]);
//! the virtual rig ([`super::rig`]) makes its records with the same [`Device::force`].
//!
//! The elements' forces, each at displacement x, velocity v and acceleration a:
//! - a linear term θ φ(x, v, a) ([`Term`]);
//! - the variable inerter, F = (2π/p)² J(e) a with the sliders at Eq 7's balance, held to
//!   Eq 8's stop (the paper's quasi-static model, Eqs 2-8), or the momentum model's
//!   (b + ω db/dω) a; both are [`FlywheelInerter::force_terms`], the model's own home of them.
//!   The slider-dynamics model is not fitted (its sliders' states under a measured motion are
//!   ahead);
//! - Dahl friction (Dahl 1968, "A solid friction model", Aerospace Corp. TOR-0158; the form
//!   the Designs 2020 inerter study fits), its force F the state:
//!   dF/dx = σ (1 − (F/Fc) sgn v), exponent 1, so between reversals F tends to ±Fc over a
//!   displacement Fc/σ. Rate-independent, so it is integrated in x exactly:
//!   F ← s Fc + (F − s Fc) e^{−σ|Δx|/Fc} over a step Δx of sign s;
//! - Bouc-Wen hysteresis (Bouc 1967, Wen 1976), F = k z with
//!   dz/dt = A v − β |v| |z|^{n−1} z − γ v |z|^n, z in metres, β and γ in m⁻ⁿ. Also
//!   rate-independent: dz/dx = A − β sgn(Δx) |z|^{n−1} z − γ |z|^n, integrated by the classical
//!   Runge-Kutta scheme over each sample's Δx, in sub-steps short enough for its stability.
//!   (k, A, β, γ) scale together (z → λz leaves F alone with k/λ, λA, β/λ^{n−1}, γ/λ^{n−1}
//!   written the other way round), so one of k and A must be held: with both fitted the fit
//!   says they are not identifiable.
//!
//! A record is taken to be a periodic test in its steady state (the rig ran before recording):
//! each hysteretic state starts where one period of the record's own displacement, from rest,
//! leaves it. The error is the initial state's decay over that period (e^{−4σX/Fc} for Dahl at
//! amplitude X: nil for any friction that reaches its level within the stroke).

use super::fit::{solve, Term};
use super::nonlinear::{least_squares, NonlinearError, NonlinearFit};
use crate::model::quarter_car::SliderMode;
use crate::model::variable_inerter::{FlywheelInerter, VariableInerter};

/// A parameter of an element: held at a value, or the `i`-th fitted one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Slot {
    Held(f64),
    Free(usize),
}

impl Slot {
    pub fn at(&self, theta: &[f64]) -> f64 {
        match *self {
            Slot::Held(x) => x,
            Slot::Free(i) => theta[i],
        }
    }
}

/// One element of the parallel.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Part {
    Term {
        #[serde(serialize_with = "term_key")]
        term: Term,
        value: Slot,
    },
    /// The flywheel as given, and which of its parameters (by the strut language's names) are
    /// fitted.
    VariableInerter { inerter: VariableInerter, free: Vec<(String, usize)> },
    /// σ [N/m], Fc [N].
    Dahl { stiffness: Slot, force: Slot },
    /// k [N/m], A [-], β and γ [m⁻ⁿ], n [-].
    BoucWen { stiffness: Slot, a: Slot, beta: Slot, gamma: Slot, n: Slot },
}

fn term_key<S: serde::Serializer>(term: &Term, s: S) -> Result<S::Ok, S::Error> {
    match term {
        Term::Coulomb { smoothing } => s.serialize_str(&format!("coulomb/{smoothing:e}")),
        t => s.serialize_str(t.name()),
    }
}

/// A fitted parameter's metadata: its name and unit (labels, not in the key), its start and
/// bounds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Free {
    #[serde(skip)]
    pub name: String,
    #[serde(skip)]
    pub unit: &'static str,
    pub initial: Option<f64>,
    pub bounds: Option<(f64, f64)>,
}

/// A parallel of elements, its fitted parameters in the spec's order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Device {
    pub parts: Vec<Part>,
    pub free: Vec<Free>,
}

/// A record's motion: displacement, velocity, acceleration at each sample, and the samples in
/// one period of the drive.
#[derive(Debug, Clone, Copy)]
pub struct Motion<'a> {
    pub x: &'a [f64],
    pub v: &'a [f64],
    pub a: &'a [f64],
    pub period: usize,
}

/// Sub-steps of a Bouc-Wen step keep its Runge-Kutta rate × step under this.
const BOUC_WEN_STEP: f64 = 0.25;

impl Device {
    /// The device's force at every sample of `m` with the fitted parameters `theta`; an error
    /// where the elements cannot be formed (a flywheel the equations refuse, Fc ≤ 0).
    pub fn force(&self, theta: &[f64], m: &Motion<'_>) -> Result<Vec<f64>, String> {
        let n = m.x.len();
        let mut force = vec![0.0; n];
        for part in &self.parts {
            match part {
                Part::Term { term, value } => {
                    let value = value.at(theta);
                    for (i, f) in force.iter_mut().enumerate() {
                        *f += value * term.regressor(m.x[i], m.v[i], m.a[i]);
                    }
                }
                Part::VariableInerter { inerter, free } => {
                    let mut inerter = *inerter;
                    for (name, i) in free {
                        inerter.set(name, theta[*i])?;
                    }
                    inerter.check()?;
                    let flywheel = FlywheelInerter::new(inerter);
                    for (i, f) in force.iter_mut().enumerate() {
                        let mode: SliderMode = flywheel.mode(m.v[i], [0.0, 0.0]);
                        let (coefficient, rest) = flywheel.force_terms(m.v[i], [0.0, 0.0], mode);
                        *f += coefficient * m.a[i] + rest;
                    }
                }
                Part::Dahl { stiffness, force: level } => {
                    let (sigma, fc) = (stiffness.at(theta), level.at(theta));
                    if !(fc > 0.0 && sigma >= 0.0) {
                        return Err(format!(
                            "dahl: needs force > 0 N and stiffness >= 0 N/m, got {fc}, {sigma}"
                        ));
                    }
                    let step = |state: f64, dx: f64| {
                        let s = dx.signum() * fc;
                        if dx == 0.0 {
                            state
                        } else {
                            s + (state - s) * (-sigma * dx.abs() / fc).exp()
                        }
                    };
                    hysteresis(m, step, 1.0, &mut force);
                }
                Part::BoucWen { stiffness, a, beta, gamma, n: exponent } => {
                    let (k, a, beta, gamma, n) = (
                        stiffness.at(theta),
                        a.at(theta),
                        beta.at(theta),
                        gamma.at(theta),
                        exponent.at(theta),
                    );
                    if n.is_nan() || n < 1.0 {
                        return Err(format!("bouc_wen: needs n >= 1, got {n}"));
                    }
                    let step = |z: f64, dx: f64| {
                        let s = dx.signum();
                        let rate =
                            |z: f64| a - beta * s * z.abs().powf(n - 1.0) * z - gamma * z.abs().powf(n);
                        let stiffness = (beta.abs() + gamma.abs()) * n * z.abs().max(1e-12).powf(n - 1.0);
                        let substeps = ((stiffness * dx.abs() / BOUC_WEN_STEP).ceil() as usize).clamp(1, 64);
                        let h = dx / substeps as f64;
                        let mut z = z;
                        for _ in 0..substeps {
                            let k1 = rate(z);
                            let k2 = rate(z + 0.5 * h * k1);
                            let k3 = rate(z + 0.5 * h * k2);
                            let k4 = rate(z + h * k3);
                            z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                        }
                        z
                    };
                    hysteresis(m, step, k, &mut force);
                }
            }
        }
        if force.iter().any(|f| !f.is_finite()) {
            return Err("the force is not finite".into());
        }
        Ok(force)
    }

    /// Whether an element has states or is non-linear in its parameters (else the linear fit
    /// serves).
    pub fn is_linear(&self) -> bool {
        self.parts.iter().all(|p| matches!(p, Part::Term { .. }))
    }
}

/// Adds `gain` × a rate-independent state, stepped by `step(state, Δx)` along the displacement,
/// to `force`: started where one period of the record from rest leaves it (the module says why).
fn hysteresis(m: &Motion<'_>, step: impl Fn(f64, f64) -> f64, gain: f64, force: &mut [f64]) {
    let n = m.x.len();
    let period = m.period.clamp(1, n - 1);
    let mut state = 0.0;
    for i in 1..=period {
        state = step(state, m.x[i] - m.x[i - 1]);
    }
    force[0] += gain * state;
    for (i, f) in force.iter_mut().enumerate().skip(1) {
        state = step(state, m.x[i] - m.x[i - 1]);
        *f += gain * state;
    }
}

/// One record as a device fit sees it: its motion (velocity and acceleration as recorded or
/// derived), its measured force, and the samples fitted.
pub struct Fitted<'a> {
    pub motion: Motion<'a>,
    pub force: &'a [f64],
    pub from: usize,
    pub to: usize,
}

/// Fits `device`'s free parameters to `records`. Starts: each parameter's `initial`; else, for
/// a linear term, the linear least-squares fit of the force less the other elements at their
/// starts; for Dahl and Bouc-Wen friction the level F_h of the energy the records dissipate,
/// ∮F dx = 4 F_h X a cycle of a friction F_h (so F_h = ΣF Δx / Σ|Δx| over the records),
/// reached within a twentieth of the largest stroke X.
pub fn fit_device(device: &Device, records: &[Fitted<'_>]) -> Result<NonlinearFit, NonlinearError> {
    let p = device.free.len();
    let stroke = records.iter().flat_map(|r| r.motion.x).fold(0.0f64, |m, x| m.max(x.abs())).max(1e-9);
    let (mut work, mut travel) = (0.0, 0.0);
    for r in records {
        for i in r.from..r.to.saturating_sub(1) {
            let dx = r.motion.x[i + 1] - r.motion.x[i];
            work += 0.5 * (r.force[i] + r.force[i + 1]) * dx;
            travel += dx.abs();
        }
    }
    let peak_force = records.iter().flat_map(|r| r.force).fold(0.0f64, |m, f| m.max(f.abs()));
    // A device that dissipates nothing measurable still starts from a small friction.
    let level = if travel > 0.0 && work > 0.0 { work / travel } else { 1e-3 * peak_force.max(1.0) };
    let reach = stroke / 20.0;
    let mut theta: Vec<Option<f64>> = device.free.iter().map(|f| f.initial).collect();
    let mut default = |slot: &Slot, value: f64| {
        if let Slot::Free(i) = *slot {
            theta[i].get_or_insert(value);
        }
    };
    let mut linear = Vec::new();
    for part in &device.parts {
        match part {
            Part::Dahl { stiffness, force } => {
                default(force, level);
                default(stiffness, level / reach);
            }
            Part::BoucWen { stiffness, a, beta, gamma, n } => {
                // z reaches (A/(β + γ))^(1/n) = `reach` with A = 1, n = 1.
                default(a, 1.0);
                default(n, 1.0);
                default(stiffness, level / reach);
                default(beta, 0.5 / reach);
                default(gamma, 0.5 / reach);
            }
            Part::Term { term, value: Slot::Free(i) } => linear.push((*term, *i)),
            _ => {}
        }
    }
    let unset: Vec<(Term, usize)> = linear.into_iter().filter(|(_, i)| theta[*i].is_none()).collect();
    if !unset.is_empty() {
        // The other elements at their starts, these terms at zero.
        let mut at: Vec<f64> = theta.iter().map(|t| t.unwrap_or(0.0)).collect();
        for (_, i) in &unset {
            at[*i] = 0.0;
        }
        let mut rows = Vec::new();
        for (r, record) in records.iter().enumerate() {
            let others = device.force(&at, &record.motion).map_err(NonlinearError::Start)?;
            let m = &record.motion;
            for (i, other) in others.iter().enumerate().take(record.to).skip(record.from) {
                let phi = unset.iter().map(|(t, _)| t.regressor(m.x[i], m.v[i], m.a[i])).collect();
                rows.push((r, phi, record.force[i] - other));
            }
        }
        let solved = solve(&rows, &vec![1.0; records.len()], unset.len());
        for (k, (_, i)) in unset.iter().enumerate() {
            theta[*i] = Some(solved.theta[k]);
        }
    }
    let theta0: Vec<f64> = theta.into_iter().map(|t| t.unwrap_or(0.0)).collect();
    let scale: Vec<f64> = theta0.iter().map(|t| t.abs()).collect();
    let names = device.free.iter().map(|f| f.name.clone()).collect();
    let measured: Vec<&[f64]> = records.iter().map(|r| &r.force[r.from..r.to]).collect();
    let simulate = |theta: &[f64]| -> Option<Vec<Vec<f64>>> {
        records
            .iter()
            .map(|r| device.force(theta, &r.motion).ok().map(|f| f[r.from..r.to].to_vec()))
            .collect()
    };
    debug_assert_eq!(theta0.len(), p);
    least_squares(&measured, &simulate, theta0, scale, names)
}
