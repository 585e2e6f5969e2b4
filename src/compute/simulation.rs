//! The quarter car in time (`model::quarter_car`): one simulation's samples, or the samples
//! reduced as they are simulated to a suspension point's row or to every summary metric
//! (`quantity::summary`).

use super::cost::{simulation_cost, Cost, Reduction, REPLAY_ROWS};
use super::{frame, not_its_input, Computation, ComputeError, Computed, TaskInput, TaskKind};
use crate::model::metrics::{self, MetricSettings};
use crate::model::quarter_car::{self, Simulation, SimulationError};

pub const SIMULATION: TaskKind = TaskKind::of(&TimeSimulation);
pub const SUSPENSION_POINT: TaskKind = TaskKind::of(&SuspensionPoint);
pub const EVALUATION: TaskKind = TaskKind::of(&Evaluation);
pub const RUN_SUMMARY: TaskKind = TaskKind::of(&RunSummary);

/// One time response: the quarter-car frame of `results.rs`.
pub struct TimeSimulation;
/// One simulation reduced to a row of suspension metrics (`POINT_COLUMNS`).
pub struct SuspensionPoint;
/// One candidate of an optimisation: a simulation reduced to a row of every summary metric
/// (`quantity::metric_names`, default metric thresholds).
pub struct Evaluation;
/// One run of a quarter-car study whose time series no view draws, reduced to every summary
/// metric under the study's metric settings (`TaskInput::Summary`): packed, not a file of
/// samples.
pub struct RunSummary;

const SAMPLE_COLUMNS: [&str; 6] =
    ["time", "body_acceleration", "dynamic_tire_load", "suspension_travel", "inertance", "flywheel_speed"];

pub const POINT_COLUMNS: [&str; 5] = [
    "rms_body_acceleration",
    "rms_dynamic_tire_load",
    "peak_suspension_travel",
    "min_inertance",
    "max_inertance",
];

fn simulation_of<'a>(kind: &'static str, input: &'a TaskInput) -> Result<&'a Simulation, ComputeError> {
    match input {
        TaskInput::Simulation(sim) => Ok(sim),
        _ => Err(not_its_input(kind, input)),
    }
}

impl Computation for TimeSimulation {
    fn name(&self) -> &'static str {
        "simulation"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &SAMPLE_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        simulation_of(self.name(), input).map_or(0, Simulation::sample_count)
    }

    fn cost(&self, input: &TaskInput) -> Cost {
        match simulation_of(self.name(), input) {
            Ok(sim) => simulation_cost(sim, Reduction::Series),
            Err(_) => super::cost::rows_cost(0, 0, 0, 0),
        }
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let sim = simulation_of(self.name(), input)?;
        let r = quarter_car::simulate(sim)?.samples;
        let names = SAMPLE_COLUMNS;
        frame(vec![
            (names[0], r.time),
            (names[1], r.body_acceleration),
            (names[2], r.dynamic_tire_load),
            (names[3], r.suspension_travel),
            (names[4], r.inertance),
            (names[5], r.flywheel_speed),
        ])
    }

    fn series<'a>(&self, input: &'a TaskInput) -> Option<&'a Simulation> {
        simulation_of(self.name(), input).ok()
    }
}

impl Computation for SuspensionPoint {
    fn name(&self) -> &'static str {
        "suspension-point"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &POINT_COLUMNS
    }

    fn rows(&self, _: &TaskInput) -> usize {
        1
    }

    fn cost(&self, input: &TaskInput) -> Cost {
        match simulation_of(self.name(), input) {
            Ok(sim) => simulation_cost(sim, Reduction::Point),
            Err(_) => super::cost::rows_cost(0, 0, 0, 0),
        }
    }

    /// RMS of body acceleration and tyre load, peak travel, the inertance's range: one pass.
    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let sim = simulation_of(self.name(), input)?;
        let (mut body, mut tire, mut travel) = (metrics::Rms::default(), metrics::Rms::default(), 0.0_f64);
        let (mut min_b, mut max_b) = (f64::INFINITY, f64::NEG_INFINITY);
        quarter_car::simulate_chunks(sim, &mut |c| {
            c.body_acceleration.iter().for_each(|&x| body.push(x));
            c.dynamic_tire_load.iter().for_each(|&x| tire.push(x));
            travel = c.suspension_travel.iter().fold(travel, |m, x| m.max(x.abs()));
            min_b = c.inertance.iter().copied().fold(min_b, f64::min);
            max_b = c.inertance.iter().copied().fold(max_b, f64::max);
            Ok(())
        })?;
        // In `POINT_COLUMNS` order.
        Ok(Computed::Row(vec![body.value(), tire.value(), travel, min_b, max_b]))
    }
}

impl Computation for Evaluation {
    fn name(&self) -> &'static str {
        "evaluation"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        crate::quantity::metric_names_static()
    }

    fn rows(&self, _: &TaskInput) -> usize {
        1
    }

    fn cost(&self, input: &TaskInput) -> Cost {
        match simulation_of(self.name(), input) {
            Ok(sim) => simulation_cost(sim, Reduction::Summary),
            Err(_) => super::cost::rows_cost(0, 0, 0, 0),
        }
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        Ok(Computed::Row(streamed_summary(simulation_of(self.name(), input)?, &Default::default())?))
    }
}

impl Computation for RunSummary {
    fn name(&self) -> &'static str {
        "run-summary"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        crate::quantity::metric_names_static()
    }

    fn rows(&self, _: &TaskInput) -> usize {
        1
    }

    /// A row of metrics, as an evaluation makes it.
    fn cost(&self, input: &TaskInput) -> Cost {
        match input {
            TaskInput::Summary { simulation, .. } => simulation_cost(simulation, Reduction::Summary),
            _ => super::cost::rows_cost(0, 0, 0, 0),
        }
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let TaskInput::Summary { simulation, metrics } = input else {
            return Err(not_its_input(self.name(), input));
        };
        Ok(Computed::Row(streamed_summary(simulation, metrics)?))
    }
}

/// Every summary metric of a simulation (`quantity::summary`): over its samples held whole (a
/// short run), or streamed in chunks, a first pass as it is simulated and the second over a
/// second simulation (a long one).
pub fn streamed_summary(sim: &Simulation, settings: &MetricSettings) -> Result<Vec<f64>, SimulationError> {
    let static_load = sim.vehicle.static_tire_load();
    // A short run is held whole and measured over its columns: no chunk is copied.
    if sim.sample_count() as u64 <= REPLAY_ROWS {
        let r = quarter_car::simulate(sim)?.samples;
        let signals = [&r.body_acceleration[..], &r.dynamic_tire_load[..], &r.suspension_travel[..]];
        return Ok(crate::quantity::summary(&r.time, signals, &r.inertance, static_load, settings));
    }
    // A longer one is simulated again for the second pass (the same bits: the solver is
    // deterministic), never held.
    let mut first = crate::quantity::SummaryStream::new(static_load, settings);
    quarter_car::simulate_chunks(sim, &mut |chunk| {
        first.push_samples(chunk);
        Ok(())
    })?;
    let mut second = first.second_pass();
    quarter_car::simulate_chunks(sim, &mut |chunk| {
        second.push_samples(chunk);
        Ok(())
    })?;
    Ok(second.finish())
}
