//! The physics: pure functions of SI quantities, no I/O.

pub mod flywheel;
pub mod metrics;
pub mod ode;
pub mod quarter_car;
pub mod road;
