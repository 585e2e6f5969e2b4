//! `View::IdentificationViews`: a device fitted to test-rig records. Per record, the measured
//! and fitted force over time with the residuals, and the force-displacement and
//! force-velocity loops; the apparent inertance and damping of each record's fundamental
//! against frequency, measured and fitted; the parameter table with intervals; the
//! correlations; the model comparison (AIC, BIC).
//!
//! Read from what an identification writes (`identify::task`): per model a statistics series
//! (long form, `Statistic` codes) and a samples series (`record`, `time`, `displacement`,
//! `velocity`, `acceleration`, `force`, `fitted_force`), the tidy table's parameter rows, and
//! `inputs.data` (the records in order), `inputs.units` (`<model>/<parameter>` to its unit).

use super::{Context, Shown, ViewType};
use crate::identify::task::{Failure, Statistic, Statistics};
use crate::report::data::{data_err, figure, plot_column, summary_numbers, summary_strings, table, Figure, Table};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, significant, slug};
use crate::report::ReportError;
use crate::results::{Series, StudyOutput};

/// The figures and tables of an identification: `models` by label, `records` by file, in the
/// order the study numbers them.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentificationViews {
    pub models: Vec<String>,
    pub records: Vec<String>,
    /// The device the records were made with, where the spec gives it (`truth:`).
    pub truth: Option<RigTruth>,
}

/// The rig's truth as the report shows it beside the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct RigTruth {
    /// The device, one line of YAML.
    pub device: String,
    /// Its values by `<model>/<parameter>`, for the fitted parameters it has.
    pub parameters: std::collections::BTreeMap<String, f64>,
    /// Its apparent inertance and damping [kg, N s/m] at each record, in the records' order.
    pub apparent: Vec<(f64, f64)>,
}

impl ViewType for IdentificationViews {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        let o = cx.output;
        let all = self
            .models
            .iter()
            .map(|m| ModelFit::read(o, m))
            .collect::<Result<Vec<_>, _>>()?;
        // A candidate that could not be fitted is listed in the tables, not drawn.
        let (fits, failed): (Vec<ModelFit<'_>>, Vec<ModelFit<'_>>) = all.into_iter().partition(|f| f.failure.is_none());
        if fits.is_empty() {
            return Err(data_err(o, "no model could be fitted to these records".to_string()));
        }
        let mut figures = Vec::new();
        for (r, record) in self.records.iter().enumerate() {
            figures.push(force_figure(cx, &fits, r, record)?);
            figures.extend(loop_figures(cx, &fits, r, record)?);
        }
        figures.push(apparent_figure(cx, &fits, &self.records, self.truth.as_ref())?);
        let mut tables = vec![parameter_table(o, &fits, &failed, self.truth.as_ref())?];
        if let Some(truth) = &self.truth {
            tables.push(apparent_table(o, &fits[0], &self.records, truth));
        }
        tables.extend(correlation_tables(o, &fits));
        tables.push(comparison_table(o, &fits, &failed, &self.records)?);
        Ok((figures, tables))
    }
}

/// One model's series, read.
struct ModelFit<'a> {
    label: &'a str,
    stats: Statistics,
    samples: &'a Series,
    /// Why it was not fitted, if it was not.
    failure: Option<Failure>,
}

impl<'a> ModelFit<'a> {
    fn read(o: &'a StudyOutput, model: &'a str) -> Result<ModelFit<'a>, ReportError> {
        let find = |label: &str| {
            o.series.iter().find(|s| s.label == label).ok_or_else(|| data_err(o, format!("no series `{label}`")))
        };
        let s = find(model)?;
        let c = |name: &str| plot_column(o, s, name);
        let stats = Statistics::new(&c("statistic")?, &c("row")?, &c("column")?, &c("value")?);
        let failure = stats.get(Statistic::Failure, 0, 0).and_then(Failure::from_code);
        Ok(ModelFit { label: model, stats, samples: find(&format!("{model}: samples"))?, failure })
    }

    fn record(&self, s: Statistic, r: usize) -> f64 {
        self.stats.get(s, r, 0).unwrap_or(f64::NAN)
    }

    /// Columns `names` of record `r`'s samples.
    fn columns(&self, o: &StudyOutput, r: usize, names: &[&str]) -> Result<Vec<Vec<f64>>, ReportError> {
        let record = plot_column(o, self.samples, "record")?;
        names
            .iter()
            .map(|n| {
                let all = plot_column(o, self.samples, n)?;
                Ok(all.into_iter().zip(&record).filter(|(_, &k)| k == r as f64).map(|(v, _)| v).collect())
            })
            .collect()
    }
}

