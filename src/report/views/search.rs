//! What the views of a search read from its results (not a view): its objectives, variables
//! and convergence from the resolved inputs, a series' columns, and a one-objective search's
//! own columns (on its bound, starts agreed, converged). Shared by [`super::front`],
//! [`super::optima`] and [`super::fronts_compared`].

use crate::report::data;
use crate::report::ReportError;
use crate::results::{Series, StudyOutput};

/// A column of a study series' frame, nulls as NaN.
pub(super) use crate::report::data::plot_column as col;

pub(super) fn series<'o>(o: &'o StudyOutput, label: &str) -> Result<&'o Series, ReportError> {
    o.series
        .iter()
        .find(|s| s.label == label)
        .ok_or_else(|| data::data_err(o, format!("no `{label}` series")))
}

/// The objectives as (metric, maximised) from the resolved inputs.
pub(super) fn objectives(o: &StudyOutput) -> Vec<(String, bool)> {
    let list = o.inputs.get("objectives").and_then(|v| v.as_array()).cloned().unwrap_or_default();
    list.iter()
        .filter_map(|v| v.as_str())
        .filter_map(|t| t.split_once(' '))
        .map(|(sense, m)| (m.to_string(), sense == "maximise"))
        .collect()
}

/// The designs an NSGA-II search started from (`inputs.convergence.seeded`).
pub(super) fn seeded(o: &StudyOutput) -> Vec<String> {
    let list =
        o.inputs.pointer("/convergence/seeded").and_then(|v| v.as_array()).cloned().unwrap_or_default();
    list.iter().filter_map(|v| v.as_str().map(String::from)).collect()
}

/// Whether an NSGA-II front stopped growing before its generation cap; a study that does not
/// say (run before the stop existed) counts as not converged.
pub(super) fn converged(o: &StudyOutput) -> bool {
    o.inputs.pointer("/convergence/converged").and_then(|v| v.as_bool()).unwrap_or(false)
}

pub(super) fn variables(o: &StudyOutput) -> Vec<String> {
    o.inputs
        .get("variables")
        .and_then(|v| v.as_object())
        .map_or_else(Vec::new, |m| m.keys().cloned().collect())
}

/// A metric's axis label and factor from SI to its printed unit.
pub(super) fn metric_axis(name: &str) -> (String, f64, usize) {
    crate::quantity::metric(name).map_or((name.to_string(), 1.0, 4), |q| (q.axis(), q.scale, q.decimals))
}

/// What backs a one-objective search's answer, from its own columns (absent from older
/// results): whether each variable sits on its bound, how many polished starts agreed, and
/// whether it converged. One reading for the per-point optima and the single optimum.
pub(super) struct SearchBacking {
    pub on_bound: Vec<Option<Vec<f64>>>,
    pub starts: Option<Vec<f64>>,
    pub agreed: Option<Vec<f64>>,
    pub converged: Option<Vec<f64>>,
}

impl SearchBacking {
    pub(super) fn of(o: &StudyOutput, s: &Series, vars: &[String]) -> SearchBacking {
        let backing = |name: &str| col(o, s, name).ok();
        SearchBacking {
            on_bound: vars.iter().map(|v| backing(&format!("{v}.on_bound"))).collect(),
            starts: backing("starts"),
            agreed: backing("starts_agreed"),
            converged: backing("converged"),
        }
    }

    /// Variable `k`'s value `shown` in row `i`, "(on its bound)" where the box decides it.
    pub(super) fn variable(&self, k: usize, shown: String, i: usize) -> String {
        if self.on_bound[k].as_ref().is_some_and(|b| b[i] == 1.0) {
            format!("{shown} (on its bound)")
        } else {
            shown
        }
    }

    pub(super) fn headers(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.agreed.is_some() && self.starts.is_some() {
            out.push("Starts agreed".into());
        }
        if self.converged.is_some() {
            out.push("Converged".into());
        }
        out
    }

    /// Row `i`'s cells under [`Self::headers`]: "3 of 4", "yes".
    pub(super) fn cells(&self, i: usize) -> Vec<String> {
        let mut out = Vec::new();
        if let (Some(a), Some(s)) = (&self.agreed, &self.starts) {
            out.push(format!("{:.0} of {:.0}", a[i], s[i]));
        }
        if let Some(c) = &self.converged {
            out.push(if c[i] == 1.0 { "yes" } else { "no" }.into());
        }
        out
    }
}

/// An objective's value as minimised (a maximised one negated); its own inverse.
pub(super) fn minimised(maximise: bool, v: f64) -> f64 {
    if maximise {
        -v
    } else {
        v
    }
}
