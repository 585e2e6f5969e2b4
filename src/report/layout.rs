//! Presentation rules every report obeys, whatever its kind: tables fit the page.
//!
//! Applied to the report data just before it is rendered ([`fit_report`]), after `snapshot`
//! has read the numbers, so the layout never moves a snapshot: a transposed or split table
//! prints the same cells. The rules, in order:
//!
//! 1. a table too wide for the page is transposed when its transpose fits (a few rows of many
//!    columns: a row per frequency or per design becomes a column), else split into parts of
//!    columns that fit, each repeating the leading label columns;
//! 2. a table of more than [`MAX_ROWS`] rows shows [`SUMMARY_ROWS`] of them, evenly spaced from
//!    the first to the last, and carries the whole table folded beside them (`all_rows`, a
//!    `<details>` block in the templates).
//!
//! Widths are estimated from the text, at the stylesheet's table font (`_style.html.j2`: 0.92rem
//! of a 16 px system font, cells padded 0.55rem a side); `tests/browser/run.sh` checks the
//! result in a real browser at 1280 px.

use super::data::{is_numeric_column, ReportData, StudySection, Table};

/// The width tables get: `main`'s 980 px less its padding of 1.5rem a side.
pub const PAGE_PX: f64 = 932.0;
/// An average glyph of the table font (0.92 × 16 px; digits are tabular and about this wide).
const GLYPH_PX: f64 = 8.0;
/// The same in the headers' bold (measured: a 9-column sweep table estimated so came to within
/// 1 % of Chromium's 981 px).
const HEADER_GLYPH_PX: f64 = 9.0;
/// Padding and border of a cell.
const CELL_PX: f64 = 19.0;
/// A text cell longer than this wraps (at spaces) when the table is short of room.
const WRAP_CHARS: usize = 24;
/// Tables longer than this are summarised.
pub const MAX_ROWS: usize = 40;
/// Rows a summarised table shows.
pub const SUMMARY_ROWS: usize = 12;

/// Every table of the report (its parts', study sections' and provenance's), fitted.
pub fn fit_report(report: &mut ReportData) {
    for part in &mut report.parts {
        part.sections.iter_mut().for_each(fit_section);
        part.tables = std::mem::take(&mut part.tables).into_iter().flat_map(fit).collect();
    }
    report.studies.iter_mut().for_each(fit_section);
    // The spec table's long column is a hash that breaks anywhere: it is only ever long.
    let specs = &mut report.provenance.specs;
    *specs = summarise(specs.clone());
}

fn fit_section(section: &mut StudySection) {
    section.tables = std::mem::take(&mut section.tables).into_iter().flat_map(fit).collect();
    let mut inputs = section.inputs.clone();
    inputs.rows.iter_mut().flatten().for_each(soften);
    section.inputs = summarise(inputs);
}

/// One table as the page shows it: itself, transposed, or split into parts; each summarised
/// when long.
pub fn fit(mut table: Table) -> Vec<Table> {
    for row in &mut table.rows {
        row.iter_mut().for_each(soften);
    }
    let parts = if width_px(&table) <= PAGE_PX {
        vec![table]
    } else {
        let transposed = transpose(&table);
        if width_px(&transposed) <= PAGE_PX {
            vec![transposed]
        } else {
            split(table)
        }
    };
    parts.into_iter().map(summarise).collect()
}

/// The width a browser needs for the table without squeezing cells below readable widths:
/// numeric cells do not wrap, text cells wrap at [`WRAP_CHARS`] (never inside a word), headers
/// at their longest word.
pub fn width_px(table: &Table) -> f64 {
    (0..table.header.len()).map(|c| column_px(table, c)).sum()
}

fn column_px(table: &Table, c: usize) -> f64 {
    let numeric = table.numeric.get(c).copied().unwrap_or(false);
    let header = table.header.get(c).map_or(0, |h| longest_word(h)) as f64 * HEADER_GLYPH_PX;
    let cells = table.rows.iter().filter_map(|r| r.get(c)).map(|cell| {
        let chars = cell.chars().count();
        if numeric {
            chars
        } else {
            chars.min(WRAP_CHARS).max(longest_word(cell))
        }
    });
    (cells.max().unwrap_or(0) as f64 * GLYPH_PX).max(header) + CELL_PX
}

fn longest_word(text: &str) -> usize {
    text.split(|c: char| c.is_whitespace() || c == BREAK).map(|w| w.chars().count()).max().unwrap_or(0)
}

/// A zero-width space: where a browser may break a line that has no space.
const BREAK: char = '\u{200b}';
/// Words longer than this (a JSON list, a long input path) get break opportunities.
const LONG_WORD: usize = 40;

