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
//! A device whose force is linear in its parameters, F = b a + c v + k x + Fc s(v) (any subset
//! of the four terms), is fitted at once ([`fit`]). Devices with internal states or a force not
//! linear in their parameters are simulated under the measured motion and fitted by
//! Levenberg-Marquardt ([`nonlinear`]): an inerter with a series parasitic spring ([`series`]),
//! and a parallel of the paper's variable inerter, Dahl and Bouc-Wen friction with the linear
//! terms ([`device`]). [`task`] makes a fit a cached computation, [`rig`] makes records.

pub mod apparent;
pub mod backlash;
pub mod derivatives;
pub mod device;
pub mod fit;
pub mod nonlinear;
pub mod records;
pub mod rig;
pub mod series;
pub mod task;

pub use fit::{fit, Fit, Parameter, Term};
pub use records::{read_record, Record, RecordError};
