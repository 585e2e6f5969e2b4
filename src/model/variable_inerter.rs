//! The paper's variable inerter in three models of how its force follows from the flywheel.
//!
//! The ball-screw ties the flywheel's speed to the relative velocity v across the inerter,
//! omega = (2 pi / p) v, and turns its torque into a force, F = (2 pi / p) torque (Eq 2).
//!
//! - `quasi-static`, the paper's (Eqs 2-8): F = b(omega) dv/dt with b = (2 pi / p)^2 J and the
//!   sliders at the balance of Eq 7 at every instant.
//! - `momentum`: the same quasi-static sliders, but the torque is the rate of the flywheel's
//!   angular momentum: F = (2 pi / p) d(J omega)/dt = (2 pi / p)^2 d(J v)/dt = (b + v db/dv) dv/dt,
//!   since J changes as the flywheel speeds up (the paper's F = b a leaves out omega dJ/dt). With
//!   v db/dv = omega db/domega (`FlywheelDesign::inertance_rate`), the coefficient is never below
//!   b: e grows with |omega| below the stop and stays at the stop above it. The flywheel's check
//!   keeps b > 0 (J at rest > 0, Eq 3), so the mass matrix stays regular in every model.
//! - `slider-dynamics`: each slider a mass m on its spring k in its slot, with its own state
//!   (e, e'): m e'' = m (r_0 + e) omega^2 - k e - c_s e' (centripetal force against the spring of
//!   Eq 7, and a slider damping c_s [N s/m] that is zero unless the spec gives one). The flywheel
//!   with its sliders has angular momentum J(e) omega, so F = (2 pi / p)^2 (J(e) dv/dt + v dJ/de e').
//!   The n sliders are identical and start together at rest, so one state pair stands for all.
//!
//! The slot's inner end (e = 0) and the stop (e = e_max, Eq 8's L - t/2 or a stop inside the
//! slot, `FlywheelDesign::slider_travel`) are contacts, handled as located events of the solver
//! with a perfectly plastic impact: the slider's radial velocity is set to zero. At the stop it
//! stays while pressed against it (the contact force m (r_0 + e_max) omega^2 - k e_max >= 0,
//! i.e. omega at or above the stop speed, as in the quasi-static model) and leaves when that
//! force would have to pull. Events rather than a stiff contact spring: they are exact, cost a
//! few switches, and need no contact stiffness, which the paper does not give and which would
//! hold the explicit solver to steps of its contact period.
//! Restitution zero: the paper gives none, and "held at the stop" is the quasi-static model's own
//! picture. An impact keeps e and omega, so the angular momentum and the force on the car have no
//! jump of impulse; only the sliders' radial kinetic energy n m e'^2 / 2 is lost.

use super::flywheel::{FlywheelDesign, GeometryWarning, SpeedIndependent};
use std::f64::consts::PI;

/// Whether the sliders are free on their springs or held at the end of the slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SliderMode {
    Free,
    AtStop,
}

/// Which model of the variable inerter a simulation uses (the module says what each is).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VariableModel {
    /// F = b(omega) dv/dt, the paper's.
    #[default]
    QuasiStatic,
    /// F = (2 pi / p)^2 d(J v)/dt with quasi-static sliders: (b + v db/dv) dv/dt.
    Momentum,
    /// Sliders with their own mass, spring, damping and contacts.
    SliderDynamics,
}

impl VariableModel {
    pub const ALL: [VariableModel; 3] =
        [VariableModel::QuasiStatic, VariableModel::Momentum, VariableModel::SliderDynamics];

    /// The spec's word for the model.
    pub fn name(self) -> &'static str {
        match self {
            VariableModel::QuasiStatic => "quasi-static",
            VariableModel::Momentum => "momentum",
            VariableModel::SliderDynamics => "slider-dynamics",
        }
    }

    pub fn from_name(name: &str) -> Option<VariableModel> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    pub fn is_quasi_static(&self) -> bool {
        *self == VariableModel::QuasiStatic
    }

    /// States the model adds to the quarter car's four: e and e' of the sliders.
    pub fn slider_states(self) -> usize {
        if self == VariableModel::SliderDynamics {
            2
        } else {
            0
        }
    }
}

/// A variable inerter as an input: its flywheel, the model, and the sliders' damping. Its serde
/// form is `{"flywheel": {..}}` for the paper's model, so no cache key computed before the
/// models existed has moved; the other models add `model`, and slider dynamics its
/// `slider_damping` (an input of every such run, zero or not).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableInerter {
    pub flywheel: FlywheelDesign,
    #[serde(default)]
    pub model: VariableModel,
    /// c_s [N s/m] of each slider in its slot (`slider-dynamics` only).
    #[serde(default)]
    pub slider_damping: f64,
}

