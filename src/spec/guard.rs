//! Limits checked on a spec's bytes before the YAML parser sees them: only a regular file is
//! read (not `/dev/zero`, a FIFO, or a link to one), at most [`MAX_SPEC_BYTES`] of it, and its
//! nesting is at most [`MAX_DEPTH`] deep. libyaml's time grows with the square of the nesting
//! (100 000 `[` in a free-form `paper:` value took 39 s), so the depth is measured by a
//! linear pre-scan that only needs to over-estimate it, never to parse YAML.

use crate::safe_fs::{self, Links};
use std::path::Path;

/// Far above any real spec (the paper's largest is 8 KB).
pub const MAX_SPEC_BYTES: u64 = 1 << 20;

/// Far above any real spec (the paper's nest five deep).
pub const MAX_DEPTH: usize = 64;

/// The bytes of a spec or preset file: a regular file (a symlink is followed to one), at most
/// [`MAX_SPEC_BYTES`] long. Never blocks, never reads past the cap.
pub fn read_spec(path: &Path) -> std::io::Result<Vec<u8>> {
    safe_fs::read_capped(path, Links::Follow, MAX_SPEC_BYTES).map_err(|e| {
        if e.kind() == std::io::ErrorKind::InvalidData {
            let message = format!("larger than {MAX_SPEC_BYTES} bytes; specs are limited to 1 MiB");
            std::io::Error::new(std::io::ErrorKind::InvalidData, message)
        } else {
            e
        }
    })
}

/// Where the text first nests deeper than [`MAX_DEPTH`] (1-based line and column), if it does.
///
/// Counted: open flow brackets (`[`, `{`) outside quotes and comments, plus, per line, the
/// block nesting its indentation and compact `- ` / `? ` markers could open. Each can only
/// over-count what the YAML parser will build, so a spec within the limit is never refused
/// for a depth it does not have, and a deep one never reaches the parser.
pub fn too_deep(src: &str) -> Option<(usize, usize)> {
    let mut flow = 0usize;
    // Indentations of the open block levels, as Python's tokenizer keeps them.
    let mut indents: Vec<usize> = Vec::new();
    for (i, line) in src.split('\n').enumerate() {
        let mut column = 0usize;
        let mut chars = line.chars();
        let indent = line.len() - line.trim_start_matches(' ').len();
        let mut rest = &line[indent..];
        if flow == 0 && !rest.trim().is_empty() && !rest.starts_with('#') {
            while indents.last().is_some_and(|&top| top > indent) {
                indents.pop();
            }
            if indents.last().is_none_or(|&top| top < indent) {
                indents.push(indent);
            }
            // Each compact `- ` or `? ` at the start of a line opens one more level.
            let mut block = indents.len();
            while let Some(r) = rest.strip_prefix("- ").or_else(|| rest.strip_prefix("? ")) {
                block += 1;
                rest = r.trim_start_matches(' ');
            }
            if block > MAX_DEPTH {
                return Some((i + 1, indent + 1));
            }
        }
        let mut quote: Option<char> = None;
        let mut previous = ' ';
        while let Some(c) = chars.next() {
            column += 1;
            match quote {
                Some('"') if c == '\\' => {
                    chars.next();
                    column += 1;
                }
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None => match c {
                    '#' if previous.is_whitespace() => break,
                    '"' | '\'' if !previous.is_alphanumeric() => quote = Some(c),
                    '[' | '{' => {
                        flow += 1;
                        if flow > MAX_DEPTH {
                            return Some((i + 1, column));
                        }
                    }
                    ']' | '}' => flow = flow.saturating_sub(1),
                    _ => {}
                },
            }
            previous = c;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_counts_brackets_outside_quotes_and_comments() {
        assert_eq!(too_deep("a: [[1], {b: [2]}]\n"), None);
        let deep = format!("paper: {}1\n", "[".repeat(MAX_DEPTH + 1));
        assert_eq!(too_deep(&deep), Some((1, 8 + MAX_DEPTH)));
        let quoted = format!("title: \"{}\"\n", "[".repeat(1000));
        assert_eq!(too_deep(&quoted), None);
        let comment = format!("a: 1 # {}\n", "{".repeat(1000));
        assert_eq!(too_deep(&comment), None);
        let dashes = format!("a:\n  {}x\n", "- ".repeat(MAX_DEPTH));
        assert_eq!(too_deep(&dashes), Some((2, 3)));
        let stairs: String = (0..=MAX_DEPTH).map(|d| format!("{}k{d}:\n", " ".repeat(d))).collect();
        assert_eq!(too_deep(&stairs), Some((MAX_DEPTH + 1, MAX_DEPTH + 1)));
        // Back out and in again: levels are counted, not columns.
        let wide = format!("a:\n{}b: 1\nc: 2\n", " ".repeat(200));
        assert_eq!(too_deep(&wide), None);
    }
}
