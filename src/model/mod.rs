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

/// Bumped whenever a formula, the solver or a metric definition changes, so cached results
/// computed by an older model are never reused (it is part of every cache key).
/// 3: an ISO 8608 road is the cubic spline through its knots, no longer straight lines.
/// 4: ... the quintic B-spline through them, at 8 knots per shortest wavelength (not 16).
/// 5: the linear car's H2 norms by Bartels-Stewart on its Schur form (not the Kronecker
///    form's LU), its rest mode found from the strut's matrix alone: the same norms and modes
///    to about 1e-15, not to the bit.
/// 6: linear cars (no variable inerter) by their exact discretisation (model::exact), the
///    variable inerter by DOP853 below rtol 5e-7: the same responses to about the solver's
///    tolerance, not to the bit.
pub const MODEL_VERSION: u32 = 6;
