//! Backlash: a dead band in series with the device behind it (the free play between a drive's
//! rod or nut and its flywheel), the force through it simulated under a record's displacement.
//!
//! The driven terminal (displacement x) meets the node y of the device behind the play
//! through a contact of gap g. The deflection δ = x − y passes force only once it has closed
//! the gap: with the penetration p = |δ| − g,
//!
//!   F = sgn(δ) k_c p (1 + α ṗ)⁺  for p > 0,   F = 0 for |δ| ≤ g                    (1)
//!
//! (ṗ = sgn(δ) δ̇, (·)⁺ = max(·, 0): a contact pushes, never pulls). So the play's total travel
//! is 2g; k_c is the contact's (a screw's, a mount's) stiffness, the regularisation of a rigid
//! stop, which would pass an impulse at each closing; α [s/m] its damping in Hunt and
//! Crossley's form (1975, J. Appl. Mech. 42(2), n = 1), which loses energy at each impact
//! (a restitution below 1, falling with the impact's speed) and, unlike a damper in parallel
//! with the contact, passes no force the instant it closes: F is continuous in the state.
//! Without it (α = 0) an impact is elastic, and a stiff contact rattles across the play at
//! low drive frequencies instead of settling. The device behind the play is an inerter b with
//! an optional damper c and spring k from the node to the fixed terminal:
//! b ÿ + c ẏ + k y = F. The node's state (y, ẏ) is integrated by the classical Runge-Kutta
//! scheme at the sample interval h, x between samples by the cubic through its four nearest
//! samples (ẋ its derivative); the kinks of (1) within a step cost that step an error of
//! order h³ (no event location).
//!
//! The record is taken to be in its periodic steady state (the rig ran before recording): the
//! state at the first sample is the fixed point of the map over one drive period T = 1/f,
//! s ↦ P(s), found by Newton's method on P(s) − s with its Jacobian by differences (the
//! shooting method, Aprille & Trick 1972, Proc. IEEE 60(1)). Where the contact never closes
//! the node's rest position is not fixed by the drive (P − I singular along y): the
//! pseudo-inverse step keeps the start's, and no force passes. The damper c makes the steady
//! state the one the rig reaches; without it, a free oscillation at √(k_c/b) never decays and
//! a record may hold one this steady state has not.

/// The dead band's force law (1) [N] at deflection `delta` [m] and its rate `rate` [m/s].
pub fn contact_force(delta: f64, rate: f64, gap: f64, stiffness: f64, damping: f64) -> f64 {
    let penetration = delta.abs() - gap;
    if penetration <= 0.0 {
        return 0.0;
    }
    let side = delta.signum();
    side * stiffness * penetration * (1.0 + damping * side * rate).max(0.0)
}

/// A backlash and the device behind it, every value in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backlash {
    /// g [m]: half the play's total travel.
    pub gap: f64,
    /// k_c [N/m]
    pub contact: f64,
    /// α [s/m], the contact's Hunt-Crossley damping.
    pub contact_damping: f64,
    /// b [kg], c [N s/m], k [N/m] of the device behind the play.
    pub inertance: f64,
    pub damping: f64,
    pub stiffness: f64,
}

/// A record's displacement as the simulation reads it: samples `x` at interval `h` [s].
struct Drive<'a> {
    x: &'a [f64],
    h: f64,
}

impl Drive<'_> {
    /// ẋ at `theta` ∈ [0, 1] of the step from sample i, the derivative of [`Drive::cubic`]'s.
    fn rate(&self, i: usize, theta: f64) -> f64 {
        self.cubic(i, theta).1
    }

    /// x and ẋ at `theta` ∈ [0, 1] of the step from sample i: the cubic through samples i − 1
    /// to i + 2 (the quadratic through three at the record's ends) and its derivative.
    fn cubic(&self, i: usize, theta: f64) -> (f64, f64) {
        let x = self.x;
        let n = x.len();
        if n < 3 {
            let dx = x[(i + 1).min(n - 1)] - x[i];
            return (x[i] + theta * dx, dx / self.h);
        }
        // Lagrange weights at the nodes j0..j0+3 (or 3), t measured in steps from sample i.
        let (j0, count) = if i >= 1 && i + 2 < n {
            (i - 1, 4)
        } else if i + 2 < n {
            (i, 3)
        } else {
            (n - 3, 3)
        };
        let t = (i - j0) as f64 + theta;
        let (mut value, mut slope) = (0.0, 0.0);
        for a in 0..count {
            let others = || (0..count).filter(move |&b| b != a);
            let denominator: f64 = others().map(|b| a as f64 - b as f64).product();
            let w: f64 = others().map(|b| t - b as f64).product::<f64>() / denominator;
            // d/dt of the product: the sum over the factor left out.
            let dw: f64 = others()
                .map(|skip| others().filter(|&b| b != skip).map(|b| t - b as f64).product::<f64>())
                .sum::<f64>()
                / denominator;
            value += w * x[j0 + a];
            slope += dw * x[j0 + a];
        }
        (value, slope / self.h)
    }
}

