//! Weighted least squares of a device whose force is linear in its parameters:
//! F = Σ θ_j φ_j(x, v, a), the terms φ of [`Term`], over every sample of every record.
//!
//! Records from different tests have different noise, so each counts by it (feasible
//! generalised least squares): an ordinary fit first, each record's residual variance s_r²
//! from it, then the fit weighted by 1/s_r². The covariance of the estimates is
//! (Xᵀ W X)⁻¹ (Seber & Wild, Nonlinear Regression, 2.1), their 95 % intervals from Student's
//! t on n − p degrees of freedom. A parameter whose column the others (nearly) reproduce
//! cannot be told apart from them by these records: its variance inflation factor
//! (Belsley, Kuh & Welsch, Regression Diagnostics, 3.2) is over [`MAX_VIF`], and it is said
//! to be not identifiable, with no interval.
//!
//! Solved by the singular value decomposition of the weighted, column-scaled design
//! (nalgebra): it gives the estimates, the covariance and the inflation factors at once, and
//! stays defined where the columns are dependent.

use super::derivatives::{half_width, velocity_and_acceleration};
use super::records::Record;
use nalgebra::{DMatrix, DVector};

/// One term of the device's force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Term {
    /// b a: an inerter [kg].
    Inertance,
    /// c v: a damper [N s/m].
    Damping,
    /// k x: a spring [N/m].
    Stiffness,
    /// Fc tanh(v / smoothing): Coulomb friction [N], regularised over a velocity band
    /// [m/s] so the force is smooth through rest (sign(v) outside a few bands).
    Coulomb { smoothing: f64 },
}

impl Term {
    /// The term's force for a parameter of 1 at displacement x, velocity v, acceleration a.
    pub fn regressor(&self, x: f64, v: f64, a: f64) -> f64 {
        match *self {
            Term::Inertance => a,
            Term::Damping => v,
            Term::Stiffness => x,
            Term::Coulomb { smoothing } => (v / smoothing).tanh(),
        }
    }

    /// The term's name, as the cache key and the report give it.
    pub fn name(&self) -> &'static str {
        match self {
            Term::Inertance => "inertance",
            Term::Damping => "damping",
            Term::Stiffness => "stiffness",
            Term::Coulomb { .. } => "coulomb",
        }
    }

    /// The SI unit of the term's parameter.
    pub fn unit(&self) -> &'static str {
        match self {
            Term::Inertance => "kg",
            Term::Damping => "N s/m",
            Term::Stiffness => "N/m",
            Term::Coulomb { .. } => "N",
        }
    }
}

/// A parameter of the device: estimated (`value: None`) or held at a value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub term: Term,
    pub value: Option<f64>,
}

/// A fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub name: String,
    pub term: Term,
    pub estimate: f64,
    /// Its variance inflation factor: 1 for a column independent of the others.
    pub inflation: f64,
    /// `None` where the records cannot identify it (inflation over [`MAX_VIF`]).
    pub std_error: Option<f64>,
    pub ci95: Option<(f64, f64)>,
}

/// How the fitted device reproduces one record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordFit {
    pub samples: usize,
    /// RMS of measured minus fitted force [N].
    pub residual_rms: f64,
    /// The residual RMS over the measured force's range.
    pub nrmse: f64,
    /// Akaike's and Schwarz's criteria of the record under the fitted model, n ln(RSS/n) plus
    /// 2p or p ln n, p the parameters fitted (lower is better; compare models on one record).
    pub aic: f64,
    pub bic: f64,
}

impl RecordFit {
    /// The fit of a record of `samples` samples fitted with residual sum of squares `rss`, its
    /// measured `force`, by `parameters` fitted parameters.
    pub fn of(rss: f64, samples: usize, force: &[f64], parameters: f64) -> RecordFit {
        let range = force.iter().fold(f64::NEG_INFINITY, |m, &f| m.max(f))
            - force.iter().fold(f64::INFINITY, |m, &f| m.min(f));
        let residual_rms = (rss / samples as f64).sqrt();
        let log_likelihood_term = samples as f64 * (rss / samples as f64).ln();
        RecordFit {
            samples,
            residual_rms,
            nrmse: residual_rms / range,
            aic: log_likelihood_term + 2.0 * parameters,
            bic: log_likelihood_term + parameters * (samples as f64).ln(),
        }
    }
}

/// A fit: the fitted parameters in the order given, their correlations, each record's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub estimates: Vec<Estimate>,
    /// Correlation of the estimates (the covariance scaled by their standard errors).
    pub correlation: DMatrix<f64>,
    pub records: Vec<RecordFit>,
}

