//! `strut:` maps: a suspension network (model::strut) from its YAML, every error located at the
//! node at fault. Each node is a one-key map (`{ spring: 22000 }`, `{ series: [..] }`), with an
//! optional `name` that gives its value a short vary path (`strut.<name>`).

use super::schema::{k, Key, NUM};
use super::{describe, join, Doc, Presets, Rule, SpecError};
use crate::model::strut::{self, Element, Strut};
use serde_yaml::Value;

/// The keys of a strut node and of a variable inerter's map (REFERENCE.md lists them).
pub const KEYS: &[Key] = &[
    k("strut", "spring", NUM, "N/m", "one of the six"),
    k("strut", "damper", NUM, "N s/m", "one of the six"),
    k("strut", "inerter", NUM, "kg", "one of the six"),
    k("strut", "variable_inerter", "variable_inerter map", "-", "one of the six"),
    k("strut", "parallel", "list of strut maps", "-", "one of the six"),
    k("strut", "series", "list of strut maps", "-", "one of the six"),
    k("strut", "name", "name ([a-z][a-z0-9_]*)", "-", "none"),
    k("variable_inerter", "flywheel", "preset name or flywheel map", "-", "required"),
    k("variable_inerter", "model", "`quasi-static`, `momentum` or `slider-dynamics`", "-", "quasi-static"),
    k("variable_inerter", "slider_damping", NUM, "N s/m", "0"),
];

/// Parses a strut at `path`; names must be unique and not a keyword.
pub(crate) fn parse(doc: &Doc, v: &Value, path: &[String], presets: &Presets) -> Result<Strut, SpecError> {
    // A set, not a list: a strut of 20,000 named elements checked each against the others
    // made `plan` quadratic.
    let mut names = std::collections::HashSet::new();
    let strut = node(doc, v, path, presets, &mut names)?;
    strut.check().map_err(|e| doc.error(path, false, e.to_string()))?;
    Ok(strut)
}

fn node(
    doc: &Doc,
    v: &Value,
    path: &[String],
    presets: &Presets,
    names: &mut std::collections::HashSet<String>,
) -> Result<Strut, SpecError> {
    let keys: Vec<&Key> = KEYS.iter().filter(|k| k.group == "strut").collect();
    let fields = doc.strict_in(v, path, "strut", &keys)?;
    let kinds: Vec<(&String, &&Value)> = fields.iter().filter(|(key, _)| key.as_str() != "name").collect();
    let [(keyword, value)] = kinds[..] else {
        let message = format!(
            "a strut node is exactly one of {}, got {}",
            strut::KEYWORDS.join(", "),
            if kinds.is_empty() { "none".to_string() } else { format!("{} of them", kinds.len()) }
        );
        return Err(doc.error(path, false, message));
    };
    let vpath = join(path, keyword);
    let name = match fields.get("name") {
        None => None,
        Some(n) => {
            let npath = join(path, "name");
            let name = doc.string(n, &npath)?;
            let ok = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
                && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
            if !ok || strut::KEYWORDS.contains(&name.as_str()) {
                return Err(doc.error(
                    &npath,
                    false,
                    format!("must be a name of a-z, 0-9 and `_` starting with a letter, and not a keyword, got \"{name}\""),
                ));
            }
            if names.contains(&name) {
                return Err(doc.error(
                    &npath,
                    false,
                    format!("the name `{name}` is already used in this strut"),
                ));
            }
            if matches!(keyword.as_str(), strut::PARALLEL | strut::SERIES) {
                return Err(doc.error(
                    &npath,
                    true,
                    "only an element (not parallel or series) can have a name",
                ));
            }
            names.insert(name.clone());
            Some(name)
        }
    };
    let value_of = |unit: &str| doc.quantity(value, &vpath, Rule::NonNegative, unit);
    let element = match keyword.as_str() {
        strut::SPRING => Element::Spring(value_of("N/m")?),
        strut::DAMPER => Element::Damper(value_of("N s/m")?),
        strut::INERTER => Element::Inerter(value_of("kg")?),
        strut::VARIABLE_INERTER => {
            let keys: Vec<&Key> = KEYS.iter().filter(|k| k.group == "variable_inerter").collect();
            Element::VariableInerter(
                doc.variable_inerter(value, &vpath, ("variable_inerter", &keys), presets)?.0,
            )
        }
        combinator => {
            let Value::Sequence(items) = value else {
                return Err(doc.error(
                    &vpath,
                    false,
                    format!("expected a list of strut maps, got {}", describe(value)),
                ));
            };
            if items.is_empty() {
                return Err(doc.error(
                    &vpath,
                    false,
                    format!("an empty `{combinator}`: give at least one node"),
                ));
            }
            let children = items
                .iter()
                .enumerate()
                .map(|(i, item)| node(doc, item, &join(&vpath, &i.to_string()), presets, names))
                .collect::<Result<Vec<_>, _>>()?;
            if combinator == strut::PARALLEL {
                Element::Parallel(children)
            } else {
                Element::Series(children)
            }
        }
    };
    Ok(Strut { element, name })
}