/// Lets a cell's overlong words break after their separators (`,` `.` `/` `_` `]`), so that
/// one such word does not widen its table past the page; the text reads the same.
fn soften(cell: &mut String) {
    if longest_word(cell) <= LONG_WORD {
        return;
    }
    *cell = cell
        .chars()
        .flat_map(|c| {
            let after = matches!(c, ',' | '.' | '/' | '_' | ']');
            std::iter::once(c).chain(after.then_some(BREAK))
        })
        .collect();
}

/// Rows become columns: the header's first cell stays, the other header cells become the first
/// column, and each row becomes a column headed by its first cell.
fn transpose(table: &Table) -> Table {
    let width = table.header.len();
    let header: Vec<String> = table
        .header
        .iter()
        .take(1)
        .cloned()
        .chain(table.rows.iter().map(|r| r.first().cloned().unwrap_or_default()))
        .collect();
    let rows: Vec<Vec<String>> = (1..width)
        .map(|c| {
            std::iter::once(table.header[c].clone())
                .chain(table.rows.iter().map(|r| r.get(c).cloned().unwrap_or_default()))
                .collect()
        })
        .collect();
    let numeric = (0..header.len()).map(|c| c > 0 && is_numeric_column(&rows, c)).collect();
    Table { header, rows, numeric, ..table.clone() }
}

/// Parts of the table's columns, each as wide as fits, each repeating the leading columns that
/// tell its rows apart (the text columns before the first number and as many more as it takes
/// for no two rows to share them: a configuration and its varied inputs), at most half the page.
fn split(table: Table) -> Vec<Table> {
    let width = table.header.len();
    let text = table.numeric.iter().take_while(|n| !**n).count().clamp(1, width.max(1));
    let distinct = |k: usize| {
        let keys: std::collections::BTreeSet<&[String]> =
            table.rows.iter().map(|r| &r[..k.min(r.len())]).collect();
        keys.len() == table.rows.len()
    };
    let mut labels = (text..width).find(|&k| distinct(k)).unwrap_or(text);
    while labels > 1 && (0..labels).map(|c| column_px(&table, c)).sum::<f64>() > PAGE_PX / 2.0 {
        labels -= 1;
    }
    let label_px: f64 = (0..labels).map(|c| column_px(&table, c)).sum();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut used = label_px;
    for c in labels..width {
        let px = column_px(&table, c);
        match groups.last_mut() {
            Some(group) if used + px <= PAGE_PX => group.push(c),
            _ => {
                groups.push(vec![c]);
                used = label_px;
            }
        }
        used += px;
    }
    if groups.len() <= 1 {
        // One column too wide even alone: its text wraps, nothing to split.
        return vec![table];
    }
    // As many parts, with the columns shared out evenly, when those fit too (no part of one
    // column beside parts of eight).
    let columns: Vec<usize> = (labels..width).collect();
    let even: Vec<Vec<usize>> =
        columns.chunks(columns.len().div_ceil(groups.len())).map(<[usize]>::to_vec).collect();
    let fits =
        |group: &Vec<usize>| label_px + group.iter().map(|&c| column_px(&table, c)).sum::<f64>() <= PAGE_PX;
    if even.len() == groups.len() && even.iter().all(fits) {
        groups = even;
    }
    let parts = groups.len();
    groups
        .into_iter()
        .enumerate()
        .map(|(i, group)| {
            let columns: Vec<usize> = (0..labels).chain(group).collect();
            let pick = |row: &Vec<String>| {
                columns.iter().map(|&c| row.get(c).cloned().unwrap_or_default()).collect()
            };
            let first = columns[labels] + 1;
            let last = columns[columns.len() - 1] + 1;
            Table {
                id: format!("{}-part{}", table.id, i + 1),
                caption: format!(
                    "{} (part {} of {parts}: columns {first}-{last} of {width})",
                    table.caption,
                    i + 1
                ),
                header: pick(&table.header),
                numeric: columns.iter().map(|&c| table.numeric.get(c).copied().unwrap_or(false)).collect(),
                rows: table.rows.iter().map(pick).collect(),
                // The notes once, under the last part.
                notes: if i + 1 == parts { table.notes.clone() } else { Vec::new() },
                ..table.clone()
            }
        })
        .collect()
}

/// A long table shows [`SUMMARY_ROWS`] rows, evenly spaced and including the first and the
/// last, with the whole table in `all_rows`.
pub fn summarise(mut table: Table) -> Table {
    let n = table.rows.len();
    if n <= MAX_ROWS {
        return table;
    }
    let picked: Vec<usize> = (0..SUMMARY_ROWS).map(|i| i * (n - 1) / (SUMMARY_ROWS - 1)).collect();
    table.all_rows = std::mem::take(&mut table.rows);
    table.rows = picked.iter().map(|&i| table.all_rows[i].clone()).collect();
    table.summary = format!("{SUMMARY_ROWS} of its {n} rows, evenly spaced; all {n} in the table below");
    table
}
