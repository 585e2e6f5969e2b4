//! The quarter car's parts that its two realisations share (the car with an inerter beside
//! its spring and damper, `quarter_car`, and the car with a strut network, `strut_car`), and
//! that the linear model reads: the vehicle's parameters (Table 3), the inerter beside the
//! spring and damper, the two masses' equations of motion (Eqs 9-10) and the signals a car
//! gives at a sample.

use super::flywheel::FlywheelDesign;
use super::ode::HybridSystem;
use super::variable_inerter::{SliderMode, VariableInerter};

/// Quarter-vehicle parameters (Table 3), SI units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// m_s [kg]
    pub sprung_mass: f64,
    /// m_u [kg]
    pub unsprung_mass: f64,
    /// k [N/m]
    pub suspension_stiffness: f64,
    /// c [N s/m]
    pub suspension_damping: f64,
    /// k_t [N/m]
    pub tire_stiffness: f64,
}

impl Vehicle {
    /// Table 3: a passenger car (after Soong [5]).
    pub const TABLE3: Vehicle = Vehicle {
        sprung_mass: 317.5,
        unsprung_mass: 45.4,
        suspension_stiffness: 22000.0,
        suspension_damping: 1500.0,
        tire_stiffness: 192000.0,
    };

    pub const PARAMETERS: [&'static str; 5] =
        ["sprung_mass", "unsprung_mass", "suspension_stiffness", "suspension_damping", "tire_stiffness"];

    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "sprung_mass" => self.sprung_mass,
            "unsprung_mass" => self.unsprung_mass,
            "suspension_stiffness" => self.suspension_stiffness,
            "suspension_damping" => self.suspension_damping,
            "tire_stiffness" => self.tire_stiffness,
            _ => return None,
        })
    }

    pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
        let slot = match name {
            "sprung_mass" => &mut self.sprung_mass,
            "unsprung_mass" => &mut self.unsprung_mass,
            "suspension_stiffness" => &mut self.suspension_stiffness,
            "suspension_damping" => &mut self.suspension_damping,
            "tire_stiffness" => &mut self.tire_stiffness,
            _ => {
                return Err(format!(
                    "unknown vehicle parameter `{name}`; known: {}",
                    Self::PARAMETERS.join(", ")
                ))
            }
        };
        *slot = value;
        Ok(())
    }

    /// The static tyre load (m_s + m_u) g [N], which `dynamic_tire_load.rms_ratio` divides by.
    pub fn static_tire_load(&self) -> f64 {
        (self.sprung_mass + self.unsprung_mass) * super::metrics::GRAVITY
    }

    /// Masses and stiffnesses must be positive; damping may be zero.
    pub fn check(&self) -> Result<(), String> {
        for name in Self::PARAMETERS {
            let v = self.get(name).unwrap_or(f64::NAN);
            if !v.is_finite() {
                return Err(format!("vehicle `{name}` must be finite, got {v}"));
            }
            let ok = if name == "suspension_damping" { v >= 0.0 } else { v > 0.0 };
            if !ok {
                return Err(format!("vehicle `{name}` must be positive, got {v}"));
            }
        }
        Ok(())
    }
}

/// The inerter in parallel with the suspension spring and damper. Its serde form (`"none"`,
/// `{"passive": {"inertance": 6}}`, `{"variable": {"flywheel": {...}}}`) is the spec's and
/// names its inputs in cache keys (`inerter.passive.inertance`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Inerter {
    None,
    /// Constant inertance b [kg].
    Passive {
        inertance: f64,
    },
    /// b(omega) from a flywheel (Eqs 2-8) driven by its ball-screw, in one of the models of
    /// model::variable_inerter (the paper's by default).
    Variable(VariableInerter),
}

impl Inerter {
    /// The paper's variable inerter (quasi-static sliders) with `flywheel`.
    pub fn variable(flywheel: FlywheelDesign) -> Inerter {
        Inerter::Variable(VariableInerter::paper(flywheel))
    }

    /// The flywheel of a variable inerter.
    pub fn flywheel(&self) -> Option<&FlywheelDesign> {
        match self {
            Inerter::Variable(v) => Some(&v.flywheel),
            _ => None,
        }
    }
}

/// Eqs 9-10 solved for (z_s'', z_u''): the masses joined by a force `suspension` on the sprung
/// mass (minus it on the unsprung one) plus an inertance b on their relative acceleration, the
/// tyre pushing the unsprung mass with `tire`. The mass matrix [[m_s + b, -b], [-b, m_u + b]]
/// has determinant m_s m_u + b (m_s + m_u).
#[inline]
pub fn two_masses(vehicle: &Vehicle, b: f64, suspension: f64, tire: f64) -> (f64, f64) {
    let det = vehicle.sprung_mass * vehicle.unsprung_mass + b * (vehicle.sprung_mass + vehicle.unsprung_mass);
    let body = (vehicle.unsprung_mass * suspension + b * tire) / det;
    let wheel = (vehicle.sprung_mass * (tire - suspension) + b * tire) / det;
    (body, wheel)
}

/// What a quarter-car model reads off its state at a sample, in `quarter_car::Response`'s order: body
/// acceleration, dynamic tyre load, suspension travel (z_s - z_u, states 0 and 2), inertance,
/// flywheel speed.
pub trait Signals<const N: usize>: HybridSystem<N, Mode = SliderMode> {
    fn signals(&self, t: f64, y: &[f64; N], mode: SliderMode) -> [f64; 5];
}