/// The samples of the first `periods` periods of the drive from the record's first fitted sample.
fn window(time: &[f64], frequency: f64, periods: f64) -> usize {
    let end = time.first().copied().unwrap_or(0.0) + periods / frequency;
    time.iter().take_while(|&&t| t <= end).count()
}

fn force_figure(cx: &Context<'_>, fits: &[ModelFit<'_>], r: usize, record: &str) -> Result<Figure, ReportError> {
    let o = cx.output;
    let frequency = fits[0].record(Statistic::Frequency, r);
    let cols = fits[0].columns(o, r, &["time", "force"])?;
    let n = window(&cols[0], frequency, 2.0);
    let mut force = vec![Curve {
        label: "Measured".into(),
        points: cols[0].iter().zip(&cols[1]).take(n).map(|(&t, &f)| (t, f)).collect(),
        reference: false,
        points_only: false,
        key: None,
    }];
    let mut residuals = Vec::new();
    for fit in fits {
        let c = fit.columns(o, r, &["time", "force", "fitted_force"])?;
        force.push(Curve {
            label: format!("Fitted: {}", fit.label),
            points: c[0].iter().zip(&c[2]).take(n).map(|(&t, &f)| (t, f)).collect(),
            reference: false,
            points_only: false,
            key: None,
        });
        residuals.push(Curve {
            label: format!("Fitted: {}", fit.label),
            points: (0..c[0].len().min(n)).map(|i| (c[0][i], c[1][i] - c[2][i])).collect(),
            reference: false,
            points_only: false,
            key: None,
        });
    }
    let id = format!("{}-force-{}", slug(&o.name), r + 1);
    let chart = Chart {
        id: id.clone(),
        x_label: "Time t (s)".into(),
        layered: true,
        log_axes: false,
        x_ticks: Vec::new(),
        panels: vec![
            Panel { title: String::new(), y_label: "Force F (N)".into(), curves: force, markers: false },
            Panel {
                title: "Residuals".into(),
                y_label: "Measured − fitted force (N)".into(),
                curves: residuals,
                markers: false,
            },
        ],
    };
    let caption = format!(
        "{record} (drive {} Hz): measured and fitted force over the first two periods fitted, and the residuals",
        significant(frequency, 4)
    );
    let mut f = figure(cx.report, &id, "", caption, chart)?;
    f.notes.push(
        "The fitted force is the model's under the measured motion (velocity and acceleration from the record, \
         or derived from its displacement by the local polynomial); the record's first and last window of samples, \
         where a derived derivative is one-sided, are not fitted and not drawn."
            .into(),
    );
    Ok(f)
}

fn loop_figures(cx: &Context<'_>, fits: &[ModelFit<'_>], r: usize, record: &str) -> Result<Vec<Figure>, ReportError> {
    let o = cx.output;
    let frequency = fits[0].record(Statistic::Frequency, r);
    let cols = fits[0].columns(o, r, &["time", "displacement", "velocity", "force"])?;
    // One whole period, the last the record fits: past any start-up.
    let per = window(&cols[0], frequency, 1.0);
    let from = cols[0].len().saturating_sub(per);
    let measured = |x: usize, scale: f64| Curve {
        label: "Measured".into(),
        points: (from..cols[0].len()).map(|i| (cols[x][i] * scale, cols[3][i])).collect(),
        reference: false,
        points_only: true,
        key: None,
    };
    let (mut by_x, mut by_v) = (vec![measured(1, 1e3)], vec![measured(2, 1.0)]);
    for fit in fits {
        let c = fit.columns(o, r, &["displacement", "velocity", "fitted_force"])?;
        let curve = |x: usize, scale: f64| Curve {
            label: format!("Fitted: {}", fit.label),
            points: (from..c[0].len()).map(|i| (c[x][i] * scale, c[2][i])).collect(),
            reference: false,
            points_only: false,
            key: None,
        };
        by_x.push(curve(0, 1e3));
        by_v.push(curve(1, 1.0));
    }
    let mut out = Vec::new();
    for (what, x_label, curves) in [
        ("displacement", "Displacement x (mm)", by_x),
        ("velocity", "Velocity v (m/s)", by_v),
    ] {
        let id = format!("{}-{what}-loop-{}", slug(&o.name), r + 1);
        let chart = Chart {
            id: id.clone(),
            x_label: x_label.into(),
            layered: true,
            log_axes: false,
            x_ticks: Vec::new(),
            panels: vec![Panel { title: String::new(), y_label: "Force F (N)".into(), curves, markers: false }],
        };
        let caption =
            format!("{record}: force against {what} over the last period fitted, measured (the samples, as points) and fitted (lines)");
        out.push(figure(cx.report, &id, "", caption, chart)?);
    }
    Ok(out)
}

