//! What a task's key holds: the inputs its computation uses, and no other. A strut is the whole
//! suspension between the masses (`model::strut`), so under one the vehicle's own spring and
//! damper (`vehicle.suspension_stiffness`, `vehicle.suspension_damping`) are not used: they
//! are left out of the key and of the entry's inputs, so changing them computes nothing.
//!
//! Each input type is serialised here as its own serde form with those fields dropped: the
//! mirrors below list every other field of their model type, and `tests/suite/keys.rs`
//! compares them, task by task of the shipped specs, with the model type's JSON form minus
//! [`unused`]'s paths (a field added to a model type and not here fails that test).

use crate::model::describing::DescribingSweep;
use crate::model::linear::{FrequencySweep, LinearMeasures, RandomRoadAt};
use crate::model::metrics::MetricSettings;
use crate::model::ode::Tolerances;
use crate::model::quarter_car::{Inerter, Simulation, Vehicle};
use crate::model::road::Road;
use crate::model::strut::{Strut, Suspension};
use serde::ser::{SerializeStruct, Serializer};
use serde::Serialize;

/// An input a computation does not use, and why: where the report lists inputs it says so.
#[derive(Debug, Clone, Copy)]
pub struct Unused {
    /// The input's dotted path (as in `vary:`).
    pub path: &'static str,
    pub because: &'static str,
    /// Its value in a vehicle (what `plan` compares with the last run's).
    pub value: fn(&Vehicle) -> f64,
}

/// Why a strut leaves the vehicle's spring and damper unused.
pub const UNDER_A_STRUT: &str = "the strut replaces the vehicle's spring and damper";

/// The vehicle's inputs a strut leaves unused.
pub const VEHICLE_UNDER_A_STRUT: [Unused; 2] = [
    Unused {
        path: "vehicle.suspension_stiffness",
        because: UNDER_A_STRUT,
        value: |v| v.suspension_stiffness,
    },
    Unused { path: "vehicle.suspension_damping", because: UNDER_A_STRUT, value: |v| v.suspension_damping },
];

/// The inputs of a car with this suspension that its computations do not use.
pub fn unused(strut: bool) -> &'static [Unused] {
    if strut {
        &VEHICLE_UNDER_A_STRUT
    } else {
        &[]
    }
}

/// A vehicle as a computation uses it: without its spring and damper under a strut.
struct UsedVehicle<'a> {
    vehicle: &'a Vehicle,
    strut: bool,
}

impl Serialize for UsedVehicle<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if !self.strut {
            return self.vehicle.serialize(s);
        }
        let v = self.vehicle;
        let mut m = s.serialize_struct("Vehicle", 3)?;
        m.serialize_field("sprung_mass", &v.sprung_mass)?;
        m.serialize_field("unsprung_mass", &v.unsprung_mass)?;
        m.serialize_field("tire_stiffness", &v.tire_stiffness)?;
        m.end()
    }
}

fn is_strut(suspension: &Suspension) -> bool {
    matches!(suspension, Suspension::Strut(_))
}

/// [`Simulation`]'s serde form, the vehicle as used.
#[derive(Serialize)]
struct SimulationUsed<'a> {
    vehicle: UsedVehicle<'a>,
    inerter: &'a Inerter,
    #[serde(skip_serializing_if = "Option::is_none")]
    strut: &'a Option<Strut>,
    road: &'a Road,
    duration: f64,
    sample_rate: f64,
    solver: &'a Tolerances,
}

/// A simulation's inputs as its key holds them.
pub fn simulation<S: Serializer>(sim: &Simulation, s: S) -> Result<S::Ok, S::Error> {
    if sim.strut.is_none() {
        return sim.serialize(s);
    }
    simulation_used(sim).serialize(s)
}

fn simulation_used(sim: &Simulation) -> SimulationUsed<'_> {
    SimulationUsed {
        vehicle: UsedVehicle { vehicle: &sim.vehicle, strut: sim.strut.is_some() },
        inerter: &sim.inerter,
        strut: &sim.strut,
        road: &sim.road,
        duration: sim.duration,
        sample_rate: sim.sample_rate,
        solver: &sim.tolerances,
    }
}

/// A run summary's inputs: the simulation's fields as used, and `metrics.*` beside them.
#[derive(Serialize)]
struct SummaryUsed<'a> {
    #[serde(flatten)]
    simulation: SimulationUsed<'a>,
    metrics: &'a MetricSettings,
}

pub fn summary<S: Serializer>(sim: &Simulation, metrics: &MetricSettings, s: S) -> Result<S::Ok, S::Error> {
    SummaryUsed { simulation: simulation_used(sim), metrics }.serialize(s)
}

/// [`FrequencySweep`]'s serde form, the vehicle as used.
#[derive(Serialize)]
struct FrequencyUsed<'a> {
    vehicle: UsedVehicle<'a>,
    #[serde(flatten)]
    suspension: &'a Suspension,
    frequency: &'a [f64],
}

pub fn frequency<S: Serializer>(sweep: &FrequencySweep, s: S) -> Result<S::Ok, S::Error> {
    if !is_strut(&sweep.suspension) {
        return sweep.serialize(s);
    }
    let vehicle = UsedVehicle { vehicle: &sweep.vehicle, strut: true };
    FrequencyUsed { vehicle, suspension: &sweep.suspension, frequency: &sweep.frequency }.serialize(s)
}

/// [`DescribingSweep`]'s serde form, the vehicle as used.
#[derive(Serialize)]
struct DescribingUsed<'a> {
    vehicle: UsedVehicle<'a>,
    #[serde(flatten)]
    suspension: &'a Suspension,
    amplitude: f64,
    frequency: &'a [f64],
    solver: &'a Tolerances,
}

pub fn describing<S: Serializer>(sweep: &DescribingSweep, s: S) -> Result<S::Ok, S::Error> {
    if !is_strut(&sweep.suspension) {
        return sweep.serialize(s);
    }
    DescribingUsed {
        vehicle: UsedVehicle { vehicle: &sweep.vehicle, strut: true },
        suspension: &sweep.suspension,
        amplitude: sweep.amplitude,
        frequency: &sweep.frequency,
        solver: &sweep.tolerances,
    }
    .serialize(s)
}

/// [`LinearMeasures`]' serde form, the vehicle as used.
#[derive(Serialize)]
struct LinearUsed<'a> {
    vehicle: UsedVehicle<'a>,
    #[serde(flatten)]
    suspension: &'a Suspension,
    kappa: f64,
    speed: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    road: &'a Option<RandomRoadAt>,
}

pub fn linear<S: Serializer>(m: &LinearMeasures, s: S) -> Result<S::Ok, S::Error> {
    if !is_strut(&m.suspension) {
        return m.serialize(s);
    }
    LinearUsed {
        vehicle: UsedVehicle { vehicle: &m.vehicle, strut: true },
        suspension: &m.suspension,
        kappa: m.kappa,
        speed: m.speed,
        road: &m.road,
    }
    .serialize(s)
}
