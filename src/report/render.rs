//! Rendering: a minijinja environment over the templates directory, and the files of a report.
//!
//! Templates are read at run time from a directory (every `*.j2` file in it, by file name), so
//! a user can copy one and change the layout without rebuilding. Escaping is automatic in both
//! formats: `.html.j2` templates get HTML escaping, `.md.j2` templates a Markdown escape
//! (`format::markdown_escape`); `|safe` opts out (the inline SVG), `|cell` makes a value safe
//! for a Markdown table cell (no line breaks), `|code_spans` keeps prose's `code` spans as code.

use super::data::ReportData;
use super::format::{html_code_spans, markdown_cell, markdown_code_spans, markdown_escape};
use super::layout;
use super::ReportError;
use crate::lock::FileLock;
use crate::safe_fs::{self, Links};
use minijinja::value::Value;
use minijinja::{AutoEscape, Environment, UndefinedBehavior};
use std::path::{Path, PathBuf};

const MARKDOWN: &str = "markdown";

/// Steps (minijinja's fuel: about one a template instruction) one render may take: far more
/// than the built-in reports need (every report test renders under it), and still only a
/// few seconds of a runaway loop.
pub const TEMPLATE_FUEL: u64 = 50_000_000;

/// The generic templates shipped with inerterlab (files of `templates/`, compiled in), used
/// with the add-ons' own ([`builtin`]) when the working directory has no `templates/` folder.
pub const BUILTIN: [(&str, &str); 11] = [
    ("_figure.html.j2", include_str!("../../templates/_figure.html.j2")),
    ("_figure.md.j2", include_str!("../../templates/_figure.md.j2")),
    ("_provenance.html.j2", include_str!("../../templates/_provenance.html.j2")),
    ("_provenance.md.j2", include_str!("../../templates/_provenance.md.j2")),
    ("_section.html.j2", include_str!("../../templates/_section.html.j2")),
    ("_section.md.j2", include_str!("../../templates/_section.md.j2")),
    ("_style.html.j2", include_str!("../../templates/_style.html.j2")),
    ("_table.html.j2", include_str!("../../templates/_table.html.j2")),
    ("_table.md.j2", include_str!("../../templates/_table.md.j2")),
    ("study.html.j2", include_str!("../../templates/study.html.j2")),
    ("study.md.j2", include_str!("../../templates/study.md.j2")),
];

/// An environment holding every `*.j2` template of `dir`.
pub fn environment(dir: &Path) -> Result<Environment<'static>, ReportError> {
    let dir_err = |source| ReportError::TemplatesDir { path: dir.to_path_buf(), source };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(dir_err)?
        .map(|entry| entry.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(dir_err)?;
    files.retain(|p| p.extension().is_some_and(|e| e == "j2"));
    files.sort();
    let mut sources = Vec::with_capacity(files.len());
    for path in files {
        let name = path.file_name().and_then(|n| n.to_str()).map(str::to_string).ok_or_else(|| {
            dir_err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{} is not UTF-8", path.display()),
            ))
        })?;
        sources.push((name, read_template(dir, &path).map_err(dir_err)?));
    }
    configured(sources)
}

/// Templates are small; a larger file is not a template.
const TEMPLATE_CAP: u64 = 1 << 20;

/// A template's text. A symlink may point within the templates directory (a shared partial
/// under two names) but not out of it, so no file elsewhere is pulled into a report.
fn read_template(dir: &Path, path: &Path) -> std::io::Result<String> {
    let refuse = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, why);
    if std::fs::symlink_metadata(path)?.file_type().is_symlink() {
        let target = std::fs::canonicalize(path)?;
        if !target.starts_with(std::fs::canonicalize(dir)?) {
            return Err(refuse(format!(
                "{} is a symbolic link to {}, outside the templates directory",
                path.display(),
                target.display()
            )));
        }
    }
    let bytes = safe_fs::read_capped(path, Links::Follow, TEMPLATE_CAP)?;
    String::from_utf8(bytes).map_err(|_| refuse(format!("{} is not UTF-8 text", path.display())))
}

