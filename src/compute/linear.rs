//! The car in the frequency domain: the linear car's gains (`model::linear`), the non-linear
//! car's describing function by simulation (`model::describing`), and one design's H2 measures
//! and random-road predictions (an optimisation's candidate on the linear model).

use super::cost::{
    describing_cost, rows_cost, Cost, FREQUENCY_HELD_BYTES_PER_VALUE, HELD_BYTES_PER_VALUE, NS_PER_SAMPLE,
    SWEEP_BYTES_PER_VALUE, TASK_OVERHEAD_BYTES,
};
use super::{frame, not_its_input, Computation, ComputeError, Computed, TaskInput, TaskKind};
use crate::model::linear::{phase_degrees, FrequencyPoint};
use nalgebra::Complex;

pub const FREQUENCY_RESPONSE: TaskKind = TaskKind::of(&FrequencyResponse);
pub const DESCRIBING_FUNCTION: TaskKind = TaskKind::of(&DescribingFunction);
pub const LINEAR_EVALUATION: TaskKind = TaskKind::of(&LinearEvaluation);

/// Gains per unit road displacement and their phases [degrees], `model::linear::OUTPUTS` order.
pub const FREQUENCY_COLUMNS: [&str; 7] = [
    "frequency",
    "body_acceleration",
    "body_acceleration_phase",
    "dynamic_tire_load",
    "dynamic_tire_load_phase",
    "suspension_travel",
    "suspension_travel_phase",
];

/// The H2 measures, then the RMS responses predicted on a random road (`model::linear`).
pub const LINEAR_COLUMNS: [&str; 7] = [
    "h2.J1",
    "h2.J3",
    "h2.J5",
    "random.body_acceleration.rms",
    "random.body_acceleration.weighted_rms",
    "random.dynamic_tire_load.rms",
    "random.suspension_travel.rms",
];

/// Gains and phases of the linear quarter car, a row per frequency (`FREQUENCY_COLUMNS`).
pub struct FrequencyResponse;
/// The same columns for the non-linear car at one road amplitude, by simulation.
pub struct DescribingFunction;
/// One candidate of an optimisation on the linear model, without a time simulation: a row of
/// `LINEAR_COLUMNS` (the `random.*` ones only when its road is given).
pub struct LinearEvaluation;

/// A frame of `FREQUENCY_COLUMNS`: each signal's gain and phase at each frequency.
fn frequency_frame(points: Vec<FrequencyPoint>) -> Result<Computed, ComputeError> {
    let names = FREQUENCY_COLUMNS;
    let mut columns = vec![(names[0], points.iter().map(|p| p.frequency).collect())];
    let signals: [fn(&FrequencyPoint) -> Complex<f64>; 3] =
        [|p| p.body_acceleration, |p| p.dynamic_tire_load, |p| p.suspension_travel];
    for (i, signal) in signals.iter().enumerate() {
        columns.push((names[1 + 2 * i], points.iter().map(|p| signal(p).norm()).collect()));
        columns.push((names[2 + 2 * i], points.iter().map(|p| phase_degrees(signal(p))).collect()));
    }
    frame(columns)
}

impl Computation for FrequencyResponse {
    fn name(&self) -> &'static str {
        "frequency-response"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &FREQUENCY_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        match input {
            TaskInput::Frequency(sweep) => sweep.frequency.len(),
            _ => 0,
        }
    }

    /// A few complex solves a frequency: no solver steps, a row of seven numbers each.
    fn cost(&self, input: &TaskInput) -> Cost {
        rows_cost(self.rows(input) as u64, SWEEP_BYTES_PER_VALUE, FREQUENCY_HELD_BYTES_PER_VALUE, 7 * 8)
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let TaskInput::Frequency(sweep) = input else {
            return Err(not_its_input(self.name(), input));
        };
        frequency_frame(sweep.compute()?)
    }
}

impl Computation for DescribingFunction {
    fn name(&self) -> &'static str {
        "describing-function"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &FREQUENCY_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        match input {
            TaskInput::Describing(sweep) => sweep.frequency.len(),
            _ => 0,
        }
    }

    /// A simulation a frequency, kept one at a time; a row of seven numbers each.
    fn cost(&self, input: &TaskInput) -> Cost {
        match input {
            TaskInput::Describing(sweep) => describing_cost(sweep),
            _ => rows_cost(0, 0, 0, 0),
        }
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let TaskInput::Describing(sweep) = input else {
            return Err(not_its_input(self.name(), input));
        };
        frequency_frame(sweep.compute()?)
    }
}

impl Computation for LinearEvaluation {
    fn name(&self) -> &'static str {
        "linear-evaluation"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    /// Without a road, only the H2 measures.
    fn columns(&self, input: &TaskInput) -> &'static [&'static str] {
        match input {
            TaskInput::Linear(m) if m.road.is_none() => &LINEAR_COLUMNS[..3],
            _ => &LINEAR_COLUMNS,
        }
    }

    fn rows(&self, _: &TaskInput) -> usize {
        1
    }

    /// Eigenvalues, a Lyapunov solve and a quadrature of a few thousand gains: one row.
    fn cost(&self, _: &TaskInput) -> Cost {
        Cost {
            peak: TASK_OVERHEAD_BYTES,
            held: HELD_BYTES_PER_VALUE,
            steps: 0.0,
            rows: 4096,
            disk: 7 * 8,
            ns_per_row: NS_PER_SAMPLE,
        }
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let TaskInput::Linear(m) = input else {
            return Err(not_its_input(self.name(), input));
        };
        Ok(Computed::Row(m.compute()?))
    }
}