/// Past this variance inflation factor a parameter is not identifiable from the records: its
/// standard error is a thousand times what it would be with an independent column.
pub const MAX_VIF: f64 = 1e6;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("nothing to fit: every parameter has a value")]
    NothingToFit,
    #[error("{samples} samples for {parameters} parameters: too few to fit them with an error estimate")]
    TooFewSamples { samples: usize, parameters: usize },
    #[error("record {record}: the fitted force reproduces it exactly, so its noise (and the weights) cannot be estimated")]
    NoResidual { record: usize },
    #[error("the fit is not finite (a record of zero motion?)")]
    NotFinite,
}

/// Fits the parameters without a value to `records` (velocity and acceleration from the
/// record, or derived from its displacement).
pub fn fit(records: &[Record], parameters: &[Parameter]) -> Result<Fit, FitError> {
    let free: Vec<&Parameter> = parameters.iter().filter(|p| p.value.is_none()).collect();
    if free.is_empty() {
        return Err(FitError::NothingToFit);
    }
    let p = free.len();
    // Each record's regressors and its force less the terms held at a value.
    let mut rows: Vec<(usize, Vec<f64>, f64)> = Vec::new();
    for (r, record) in records.iter().enumerate() {
        let derived;
        // Derived derivatives are fitted away from the record's ends, where the polynomial's
        // window is one-sided and its error largest.
        let (v, a, skip) = match (&record.velocity, &record.acceleration) {
            (Some(v), Some(a)) => (v, a, 0),
            _ => {
                let m = half_width(&record.displacement);
                derived = velocity_and_acceleration(&record.displacement, record.interval(), Some(m));
                let v = record.velocity.as_ref().unwrap_or(&derived.0);
                (v, record.acceleration.as_ref().unwrap_or(&derived.1), m)
            }
        };
        let n = record.time.len();
        for i in skip..n.saturating_sub(skip) {
            let (x, v, a) = (record.displacement[i], v[i], a[i]);
            let held: f64 =
                parameters.iter().filter_map(|q| Some(q.value? * q.term.regressor(x, v, a))).sum();
            let phi = free.iter().map(|q| q.term.regressor(x, v, a)).collect();
            rows.push((r, phi, record.force[i] - held));
        }
    }
    let n = rows.len();
    if n <= p + 1 {
        return Err(FitError::TooFewSamples { samples: n, parameters: p });
    }
    // Ordinary fit, then each record weighted by its residual variance.
    let ordinary = solve(&rows, &vec![1.0; records.len()], p);
    let mut weights = vec![0.0; records.len()];
    for (r, w) in weights.iter_mut().enumerate() {
        let residuals: Vec<f64> =
            rows.iter().filter(|row| row.0 == r).map(|row| residual(row, &ordinary.theta)).collect();
        let variance = residuals.iter().map(|e| e * e).sum::<f64>() / residuals.len().max(1) as f64;
        if variance.is_nan() || variance <= 0.0 {
            return Err(FitError::NoResidual { record: r + 1 });
        }
        *w = 1.0 / variance;
    }
    let weighted = solve(&rows, &weights, p);
    if weighted.theta.iter().any(|t| !t.is_finite()) {
        return Err(FitError::NotFinite);
    }
    // Weights are 1/s_r² (the noise estimated): the residuals' weighted variance is then
    // about 1, and its estimate scales the covariance (Seber & Wild 2.1.4).
    let chi2: f64 = rows.iter().map(|row| weights[row.0] * residual(row, &weighted.theta).powi(2)).sum();
    let sigma2 = chi2 / (n - p) as f64;
    let t = student_t_975((n - p) as f64);
    let estimates: Vec<Estimate> = free
        .iter()
        .enumerate()
        .map(|(j, q)| {
            let inflation = weighted.inflation[j];
            let identifiable = inflation.is_finite() && inflation <= MAX_VIF;
            let std_error = identifiable.then(|| (weighted.covariance[(j, j)] * sigma2).sqrt());
            let theta = weighted.theta[j];
            Estimate {
                name: q.name.clone(),
                term: q.term,
                estimate: theta,
                inflation,
                std_error,
                ci95: std_error.map(|s| (theta - t * s, theta + t * s)),
            }
        })
        .collect();
    let correlation = DMatrix::from_fn(p, p, |i, j| {
        let c = &weighted.covariance;
        c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt()
    });
    let record_fits = (0..records.len())
        .map(|r| {
            let residuals: Vec<f64> =
                rows.iter().filter(|row| row.0 == r).map(|row| residual(row, &weighted.theta)).collect();
            let rss: f64 = residuals.iter().map(|e| e * e).sum();
            RecordFit::of(rss, residuals.len(), &records[r].force, p as f64)
        })
        .collect();
    Ok(Fit { estimates, correlation, records: record_fits })
}

