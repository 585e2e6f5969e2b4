//! An inerter with a series parasitic spring (the compliance of its screw, nut and mounts),
//! fitted by non-linear least squares with the device simulated under the measured
//! displacement: a device with an internal state, whose force is not linear in its parameters.
//!
//! The spring k joins the driven terminal (displacement x) to a node y, the inerter b the node
//! to the fixed terminal: F = k (x − y) = b ÿ. The node's state (y, ẏ) is integrated over each
//! record by the classical Runge-Kutta scheme at the sample interval, x between samples by the
//! four-point (cubic) interpolation of its samples (an error of order h⁴, as the scheme's).
//! Undamped, a free oscillation at √(k/b) never dies out, so a record cannot be assumed to start
//! at rest or in steady state: each record's initial y and ẏ are parameters too.
//!
//! The optimiser is MINPACK's Levenberg-Marquardt (Moré 1978) as the `levenberg-marquardt`
//! crate ports it; the Jacobian by central differences. Started from the closed form of the
//! apparent inertances (1/b_app = 1/b − ω²/k for this device, a line in ω² through the records'
//! fundamentals), each record weighted by its residual variance after a first unweighted fit
//! (as `fit` does), the covariance (Jᵀ W J)⁻¹ σ² at the optimum by the same solve as the linear
//! fit's, so its identifiability and intervals are read alike.

use super::apparent::{fundamental, inertance_and_damping};
use super::fit::{solve, student_t_975, MAX_VIF};
use super::records::Record;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};

/// The force of the series spring-inerter under `record`'s displacement, from the node's state
/// (y0, u0) at the first sample.
pub fn simulate(record: &Record, k: f64, b: f64, y0: f64, u0: f64) -> Vec<f64> {
    let x = &record.displacement;
    let n = x.len();
    let h = record.interval();
    // x halfway between samples i and i + 1: cubic through four samples, quadratic at the ends.
    let mid = |i: usize| -> f64 {
        if i >= 1 && i + 2 < n {
            (-x[i - 1] + 9.0 * x[i] + 9.0 * x[i + 1] - x[i + 2]) / 16.0
        } else if i + 2 < n {
            (3.0 * x[i] + 6.0 * x[i + 1] - x[i + 2]) / 8.0
        } else {
            (-x[i - 1] + 6.0 * x[i] + 3.0 * x[i + 1]) / 8.0
        }
    };
    let w2 = k / b;
    let accel = |xd: f64, y: f64| w2 * (xd - y);
    let (mut y, mut u) = (y0, u0);
    let mut force = Vec::with_capacity(n);
    force.push(k * (x[0] - y));
    for i in 0..n - 1 {
        let xm = mid(i);
        let (k1y, k1u) = (u, accel(x[i], y));
        let (k2y, k2u) = (u + 0.5 * h * k1u, accel(xm, y + 0.5 * h * k1y));
        let (k3y, k3u) = (u + 0.5 * h * k2u, accel(xm, y + 0.5 * h * k2y));
        let (k4y, k4u) = (u + h * k3u, accel(x[i + 1], y + h * k3y));
        y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        force.push(k * (x[i + 1] - y));
    }
    force
}

/// A fitted parameter of the series device: its estimate and, where identifiable, its
/// standard error and 95 % interval.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearEstimate {
    pub name: String,
    pub estimate: f64,
    pub inflation: f64,
    pub std_error: Option<f64>,
    pub ci95: Option<(f64, f64)>,
}

/// The fit: k [N/m], b [kg], then each record's initial y [m] and ẏ [m/s]; how the optimiser
/// stopped, how many residual evaluations it made, each record's residual RMS [N].
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesFit {
    pub estimates: Vec<NonlinearEstimate>,
    /// Correlation of the estimates, in their order.
    pub correlation: DMatrix<f64>,
    pub termination: String,
    pub converged: bool,
    pub evaluations: usize,
    pub residual_rms: Vec<f64>,
}

/// Why a series fit gave nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeriesError {
    #[error("the starting values from the apparent inertances are not usable: {0}")]
    Start(String),
    #[error("the optimiser stopped without converging: {0}")]
    NotConverged(String),
}

/// The least-squares problem: residuals (measured − simulated force) × √weight, record by record.
struct Problem<'a> {
    records: &'a [Record],
    weights: Vec<f64>,
    theta: DVector<f64>,
    /// Each parameter's scale, for the difference steps.
    scale: Vec<f64>,
}

