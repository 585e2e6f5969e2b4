//! One identification as a cached computation: a device's parameters fitted to a set of
//! test-rig records, keyed by the records' bytes (their blake3) and the device, never by the
//! files' names (a renamed record recomputes nothing, an edited one recomputes).
//!
//! It gives two tables, each the frame of a task of its own (`plan::TaskKind`):
//! - [`statistics`]: the fit's numbers in long form, one row per (statistic, row, column,
//!   value), [`Statistic`] naming each: estimates, standard errors, intervals, inflation
//!   factors and identifiability per parameter, their correlations, and per record the fit's
//!   residual RMS, NRMSE, AIC, BIC and the apparent inertance and damping of the measured and
//!   of the fitted force at the record's drive frequency. Every value is finite: an interval
//!   the records cannot give is stored as 0 with its `Identifiable` flag 0, and read back as
//!   none (`study::identification`).
//! - [`series`]: the samples fitted, record by record (`SERIES_COLUMNS`), with the fitted
//!   force beside the measured one, for the report's time plots, loops and residuals.

use super::apparent;
use super::derivatives::{half_width, velocity_and_acceleration};
use super::fit::{fit, Fit, FitError, Parameter};
use super::records::Record;
use std::sync::Arc;

/// One record of a fit: its samples and the blake3 of its file's bytes (what keys it).
#[derive(Debug, Clone, PartialEq)]
pub struct KeyedRecord {
    pub record: Record,
    pub blake3: String,
    /// Its drive frequency [Hz] ([`apparent::drive_frequency`]).
    pub frequency: f64,
}

/// A parameter as the spec gave it: held, or fitted from an optional start within optional
/// bounds. The linear fit needs no start; an estimate outside its bounds is said so.
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    pub parameter: Parameter,
    pub initial: Option<f64>,
    pub bounds: Option<(f64, f64)>,
}

/// What one identification task computes from: the records (shared by every model of a
/// study) and one device.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    pub records: Arc<Vec<KeyedRecord>>,
    pub parameters: Vec<Guess>,
    /// The parameters are a spring and an inerter in series ([`super::series`]), not in
    /// parallel: fitted by non-linear least squares, each record's initial node state too.
    pub series: bool,
}

/// The key sees the records by their digests and the device by its terms: `records.<i>` the
/// i-th record's blake3, `parameters.<i>.term` (`inertance`, `damping`, `stiffness`,
/// `coulomb`), `.smoothing` (Coulomb), `.value` (held) or `.fit` with `.initial`, `.low` and
/// `.high`. Names are labels, left out.
impl serde::Serialize for Identification {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        use std::collections::BTreeMap;
        let records: BTreeMap<String, &str> =
            self.records.iter().enumerate().map(|(i, r)| (format!("r{i}"), r.blake3.as_str())).collect();
        let parameters: BTreeMap<String, BTreeMap<&str, serde_json::Value>> = self
            .parameters
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let mut m = BTreeMap::new();
                let term = g.parameter.term;
                m.insert("term", term.name().into());
                if let super::fit::Term::Coulomb { smoothing } = term {
                    m.insert("smoothing", smoothing.into());
                }
                match g.parameter.value {
                    Some(v) => {
                        m.insert("value", v.into());
                    }
                    None => {
                        m.insert("fit", "true".into());
                        if let Some(x) = g.initial {
                            m.insert("initial", x.into());
                        }
                        if let Some((lo, hi)) = g.bounds {
                            m.insert("low", lo.into());
                            m.insert("high", hi.into());
                        }
                    }
                }
                (format!("p{i}"), m)
            })
            .collect();
        let mut map = s.serialize_map(Some(3))?;
        map.serialize_entry("form", if self.series { "series" } else { "parallel" })?;
        map.serialize_entry("parameters", &parameters)?;
        map.serialize_entry("records", &records)?;
        map.end()
    }
}

