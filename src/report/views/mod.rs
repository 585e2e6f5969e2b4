//! The view layer: every way a report can show a study, one file per view type, all behind
//! the one list in [`views!`] below.
//!
//! A study kind offers views ([`View`], typed data: which metrics against which input, which
//! table); the report interprets each through its type's [`ViewType::show`] with one shared
//! [`Context`] (the study's output, the other studies of its report, the report's name), as
//! mdBook hands every renderer one `RenderContext`. No view names a study kind: a view reads
//! the tidy table and series the kind wrote (`results.rs` documents their shapes), so any kind
//! that writes those may offer it.
//!
//! Adding a view type is one new file here with a type implementing [`ViewType`], and one line
//! in the list. The kind that offers it names it in its `views` (`study::Assembled::views`).

use super::data::{data_err, summary_numbers, summary_strings, Figure, StudySection, Table};
use super::ReportError;
use crate::results::StudyOutput;
use std::cell::OnceCell;

mod search;

/// What a view shows: its figures and its tables, in order.
pub(crate) type Shown = (Vec<Figure>, Vec<Table>);

/// One view type: typed data that shows itself from the shared context.
pub trait ViewType {
    /// The view's figures and tables of the study `cx.output`.
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError>;

    /// Sections of their own, after the studies' (a view that sets several studies side by
    /// side); none by default.
    fn sections(&self, _cx: &Context<'_>) -> Result<Vec<StudySection>, ReportError> {
        Ok(Vec::new())
    }
}

