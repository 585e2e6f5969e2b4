//! Numbers and words as inerterlab prints them anywhere (terminal, charts, reports): numbers
//! at a printed precision, an input as the spec writes it, text safe for a terminal, slugs.
//!
//! Every number a report prints goes through here, so the snapshot tests of the report data
//! see exactly the digits a reader sees.

/// A count as a reader reads it: 4,800.
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Shortest round-trip text of a number: `700.0` as `700`, `0.045` as `0.045`, and very
/// small or large magnitudes in exponent form (`1e-9`, not `0.000000001`).
pub fn format_value(v: f64) -> String {
    ValueText(v).to_string()
}

/// A value as a label names it (a run's `slot_length = 0.0375`): [`format_value`] at most 12
/// significant digits, so a `{ from, to, step }` grid's point from + i step, which carries the
/// sum's rounding (0.037500000000000006), reads as the decimal the spec meant. A value of 12
/// digits or fewer prints as [`format_value`] has it. Labels only: the results, the inputs and
/// the cache keys hold the value itself.
pub fn label_value(v: f64) -> String {
    let full = format_value(v);
    if !v.is_finite() || v == 0.0 {
        return full;
    }
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    let short = format_value(rounded);
    if short.len() < full.len() {
        short
    } else {
        full
    }
}

/// [`format_value`] as a `Display`, to write a value where it goes without a `String` first
/// (a pack's index writes 100,000 of them).
pub struct ValueText(pub f64);

impl std::fmt::Display for ValueText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (v, magnitude) = (self.0, self.0.abs());
        if magnitude != 0.0 && magnitude.is_finite() && !(1e-4..1e15).contains(&magnitude) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// `x` with `decimals` digits after the point; "n/a" for NaN or infinity. Never prints "-0.0".
pub fn fixed(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return "n/a".to_string();
    }
    if x.abs() >= HUGE {
        return huge(x);
    }
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// From this magnitude on, numbers are printed in exponent form: `1e300` in fixed notation
/// is 301 digits.
const HUGE: f64 = 1e15;

/// A huge magnitude in exponent form, five significant digits at most ("1.7977e308", "1e300").
fn huge(x: f64) -> String {
    let s = format!("{x:.4e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

/// `x` to `digits` significant digits ("0.0012", "3.5", "1200"), for a value with no
/// quantity to give its precision (a gain, a difference the figure cannot show).
pub fn significant(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return fixed(x, 0);
    }
    let decimals = (digits - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    fixed(x, decimals)
}

/// Text safe to print on a terminal: control characters (ESC starts a terminal command) and
/// the bidirectional overrides and isolates (which make text read other than it is) become
/// visible `\u{..}` escapes; everything else is kept.
pub fn terminal_safe(text: &str) -> String {
    let hidden = |c: char| {
        c.is_control()
            || matches!(c, '\u{200e}' | '\u{200f}' | '\u{061c}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
    };
    // Printable ASCII hides nothing (`plan` prints 100,000 labels).
    if text.bytes().all(|b| (b' '..=b'~').contains(&b)) || !text.chars().any(hidden) {
        return text.to_string();
    }
    text.chars().map(|c| if hidden(c) { c.escape_unicode().to_string() } else { c.to_string() }).collect()
}

/// As [`fixed`], with an explicit sign ("+1.23", "-1.23", "0.00").
pub fn signed(x: f64, decimals: usize) -> String {
    let s = fixed(x, decimals);
    if s.starts_with('-') || s == "n/a" || s.chars().all(|c| c == '0' || c == '.') {
        s
    } else {
        format!("+{s}")
    }
}

/// An input value as written in a spec: the shortest decimal that reads back as the same f64
/// (small magnitudes such as solver tolerances in exponent form, "1e-9").
pub fn input(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= HUGE) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `text` to follow other words in a sentence: its first letter lowercased, unless its first
/// word is a symbol or an acronym ("J1", "RMS", "Gd(n0)", "ω"), which keep their case:
/// "Optimum of J1", "Optimum of RMS body acceleration", "against vehicle speed v".
pub fn lower_first(text: &str) -> String {
    let word = text.split_whitespace().next().unwrap_or("");
    let letters = word.chars().filter(|c| c.is_alphabetic()).count();
    let symbol =
        letters < 2 || word.chars().skip(1).any(|c| c.is_uppercase() || c.is_ascii_digit() || c == '(');
    let mut chars = text.chars();
    match chars.next() {
        Some(first) if !symbol => first.to_lowercase().chain(chars).collect(),
        _ => text.to_string(),
    }
}

/// A file-name-safe slug: lowercase ASCII letters and digits, other runs become one '-'.
pub fn slug(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    while out.ends_with('-') {
        out.pop();
    }
    if out.is_empty() {
        out.push_str("study");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(significant(0.0012345, 2), "0.0012");
        assert_eq!(significant(3.46, 2), "3.5");
        assert_eq!(significant(1234.0, 2), "1234");
        assert_eq!(significant(0.0, 2), "0");
    }

    #[test]
    fn symbols_and_acronyms_keep_their_case_inside_a_sentence() {
        assert_eq!(lower_first("J1 (m/s²)"), "J1 (m/s²)");
        assert_eq!(lower_first("RMS body acceleration (m/s²)"), "RMS body acceleration (m/s²)");
        assert_eq!(lower_first("Vehicle speed v (m/s)"), "vehicle speed v (m/s)");
        assert_eq!(lower_first("Gd(n0) (m³)"), "Gd(n0) (m³)");
        assert_eq!(lower_first("k (N/m)"), "k (N/m)");
        assert_eq!(lower_first(""), "");
    }

    #[test]
    fn terminal_safe_shows_escapes_and_bidi_overrides() {
        assert_eq!(terminal_safe("Steel"), "Steel");
        assert_eq!(terminal_safe("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(terminal_safe("x\u{202e}y\n"), "x\\u{202e}y\\u{a}");
    }

    #[test]
    fn huge_numbers_are_printed_in_exponent_form() {
        assert_eq!(fixed(1e300, 2), "1e300");
        assert_eq!(fixed(-f64::MAX, 0), "-1.7977e308");
        assert_eq!(input(1e300), "1e300");
        assert_eq!(input(f64::MAX), "1.7976931348623157e308");
        assert_eq!(fixed(123456.0, 1), "123456.0");
    }

    #[test]
    fn fixed_rounds_and_drops_negative_zero() {
        assert_eq!(fixed(2.004_43, 4), "2.0044");
        assert_eq!(fixed(-0.000_01, 2), "0.00");
        assert_eq!(fixed(f64::NAN, 2), "n/a");
        assert_eq!(signed(1.5, 1), "+1.5");
        assert_eq!(signed(-1.5, 1), "-1.5");
        assert_eq!(signed(0.0, 1), "0.0");
        assert_eq!(input(1e-9), "1e-9");
        assert_eq!(input(0.025), "0.025");
        assert_eq!(input(2700.0), "2700");
    }

    #[test]
    fn slug_is_file_safe() {
        assert_eq!(slug("Fig 3: Density!"), "fig-3-density");
        assert_eq!(slug("***"), "study");
    }
}
