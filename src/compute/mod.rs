//! Computations: what one task computes from its inputs, and all the pipeline needs to know
//! of it: its name and version (both in the task's key), its result's columns and rows, its
//! cost. Each is a type implementing [`Computation`], named by a [`TaskKind`] constant in its
//! file and listed once in [`ALL`]; plan, cache, budget and run handle every task through the
//! trait and never match on kinds (ripgrep's trait plus a list). A new computation is a file
//! here and a line in `ALL`, and a [`TaskInput`] variant if it reads a new type of input.
//!
//! Each computation carries its own version: when a formula changes, the computations using
//! it bump theirs, and only their cache entries recompute. Before versions were per
//! computation, one model version covered them all; every computation starts at its last
//! value, 6, so no key moved:
//! 3: an ISO 8608 road is the cubic spline through its knots, no longer straight lines.
//! 4: ... the quintic B-spline through them, at 8 knots per shortest wavelength (not 16).
//! 5: the linear car's H2 norms by Bartels-Stewart on its Schur form (not the Kronecker
//!    form's LU), its rest mode found from the strut's matrix alone: the same norms and modes
//!    to about 1e-15, not to the bit.
//! 6: linear cars (no variable inerter) by their exact discretisation (model::exact), the
//!    variable inerter by DOP853 below rtol 5e-7: the same responses to about the solver's
//!    tolerance, not to the bit.

pub mod cost;
mod flywheel;
mod identification;
mod input;
mod linear;
mod simulation;
pub mod used;

pub use cost::Cost;
pub use flywheel::{INERTANCE_SWEEP, SWEEP_COLUMNS};
pub use identification::{IDENTIFICATION, IDENTIFICATION_SERIES};
pub use input::TaskInput;
pub use linear::{
    DESCRIBING_FUNCTION, FREQUENCY_COLUMNS, FREQUENCY_RESPONSE, LINEAR_COLUMNS, LINEAR_EVALUATION,
};
pub use simulation::{
    streamed_summary, EVALUATION, POINT_COLUMNS, RUN_SUMMARY, SIMULATION, SUSPENSION_POINT,
};

use crate::model::describing::DescribingError;
use crate::model::linear::LinearError;
use crate::model::quarter_car::{Simulation, SimulationError};
use polars::prelude::{Column, DataFrame};

/// One kind of task's computation.
pub trait Computation: Sync {
    /// Its name in keys, sidecars and `plan`'s lines; a new name is a new computation.
    fn name(&self) -> &'static str;
    /// The version of its formulas, hashed into every key it makes: bump it when a formula
    /// it computes with changes, so its cached results (and only its) recompute.
    fn version(&self) -> u32;
    /// The columns of its result for these inputs, in order.
    fn columns(&self, input: &TaskInput) -> &'static [&'static str];
    /// The rows of its result for these inputs.
    fn rows(&self, input: &TaskInput) -> usize;
    /// What computing it is estimated to cost, from its inputs alone (`budget`).
    fn cost(&self, input: &TaskInput) -> Cost;
    /// Computes its result.
    fn compute(&self, input: &TaskInput) -> Result<Computed, ComputeError>;
    /// The simulation whose samples are its result, where they are: the pipeline streams a
    /// long one to the cache a chunk at a time instead of calling [`Computation::compute`].
    fn series<'a>(&self, _input: &'a TaskInput) -> Option<&'a Simulation> {
        None
    }
}

/// Which computation a task runs: a handle on one of [`ALL`], compared and hashed by name.
#[derive(Clone, Copy)]
pub struct TaskKind(&'static dyn Computation);

/// Every computation, so a sidecar's kind name reads back ([`TaskKind::named`]).
pub const ALL: [TaskKind; 10] = [
    INERTANCE_SWEEP,
    SIMULATION,
    SUSPENSION_POINT,
    EVALUATION,
    FREQUENCY_RESPONSE,
    DESCRIBING_FUNCTION,
    LINEAR_EVALUATION,
    RUN_SUMMARY,
    IDENTIFICATION,
    IDENTIFICATION_SERIES,
];

impl TaskKind {
    pub const fn of(computation: &'static dyn Computation) -> TaskKind {
        TaskKind(computation)
    }

    pub fn as_str(self) -> &'static str {
        self.0.name()
    }

    /// The computation of this name, if there is one.
    pub fn named(name: &str) -> Option<TaskKind> {
        ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl std::ops::Deref for TaskKind {
    type Target = dyn Computation;
    fn deref(&self) -> &(dyn Computation + 'static) {
        self.0
    }
}

impl PartialEq for TaskKind {
    fn eq(&self, other: &TaskKind) -> bool {
        self.as_str() == other.as_str()
    }
}

impl Eq for TaskKind {}

impl std::hash::Hash for TaskKind {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.as_str().hash(state);
    }
}

impl std::fmt::Debug for TaskKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A task's result: a one-row result as its values in the task's column order (how
/// summary-sized results are stored, in packs, and read back), or a frame.
#[derive(Debug, Clone)]
pub enum Computed {
    Row(Vec<f64>),
    Frame(DataFrame),
}

impl Computed {
    pub fn into_frame(self, names: &[&str]) -> Result<DataFrame, String> {
        match self {
            Computed::Row(row) => {
                frame_of(names.iter().copied().zip(row.into_iter().map(|v| vec![v])).collect())
            }
            Computed::Frame(frame) => Ok(frame),
        }
    }
}

/// A frame of named columns of equal length.
pub fn frame_of(columns: Vec<(&str, Vec<f64>)>) -> Result<DataFrame, String> {
    let height = columns.first().map_or(0, |c| c.1.len());
    let columns = columns.into_iter().map(|(name, v)| Column::new(name.into(), v)).collect();
    DataFrame::new(height, columns).map_err(|e| e.to_string())
}

/// Why a computation gave no result.
#[derive(Debug, thiserror::Error)]
pub enum ComputeError {
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error(transparent)]
    Linear(#[from] LinearError),
    #[error(transparent)]
    Describing(#[from] DescribingError),
    /// A fit's tables could not be made (`identify::task` says why).
    #[error("{0}")]
    Identification(String),
    /// The result's columns did not make a frame.
    #[error("{0}")]
    Frame(String),
    /// It was handed another computation's inputs: a planning error, never the user's.
    #[error("the {computation} computation was given another task's inputs ({given})")]
    NotItsInput { computation: &'static str, given: &'static str },
}

fn not_its_input(computation: &'static str, input: &TaskInput) -> ComputeError {
    ComputeError::NotItsInput { computation, given: input.type_name() }
}

/// [`frame_of`] as a computation's result.
fn frame(columns: Vec<(&str, Vec<f64>)>) -> Result<Computed, ComputeError> {
    frame_of(columns).map(Computed::Frame).map_err(ComputeError::Frame)
}

/// The versions of every computation, as a report's provenance states them: one number when
/// they agree, else each computation's.
pub fn versions() -> String {
    let first = ALL[0].version();
    if ALL.iter().all(|k| k.version() == first) {
        return first.to_string();
    }
    ALL.iter().map(|k| format!("{} {}", k.as_str(), k.version())).collect::<Vec<_>>().join(", ")
}