/// Every built-in template: the generic ones, then each add-on's, sorted by file name.
pub fn builtin() -> Vec<(&'static str, &'static str)> {
    let add_ons = super::ADD_ONS.iter().flat_map(|a| a.templates().iter().copied());
    let mut all: Vec<_> = BUILTIN.into_iter().chain(add_ons).collect();
    all.sort();
    all
}

/// An environment holding the built-in templates.
pub fn builtin_environment() -> Result<Environment<'static>, ReportError> {
    configured(builtin().into_iter().map(|(n, s)| (n.to_string(), s.to_string())).collect())
}

fn configured(sources: Vec<(String, String)>) -> Result<Environment<'static>, ReportError> {
    let mut env = Environment::new();
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    // A user's template may loop for ever (or for 10^12 steps): give each render a budget.
    env.set_fuel(Some(TEMPLATE_FUEL));
    // Block tags on their own lines leave no blank lines behind (Jinja's trim/lstrip blocks).
    let syntax = minijinja::syntax::SyntaxConfig::builder()
        .trim_blocks(true)
        .lstrip_blocks(true)
        .keep_trailing_newline(true)
        .build()
        .map_err(|source| ReportError::Template { name: "syntax".into(), source })?;
    env.set_syntax(syntax);
    env.set_auto_escape_callback(|name| {
        let stem = name.strip_suffix(".j2").unwrap_or(name);
        if stem.ends_with(".md") {
            AutoEscape::Custom(MARKDOWN.into())
        } else if stem.ends_with(".html") || stem.ends_with(".svg") {
            AutoEscape::Html
        } else {
            AutoEscape::None
        }
    });
    env.set_formatter(|out, state, value| {
        if matches!(state.auto_escape(), AutoEscape::Custom(name) if name == MARKDOWN) && !value.is_safe() {
            let text = if value.is_none() { String::new() } else { value.to_string() };
            return out.write_str(&markdown_escape(&text)).map_err(minijinja::Error::from);
        }
        minijinja::escape_formatter(out, state, value)
    });
    // Prose with `code` spans: <code> in HTML, kept as code spans (the rest escaped) in Markdown.
    env.add_filter("code_spans", |state: &minijinja::State, value: Value| -> Value {
        let markdown = matches!(state.auto_escape(), AutoEscape::Custom(name) if name == MARKDOWN);
        let text = value.to_string();
        Value::from_safe_string(if markdown { markdown_code_spans(&text) } else { html_code_spans(&text) })
    });
    env.add_filter("cell", |value: Value| -> Value {
        if value.is_safe() {
            // Already escaped: only keep it on one line.
            Value::from_safe_string(value.to_string().replace(['\n', '\r'], " "))
        } else {
            Value::from_safe_string(markdown_cell(&value.to_string()))
        }
    });
    for (name, source) in sources {
        env.add_template_owned(name.clone(), source)
            .map_err(|source| ReportError::Template { name, source })?;
    }
    Ok(env)
}

/// Renders the report with `<report name>.<ext>.j2` when the directory has one (a user's copy
/// made for this report), else with `<template>.<ext>.j2` (`study`, or an add-on's). Its tables are
/// first fitted to the page ([`layout::fit_report`]); the data `snapshot` reads is not.
pub fn render(env: &Environment<'_>, report: &ReportData, ext: &str) -> Result<String, ReportError> {
    let mut fitted = report.clone();
    layout::fit_report(&mut fitted);
    let report = &fitted;
    let own = format!("{}.{ext}.j2", report.name);
    let name = if env.get_template(&own).is_ok() { own } else { format!("{}.{ext}.j2", report.template) };
    let template =
        env.get_template(&name).map_err(|source| ReportError::Template { name: name.clone(), source })?;
    template.render(minijinja::context! { report => Value::from(minijinja::value::Serde(report)) }).map_err(
        |source| match source.kind() {
            minijinja::ErrorKind::OutOfFuel => ReportError::TooMuchWork { name, fuel: TEMPLATE_FUEL },
            _ => ReportError::Template { name, source },
        },
    )
}

