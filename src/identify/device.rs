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

use super::fit::{chi_square_95, solve, Term};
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
    /// A dead band in series with an inerter, a damper and a spring ([`super::backlash`]):
    /// gap g [m], contact stiffness k_c [N/m] and damping α [s/m], then b [kg], c [N s/m],
    /// k [N/m] behind it.
    Backlash {
        gap: Slot,
        contact: Slot,
        contact_damping: Slot,
        inertance: Slot,
        damping: Slot,
        stiffness: Slot,
    },
}

fn term_key<S: serde::Serializer>(term: &Term, s: S) -> Result<S::Ok, S::Error> {
    match term {
        Term::Coulomb { smoothing } => s.serialize_str(&format!("coulomb/{smoothing:e}")),
        t => s.serialize_str(t.name()),
    }
}

impl Part {
    /// Each of the element's values with what it is (`inertance`, `damping`, `stiffness`,
    /// `coulomb` for a linear term; `dahl.force`, `bouc_wen.beta`, `variable_inerter.<key>`,
    /// `backlash.gap`, `backlash.contact`, `backlash.inertance` ... otherwise): what a value of
    /// one device is matched by in another (a fitted model's and the device a rig's records
    /// were made with).
    pub fn roles(&self) -> Vec<(String, Slot)> {
        let named = |prefix: &str, slots: &[(&str, Slot)]| -> Vec<(String, Slot)> {
            slots.iter().map(|(k, s)| (format!("{prefix}.{k}"), *s)).collect()
        };
        match self {
            Part::Term { term, value } => vec![(term.name().to_string(), *value)],
            Part::VariableInerter { inerter, free } => crate::model::flywheel::FlywheelDesign::PARAMETERS
                .iter()
                .filter_map(|key| {
                    let slot = match free.iter().find(|(name, _)| name == key) {
                        Some((_, i)) => Slot::Free(*i),
                        None => Slot::Held(inerter.get(key)?),
                    };
                    Some((format!("variable_inerter.{key}"), slot))
                })
                .collect(),
            Part::Dahl { stiffness, force } => named("dahl", &[("stiffness", *stiffness), ("force", *force)]),
            Part::BoucWen { stiffness, a, beta, gamma, n } => named(
                "bouc_wen",
                &[("stiffness", *stiffness), ("a", *a), ("beta", *beta), ("gamma", *gamma), ("n", *n)],
            ),
            Part::Backlash { gap, contact, contact_damping, inertance, damping, stiffness } => named(
                "backlash",
                &[
                    ("gap", *gap),
                    ("contact", *contact),
                    ("contact_damping", *contact_damping),
                    ("inertance", *inertance),
                    ("damping", *damping),
                    ("stiffness", *stiffness),
                ],
            ),
        }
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

/// A record's motion: displacement, velocity, acceleration at each sample, the samples in
/// one period of the drive, the sample interval [s] and the drive frequency [Hz].
#[derive(Debug, Clone, Copy)]
pub struct Motion<'a> {
    pub x: &'a [f64],
    pub v: &'a [f64],
    pub a: &'a [f64],
    pub period: usize,
    pub interval: f64,
    pub frequency: f64,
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
                Part::Backlash { gap, contact, contact_damping, inertance, damping, stiffness } => {
                    let backlash = super::backlash::Backlash {
                        gap: gap.at(theta),
                        contact: contact.at(theta),
                        contact_damping: contact_damping.at(theta),
                        inertance: inertance.at(theta),
                        damping: damping.at(theta),
                        stiffness: stiffness.at(theta),
                    };
                    let through = backlash.force(m.x, m.interval, m.frequency)?;
                    for (f, b) in force.iter_mut().zip(through) {
                        *f += b;
                    }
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

/// The starts of a backlash's gap, as fractions of the smallest stroke (the second is the
/// one the other starts are formed at).
pub const GAP_STARTS: [f64; 3] = [0.08, 0.25, 0.5];

/// Fits `device`'s free parameters to `records`. Starts: each parameter's `initial`; else, for
/// a linear term, the linear least-squares fit of the force less the other elements at their
/// starts; for Dahl and Bouc-Wen friction the level F_h of the energy the records dissipate,
/// ∮F dx = 4 F_h X a cycle of a friction F_h (so F_h = ΣF Δx / Σ|Δx| over the records),
/// reached within a twentieth of the largest stroke X; for a backlash, its gap a quarter of
/// the smallest stroke (and, without an `initial`, from 0.08 and 0.5 of it: three fits, the
/// best kept), the device behind it fitted as if in parallel, its contact stiffness
/// 10 b ω² at the highest drive frequency, its contact damping 10/v at the records' peak
/// speed v (an impact at a tenth of that speed doubles the contact's force: well damped). A
/// backlash the records cannot tell from none (its force taken out raises the cost by less
/// than χ²'s 95 % quantile; a gap the strokes never close passes no force at all) has its
/// values, and those of the device behind it, said to be not identifiable.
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
    let mut contacts = Vec::new();
    for part in &device.parts {
        match part {
            Part::Backlash { gap, contact, contact_damping, inertance, damping, stiffness } => {
                // The play a quarter of the smallest stroke; the device behind it as if in
                // parallel (the start's linear fit below); the contact stiff against it, its
                // impacts well damped (the start's landscape is smoother there than among bounces).
                let smallest = records
                    .iter()
                    .map(|r| r.motion.x.iter().fold(0.0f64, |m, x| m.max(x.abs())))
                    .fold(f64::INFINITY, f64::min);
                default(gap, 0.25 * smallest);
                let speed = records
                    .iter()
                    .map(|r| r.motion.v.iter().fold(0.0f64, |m, v| m.max(v.abs())))
                    .fold(0.0f64, f64::max)
                    .max(1e-9);
                default(contact_damping, 10.0 / speed);
                for (slot, term) in
                    [(inertance, Term::Inertance), (damping, Term::Damping), (stiffness, Term::Stiffness)]
                {
                    if let Slot::Free(i) = *slot {
                        linear.push((term, i));
                    }
                }
                contacts.push((*contact, *inertance));
            }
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
    // For the start, a backlash is its device behind the play in parallel (no gap, a rigid
    // contact): its terms are then fitted with the others at once.
    let start = Device {
        parts: device
            .parts
            .iter()
            .flat_map(|p| match p {
                Part::Backlash { inertance, damping, stiffness, .. } => vec![
                    Part::Term { term: Term::Inertance, value: *inertance },
                    Part::Term { term: Term::Damping, value: *damping },
                    Part::Term { term: Term::Stiffness, value: *stiffness },
                ],
                other => vec![other.clone()],
            })
            .collect(),
        free: device.free.clone(),
    };
    if !unset.is_empty() {
        // The other elements at their starts, these terms at zero.
        let mut at: Vec<f64> = theta.iter().map(|t| t.unwrap_or(0.0)).collect();
        for (_, i) in &unset {
            at[*i] = 0.0;
        }
        let mut rows = Vec::new();
        for (r, record) in records.iter().enumerate() {
            let others = start.force(&at, &record.motion).map_err(NonlinearError::Start)?;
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
    // A contact stiff against the device behind it: its natural frequency √(k_c/b) three times
    // the highest drive's (10 b ω²), b at its start (a start ≤ 0, records that show no
    // inertance, taken as the peak force over the largest stroke's acceleration).
    let top = records.iter().map(|r| r.motion.frequency).fold(0.0f64, f64::max);
    let w2 = (2.0 * std::f64::consts::PI * top).powi(2);
    for (contact, inertance) in contacts {
        let floor = 1e-3 * peak_force.max(1.0) / (stroke * w2);
        let b = match inertance {
            Slot::Held(b) => b,
            Slot::Free(i) => {
                let b = theta[i].unwrap_or(0.0);
                let b = if b > floor { b } else { floor };
                theta[i] = Some(b);
                b
            }
        };
        if let Slot::Free(i) = contact {
            theta[i].get_or_insert(10.0 * b * w2);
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
    // A backlash's gap without an `initial`: several starts (the impacts' timing makes the
    // cost multimodal in the gap), the fit of least residual kept, the others counted.
    let gaps: Vec<usize> = device
        .parts
        .iter()
        .filter_map(|p| match p {
            Part::Backlash { gap: Slot::Free(i), .. } if device.free[*i].initial.is_none() => Some(*i),
            _ => None,
        })
        .collect();
    let mut fit = if gaps.is_empty() {
        least_squares(&measured, &simulate, theta0, scale, names)?
    } else {
        let mut best: Option<NonlinearFit> = None;
        let mut ends = Vec::new();
        let mut last_error = None;
        for fraction in GAP_STARTS {
            let mut theta = theta0.clone();
            for &i in &gaps {
                theta[i] = theta0[i] * fraction / GAP_STARTS[1];
            }
            match least_squares(&measured, &simulate, theta, scale.clone(), names.clone()) {
                Ok(fit) => {
                    let cost = |f: &NonlinearFit| -> f64 {
                        f.residual_rms.iter().zip(&measured).map(|(r, m)| r * r * m.len() as f64).sum()
                    };
                    ends.push((cost(&fit), fit.estimates.iter().map(|e| e.estimate).collect::<Vec<_>>()));
                    if best.as_ref().is_none_or(|b| cost(&fit) < cost(b)) {
                        best = Some(fit);
                    }
                }
                Err(e) => last_error = Some(e),
            }
        }
        let Some(mut best) = best else {
            return Err(last_error.expect("a start was made"));
        };
        // Agreed: the same gaps to 0.1 % and a cost within 0.1 % of the best.
        let (low, at) = ends.iter().fold((f64::INFINITY, Vec::new()), |(c, t), (cost, theta)| {
            if *cost < c {
                (*cost, theta.clone())
            } else {
                (c, t)
            }
        });
        let agreed = ends
            .iter()
            .filter(|(cost, theta)| {
                *cost <= low * 1.001 && gaps.iter().all(|&i| (theta[i] - at[i]).abs() <= 1e-3 * at[i].abs())
            })
            .count();
        best.starts = (GAP_STARTS.len(), agreed);
        best
    };
    // A backlash the records cannot tell from none: with its force taken out (the rest as
    // fitted) the cost, in units of each record's residual variance, rises by less than the
    // 95 % quantile of χ² on its fitted values' count. Refitting the rest could only lower
    // that rise, so a play this test keeps is at least this weak; a play that passes nothing
    // at all (a gap the strokes never close) is its limit.
    let theta: Vec<f64> = fit.estimates.iter().map(|e| e.estimate).collect();
    let simulated = simulate(&theta)
        .ok_or_else(|| NonlinearError::NotConverged("the force is not finite at the optimum".into()))?;
    for part in &device.parts {
        let Part::Backlash { gap, contact, contact_damping, inertance, damping, stiffness } = part else {
            continue;
        };
        let slots = [gap, contact, contact_damping, inertance, damping, stiffness];
        let fitted = slots.iter().filter(|s| matches!(s, Slot::Free(_))).count();
        let alone = Device { parts: vec![part.clone()], free: device.free.clone() };
        let mut rise = 0.0;
        for ((r, s), rms) in records.iter().zip(&simulated).zip(&fit.residual_rms) {
            let play = alone.force(&theta, &r.motion).map_err(NonlinearError::NotConverged)?;
            let variance = (rms * rms).max(f64::MIN_POSITIVE);
            rise += (r.from..r.to)
                .zip(s)
                .map(|(i, s)| {
                    let e = r.force[i] - s;
                    ((e + play[i]).powi(2) - e * e) / variance
                })
                .sum::<f64>();
        }
        if rise < chi_square_95(fitted as f64) {
            for slot in slots {
                if let Slot::Free(i) = *slot {
                    let e = &mut fit.estimates[i];
                    (e.std_error, e.ci95, e.inflation) = (None, None, f64::INFINITY);
                }
            }
        }
    }
    Ok(fit)
}
