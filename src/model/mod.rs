//! The physics: pure functions of SI quantities, no I/O.

pub mod comfort;
pub mod describing;
pub mod exact;
pub mod flywheel;
pub mod half_car;
pub mod linear;
pub mod metrics;
pub mod ode;
pub mod quarter_car;
pub mod road;
pub mod spectral;
pub mod strut;
pub mod strut_car;
pub mod variable_inerter;
pub mod vehicle;
