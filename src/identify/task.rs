//! One identification as a cached computation: a device's parameters fitted to a set of
//! test-rig records, keyed by the records' bytes (their blake3) and the device, never by the
//! files' names (a renamed record recomputes nothing, an edited one recomputes).
//!
//! It gives two tables, each the frame of a task of its own (`compute::IDENTIFICATION`, `compute::IDENTIFICATION_SERIES`):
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
use super::device::{fit_device, Device, Fitted as DeviceRecord, Motion};
use super::fit::{fit, Fit, FitError, Parameter};
use super::records::Record;
use std::sync::Arc;

/// A record's motion: its displacement, its velocity and acceleration as `p` has them.
fn motion<'a>(r: &'a KeyedRecord, p: &'a Prepared) -> Motion<'a> {
    let period = (1.0 / (r.record.interval() * r.frequency)).round() as usize;
    Motion {
        x: &r.record.displacement,
        v: &p.velocity,
        a: &p.acceleration,
        period,
        interval: r.record.interval(),
        frequency: r.frequency,
    }
}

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
    /// A device with non-linear or hysteretic elements ([`super::device`]), fitted by
    /// non-linear least squares; `parameters` is then empty.
    pub device: Option<super::device::Device>,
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
        let mut map = s.serialize_map(None)?;
        if let Some(device) = &self.device {
            map.serialize_entry("device", device)?;
        }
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
    /// solved at once).
    Evaluations,
    /// 0 when the model was fitted; else why not (row 0, a [`Failure`] code): a failed
    /// candidate is reported as such beside the others, not the run's error. Its other rows
    /// are then 0.
    Failure,
    /// For a model with a variable inerter, per record: the apparent inertance and damping the
    /// paper's model (Eqs 2-8) of the flywheel as the spec gives it predicts at the record's
    /// amplitude and frequency, its describing function (`model::describing::device_describing`).
    PaperInertance,
    PaperDamping,
    /// For a model with a backlash: how many starts of its gap were fitted (row 0) and how
    /// many ended at the optimum kept (row 1).
    Starts,
}

/// Why a candidate model was not fitted (the code of its [`Statistic::Failure`] row).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// Its start could not be formed (a series spring and inerter whose line 1/b_app against
    /// ω² gives no positive b and k; a device not finite at its starting values).
    Start = 1,
    /// The optimiser stopped without converging.
    NotConverged = 2,
    /// The linear fit is not defined (too few samples, a record it reproduces exactly, a fit
    /// not finite).
    Undefined = 3,
}

impl Failure {
    pub const ALL: [Failure; 3] = [Failure::Start, Failure::NotConverged, Failure::Undefined];

    pub fn from_code(code: f64) -> Option<Failure> {
        Self::ALL.into_iter().find(|f| *f as u8 as f64 == code)
    }

    /// What the report says of it.
    pub fn reason(self) -> &'static str {
        match self {
            Failure::Start => "its starting values could not be formed from the records (for a series spring and inerter: the line 1/b_app = 1/b − ω²/k through the records' fundamentals gives no positive b and k, so the records do not look like one; for another device: its force is not finite at the starting values, give `initial` values)",
            Failure::NotConverged => "the optimiser (Levenberg-Marquardt) stopped without converging",
            Failure::Undefined => "the fit is not defined on these records (too few samples, a record reproduced exactly, or a fit that is not finite)",
        }
    }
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
        let all =
            Self::PER_PARAMETER.iter().chain(&[Statistic::Correlation]).chain(&Self::PER_RECORD).chain(&[
                Statistic::Evaluations,
                Statistic::Failure,
                Statistic::PaperInertance,
                Statistic::PaperDamping,
                Statistic::Starts,
            ]);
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

impl From<&super::fit::Estimate> for Fitted {
    fn from(e: &super::fit::Estimate) -> Fitted {
        Fitted { estimate: e.estimate, inflation: e.inflation, std_error: e.std_error, ci95: e.ci95 }
    }
}

impl From<&super::nonlinear::NonlinearEstimate> for Fitted {
    fn from(e: &super::nonlinear::NonlinearEstimate) -> Fitted {
        Fitted { estimate: e.estimate, inflation: e.inflation, std_error: e.std_error, ci95: e.ci95 }
    }
}

