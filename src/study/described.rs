//! What a report says of a study's resolved inputs that only the study kinds know: a
//! configuration of the quarter-car family in words, and the time-domain solver's settings.
//! The kinds that simulate configurations in time (quarter-car, suspension-study, optimisation,
//! sensitivity) write them under the input keys read here (`results.rs` documents the shapes);
//! the report's generic inputs table and provenance ask this module and know no kind.

use crate::format::input;
use serde_json::Value;

fn number(c: &Value, key: &str) -> String {
    c.get(key).and_then(Value::as_f64).map_or_else(|| "?".into(), input)
}

/// A resolved configuration (`inputs.configurations.<label>`) in words, or `None` when it is
/// not one the quarter-car family writes.
pub fn configuration(c: &Value) -> Option<String> {
    if let Some(strut) = c.get("strut").and_then(Value::as_str) {
        return Some(format!("strut {strut} (replaces the vehicle's spring and damper)"));
    }
    Some(match c.get("inerter").and_then(Value::as_str)? {
        "none" => "no inerter".into(),
        "passive" => format!("passive inerter, b = {} kg", number(c, "inertance")),
        "variable" => {
            let flywheel = match c.get("flywheel_preset").and_then(Value::as_str) {
                _ if c.get("flywheel_varied").is_some() => {
                    "variable inerter, its flywheel preset varied".into()
                }
                Some(preset) => format!("variable inerter, flywheel {}", crate::spec::preset_title(preset)),
                None => "variable inerter, inline flywheel".into(),
            };
            let model = match c.get("model").and_then(Value::as_str) {
                Some("momentum") => ", momentum-consistent force".to_string(),
                Some(_) => format!(
                    ", sliders with their own dynamics (slider damping {} N s/m)",
                    number(c, "slider_damping")
                ),
                None => String::new(),
            };
            flywheel + &model
        }
        _ => return None,
    })
}

/// The caption and header of the solver table (one row per study that simulates in time).
pub const SOLVER_CAPTION: &str =
    "Solver and sampling (Dormand-Prince 5(4), adaptive steps, dense output at the sample times)";
pub const SOLVER_HEADER: [&str; 7] = [
    "Study",
    "rtol",
    "atol",
    "Largest step (s)",
    "Duration (s)",
    "Sample rate (Hz)",
    "Metric thresholds (fraction of peak)",
];
/// What the solver table's reader must know of the samples.
pub const SOLVER_NOTE: &str = "Samples run from t = 0 to the end of the run, both included.";

/// The solver row of a study's resolved `inputs` (`inputs.solver`, `duration`, `sample_rate`,
/// `metrics`), after its name; `None` for a study that does not simulate in time.
pub fn solver_row(inputs: &Value) -> Option<Vec<String>> {
    let solver = inputs.get("solver")?;
    let max_step = match solver.get("max_step").and_then(Value::as_f64) {
        Some(0.0) | None => "none".to_string(),
        Some(h) => input(h),
    };
    let metrics = inputs.get("metrics").filter(|m| !m.is_null()).map_or_else(
        || "-".into(),
        |m| {
            let g = |k| number(m, k);
            format!("rise {} to {}, settling band {}", g("rise_low"), g("rise_high"), g("settling_band"))
        },
    );
    let or_dash = |v: &Value, k: &str| v.get(k).and_then(Value::as_f64).map_or_else(|| "-".into(), input);
    Some(vec![
        or_dash(solver, "rtol"),
        or_dash(solver, "atol"),
        max_step,
        or_dash(inputs, "duration"),
        or_dash(inputs, "sample_rate"),
        metrics,
    ])
}
