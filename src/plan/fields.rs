//! A task's fields straight from its serde form: a `serde::Serializer` that writes each leaf
//! as a (dotted path, value) field, exactly as walking the `serde_json::Value` of
//! [`super::fields_of_json`] would (the definition), without building that tree. An
//! optimisation keys 100,000 candidates; the tree and its walk were a third of a `plan`.
//!
//! Whatever it does not mirror exactly (a map key that is not text or holds a dot, a key met
//! twice in one map, a list of non-numbers, 128-bit integers, bytes) it refuses, and the caller
//! keys that value through the JSON form instead: never a different key.

use super::Field;
use serde::ser::{self, Impossible, Serialize};
use std::borrow::Cow;
use std::fmt;

/// Something the direct form does not mirror: key it the JSON way.
#[derive(Debug)]
pub(super) struct Unmirrored;

impl fmt::Display for Unmirrored {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("not mirrored by the direct field serializer")
    }
}

impl std::error::Error for Unmirrored {}

impl ser::Error for Unmirrored {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Unmirrored
    }
}

type Result<T> = std::result::Result<T, Unmirrored>;

/// The fields as the serializer meets them, without a `String` per leaf: the path of the
/// value being written grows and shrinks in `path` as the walk goes down and up, and each
/// leaf's path is copied to the end of `paths`. Each path comes once (a map's keys are
/// distinct and hold no dot).
#[derive(Default, Clone)]
pub(super) struct Sink {
    path: String,
    paths: String,
    leaves: Vec<(std::ops::Range<usize>, Field)>,
}

impl Sink {
    /// `path.key`, or `key` at the top (the JSON walk's `at`); the length to go back to.
    fn down(&mut self, key: &str) -> usize {
        let mark = self.path.len();
        if mark > 0 {
            self.path.push('.');
        }
        self.path.push_str(key);
        mark
    }

    fn put(&mut self, field: Field) {
        let start = self.paths.len();
        self.paths.push_str(&self.path);
        self.leaves.push((start..self.paths.len(), field));
    }

    /// The fields, sorted by path.
    pub(super) fn sorted(&self) -> impl Iterator<Item = (&str, &Field)> {
        self.leaves.iter().map(|(range, field)| (&self.paths[range.clone()], field))
    }
}

/// The fields of `value` sorted by path, or `Unmirrored`. A list sorted once, rather than a
/// map grown a node at a time: an optimisation keys 100,000 candidates.
pub(super) fn direct(value: &(impl Serialize + ?Sized)) -> Result<Sink> {
    // Room for a candidate's fields in allocations under glibc's 1 KiB small-request bound:
    // a larger first request made malloc consolidate its free lists at every task.
    let mut sink = Sink {
        path: String::with_capacity(64),
        paths: String::with_capacity(512),
        leaves: Vec::with_capacity(16),
    };
    value.serialize(Leaf { sink: &mut sink })?;
    let Sink { paths, leaves, .. } = &mut sink;
    leaves.sort_unstable_by(|a, b| paths[a.0.clone()].cmp(&paths[b.0.clone()]));
    if leaves.windows(2).any(|w| paths[w[0].0.clone()] == paths[w[1].0.clone()]) {
        return Err(Unmirrored);
    }
    Ok(sink)
}

/// A JSON number's field: a non-negative integer stays whole, the rest are floats.
fn signed(v: i64) -> Field {
    match u64::try_from(v) {
        Ok(u) => Field::Int(u),
        Err(_) => Field::Num(v as f64),
    }
}

/// serde_json writes a non-finite float as null, which the walk reads as NaN.
fn float(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::NAN
    }
}

/// The serializer of one value, at the sink's current path.
struct Leaf<'a> {
    sink: &'a mut Sink,
}

impl<'a> Leaf<'a> {
    fn put(self, field: Field) -> Result<()> {
        self.sink.put(field);
        Ok(())
    }

