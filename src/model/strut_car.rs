//! The quarter car with a strut (model::strut) in the time domain.
//!
//! The strut's linear part is the realisation of model::linear (`F = e v' + d v + c.x`,
//! `x' = A x + b v`: one state per independent spring deflection and inerter velocity of its
//! massless internal nodes), so any linear network simulates exactly what its frequency
//! response describes. The variable inerter (one per strut) may sit
//! - straight across the masses, in parallel with the rest: its b(omega) adds to the mass
//!   matrix, omega from the relative velocity of the masses, as in Eqs 9-10; or
//! - in series with a damper c, that branch in parallel with the rest: the node between them
//!   carries the inerter's relative velocity u as a state, u' = (c (v - u) - rest) / b, and the
//!   branch's force is c (v - u), with the inerter's force b u' + rest in its model
//!   (model::variable_inerter; the paper's quasi-static F = b(omega) u' has no rest).
//!
//! Elsewhere in a network it is refused, with the reason. State:
//! `[z_s, z_s', z_u, z_u', x.., u, e, e']` (u in series only, the sliders' e and e' only when they
//! have their own dynamics), padded with zeros to the solver's fixed size.

use super::linear::{LinearError, StrutRealisation};
use super::ode::HybridSystem;
use super::road::Track;
use super::strut::{Element, Strut, StrutError};
use super::variable_inerter::{FlywheelInerter, SliderMode};
use super::vehicle::{two_masses, Signals, Vehicle};

/// The solver's state size for struts: 4 for the masses, the rest for the strut.
pub const STATES: usize = 16;

/// Where the strut's variable inerter sits.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Variable {
    None,
    /// Across the masses.
    Parallel(FlywheelInerter),
    /// In series with a damper of this c; the state index of u.
    Series {
        inerter: FlywheelInerter,
        damping: f64,
        state: usize,
    },
}

/// What drives the tyre: z_g(t) [m] and where it has kinks (a road's `Track`, or any function
/// of time, which has none).
pub trait Ground {
    fn displacement(&self, t: f64) -> f64;
    fn next_kink(&self, _t: f64) -> f64 {
        f64::INFINITY
    }
}

impl Ground for Track {
    fn displacement(&self, t: f64) -> f64 {
        Track::displacement(self, t)
    }
    fn next_kink(&self, t: f64) -> f64 {
        Track::next_kink(self, t)
    }
}

impl<F: Fn(f64) -> f64> Ground for F {
    fn displacement(&self, t: f64) -> f64 {
        self(t)
    }
}

/// The quarter car with a strut, driven by `road`.
pub struct StrutCar<R: Ground> {
    vehicle: Vehicle,
    road: R,
    /// Row-major A, b, c of the linear part, and its d, e.
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: f64,
    e: f64,
    variable: Variable,
    /// The state index of the sliders' e (e' after it), when they have their own dynamics.
    sliders: usize,
}

/// The variable inerter of a strut and where it sits.
type PlacedInerter = (FlywheelInerterPlace, FlywheelInerter);

/// Splits a strut into its linear part and at most one variable inerter (placed as the module
/// says).
fn split(strut: &Strut) -> Result<(Option<Strut>, Option<PlacedInerter>), LinearError> {
    let branches: Vec<&Strut> = match &strut.element {
        Element::Parallel(c) => c.iter().collect(),
        _ => vec![strut],
    };
    let mut linear = Vec::new();
    let mut variable = None;
    let refuse = || {
        LinearError::Strut(StrutError::Invalid(
            "a variable inerter is simulated across the masses (in parallel with the rest) or in series with one damper; \
             other places, and more than one, are not supported"
                .into(),
        ))
    };
    for branch in branches {
        if !branch.has_variable_inerter() {
            linear.push(branch.clone());
            continue;
        }
        if variable.is_some() {
            return Err(refuse());
        }
        variable = Some(match &branch.element {
            Element::VariableInerter(v) => (FlywheelInerterPlace::Parallel, FlywheelInerter::new(*v)),
            Element::Series(pair) if pair.len() == 2 => match (&pair[0].element, &pair[1].element) {
                (Element::Damper(c), Element::VariableInerter(v))
                | (Element::VariableInerter(v), Element::Damper(c))
                    if *c > 0.0 =>
                {
                    (FlywheelInerterPlace::Series(*c), FlywheelInerter::new(*v))
                }
                _ => return Err(refuse()),
            },
            _ => return Err(refuse()),
        });
    }
    let linear = (!linear.is_empty()).then(|| Strut::new(Element::Parallel(linear)));
    Ok((linear, variable))
}

