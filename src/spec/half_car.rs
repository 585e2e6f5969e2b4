//! A `half_car:` map (model::half_car): the body's mass, pitch inertia and axle positions,
//! and each axle's wheel, tyre and suspension (a spring and a damper, or any `strut:`).

use super::schema::{k, Key, NUM, REQ};
use super::{join, Doc, Presets, Rule, SpecError};
use crate::model::half_car::{Axle, HalfCar};
use crate::model::strut::Strut;
use serde_yaml::Value;

/// The keys of a `half_car:` map and of its `front:` and `rear:` axles (REFERENCE.md lists
/// them under these groups).
pub const KEYS: &[Key] = &[
    k("half_car", "sprung_mass", NUM, "kg", REQ),
    k("half_car", "pitch_inertia", NUM, "kg m^2", REQ),
    k("half_car", "front_distance", NUM, "m", REQ),
    k("half_car", "rear_distance", NUM, "m", REQ),
    k("half_car", "front", "axle map", "-", REQ),
    k("half_car", "rear", "axle map", "-", REQ),
    k("axle", "unsprung_mass", NUM, "kg", REQ),
    k("axle", "tire_stiffness", NUM, "N/m", REQ),
    k("axle", "suspension_stiffness", NUM, "N/m", "required without `strut`"),
    k("axle", "suspension_damping", NUM, "N s/m", "required without `strut`"),
    k("axle", "strut", "strut map", "-", "none: the spring and damper"),
];

fn unit(group: &str, key: &str) -> &'static str {
    KEYS.iter().find(|k| k.group == group && k.key == key).map_or("", |k| k.unit)
}

/// The half car of a document whose root holds `half_car:`, `None` for any other document.
pub fn from_doc(doc: &Doc, presets: &Presets) -> Result<Option<HalfCar>, SpecError> {
    let Value::Mapping(root) = &doc.root else { return Ok(None) };
    let Some(v) = root.get("half_car") else { return Ok(None) };
    if root.len() > 1 {
        let other = root.keys().filter_map(|k| k.as_str()).find(|k| *k != "half_car").unwrap_or("?");
        return Err(doc.error(&[other.to_string()], true, "a half-car file holds `half_car:` alone"));
    }
    at(doc, v, &["half_car".to_string()], presets).map(Some)
}

/// The `half_car:` map `v` at `path` (a file's root key, or a study's `vehicle.half_car`).
pub fn at(doc: &Doc, v: &Value, path: &[String], presets: &Presets) -> Result<HalfCar, SpecError> {
    let path = path.to_vec();
    let fields = doc.strict_in(v, &path, "half_car", &crate::study::group(KEYS, "half_car"))?;
    let number = |key: &str| -> Result<f64, SpecError> {
        let fpath = join(&path, key);
        let fv = fields.get(key).ok_or_else(|| doc.error(&path, false, format!("missing `{key}`")))?;
        doc.quantity(fv, &fpath, Rule::Positive, unit("half_car", key))
    };
    let axle = |key: &str| -> Result<Axle, SpecError> {
        let apath = join(&path, key);
        let av = fields.get(key).ok_or_else(|| doc.error(&path, false, format!("missing `{key}`")))?;
        axle(doc, av, &apath, presets)
    };
    Ok(HalfCar {
        sprung_mass: number("sprung_mass")?,
        pitch_inertia: number("pitch_inertia")?,
        front_distance: number("front_distance")?,
        rear_distance: number("rear_distance")?,
        front: axle("front")?,
        rear: axle("rear")?,
    })
}

/// The unit of a half car's input path (`pitch_inertia`, `front.tire_stiffness`); a strut's
/// element's is the strut's (`spec::strut::unit_and_rule`).
pub fn unit_of(path: &str) -> &'static str {
    match path.split_once('.') {
        Some(("front" | "rear", rest)) => unit("axle", rest),
        _ => unit("half_car", path),
    }
}

fn axle(doc: &Doc, v: &Value, path: &[String], presets: &Presets) -> Result<Axle, SpecError> {
    let fields = doc.strict_in(v, path, "axle", &crate::study::group(KEYS, "axle"))?;
    let number = |key: &str, rule: Rule| -> Result<f64, SpecError> {
        let fv = fields.get(key).ok_or_else(|| doc.error(path, false, format!("missing `{key}`")))?;
        doc.quantity(fv, &join(path, key), rule, unit("axle", key))
    };
    let strut = match fields.get("strut") {
        Some(sv) => {
            for unused in ["suspension_stiffness", "suspension_damping"] {
                if fields.contains_key(unused) {
                    let message =
                        format!("`{unused}` is unused beside a `strut` (the strut is the whole suspension)");
                    return Err(doc.error(&join(path, unused), true, message));
                }
            }
            super::strut::parse(doc, sv, &join(path, "strut"), presets)?
        }
        None => Strut::parallel_layout(
            number("suspension_stiffness", Rule::Positive)?,
            number("suspension_damping", Rule::NonNegative)?,
            0.0,
        ),
    };
    Ok(Axle {
        unsprung_mass: number("unsprung_mass", Rule::Positive)?,
        tire_stiffness: number("tire_stiffness", Rule::Positive)?,
        strut,
    })
}

/// A half car from `text` (a file's contents, or `--vehicle`'s inline map); `None` when the
/// text holds no `half_car:`.
pub fn from_text(what: &str, text: &str, presets: &Presets) -> Result<Option<HalfCar>, SpecError> {
    let doc = Doc::parse(what, text)?;
    from_doc(&doc, presets)
}