fn apparent_figure(
    cx: &Context<'_>,
    fits: &[ModelFit<'_>],
    records: &[String],
    truth: Option<&RigTruth>,
) -> Result<Figure, ReportError> {
    let o = cx.output;
    let mut order: Vec<usize> = (0..records.len()).collect();
    let f = |r: usize| fits[0].record(Statistic::Frequency, r);
    order.sort_by(|&a, &b| f(a).total_cmp(&f(b)));
    let curve = |label: String, fit: &ModelFit<'_>, s: Statistic| Curve {
        label,
        points: order.iter().map(|&r| (f(r), fit.record(s, r))).collect(),
        reference: false,
        points_only: false,
        key: None,
    };
    let mut b = vec![curve("Measured".into(), &fits[0], Statistic::MeasuredInertance)];
    let mut c = vec![curve("Measured".into(), &fits[0], Statistic::MeasuredDamping)];
    for fit in fits {
        b.push(curve(format!("Fitted: {}", fit.label), fit, Statistic::FittedInertance));
        c.push(curve(format!("Fitted: {}", fit.label), fit, Statistic::FittedDamping));
    }
    // The paper's prediction for each model with a variable inerter, beside what was fitted.
    let paper: Vec<&ModelFit<'_>> = fits.iter().filter(|f| f.stats.get(Statistic::PaperInertance, 0, 0).is_some()).collect();
    for &fit in &paper {
        let label = format!("Eqs 2-8 (the paper), flywheel as given: {}", fit.label);
        b.push(Curve { reference: true, ..curve(label.clone(), fit, Statistic::PaperInertance) });
        c.push(Curve { reference: true, ..curve(label, fit, Statistic::PaperDamping) });
    }
    if let Some(truth) = truth {
        let points = |pick: fn(&(f64, f64)) -> f64| order.iter().map(|&r| (f(r), pick(&truth.apparent[r]))).collect();
        let curve = |points| Curve { label: RIG_TRUTH.into(), points, reference: true, points_only: false, key: None };
        b.push(curve(points(|a| a.0)));
        c.push(curve(points(|a| a.1)));
    }
    let id = format!("{}-apparent", slug(&o.name));
    let chart = Chart {
        id: id.clone(),
        x_label: "Drive frequency f (Hz)".into(),
        layered: true,
        log_axes: false,
        x_ticks: Vec::new(),
        panels: vec![
            Panel { title: String::new(), y_label: "Apparent inertance b_app (kg)".into(), curves: b, markers: true },
            Panel { title: String::new(), y_label: "Apparent damping c_app (N s/m)".into(), curves: c, markers: true },
        ],
    };
    let caption = "Apparent inertance and damping of each record's fundamental, measured and fitted".to_string();
    let mut fig = figure(cx.report, &id, "", caption, chart)?;
    fig.notes.push(
        "With x(t) = Re(X e^{jωt}) and F(t) = Re(F e^{jωt}) the force the device transmits, b_app = −Re(F/X)/ω² and \
         c_app = Im(F/X)/ω, the fundamentals X and F fitted by least squares (cos, sin and a constant) over the \
         whole periods of each record's fitted samples, at its drive frequency (from the crossings of its mean, \
         refined to the frequency of the sine that fits the displacement best). For a parallel inerter b, damper c and spring k, \
         F/X = k − bω² + jcω: a spring lowers b_app by k/ω², Coulomb friction Fc adds 4Fc/(πωX) to c_app. \
         The fitted points are the same reading of the fitted force under the measured motion."
            .into(),
    );
    if let Some(truth) = truth {
        fig.notes.push(format!(
            "{RIG_TRUTH} (dashed): the same reading of the force of the device the records were made with (`truth:` in \
             the spec, {}), noise-free, under each record's measured motion.",
            truth.device
        ));
    }
    if !paper.is_empty() {
        fig.notes.push(
            "The paper's prediction (dashed): the describing function of the variable inerter alone, its flywheel as \
             the spec gives it (each fitted value at its start), under x = X sin(ωt) at each record's amplitude X (its \
             fundamental's) and drive frequency: F = b(ω_f) a with b from Eqs 2-8 at the flywheel speed \
             ω_f = 2π|v|/p, its fundamental read at 4,096 points a period. Its c_app is zero: the quasi-static \
             inertance dissipates nothing."
                .into(),
        );
    }
    Ok(fig)
}