    /// `{variant: value}`: the value one level down.
    fn under<T: Serialize + ?Sized>(self, variant: &str, value: &T) -> Result<()> {
        let mark = self.sink.down(variant);
        let done = value.serialize(Leaf { sink: &mut *self.sink });
        self.sink.path.truncate(mark);
        done
    }

    /// A compound value one level down (a struct or tuple variant); its parent's entry
    /// restores the path, or nothing needs it restored at the top.
    fn enter(self, variant: &str) -> Leaf<'a> {
        self.sink.down(variant);
        self
    }

    fn object(self) -> Object<'a> {
        let base = self.sink.path.len();
        Object { sink: self.sink, base, seen: Seen::Few(Vec::new()), key: None }
    }
}

impl<'a> ser::Serializer for Leaf<'a> {
    type Ok = ();
    type Error = Unmirrored;
    type SerializeSeq = Numbers<'a>;
    type SerializeTuple = Numbers<'a>;
    type SerializeTupleStruct = Numbers<'a>;
    type SerializeTupleVariant = Numbers<'a>;
    type SerializeMap = Object<'a>;
    type SerializeStruct = Object<'a>;
    type SerializeStructVariant = Object<'a>;

    fn serialize_bool(self, v: bool) -> Result<()> {
        self.put(Field::Text(v.to_string()))
    }
    fn serialize_i8(self, v: i8) -> Result<()> {
        self.put(signed(v.into()))
    }
    fn serialize_i16(self, v: i16) -> Result<()> {
        self.put(signed(v.into()))
    }
    fn serialize_i32(self, v: i32) -> Result<()> {
        self.put(signed(v.into()))
    }
    fn serialize_i64(self, v: i64) -> Result<()> {
        self.put(signed(v))
    }
    fn serialize_u8(self, v: u8) -> Result<()> {
        self.put(Field::Int(v.into()))
    }
    fn serialize_u16(self, v: u16) -> Result<()> {
        self.put(Field::Int(v.into()))
    }
    fn serialize_u32(self, v: u32) -> Result<()> {
        self.put(Field::Int(v.into()))
    }
    fn serialize_u64(self, v: u64) -> Result<()> {
        self.put(Field::Int(v))
    }
    fn serialize_f32(self, v: f32) -> Result<()> {
        self.put(Field::Num(float(v.into())))
    }
    fn serialize_f64(self, v: f64) -> Result<()> {
        self.put(Field::Num(float(v)))
    }
    fn serialize_char(self, v: char) -> Result<()> {
        self.put(Field::Text(v.to_string()))
    }
    fn serialize_str(self, v: &str) -> Result<()> {
        self.put(Field::Text(v.to_string()))
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<()> {
        Err(Unmirrored)
    }
    fn serialize_none(self) -> Result<()> {
        self.put(Field::Num(f64::NAN))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<()> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<()> {
        self.put(Field::Num(f64::NAN))
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<()> {
        self.put(Field::Num(f64::NAN))
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> Result<()> {
        self.put(Field::Text(variant.to_string()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> Result<()> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<()> {
        self.under(variant, value)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Numbers<'a>> {
        Ok(Numbers { sink: self.sink, values: Vec::with_capacity(len.unwrap_or(0)) })
    }
    fn serialize_tuple(self, len: usize) -> Result<Numbers<'a>> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Numbers<'a>> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Numbers<'a>> {
        self.enter(variant).serialize_seq(Some(len))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Object<'a>> {
        Ok(self.object())
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Object<'a>> {
        Ok(self.object())
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Object<'a>> {
        Ok(self.enter(variant).object())
    }
}

/// A list: one field of numbers (anything else in it is NaN, as `Value::as_f64` reads it).
struct Numbers<'a> {
    sink: &'a mut Sink,
    values: Vec<f64>,
}

impl Numbers<'_> {
    fn push<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<()> {
        self.values.push(value.serialize(Number)?);
        Ok(())
    }

    fn finish(self) -> Result<()> {
        self.sink.put(Field::Nums(self.values));
        Ok(())
    }
}

/// The four list forms of serde, each one [`Numbers`] field.
macro_rules! numbers_as {
    ($($form:ident $method:ident),*) => {
        $(impl ser::$form for Numbers<'_> {
            type Ok = ();
            type Error = Unmirrored;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<()> {
                self.push(value)
            }
            fn end(self) -> Result<()> {
                self.finish()
            }
        })*
    };
}

numbers_as!(
    SerializeSeq serialize_element,
    SerializeTuple serialize_element,
    SerializeTupleStruct serialize_field,
    SerializeTupleVariant serialize_field
);

/// A map or struct: each entry one level down. A key repeated (serde_json keeps the last
/// value, dropping the first's whole subtree) or holding a dot (its path could meet a nested
/// one's) is not mirrored.
struct Object<'a> {
    sink: &'a mut Sink,
    /// The length of the object's own path in the sink's.
    base: usize,
    /// The keys so far (a struct's are static: nothing copied).
    seen: Seen,
    key: Option<String>,
}

/// An object's keys so far: a list while it is short (most are a struct's few fields), a set
/// past [`Seen::FEW`] keys, so a long map (a strut's 20,000 children, keyed by position) is
/// not checked key against key.
enum Seen {
    Few(Vec<Cow<'static, str>>),
    Many(std::collections::HashSet<Cow<'static, str>>),
}

impl Seen {
    const FEW: usize = 32;

    /// Adds `key`; false when it was there already.
    fn insert(&mut self, key: Cow<'static, str>) -> bool {
        match self {
            Seen::Few(keys) if keys.contains(&key) => false,
            Seen::Few(keys) if keys.len() < Seen::FEW => {
                keys.push(key);
                true
            }
            Seen::Few(keys) => {
                let mut set: std::collections::HashSet<_> = keys.drain(..).collect();
                set.insert(key);
                *self = Seen::Many(set);
                true
            }
            Seen::Many(set) => set.insert(key),
        }
    }
}

impl Object<'_> {
    fn entry<T: Serialize + ?Sized>(&mut self, key: Cow<'static, str>, value: &T) -> Result<()> {
        if key.contains('.') {
            return Err(Unmirrored);
        }
        self.sink.path.truncate(self.base);
        self.sink.down(&key);
        if !self.seen.insert(key) {
            return Err(Unmirrored);
        }
        let done = value.serialize(Leaf { sink: &mut *self.sink });
        self.sink.path.truncate(self.base);
        done
    }
}

impl ser::SerializeMap for Object<'_> {
    type Ok = ();
    type Error = Unmirrored;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<()> {
        self.key = Some(key.serialize(Key)?);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<()> {
        let key = self.key.take().ok_or(Unmirrored)?;
        self.entry(Cow::Owned(key), value)
    }
    fn end(self) -> Result<()> {
        Ok(())
    }
}

/// A struct and a struct variant: named fields, entries as a map's.
macro_rules! fields_as_entries {
    ($($form:ident),*) => {
        $(impl ser::$form for Object<'_> {
            type Ok = ();
            type Error = Unmirrored;
            fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> Result<()> {
                self.entry(Cow::Borrowed(key), value)
            }
            fn end(self) -> Result<()> {
                Ok(())
            }
        })*
    };
}

fields_as_entries!(SerializeStruct, SerializeStructVariant);

/// The compound forms a leaf serializer (a map key, a list element) has no use for.
macro_rules! impossible_compounds {
    ($ok:ty) => {
        type SerializeSeq = Impossible<$ok, Unmirrored>;
        type SerializeTuple = Impossible<$ok, Unmirrored>;
        type SerializeTupleStruct = Impossible<$ok, Unmirrored>;
        type SerializeTupleVariant = Impossible<$ok, Unmirrored>;
        type SerializeMap = Impossible<$ok, Unmirrored>;
        type SerializeStruct = Impossible<$ok, Unmirrored>;
        type SerializeStructVariant = Impossible<$ok, Unmirrored>;
    };
}

/// Refuses every compound form (see [`impossible_compounds`]) and a newtype variant (a map).
macro_rules! refuse_compounds {
    () => {
        fn serialize_newtype_variant<T: Serialize + ?Sized>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<Self::Ok> {
            Err(Unmirrored)
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq> {
            Err(Unmirrored)
        }
        fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple> {
            Err(Unmirrored)
        }
        fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeTupleStruct> {
            Err(Unmirrored)
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleVariant> {
            Err(Unmirrored)
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap> {
            Err(Unmirrored)
        }
        fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct> {
            Err(Unmirrored)
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeStructVariant> {
            Err(Unmirrored)
        }
    };
}

/// Refuses the named scalar forms.
macro_rules! refuse_scalars {
    ($ok:ty: $($name:ident $t:ty),* $(,)?) => {
        $(fn $name(self, _: $t) -> Result<$ok> {
            Err(Unmirrored)
        })*
    };
}

/// Integers as `Value::as_f64` reads them (`as`: exact up to 2^53, rounded beyond).
macro_rules! as_numbers {
    ($($name:ident $t:ty),* $(,)?) => {
        $(fn $name(self, v: $t) -> Result<f64> {
            Ok(v as f64)
        })*
    };
}

/// A map key: text only (serde_json also writes numbers and booleans as keys; not mirrored).
struct Key;

impl ser::Serializer for Key {
    type Ok = String;
    type Error = Unmirrored;
    impossible_compounds!(String);

    fn serialize_str(self, v: &str) -> Result<String> {
        Ok(v.to_string())
    }
    refuse_scalars!(String: serialize_bool bool, serialize_i8 i8, serialize_i16 i16,
        serialize_i32 i32, serialize_i64 i64, serialize_u8 u8, serialize_u16 u16, serialize_u32 u32,
        serialize_u64 u64, serialize_f32 f32, serialize_f64 f64, serialize_char char);
    fn serialize_bytes(self, _: &[u8]) -> Result<String> {
        Err(Unmirrored)
    }
    fn serialize_none(self) -> Result<String> {
        Err(Unmirrored)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<String> {
        Err(Unmirrored)
    }
    fn serialize_unit(self) -> Result<String> {
        Err(Unmirrored)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<String> {
        Err(Unmirrored)
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<String> {
        Err(Unmirrored)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, _: &T) -> Result<String> {
        Err(Unmirrored)
    }
    refuse_compounds!();
}

/// One element of a list, as `Value::as_f64` reads it: a number, or NaN for null, text and
/// booleans. A nested list or map is not mirrored.
struct Number;

impl ser::Serializer for Number {
    type Ok = f64;
    type Error = Unmirrored;
    impossible_compounds!(f64);

    fn serialize_bool(self, _: bool) -> Result<f64> {
        Ok(f64::NAN)
    }
    as_numbers!(serialize_i8 i8, serialize_i16 i16, serialize_i32 i32, serialize_i64 i64,
        serialize_u8 u8, serialize_u16 u16, serialize_u32 u32, serialize_u64 u64);
    fn serialize_f32(self, v: f32) -> Result<f64> {
        Ok(float(v.into()))
    }
    fn serialize_f64(self, v: f64) -> Result<f64> {
        Ok(float(v))
    }
    fn serialize_char(self, _: char) -> Result<f64> {
        Ok(f64::NAN)
    }
    fn serialize_str(self, _: &str) -> Result<f64> {
        Ok(f64::NAN)
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<f64> {
        Err(Unmirrored)
    }
    fn serialize_none(self) -> Result<f64> {
        Ok(f64::NAN)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<f64> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<f64> {
        Ok(f64::NAN)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<f64> {
        Ok(f64::NAN)
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<f64> {
        Ok(f64::NAN)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> Result<f64> {
        value.serialize(self)
    }
    refuse_compounds!();
}
