//! Text for the templates: Markdown escaping, and prose's `code` spans in HTML and Markdown.
//! Numbers are printed by [`crate::format`] (re-exported here for the views).

pub use crate::format::{fixed, input, lower_first, signed, significant, slug};

/// Escapes text for Markdown (CommonMark / GitHub): characters that start emphasis, code,
/// links, raw HTML, table cells, strikethrough, math or an entity are backslash-escaped
/// everywhere; those that only start a block (headings, lists, quotes) where a line begins.
/// Braces are escaped too, so `{{ }}` in a label never reaches a later template pass
/// (mdBook, Jekyll).
pub fn markdown_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    let chars: Vec<char> = text.chars().collect();
    let mut line_start = true;
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        match c {
            '\\' | '`' | '*' | '_' | '{' | '}' | '[' | ']' | '<' | '>' | '|' | '~' | '$' | '&' => {
                out.push('\\');
                out.push(c);
            }
            '#' | '-' | '+' | '=' if line_start => {
                out.push('\\');
                out.push(c);
            }
            // An ordered-list marker: up to 9 digits, then '.' or ')', then a space or the end.
            d if d.is_ascii_digit() && line_start => {
                let end = (i..chars.len()).find(|&j| !chars[j].is_ascii_digit()).unwrap_or(chars.len());
                out.extend(&chars[i..end]);
                let marker = end - i <= 9
                    && matches!(chars.get(end), Some('.' | ')'))
                    && chars.get(end + 1).is_none_or(|n| n.is_whitespace());
                if marker {
                    out.push('\\');
                }
                line_start = false;
                i = end;
                continue;
            }
            _ => out.push(c),
        }
        line_start = c == '\n' || (line_start && c == ' ');
        i += 1;
    }
    out
}

/// [`markdown_escape`] for a table cell: line breaks become spaces so the row stays one line.
pub fn markdown_cell(text: &str) -> String {
    let one_line: String = text.chars().map(|c| if c == '\n' || c == '\r' { ' ' } else { c }).collect();
    markdown_escape(&one_line)
}

/// HTML-escapes `text` and turns Markdown-style `code` spans into `<code>` elements, so prose
/// quoted from doc comments (the glossary) reads the same in HTML as in Markdown. An unpaired
/// backtick stays a backtick.
pub fn html_code_spans(text: &str) -> String {
    with_code_spans(text, html_escape, |code| format!("<code>{}</code>", html_escape(code)))
}

/// [`markdown_escape`]s `text` but keeps its paired `code` spans as code spans, so they render
/// as code rather than as literal backticks. An unpaired backtick is escaped.
pub fn markdown_code_spans(text: &str) -> String {
    // A span's text is never interpreted by Markdown; it holds no backtick (split on them).
    with_code_spans(text, markdown_escape, |code| format!("`{code}`"))
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#x27;")
}

/// `text` with its prose through `escape` and its paired backtick spans through `code`; an
/// unpaired backtick and what follows it are prose.
fn with_code_spans(text: &str, escape: impl Fn(&str) -> String, code: impl Fn(&str) -> String) -> String {
    let parts: Vec<&str> = text.split('`').collect();
    let mut out = String::with_capacity(text.len() + 16);
    for (i, part) in parts.iter().enumerate() {
        let inside = i % 2 == 1;
        if inside && i == parts.len() - 1 {
            out.push_str(&escape(&format!("`{part}")));
        } else if inside {
            out.push_str(&code(part));
        } else {
            out.push_str(&escape(part));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{html_code_spans, markdown_cell, markdown_code_spans, markdown_escape};

    #[test]
    fn code_spans_are_escaped_and_wrapped() {
        assert_eq!(html_code_spans("a `low` b"), "a <code>low</code> b");
        assert_eq!(html_code_spans("`<script>` & `x"), "<code>&lt;script&gt;</code> &amp; `x");
        assert_eq!(html_code_spans("no spans"), "no spans");
    }

    #[test]
    fn markdown_code_spans_stay_code() {
        assert_eq!(markdown_code_spans("set `road.speed` *here*"), r"set `road.speed` \*here\*");
        assert_eq!(markdown_code_spans("`a_b` and `c"), r"`a_b` and \`c");
    }

    #[test]
    fn markdown_escape_neutralises_control_characters() {
        assert_eq!(markdown_escape("a*b*_c_ | `d`"), r"a\*b\*\_c\_ \| \`d\`");
        assert_eq!(markdown_escape("<script>x</script>"), r"\<script\>x\</script\>");
        assert_eq!(markdown_escape("[l](u) & $x$ ~~s~~"), r"\[l\](u) \& \$x\$ \~\~s\~\~");
        assert_eq!(markdown_escape("{{ x }}"), r"\{\{ x \}\}");
        assert_eq!(
            markdown_escape("# h\n- item\n1. one\n2) two\n264.64"),
            "\\# h\n\\- item\n1\\. one\n2\\) two\n264.64"
        );
        assert_eq!(markdown_escape("> quote"), "\\> quote");
        assert_eq!(markdown_escape("slot_length = 0.045"), r"slot\_length = 0.045");
        assert_eq!(markdown_escape("a - b, 2. x"), "a - b, 2. x");
        assert_eq!(markdown_cell("two\nlines"), "two lines");
    }
}
