//! Characterising a built inerter from test-rig records (issue 31, first part: the numerics).
//!
//! A rig drives one terminal of the device (a sine or a sweep), measures the relative
//! displacement of the terminals and the force through them. This module reads such records
//! ([`records`]), derives velocity and acceleration where the rig did not record them
//! ([`derivatives`], a local polynomial, never raw finite differences), fits a device whose
//! force is linear in its parameters by weighted least squares with the parameters'
//! standard errors, intervals, correlations and identifiability ([`fit`]), and reads each
//! record's apparent inertance and damping from its fundamental ([`apparent`]).
//!
//! The devices fitted here have no internal state: F = b a + c v + k x + Fc s(v), any subset
//! of the four terms (an inerter with parasitic damping, stiffness and Coulomb friction).
//! Devices with internal states (a series spring, the variable inerter's flywheel) are
//! simulated under the measured displacement and fitted by a non-linear least-squares
//! solver: that part is ahead (the study kind and its report too).

pub mod apparent;
pub mod derivatives;
pub mod fit;
pub mod records;
pub mod rig;
pub mod series;
pub mod task;

pub use fit::{fit, Fit, Parameter, Term};
pub use records::{read_record, Record, RecordError};