/// Decimals that give `se` two significant digits (an estimate is printed to its standard
/// error's second digit).
fn decimals_of(se: f64) -> usize {
    if se > 0.0 && se.is_finite() {
        (1 - se.log10().floor() as i32).max(0) as usize
    } else {
        4
    }
}

/// The label of the rig's truth, in figures and tables.
const RIG_TRUTH: &str = "Rig's truth";

/// Per record its drive frequency, its measured apparent inertance and damping and the rig's
/// truth's (the numbers of the apparent figure's measured and dashed points).
fn apparent_table(o: &StudyOutput, fit: &ModelFit<'_>, records: &[String], truth: &RigTruth) -> Table {
    let rows = records
        .iter()
        .enumerate()
        .map(|(r, file)| {
            let (b, c) = truth.apparent[r];
            vec![
                file.clone(),
                significant(fit.record(Statistic::Frequency, r), 4),
                significant(fit.record(Statistic::MeasuredInertance, r), 4),
                significant(b, 4),
                significant(fit.record(Statistic::MeasuredDamping, r), 4),
                significant(c, 4),
            ]
        })
        .collect();
    let mut t = table(
        &format!("{}-apparent-truth", slug(&o.name)),
        "",
        "Apparent inertance and damping of each record, measured and the rig's truth",
        &[
            "Record",
            "Drive f (Hz)",
            "b_app, measured (kg)",
            "b_app, rig's truth (kg)",
            "c_app, measured (N s/m)",
            "c_app, rig's truth (N s/m)",
        ],
        rows,
    );
    t.notes.push(format!(
        "The rig's truth: the device the records were made with (`truth:`, {}), its noise-free force read as the \
         measured force is, under the same motion (its velocity and acceleration as the fit has them). Measured and \
         true differ by the load cell's noise and by what the derived velocity and acceleration miss of the rig's \
         exact ones.",
        truth.device
    ));
    t
}

