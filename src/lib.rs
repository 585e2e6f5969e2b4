//! inerterlab: the variable-inertia inerter of "Design and Characterization of a Non-Linear
//! Variable Inerter in Vehicle Suspension System", from YAML specs to cached results and reports.

/// `eprintln!` that never panics: with stderr closed or its reader gone, the line is lost,
/// not the exit code (std's panics, exit 101, turning a clear refusal into a crash). Defined
/// before the modules, so it is the one every module's `eprintln!` names.
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

pub mod budget;
pub mod cache;
pub mod chart;
pub mod cli;
pub mod compute;
pub mod format;
pub mod freshness;
pub mod grid;
pub mod identify;
pub mod inputs;
pub mod lock;
pub mod model;
pub mod optimise;
pub mod parallel;
pub mod plan;
pub mod project;
pub mod quantity;
pub mod report;
pub mod results;
pub mod run;
pub mod safe_fs;
pub mod shard;
pub mod slurm;
pub mod snapshot;
pub mod spec;
pub mod study;
