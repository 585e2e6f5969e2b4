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
    /// `report_title:` in the spec, if any: the report's title when several studies share it.
    pub report_title: Option<String>,
    /// `figure:` in the spec, if any (the paper's figure number).
    pub figure: Option<u32>,
    /// `note:` in the spec, if any.
    pub note: Option<String>,
    /// Path of the spec file relative to the project, and blake3 of its bytes and of the
    /// files it reads (`Doc::inputs_hash`).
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
    /// The measured road profiles the study's simulations ran on, points and all (each once):
    /// the report draws these rather than reading a file again.
    pub measured_profiles: Vec<crate::model::road::MeasuredProfile>,
    /// Simulations the paper add-on asked for (constant inertances beside a variable inerter,
    /// `study::paper`), read back from the cache like the series; not drawn as the study's own.
    pub companions: Vec<Series>,
}

/// The views a kind offers are the report's (`report::views`, one file per view type).
pub use crate::report::views::View;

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
    /// Its rows; for a long time series ([`LONG_SERIES_ROWS`] or more) only a subsample for
    /// plots ([`plot_rows`]), its every sample being read from `source` when needed.
    pub frame: DataFrame,
    /// Where a long time series' samples are read from, a chunk at a time; `None` when
    /// `frame` holds them all.
    pub source: Option<SeriesSource>,
}

impl Series {
    /// Whether the series holds a time series (or where to read one): a quarter-car run the
    /// report does not draw keeps only its row of metrics ([`drawn_runs`]).
    pub fn has_time_series(&self) -> bool {
        self.source.is_some() || self.frame.column("time").is_ok()
    }
}

/// Up to this many runs, a study's time plots draw every one; beyond, each configuration's
/// first and last run only (more curves than this cannot be told apart).
pub const MAX_TIME_SERIES: usize = 6;
/// On a random road the report draws this many of the distinct roads side by side: the first,
/// the middle and the last.
pub const ROAD_PANELS: usize = 3;

/// The runs the time plots draw, in the order drawn, given each run's configuration: all of
/// at most [`MAX_TIME_SERIES`], else each configuration's first and last (configurations in the
/// order first seen).
pub fn time_plot_runs<C: PartialEq>(configurations: &[C]) -> Vec<usize> {
    if configurations.len() <= MAX_TIME_SERIES {
        return (0..configurations.len()).collect();
    }
    // (configuration, its first run, its last run), first seen first: one pass over the runs
    // (a grid may hold 100,000 of them), a look through the few configurations each.
    let mut extremes: Vec<(&C, usize, usize)> = Vec::new();
    for (i, c) in configurations.iter().enumerate() {
        match extremes.iter_mut().find(|(k, _, _)| *k == c) {
            Some(e) => e.2 = i,
            None => extremes.push((c, i, i)),
        }
    }
    let mut picked = Vec::with_capacity(2 * extremes.len());
    for (_, first, last) in extremes {
        picked.push(first);
        if last != first {
            picked.push(last);
        }
    }
    picked
}

/// Which of `n` distinct roads (in the order first seen) a random road's panels draw.
pub fn road_panels(n: usize) -> Vec<usize> {
    match n {
        n if n <= ROAD_PANELS => (0..n).collect(),
        n => vec![0, n / 2, n - 1],
    }
}

/// The road panel each run is drawn in on a random road, given each run's road: the distinct
/// roads in the order first seen, of which [`road_panels`] picks; `None` for a run on a road
/// not drawn. The one rule for which runs a random road's report draws: the report groups its
/// panels by it and the kinds keep the samples of the runs it picks ([`drawn_runs`]).
pub fn road_panel_of<R: PartialEq>(roads: &[R]) -> Vec<Option<usize>> {
    let mut distinct: Vec<&R> = Vec::new();
    let of: Vec<usize> = roads
        .iter()
        .map(|r| match distinct.iter().position(|d| *d == r) {
            Some(i) => i,
            None => {
                distinct.push(r);
                distinct.len() - 1
            }
        })
        .collect();
    let panels = road_panels(distinct.len());
    of.into_iter().map(|i| panels.iter().position(|&p| p == i)).collect()
}

/// Which runs a report draws as time series, so that a kind stores the samples of those only:
/// the [`time_plot_runs`], and on a random road (`random_road`) every run in one of the
/// [`road_panel_of`] panels. `runs` gives each run's configuration and road.
pub fn drawn_runs<C: PartialEq, R: PartialEq>(runs: &[(C, R)], random_road: bool) -> Vec<bool> {
    let configurations: Vec<&C> = runs.iter().map(|(c, _)| c).collect();
    let mut drawn = vec![false; runs.len()];
    for i in time_plot_runs(&configurations) {
        drawn[i] = true;
    }
    if random_road {
        let roads: Vec<&R> = runs.iter().map(|(_, r)| r).collect();
        for (d, panel) in drawn.iter_mut().zip(road_panel_of(&roads)) {
            *d |= panel.is_some();
        }
    }
    drawn
}

