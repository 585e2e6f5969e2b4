//! The `road:` map of a spec (and `simulate --road`, the same map written as a YAML flow map):
//! `speed` beside exactly one profile (`step`, `bump`, `sine`, `sweep`, `iso8608`, `profile`).
//! Numbers are checked by the model's own `Road::check` once the run's duration is known, so
//! the rules live in `model::road`; errors here name the field and its position.

use super::{describe, join, unknown, Doc, Rule, SpecError};
use crate::model::road::{self, iso8608, Bump, BumpShape, MeasuredProfile, Profile, RandomRoad, Road};
use crate::model::road::{Sine, Step, Sweep, SweepLaw};
use serde_yaml::Value;
use std::collections::BTreeMap;
use std::path::Path;

impl Doc<'_> {
    /// A `road:` map at `path`, resolved (a measured profile read from `root`) and checked for a
    /// run of `duration` [s].
    pub(crate) fn road_map(
        &self,
        v: &Value,
        path: &[String],
        root: &Path,
        duration: f64,
    ) -> Result<Road, SpecError> {
        let rf = self.strict(v, path, &["road"])?;
        let speed = match rf.get("speed") {
            Some(s) => Some(self.quantity(s, &join(path, "speed"), Rule::Positive, "m/s")?),
            None => None,
        };
        let kinds: Vec<&str> = road::KINDS.iter().map(|(k, _)| *k).collect();
        let given: Vec<&String> = rf.keys().filter(|k| kinds.contains(&k.as_str())).collect();
        let [kind] = given[..] else {
            let message = if given.is_empty() {
                format!("missing the profile: give one of {}", kinds.join(", "))
            } else {
                format!(
                    "give exactly one profile, got {}",
                    given.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(", ")
                )
            };
            return Err(self.error(path, false, message));
        };
        let kpath = join(path, kind);
        let f = self.strict(rf[kind.as_str()], &kpath, &[kind.as_str()])?;
        let num = |key: &str| -> Result<Option<f64>, SpecError> {
            f.get(key).map(|x| self.number(x, &join(&kpath, key))).transpose()
        };
        let need = |key: &str| -> Result<f64, SpecError> {
            num(key)?.ok_or_else(|| self.error(&kpath, false, format!("missing `{key}`")))
        };
        let profile = match kind.as_str() {
            "step" => Profile::Step(Step { height: need("height")? }),
            "bump" => Profile::Bump(Bump {
                height: need("height")?,
                length: need("length")?,
                shape: self
                    .choice(
                        &f,
                        &kpath,
                        "shape",
                        &[("cosine", BumpShape::Cosine), ("half_sine", BumpShape::HalfSine)],
                    )?
                    .unwrap_or(BumpShape::Cosine),
                start: num("start")?.unwrap_or(0.0),
            }),
            "sine" => Profile::Sine(Sine { amplitude: need("amplitude")?, frequency: need("frequency")? }),
            "sweep" => Profile::Sweep(Sweep {
                amplitude: need("amplitude")?,
                from: need("from")?,
                to: need("to")?,
                law: self
                    .choice(&f, &kpath, "law", &[("linear", SweepLaw::Linear), ("log", SweepLaw::Log)])?
                    .unwrap_or(SweepLaw::Linear),
            }),
            "iso8608" => Profile::Iso8608(self.random_road(&f, &kpath)?),
            _ => {
                let fpath = join(&kpath, "file");
                let file = self.string(
                    f.get("file").ok_or_else(|| self.error(&kpath, false, "missing `file`"))?,
                    &fpath,
                )?;
                let profile = MeasuredProfile::load(root, &file)
                    .map_err(|e| self.error(&fpath, false, e.to_string()))?;
                self.read_file(&file, &profile.blake3);
                Profile::Profile(profile)
            }
        };
        let road = Road { speed, profile };
        road.check(duration).map_err(|e| self.road_error(path, &e))?;
        Ok(road)
    }

    /// A model `RoadError` at its field inside the `road:` map at `path`.
    pub(crate) fn road_error(&self, path: &[String], e: &road::RoadError) -> SpecError {
        let mut at = path.to_vec();
        at.extend(e.field.split('.').map(str::to_string));
        self.error(&at, false, e.message.clone())
    }

    /// An optional word-valued key among `options`.
    fn choice<T: Copy>(
        &self,
        f: &BTreeMap<String, &Value>,
        path: &[String],
        key: &str,
        options: &[(&str, T)],
    ) -> Result<Option<T>, SpecError> {
        let Some(v) = f.get(key) else { return Ok(None) };
        let kpath = join(path, key);
        let word = self.string(v, &kpath)?;
        match options.iter().find(|(name, _)| *name == word) {
            Some((_, value)) => Ok(Some(*value)),
            None => Err(self.error(&kpath, false, unknown(key, &word, options.iter().map(|(n, _)| *n)))),
        }
    }

    fn random_road(&self, f: &BTreeMap<String, &Value>, path: &[String]) -> Result<RandomRoad, SpecError> {
        let num = |key: &str| -> Result<Option<f64>, SpecError> {
            f.get(key).map(|x| self.number(x, &join(path, key))).transpose()
        };
        let (roughness, waviness) = match (f.get("class"), num("roughness")?) {
            (Some(_), Some(_)) => {
                return Err(self.error(
                    &join(path, "roughness"),
                    true,
                    "give `class` or `roughness`, not both",
                ))
            }
            (None, None) => {
                return Err(self.error(path, false, "missing `class` (A..H) or `roughness` [m^3]"))
            }
            (Some(c), None) => {
                let cpath = join(path, "class");
                let letter = match c {
                    Value::String(s) if s.chars().count() == 1 => s.chars().next(),
                    _ => None,
                };
                let Some(g) = letter.and_then(iso8608::class_roughness) else {
                    return Err(self.error(
                        &cpath,
                        false,
                        format!("{} is not an ISO 8608 class: write one of A, B, ..., H", describe(c)),
                    ));
                };
                if f.contains_key("waviness") {
                    return Err(self.error(
                        &join(path, "waviness"),
                        true,
                        "a class has the waviness 2: give `roughness` to set another",
                    ));
                }
                (g, iso8608::CLASS_WAVINESS)
            }
            (None, Some(g)) => (g, num("waviness")?.unwrap_or(iso8608::CLASS_WAVINESS)),
        };
        let spath = join(path, "seed");
        let seed = match f.get("seed") {
            None => {
                return Err(self.error(path, false, "missing `seed` (a whole number that picks the road)"))
            }
            Some(Value::Number(n)) if n.as_u64().is_some() => n.as_u64().unwrap_or(0),
            Some(other) => {
                return Err(self.error(
                    &spath,
                    false,
                    format!("expected a whole number >= 0, got {}", describe(other)),
                ))
            }
        };
        let band = match f.get("band") {
            None => iso8608::DEFAULT_BAND,
            Some(Value::Sequence(items)) if items.len() == 2 => {
                let bpath = join(path, "band");
                [self.number(&items[0], &join(&bpath, "0"))?, self.number(&items[1], &join(&bpath, "1"))?]
            }
            Some(other) => {
                return Err(self.error(
                    &join(path, "band"),
                    false,
                    format!("expected [n_min, n_max] in cycles/m, got {}", describe(other)),
                ))
            }
        };
        Ok(RandomRoad { roughness, waviness, seed, band, length: num("length")? })
    }
}
