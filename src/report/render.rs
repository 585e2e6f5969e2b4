//! Rendering: a minijinja environment over the templates directory, and the files of a report.
//!
//! Templates are read at run time from a directory (every `*.j2` file in it, by file name), so
//! a user can copy one and change the layout without rebuilding. Escaping is automatic in both
//! formats: `.html.j2` templates get HTML escaping, `.md.j2` templates a Markdown escape
//! (`format::markdown_escape`); `|safe` opts out (the inline SVG), `|cell` makes a value safe
//! for a Markdown table cell (no line breaks).

use super::data::ReportData;
use super::format::{html_code_spans, markdown_cell, markdown_escape};
use super::ReportError;
use minijinja::value::Value;
use minijinja::{AutoEscape, Environment, UndefinedBehavior};
use std::path::{Path, PathBuf};

const MARKDOWN: &str = "markdown";

/// The templates shipped with inerterlab (the files of `templates/`, compiled in), used when
/// the working directory has no `templates/` folder.
pub const BUILTIN: [(&str, &str); 13] = [
    ("_figure.html.j2", include_str!("../../templates/_figure.html.j2")),
    ("_figure.md.j2", include_str!("../../templates/_figure.md.j2")),
    ("_provenance.html.j2", include_str!("../../templates/_provenance.html.j2")),
    ("_provenance.md.j2", include_str!("../../templates/_provenance.md.j2")),
    ("_section.html.j2", include_str!("../../templates/_section.html.j2")),
    ("_section.md.j2", include_str!("../../templates/_section.md.j2")),
    ("_style.html.j2", include_str!("../../templates/_style.html.j2")),
    ("_table.html.j2", include_str!("../../templates/_table.html.j2")),
    ("_table.md.j2", include_str!("../../templates/_table.md.j2")),
    ("paper.html.j2", include_str!("../../templates/paper.html.j2")),
    ("paper.md.j2", include_str!("../../templates/paper.md.j2")),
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
        sources.push((name, std::fs::read_to_string(&path).map_err(dir_err)?));
    }
    configured(sources)
}

/// An environment holding the built-in templates.
pub fn builtin_environment() -> Result<Environment<'static>, ReportError> {
    configured(BUILTIN.iter().map(|(n, s)| (n.to_string(), s.to_string())).collect())
}

fn configured(sources: Vec<(String, String)>) -> Result<Environment<'static>, ReportError> {
    let mut env = Environment::new();
    env.set_undefined_behavior(UndefinedBehavior::Strict);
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
    env.add_filter("code_spans", |value: Value| -> Value {
        Value::from_safe_string(html_code_spans(&value.to_string()))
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
/// made for this report), else with `<template>.<ext>.j2` (`paper` or `study`).
pub fn render(env: &Environment<'_>, report: &ReportData, ext: &str) -> Result<String, ReportError> {
    let own = format!("{}.{ext}.j2", report.name);
    let name = if env.get_template(&own).is_ok() { own } else { format!("{}.{ext}.j2", report.template) };
    let template =
        env.get_template(&name).map_err(|source| ReportError::Template { name: name.clone(), source })?;
    template
        .render(minijinja::context! { report => Value::from(minijinja::value::Serde(report)) })
        .map_err(|source| ReportError::Template { name, source })
}

/// Writes `<name>.html`, `<name>.md` and the SVG files under `<name>/`; returns them in that
/// order. SVG files left in `<name>/` by an earlier run that this one did not write are removed,
/// so the directory always matches the report.
pub fn write_report(
    env: &Environment<'_>,
    report: &ReportData,
    reports_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let html = render(env, report, "html")?;
    let md = render(env, report, "md")?;
    let mut written = Vec::new();
    let write = |path: PathBuf, text: &str| -> Result<PathBuf, ReportError> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|source| ReportError::Write { path: parent.to_path_buf(), source })?;
        }
        // Temp file then rename, so a reader never sees half a report.
        let mut tmp = path.clone().into_os_string();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        std::fs::write(&tmp, text).map_err(|source| ReportError::Write { path: tmp.clone(), source })?;
        std::fs::rename(&tmp, &path).map_err(|source| ReportError::Write { path: path.clone(), source })?;
        Ok(path)
    };
    written.push(write(reports_dir.join(format!("{}.html", report.name)), &html)?);
    written.push(write(reports_dir.join(format!("{}.md", report.name)), &md)?);
    for figure in report.figures() {
        written.push(write(reports_dir.join(&figure.file), &figure.svg)?);
    }
    remove_stale_svgs(&reports_dir.join(&report.name), &written)?;
    Ok(written)
}

fn remove_stale_svgs(dir: &Path, written: &[PathBuf]) -> Result<(), ReportError> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "svg") && !written.contains(&path) {
            std::fs::remove_file(&path)
                .map_err(|source| ReportError::Write { path: path.clone(), source })?;
        }
    }
    Ok(())
}
