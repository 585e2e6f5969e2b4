//! The flywheel's b(omega): one design's slider position, moment of inertia and inertance
//! at each speed of a grid (`model::flywheel`, the paper's Eqs 2-8).

use super::cost::{rows_cost, Cost, HELD_BYTES_PER_VALUE, SWEEP_BYTES_PER_VALUE};
use super::{frame, not_its_input, Computation, ComputeError, Computed, TaskInput, TaskKind};

pub const INERTANCE_SWEEP: TaskKind = TaskKind::of(&InertanceSweep);

/// b(omega) of one design: `omega, slider_position, moment_of_inertia, inertance`.
pub struct InertanceSweep;

pub const SWEEP_COLUMNS: [&str; 4] = ["omega", "slider_position", "moment_of_inertia", "inertance"];

impl Computation for InertanceSweep {
    fn name(&self) -> &'static str {
        "inertance-sweep"
    }

    /// 6: the version every computation had when versions became per computation.
    fn version(&self) -> u32 {
        6
    }

    fn columns(&self, _: &TaskInput) -> &'static [&'static str] {
        &SWEEP_COLUMNS
    }

    fn rows(&self, input: &TaskInput) -> usize {
        match input {
            TaskInput::Sweep { omega, .. } => omega.len(),
            _ => 0,
        }
    }

    fn cost(&self, input: &TaskInput) -> Cost {
        rows_cost(self.rows(input) as u64, SWEEP_BYTES_PER_VALUE, HELD_BYTES_PER_VALUE, 4 * 8)
    }

    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError> {
        let TaskInput::Sweep { design, omega } = input else {
            return Err(not_its_input(self.name(), input));
        };
        let states: Vec<_> = omega.iter().map(|&w| design.state_at(w)).collect();
        let col = |f: fn(&crate::model::flywheel::FlywheelState) -> f64| states.iter().map(f).collect();
        frame(vec![
            (SWEEP_COLUMNS[0], col(|s| s.omega)),
            (SWEEP_COLUMNS[1], col(|s| s.slider_position)),
            (SWEEP_COLUMNS[2], col(|s| s.moment_of_inertia)),
            (SWEEP_COLUMNS[3], col(|s| s.inertance)),
        ])
    }
}