fn parameter_table(
    o: &StudyOutput,
    fits: &[ModelFit<'_>],
    failed: &[ModelFit<'_>],
    truth: Option<&RigTruth>,
) -> Result<Table, ReportError> {
    let models = summary_strings(o, "model")?;
    let names = summary_strings(o, "parameter")?;
    let estimate = summary_numbers(o, "estimate")?;
    let se = summary_numbers(o, "std_error")?;
    let lo = summary_numbers(o, "ci95_low")?;
    let hi = summary_numbers(o, "ci95_high")?;
    let units = o.inputs.get("units");
    let bounds = o.inputs.get("bounds");
    let mut unidentified = false;
    let mut outside = Vec::new();
    let rows = (0..models.len())
        .map(|i| {
            let id = format!("{}/{}", models[i], names[i]);
            let unit = units.and_then(|u| u.get(&id)).and_then(|u| u.as_str()).unwrap_or("");
            let x = estimate[i].unwrap_or(f64::NAN);
            let (se_text, ci) = match (se[i], lo[i], hi[i]) {
                (Some(s), Some(l), Some(h)) => {
                    let d = decimals_of(s);
                    (fixed(s, d), format!("[{}, {}]", fixed(l, d), fixed(h, d)))
                }
                _ => {
                    unidentified = true;
                    ("-".into(), "not identifiable".into())
                }
            };
            let d = se[i].map_or(4, decimals_of);
            let shown = if se[i].is_some() { fixed(x, d) } else { significant(x, 4) };
            if let Some([l, h]) = bounds.and_then(|b| b.get(&id)).and_then(|b| serde_json::from_value::<[f64; 2]>(b.clone()).ok()) {
                if x < l || x > h {
                    outside.push(format!("{id} = {shown} {unit} is outside its bounds [{l}, {h}]"));
                }
            }
            let mut row = vec![models[i].clone(), names[i].clone(), unit.to_string(), shown, se_text, ci];
            if let Some(truth) = truth {
                row.push(truth.parameters.get(&id).map_or("-".into(), |&v| {
                    if se[i].is_some() {
                        fixed(v, d)
                    } else {
                        significant(v, 4)
                    }
                }));
            }
            row
        })
        .collect();
    let mut header = vec!["Model", "Parameter", "Unit", "Estimate", "Standard error", "95 % interval"];
    if truth.is_some() {
        header.push(RIG_TRUTH);
    }
    let mut t = table(
        &format!("{}-parameters", slug(&o.name)),
        "",
        "Fitted parameters: estimates, standard errors and 95 % intervals (SI units)",
        &header,
        rows,
    );
    if let Some(truth) = truth {
        t.notes.push(format!(
            "{RIG_TRUTH}: the value in the device the records were made with (`truth:` in the spec, {}); \
             \"-\" where that device has no such element.",
            truth.device
        ));
    }
    t.notes.push(
        "Weighted least squares on force over every sample of every record, each record weighted by the inverse of \
         its residual variance from an ordinary fit first (feasible generalised least squares). Standard errors from \
         (Xᵀ W X)⁻¹ scaled by the weighted residual variance (Seber & Wild 2.1), intervals from Student's t on n − p \
         degrees of freedom; each estimate printed to its standard error's second significant digit."
            .into(),
    );
    if unidentified {
        t.notes.push(format!(
            "\"not identifiable\": the other parameters' columns reproduce this one's (variance inflation factor over {}), \
             so these records cannot tell it apart from them and no interval is given; its estimate is one of many that \
             fit equally well. Records at other frequencies or amplitudes separate them.",
            significant(crate::identify::fit::MAX_VIF, 1)
        ));
    }
    for fit in fits {
        let evaluations = fit.stats.get(Statistic::Evaluations, 0, 0).unwrap_or(0.0);
        if evaluations > 0.0 {
            // The series device fits each record's initial node state; the others start their
            // hysteretic states from the record's periodic steady state (`identify::device`).
            let description = o.inputs.get("models").and_then(|m| m.get(fit.label)).and_then(|d| d.as_str());
            let starts = match (fit.stats.get(Statistic::Starts, 0, 0), fit.stats.get(Statistic::Starts, 1, 0)) {
                (Some(made), Some(agreed)) if made > 1.0 => {
                    let fractions: Vec<String> =
                        crate::identify::device::GAP_STARTS.iter().map(|f| f.to_string()).collect();
                    format!(
                        "; its gap was started at {made} values ({} of the smallest stroke), the fit of least \
                         residual kept: {agreed} of the {made} starts ended there",
                        fractions.join(", ")
                    )
                }
                _ => String::new(),
            };
            let backlash = format!(
                "the node behind the backlash starts each record in its periodic steady state (the fixed point of \
                 the map over one drive period, by Newton's method: the shooting method){starts}"
            );
            let states = if description.is_some_and(|d| d.contains("backlash(")) {
                backlash.as_str()
            } else if description.is_some_and(|d| d.starts_with("series(")) {
                "each record's initial state was fitted too"
            } else {
                "any hysteretic state starts where one period of the record's displacement from rest leaves it \
                 (the record taken to be in its periodic steady state)"
            };
            t.notes.push(format!(
                "{}: simulated under the measured motion and fitted by Levenberg-Marquardt (MINPACK's), which \
                 converged after {} residual evaluations (an unweighted pass, then each record weighted by its \
                 residual variance); {states}. Standard errors from the Jacobian at the optimum.",
                fit.label, evaluations
            ));
        }
    }
    t.notes.extend(outside);
    for fit in failed {
        if let Some(failure) = fit.failure {
            t.notes.push(format!("{}: not fitted: {}. The other models were fitted without it.", fit.label, failure.reason()));
        }
    }
    t.notes.push(format!(
        "The same numbers, unrounded: `inerterlab results {}` (a row per parameter) and `--fits` (a row per record and model).",
        o.name
    ));
    Ok(t)
}

fn correlation_tables(o: &StudyOutput, fits: &[ModelFit<'_>]) -> Vec<Table> {
    let Ok(models) = summary_strings(o, "model") else { return Vec::new() };
    let Ok(names) = summary_strings(o, "parameter") else { return Vec::new() };
    fits.iter()
        .enumerate()
        .filter_map(|(m, fit)| {
            let own: Vec<&String> =
                models.iter().zip(&names).filter(|(model, _)| model.as_str() == fit.label).map(|(_, n)| n).collect();
            if own.len() < 2 {
                return None;
            }
            let mut header = vec!["Parameter".to_string()];
            header.extend(own.iter().map(|n| n.to_string()));
            let rows = own
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    let mut row = vec![n.to_string()];
                    for j in 0..own.len() {
                        let identified = |k: usize| fit.stats.get(Statistic::Identifiable, k, 0) == Some(1.0);
                        row.push(match fit.stats.get(Statistic::Correlation, i, j) {
                            Some(r) if identified(i) && identified(j) => fixed(r, 3),
                            _ => "-".into(),
                        });
                    }
                    row
                })
                .collect();
            let refs: Vec<&str> = header.iter().map(String::as_str).collect();
            let mut t = table(
                &format!("{}-correlation-{}", slug(&o.name), m + 1),
                "",
                format!("{}: correlations of the estimates", fit.label),
                &refs,
                rows,
            );
            t.notes.push(
                "The covariance of the estimates scaled by their standard errors; near ±1, two parameters trade against \
                 each other in these records. \"-\": a parameter the records do not identify."
                    .into(),
            );
            Some(t)
        })
        .collect()
}

fn comparison_table(
    o: &StudyOutput,
    fits: &[ModelFit<'_>],
    failed: &[ModelFit<'_>],
    records: &[String],
) -> Result<Table, ReportError> {
    // Summed over records (each record's criterion is its own likelihood's): the lowest wins.
    let totals: Vec<(f64, f64)> = fits
        .iter()
        .map(|f| {
            (0..records.len()).fold((0.0, 0.0), |(a, b), r| (a + f.record(Statistic::Aic, r), b + f.record(Statistic::Bic, r)))
        })
        .collect();
    let best_aic = totals.iter().map(|t| t.0).fold(f64::INFINITY, f64::min);
    let best_bic = totals.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let mut header = vec!["Model".to_string()];
    for r in records {
        header.push(format!("Residual RMS, {r} (N)"));
        header.push(format!("NRMSE, {r} (%)"));
    }
    header.extend(["AIC".into(), "ΔAIC".into(), "BIC".into(), "ΔBIC".into()]);
    let rows = fits
        .iter()
        .zip(&totals)
        .map(|(f, (aic, bic))| {
            let mut row = vec![f.label.to_string()];
            for r in 0..records.len() {
                row.push(significant(f.record(Statistic::ResidualRms, r), 4));
                row.push(fixed(100.0 * f.record(Statistic::Nrmse, r), 3));
            }
            row.extend([fixed(*aic, 1), fixed(aic - best_aic, 1), fixed(*bic, 1), fixed(bic - best_bic, 1)]);
            row
        })
        .collect();
    let mut rows: Vec<Vec<String>> = rows;
    for f in failed {
        let mut row = vec![f.label.to_string()];
        row.extend(std::iter::repeat_n("not fitted".to_string(), header.len() - 1));
        rows.push(row);
    }
    let refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = table(&format!("{}-comparison", slug(&o.name)), "", "Model comparison", &refs, rows);
    t.notes.push(
        "Per record n ln(RSS/n) + 2p (AIC) and + p ln n (BIC), n its samples fitted and p the parameters fitted, summed \
         over the records; lower is better, and a difference (Δ, from the lowest) of 10 or more is strong evidence \
         against the higher (Burnham & Anderson 2002). NRMSE: the residual RMS over the measured force's range."
            .into(),
    );
    let _ = o;
    Ok(t)
}