impl serde::Serialize for VariableInerter {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("flywheel", &self.flywheel)?;
        if !self.model.is_quasi_static() {
            m.serialize_entry("model", &self.model)?;
        }
        if self.model == VariableModel::SliderDynamics {
            m.serialize_entry(SLIDER_DAMPING, &self.slider_damping)?;
        }
        m.end()
    }
}

/// The input name of the sliders' damping, beside the flywheel's parameters.
pub const SLIDER_DAMPING: &str = "slider_damping";

impl VariableInerter {
    /// The paper's model of `flywheel`.
    pub fn paper(flywheel: FlywheelDesign) -> VariableInerter {
        VariableInerter { flywheel, model: VariableModel::QuasiStatic, slider_damping: 0.0 }
    }

    /// A flywheel parameter, or `slider_damping` in the slider-dynamics model.
    pub fn get(&self, name: &str) -> Option<f64> {
        if name == SLIDER_DAMPING {
            return (self.model == VariableModel::SliderDynamics).then_some(self.slider_damping);
        }
        self.flywheel.get(name)
    }

    pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
        if name == SLIDER_DAMPING && self.model == VariableModel::SliderDynamics {
            self.slider_damping = value;
            return Ok(());
        }
        self.flywheel.set(name, value).map_err(|e| e.to_string())
    }

    /// The flywheel's check (`FlywheelDesign::check`), and a damping only where it acts.
    pub fn check(&self) -> Result<Vec<GeometryWarning>, String> {
        let warnings = self.flywheel.check().map_err(|e| e.to_string())?;
        if !(self.slider_damping.is_finite() && self.slider_damping >= 0.0) {
            return Err(format!("{SLIDER_DAMPING} must be >= 0 N s/m, got {}", self.slider_damping));
        }
        if self.slider_damping != 0.0 && self.model != VariableModel::SliderDynamics {
            return Err(format!(
                "{SLIDER_DAMPING} acts only on sliders with their own dynamics (model: slider-dynamics), not in the {} model",
                self.model.name()
            ));
        }
        Ok(warnings)
    }
}

/// The variable inerter as the solver sees it, in any model: the parts that do not depend on
/// the state computed once. Quasi-static b(omega) is Eq 7 in the `Free` mode (continued
/// smoothly past the stop, capped far beyond it, so the solver's stages see a smooth function up
/// to the located switch), the stop's b in `AtStop`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlywheelInerter {
    design: FlywheelDesign,
    model: VariableModel,
    slider_damping: f64,
    /// 2 pi / p [rad/m]
    screw: f64,
    pub stop_speed: f64,
    /// Eq 7's and b(e)'s constants.
    constants: SpeedIndependent,
    max_inertance: f64,
    travel: f64,
}

impl FlywheelInerter {
    pub fn new(inerter: VariableInerter) -> FlywheelInerter {
        let flywheel = inerter.flywheel;
        FlywheelInerter {
            screw: 2.0 * PI / flywheel.pitch,
            stop_speed: flywheel.stop_speed(),
            constants: flywheel.speed_independent(flywheel.fixed_inertia()),
            max_inertance: flywheel.inertance_range().1,
            travel: flywheel.slider_travel(),
            design: flywheel,
            model: inerter.model,
            slider_damping: inerter.slider_damping,
        }
    }

    #[inline]
    pub fn model(&self) -> VariableModel {
        self.model
    }

    /// omega = (2 pi / p) |v| for a relative velocity v across the ball-screw.
    #[inline]
    pub fn speed(&self, relative_velocity: f64) -> f64 {
        self.screw * relative_velocity.abs()
    }

    /// Quasi-static b at flywheel speed `omega` in `mode`.
    #[inline]
    pub fn inertance(&self, omega: f64, mode: SliderMode) -> f64 {
        match mode {
            SliderMode::AtStop => self.max_inertance,
            SliderMode::Free => {
                let e = self.constants.free_slider_position(omega).min(self.cap());
                self.constants.inertance_at_position(e)
            }
        }
    }

    /// Where `Free` stops following Eq 7 past the stop (far beyond any located switch).
    #[inline]
    fn cap(&self) -> f64 {
        4.0 * self.travel
    }

