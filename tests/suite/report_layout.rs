//! The presentation rules of `report::layout`: every table fits the page (transposed or split
//! when wide), a long one is summarised with its whole rows kept, and no cell is lost.

use inerterlab::report::data::Table;
use inerterlab::report::layout::{fit, summarise, width_px, MAX_ROWS, PAGE_PX, SUMMARY_ROWS};

fn table(header: Vec<String>, rows: Vec<Vec<String>>) -> Table {
    let numeric = (0..header.len()).map(|c| c > 0).collect();
    Table {
        id: "t".into(),
        number: String::new(),
        caption: "A table".into(),
        header,
        numeric,
        rows,
        notes: vec!["a note".into()],
        all_rows: Vec::new(),
        summary: String::new(),
    }
}

/// `rows` rows of a label and `columns` numbers each.
fn grid(rows: usize, columns: usize) -> Table {
    let header =
        std::iter::once("Design".to_string()).chain((1..=columns).map(|c| format!("f = {c} Hz"))).collect();
    let rows = (0..rows)
        .map(|r| {
            std::iter::once(format!("design {r}"))
                .chain((1..=columns).map(|c| format!("{:.4}", (r * 1000 + c) as f64 / 7.0)))
                .collect()
        })
        .collect();
    table(header, rows)
}

/// Every (row label, column header) -> cell of a table, whatever its orientation.
fn cells(t: &Table, transposed: bool) -> Vec<(String, String, String)> {
    let rows = if t.all_rows.is_empty() { &t.rows } else { &t.all_rows };
    let mut out = Vec::new();
    for row in rows {
        for (c, cell) in row.iter().enumerate().skip(1) {
            let (r, h) = (row[0].clone(), t.header[c].clone());
            out.push(if transposed { (h, r, cell.clone()) } else { (r, h, cell.clone()) });
        }
    }
    out.sort();
    out
}

#[test]
fn a_narrow_short_table_is_left_alone() {
    let t = grid(5, 4);
    assert!(width_px(&t) <= PAGE_PX);
    let fitted = fit(t.clone());
    assert_eq!(fitted.len(), 1);
    assert_eq!(fitted[0].rows, t.rows);
    assert!(fitted[0].all_rows.is_empty() && fitted[0].summary.is_empty());
}

#[test]
fn a_few_rows_of_many_columns_are_transposed() {
    // Three designs at 60 frequencies: 60 columns, far wider than the page.
    let t = grid(3, 60);
    assert!(width_px(&t) > 5.0 * PAGE_PX);
    let fitted = fit(t.clone());
    assert_eq!(fitted.len(), 1);
    let f = &fitted[0];
    assert_eq!(f.header, ["Design", "design 0", "design 1", "design 2"]);
    assert!(width_px(f) <= PAGE_PX);
    // 60 rows now: summarised, the whole table kept.
    assert_eq!(f.rows.len(), SUMMARY_ROWS);
    assert_eq!(f.all_rows.len(), 60);
    assert_eq!(cells(f, true), cells(&t, false));
    assert_eq!(f.numeric, [false, true, true, true]);
}

#[test]
fn a_table_wide_both_ways_is_split_into_parts_that_fit() {
    // 30 rows of 25 columns: too wide, and its transpose too.
    let t = grid(30, 25);
    assert!(width_px(&t) > PAGE_PX);
    let parts = fit(t.clone());
    assert!(parts.len() >= 2, "{} parts", parts.len());
    let mut headers: Vec<String> = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        assert!(width_px(p) <= PAGE_PX, "part {i} is {} px", width_px(p));
        assert_eq!(p.header[0], "Design", "each part repeats the label column");
        assert_eq!(p.rows.len(), 30);
        assert!(p.caption.contains(&format!("part {} of {}", i + 1, parts.len())), "{}", p.caption);
        assert_eq!(p.notes.is_empty(), i + 1 < parts.len(), "the notes once, under the last part");
        headers.extend(p.header[1..].iter().cloned());
    }
    assert_eq!(headers, t.header[1..], "every column once, in order");
    let ids: std::collections::BTreeSet<&String> = parts.iter().map(|p| &p.id).collect();
    assert_eq!(ids.len(), parts.len(), "each part its own anchor");
}

#[test]
fn a_long_table_shows_evenly_spaced_rows_and_keeps_them_all() {
    let t = grid(200, 3);
    let s = summarise(t.clone());
    assert_eq!(s.rows.len(), SUMMARY_ROWS);
    assert_eq!(s.all_rows, t.rows);
    assert_eq!(s.rows.first(), t.rows.first());
    assert_eq!(s.rows.last(), t.rows.last());
    assert!(s.summary.contains("200 rows"), "{}", s.summary);
    // At the limit nothing is folded.
    let edge = summarise(grid(MAX_ROWS, 3));
    assert_eq!(edge.rows.len(), MAX_ROWS);
    assert!(edge.all_rows.is_empty());
}
