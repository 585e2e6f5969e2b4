//! A test-rig record: a CSV file of one test, read with every defect located.
//!
//! Columns by their header names: `time` [s], `displacement` [m] (relative displacement of
//! the terminals), `force` [N], optionally `velocity` [m/s] and `acceleration` [m/s²]; a
//! header line first; lines starting with `#` and blank lines are skipped. Time must rise
//! strictly and evenly enough for a local polynomial (the derivatives assume a near-constant
//! sample interval: within 1 % of the median); every value must be finite.

use std::path::{Path, PathBuf};

/// One record, its columns in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub time: Vec<f64>,
    pub displacement: Vec<f64>,
    pub force: Vec<f64>,
    pub velocity: Option<Vec<f64>>,
    pub acceleration: Option<Vec<f64>>,
}

/// Why a record cannot be used: the file, and the line (1-based) where it applies.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}: {message}", file.display())]
pub struct RecordError {
    pub file: PathBuf,
    /// 0 when the defect belongs to the whole file (too short, a missing column).
    pub line: usize,
    pub message: String,
}

/// The fewest samples a record may have: a local polynomial needs a window on either side.
pub const MIN_SAMPLES: usize = 32;
/// The largest record read, in bytes (a 100 MB CSV is about four million samples).
pub const MAX_BYTES: u64 = 100 << 20;
/// A relative displacement beyond this is not a rig's stroke but a unit slip (mm read as m):
/// rigs for suspension parts travel a few centimetres.
pub const MAX_DISPLACEMENT: f64 = 1.0;

const COLUMNS: [&str; 5] = ["time", "displacement", "force", "velocity", "acceleration"];

/// Reads and checks the record at `path`.
pub fn read_record(path: &Path) -> Result<Record, RecordError> {
    let err = |line: usize, message: String| RecordError { file: path.to_path_buf(), line, message };
    let meta = std::fs::metadata(path).map_err(|e| err(0, format!("cannot be read: {e}")))?;
    if !meta.is_file() {
        return Err(err(0, "not a regular file".into()));
    }
    if meta.len() > MAX_BYTES {
        return Err(err(0, format!("{} bytes, more than the {MAX_BYTES} a record may have", meta.len())));
    }
    let text = std::fs::read_to_string(path).map_err(|e| err(0, format!("cannot be read as text: {e}")))?;
    parse(&text).map_err(|(line, message)| err(line, message))
}

/// Parses a record's text; an error is (line, message).
pub fn parse(text: &str) -> Result<Record, (usize, String)> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (header_line, header) = lines.next().ok_or((0, "no header line".to_string()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut at = [None; 5];
    for (i, name) in names.iter().enumerate() {
        match COLUMNS.iter().position(|c| c == name) {
            Some(c) if at[c].is_some() => return Err((header_line, format!("column `{name}` twice"))),
            Some(c) => at[c] = Some(i),
            None => {
                return Err((header_line, format!("unknown column `{name}`; known: {}", COLUMNS.join(", "))))
            }
        }
    }
    for (c, name) in COLUMNS.iter().enumerate().take(3) {
        if at[c].is_none() {
            return Err((
                header_line,
                format!("no `{name}` column (a record needs time, displacement and force)"),
            ));
        }
    }
    let mut columns: [Vec<f64>; 5] = Default::default();
    let mut line_of: Vec<usize> = Vec::new();
    for (line, text) in lines {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err((line, format!("{} values, the header has {}", cells.len(), names.len())));
        }
        for (c, column) in columns.iter_mut().enumerate() {
            let Some(i) = at[c] else { continue };
            let v: f64 = cells[i]
                .parse()
                .map_err(|_| (line, format!("{}: `{}` is not a number", COLUMNS[c], cells[i])))?;
            if !v.is_finite() {
                return Err((line, format!("{}: {} is not finite", COLUMNS[c], cells[i])));
            }
            column.push(v);
        }
        line_of.push(line);
    }
    let [time, displacement, force, velocity, acceleration] = columns;
    if time.len() < MIN_SAMPLES {
        return Err((0, format!("{} samples, fewer than the {MIN_SAMPLES} a record needs", time.len())));
    }
    if let Some(i) = (1..time.len()).find(|&i| time[i] <= time[i - 1]) {
        return Err((line_of[i], format!("time {} s does not rise after {} s", time[i], time[i - 1])));
    }
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    if let Some(i) = (1..time.len()).find(|&i| ((time[i] - time[i - 1]) / median - 1.0).abs() > 0.01) {
        return Err((
            line_of[i],
            format!(
                "the sample interval {} s differs from the record's median {median} s by more than 1 %: resample it evenly",
                time[i] - time[i - 1]
            ),
        ));
    }
    if let Some(i) = displacement.iter().position(|x| x.abs() > MAX_DISPLACEMENT) {
        return Err((
            line_of[i],
            format!(
                "displacement {} m is beyond the {MAX_DISPLACEMENT} m a rig travels: is it in millimetres? Give metres",
                displacement[i]
            ),
        ));
    }
    let optional = |v: Vec<f64>| (!v.is_empty()).then_some(v);
    Ok(Record {
        time,
        displacement,
        force,
        velocity: optional(velocity),
        acceleration: optional(acceleration),
    })
}

impl Record {
    /// The sample interval [s] (the median; even within 1 %, checked on reading).
    pub fn interval(&self) -> f64 {
        (self.time[self.time.len() - 1] - self.time[0]) / (self.time.len() - 1) as f64
    }
}
