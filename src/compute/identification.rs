//! A device fitted to test-rig records (`identify`): the fit's statistics in long form, and
//! the same fit's samples beside its fitted force, each the result of a computation of its own.

use super::cost::{
    Cost, HELD_BYTES_PER_SAMPLE, NS_PER_SAMPLE, SIMULATION_BYTES_PER_SAMPLE, TASK_OVERHEAD_BYTES,
};
use super::{frame, not_its_input, Computation, ComputeError, Computed, TaskInput, TaskKind};
use crate::identify::task::{self, Identification as Fit};

pub const IDENTIFICATION: TaskKind = TaskKind::of(&Identification);
pub const IDENTIFICATION_SERIES: TaskKind = TaskKind::of(&IdentificationSeries);

/// The fit's statistics (`identify::task::STATISTICS_COLUMNS`).
pub struct Identification;
/// The fit's samples and fitted force (`identify::task::SERIES_COLUMNS`).
pub struct IdentificationSeries;

fn fit_of<'a>(kind: &'static str, input: &'a TaskInput) -> Result<&'a Fit, ComputeError> {
    match input {
        TaskInput::Identification(fit) => Ok(fit),
        _ => Err(not_its_input(kind, input)),
    }
}

/// A least-squares fit over every sample of the records, and its samples kept.
fn fit_cost(input: &TaskInput) -> Cost {
    let n = match input {
        TaskInput::Identification(fit) => fit.records.iter().map(|r| r.record.time.len() as u64).sum::<u64>(),
        _ => 0,
    };
    Cost {
        peak: TASK_OVERHEAD_BYTES + n * SIMULATION_BYTES_PER_SAMPLE,
        held: n * HELD_BYTES_PER_SAMPLE,
        steps: 0.0,
        rows: n,
        disk: n * 7 * 8,
        ns_per_row: NS_PER_SAMPLE,
    }
}

impl Computation for Identification {
    fn name(&self) -> &'static str {
        "identification"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &task::STATISTICS_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        fit_of(self.name(), input).map_or(0, |f| f.statistics_rows())
    }

    fn cost(&self, input: &TaskInput) -> Cost {
        fit_cost(input)
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        frame(task::statistics(fit_of(self.name(), input)?).map_err(ComputeError::Identification)?)
    }
}

impl Computation for IdentificationSeries {
    fn name(&self) -> &'static str {
        "identification-series"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &task::SERIES_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        fit_of(self.name(), input).map_or(0, |f| f.series_rows())
    }

    fn cost(&self, input: &TaskInput) -> Cost {
        fit_cost(input)
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        frame(task::series(fit_of(self.name(), input)?).map_err(ComputeError::Identification)?)
    }
}
