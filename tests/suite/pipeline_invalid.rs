//! Every spec of the malformed corpus (`tests/specs/invalid/`) is refused with a located
//! error naming its field (its `# expect-field:` line), without panicking.

use inerterlab::{spec, study};
use std::path::Path;

#[test]
fn every_malformed_spec_is_refused_with_its_field_named() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("tests/specs/invalid"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() > 20);
    let mut failures = Vec::new();
    for file in &files {
        let bytes = std::fs::read(file).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let expect = text.lines().find_map(|l| l.strip_prefix("# expect-field:")).map(str::trim);
        let name = spec::display_path(file, root);
        // The loader reads the file itself (non-UTF-8 bytes included).
        let result = study::load_studies(&root.join("experiments"), std::slice::from_ref(file), root);
        match (result, expect) {
            (Ok(_), _) => failures.push(format!("{name}: accepted")),
            (Err(e), Some("syntax")) | (Err(e), None) => {
                // Only the alias bomb has no place: the parser gives up on the whole document.
                if e.location.is_none() && !bytes.is_empty() && !e.message.contains("repetition limit") {
                    failures.push(format!("{name}: no location in `{e}`"));
                }
            }
            (Err(e), Some(field)) => {
                if !e.path.contains(field) || e.location.is_none() {
                    failures.push(format!("{name}: want field `{field}` located, got `{e}`"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Every example spec with one line removed, or cut off mid-line, parses or is refused,
/// never panics; and a refusal is always located.
#[test]
fn damaged_example_specs_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = spec::Presets::load(&root.join("experiments"), root).unwrap();
    let (mut tried, mut refused) = (0, 0);
    for file in spec::default_spec_files(&root.join("experiments")).unwrap() {
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for i in 0..lines.len() {
            let mut without = lines.clone();
            without.remove(i);
            let half: String = lines[i].chars().take(lines[i].chars().count() / 2).collect();
            let cut = format!("{}\n{half}", lines[..i].join("\n"));
            for damaged in [without.join("\n"), cut] {
                tried += 1;
                if let Err(e) = study::parse_study("d.yaml", &damaged, &presets) {
                    refused += 1;
                    assert!(e.location.is_some(), "{e}\n{damaged}");
                }
            }
        }
    }
    assert!(tried > 200 && refused > tried / 4, "{refused} of {tried} refused");
}