/// Time series of more than a chunk are never held whole: stored and read back a chunk at a
/// time, a plot subsample kept for the reports (shorter ones are held as they are). Defined
/// with the cost model that budgets them.
pub use crate::compute::cost::{LONG_SERIES_ROWS, PLOT_BUCKETS, PLOT_HEAD_ROWS};

/// The cache entry of a long time series, read a chunk at a time (each read checks the
/// whole file against its checksum first, as every cache read does).
#[derive(Debug, Clone)]
pub struct SeriesSource {
    pub cache: crate::cache::Cache,
    pub key: String,
    pub rows: usize,
    pub columns: &'static [&'static str],
}

impl SeriesSource {
    /// Hands each chunk of rows to `f`, in order.
    pub fn for_each(&self, f: &mut dyn FnMut(&DataFrame) -> Result<(), String>) -> Result<(), String> {
        let shape = crate::cache::Shape { rows: self.rows, columns: self.columns };
        let stored = self.cache.series(&self.key, shape)?.ok_or("its cache entry is gone")?;
        each_chunk(&stored, f)
    }

    /// Each chunk as a simulation's samples (the columns of `plan`'s simulation frames).
    pub fn for_each_samples(
        &self,
        f: &mut dyn FnMut(&crate::model::quarter_car::Samples),
    ) -> Result<(), String> {
        self.for_each(&mut |chunk| {
            let columns = self.columns.iter().map(|c| column(chunk, c)).collect::<Result<Vec<_>, _>>()?;
            let columns: [Vec<f64>; 6] =
                columns.try_into().map_err(|_| "a simulation frame has six columns".to_string())?;
            f(&crate::model::quarter_car::Samples::from_columns(columns));
            Ok(())
        })
    }
}

/// The rows of a long series to plot it by, read a chunk at a time: its first
/// [`PLOT_HEAD_ROWS`] rows whole (the step's transient, drawn close up), then in each of
/// [`PLOT_BUCKETS`] runs of rows the rows where each column but the first (time) is lowest
/// and highest, in order: every spike is drawn at full height, whatever the series' length.
#[allow(clippy::needless_range_loop)] // row i is read across the six columns
pub fn plot_rows(stored: &crate::cache::StoredSeries) -> Result<DataFrame, String> {
    type Row = (usize, [f64; 6]);
    let names: Vec<&str> = stored.columns.iter().map(String::as_str).collect();
    if names.len() != 6 {
        return Err(format!("a simulation frame has six columns, not {}", names.len()));
    }
    let bucket = stored.rows.saturating_sub(PLOT_HEAD_ROWS).div_ceil(PLOT_BUCKETS).max(1);
    let mut kept: Vec<Row> = Vec::new();
    // Per column: the rows where it is lowest and highest in the current bucket.
    let mut extremes: [Option<[Row; 2]>; 6] = [None; 6];
    let mut last: Option<Row> = None;
    let (mut current, mut row) = (0, 0);
    let flush = |extremes: &mut [Option<[Row; 2]>; 6], kept: &mut Vec<Row>| {
        extremes.iter_mut().filter_map(Option::take).for_each(|pair| kept.extend(pair));
    };
    each_chunk(stored, &mut |chunk| {
        let columns = names.iter().map(|c| column(chunk, c)).collect::<Result<Vec<_>, _>>()?;
        for i in 0..chunk.height() {
            let values: [f64; 6] = std::array::from_fn(|c| columns[c][i]);
            last = Some((row, values));
            if row < PLOT_HEAD_ROWS {
                kept.push((row, values));
                row += 1;
                continue;
            }
            let b = (row - PLOT_HEAD_ROWS) / bucket;
            if b != current {
                flush(&mut extremes, &mut kept);
                current = b;
            }
            for (c, slot) in extremes.iter_mut().enumerate().skip(1) {
                match slot {
                    None => *slot = Some([(row, values); 2]),
                    Some([lo, hi]) => {
                        if values[c] < lo.1[c] {
                            *lo = (row, values);
                        }
                        if values[c] > hi.1[c] {
                            *hi = (row, values);
                        }
                    }
                }
            }
            row += 1;
        }
        Ok(())
    })?;
    flush(&mut extremes, &mut kept);
    // The last row too, so a plot ends where the run does.
    kept.extend(last);
    kept.sort_by_key(|(r, _)| *r);
    kept.dedup_by_key(|(r, _)| *r);
    let columns = names
        .iter()
        .enumerate()
        .map(|(c, name)| (*name, kept.iter().map(|(_, v)| v[c]).collect::<Vec<f64>>()))
        .collect();
    crate::compute::frame_of(columns)
}

/// Hands each chunk of a stored series to `f`, in order.
fn each_chunk(
    stored: &crate::cache::StoredSeries,
    f: &mut dyn FnMut(&DataFrame) -> Result<(), String>,
) -> Result<(), String> {
    for chunk in stored.chunks() {
        f(&chunk?)?;
    }
    Ok(())
}

