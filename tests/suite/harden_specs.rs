//! Bad input through the real binary: every spec of the malformed corpus
//! (`tests/specs/invalid/`) is refused with exit code 2 and one stderr line naming the file,
//! the marked line and the field, never a panic, and the cache stays byte-for-byte as it was.
//! Also: hostile names cannot steer output outside `reports/` and `cache/`, and hostile
//! titles and labels come out escaped in the HTML and Markdown of a real run.

use crate::support;

use std::fs;
use std::path::{Path, PathBuf};
use support::{differences, tree, Project};

/// What a corpus file promises: its field (`syntax` for a parse error) and the 1-based
/// line of its `# <-- error` marker, when it has them.
fn expectations(bytes: &[u8]) -> (Option<String>, Option<usize>) {
    let text = String::from_utf8_lossy(bytes);
    let field = text.lines().find_map(|l| l.strip_prefix("# expect-field:")).map(|f| f.trim().to_string());
    let line = text.lines().position(|l| l.contains("# <-- error")).map(|i| i + 1);
    (field, line)
}

/// The dotted field path of a one-line error `error: FILE:LINE:COLUMN: PATH: MESSAGE`.
fn field_path<'e>(err: &'e str, name: &str) -> &'e str {
    let after_file = err.split_once(name).map_or("", |(_, rest)| rest);
    let mut parts = after_file.splitn(4, ": ");
    parts.next(); // ":LINE:COLUMN"
    parts.next().unwrap_or("")
}

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/specs/invalid");
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_malformed_spec_exits_2_with_one_located_line_and_leaves_the_cache_alone() {
    // A warm cache, so "untouched" means something.
    let p = Project::with(&support::SPECS[..1]);
    p.run_ok();
    let cache_before = tree(&p.path("cache"));
    assert!(cache_before.len() >= 4, "{:?}", cache_before.keys());
    let reports_before = tree(&p.path("reports"));

    let files = corpus();
    assert!(files.len() >= 28, "corpus shrank to {}", files.len());
    let mut failures = Vec::new();
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let (field, line) = expectations(&fs::read(file).unwrap());
        let (code, out, err) = p.cli(&["run", file.to_str().unwrap()]);
        let mut problems = Vec::new();
        if code != 2 {
            problems.push(format!("exit code {code}"));
        }
        if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
            problems.push("panicked".into());
        }
        if err.lines().count() != 1 {
            problems.push(format!("{} stderr lines", err.lines().count()));
        }
        if !err.contains(&name) {
            problems.push("file not named".into());
        }
        let syntax = field.as_deref() == Some("syntax");
        if let Some(line) = line {
            // The YAML parser names the line where it noticed an unclosed bracket: the next one.
            let lines = if syntax { vec![line, line + 1] } else { vec![line] };
            if !lines.iter().any(|l| err.contains(&format!("{name}:{l}:"))) {
                problems.push(format!("line {line} not named"));
            }
        }
        if let Some(field) = field.as_deref().filter(|_| !syntax) {
            // Whole segments of the path (a vary path is itself dotted: `vary.vehicle.sprung_mass`).
            if !format!(".{}.", field_path(&err, &name)).contains(&format!(".{field}.")) {
                problems.push(format!("field `{field}` not named"));
            }
        }
        if !out.is_empty() {
            problems.push(format!("stdout `{out}`"));
        }
        if !problems.is_empty() {
            failures.push(format!("{name}: {} — {}", problems.join(", "), err.trim_end()));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
    assert_eq!(differences(&cache_before, &tree(&p.path("cache"))), Vec::<String>::new());
    assert_eq!(differences(&reports_before, &tree(&p.path("reports"))), Vec::<String>::new());
    eprintln!("specs tried through the binary: {}", files.len());
}

#[test]
fn hostile_names_are_refused_before_anything_is_written() {
    let p = Project::with(&[]);
    for hostile in ["../escape", "/tmp/abs", "a/b", "..", "x\\y", "Caps", "dot.name", "", "a b"] {
        let spec = format!(
            "name: {hostile:?}\nstudy: inertance-sweep\nflywheel: table2\nomega: {{ from: 0, to: 10, step: 5 }}\n"
        );
        for text in [spec.clone(), spec.replacen("name: ", "name: ok\nreport: ", 1)] {
            p.write("hostile.yaml", &text);
            let (code, _, err) = p.cli(&["run"]);
            let key = if text.contains("report:") { "report" } else { "name" };
            assert_eq!(code, 2, "{hostile:?} accepted as {key}: {err}");
            assert!(err.contains(&format!(": {key}: must be a slug")), "{err}");
        }
    }
    let written: Vec<String> = fs::read_dir(p.root())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(written, ["experiments"], "a refused spec wrote something");
}

#[test]
fn a_run_writes_only_inside_its_reports_and_cache_dirs() {
    let p = Project::new();
    let outside = tempfile::tempdir().unwrap();
    let (reports, cache) = (outside.path().join("out/r"), outside.path().join("out/c"));
    let before = tree(p.root());
    let (code, _, err) =
        p.cli(&["run", "--reports-dir", reports.to_str().unwrap(), "--cache-dir", cache.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(differences(&before, &tree(p.root())), Vec::<String>::new(), "the root was written");
    let mut top: Vec<String> =
        tree(outside.path()).keys().map(|k| k.split('/').take(2).collect::<Vec<_>>().join("/")).collect();
    top.dedup();
    assert_eq!(top, ["out/c", "out/r"]);
    assert!(tree(&reports).keys().any(|k| k.ends_with(".html")));
    assert!(tree(&cache).keys().any(|k| k.ends_with(".parquet")));
}

const HOSTILE: &str = r#"<script>alert("x")</script> {{ 7*191 }} | *b* _u_ [l](http://e) 'q' # h"#;

#[test]
fn hostile_titles_and_labels_come_out_escaped_in_a_real_run() {
    let hostile = serde_json::to_string(HOSTILE).unwrap(); // a YAML-safe double-quoted string
    let p = Project::with(&[(
        "evil.yaml",
        &format!(
            "name: evil\ntitle: {hostile}\nnote: {hostile}\nstudy: quarter-car\nvehicle: table3\n\
             road: {{ step: {{ height: 0.1 }} }}\nduration: 0.2\nsample_rate: 100\n\
             configurations:\n  {hostile}: {{ inerter: none }}\n"
        ),
    )]);
    p.run_ok();
    let reports = tree(&p.path("reports"));
    let text = |suffix: &str| -> String {
        let (_, bytes) = reports.iter().find(|(k, _)| k.ends_with(suffix)).unwrap();
        String::from_utf8(bytes.clone()).unwrap()
    };
    let (html, md) = (text("evil.html"), text("evil.md"));
    assert!(!html.contains("<script>") && html.contains("&lt;script&gt;"), "HTML not escaped");
    assert!(html.contains("&quot;x&quot;"));
    assert!(!md.contains("<script>") && md.contains(r"\<script\>"), "Markdown not escaped");
    assert!(md.contains(r"\*b\*") && md.contains(r"\[l\]"));
    for page in [&html, &md] {
        assert!(!page.contains("1337"), "a template expression in a title was evaluated");
    }
    for (name, bytes) in reports.iter().filter(|(k, _)| k.ends_with(".svg")) {
        assert!(!String::from_utf8_lossy(bytes).contains("<script>"), "{name}");
    }
}