/// What a statistics row holds; its code is the `statistic` column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Statistic {
    /// Per fitted parameter (row: its place among the fitted ones) [SI].
    Estimate,
    StdError,
    Ci95Low,
    Ci95High,
    /// Variance inflation factor (capped at f64::MAX: an infinite one is stored as that).
    Inflation,
    /// 1 when the records identify it, 0 when not (then its interval is stored as 0).
    Identifiable,
    /// Correlation of the estimates (row, column); 0 where either is not identifiable.
    Correlation,
    /// Per record (row: the record's place).
    ResidualRms,
    Nrmse,
    Aic,
    Bic,
    Samples,
    /// The record's drive frequency [Hz].
    Frequency,
    /// Apparent inertance and damping of the measured force [kg, N s/m] ([`apparent`]).
    MeasuredInertance,
    MeasuredDamping,
    /// The same of the fitted force, over the same samples.
    FittedInertance,
    FittedDamping,
    /// How many residual evaluations an iterative fit made (row 0; 0 for the linear fit,
    /// solved at once). An iterative fit that did not converge is an error, not a result.
    Evaluations,
}

impl Statistic {
    const PER_PARAMETER: [Statistic; 6] = [
        Statistic::Estimate,
        Statistic::StdError,
        Statistic::Ci95Low,
        Statistic::Ci95High,
        Statistic::Inflation,
        Statistic::Identifiable,
    ];
    const PER_RECORD: [Statistic; 10] = [
        Statistic::ResidualRms,
        Statistic::Nrmse,
        Statistic::Aic,
        Statistic::Bic,
        Statistic::Samples,
        Statistic::Frequency,
        Statistic::MeasuredInertance,
        Statistic::MeasuredDamping,
        Statistic::FittedInertance,
        Statistic::FittedDamping,
    ];

    /// Its code in the `statistic` column.
    pub fn code(self) -> f64 {
        let all = Self::PER_PARAMETER
            .iter()
            .chain(&[Statistic::Correlation])
            .chain(&Self::PER_RECORD)
            .chain(&[Statistic::Evaluations]);
        all.into_iter().position(|&s| s == self).map_or(-1.0, |i| i as f64)
    }
}

/// The columns of [`statistics`].
pub const STATISTICS_COLUMNS: [&str; 4] = ["statistic", "row", "column", "value"];
/// The columns of [`series`]: the record's place, then each fitted sample.
pub const SERIES_COLUMNS: [&str; 7] =
    ["record", "time", "displacement", "velocity", "acceleration", "force", "fitted_force"];

/// One record's samples as fitted: velocity and acceleration as recorded or derived, and the
/// range of samples fitted (derived derivatives leave the window's half-width out at each end).
struct Prepared {
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    from: usize,
    to: usize,
}

fn prepare(record: &Record) -> Prepared {
    let n = record.time.len();
    match (&record.velocity, &record.acceleration) {
        (Some(v), Some(a)) => Prepared { velocity: v.clone(), acceleration: a.clone(), from: 0, to: n },
        _ => {
            // As `fit::fit` derives them: the same window, the same samples left out.
            let m = half_width(&record.displacement);
            let (v, a) = velocity_and_acceleration(&record.displacement, record.interval(), Some(m));
            Prepared {
                velocity: record.velocity.clone().unwrap_or(v),
                acceleration: record.acceleration.clone().unwrap_or(a),
                from: m,
                to: n.saturating_sub(m),
            }
        }
    }
}

/// One fitted parameter, however fitted.
struct Fitted {
    estimate: f64,
    inflation: f64,
    std_error: Option<f64>,
    ci95: Option<(f64, f64)>,
}

/// A fit's outcome, linear or not: the fitted parameters (the spec's free ones in its order,
/// then any nuisance ones such as a record's initial state), their correlations, each
/// record's fit and its fitted force at every sample.
struct Outcome {
    /// Residual evaluations of an iterative fit (0: linear).
    evaluations: usize,
    estimates: Vec<Fitted>,
    correlation: nalgebra::DMatrix<f64>,
    records: Vec<super::fit::RecordFit>,
    fitted: Vec<(Prepared, Vec<f64>)>,
}

impl Identification {
    /// The linear fit ([`fit::fit`](super::fit::fit)).
    pub fn fit(&self) -> Result<Fit, FitError> {
        let records: Vec<Record> = self.records.iter().map(|r| r.record.clone()).collect();
        let parameters: Vec<Parameter> = self.parameters.iter().map(|g| g.parameter.clone()).collect();
        fit(&records, &parameters)
    }

