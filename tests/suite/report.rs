//! The report layer end to end: the real pipeline (`run::run`) on a copy of the project's
//! experiments/ and templates/, its outputs and the reports it wrote.

use inerterlab::report::{self, data, render, ReportError};
use inerterlab::results::{Series, StudyOutput};
use inerterlab::run::{self, Paths, RunSummary};
use inerterlab::snapshot::{self, Tolerance};
use polars::prelude::{Column, DataFrame};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn templates() -> PathBuf {
    root().join("templates")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// A copy of the project (experiments/, templates/) run through the whole pipeline once per
/// test binary. Kept under target/tmp so its reports can be opened and looked at.
fn pipeline() -> &'static (PathBuf, RunSummary) {
    static RUN: OnceLock<(PathBuf, RunSummary)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-pipeline");
        let _ = std::fs::remove_dir_all(&dir);
        copy_dir(&root().join("experiments"), &dir.join("experiments"));
        copy_dir(&templates(), &dir.join("templates"));
        let summary = run::run(&Paths::at(&dir), &[], false).expect("the project's specs run");
        (dir, summary)
    })
}

/// The outputs of every spec in experiments/, as the pipeline hands them to the reports.
fn outputs() -> &'static [StudyOutput] {
    &pipeline().1.outputs
}

fn paper_data() -> data::ReportData {
    let groups = report::group_by_report(outputs());
    report::build_report("paper", &groups["paper"]).expect("paper report data")
}

/// The report data without the SVG documents: every number the report prints, as printed.
fn without_svg(mut v: Value) -> Value {
    match &mut v {
        Value::Object(map) => {
            map.remove("svg");
            for x in map.values_mut() {
                *x = without_svg(x.take());
            }
        }
        Value::Array(items) => {
            for x in items.iter_mut() {
                *x = without_svg(x.take());
            }
        }
        _ => {}
    }
    v
}

#[test]
fn paper_report_numbers() {
    let value = without_svg(serde_json::to_value(paper_data()).unwrap());
    insta::assert_json_snapshot!("paper_report_numbers", value);
}

#[test]
fn paper_markdown() {
    // What `run` shipped, not a render of our own.
    let (dir, summary) = pipeline();
    let path = dir.join("reports/paper.md");
    assert!(summary.reports.contains(&path), "run did not report writing {}", path.display());
    let md = std::fs::read_to_string(&path).unwrap();
    insta::assert_snapshot!("paper_markdown", md);
}

#[test]
fn the_shipped_markdown_is_the_render_of_the_snapshotted_data() {
    // Ties the two snapshots together: paper.md is exactly the numbers snapshot laid out.
    let env = render::environment(&templates()).unwrap();
    let md = render::render(&env, &paper_data(), "md").unwrap();
    let shipped = std::fs::read_to_string(pipeline().0.join("reports/paper.md")).unwrap();
    assert!(md == shipped, "reports/paper.md differs from the render of the report data");
}

#[test]
fn the_committed_paper_numbers_pass_check() {
    // The project's own use of `snapshot` / `check`: reports/paper.numbers.json is committed,
    // and `check` of the pipeline's outputs finds every number as printed there.
    let committed = root().join("reports/paper.numbers.json");
    let (dir, _) = pipeline();
    std::fs::copy(&committed, snapshot::path_of(&dir.join("reports"), "paper")).unwrap();
    let checked =
        snapshot::check(&Paths::at(dir), (Some("paper"), &[]), &Tolerance::default(), false).unwrap();
    assert_eq!(checked.len(), 1);
    let lines: Vec<String> = checked[0].differences.iter().map(|d| d.to_string()).collect();
    assert!(
        lines.is_empty(),
        "{} is out of date (`inerterlab snapshot paper`):\n{}",
        committed.display(),
        lines.join("\n")
    );
    // The same numbers as the insta snapshot's tables, by id.
    let numbers = snapshot::numbers_of(&paper_data());
    assert_eq!(checked[0].count, numbers.len());
    assert_eq!(numbers["step-response/rms/Passive inerter/RMS BA (m/s²)"], "1.9642");
    assert_eq!(numbers["fig2-inertance/fig2-summary/Table 2 flywheel/b, lowest (kg)"], "264.64");
}

#[test]
fn shared_geometry_warnings_are_said_once_with_their_points() {
    let data = paper_data();
    let part = data.parts.iter().find(|p| p.id == "suspension").unwrap();
    let section = &part.sections[0];
    let w = &section.warnings;
    let distinct: std::collections::HashSet<&String> = w.iter().collect();
    assert_eq!(distinct.len(), w.len(), "a warning is listed twice");
    assert!(w.iter().all(|w| !w.starts_with("density = ")), "point labels must not lead: {w:?}");
    let rim = w.iter().find(|w| w.starts_with("slots run past the rim: they end at r = 55.0 mm")).unwrap();
    assert!(
        rim.ends_with(
            "(every density; slot_length = 0.04; every thickness; every pitch; every spring_constant)"
        ),
        "{rim}"
    );
}