/// A fit's outcome, linear or not: the fitted parameters (the spec's free ones in its order,
/// then any nuisance ones such as a record's initial state), their correlations, each
/// record's fit and its fitted force at every sample.
struct Outcome {
    /// Residual evaluations of an iterative fit (0: linear).
    evaluations: usize,
    /// Starts made and starts that agreed (a backlash's gap, `device::fit_device`).
    starts: (usize, usize),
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

    fn outcome(&self) -> Result<Outcome, (Failure, String)> {
        use super::nonlinear::NonlinearError;
        let nonlinear = |e: NonlinearError| match e {
            NonlinearError::Start(m) => (Failure::Start, m),
            NonlinearError::NotConverged(m) => (Failure::NotConverged, m),
        };
        if let Some(device) = &self.device {
            return self.device_outcome(device).map_err(nonlinear);
        }
        if self.series {
            return self.series_outcome().map_err(nonlinear);
        }
        let fit = self.fit().map_err(|e| (Failure::Undefined, e.to_string()))?;
        let fitted = self.fitted(&fit);
        let estimates = fit.estimates.iter().map(Fitted::from).collect();
        Ok(Outcome {
            evaluations: 0,
            starts: (1, 1),
            estimates,
            correlation: fit.correlation,
            records: fit.records,
            fitted,
        })
    }

    /// Each record's motion as a device sees it, with its samples fitted.
    fn motions(&self) -> Vec<Prepared> {
        self.records.iter().map(|r| prepare(&r.record)).collect()
    }

    /// A device with non-linear or hysteretic elements ([`super::device`]).
    fn device_outcome(&self, device: &Device) -> Result<Outcome, super::nonlinear::NonlinearError> {
        let prepared = self.motions();
        let fitted: Vec<DeviceRecord<'_>> = self
            .records
            .iter()
            .zip(&prepared)
            .map(|(r, p)| DeviceRecord {
                motion: motion(r, p),
                force: &r.record.force,
                from: p.from,
                to: p.to,
            })
            .collect();
        let fit = fit_device(device, &fitted)?;
        let theta: Vec<f64> = fit.estimates.iter().map(|e| e.estimate).collect();
        let p = theta.len() as f64;
        let mut record_fits = Vec::new();
        let mut forces = Vec::new();
        for (r, record) in fitted.iter().enumerate() {
            let force = device
                .force(&theta, &record.motion)
                .map_err(super::nonlinear::NonlinearError::NotConverged)?;
            let rss: f64 = (record.from..record.to).map(|i| (record.force[i] - force[i]).powi(2)).sum();
            record_fits.push(super::fit::RecordFit::of(
                rss,
                record.to - record.from,
                &self.records[r].record.force,
                p,
            ));
            forces.push(force);
        }
        let estimates = fit.estimates.iter().map(Fitted::from).collect();
        Ok(Outcome {
            evaluations: fit.evaluations,
            starts: fit.starts,
            estimates,
            correlation: fit.correlation,
            records: record_fits,
            fitted: prepared.into_iter().zip(forces).collect(),
        })
    }

    /// The series spring-inerter: k and b in the spec's order, then each record's initial
    /// node displacement and velocity.
    fn series_outcome(&self) -> Result<Outcome, super::nonlinear::NonlinearError> {
        let records: Vec<Record> = self.records.iter().map(|r| r.record.clone()).collect();
        let frequencies: Vec<f64> = self.records.iter().map(|r| r.frequency).collect();
        let fit = super::series::fit_series(&records, &frequencies)?;
        // The fit's order is k, b, then the records' states; the spec's may be b, k.
        let spring_first =
            self.parameters.first().is_some_and(|g| g.parameter.term == super::fit::Term::Stiffness);
        let mut order: Vec<usize> = if spring_first { vec![0, 1] } else { vec![1, 0] };
        order.extend(2..fit.estimates.len());
        let estimates = order.iter().map(|&i| Fitted::from(&fit.estimates[i])).collect();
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
        Ok(Outcome {
            evaluations: fit.evaluations,
            starts: fit.starts,
            estimates,
            correlation,
            records: record_fits,
            fitted,
        })
    }