impl Problem<'_> {
    fn residuals_at(&self, theta: &DVector<f64>) -> DVector<f64> {
        let mut out = Vec::new();
        for (r, record) in self.records.iter().enumerate() {
            let f = simulate(record, theta[0], theta[1], theta[2 + 2 * r], theta[3 + 2 * r]);
            let w = self.weights[r].sqrt();
            out.extend(record.force.iter().zip(&f).map(|(m, s)| w * (m - s)));
        }
        DVector::from_vec(out)
    }

    fn jacobian_at(&self, theta: &DVector<f64>) -> DMatrix<f64> {
        let m = self.records.iter().map(|r| r.time.len()).sum();
        let mut j = DMatrix::zeros(m, theta.len());
        for c in 0..theta.len() {
            let step = 1e-6 * theta[c].abs().max(self.scale[c]);
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[c] += step;
            down[c] -= step;
            // d(residual)/dθ = −d(simulated)/dθ.
            let d = (self.residuals_at(&up) - self.residuals_at(&down)) / (2.0 * step);
            j.set_column(c, &d);
        }
        j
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

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.residuals_at(&self.theta);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let j = self.jacobian_at(&self.theta);
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// The start: k and b from the records' apparent inertances at their drive frequencies
/// (`frequencies` [Hz]), 1/b_app = 1/b − ω²/k fitted as a line in ω²; each record's node state
/// from the steady state, y = x − F/k (the fundamentals of x and F at the first sample).
fn start(records: &[Record], frequencies: &[f64]) -> Result<Vec<f64>, SeriesError> {
    if records.len() < 2 {
        return Err(SeriesError::Start("two records at different frequencies are needed".into()));
    }
    let points: Vec<(f64, f64)> = records
        .iter()
        .zip(frequencies)
        .map(|(r, &f)| {
            let w = 2.0 * std::f64::consts::PI * f;
            let (b_app, _) = inertance_and_damping(&r.time, &r.displacement, &r.force, f);
            (w * w, 1.0 / b_app)
        })
        .collect();
    let n = points.len() as f64;
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let (b, k) = (1.0 / (my - slope * mx), -1.0 / slope);
    if !(b > 0.0 && k > 0.0 && b.is_finite() && k.is_finite()) {
        return Err(SeriesError::Start(format!(
            "b = {b} kg, k = {k} N/m from 1/b_app against ω²: the records do not look like a series spring and inerter"
        )));
    }
    let mut theta = vec![k, b];
    for (r, &f) in records.iter().zip(frequencies) {
        let w = 2.0 * std::f64::consts::PI * f;
        let (xf, ff) = (fundamental(&r.time, &r.displacement, f), fundamental(&r.time, &r.force, f));
        let y = xf - ff / k;
        let phase = nalgebra::Complex::new(0.0, w * r.time[0]).exp();
        theta.push((y * phase).re);
        theta.push((y * nalgebra::Complex::new(0.0, w) * phase).re);
    }
    Ok(theta)
}

/// Fits k and b (and each record's initial node state) to `records`, sine tests at
/// `frequencies` [Hz].
pub fn fit_series(records: &[Record], frequencies: &[f64]) -> Result<SeriesFit, SeriesError> {
    let theta0 = start(records, frequencies)?;
    let mut scale = vec![theta0[0], theta0[1]];
    for (r, &f) in records.iter().zip(frequencies) {
        let amplitude = r.displacement.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-9);
        scale.push(amplitude);
        scale.push(amplitude * 2.0 * std::f64::consts::PI * f);
    }
    let lm = LevenbergMarquardt::new();
    let mut problem =
        Problem { records, weights: vec![1.0; records.len()], theta: DVector::from_vec(theta0), scale };
    let mut evaluations = 0;
    let mut last = None;
    // Unweighted, then each record weighted by the inverse of its residual variance.
    for pass in 0..2 {
        let (solved, report) = lm.minimize(problem);
        problem = solved;
        evaluations += report.number_of_evaluations;
        if pass == 0 {
            let residuals = problem.residuals_at(&problem.theta);
            let mut at = 0;
            for (r, record) in records.iter().enumerate() {
                let n = record.time.len();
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
        return Err(SeriesError::NotConverged(format!("{termination:?}")));
    }
    // The covariance at the optimum: the linearised problem's, as the linear fit reads it.
    let theta = problem.theta.clone();
    let j = problem.jacobian_at(&theta);
    let e = problem.residuals_at(&theta);
    let p = theta.len();
    let mut record_of = Vec::with_capacity(e.len());
    for (r, record) in records.iter().enumerate() {
        record_of.extend(std::iter::repeat_n(r, record.time.len()));
    }
    // Rows already weighted (residuals and Jacobian scaled by √w): weight 1 in the solve.
    let rows: Vec<(usize, Vec<f64>, f64)> =
        (0..e.len()).map(|i| (record_of[i], j.row(i).iter().map(|v| -v).collect(), e[i])).collect();
    let linear = solve(&rows, &vec![1.0; records.len()], p);
    let dof = (e.len() - p) as f64;
    let sigma2 = e.norm_squared() / dof;
    let t = student_t_975(dof);
    let mut names = vec!["k".to_string(), "b".to_string()];
    for r in 0..records.len() {
        names.push(format!("y0.{}", r + 1));
        names.push(format!("v0.{}", r + 1));
    }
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
    let residual_rms = records
        .iter()
        .enumerate()
        .map(|(r, record)| {
            let n = record.time.len();
            let rss = e.rows(at, n).iter().map(|v| v * v).sum::<f64>() / problem.weights[r];
            at += n;
            (rss / n as f64).sqrt()
        })
        .collect();
    let c = &linear.covariance;
    let correlation = DMatrix::from_fn(p, p, |i, j| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt());
    Ok(SeriesFit {
        estimates,
        correlation,
        termination: format!("{termination:?}"),
        converged,
        evaluations,
        residual_rms,
    })
}