/// Writes `<name>.html`, `<name>.md` and the SVG files under `<name>/`; returns them in that
/// order. SVG files left in `<name>/` by an earlier run that this one did not write are removed,
/// so the directory always matches the report.
///
/// Every file is first written to a new temp file (created exclusively, under a name unique
/// to the process), then all are renamed into place together under the report's lock, so a
/// concurrent run's files are never mixed with these and a failure leaves the old report
/// whole. A symlink at `<name>/` is replaced by a directory, never written or deleted through.
pub fn write_report(
    env: &Environment<'_>,
    report: &ReportData,
    reports_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let html = render(env, report, "html")?;
    let md = render(env, report, "md")?;
    let write_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ReportError::Write { path, source }
    };
    std::fs::create_dir_all(reports_dir).map_err(write_err(reports_dir))?;
    let figures_dir = reports_dir.join(&report.name);
    let mut files: Vec<(PathBuf, &str)> = vec![
        (reports_dir.join(format!("{}.html", report.name)), html.as_str()),
        (reports_dir.join(format!("{}.md", report.name)), md.as_str()),
    ];
    for figure in report.figures() {
        let path = reports_dir.join(&figure.file);
        // Figure files are `<report>/<id>.svg`; anything else would write elsewhere.
        if path.parent() != Some(figures_dir.as_path()) {
            return Err(write_err(&path)(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "a figure file must lie in the report's own directory",
            )));
        }
        // Two figures under one name would show one plot twice (`figure: 2` in two studies).
        if files.iter().any(|(p, _)| *p == path) {
            return Err(ReportError::Data {
                study: report.name.clone(),
                reason: format!(
                    "two figures of the report are both {}; give each study its own figure number",
                    figure.file
                ),
            });
        }
        files.push((path, figure.svg.as_str()));
    }
    // A link at <name>/ (even with no figures now: stale ones are removed from it) is replaced.
    if files.len() > 2 || std::fs::symlink_metadata(&figures_dir).is_ok() {
        safe_fs::real_dir(&figures_dir).map_err(write_err(&figures_dir))?;
    }
    // A file whose bytes are already these is left alone (its time too: a run with nothing new
    // rewrites nothing). The others are staged unsynced: a report is derived, and a torn one
    // after a crash is rendered again by the next run (the rename keeps readers whole).
    let mut temps: Vec<(PathBuf, &Path)> = Vec::with_capacity(files.len());
    let staged = files.iter().try_for_each(|(path, text)| -> Result<(), ReportError> {
        let same = safe_fs::read_capped(path, safe_fs::Links::Refuse, text.len() as u64 + 1)
            .is_ok_and(|old| old == text.as_bytes());
        if same {
            return Ok(());
        }
        let dir = path.parent().unwrap_or(reports_dir);
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = safe_fs::temp_name(dir, &name);
        safe_fs::create_new_unsynced(&tmp, text.as_bytes()).map_err(write_err(&tmp))?;
        temps.push((tmp, path));
        Ok(())
    });
    let swapped = staged.and_then(|()| {
        let _lock = FileLock::directory(reports_dir).map_err(write_err(reports_dir))?;
        safe_fs::remove_orphan_temps(reports_dir);
        safe_fs::remove_orphan_temps(&figures_dir);
        for (tmp, path) in &temps {
            // rename(2) replaces whatever is at `path`, a symlink included, without following it.
            std::fs::rename(tmp, path).map_err(write_err(path))?;
        }
        let written: Vec<PathBuf> = files.iter().map(|(p, _)| p.clone()).collect();
        remove_stale_svgs(&figures_dir, &written)?;
        Ok(written)
    });
    if swapped.is_err() {
        for (tmp, _) in &temps {
            let _ = std::fs::remove_file(tmp);
        }
    }
    swapped
}

/// Removes the `.svg` entries of `dir` not in `written` (a symlink named `*.svg` is removed
/// as a link; `dir` itself is never followed if it is one).
fn remove_stale_svgs(dir: &Path, written: &[PathBuf]) -> Result<(), ReportError> {
    let is_real_dir = std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir());
    if !is_real_dir {
        return Ok(());
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries.flatten() {
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_dir && path.extension().is_some_and(|e| e == "svg") && !written.contains(&path) {
            match std::fs::remove_file(&path) {
                // Another run's stale-file removal got there first.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                r => r.map_err(|source| ReportError::Write { path: path.clone(), source })?,
            }
        }
    }
    Ok(())
}
