//! `experiments/REFERENCE.md` lists exactly the keys the parser accepts, with the schema's
//! type, unit and default, and a meaning for each.

use inerterlab::spec::schema::Key;
use std::collections::BTreeSet;

/// (group, key, type, unit, default, meaning) of every table row, under `## `group`` headings.
fn documented() -> Vec<[String; 6]> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/REFERENCE.md");
    let text = std::fs::read_to_string(path).unwrap();
    let mut group = None;
    let mut rows = Vec::new();
    for line in text.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            group = heading.split('`').nth(1).map(str::to_string);
        } else if line.starts_with("| `") {
            let cells: Vec<String> =
                line.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect();
            assert_eq!(cells.len(), 5, "a row must have 5 cells: {line}");
            let group =
                group.clone().unwrap_or_else(|| panic!("row before any `## `group`` heading: {line}"));
            let key = cells[0].trim_matches('`').to_string();
            rows.push([group, key, cells[1].clone(), cells[2].clone(), cells[3].clone(), cells[4].clone()]);
        }
    }
    rows
}

fn schema_row(k: &Key) -> [String; 5] {
    [k.group, k.key, k.ty, k.unit, k.default].map(str::to_string)
}

#[test]
fn the_reference_lists_exactly_the_schema() {
    let doc = documented();
    let documented: BTreeSet<[String; 5]> =
        doc.iter().map(|r| [r[0].clone(), r[1].clone(), r[2].clone(), r[3].clone(), r[4].clone()]).collect();
    let keys = inerterlab::study::all_keys();
    let schema: BTreeSet<[String; 5]> = keys.iter().map(schema_row).collect();
    let missing: Vec<_> = schema.difference(&documented).collect();
    let extra: Vec<_> = documented.difference(&schema).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "not documented: {missing:?}\nnot in the schema: {extra:?}"
    );
    assert_eq!(doc.len(), keys.len(), "a key is documented twice");
    for row in &doc {
        assert!(row[5].len() > 3, "`{}.{}` has no meaning", row[0], row[1]);
    }
}
