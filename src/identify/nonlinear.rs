//! Weighted non-linear least squares on force, for devices whose force is not linear in their
//! parameters or that have internal states (a series spring, the variable inerter's flywheel,
//! hysteretic friction): the device simulated under the measured motion at each trial of the
//! parameters, its force compared with the measured one sample by sample.
//!
//! The optimiser is MINPACK's Levenberg-Marquardt (Moré 1978) as the `levenberg-marquardt`
//! crate ports it; the Jacobian by central differences. Each record is weighted by its residual
//! variance after a first unweighted fit (as the linear fit does), the covariance (Jᵀ W J)⁻¹ σ²
//! at the optimum by the same solve as the linear fit's ([`super::fit`]), so its identifiability
//! and intervals are read alike. Bounds are not imposed: an estimate outside its bounds is said so.

use super::fit::{solve, student_t_975, MAX_VIF};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};

/// A fitted parameter: its estimate and, where identifiable, its standard error and 95 %
/// interval.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearEstimate {
    pub name: String,
    pub estimate: f64,
    pub inflation: f64,
    pub std_error: Option<f64>,
    pub ci95: Option<(f64, f64)>,
}

/// The fit: the estimates in the order given, how the optimiser stopped, how many residual
/// evaluations it made, each record's residual RMS [N].
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearFit {
    pub estimates: Vec<NonlinearEstimate>,
    /// Correlation of the estimates, in their order.
    pub correlation: DMatrix<f64>,
    pub termination: String,
    pub converged: bool,
    pub evaluations: usize,
    pub residual_rms: Vec<f64>,
    /// Of several starts (a backlash's gaps, `super::device::fit_device`): how many were
    /// made, and how many ended at this optimum; (1, 1) for one start.
    pub starts: (usize, usize),
}

/// Why a non-linear fit gave nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NonlinearError {
    #[error("the starting values are not usable: {0}")]
    Start(String),
    #[error("the optimiser stopped without converging: {0}")]
    NotConverged(String),
}

/// Each residual of a trial the device cannot be formed at [N √weight]: far above any cost.
const REJECTED: f64 = 1e100;

/// Each record's simulated force over its fitted samples at the parameters; `None` where the
/// device cannot be formed or its force is not finite there.
pub type Simulate<'a> = dyn Fn(&[f64]) -> Option<Vec<Vec<f64>>> + 'a;

/// The least-squares problem: residuals (measured − simulated force) × √weight, record by record.
struct Problem<'a> {
    measured: &'a [&'a [f64]],
    simulate: &'a Simulate<'a>,
    weights: Vec<f64>,
    theta: DVector<f64>,
    /// Each parameter's scale, for the difference steps.
    scale: Vec<f64>,
}

impl Problem<'_> {
    fn residuals_at(&self, theta: &DVector<f64>) -> Option<DVector<f64>> {
        let simulated = (self.simulate)(theta.as_slice())?;
        let mut out = Vec::with_capacity(self.measured.iter().map(|m| m.len()).sum());
        for (r, (m, s)) in self.measured.iter().zip(&simulated).enumerate() {
            let w = self.weights[r].sqrt();
            out.extend(m.iter().zip(s).map(|(m, s)| w * (m - s)));
        }
        out.iter().all(|v| v.is_finite()).then(|| DVector::from_vec(out))
    }

    fn jacobian_at(&self, theta: &DVector<f64>) -> Option<DMatrix<f64>> {
        let m = self.measured.iter().map(|r| r.len()).sum();
        let mut j = DMatrix::zeros(m, theta.len());
        for c in 0..theta.len() {
            let step = 1e-6 * theta[c].abs().max(self.scale[c]);
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[c] += step;
            down[c] -= step;
            // d(residual)/dθ = −d(simulated)/dθ.
            let d = (self.residuals_at(&up)? - self.residuals_at(&down)?) / (2.0 * step);
            j.set_column(c, &d);
        }
        Some(j)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.theta.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.theta.clone()
    }

    /// A trial where the device cannot be formed (a contact stiffness stepped below zero) is a
    /// step too far, not the fit's end: its residuals are huge, so the optimiser rejects it
    /// and shortens its step, as for any step that raises the cost.
    fn residuals(&self) -> Option<DVector<f64>> {
        let m = self.measured.iter().map(|r| r.len()).sum();
        Some(self.residuals_at(&self.theta).unwrap_or_else(|| DVector::from_element(m, REJECTED)))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobian_at(&self.theta)
    }
}