#[test]
fn paper_comparison_covers_every_stated_number() {
    let data = paper_data();
    // The add-on's own part: its rows and explanations, as its template receives them.
    let part = data.parts.iter().find(|p| p.id == "comparison").unwrap();
    let rows = part.extra["comparison"].as_array().unwrap();
    let explanations = part.extra["explanations"].as_array().unwrap();
    // Fig 2: 349, 383, 75, 80; Fig 3: three maxima; Table 5: 18 cells; Table 6: 6 RMS + 4 improvements.
    assert_eq!(rows.len(), 4 + 3 + 18 + 10);
    for row in rows {
        if row["exceeds"] == true {
            let id = row["explanation"]
                .as_str()
                .unwrap_or_else(|| panic!("{} has no explanation", row["quantity"]));
            assert!(explanations.iter().any(|e| e["id"] == id), "{id} missing");
        }
    }
    let find = |q: &str| rows.iter().find(|r| r["quantity"] == q).unwrap();
    assert_eq!(find("Lowest inertance")["computed"], "264.64");
    assert_eq!(find("Highest inertance")["computed"], "333.22");
    assert_eq!(find("RMS body acceleration, Without inerter")["computed"], "2.00443");
    assert_eq!(find("RMS body acceleration, Without inerter")["exceeds"], false);
}

#[test]
fn writes_self_contained_html_and_markdown_with_svg_files() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report");
    let _ = std::fs::remove_dir_all(&dir);
    let paper: Vec<StudyOutput> = outputs().iter().filter(|o| o.report == "paper").cloned().collect();
    let written = report::render_reports_with(&paper, &dir, &templates()).unwrap();
    let html_path = dir.join("paper.html");
    let md_path = dir.join("paper.md");
    assert_eq!(written[..2], [html_path.clone(), md_path.clone()]);
    let html = std::fs::read_to_string(&html_path).unwrap();
    for banned in ["<script", "<link", " src=", "@import", "url("] {
        assert!(!html.contains(banned), "paper.html contains {banned}");
    }
    let without_xmlns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!without_xmlns.contains("http://") && !without_xmlns.contains("https://"));
    for n in 2..=9 {
        assert!(html.contains(&format!("id=\"fig{n}\"")), "Fig {n} missing from the HTML");
        assert!(dir.join(format!("paper/fig{n}.svg")).is_file(), "fig{n}.svg missing");
    }
    let md = std::fs::read_to_string(&md_path).unwrap();
    let mut linked = 0;
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = line.rsplit_once("](").unwrap().1.trim_end_matches(')');
        assert!(dir.join(file).is_file(), "{file} linked but not written");
        linked += 1;
    }
    assert_eq!(linked, written.iter().filter(|p| p.extension().is_some_and(|e| e == "svg")).count());
}

#[test]
fn output_is_byte_identical_across_runs() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let wa = report::render_reports_with(outputs(), a.path(), &templates()).unwrap();
    let wb = report::render_reports_with(outputs(), b.path(), &templates()).unwrap();
    assert_eq!(wa.len(), wb.len());
    for (pa, pb) in wa.iter().zip(&wb) {
        assert_eq!(pa.strip_prefix(a.path()).unwrap(), pb.strip_prefix(b.path()).unwrap());
        assert!(std::fs::read(pa).unwrap() == std::fs::read(pb).unwrap(), "{} differs", pa.display());
    }
}

const HOSTILE: &str = "<script>alert(\"x\")</script> {{ 1111*3 }} | *bold* _u_ [l](http://e) 'q'";