    fn outcome(&self) -> Result<Outcome, String> {
        if self.series {
            return self.series_outcome();
        }
        let fit = self.fit().map_err(|e| e.to_string())?;
        let fitted = self.fitted(&fit);
        let estimates = fit
            .estimates
            .iter()
            .map(|e| Fitted {
                estimate: e.estimate,
                inflation: e.inflation,
                std_error: e.std_error,
                ci95: e.ci95,
            })
            .collect();
        Ok(Outcome { evaluations: 0, estimates, correlation: fit.correlation, records: fit.records, fitted })
    }

    /// The series spring-inerter: k and b in the spec's order, then each record's initial
    /// node displacement and velocity.
    fn series_outcome(&self) -> Result<Outcome, String> {
        let records: Vec<Record> = self.records.iter().map(|r| r.record.clone()).collect();
        let frequencies: Vec<f64> = self.records.iter().map(|r| r.frequency).collect();
        let fit = super::series::fit_series(&records, &frequencies).map_err(|e| e.to_string())?;
        let of = |e: &super::series::NonlinearEstimate| Fitted {
            estimate: e.estimate,
            inflation: e.inflation,
            std_error: e.std_error,
            ci95: e.ci95,
        };
        // The fit's order is k, b, then the records' states; the spec's may be b, k.
        let spring_first =
            self.parameters.first().is_some_and(|g| g.parameter.term == super::fit::Term::Stiffness);
        let mut order: Vec<usize> = if spring_first { vec![0, 1] } else { vec![1, 0] };
        order.extend(2..fit.estimates.len());
        let estimates = order.iter().map(|&i| of(&fit.estimates[i])).collect();
        let p = order.len();
        let correlation = nalgebra::DMatrix::from_fn(p, p, |i, j| {
            let c = &fit.correlation;
            c[(order[i], order[j])]
        });
        let (k, b) = (fit.estimates[0].estimate, fit.estimates[1].estimate);
        let mut record_fits = Vec::new();
        let mut fitted = Vec::new();
        for (r, record) in records.iter().enumerate() {
            let (y0, u0) = (fit.estimates[2 + 2 * r].estimate, fit.estimates[3 + 2 * r].estimate);
            let force = super::series::simulate(record, k, b, y0, u0);
            let rss: f64 = record.force.iter().zip(&force).map(|(m, f)| (m - f).powi(2)).sum();
            // The record's own parameters: the two shared ones and its initial state.
            record_fits.push(super::fit::RecordFit::of(rss, force.len(), &record.force, 4.0));
            fitted.push((prepare(record), force));
        }
        Ok(Outcome { evaluations: fit.evaluations, estimates, correlation, records: record_fits, fitted })
    }

    /// The fitted force at each sample of each record, with the linear fit's estimates.
    fn fitted(&self, fit: &Fit) -> Vec<(Prepared, Vec<f64>)> {
        let mut estimates = fit.estimates.iter();
        let values: Vec<(super::fit::Term, f64)> = self
            .parameters
            .iter()
            .map(|g| {
                let v = g.parameter.value.or_else(|| estimates.next().map(|e| e.estimate));
                (g.parameter.term, v.unwrap_or(0.0))
            })
            .collect();
        self.records
            .iter()
            .map(|r| {
                let p = prepare(&r.record);
                let force = (0..r.record.time.len())
                    .map(|i| {
                        let (x, v, a) = (r.record.displacement[i], p.velocity[i], p.acceleration[i]);
                        values.iter().map(|(term, value)| value * term.regressor(x, v, a)).sum::<f64>()
                    })
                    .collect();
                (p, force)
            })
            .collect()
    }

    /// How many parameters are fitted: the spec's free ones, and a series device's initial
    /// states (two a record).
    fn fitted_count(&self) -> usize {
        let free = self.parameters.iter().filter(|g| g.parameter.value.is_none()).count();
        free + if self.series { 2 * self.records.len() } else { 0 }
    }

    /// The rows of [`statistics`], as the number of rows the task's frame has.
    pub fn statistics_rows(&self) -> usize {
        let p = self.fitted_count();
        p * Statistic::PER_PARAMETER.len() + p * p + self.records.len() * Statistic::PER_RECORD.len() + 1
    }

    /// The rows of [`series`].
    pub fn series_rows(&self) -> usize {
        self.records
            .iter()
            .map(|r| {
                let p = prepare(&r.record);
                p.to - p.from
            })
            .sum()
    }
}

