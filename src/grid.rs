//! Evenly spaced grids, shared by the CLI and the specs so both count points the same way.

/// Points from `from` to `to` in steps of `step`, `to` included when a step lands on it
/// (within a millionth of a step, so 0:150:0.25 gives 601 points despite rounding).
pub fn range(from: f64, to: f64, step: f64) -> Result<Vec<f64>, String> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) {
        return Err("from, to and step must be finite".into());
    }
    if step <= 0.0 {
        return Err(format!("step must be positive, got {step}"));
    }
    if from > to {
        return Err(format!("from ({from}) must not exceed to ({to})"));
    }
    let intervals = ((to - from) / step + 1e-6).floor();
    if intervals > 1e7 {
        return Err(format!(
            "{} points is too many (at most 10 million)",
            crate::format::format_value(intervals + 1.0)
        ));
    }
    Ok((0..=intervals as usize).map(|i| from + i as f64 * step).collect())
}