/// A user's quarter-car-free study with hostile text everywhere text can go.
fn hostile_output() -> StudyOutput {
    let omega: Vec<f64> = (0..50).map(|i| i as f64).collect();
    let b: Vec<f64> = omega.iter().map(|w| 100.0 + w).collect();
    let frame = DataFrame::new(
        omega.len(),
        vec![
            Column::new("omega".into(), omega.clone()),
            Column::new("slider_position".into(), vec![0.0; omega.len()]),
            Column::new("moment_of_inertia".into(), vec![0.001; omega.len()]),
            Column::new("inertance".into(), b),
        ],
    )
    .unwrap();
    let flywheel = serde_json::to_value(inerterlab::model::flywheel::FlywheelDesign::TABLE2).unwrap();
    StudyOutput {
        name: "mine".into(),
        title: HOSTILE.into(),
        kind: "inertance-sweep".into(),
        report: "mine".into(),
        report_title: None,
        figure: None,
        note: Some(HOSTILE.into()),
        spec_file: "experiments/mine.yaml".into(),
        spec_hash: "00".into(),
        inputs: json!({"flywheel": flywheel, "flywheel_preset": null, "omega": omega, "vary": {}}),
        paper: Value::Null,
        summary: DataFrame::default(),
        varied: Vec::new(),
        views: vec![
            inerterlab::report::views::inertance_curves::InertanceCurves { base: "Flywheel".into() }.into()
        ],
        companions: Vec::new(),
        measured_profiles: Vec::new(),
        series: vec![Series {
            configuration: HOSTILE.into(),
            label: HOSTILE.into(),
            parameters: BTreeMap::new(),
            keys: vec![],
            warnings: vec![HOSTILE.into()],
            frame,
            source: None,
        }],
    }
}

#[test]
fn hostile_text_is_escaped_in_html_and_markdown() {
    let dir = tempfile::tempdir().unwrap();
    let written = report::render_reports_with(&[hostile_output()], dir.path(), &templates()).unwrap();
    assert!(written.contains(&dir.path().join("mine.html")));
    let html = std::fs::read_to_string(dir.path().join("mine.html")).unwrap();
    assert!(!html.contains("<script>"), "unescaped script in HTML");
    assert!(html.contains("&lt;script&gt;alert(&quot;x&quot;)&lt;&#x2f;script&gt;"));
    assert!(
        html.contains("{{ 1111*3 }}") && !html.contains("3333"),
        "template syntax in data must stay text"
    );
    let md = std::fs::read_to_string(dir.path().join("mine.md")).unwrap();
    assert!(!md.contains("<script>"));
    assert!(md.contains(r"\<script\>alert("));
    assert!(md.contains(r"\{\{ 1111\*3 \}\} \| \*bold\* \_u\_ \[l\](http://e)"));
    let svg = std::fs::read_to_string(dir.path().join("mine/mine.svg")).unwrap();
    assert!(!svg.contains("<script>") && svg.contains("&lt;script&gt;"));
}

#[test]
fn other_groups_get_the_generic_study_template() {
    // Kept under target/tmp so the page can be opened and looked at.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("study");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut step = outputs().iter().find(|o| o.name == "step-response").unwrap().clone();
    step.report = "my-study".into();
    step.paper = Value::Null;
    let written = report::render_reports_with(&[step], &dir, &templates()).unwrap();
    let names: Vec<String> =
        written.iter().map(|p| p.strip_prefix(&dir).unwrap().display().to_string()).collect();
    assert_eq!(
        names,
        [
            "my-study.html",
            "my-study.md",
            "my-study/step-response-body-acceleration.svg",
            "my-study/step-response-dynamic-tire-load.svg",
            "my-study/step-response-inertance.svg"
        ]
    );
    let md = std::fs::read_to_string(dir.join("my-study.md")).unwrap();
    assert!(md.contains("Rise time, overshoot and settling time"));
    assert!(!md.contains("| Paper |"), "no paper columns without a paper block");
}

#[test]
fn a_copied_template_changes_the_layout_not_the_numbers() {
    // The README's recipe: copy study.md.j2 to <report name>.md.j2 and edit it.
    let dir = tempfile::tempdir().unwrap();
    let tpl = dir.path().join("templates");
    std::fs::create_dir(&tpl).unwrap();
    for entry in std::fs::read_dir(templates()).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, tpl.join(p.file_name().unwrap())).unwrap();
    }
    std::fs::write(
        tpl.join("mine.md.j2"),
        "# {{ report.title }}\n{% for s in report.studies %}{% for t in s.tables %}{{ t.rows[0][1] }}\n{% endfor %}{% endfor %}",
    )
    .unwrap();
    let mut sweep = outputs().iter().find(|o| o.name == "fig2-inertance").unwrap().clone();
    sweep.report = "mine".into();
    let mut other = sweep.clone();
    other.report = "other".into();
    report::render_reports_with(&[sweep, other], &dir.path().join("out"), &tpl).unwrap();
    let md = std::fs::read_to_string(dir.path().join("out/mine.md")).unwrap();
    assert_eq!(
        md,
        "# Inertance against rotational speed of the variable inertia flywheel (Table 2)\n264.64\n"
    );
    let other_md = std::fs::read_to_string(dir.path().join("out/other.md")).unwrap();
    assert!(other_md.contains("## Studies"), "other reports keep the generic template");
}

