//! The paper add-on's own simulations. The paper report's explanation of Table 6 sets the
//! variable inerter beside constant inertances: at both ends of its flywheel's range and over
//! a scan of 0-20 kg. Those are planned here, as *companions* of the quarter-car study whose
//! `paper:` block has a `table6`, so they are tasks like any other: listed by `plan`, cached,
//! and read back by the report, which runs no simulation of its own.

use crate::model::flywheel::FlywheelDesign;

/// Steps of the constant-inertance scan [kg]: 0 to 20 kg in 0.25 kg.
const SCAN_STEP: f64 = 0.25;
const SCAN_STEPS: usize = 80;

/// The constant inertances [kg] the Table 6 explanation needs, for a study with a variable
/// configuration and a `paper.table6`: its flywheel's b at rest and at the stop, then the scan.
/// `flywheel` is the study's first variable configuration's.
pub fn companion_inertances(paper: &serde_json::Value, flywheel: Option<&FlywheelDesign>) -> Vec<f64> {
    if paper.get("table6").is_none() {
        return Vec::new();
    }
    let Some(flywheel) = flywheel else {
        return Vec::new();
    };
    let (at_rest, at_stop) = flywheel.inertance_range();
    let mut out = vec![at_rest, at_stop];
    out.extend(scan());
    out
}

/// The constant-inertance scan [kg], in order.
pub fn scan() -> impl Iterator<Item = f64> {
    (0..=SCAN_STEPS).map(|i| SCAN_STEP * i as f64)
}
