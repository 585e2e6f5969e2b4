//! The inputs of a task: one variant per type of input a computation reads (a computation
//! picks the variant it computes from; several share one, as every simulation-based
//! computation shares [`TaskInput::Simulation`]). Their serde form is their key
//! (`plan::fields_of`), without the inputs the computation does not use (`used`).

use super::used;
use crate::model::describing::DescribingSweep;
use crate::model::flywheel::FlywheelDesign;
use crate::model::linear::{FrequencySweep, LinearMeasures};
use crate::model::metrics::MetricSettings;
use crate::model::quarter_car::Simulation;

/// The inputs a task computes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskInput {
    Sweep {
        design: FlywheelDesign,
        omega: Vec<f64>,
    },
    Simulation(Simulation),
    Frequency(FrequencySweep),
    Describing(DescribingSweep),
    Linear(LinearMeasures),
    /// A simulation and the thresholds and window its metrics are taken with.
    Summary {
        simulation: Simulation,
        metrics: MetricSettings,
    },
    /// Test-rig records and a device to fit to them.
    Identification(crate::identify::task::Identification),
}

/// The inputs of one design's b(omega) sweep.
#[derive(serde::Serialize)]
struct SweepInputs<'a> {
    flywheel: &'a FlywheelDesign,
    omega: &'a [f64],
}

/// A task's inputs as its key sees them: each input's own serde form without the inputs its
/// computation does not use (`used`), so `fields_of` and `key_of_inputs` take any task.
impl serde::Serialize for TaskInput {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TaskInput::Sweep { design, omega } => SweepInputs { flywheel: design, omega }.serialize(s),
            TaskInput::Simulation(sim) => used::simulation(sim, s),
            TaskInput::Frequency(sweep) => used::frequency(sweep, s),
            TaskInput::Describing(sweep) => used::describing(sweep, s),
            TaskInput::Linear(m) => used::linear(m, s),
            TaskInput::Summary { simulation, metrics } => used::summary(simulation, metrics, s),
            TaskInput::Identification(fit) => fit.serialize(s),
        }
    }
}

impl TaskInput {
    /// The variant's name, for an error.
    pub fn type_name(&self) -> &'static str {
        match self {
            TaskInput::Sweep { .. } => "an inertance sweep",
            TaskInput::Simulation(_) => "a simulation",
            TaskInput::Frequency(_) => "a frequency sweep",
            TaskInput::Describing(_) => "a describing-function sweep",
            TaskInput::Linear(_) => "a linear model's measures",
            TaskInput::Summary { .. } => "a simulation's summary",
            TaskInput::Identification(_) => "test-rig records",
        }
    }

    /// The inputs of the task's car that its computation does not use, and why: not in its
    /// key nor its fields.
    pub fn unused(&self) -> &'static [used::Unused] {
        use crate::model::strut::Suspension;
        let strut = match self {
            TaskInput::Sweep { .. } | TaskInput::Identification(_) => false,
            TaskInput::Simulation(sim) | TaskInput::Summary { simulation: sim, .. } => sim.strut.is_some(),
            TaskInput::Frequency(sweep) => matches!(sweep.suspension, Suspension::Strut(_)),
            TaskInput::Describing(sweep) => matches!(sweep.suspension, Suspension::Strut(_)),
            TaskInput::Linear(m) => matches!(m.suspension, Suspension::Strut(_)),
        };
        used::unused(strut)
    }

    /// The car's vehicle, for a task that has one.
    pub fn vehicle(&self) -> Option<&crate::model::quarter_car::Vehicle> {
        match self {
            TaskInput::Sweep { .. } | TaskInput::Identification(_) => None,
            TaskInput::Simulation(sim) | TaskInput::Summary { simulation: sim, .. } => Some(&sim.vehicle),
            TaskInput::Frequency(sweep) => Some(&sweep.vehicle),
            TaskInput::Describing(sweep) => Some(&sweep.vehicle),
            TaskInput::Linear(m) => Some(&m.vehicle),
        }
    }

    /// Each unused input with its value here (what the study's index keeps, so `plan` can say
    /// that a change to one computes nothing).
    pub fn unused_values(&self) -> Vec<(&'static str, f64)> {
        match self.vehicle() {
            Some(v) => self.unused().iter().map(|u| (u.path, (u.value)(v))).collect(),
            None => Vec::new(),
        }
    }
}