#[test]
fn stale_figures_of_an_earlier_run_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/old-figure.svg"), "<svg/>").unwrap();
    std::fs::write(dir.path().join("mine/notes.txt"), "mine").unwrap();
    report::render_reports_with(&[hostile_output()], dir.path(), &templates()).unwrap();
    assert!(!dir.path().join("mine/old-figure.svg").exists());
    assert!(dir.path().join("mine/mine.svg").exists());
    assert!(dir.path().join("mine/notes.txt").exists(), "only SVG files are ours to remove");
}

#[test]
fn template_errors_name_the_template() {
    let dir = tempfile::tempdir().unwrap();
    let missing = report::render_reports_with(outputs(), dir.path(), &dir.path().join("nowhere"));
    assert!(matches!(missing, Err(ReportError::TemplatesDir { .. })));
    std::fs::write(dir.path().join("study.md.j2"), "{% for x in %}").unwrap();
    std::fs::write(dir.path().join("study.html.j2"), "ok").unwrap();
    let err =
        report::render_reports_with(&[hostile_output()], &dir.path().join("out"), dir.path()).unwrap_err();
    assert!(matches!(&err, ReportError::Template { name, .. } if name == "study.md.j2"), "{err}");
    std::fs::write(dir.path().join("study.md.j2"), "{{ report.no_such_field }}").unwrap();
    let err =
        report::render_reports_with(&[hostile_output()], &dir.path().join("out"), dir.path()).unwrap_err();
    assert!(err.to_string().contains("study.md.j2"), "{err}");
}

#[test]
fn malformed_outputs_are_data_errors() {
    let mut broken = hostile_output();
    broken.series[0].frame = DataFrame::new(1, vec![Column::new("omega".into(), vec![0.0])]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let err = report::render_reports_with(&[broken], dir.path(), &templates()).unwrap_err();
    assert!(
        matches!(&err, ReportError::Data { study, reason } if study == "mine" && reason.contains("inertance")),
        "{err}"
    );
}

/// The doc comment of `pub fn <name>` in a source file (or the module's `//!` doc for None),
/// joined into one line, emphasis marks dropped.
fn doc_comment(source: &str, item: Option<&str>) -> String {
    let lines: Vec<&str> = source.lines().map(str::trim).collect();
    let doc: Vec<&str> = match item {
        None => lines.iter().filter_map(|l| l.strip_prefix("//!")).collect(),
        Some(name) => {
            let at = lines.iter().position(|l| l.starts_with(&format!("pub fn {name}("))).expect(name);
            let mut doc: Vec<&str> = lines[..at].iter().rev().map_while(|l| l.strip_prefix("///")).collect();
            doc.reverse();
            doc
        }
    };
    doc.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ").replace('*', "")
}

#[test]
fn glossary_quotes_the_metric_definitions_word_for_word() {
    let source = std::fs::read_to_string(root().join("src/model/metrics.rs")).unwrap();
    let mut quoted = 0;
    for entry in inerterlab::report::glossary::entries() {
        let Some(from) = entry.source else { continue };
        let item = from.strip_prefix("model::metrics").unwrap().strip_prefix("::");
        let doc = doc_comment(&source, item);
        let words = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            words(&doc).contains(&words(&entry.definition)),
            "glossary `{}` no longer matches {from}:\n{doc}",
            entry.term
        );
        quoted += 1;
    }
    assert_eq!(quoted, 6);
}

#[test]
fn builtin_templates_are_the_files_of_templates_dir() {
    let mut names: Vec<String> = std::fs::read_dir(templates())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".j2"))
        .collect();
    names.sort();
    let builtin: Vec<String> = render::builtin().iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(names, builtin, "add new templates to render::BUILTIN or an add-on's templates");
    for (name, text) in render::builtin() {
        assert_eq!(std::fs::read_to_string(templates().join(name)).unwrap(), text);
    }
    let env = render::builtin_environment().unwrap();
    let from_dir = render::environment(&templates()).unwrap();
    let data = paper_data();
    assert_eq!(render::render(&env, &data, "md").unwrap(), render::render(&from_dir, &data, "md").unwrap());
}

#[test]
fn a_partial_paper_run_renders_what_it_has() {
    let fig2: Vec<StudyOutput> = outputs().iter().filter(|o| o.name == "fig2-inertance").cloned().collect();
    let dir = tempfile::tempdir().unwrap();
    report::render_reports_with(&fig2, dir.path(), &templates()).unwrap();
    let md = std::fs::read_to_string(dir.path().join("paper.md")).unwrap();
    assert!(md.contains("No step-response study in this run."));
    assert!(md.contains("**Fig. 2**"));
    assert!(!md.contains("**Table 5**"));
}

