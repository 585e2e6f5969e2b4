//! Finds where a node of a YAML document starts, by its path of keys and indices.
//!
//! serde_yaml's `Value` keeps no positions, but its deserializer stamps every error with the
//! position of the event it was reading. So to locate `configurations.Passive.inerter` we walk
//! the document with a seed that follows the path and raises a marker error exactly at the
//! node (or at its key): the error's location is the node's. It runs only when an error is
//! reported, and it is the real parser, so flow maps (`{ from: 0, to: 1 }`) locate correctly.

use serde::de::{self, DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
use std::fmt;

const MARKER: &str = "\u{1}inerterlab-located\u{1}";

/// Line and column (both 1-based) of the node at `path`, or of its key when `at_key` (for an
/// unknown or misplaced key). `None` when the path is not in the document.
pub fn locate(src: &str, path: &[String], at_key: bool) -> Option<(usize, usize)> {
    let de = serde_yaml::Deserializer::from_str(src);
    match (Seek { path, at_key }).deserialize(de) {
        Err(e) if e.to_string().contains(MARKER) => e.location().map(|l| (l.line(), l.column())),
        _ => None,
    }
}

#[derive(Clone, Copy)]
struct Seek<'a> {
    path: &'a [String],
    at_key: bool,
}

impl<'de> DeserializeSeed<'de> for Seek<'_> {
    type Value = ();
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl Seek<'_> {
    /// Reached a node: raise the marker if it is the one sought (the deserializer then stamps
    /// the marker with this node's position).
    fn here<E: de::Error>(&self) -> Result<(), E> {
        if self.path.is_empty() {
            Err(E::custom(MARKER))
        } else {
            Ok(())
        }
    }
}

impl<'de> Visitor<'de> for Seek<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any YAML node")
    }
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        self.here()
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        self.here()
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        self.here()
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        self.here()
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        self.here()
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.here()
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        self.here()
    }
    fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
    fn visit_newtype_struct<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        self.here()?;
        let mut index = 0usize;
        loop {
            if self.path[0] == index.to_string() {
                let rest = Seek { path: &self.path[1..], at_key: self.at_key };
                return seq.next_element_seed(rest).map(|_| ());
            }
            if seq.next_element::<IgnoredAny>()?.is_none() {
                return Ok(());
            }
            index += 1;
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        self.here()?;
        let last = self.path.len() == 1;
        let seek_key = KeySeek { target: &self.path[0], raise: last && self.at_key };
        while let Some(found) = map.next_key_seed(seek_key)? {
            if found {
                return map.next_value_seed(Seek { path: &self.path[1..], at_key: self.at_key });
            }
            map.next_value::<IgnoredAny>()?;
        }
        Ok(())
    }
}

/// Reads a mapping key as text and says whether it is the target; raises the marker at the
/// key itself when asked to.
#[derive(Clone, Copy)]
struct KeySeek<'a> {
    target: &'a str,
    raise: bool,
}

impl<'de> DeserializeSeed<'de> for KeySeek<'_> {
    type Value = bool;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<bool, D::Error> {
        d.deserialize_any(self)
    }
}

impl KeySeek<'_> {
    fn check<E: de::Error>(self, text: &str) -> Result<bool, E> {
        match (text == self.target, self.raise) {
            (true, true) => Err(E::custom(MARKER)),
            (found, _) => Ok(found),
        }
    }
}

impl<'de> Visitor<'de> for KeySeek<'_> {
    type Value = bool;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a mapping key")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<bool, E> {
        self.check(v)
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<bool, E> {
        self.check(&v.to_string())
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<bool, E> {
        self.check(&v.to_string())
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<bool, E> {
        self.check(&v.to_string())
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<bool, E> {
        self.check(&v.to_string())
    }
    fn visit_unit<E: de::Error>(self) -> Result<bool, E> {
        self.check("~")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<bool, A::Error> {
        while seq.next_element::<IgnoredAny>()?.is_some() {}
        Ok(false)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<bool, A::Error> {
        while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
        Ok(false)
    }
}

#[cfg(test)]
mod tests {
    use super::locate;

    fn p(s: &str) -> Vec<String> {
        s.split('.').map(String::from).collect()
    }

    const SRC: &str = "name: x\nomega: { from: 0, to: 150, step: 0.25 }\nconfigurations:\n  Passive inerter:\n    inerter: { passive: { inertance: -6 } }\nvary:\n  slot_length: [0.045, 0.05]\n";

    #[test]
    fn finds_block_and_flow_nodes_and_keys() {
        assert_eq!(locate(SRC, &p("name"), false), Some((1, 7)));
        assert_eq!(locate(SRC, &p("name"), true), Some((1, 1)));
        assert_eq!(locate(SRC, &p("omega.step"), false), Some((2, 34)));
        assert_eq!(
            locate(SRC, &p("configurations.Passive inerter.inerter.passive.inertance"), false),
            Some((5, 38))
        );
        assert_eq!(locate(SRC, &p("vary.slot_length.1"), false), Some((7, 24)));
        assert_eq!(locate(SRC, &p("vary.pitch"), false), None);
    }
}