impl Backlash {
    /// Checks the values a simulation needs (a negative damping, which a fit may try on its
    /// way, is simulated: the shooting finds its periodic orbit all the same).
    pub fn check(&self) -> Result<(), String> {
        let ok = self.gap >= 0.0
            && self.contact > 0.0
            && self.contact_damping >= 0.0
            && self.contact_damping.is_finite()
            && self.inertance > 0.0
            && self.gap.is_finite()
            && self.contact.is_finite()
            && self.inertance.is_finite()
            && self.damping.is_finite()
            && self.stiffness.is_finite();
        if ok {
            Ok(())
        } else {
            Err(format!(
                "backlash: needs gap >= 0 m, contact stiffness > 0 N/m, contact damping >= 0 s/m, an inerter > 0 kg and a finite damper behind it, got g = {}, k_c = {}, α = {}, b = {}, c = {}",
                self.gap, self.contact, self.contact_damping, self.inertance, self.damping
            ))
        }
    }

    /// The force through the play with the drive at (x, ẋ) and the node at (y, u).
    fn through(&self, (x, xd): (f64, f64), y: f64, u: f64) -> f64 {
        contact_force(x - y, xd - u, self.gap, self.contact, self.contact_damping)
    }

    /// The node's acceleration at state (y, u) under the drive at (x, ẋ).
    fn acceleration(&self, drive: (f64, f64), y: f64, u: f64) -> f64 {
        (self.through(drive, y, u) - self.damping * u - self.stiffness * y) / self.inertance
    }

    /// One Runge-Kutta step of length θh from sample i.
    fn step(&self, drive: &Drive<'_>, i: usize, theta: f64, (y, u): (f64, f64)) -> (f64, f64) {
        let h = theta * drive.h;
        let at = |t: f64| drive.cubic(i, t);
        let (x0, xm, x1) = (at(0.0), at(0.5 * theta), at(theta));
        let (k1y, k1u) = (u, self.acceleration(x0, y, u));
        let (k2y, k2u) = (u + 0.5 * h * k1u, self.acceleration(xm, y + 0.5 * h * k1y, u + 0.5 * h * k1u));
        let (k3y, k3u) = (u + 0.5 * h * k2u, self.acceleration(xm, y + 0.5 * h * k2y, u + 0.5 * h * k2u));
        let (k4y, k4u) = (u + h * k3u, self.acceleration(x1, y + h * k3y, u + h * k3u));
        (y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y), u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u))
    }

    /// The state one drive period `period` [s] after `s` at the first sample.
    fn period_map(&self, drive: &Drive<'_>, period: f64, s: (f64, f64)) -> (f64, f64) {
        let steps = period / drive.h;
        let whole = (steps.floor() as usize).min(drive.x.len() - 2);
        let mut s = s;
        for i in 0..whole {
            s = self.step(drive, i, 1.0, s);
        }
        let rest = steps - whole as f64;
        if rest > 1e-9 {
            s = self.step(drive, whole, rest, s);
        }
        s
    }

    /// The node's state at the first sample in the periodic steady state of a drive of
    /// `frequency` [Hz] (the module says how).
    fn steady_start(&self, drive: &Drive<'_>, frequency: f64) -> (f64, f64) {
        let period = 1.0 / frequency;
        let stroke = drive.x.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-9);
        let speed = stroke * 2.0 * std::f64::consts::PI * frequency;
        // From the drive's own position and speed at the first sample (the contact just closed).
        let u0 = drive.rate(0, 0.0);
        let mut s = (drive.x[0], u0);
        for _ in 0..30 {
            let p = self.period_map(drive, period, s);
            let g = (p.0 - s.0, p.1 - s.1);
            if g.0.abs() < 1e-13 * stroke && g.1.abs() < 1e-13 * speed {
                break;
            }
            let (dy, du) = (1e-7 * stroke, 1e-7 * speed);
            let py = self.period_map(drive, period, (s.0 + dy, s.1));
            let pu = self.period_map(drive, period, (s.0, s.1 + du));
            // J = dP/ds − I, columns scaled to the state's scales for the pseudo-inverse.
            let j = nalgebra::Matrix2::new(
                (py.0 - p.0) / dy - 1.0,
                (pu.0 - p.0) / du,
                (py.1 - p.1) / dy,
                (pu.1 - p.1) / du - 1.0,
            );
            let scale = nalgebra::Matrix2::new(stroke, 0.0, 0.0, speed);
            let js = j * scale;
            let Ok(inverse) = js.pseudo_inverse(1e-9 * js.norm().max(f64::MIN_POSITIVE)) else { break };
            let delta = scale * (inverse * nalgebra::Vector2::new(-g.0, -g.1));
            s = (s.0 + delta[0], s.1 + delta[1]);
        }
        s
    }

    /// The force through the play at every sample of displacement `x` (interval `h` [s]) in
    /// the periodic steady state of a drive of `frequency` [Hz].
    pub fn force(&self, x: &[f64], h: f64, frequency: f64) -> Result<Vec<f64>, String> {
        self.check()?;
        if x.len() < 2 || h.is_nan() || h <= 0.0 || frequency.is_nan() || frequency <= 0.0 {
            return Err("backlash: a record of two samples at least and a drive frequency are needed".into());
        }
        let drive = Drive { x, h };
        let mut s = self.steady_start(&drive, frequency);
        let mut force = Vec::with_capacity(x.len());
        force.push(self.through((x[0], drive.rate(0, 0.0)), s.0, s.1));
        for i in 0..x.len() - 1 {
            s = self.step(&drive, i, 1.0, s);
            force.push(self.through((x[i + 1], drive.rate(i, 1.0)), s.0, s.1));
        }
        if force.iter().any(|f| !f.is_finite()) {
            return Err("backlash: the force is not finite".into());
        }
        Ok(force)
    }
}
