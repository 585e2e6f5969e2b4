//! Every key a spec or preset file may hold, grouped by the map it appears in. The parser
//! accepts exactly these keys (anything else is an error with a did-you-mean), takes units for
//! its messages from here, and `experiments/REFERENCE.md` is checked against this table by a
//! test, so the documentation cannot drift from what is parsed.

/// One key of one kind of map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// The map the key belongs to (a heading in REFERENCE.md).
    pub group: &'static str,
    pub key: &'static str,
    pub ty: &'static str,
    /// SI unit, or "-" for none.
    pub unit: &'static str,
    pub default: &'static str,
}

pub const fn k(
    group: &'static str,
    key: &'static str,
    ty: &'static str,
    unit: &'static str,
    default: &'static str,
) -> Key {
    Key { group, key, ty, unit, default }
}

pub const NUM: &str = "number";
pub const REQ: &str = "required";
pub const FROM_PRESET: &str = "from `preset`, else required";

/// The keys every study shares and the maps several kinds use (flywheel, vehicle, road, ...),
/// in REFERENCE.md's order; each study kind lists its own (`study::all_keys` joins them).
pub const KEYS: &[Key] = &[
    // Keys of every study.
    k("study", "name", "slug ([a-z0-9_-]+)", "-", REQ),
    k("study", "title", "string", "-", "the name"),
    k("study", "study", "a study kind: a `##` group below (`quarter-car`, ...)", "-", REQ),
    k("study", "report", "slug ([a-z0-9_-]+)", "-", "the name"),
    k("study", "report_title", "string", "-", "the first study's title"),
    k("study", "figure", "whole number", "-", "none"),
    k("study", "note", "string", "-", "none"),
    k("study", "budget", NUM, "s", "none: the run's limit (1 h, or `--yes`)"),
    k("study", "paper", "any YAML", "-", "none"),
    // A flywheel: presets/flywheels.yaml entries and inline maps.
    k("flywheel", "preset", "preset name", "-", "none"),
    k("flywheel", "density", NUM, "kg/m^3", FROM_PRESET),
    k("flywheel", "outer_diameter", NUM, "m", FROM_PRESET),
    k("flywheel", "inner_diameter", NUM, "m", FROM_PRESET),
    k("flywheel", "slot_offset", NUM, "m", FROM_PRESET),
    k("flywheel", "slot_length", NUM, "m", FROM_PRESET),
    k("flywheel", "thickness", NUM, "m", FROM_PRESET),
    k("flywheel", "pitch", NUM, "m/rev", FROM_PRESET),
    k("flywheel", "spring_constant", NUM, "N/m", FROM_PRESET),
    k("flywheel", "slot_count", "whole number", "slots", FROM_PRESET),
    k("flywheel", "slider_stop", "`paper` or `slot_end`", "-", "from `preset`, else `paper`"),
    // A vehicle: presets/vehicles.yaml entries and inline maps.
    k("vehicle", "preset", "preset name", "-", "none"),
    k("vehicle", "sprung_mass", NUM, "kg", FROM_PRESET),
    k("vehicle", "unsprung_mass", NUM, "kg", FROM_PRESET),
    k("vehicle", "suspension_stiffness", NUM, "N/m", FROM_PRESET),
    k("vehicle", "suspension_damping", NUM, "N s/m", FROM_PRESET),
    k("vehicle", "tire_stiffness", NUM, "N/m", FROM_PRESET),
    // Values of a `vary` or `parameters` entry, or `omega`: a list, a labelled map, or a range.
    k("range", "from", NUM, "of the parameter", REQ),
    k("range", "to", NUM, "of the parameter", REQ),
    k("range", "step", NUM, "of the parameter", REQ),
    k("road", "speed", NUM, "m/s", "none (required by bump, iso8608, profile)"),
    k("road", "step", "step map", "-", "one of step, bump, sine, sweep, iso8608, profile"),
    k("road", "bump", "bump map", "-", "one of step, bump, sine, sweep, iso8608, profile"),
    k("road", "sine", "sine map", "-", "one of step, bump, sine, sweep, iso8608, profile"),
    k("road", "sweep", "sweep map", "-", "one of step, bump, sine, sweep, iso8608, profile"),
    k("road", "iso8608", "iso8608 map", "-", "one of step, bump, sine, sweep, iso8608, profile"),
    k("road", "profile", "profile map", "-", "one of step, bump, sine, sweep, iso8608, profile"),
    k("step", "height", NUM, "m", REQ),
    k("bump", "height", NUM, "m", REQ),
    k("bump", "length", NUM, "m", REQ),
    k("bump", "shape", "`cosine` or `half_sine`", "-", "cosine"),
    k("bump", "start", NUM, "s", "0"),
    k("sine", "amplitude", NUM, "m", REQ),
    k("sine", "frequency", NUM, "Hz", REQ),
    k("sweep", "amplitude", NUM, "m", REQ),
    k("sweep", "from", NUM, "Hz", REQ),
    k("sweep", "to", NUM, "Hz", REQ),
    k("sweep", "law", "`linear` or `log`", "-", "linear"),
    k("iso8608", "class", "A, B, ..., H", "-", "one of class, roughness"),
    k("iso8608", "roughness", NUM, "m^3", "one of class, roughness"),
    k("iso8608", "waviness", NUM, "-", "2"),
    k("iso8608", "seed", "whole number", "-", REQ),
    k("iso8608", "band", "[n_min, n_max]", "cycles/m", "[0.011, 2.83]"),
    k("iso8608", "length", NUM, "m", "speed x duration"),
    k("profile", "file", "path of a CSV file (distance, height)", "-", REQ),
    k("solver", "rtol", "number in (0, 1e-3]", "-", "1e-9"),
    k("solver", "atol", "number in (0, 1e-6]", "state units", "1e-12"),
    k("solver", "max_step", NUM, "s", "0 (no limit)"),
    k("metrics", "rise_low", NUM, "fraction of peak", "0.1"),
    k("metrics", "rise_high", NUM, "fraction of peak", "0.9"),
    k("metrics", "settling_band", NUM, "fraction of peak", "0.02"),
    k("metrics", "step_after_first_sample", "true or false", "-", "false"),
    k("metrics", "window", "[from, to]", "s", "the whole run"),
];

/// The keys of one group, in schema order.
pub fn keys_of(group: &str) -> impl Iterator<Item = &'static Key> + '_ {
    KEYS.iter().filter(move |k| k.group == group)
}

/// The schema entry of `group.key`.
pub fn key(group: &str, key: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.group == group && k.key == key)
}

/// The unit to print after a value of `group.key` ("" when it has none).
pub fn unit(group: &str, key: &str) -> &'static str {
    match self::key(group, key).map(|k| k.unit) {
        None | Some("-") | Some("state units") | Some("of the parameter") => "",
        Some(u) => u,
    }
}

/// Levenshtein distance, for did-you-mean suggestions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1).min(row[j] + 1).min(diagonal + usize::from(ca != *cb));
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The closest candidate to a misspelt `word`, if any is close enough to be a plausible typo
/// (at most a third of the word's letters changed, and at least 1 letter allowed).
pub fn did_you_mean<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_keys_only() {
        assert_eq!(did_you_mean("densty", ["density", "pitch"]), Some("density"));
        assert_eq!(did_you_mean("sample_rte", ["sample_rate", "duration"]), Some("sample_rate"));
        assert_eq!(did_you_mean("colour", ["density", "pitch"]), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