fn residual(row: &(usize, Vec<f64>, f64), theta: &DVector<f64>) -> f64 {
    row.2 - row.1.iter().zip(theta.iter()).map(|(phi, t)| phi * t).sum::<f64>()
}

/// A weighted solve: the estimates, (Xᵀ W X)⁻¹, and each column's inflation factor.
pub(crate) struct Solved {
    pub(crate) theta: DVector<f64>,
    pub(crate) covariance: DMatrix<f64>,
    pub(crate) inflation: Vec<f64>,
}

pub(crate) fn solve(rows: &[(usize, Vec<f64>, f64)], weights: &[f64], p: usize) -> Solved {
    let n = rows.len();
    let x = DMatrix::from_fn(n, p, |i, j| weights[rows[i].0].sqrt() * rows[i].1[j]);
    let y = DVector::from_fn(n, |i, _| weights[rows[i].0].sqrt() * rows[i].2);
    // Columns scaled to unit length: the singular values then measure dependence between
    // the columns, not their units (kg against N/m).
    let norms: Vec<f64> = (0..p).map(|j| x.column(j).norm()).collect();
    let scaled = DMatrix::from_fn(n, p, |i, j| if norms[j] > 0.0 { x[(i, j)] / norms[j] } else { 0.0 });
    let svd = scaled.svd(true, true);
    let (u, vt, s) = (svd.u.expect("asked for U"), svd.v_t.expect("asked for V^T"), svd.singular_values);
    // With unit columns, a parameter's inflation factor is Σ_k V_jk² / s_k² over the
    // singular directions. A direction with s_k below 1/√MAX_VIF makes every parameter loaded
    // on it not identifiable; it is left out of the solve (a pseudo-inverse), so that the
    // records' tiny departures from exact dependence (a derived acceleration's error against
    // −ω² x in a sine test) are not fitted with huge, cancelling coefficients that leak into
    // the identifiable parameters' estimates.
    let threshold = MAX_VIF.powf(-0.5);
    let kept: Vec<usize> = (0..s.len()).filter(|&k| s[k] >= threshold).collect();
    let uty = u.transpose() * &y;
    let mut scaled_theta = DVector::zeros(p);
    let mut scaled_cov = DMatrix::zeros(p, p);
    for &k in &kept {
        let vk = vt.row(k).transpose();
        scaled_theta += &vk * (uty[k] / s[k]);
        scaled_cov += &vk * vk.transpose() / (s[k] * s[k]);
    }
    let inflation: Vec<f64> = (0..p)
        .map(|j| {
            // Loaded on a dropped direction by more than 1e-3 (its share of the estimate is
            // then not resolved by the records): not identifiable, whatever the sum.
            let loaded = (0..s.len()).any(|k| !kept.contains(&k) && vt[(k, j)].abs() > 1e-3);
            if norms[j] == 0.0 || loaded {
                return f64::INFINITY;
            }
            (0..s.len())
                .map(|k| {
                    let v2 = vt[(k, j)] * vt[(k, j)];
                    if v2 == 0.0 {
                        0.0
                    } else {
                        v2 / (s[k] * s[k])
                    }
                })
                .sum()
        })
        .collect();
    let theta = DVector::from_fn(p, |j, _| if norms[j] > 0.0 { scaled_theta[j] / norms[j] } else { 0.0 });
    let covariance = DMatrix::from_fn(p, p, |i, j| {
        if norms[i] > 0.0 && norms[j] > 0.0 {
            scaled_cov[(i, j)] / (norms[i] * norms[j])
        } else {
            f64::INFINITY
        }
    });
    Solved { theta, covariance, inflation }
}

/// The χ² distribution's 95 % quantile on `nu` degrees of freedom, by Wilson and Hilferty's
/// cube-root normal approximation (1931; Abramowitz & Stegun 26.4.17): within 3 % of it at
/// one degree of freedom, 0.6 % from three on.
pub fn chi_square_95(nu: f64) -> f64 {
    let z: f64 = 1.644_853_626_951_472;
    let h = 2.0 / (9.0 * nu);
    nu * (1.0 - h + z * h.sqrt()).powi(3)
}

/// Student's t quantile at 0.975 on `nu` degrees of freedom, by the Cornish-Fisher expansion
/// about the normal quantile (Abramowitz & Stegun 26.7.5): within 1e-4 of it from 10 degrees
/// of freedom on (a fit has thousands).
pub fn student_t_975(nu: f64) -> f64 {
    let z: f64 = 1.959_963_984_540_054;
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * nu)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * nu * nu)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * nu.powi(3))
}