impl Variable {
    fn flywheel(&self) -> Option<&FlywheelInerter> {
        match self {
            Variable::None => None,
            Variable::Parallel(f) | Variable::Series { inerter: f, .. } => Some(f),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum FlywheelInerterPlace {
    Parallel,
    Series(f64),
}

/// Whether the time model can simulate `strut` (where its variable inerter sits, its size).
pub fn supported(strut: &Strut) -> Result<(), LinearError> {
    StrutCar::new(Vehicle::TABLE3, strut, |_| 0.0).map(|_| ())
}

impl<R: Ground> StrutCar<R> {
    /// The car with `strut`; the vehicle's spring and damper are not used.
    pub fn new(vehicle: Vehicle, strut: &Strut, road: R) -> Result<StrutCar<R>, LinearError> {
        vehicle.check().map_err(LinearError::Vehicle)?;
        strut.check()?;
        let (linear, variable) = split(strut)?;
        // The variable inerter's branch has no static stiffness, so the linear part has all of
        // the strut's (checked above) and realises as any linear strut does.
        let realisation = linear.as_ref().map(StrutRealisation::of).transpose()?;
        let (a, b, c, d, e) = match realisation {
            Some(r) => {
                let m = r.states();
                let a = (0..m * m).map(|k| r.a[(k / m, k % m)]).collect();
                (a, r.b.iter().copied().collect(), r.c.iter().copied().collect(), r.d, r.e)
            }
            None => (Vec::new(), Vec::new(), Vec::new(), 0.0, 0.0),
        };
        let m = b.len();
        let variable = match variable {
            None => Variable::None,
            Some((FlywheelInerterPlace::Parallel, f)) => Variable::Parallel(f),
            Some((FlywheelInerterPlace::Series(damping), f)) => {
                Variable::Series { inerter: f, damping, state: 4 + m }
            }
        };
        let sliders = 4 + m + usize::from(matches!(variable, Variable::Series { .. }));
        let used = sliders + variable.flywheel().map_or(0, |f| f.model().slider_states());
        if used > STATES {
            return Err(LinearError::TooLarge(used - 4));
        }
        Ok(StrutCar { vehicle, road, a, b, c, d, e, variable, sliders })
    }

    fn states(&self) -> usize {
        self.b.len()
    }

    /// What drives the tyre.
    pub fn road(&self) -> &R {
        &self.road
    }

    /// The relative velocity across the variable inerter (0 without one).
    fn inerter_velocity(&self, y: &[f64; STATES]) -> f64 {
        match self.variable {
            Variable::None => 0.0,
            Variable::Parallel(_) => y[3] - y[1],
            Variable::Series { state, .. } => y[state],
        }
    }

    /// [e, e'] of the variable inerter's sliders (zeros unless they have their own dynamics).
    fn slider(&self, y: &[f64; STATES]) -> [f64; 2] {
        match self.variable.flywheel() {
            Some(f) if f.model().slider_states() > 0 => [y[self.sliders], y[self.sliders + 1]],
            _ => [0.0, 0.0],
        }
    }

    /// The variable inerter's flywheel speed omega [rad/s] (0 without one).
    pub fn flywheel_speed(&self, y: &[f64; STATES]) -> f64 {
        self.variable.flywheel().map_or(0.0, |f| f.speed(self.inerter_velocity(y)))
    }

    /// The variable inerter's b in `mode`, or the inertance straight across the masses.
    pub fn inertance(&self, y: &[f64; STATES], mode: SliderMode) -> f64 {
        match self.variable.flywheel() {
            None => self.e,
            Some(f) => f.inertance_of(self.inerter_velocity(y), self.slider(y), mode),
        }
    }

    /// The variable inerter's force as (coefficient of its relative acceleration, the rest).
    fn inerter_force_terms(&self, y: &[f64; STATES], mode: SliderMode) -> (f64, f64) {
        match self.variable.flywheel() {
            None => (0.0, 0.0),
            Some(f) => f.force_terms(self.inerter_velocity(y), self.slider(y), mode),
        }
    }

    /// The strut's force on the sprung mass, without the part proportional to acceleration.
    fn force(&self, y: &[f64; STATES]) -> f64 {
        let v = y[3] - y[1];
        let mut f = self.d * v + (0..self.states()).map(|i| self.c[i] * y[4 + i]).sum::<f64>();
        if let Variable::Series { damping, state, .. } = self.variable {
            f += damping * (v - y[state]);
        }
        f
    }

    /// (z_s'', z_u'') from the mass matrix [[m_s + e, -e], [-e, m_u + e]] (Eqs 9-10's form).
    pub fn accelerations(&self, t: f64, y: &[f64; STATES], mode: SliderMode) -> (f64, f64) {
        let (e, suspension) = match self.variable {
            Variable::Parallel(_) => {
                let (b, rest) = self.inerter_force_terms(y, mode);
                (self.e + b, self.force(y) + rest)
            }
            _ => (self.e, self.force(y)),
        };
        two_masses(&self.vehicle, e, suspension, self.dynamic_tire_load(t, y))
    }

    pub fn dynamic_tire_load(&self, t: f64, y: &[f64; STATES]) -> f64 {
        self.vehicle.tire_stiffness * (self.road.displacement(t) - y[2])
    }
}

impl<R: Ground> Signals<STATES> for StrutCar<R> {
    fn signals(&self, t: f64, y: &[f64; STATES], mode: SliderMode) -> [f64; 5] {
        let body = self.accelerations(t, y, mode).0;
        [body, self.dynamic_tire_load(t, y), y[0] - y[2], self.inertance(y, mode), self.flywheel_speed(y)]
    }
}

impl<R: Ground> HybridSystem<STATES> for StrutCar<R> {
    type Mode = SliderMode;

    fn mode(&self, _t: f64, y: &[f64; STATES]) -> SliderMode {
        match self.variable.flywheel() {
            Some(f) => f.mode(self.inerter_velocity(y), self.slider(y)),
            None => SliderMode::Free,
        }
    }

    fn derivative(&self, t: f64, y: &[f64; STATES], mode: SliderMode) -> [f64; STATES] {
        let (body, wheel) = self.accelerations(t, y, mode);
        let mut dy = [0.0; STATES];
        dy[0] = y[1];
        dy[1] = body;
        dy[2] = y[3];
        dy[3] = wheel;
        let v = y[3] - y[1];
        let m = self.states();
        for i in 0..m {
            let row = &self.a[i * m..(i + 1) * m];
            dy[4 + i] = self.b[i] * v + (0..m).map(|j| row[j] * y[4 + j]).sum::<f64>();
        }
        if let Variable::Series { damping, state, .. } = self.variable {
            let (b, rest) = self.inerter_force_terms(y, mode);
            dy[state] = (damping * (v - y[state]) - rest) / b;
        }
        if let Some(f) = self.variable.flywheel().filter(|f| f.model().slider_states() > 0) {
            let rates = f.slider_rates(self.inerter_velocity(y), self.slider(y), mode);
            dy[self.sliders..self.sliders + 2].copy_from_slice(&rates);
        }
        dy
    }

    fn next_kink(&self, t: f64) -> f64 {
        self.road.next_kink(t)
    }

    fn switching(&self, _t: f64, y: &[f64; STATES], mode: SliderMode) -> f64 {
        match self.variable.flywheel() {
            None => 1.0,
            Some(f) => f.switching(self.inerter_velocity(y), self.slider(y), mode),
        }
    }

    fn reset(&self, _t: f64, y: &[f64; STATES], mode: SliderMode) -> [f64; STATES] {
        let mut out = *y;
        if let Some(f) = self.variable.flywheel().filter(|f| f.model().slider_states() > 0) {
            let after = f.impact(self.slider(y), mode);
            out[self.sliders..self.sliders + 2].copy_from_slice(&after);
        }
        out
    }
}