/// The fit's statistics in long form ([`STATISTICS_COLUMNS`]).
pub fn statistics(task: &Identification) -> Result<Vec<(&'static str, Vec<f64>)>, String> {
    let fit = task.outcome()?;
    let mut rows: Vec<[f64; 4]> = Vec::new();
    let finite = |x: f64| {
        if x.is_finite() {
            x
        } else if x > 0.0 {
            f64::MAX
        } else {
            0.0
        }
    };
    for (j, e) in fit.estimates.iter().enumerate() {
        let (se, (lo, hi)) = (e.std_error.unwrap_or(0.0), e.ci95.unwrap_or((0.0, 0.0)));
        let values =
            [e.estimate, se, lo, hi, finite(e.inflation), f64::from(u8::from(e.std_error.is_some()))];
        for (s, v) in Statistic::PER_PARAMETER.iter().zip(values) {
            rows.push([s.code(), j as f64, 0.0, v]);
        }
    }
    let identifiable: Vec<bool> = fit.estimates.iter().map(|e| e.std_error.is_some()).collect();
    for i in 0..fit.estimates.len() {
        for j in 0..fit.estimates.len() {
            let r = fit.correlation[(i, j)];
            let r = if identifiable[i] && identifiable[j] && r.is_finite() { r } else { 0.0 };
            rows.push([Statistic::Correlation.code(), i as f64, j as f64, r]);
        }
    }
    for (r, ((prepared, fitted), (record, stats))) in
        fit.fitted.iter().zip(task.records.iter().zip(&fit.records)).enumerate()
    {
        let range = prepared.from..prepared.to;
        let (t, x) = (&record.record.time[range.clone()], &record.record.displacement[range.clone()]);
        let (b, c) =
            apparent::inertance_and_damping(t, x, &record.record.force[range.clone()], record.frequency);
        let (bf, cf) = apparent::inertance_and_damping(t, x, &fitted[range], record.frequency);
        let values = [
            stats.residual_rms,
            stats.nrmse,
            stats.aic,
            stats.bic,
            stats.samples as f64,
            record.frequency,
            b,
            c,
            bf,
            cf,
        ];
        for (s, v) in Statistic::PER_RECORD.iter().zip(values) {
            rows.push([s.code(), r as f64, 0.0, v]);
        }
    }
    rows.push([Statistic::Evaluations.code(), 0.0, 0.0, fit.evaluations as f64]);
    Ok(STATISTICS_COLUMNS
        .iter()
        .enumerate()
        .map(|(c, name)| (*name, rows.iter().map(|row| row[c]).collect()))
        .collect())
}

/// The samples fitted and the fitted force ([`SERIES_COLUMNS`]).
pub fn series(task: &Identification) -> Result<Vec<(&'static str, Vec<f64>)>, String> {
    let fit = task.outcome()?;
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); SERIES_COLUMNS.len()];
    for (r, ((p, fitted), record)) in fit.fitted.iter().zip(task.records.iter()).enumerate() {
        let rec = &record.record;
        for (i, &fitted) in fitted.iter().enumerate().take(p.to).skip(p.from) {
            let row = [
                r as f64,
                rec.time[i],
                rec.displacement[i],
                p.velocity[i],
                p.acceleration[i],
                rec.force[i],
                fitted,
            ];
            for (column, v) in columns.iter_mut().zip(row) {
                column.push(v);
            }
        }
    }
    Ok(SERIES_COLUMNS.iter().copied().zip(columns).collect())
}

/// Reads a statistics frame's columns back: `value` of (statistic, row, column).
pub struct Statistics {
    rows: Vec<[f64; 4]>,
}

impl Statistics {
    pub fn new(statistic: &[f64], row: &[f64], column: &[f64], value: &[f64]) -> Statistics {
        Statistics { rows: (0..value.len()).map(|i| [statistic[i], row[i], column[i], value[i]]).collect() }
    }

    pub fn get(&self, s: Statistic, row: usize, column: usize) -> Option<f64> {
        let code = s.code();
        self.rows.iter().find(|r| r[0] == code && r[1] == row as f64 && r[2] == column as f64).map(|r| r[3])
    }
}
