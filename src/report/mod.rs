//! The report layer: turns the `StudyOutput`s of a run into HTML and Markdown reports.
//!
//! Like mdBook, data and rendering are kept apart. [`data`] builds a serializable
//! [`data::ReportData`] from the outputs (every number already formatted at its printed
//! precision, figures as SVG strings); [`render`] hands it to minijinja templates read at run
//! time from a directory (`templates/` by default), which only lay it out. Outputs are grouped
//! by `StudyOutput::report`, each group a report of one section per study, so a user's own
//! study gets a report without writing Rust. Between the two, as mdBook's preprocessors do,
//! each [`AddOn`] of [`ADD_ONS`] that takes part in a report receives its generic data and adds
//! to it (its own parts, numbering, columns beside ours, its template).
//!
//! Output is deterministic: the same outputs give byte-identical files (no timestamps, sorted
//! groups, fixed number formatting).

pub mod data;
pub mod format;
pub mod glossary;
pub mod layout;
pub mod paper;
pub mod render;
pub mod views;

use crate::results::StudyOutput;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where templates are looked for when no directory is given (relative to the working directory).
pub const DEFAULT_TEMPLATES_DIR: &str = "templates";

/// An add-on: receives a report as the generic views made it and adds to it or rearranges it,
/// as an mdBook preprocessor receives the book. It reads the same outputs and never runs a
/// simulation of its own (what it needs is planned by a kind, and cached, like any task).
pub trait AddOn: Sync {
    /// Whether it takes part in the report `name` of `group`.
    fn applies(&self, name: &str, group: &[&StudyOutput]) -> bool;
    /// Adds to the generic `report` of `group`.
    fn run(&self, report: &mut data::ReportData, group: &[&StudyOutput]) -> Result<(), ReportError>;
    /// Its own templates (file name, text), built in beside the generic ones.
    fn templates(&self) -> &'static [(&'static str, &'static str)] {
        &[]
    }
}

/// The list: every add-on, run in this order on each report it takes part in.
pub const ADD_ONS: &[&dyn AddOn] = &[&paper::Paper];

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A study's data does not have the shape `results.rs` documents.
    #[error("study `{study}`: {reason}")]
    Data { study: String, reason: String },
    /// plotters could not draw a figure.
    #[error("figure `{figure}`: {reason}")]
    Plot { figure: String, reason: String },
    /// The templates directory could not be read.
    #[error("templates directory `{}`: {source}", path.display())]
    TemplatesDir { path: PathBuf, source: std::io::Error },
    /// A template failed to parse or render (the message names the template and line).
    #[error("template `{name}`: {source:#}")]
    Template { name: String, source: minijinja::Error },
    /// A template ran out of fuel: an endless or runaway loop.
    #[error("template `{name}` took more than {fuel} steps to render (an endless or runaway loop?)")]
    TooMuchWork { name: String, fuel: u64 },
    /// A report file could not be written.
    #[error("writing `{}`: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

/// Renders every report of a run with the templates of `templates_dir` when it exists (a
/// project's own `templates/`, wherever the run was started) and otherwise with the built-in
/// copies, so a run from any directory still gets its reports. Returns the files written, in
/// a stable order.
pub fn render_reports_or_builtin(
    outputs: &[StudyOutput],
    reports_dir: &Path,
    templates_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    if templates_dir.is_dir() {
        render_reports_with(outputs, reports_dir, templates_dir)
    } else {
        render_with_env(&render::builtin_environment()?, outputs, reports_dir)
    }
}

/// As [`render_reports_or_builtin`], with templates read from `templates_dir` only.
pub fn render_reports_with(
    outputs: &[StudyOutput],
    reports_dir: &Path,
    templates_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    render_with_env(&render::environment(templates_dir)?, outputs, reports_dir)
}

fn render_with_env(
    env: &minijinja::Environment<'_>,
    outputs: &[StudyOutput],
    reports_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    for report in build_reports(outputs)? {
        written.extend(render::write_report(env, &report, reports_dir)?);
    }
    Ok(written)
}

/// The data of every report of a run, in report-name order: what the templates receive, and
/// what `snapshot` files the printed numbers of.
pub fn build_reports(outputs: &[StudyOutput]) -> Result<Vec<data::ReportData>, ReportError> {
    group_by_report(outputs).into_iter().map(|(name, group)| build_report(&name, &group)).collect()
}

/// The report `name` of `group`: the generic one, then each add-on that takes part in it.
pub fn build_report(name: &str, group: &[&StudyOutput]) -> Result<data::ReportData, ReportError> {
    // The name becomes file names: keep it to a slug.
    let stem = format::slug(name);
    let mut report = build_study_report(&stem, group)?;
    for add_on in ADD_ONS.iter().filter(|a| a.applies(&stem, group)) {
        add_on.run(&mut report, group)?;
    }
    Ok(report)
}

/// The generic report of a group: one section per study, its views in its kind's order.
fn build_study_report(name: &str, group: &[&StudyOutput]) -> Result<data::ReportData, ReportError> {
    let mut studies = group.iter().map(|o| study_section(o, group, name)).collect::<Result<Vec<_>, _>>()?;
    studies.extend(views::sections_all(group, name)?);
    // Never the slug: the spec's own words (`report_title`, else the first study's title).
    let title = group
        .iter()
        .find_map(|o| o.report_title.clone())
        .or_else(|| group.first().map(|o| o.title.clone()))
        .unwrap_or_else(|| name.to_string());
    // The glossary of the terms the report's headers, captions and notes use.
    let words: String = studies
        .iter()
        .flat_map(|s| {
            let tables = s.tables.iter().flat_map(|t| t.header.iter().chain([&t.caption]).chain(&t.notes));
            tables.chain(s.figures.iter().flat_map(|f| [&f.caption].into_iter().chain(&f.notes)))
        })
        .fold(String::new(), |all, w| all + w + "\n");
    Ok(data::ReportData {
        name: name.to_string(),
        template: "study".into(),
        title,
        parts: Vec::new(),
        studies,
        provenance: data::provenance(group),
        glossary: glossary::used_in(&words),
    })
}

/// The section of any study: its views, in the order its kind offers them, each shown with
/// the one shared context (`views::Context`).
fn study_section(
    o: &StudyOutput,
    group: &[&StudyOutput],
    report: &str,
) -> Result<data::StudySection, ReportError> {
    let (figures, tables) = views::show_all(&views::Context::new(o, group, report))?;
    Ok(data::section(o, data::inputs_table(o), figures, tables))
}

/// Outputs by report name (sorted), each group in figure then name order so that the page does
/// not depend on the order the pipeline finished its studies in.
pub fn group_by_report(outputs: &[StudyOutput]) -> BTreeMap<String, Vec<&StudyOutput>> {
    let mut groups: BTreeMap<String, Vec<&StudyOutput>> = BTreeMap::new();
    for output in outputs {
        groups.entry(output.report.clone()).or_default().push(output);
    }
    for group in groups.values_mut() {
        group.sort_by(|a, b| {
            (a.figure.unwrap_or(u32::MAX), &a.name).cmp(&(b.figure.unwrap_or(u32::MAX), &b.name))
        });
    }
    groups
}