/// The list: each line a view type, its variant in [`View`] and the file (module) it lives in.
/// Generates the modules, the [`View`] enum, `From` each type, and the dispatch to
/// [`ViewType::show`].
macro_rules! views {
    ($($(#[$doc:meta])* $variant:ident($module:ident),)*) => {
        $(pub mod $module;)*

        /// One way of showing a study, as its kind offers it: plain data the report interprets
        /// without knowing the study's kind (quantities by name, `quantity::metric` gives their
        /// units and precision).
        #[derive(Debug, Clone, PartialEq)]
        pub enum View {
            $($(#[$doc])* $variant($module::$variant),)*
        }

        $(impl From<$module::$variant> for View {
            fn from(view: $module::$variant) -> View {
                View::$variant(view)
            }
        })*

        impl View {
            /// The view's type, to show it.
            pub fn view_type(&self) -> &dyn ViewType {
                match self {
                    $(View::$variant(view) => view,)*
                }
            }
        }
    };
}

views! {
    /// Metrics against an input: a panel per metric, a curve per configuration.
    Against(against),
    /// Every row of the tidy table and these metrics.
    Summary(summary),
    /// Metrics beside each row's difference from the reference configuration.
    Differences(differences),
    /// Time plots of the series.
    TimePlots(time_plots),
    /// The road each run met.
    RoadFigures(road),
    /// Ride comfort (ISO 2631-1) and road holding.
    RideComfort(ride_comfort),
    /// Inertance against rotational speed, a curve per flywheel design.
    InertanceCurves(inertance_curves),
    /// Time plots of named configurations, their transient and RMS measures.
    StepResponse(step_response),
    /// Summary metrics against each parameter's value, a figure per parameter.
    ParameterCurves(parameter_curves),
    /// A search's result: its front (or one optimum), its convergence, its designs.
    Front(front),
    /// A search's per-point optima against its swept input.
    Optima(optima),
    /// The fronts of a report's searches that share objectives, vehicle and road.
    FrontsCompared(fronts_compared),
    /// A comparison's per-point optima: every configuration against the swept input, per objective.
    OptimaCompared(optima_compared),
    /// Gains against frequency and the H2 measures.
    FrequencyResponse(frequency_response),
    /// Each input's elasticity on each output.
    Elasticities(elasticities),
    /// A device fitted to test-rig records: forces, loops, apparent b and c, parameters, models.
    IdentificationViews(identification),
}

/// What every view is shown with: the study, the report it is in, and (read once, when a view
/// asks) the tidy table's configurations and varied inputs.
pub struct Context<'a> {
    /// The study shown.
    pub output: &'a StudyOutput,
    /// Every study of the report, in report order (`output` among them), for views that set
    /// studies side by side.
    pub group: &'a [&'a StudyOutput],
    /// The report's name: figure files go to `<report>/<id>.svg`.
    pub report: &'a str,
    tabular: OnceCell<Tabular<'a>>,
}

/// The tidy table's configuration of each row and each varied input's column, in `vary:` order.
pub struct Tabular<'a> {
    pub configs: Vec<String>,
    pub inputs: Vec<(&'a String, Vec<Option<f64>>)>,
}

impl<'a> Context<'a> {
    pub fn new(output: &'a StudyOutput, group: &'a [&'a StudyOutput], report: &'a str) -> Context<'a> {
        Context { output, group, report, tabular: OnceCell::new() }
    }

    /// The tidy table's configurations and varied inputs, read on first use (only the views of
    /// a tidy table of runs need them, and only such a table has them).
    pub fn tabular(&self) -> Result<&Tabular<'a>, ReportError> {
        if let Some(t) = self.tabular.get() {
            return Ok(t);
        }
        let o = self.output;
        let configs = summary_strings(o, "configuration")?;
        let inputs =
            o.varied.iter().map(|p| Ok((p, varied_numbers(o, p)?))).collect::<Result<_, ReportError>>()?;
        Ok(self.tabular.get_or_init(|| Tabular { configs, inputs }))
    }

    /// An error about the shown study's data.
    pub fn error(&self, reason: impl Into<String>) -> ReportError {
        data_err(self.output, reason)
    }
}

/// A varied input's column as numbers; a named input's (`vehicle.preset`, a text column) as
/// each name's place among the study's `inputs.vary` names, the values its labels are keyed by.
pub(crate) fn varied_numbers(o: &StudyOutput, path: &str) -> Result<Vec<Option<f64>>, ReportError> {
    let Some(names) = crate::report::data::varied_names(o, path) else { return summary_numbers(o, path) };
    let cells = crate::report::data::summary_strings(o, path)?;
    Ok(cells.iter().map(|c| names.iter().position(|n| n == c).map(|i| i as f64)).collect())
}

/// The figures and tables of every view the study offers, in its order.
pub fn show_all(cx: &Context<'_>) -> Result<Shown, ReportError> {
    let (mut figures, mut tables) = (Vec::new(), Vec::new());
    for view in &cx.output.views {
        let (f, t) = view.view_type().show(cx)?;
        figures.extend(f);
        tables.extend(t);
    }
    Ok((figures, tables))
}

/// The sections the views of a report's studies add after the studies' own, in report order.
pub fn sections_all(group: &[&StudyOutput], report: &str) -> Result<Vec<StudySection>, ReportError> {
    let mut out = Vec::new();
    for o in group {
        let cx = Context::new(o, group, report);
        for view in &o.views {
            out.extend(view.view_type().sections(&cx)?);
        }
    }
    Ok(out)
}

/// The numbers with a decimal point in `sentence` that no cell of `tables` prints (a cell's
/// number, or a number in it: "1.2345", "0.6170 (-3.48 %)") and no note under them (the levels
/// a column is read at): the rule that a sentence quoting a table takes each value from it,
/// not from a formatting of its own. Counts (integers) are the sentence's own.
pub fn numbers_not_quoted(sentence: &str, tables: &[&Table]) -> Vec<String> {
    let numbers = |text: &str| -> Vec<String> {
        text.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+'))
            .map(|w| w.trim_matches(|c| c == '.' || c == '+').trim_start_matches('-').to_string())
            .filter(|w| w.contains('.') && w.parse::<f64>().is_ok())
            .collect()
    };
    let printed: std::collections::HashSet<String> = tables
        .iter()
        .flat_map(|t| t.rows.iter().chain(&t.all_rows).flatten().chain(&t.notes))
        .flat_map(|cell| numbers(cell))
        .collect();
    numbers(sentence).into_iter().filter(|n| !printed.contains(n)).collect()
}

/// Of [`numbers_not_quoted`], those a cell of `tables` prints at other digits (the sentence's
/// number is the cell's value rounded otherwise: "264.6" beside a cell "264.64"): a value the
/// table gives, quoted unlike it. A number of a sentence's own working (a term of a sum, a
/// value no cell holds) is not one.
pub fn numbers_requoted(sentence: &str, tables: &[&Table]) -> Vec<String> {
    let cells: Vec<f64> = tables
        .iter()
        .flat_map(|t| t.rows.iter().chain(&t.all_rows).flatten())
        .flat_map(|cell| cell.split(|c: char| c.is_whitespace() || c == '(' || c == ')'))
        .filter_map(|w| w.trim_start_matches('+').trim_start_matches('-').parse::<f64>().ok())
        .collect();
    numbers_not_quoted(sentence, tables)
        .into_iter()
        .filter(|n| {
            let decimals = n.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
            let half = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9);
            // A zero is the same at any digits.
            n.parse::<f64>().is_ok_and(|x| x != 0.0 && cells.iter().any(|c| (c - x).abs() <= half))
        })
        .collect()
}