/// The unit and sign rule of the value at a strut path (`parallel.1.series.1.inerter`, `b1`,
/// `fw.pitch`): element values >= 0, a flywheel parameter as its own.
pub(crate) fn unit_and_rule(strut: &Strut, path: &str) -> (&'static str, Rule) {
    match strut.element_at(path) {
        Some((Element::Spring(_), _)) => ("N/m", Rule::NonNegative),
        Some((Element::Damper(_), _)) => ("N s/m", Rule::NonNegative),
        Some((Element::Inerter(_), _)) => ("kg", Rule::NonNegative),
        Some((Element::VariableInerter(_), p)) if p == crate::model::variable_inerter::SLIDER_DAMPING => {
            ("N s/m", Rule::NonNegative)
        }
        Some((Element::VariableInerter(_), p)) => {
            (super::schema::unit("flywheel", &p), super::flywheel_rule(&p))
        }
        _ => ("", Rule::NonNegative),
    }
}

/// Adds the strut's vary paths (`strut.<position or name>`) to `known`, each once (looked up
/// in a set: a strut has as many paths as elements, and `known` grows by each).
pub(crate) fn add_paths(known: &mut Vec<String>, strut: &Strut) {
    let mut seen: std::collections::HashSet<String> = known.iter().cloned().collect();
    for path in strut.paths() {
        let path = format!("strut.{path}");
        if seen.insert(path.clone()) {
            known.push(path);
        }
    }
}

/// A strut written inline (`--strut '{parallel: [..]}'`); `source` names it in messages.
pub fn parse_text(source: &str, text: &str, presets: &Presets) -> Result<Strut, SpecError> {
    let doc = Doc::parse(source, text)?;
    parse(&doc, &doc.root, &[], presets)
}

/// `parallel(spring 22000 N/m, series(damper 1500 N s/m, inerter 300 kg))`: the network in one line.
// Here, not in `model::strut`: it prints numbers as a spec writes them (`quantity`), which
// the model does not depend on.
impl std::fmt::Display for Strut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let q = crate::format::format_value;
        match &self.element {
            Element::Spring(k) => write!(f, "spring {} N/m", q(*k))?,
            Element::Damper(c) => write!(f, "damper {} N s/m", q(*c))?,
            Element::Inerter(b) => write!(f, "inerter {} kg", q(*b))?,
            Element::VariableInerter(v) if v.model.is_quasi_static() => write!(f, "variable inerter")?,
            Element::VariableInerter(v) => write!(f, "variable inerter ({})", v.model.name())?,
            Element::Parallel(c) | Element::Series(c) => {
                write!(f, "{}(", self.element.keyword())?;
                for (i, child) in c.iter().enumerate() {
                    write!(f, "{}{child}", if i > 0 { ", " } else { "" })?;
                }
                write!(f, ")")?;
            }
        }
        match &self.name {
            Some(name) => write!(f, " [{name}]"),
            None => Ok(()),
        }
    }
}
