//! The glossary every report ends with: the metric definitions, quoted word for word from the
//! doc comments of `model::metrics` (kept here as text, in one place, so the report says exactly
//! what was computed; a test fails when the two drift apart), and the report's own terms.

use serde::Serialize;

/// One glossary entry.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    pub term: String,
    pub definition: String,
    /// Where a quoted definition comes from (`model::metrics::rise_time`), if it is quoted.
    pub source: Option<String>,
}

/// (term, definition, quoted from). If a definition changes in metrics.rs, MODEL_VERSION
/// changes and so must this text (`tests/report.rs` checks the quotes).
const ENTRIES: [(&str, &str, Option<&str>); 11] = [
    (
        "RMS",
        "sqrt(mean of x_i^2) over the samples, as a logged signal's RMS is computed.",
        Some("model::metrics::rms"),
    ),
    ("Peak", "the largest |x_i|.", Some("model::metrics::peak")),
    (
        "Rise time",
        "from the first time |x| reaches `low` x peak to the first time it reaches `high` x peak (sign of \
         the peak, linear interpolation between samples). Zero for an empty or all-zero signal.",
        Some("model::metrics::rise_time"),
    ),
    (
        "Settling time",
        "the last time |x - x_final| exceeds `band` x peak |x|, measured from the first sample \
         (interpolated to the band crossing); x_final is the last sample.",
        Some("model::metrics::settling_time"),
    ),
    (
        "Overshoot (%)",
        "how far the signal swings past zero after its peak, as a percentage of the peak: 100 x \
         (largest excursion of opposite sign after the peak) / |peak|.",
        Some("model::metrics::overshoot"),
    ),
    (
        "Why relative to the peak",
        "The paper does not define Table 5's metrics. The signals it measures (body acceleration, \
         dynamic tyre load) start and end at zero, so the textbook step-response measures, which are \
         relative to a final value (MATLAB `stepinfo`: levels of |y_final - y_0|), are taken relative \
         to the signal's peak instead (as `stepinfo` does for settling with its \"peak error\" \
         reference, which for a signal ending at zero is the peak).",
        Some("model::metrics"),
    ),
    (
        "low, high, band",
        "the spec's `metrics: { rise_low, rise_high, settling_band }`, fractions of the peak; the values \
         used are given under Table 5 and in \"How this report was made\". Samples run from t = 0 to \
         the end of the run, both included.",
        None,
    ),
    (
        "Improvement (%)",
        "100 x (RMS without inerter - RMS of the configuration) / RMS without inerter; positive is \
         better (Table 6).",
        None,
    ),
    (
        "Deviation (%)",
        "100 x (computed - paper) / |paper|, from the unrounded computed value. Deviations above 1 % \
         are explained in the section \"Paper against computed\".",
        None,
    ),
    (
        "Inertance b",
        "the ball-screw inerter's force per unit relative acceleration, b = (2 pi / p)^2 J (Eq 2), with \
         J the flywheel's moment of inertia (Eq 3).",
        None,
    ),
    ("Dynamic tire load", "k_t (z_g - z_u), the tyre force beyond the static load (Eq 10).", None),
];

/// The glossary, in a fixed order.
pub fn entries() -> Vec<Entry> {
    ENTRIES
        .iter()
        .map(|(term, definition, source)| Entry {
            term: term.to_string(),
            definition: definition.to_string(),
            source: source.map(str::to_string),
        })
        .collect()
}