/// Every sentence that quotes a number takes it from the table it describes
/// (`views::numbers_not_quoted`): the fronts comparison's words quote its table, and the
/// paper's explanations the comparison table and the paper's own tables they explain.
#[test]
fn sentences_quote_the_tables_they_describe() {
    use inerterlab::report::views::numbers_not_quoted;
    let sentences = |text: &str| -> Vec<String> {
        text.split(". ").map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
    };
    let groups = report::group_by_report(outputs());
    let mut compared = 0;
    for name in ["optimisation", "optimisation-road"] {
        let data = report::build_report(name, &groups[name]).unwrap();
        for section in data.studies.iter().filter(|s| s.kind == "comparison") {
            let tables: Vec<&data::Table> = section.tables.iter().collect();
            for sentence in sentences(section.note.as_deref().unwrap_or("")) {
                assert_eq!(
                    numbers_not_quoted(&sentence, &tables),
                    Vec::<String>::new(),
                    "{name}: {sentence}"
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 4, "{compared} sentences of fronts comparisons checked");
    // The paper: its comparison rows as a table, beside every table of its parts.
    let paper = paper_data();
    let part = paper.parts.iter().find(|p| p.id == "comparison").unwrap();
    let cell = |r: &Value, k: &str| r[k].as_str().unwrap_or("").to_string();
    // Each explanation describes the rows that point to it.
    let rows_of = |id: &Value| -> data::Table {
        let rows = part.extra["comparison"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| id.is_null() || &r["explanation"] == id);
        let rows = rows
            .map(|r| vec![cell(r, "quantity"), cell(r, "paper"), cell(r, "computed"), cell(r, "deviation")]);
        data::Table {
            id: "comparison".into(),
            number: String::new(),
            caption: String::new(),
            header: vec![String::new(); 4],
            numeric: vec![false; 4],
            rows: rows.collect(),
            notes: Vec::new(),
            all_rows: Vec::new(),
            summary: String::new(),
        }
    };
    // The explanations work values out (terms of a sum, what the paper's value would need): a
    // number of their own is theirs; one the comparison prints is quoted as it prints it.
    let mut requoted = Vec::new();
    for e in part.extra["explanations"].as_array().unwrap() {
        let described = rows_of(&e["id"]);
        assert!(!described.rows.is_empty(), "{} explains no row", e["id"]);
        for p in e["paragraphs"].as_array().unwrap() {
            for sentence in sentences(p.as_str().unwrap()) {
                let missing = inerterlab::report::views::numbers_requoted(&sentence, &[&described]);
                if !missing.is_empty() {
                    requoted.push(format!("{}: {missing:?} in {sentence}", e["id"]));
                }
            }
        }
    }
    assert!(requoted.is_empty(), "{}", requoted.join("\n"));
    // The rule itself: a cell's value at other digits is caught, a value of one's own is not.
    let requoted = inerterlab::report::views::numbers_requoted(
        "b = 264.6 kg, the disc 300.1 kg",
        &[&rows_of(&Value::Null)],
    );
    assert_eq!(requoted, ["264.6"]);
}

/// A curve hidden under another over part of the axis is said and drawn dashed: optimal-h2's
/// J1 comparison, where the series layout with k1 (k1 on its floor) is the series layout from
/// 40 kN/m on.
#[test]
fn a_partly_hidden_curve_is_said_and_dashed_in_the_real_report() {
    let groups = report::group_by_report(outputs());
    let data = report::build_report("optimal-h2", &groups["optimal-h2"]).unwrap();
    let figure = data.figures().into_iter().find(|f| f.id == "optimal-h2-h2-j1-compared").unwrap();
    let said: Vec<&String> =
        figure.notes.iter().filter(|n| n.contains("series and series with k1")).collect();
    assert_eq!(said.len(), 2, "{:?}", figure.notes);
    assert!(said[0].starts_with("The optimal J1, body acceleration of series and series with k1 coincide from k = 40000 N/m (largest difference there "), "{}", said[0]);
    assert!(said[0].ends_with("series with k1 is drawn dashed over it."), "{}", said[0]);
    // The curve over it (the fourth colour, #CC79A7) is dashed: drawn as many short strokes,
    // where the solid one under it (#009E73) is one path a panel and a legend line.
    let strokes = |colour: &str| figure.svg.matches(&format!("stroke=\"{colour}\"")).count();
    assert!(strokes("#CC79A7") > 10 * strokes("#009E73"), "{} {}", strokes("#CC79A7"), strokes("#009E73"));
}
