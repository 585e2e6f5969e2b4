//! The glossary a report ends with: the metric definitions, quoted word for word from the
//! doc comments of `model::metrics` (kept here as text, in one place, so the report says exactly
//! what was computed; a test fails when the two drift apart), and the report's own terms. A
//! report lists the entries whose terms it uses ([`used_in`]).

use serde::Serialize;

/// One glossary entry.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    pub term: String,
    pub definition: String,
    /// Where a quoted definition comes from (`model::metrics::rise_time`), if it is quoted.
    pub source: Option<String>,
}

/// (term, definition, quoted from). If a definition changes in metrics.rs, the versions of
/// the computations taking it change (`compute`) and so must this text (`tests/report.rs` checks the quotes).
const ENTRIES: [(&str, &str, Option<&str>); 10] = [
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
        "The signals measured (body acceleration, dynamic tyre load) start and end at zero, so the \
         textbook step-response measures, which are relative to a final value (MATLAB `stepinfo`: levels of |y_final - y_0|), are taken relative \
         to the signal's peak instead (as `stepinfo` does for settling with its \"peak error\" \
         reference, which for a signal ending at zero is the peak).",
        Some("model::metrics"),
    ),
    (
        "low, high, band",
        "the spec's `metrics: { rise_low, rise_high, settling_band }`, fractions of the peak; the values \
         used are given under the table of rise times and in \"How this report was made\". Samples run \
         from t = 0 to the end of the run, both included.",
        None,
    ),
    (
        "Improvement (%)",
        "100 x (J_ref - J) / J_ref, J a measure of the configuration and J_ref the same measure of its \
         reference: in a comparison of configurations the first one's (without inerter), in an \
         optimisation with compare_to: that configuration's optimum at the same value; positive is \
         better.",
        None,
    ),
    (
        "Inertance b",
        "the ball-screw inerter's force per unit relative acceleration, b = (2 pi / p)^2 J, with J the \
         flywheel's moment of inertia and p the screw's pitch.",
        None,
    ),
    ("Dynamic tire load", "k_t (z_g - z_u), the tyre force beyond the static load.", None),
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

/// What a report's text must say (any of, lowercase) for each entry to be listed, in
/// [`ENTRIES`] order: the metric's name, or the term the entry explains.
const USED_BY: [&[&str]; 10] = [
    &["rms"],
    &["peak body", "peak dynamic", "peak suspension"],
    &["rise time"],
    &["settling"],
    &["overshoot"],
    &["rise time"],
    &["rise time"],
    &["improvement"],
    &["inertance"],
    &["dynamic tire load"],
];

/// The entries whose terms `text` (a report's headers, captions and notes) uses.
pub fn used_in(text: &str) -> Vec<Entry> {
    let text = text.to_lowercase();
    let used = |keys: &[&str]| keys.iter().any(|k| text.contains(k));
    entries().into_iter().zip(USED_BY).filter(|(_, keys)| used(keys)).map(|(e, _)| e).collect()
}

#[cfg(test)]
mod tests {
    use super::used_in;

    #[test]
    fn a_report_lists_only_the_terms_it_uses() {
        let terms = |text: &str| used_in(text).into_iter().map(|e| e.term).collect::<Vec<_>>();
        assert_eq!(terms("RMS body acceleration (m/s²)\nPeak gain of the inertance"), ["RMS", "Inertance b"]);
        assert_eq!(terms("Rise time (ms)"), ["Rise time", "Why relative to the peak", "low, high, band"]);
        assert!(terms("Deviation from a fit").is_empty());
    }
}