impl Series {
    /// A column of every row, read from the source of a long series (then held whole: for
    /// the few report paragraphs that need a whole column; plots use `frame`).
    pub fn whole_column(&self, name: &str) -> Result<Vec<f64>, String> {
        let Some(source) = &self.source else { return column(&self.frame, name) };
        let mut out = Vec::with_capacity(source.rows);
        source.for_each(&mut |chunk| {
            out.extend(column(chunk, name)?);
            Ok(())
        })?;
        Ok(out)
    }

    /// Every summary metric of a simulation's series (`quantity::summary`), streamed from
    /// the source of a long one.
    pub fn summary(
        &self,
        static_load: f64,
        settings: &crate::model::metrics::MetricSettings,
    ) -> Result<Vec<f64>, String> {
        let Some(source) = &self.source else {
            let c = |name| column(&self.frame, name);
            let [a, t, x] = [c("body_acceleration")?, c("dynamic_tire_load")?, c("suspension_travel")?];
            return Ok(crate::quantity::summary(
                &c("time")?,
                [&a, &t, &x],
                &c("inertance")?,
                static_load,
                settings,
            ));
        };
        let mut first = crate::quantity::SummaryStream::new(static_load, settings);
        source.for_each_samples(&mut |chunk| first.push_samples(chunk))?;
        let mut second = first.second_pass();
        source.for_each_samples(&mut |chunk| second.push_samples(chunk))?;
        Ok(second.finish())
    }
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
            AnyValue::Boolean(b) => serde_json::Value::Bool(*b),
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
        let objects = json_objects(frame);
        if objects.is_empty() {
            "[]\n".into()
        } else {
            format!("[\n{}\n]\n", objects.join(",\n"))
        }
    }

    /// Each row of `frame` as the text of one JSON object (what [`to_json`] lists).
    pub fn json_objects(frame: &DataFrame) -> Vec<String> {
        let names: Vec<String> = frame
            .get_column_names()
            .iter()
            .map(|n| serde_json::Value::String(n.to_string()).to_string())
            .collect();
        rows(frame)
            .iter()
            .map(|row| {
                let fields: Vec<String> = names.iter().zip(row).map(|(k, v)| format!("{k}: {v}")).collect();
                format!("  {{{}}}", fields.join(", "))
            })
            .collect()
    }

    fn quote(text: &str) -> String {
        if text.contains([',', '"', '\n', '\r']) {
            format!("\"{}\"", text.replace('"', "\"\""))
        } else {
            text.to_string()
        }
    }

    pub fn to_csv(frame: &DataFrame) -> String {
        csv_header(frame) + &csv_rows(frame)
    }

    /// The CSV header line of `frame`'s columns.
    pub fn csv_header(frame: &DataFrame) -> String {
        let mut line = frame.get_column_names().iter().map(|n| quote(n)).collect::<Vec<_>>().join(",");
        line.push('\n');
        line
    }

    /// The CSV lines of `frame`'s rows (no header), each ended by a newline.
    pub fn csv_rows(frame: &DataFrame) -> String {
        let mut out: Vec<String> = Vec::new();
        for row in rows(frame) {
            let cells: Vec<String> = row
                .iter()
                .map(|v| match v {
                    serde_json::Value::Null => String::new(),
                    serde_json::Value::String(s) => quote(s),
                    serde_json::Value::Number(n) => {
                        n.as_f64().map_or_else(String::new, crate::format::format_value)
                    }
                    other => quote(&other.to_string()),
                })
                .collect();
            out.push(cells.join(",") + "\n");
        }
        out.concat()
    }
}

// The names the views read: series labels and table columns a kind writes and the report
// looks up. They live here, in the hand-off, so the report needs nothing of the kinds.

/// The label of an optimisation's series holding every evaluation (`results --all`).
pub const ALL_EVALUATIONS: &str = "all evaluations";
/// The label of an optimisation's final Pareto set.
pub const PARETO_SET: &str = "Pareto set";
/// The label of a per-point optimisation's optima.
pub const OPTIMA: &str = "optima";
/// The label of an optimisation's hypervolume per generation.
pub const HYPERVOLUME: &str = "hypervolume";
/// The column of each row's objective in a comparison's tables.
pub const OBJECTIVE: &str = "objective";

/// The column of an optimum's improvement over a comparison's reference configuration, in %.
pub fn improvement_column(metric: &str) -> String {
    format!("{metric}.improvement")
}
/// The label suffix of a reference design evaluated on the linear model (beside its time
/// response, which keeps the plain label).
pub const LINEAR_REFERENCE: &str = " (linear model)";

/// The results columns of the H2 measures, in order.
pub const H2_COLUMNS: [&str; 3] = ["h2.J1", "h2.J3", "h2.J5"];

/// The results columns of the RMS responses predicted on an ISO 8608 road, in order.
pub const RANDOM_COLUMNS: [&str; 4] = [
    "random.body_acceleration.rms",
    "random.body_acceleration.weighted_rms",
    "random.dynamic_tire_load.rms",
    "random.suspension_travel.rms",
];

/// A frame column as f64 values (nulls as NaN).
pub fn column(frame: &DataFrame, name: &str) -> Result<Vec<f64>, String> {
    let col = frame.column(name).and_then(|c| c.f64().cloned()).map_err(|e| e.to_string())?;
    Ok(col.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}
