//! What a run hands to the reports: for each study, its series of results as polars DataFrames,
//! the resolved inputs and the paper's values, all plain data. The pipeline fills it; the
//! report layer only reads it.
//!
//! Frame schemas (f64 columns):
//! - `inertance-sweep`, one series per design: `omega`, `slider_position`, `moment_of_inertia`,
//!   `inertance`.
//! - `quarter-car`, one series per configuration: `time`, `body_acceleration`,
//!   `dynamic_tire_load`, `suspension_travel`, `inertance`, `flywheel_speed`.
//! - `suspension-study`, one series per varied parameter, one row per value: `value`,
//!   `rms_body_acceleration`, `rms_dynamic_tire_load`, `peak_suspension_travel`,
//!   `min_inertance`, `max_inertance`.
//!
//! `StudyOutput::inputs` shapes (JSON; every design fully resolved, SI units):
//! - `inertance-sweep`: `{"flywheel": {<FlywheelDesign fields>}, "flywheel_preset": "table2" | null,
//!   "omega": [..every speed..], "vary": {"<param>": [values...]}}`
//! - `quarter-car`: `{"vehicle": {<Vehicle fields>}, "vehicle_preset": "table3" | null,
//!   "road": {"step": {"height": 0.1}}, "duration": 5.0, "sample_rate": 1000.0,
//!   "solver": {"rtol", "atol", "max_step"}, "metrics": {"rise_low", "rise_high", "settling_band"},
//!   "configurations": {"<label>": {"inerter": "none"} | {"inerter": "passive", "inertance": 6.0}
//!   | {"inerter": "variable", "flywheel": {...}, "flywheel_preset": "table4" | null}}}`
//! - `suspension-study`: `{"vehicle", "vehicle_preset", "road", "duration", "sample_rate", "solver",
//!   "flywheel": {...}, "flywheel_preset", "parameters": {"<param>": [values...]}}`
//!
//! Series labels: a labelled `vary` map gives its keys ("PLA"); a list or range gives
//! `"<param> = <value>"` (e.g. "slot_length = 0.045"); a grid over several parameters joins
//! them with ", ". Quarter-car series are labelled by configuration name; suspension-study
//! series by parameter name.

use polars::prelude::DataFrame;
use std::collections::BTreeMap;

/// One study of one spec file, computed or read back from the cache.
#[derive(Debug, Clone)]
pub struct StudyOutput {
    /// The spec's `name`.
    pub name: String,
    pub title: String,
    /// `inertance-sweep`, `quarter-car` or `suspension-study`.
    pub kind: String,
    /// Which report the study belongs to (`report:` in the spec; defaults to `name`).
    pub report: String,
    /// `figure:` in the spec, if any (the paper's figure number).
    pub figure: Option<u32>,
    /// `note:` in the spec, if any.
    pub note: Option<String>,
    /// Path of the spec file relative to the project, and blake3 of its bytes.
    pub spec_file: String,
    pub spec_hash: String,
    /// Resolved inputs: e.g. `{"flywheel": {...}, "vehicle": {...}, "duration": 5.0, ...}`.
    /// For quarter-car studies, each configuration's resolved inerter is under
    /// `configurations.<label>`.
    pub inputs: serde_json::Value,
    /// The spec's `paper:` block, verbatim (JSON null when absent).
    pub paper: serde_json::Value,
    pub series: Vec<Series>,
}

/// One curve / configuration / parameter of a study.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    /// The design parameters that distinguish this series (empty when nothing varies).
    pub parameters: BTreeMap<String, f64>,
    /// Cache keys of the tasks behind the series.
    pub keys: Vec<String>,
    /// Geometry warnings of the designs behind the series, as sentences.
    pub warnings: Vec<String>,
    pub frame: DataFrame,
}
