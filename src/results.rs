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
    /// The study as one tidy table (what `inerterlab results` prints): one row per simulation
    /// (per design and speed in an inertance sweep); columns `study`, `configuration`, each
    /// varied input under its dotted path (null where it does not apply), then the metrics
    /// (`quantity::metric_names`, those the kind has) or, for an inertance sweep, `omega`,
    /// `slider_position`, `moment_of_inertia`, `inertance`.
    pub summary: DataFrame,
    /// The `vary:` input paths, in file order (quarter-car studies; empty otherwise).
    pub varied: Vec<String>,
    /// How the report shows the study, as its kind offers (or the spec's `figures:` chose);
    /// empty for the kinds whose sections the report still lays out itself.
    pub views: Vec<View>,
    /// Simulations the paper add-on asked for (constant inertances beside a variable inerter,
    /// `study::paper`), read back from the cache like the series; not drawn as the study's own.
    pub companions: Vec<Series>,
}

/// One way of showing a study's tidy table: plain data the report interprets without knowing
/// the study's kind (quantities by name, `quantity::metric` gives their units and precision).
#[derive(Debug, Clone, PartialEq)]
pub enum View {
    /// Summary metrics `y` against the input column `x`: a panel per metric, a curve per
    /// configuration and value of the other varied inputs.
    Against { x: String, y: Vec<String> },
    /// Every row of the table: its configuration, each varied input, then these metrics.
    Summary { metrics: Vec<String> },
    /// These metrics of every row beside each one's difference in percent from the row of the
    /// first configuration at the same varied inputs (the reference).
    Differences { metrics: Vec<String> },
    /// Time plots of the series (every series when few, else each configuration's extremes).
    TimePlots,
    /// The road each run met (and an ISO 8608 road's spectrum against its class).
    Road,
    /// Ride comfort (ISO 2631-1) and road holding of every run, on roads that call for them.
    RideComfort,
}

/// One curve / configuration / parameter of a study.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    /// The configuration (quarter car), design (sweep) or parameter (suspension study) the
    /// series belongs to: its label without the varied values.
    pub configuration: String,
    /// The design parameters that distinguish this series (empty when nothing varies).
    pub parameters: BTreeMap<String, f64>,
    /// Cache keys of the tasks behind the series.
    pub keys: Vec<String>,
    /// Geometry warnings of the designs behind the series, as sentences.
    pub warnings: Vec<String>,
    pub frame: DataFrame,
}

/// Tidy tables as text: CSV (RFC 4180 quoting, numbers in shortest round-trip form, nulls
/// empty) and JSON (an array of objects keyed by column name). Written here rather than with
/// polars' `csv`/`json` features, which would add their own compile time for a few lines.
pub mod tidy {
    use polars::prelude::{AnyValue, DataFrame};

    fn cell(v: &AnyValue<'_>) -> serde_json::Value {
        match v {
            AnyValue::Null => serde_json::Value::Null,
            AnyValue::String(s) => serde_json::Value::String(s.to_string()),
            AnyValue::StringOwned(s) => serde_json::Value::String(s.to_string()),
            other => other
                .extract::<f64>()
                .and_then(|x| serde_json::Number::from_f64(x).map(serde_json::Value::Number))
                .unwrap_or(serde_json::Value::Null),
        }
    }

    /// The rows of `frame`, each cell as JSON (numbers, text or null), in column order.
    pub fn rows(frame: &DataFrame) -> Vec<Vec<serde_json::Value>> {
        (0..frame.height())
            .map(|i| {
                frame
                    .columns()
                    .iter()
                    .map(|col| col.get(i).map_or(serde_json::Value::Null, |v| cell(&v)))
                    .collect()
            })
            .collect()
    }

    /// An array of objects, keys in column order (serde_json's map would sort them).
    pub fn to_json(frame: &DataFrame) -> String {
        let names: Vec<String> = frame
            .get_column_names()
            .iter()
            .map(|n| serde_json::Value::String(n.to_string()).to_string())
            .collect();
        let objects: Vec<String> = rows(frame)
            .iter()
            .map(|row| {
                let fields: Vec<String> = names.iter().zip(row).map(|(k, v)| format!("{k}: {v}")).collect();
                format!("  {{{}}}", fields.join(", "))
            })
            .collect();
        if objects.is_empty() {
            "[]\n".into()
        } else {
            format!("[\n{}\n]\n", objects.join(",\n"))
        }
    }

    fn quote(text: &str) -> String {
        if text.contains([',', '"', '\n', '\r']) {
            format!("\"{}\"", text.replace('"', "\"\""))
        } else {
            text.to_string()
        }
    }

    pub fn to_csv(frame: &DataFrame) -> String {
        let mut out: Vec<String> =
            vec![frame.get_column_names().iter().map(|n| quote(n)).collect::<Vec<_>>().join(",")];
        for row in rows(frame) {
            let cells: Vec<String> = row
                .iter()
                .map(|v| match v {
                    serde_json::Value::Null => String::new(),
                    serde_json::Value::String(s) => quote(s),
                    serde_json::Value::Number(n) => {
                        n.as_f64().map_or_else(String::new, crate::quantity::format_value)
                    }
                    other => quote(&other.to_string()),
                })
                .collect();
            out.push(cells.join(","));
        }
        let mut text = out.join("\n");
        text.push('\n');
        text
    }
}
