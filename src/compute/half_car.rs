//! The half car in the frequency domain (`model::half_car`): its gains per unit road
//! displacement at the front wheel, and their phases, at one speed.

use super::cost::{rows_cost, Cost, FREQUENCY_HELD_BYTES_PER_VALUE, SWEEP_BYTES_PER_VALUE};
use super::{frame, not_its_input, Computation, ComputeError, Computed, TaskInput, TaskKind};
use crate::model::half_car::HALF_CAR_OUTPUTS;
use crate::model::linear::phase_degrees;

pub const HALF_CAR_RESPONSE: TaskKind = TaskKind::of(&HalfCarResponse);

/// The frequency, then each of `HALF_CAR_OUTPUTS` with its phase [degrees].
pub const HALF_CAR_COLUMNS: [&str; 17] = [
    "frequency",
    "heave_acceleration",
    "heave_acceleration_phase",
    "pitch_acceleration",
    "pitch_acceleration_phase",
    "front.body_acceleration",
    "front.body_acceleration_phase",
    "rear.body_acceleration",
    "rear.body_acceleration_phase",
    "front.suspension_travel",
    "front.suspension_travel_phase",
    "rear.suspension_travel",
    "rear.suspension_travel_phase",
    "front.dynamic_tire_load",
    "front.dynamic_tire_load_phase",
    "rear.dynamic_tire_load",
    "rear.dynamic_tire_load_phase",
];

/// Gains and phases of the linear half car, a row per frequency (`HALF_CAR_COLUMNS`).
pub struct HalfCarResponse;

impl Computation for HalfCarResponse {
    fn name(&self) -> &'static str {
        "half-car-response"
    }

    /// 6: a new computation starts at the version the others share, so a report's provenance
    /// still states them all in one number until one of them changes.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &HALF_CAR_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        match input {
            TaskInput::HalfCar(sweep) => sweep.frequency.len(),
            _ => 0,
        }
    }

    /// A complex solve of the car's few states a frequency: a row of 17 numbers each.
    fn cost(&self, input: &TaskInput) -> Cost {
        let rows = self.rows(input) as u64;
        rows_cost(rows, SWEEP_BYTES_PER_VALUE, FREQUENCY_HELD_BYTES_PER_VALUE, 17 * 8)
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let TaskInput::HalfCar(sweep) = input else {
            return Err(not_its_input(self.name(), input));
        };
        let points = sweep.compute()?;
        let mut columns = vec![(HALF_CAR_COLUMNS[0], points.iter().map(|p| p.frequency).collect())];
        for k in 0..HALF_CAR_OUTPUTS.len() {
            columns.push((HALF_CAR_COLUMNS[1 + 2 * k], points.iter().map(|p| p.gains[k].norm()).collect()));
            columns.push((
                HALF_CAR_COLUMNS[2 + 2 * k],
                points.iter().map(|p| phase_degrees(p.gains[k])).collect(),
            ));
        }
        frame(columns)
    }
}