/// Fits `theta0` (named `names`, of scales `scale` for the difference steps) so that
/// `simulate` reproduces `measured`, each record's force over its fitted samples.
pub fn least_squares(
    measured: &[&[f64]],
    simulate: &Simulate<'_>,
    theta0: Vec<f64>,
    scale: Vec<f64>,
    names: Vec<String>,
) -> Result<NonlinearFit, NonlinearError> {
    let records = measured.len();
    let p = theta0.len();
    let mut problem = Problem {
        measured,
        simulate,
        weights: vec![1.0; records],
        theta: DVector::from_vec(theta0),
        scale: scale.iter().map(|s| if *s > 0.0 && s.is_finite() { *s } else { 1.0 }).collect(),
    };
    if problem.residuals_at(&problem.theta).is_none() {
        return Err(NonlinearError::Start(
            "the device's force is not finite at the starting values (give `initial` values)".into(),
        ));
    }
    let lm = LevenbergMarquardt::new();
    let mut evaluations = 0;
    let mut last = None;
    // Unweighted, then each record weighted by the inverse of its residual variance.
    for pass in 0..2 {
        let (solved, report) = lm.minimize(problem);
        problem = solved;
        evaluations += report.number_of_evaluations;
        if pass == 0 {
            let Some(residuals) = problem.residuals_at(&problem.theta) else {
                return Err(NonlinearError::NotConverged(format!("{:?}", report.termination)));
            };
            let mut at = 0;
            for (r, m) in measured.iter().enumerate() {
                let n = m.len();
                let variance = residuals.rows(at, n).iter().map(|e| e * e).sum::<f64>() / n as f64;
                problem.weights[r] = if variance > 0.0 { 1.0 / variance } else { 1.0 };
                at += n;
            }
        }
        last = Some(report.termination);
    }
    let termination = last.expect("two passes");
    let converged = matches!(
        termination,
        TerminationReason::Converged { .. }
            | TerminationReason::Orthogonal
            | TerminationReason::ResidualsZero
    );
    if !converged {
        return Err(NonlinearError::NotConverged(format!("{termination:?}")));
    }
    // The covariance at the optimum: the linearised problem's, as the linear fit reads it.
    let theta = problem.theta.clone();
    let not_finite = || NonlinearError::NotConverged("the force is not finite at the optimum".into());
    let j = problem.jacobian_at(&theta).ok_or_else(not_finite)?;
    let e = problem.residuals_at(&theta).ok_or_else(not_finite)?;
    let mut record_of = Vec::with_capacity(e.len());
    for (r, m) in measured.iter().enumerate() {
        record_of.extend(std::iter::repeat_n(r, m.len()));
    }
    // Rows already weighted (residuals and Jacobian scaled by √w): weight 1 in the solve.
    let rows: Vec<(usize, Vec<f64>, f64)> =
        (0..e.len()).map(|i| (record_of[i], j.row(i).iter().map(|v| -v).collect(), e[i])).collect();
    let linear = solve(&rows, &vec![1.0; records], p);
    let dof = (e.len() - p) as f64;
    let sigma2 = e.norm_squared() / dof;
    let t = student_t_975(dof);
    let estimates = names
        .into_iter()
        .enumerate()
        .map(|(c, name)| {
            let inflation = linear.inflation[c];
            let std_error = (inflation.is_finite() && inflation <= MAX_VIF)
                .then(|| (linear.covariance[(c, c)] * sigma2).sqrt());
            NonlinearEstimate {
                name,
                estimate: theta[c],
                inflation,
                std_error,
                ci95: std_error.map(|s| (theta[c] - t * s, theta[c] + t * s)),
            }
        })
        .collect();
    let mut at = 0;
    let residual_rms = measured
        .iter()
        .enumerate()
        .map(|(r, m)| {
            let n = m.len();
            let rss = e.rows(at, n).iter().map(|v| v * v).sum::<f64>() / problem.weights[r];
            at += n;
            (rss / n as f64).sqrt()
        })
        .collect();
    let c = &linear.covariance;
    let correlation = DMatrix::from_fn(p, p, |i, j| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt());
    Ok(NonlinearFit {
        estimates,
        correlation,
        termination: format!("{termination:?}"),
        converged,
        evaluations,
        residual_rms,
        starts: (1, 1),
    })
}