    /// What a candidate that could not be fitted stores: every number 0 (its `Failure` row says
    /// why), each record's fitted samples with a fitted force of 0.
    fn failed(&self) -> Outcome {
        let p = self.fitted_count();
        let zero = Fitted { estimate: 0.0, inflation: f64::INFINITY, std_error: None, ci95: None };
        let records = self
            .records
            .iter()
            .map(|_| super::fit::RecordFit { samples: 0, residual_rms: 0.0, nrmse: 0.0, aic: 0.0, bic: 0.0 })
            .collect();
        let fitted = self
            .motions()
            .into_iter()
            .zip(self.records.iter())
            .map(|(p, r)| (p, vec![0.0; r.record.time.len()]))
            .collect();
        Outcome {
            evaluations: 0,
            starts: (0, 0),
            estimates: (0..p).map(|_| Fitted { ..zero }).collect(),
            correlation: nalgebra::DMatrix::zeros(p, p),
            records,
            fitted,
        }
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
        if let Some(device) = &self.device {
            return device.free.len();
        }
        let free = self.parameters.iter().filter(|g| g.parameter.value.is_none()).count();
        free + if self.series { 2 * self.records.len() } else { 0 }
    }

    /// The rows of [`statistics`], as the number of rows the task's frame has.
    pub fn statistics_rows(&self) -> usize {
        let p = self.fitted_count();
        let paper = if self.variable_inerter().is_some() { 2 * self.records.len() } else { 0 };
        let starts = if self.has_backlash() { 2 } else { 0 };
        p * Statistic::PER_PARAMETER.len()
            + p * p
            + self.records.len() * Statistic::PER_RECORD.len()
            + 2
            + paper
            + starts
    }

    /// Whether the device holds a backlash (its gap fitted from several starts).
    pub fn has_backlash(&self) -> bool {
        self.device
            .as_ref()
            .is_some_and(|d| d.parts.iter().any(|p| matches!(p, super::device::Part::Backlash { .. })))
    }

    /// The device's variable inerter as the spec gives it (its fitted parameters at their
    /// starts), if it has one.
    pub fn variable_inerter(&self) -> Option<&crate::model::variable_inerter::VariableInerter> {
        self.device.as_ref()?.parts.iter().find_map(|p| match p {
            super::device::Part::VariableInerter { inerter, .. } => Some(inerter),
            _ => None,
        })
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

/// The apparent inertance and damping [kg, N s/m] of `device`'s force (every value held)
/// under `record`'s motion, read over the samples a fit reads ([`apparent`]): the same
/// reading as the measured and the fitted force's.
pub fn apparent_of(device: &Device, record: &KeyedRecord) -> Result<(f64, f64), String> {
    let p = prepare(&record.record);
    let force = device.force(&[], &motion(record, &p))?;
    let range = p.from..p.to;
    let r = &record.record;
    Ok(apparent::inertance_and_damping(
        &r.time[range.clone()],
        &r.displacement[range.clone()],
        &force[range],
        record.frequency,
    ))
}

/// The fit's statistics in long form ([`STATISTICS_COLUMNS`]).
pub fn statistics(task: &Identification) -> Result<Vec<(&'static str, Vec<f64>)>, String> {
    let (fit, failure) = match task.outcome() {
        Ok(fit) => (fit, 0.0),
        Err((failure, _)) => (task.failed(), failure as u8 as f64),
    };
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
    rows.push([Statistic::Failure.code(), 0.0, 0.0, failure]);
    if let Some(inerter) = task.variable_inerter() {
        for (r, (prepared, _)) in fit.fitted.iter().enumerate() {
            let record = &task.records[r];
            let range = prepared.from..prepared.to;
            let x = apparent::fundamental(
                &record.record.time[range.clone()],
                &record.record.displacement[range],
                record.frequency,
            );
            let (b, c) = crate::model::describing::device_describing(inerter, x.norm(), record.frequency)
                .unwrap_or((0.0, 0.0));
            rows.push([Statistic::PaperInertance.code(), r as f64, 0.0, b]);
            rows.push([Statistic::PaperDamping.code(), r as f64, 0.0, c]);
        }
    }
    if task.has_backlash() {
        rows.push([Statistic::Starts.code(), 0.0, 0.0, fit.starts.0 as f64]);
        rows.push([Statistic::Starts.code(), 1.0, 0.0, fit.starts.1 as f64]);
    }
    Ok(STATISTICS_COLUMNS
        .iter()
        .enumerate()
        .map(|(c, name)| (*name, rows.iter().map(|row| row[c]).collect()))
        .collect())
}

/// The samples fitted and the fitted force ([`SERIES_COLUMNS`]).
pub fn series(task: &Identification) -> Result<Vec<(&'static str, Vec<f64>)>, String> {
    // A failed candidate's fitted force is 0 (its statistics say it failed; no figure draws it).
    let fit = task.outcome().unwrap_or_else(|_| task.failed());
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
