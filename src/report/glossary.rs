//! The glossary every report ends with: the metric definitions, quoted from the doc comments of
//! `model::metrics` (kept here as text, in one place, so the report says exactly what was
//! computed), and the report's own terms.

use serde::Serialize;

/// One glossary entry.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    pub term: String,
    pub definition: String,
}

/// (term, definition). The metric texts follow `src/model/metrics.rs`; if a definition changes
/// there, MODEL_VERSION changes and so must this text.
const ENTRIES: [(&str, &str); 10] = [
    (
        "RMS",
        "sqrt(mean of x_i^2) over the samples, as a logged signal's RMS is computed (all samples \
         from t = 0 to the end of the run, both included).",
    ),
    ("Peak", "the largest |x_i|."),
    (
        "Rise time",
        "from the first time |x| reaches `rise_low` x peak to the first time it reaches \
         `rise_high` x peak (sign of the peak, linear interpolation between samples). Zero for an \
         empty or all-zero signal.",
    ),
    (
        "Settling time",
        "the last time |x - x_final| exceeds `settling_band` x peak |x|, measured from the first \
         sample (interpolated to the band crossing); x_final is the last sample.",
    ),
    (
        "Overshoot (%)",
        "how far the signal swings past zero after its peak, as a percentage of the peak: \
         100 x (largest excursion of opposite sign after the peak) / |peak|.",
    ),
    (
        "Why relative to the peak",
        "the paper does not define Table 5's metrics. The signals it measures (body acceleration, \
         dynamic tyre load) start and end at zero, so the textbook step-response measures, which \
         are relative to a final value, are taken relative to the signal's peak instead.",
    ),
    (
        "Improvement (%)",
        "100 x (RMS without inerter - RMS of the configuration) / RMS without inerter; positive \
         is better (Table 6).",
    ),
    (
        "Deviation (%)",
        "100 x (computed - paper) / |paper|, from the unrounded computed value. Deviations above \
         1 % are explained in the section \"Paper against computed\".",
    ),
    (
        "Inertance b",
        "the ball-screw inerter's force per unit relative acceleration, b = (2 pi / p)^2 J \
         (Eq 2), with J the flywheel's moment of inertia (Eq 3).",
    ),
    ("Dynamic tire load", "k_t (z_g - z_u), the tyre force beyond the static load (Eq 10)."),
];

/// The glossary, in a fixed order.
pub fn entries() -> Vec<Entry> {
    ENTRIES
        .iter()
        .map(|(term, definition)| Entry { term: term.to_string(), definition: definition.to_string() })
        .collect()
}