    /// The momentum model's b + omega db/domega in `mode`: Eq 7's rate, continued as
    /// `inertance` is, in `Free`; the stop's b (whose rate is zero) in `AtStop`.
    pub fn momentum_inertance(&self, omega: f64, mode: SliderMode) -> f64 {
        match mode {
            SliderMode::AtStop => self.max_inertance,
            SliderMode::Free => {
                let free = self.constants.free_slider_position(omega);
                let (e, rate) = if free < self.cap() {
                    (free, self.design.free_slider_position_rate(omega))
                } else {
                    (self.cap(), 0.0)
                };
                self.constants.inertance_at_position(e) + omega * self.design.inertance_rate_with(e, rate)
            }
        }
    }

    /// b = (2 pi / p)^2 J(e) with the sliders at `e` (Eqs 2, 3, 6).
    #[inline]
    fn inertance_at_position(&self, e: f64) -> f64 {
        self.constants.inertance_at_position(e)
    }

    /// The force across the inerter as (coefficient of the relative acceleration, the rest):
    /// F = coefficient dv/dt + rest. The coefficient is the inerter's entry in the mass matrix.
    /// `slider` is [e, e'] (zeros in the models without slider states).
    #[inline]
    pub fn force_terms(&self, relative_velocity: f64, slider: [f64; 2], mode: SliderMode) -> (f64, f64) {
        let omega = self.speed(relative_velocity);
        match self.model {
            VariableModel::QuasiStatic => (self.inertance(omega, mode), 0.0),
            VariableModel::Momentum => (self.momentum_inertance(omega, mode), 0.0),
            VariableModel::SliderDynamics => {
                let [e, e_rate] = slider;
                let n = self.design.slot_count as f64;
                // (2 pi / p)^2 v dJ/dt with dJ/dt = n dJ_slider/de e'.
                let rest = self.screw
                    * self.screw
                    * relative_velocity
                    * n
                    * self.design.slider_inertia_rate(e)
                    * e_rate;
                (self.inertance_at_position(e), rest)
            }
        }
    }

    /// (2 pi / p)^2 J at the state: the flywheel's inertance, in every model what a response
    /// records as b(t) (in the momentum model the force's coefficient is larger).
    #[inline]
    pub fn inertance_of(&self, relative_velocity: f64, slider: [f64; 2], mode: SliderMode) -> f64 {
        match self.model {
            VariableModel::SliderDynamics => self.inertance_at_position(slider[0]),
            _ => self.inertance(self.speed(relative_velocity), mode),
        }
    }

    /// The mode of a state: at the stop from the stop speed on (quasi-static), or when the
    /// slider is on its stop and pressed against it (slider dynamics).
    #[inline]
    pub fn mode(&self, relative_velocity: f64, slider: [f64; 2]) -> SliderMode {
        let pressed = self.speed(relative_velocity) >= self.stop_speed;
        let on_stop = self.model != VariableModel::SliderDynamics || slider[0] >= self.travel;
        if pressed && on_stop {
            SliderMode::AtStop
        } else {
            SliderMode::Free
        }
    }

    /// Changes sign where the state leaves `mode`: a free slider reaching either end of its
    /// slot, or the speed crossing the stop speed.
    #[inline]
    pub fn switching(&self, relative_velocity: f64, slider: [f64; 2], mode: SliderMode) -> f64 {
        match (self.model, mode) {
            (VariableModel::SliderDynamics, SliderMode::Free) => slider[0] * (self.travel - slider[0]),
            _ => self.speed(relative_velocity) - self.stop_speed,
        }
    }

    /// d[e, e']/dt: the slider's equation of motion while free, at rest on the stop.
    #[inline]
    pub fn slider_rates(&self, relative_velocity: f64, slider: [f64; 2], mode: SliderMode) -> [f64; 2] {
        if self.model != VariableModel::SliderDynamics || mode == SliderMode::AtStop {
            return [0.0, 0.0];
        }
        let [e, e_rate] = slider;
        let omega = self.screw * relative_velocity;
        let d = &self.design;
        let spring = d.spring_constant * e + self.slider_damping * e_rate;
        [e_rate, (d.slider_rest_radius() + e) * omega * omega - spring / d.slider_mass()]
    }

    /// [e, e'] just after a free slider met an end of its slot: a plastic impact (the module
    /// says why), the slider put on the end with no radial velocity into it.
    pub fn impact(&self, slider: [f64; 2], mode: SliderMode) -> [f64; 2] {
        match (self.model, mode) {
            (VariableModel::SliderDynamics, SliderMode::Free) if slider[0] <= 0.0 => {
                [0.0, slider[1].max(0.0)]
            }
            (VariableModel::SliderDynamics, SliderMode::Free) if slider[0] >= self.travel => {
                [self.travel, slider[1].min(0.0)]
            }
            _ => slider,
        }
    }
}
