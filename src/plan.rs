//! Studies become tasks, the unit of computing and caching: one flywheel design's whole
//! omega sweep, one quarter-car configuration's simulation, or one suspension-study point.
//!
//! A task's key is blake3 over a canonical encoding of its kind, the kind's version and every
//! resolved input as (field path, value) pairs sorted by path, floats as their exact bits, so
//! `0.05` and `5e-2` hash alike while labels, titles and file names never enter (like cargo's
//! fingerprints). The fields are kept beside the cache entry so a later plan can say which of
//! them changed.

use crate::compute::{TaskInput, TaskKind};
use crate::format::format_value;
use crate::model::quarter_car::Simulation;
use std::collections::BTreeMap;
use std::fmt;

mod fields;

/// One resolved input value.
#[derive(Debug, Clone, PartialEq)]
pub enum Field {
    Num(f64),
    Int(u64),
    Text(String),
    Nums(Vec<f64>),
}

impl Field {
    /// Equal as the key sees it: floats by their bits.
    fn same(&self, other: &Field) -> bool {
        match (self, other) {
            (Field::Num(a), Field::Num(b)) => key_bits(*a) == key_bits(*b),
            (Field::Nums(a), Field::Nums(b)) => {
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| key_bits(*x) == key_bits(*y))
            }
            _ => self == other,
        }
    }

    /// JSON for the sidecar. Floats are written as their shortest round-trip text and read
    /// back with Rust's correctly rounded parser, so the bits survive.
    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Field::Num(x) => serde_json::json!({ "f64": format_value(*x) }),
            Field::Int(n) => serde_json::json!({ "u64": n }),
            Field::Text(s) => serde_json::json!({ "text": s }),
            Field::Nums(xs) => {
                serde_json::json!({ "f64s": xs.iter().map(|x| format_value(*x)).collect::<Vec<_>>() })
            }
        }
    }

    pub fn from_json(v: &serde_json::Value) -> Option<Field> {
        let num = |v: &serde_json::Value| v.as_str().and_then(|s| s.parse::<f64>().ok());
        if let Some(x) = v.get("f64") {
            return num(x).map(Field::Num);
        }
        if let Some(n) = v.get("u64") {
            return n.as_u64().map(Field::Int);
        }
        if let Some(s) = v.get("text") {
            return s.as_str().map(|s| Field::Text(s.to_string()));
        }
        let xs = v.get("f64s")?.as_array()?;
        xs.iter().map(num).collect::<Option<Vec<f64>>>().map(Field::Nums)
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Num(x) => write!(f, "{}", format_value(*x)),
            Field::Int(n) => write!(f, "{n}"),
            Field::Text(s) => write!(f, "{s}"),
            Field::Nums(xs) => match (xs.first(), xs.last()) {
                (Some(a), Some(b)) => {
                    write!(f, "[{} values, {} .. {}]", xs.len(), format_value(*a), format_value(*b))
                }
                _ => write!(f, "[]"),
            },
        }
    }
}

/// The resolved inputs of a task, sorted by path.
pub type Fields = BTreeMap<String, Field>;

/// One unit of work of one study.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// The study's name and the label of the series (or point) this task feeds; neither is
    /// part of the key.
    pub study: String,
    pub label: String,
    /// Which series of the study the task feeds (its index).
    pub series: usize,
    pub kind: TaskKind,
    /// Boxed: 100,000 tasks of an optimisation are moved from list to list, and the inputs
    /// are most of a task's bytes.
    pub input: Box<TaskInput>,
    /// [`key_of`] the task's [`Task::fields`].
    pub key: String,
    /// The fields the key was made of, kept from keying until the result is stored, where a
    /// task is keyed and stored within one batch (an optimisation's candidate): one walk of
    /// the inputs instead of two. Not an input: tasks compare equal whether kept or not.
    pub listed: Listed,
}

/// [`Task::listed`]: its metadata parts when kept, taken by the first [`EntryParts::of`] (the
/// one that stores the result), so they are neither copied nor freed on the computing thread.
#[derive(Default)]
pub struct Listed(std::sync::Mutex<Option<Box<EntryParts>>>);

impl Listed {
    fn kept(parts: EntryParts) -> Listed {
        Listed(std::sync::Mutex::new(Some(Box::new(parts))))
    }

    fn take(&self) -> Option<Box<EntryParts>> {
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take()
    }
}

/// A copy keeps nothing: the parts go with the one task that stores its result.
impl Clone for Listed {
    fn clone(&self) -> Listed {
        Listed::default()
    }
}

impl PartialEq for Listed {
    fn eq(&self, _: &Listed) -> bool {
        true
    }
}

impl fmt::Debug for Listed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Listed")
    }
}

/// The bytes the key hashes: a tag, the kind, its version, then each field as
/// (path, type tag, value) with lengths before variable-size parts so no two inputs collide.
pub fn canonical_bytes(kind: TaskKind, fields: &Fields) -> Vec<u8> {
    canonical_bytes_of(kind, fields.iter().map(|(p, f)| (p.as_str(), f)), fields.len())
}

/// [`canonical_bytes`] of `len` fields given sorted by path.
fn canonical_bytes_of<'a>(
    kind: TaskKind,
    fields: impl Iterator<Item = (&'a str, &'a Field)>,
    len: usize,
) -> Vec<u8> {
    fn text(out: &mut Vec<u8>, s: &str) {
        out.extend((s.len() as u64).to_le_bytes());
        out.extend(s.as_bytes());
    }
    let mut out = Vec::with_capacity(64 + 48 * len);
    text(&mut out, "inerterlab-task");
    text(&mut out, kind.as_str());
    out.extend(kind.version().to_le_bytes());
    out.extend((len as u64).to_le_bytes());
    for (path, field) in fields {
        text(&mut out, path);
        match field {
            Field::Num(x) => {
                out.push(b'f');
                out.extend(key_bits(*x).to_le_bytes());
            }
            Field::Int(n) => {
                out.push(b'u');
                out.extend(n.to_le_bytes());
            }
            Field::Text(s) => {
                out.push(b's');
                text(&mut out, s);
            }
            Field::Nums(xs) => {
                out.push(b'F');
                out.extend((xs.len() as u64).to_le_bytes());
                for x in xs {
                    out.extend(key_bits(*x).to_le_bytes());
                }
            }
        }
    }
    out
}

/// A number's bits as the key sees them: exact, except that -0 is 0 (they are the same input
/// to every formula here, and `-0.0` in a spec must not make a second entry).
fn key_bits(x: f64) -> u64 {
    (x + 0.0).to_bits()
}

pub fn key_of(kind: TaskKind, fields: &Fields) -> String {
    blake3::hash(&canonical_bytes(kind, fields)).to_hex().to_string()
}

/// The key of `inputs`: [`key_of`] their [`fields_of`], without building the map.
pub fn key_of_inputs(kind: TaskKind, inputs: &impl serde::Serialize) -> String {
    key_of_sorted(kind, &SortedFields::of_inputs(inputs))
}

fn key_of_sorted(kind: TaskKind, fields: &SortedFields) -> String {
    let list = fields.list();
    blake3::hash(&canonical_bytes_of(kind, list.iter().copied(), list.len())).to_hex().to_string()
}

/// The resolved inputs of a task as (dotted path, value) fields, from their serde form: maps
/// nest paths (`vehicle.sprung_mass`), a unit variant is text at its path (`inerter: none`),
/// integers stay whole (`slot_count`), lists of numbers are one field (`omega`). So a new road
/// or inerter kind never touches the key code: its serde form is its key.
///
/// Written straight from the serializer (`fields.rs`), the same fields as [`fields_of_json`],
/// which defines them, and which keys whatever the direct form does not mirror.
pub fn fields_of(inputs: &impl serde::Serialize) -> Fields {
    match SortedFields::of_inputs(inputs).0 {
        Sorted::Direct(sink) => {
            sink.sorted().map(|(path, field)| (path.to_string(), field.clone())).collect()
        }
        Sorted::Walked(map) => map,
    }
}

/// [`fields_of`] by way of the `serde_json::Value` of the inputs, walked: the definition of
/// a task's fields (every key in the cache was made so), kept as the reference the direct
/// form is held to and as its fallback.
pub fn fields_of_json(inputs: &impl serde::Serialize) -> Fields {
    fn walk(out: &mut Fields, path: &str, v: &serde_json::Value) {
        let at = |key: &str| if path.is_empty() { key.to_string() } else { format!("{path}.{key}") };
        match v {
            serde_json::Value::Object(map) => map.iter().for_each(|(k, x)| walk(out, &at(k), x)),
            serde_json::Value::String(s) => {
                out.insert(path.to_string(), Field::Text(s.clone()));
            }
            serde_json::Value::Number(n) => {
                let field = match n.as_u64() {
                    Some(u) if !n.is_f64() => Field::Int(u),
                    _ => Field::Num(n.as_f64().unwrap_or(f64::NAN)),
                };
                out.insert(path.to_string(), field);
            }
            serde_json::Value::Array(items) => {
                out.insert(
                    path.to_string(),
                    Field::Nums(items.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()),
                );
            }
            serde_json::Value::Bool(b) => {
                out.insert(path.to_string(), Field::Text(b.to_string()));
            }
            // serde_json writes a non-finite float as null; the spec refuses those before here.
            serde_json::Value::Null => {
                out.insert(path.to_string(), Field::Num(f64::NAN));
            }
        }
    }
    let mut out = Fields::new();
    if let Ok(v) = serde_json::to_value(inputs) {
        walk(&mut out, "", &v);
    }
    out
}

/// Every input of one simulation that it uses (as its task's key holds them).
pub fn simulation_fields(sim: &Simulation) -> Fields {
    fields_of(&TaskInput::Simulation(sim.clone()))
}

/// A task of study `study` with its key, from what the study's kind planned.
pub fn task(study: &str, label: String, series: usize, kind: TaskKind, input: TaskInput) -> Task {
    keyed(study, label, series, kind, input, false)
}

/// [`task`], its fields kept ([`Task::listed`]) until [`Task::forget_listed`].
pub fn task_listed(study: &str, label: String, series: usize, kind: TaskKind, input: TaskInput) -> Task {
    keyed(study, label, series, kind, input, true)
}

fn keyed(study: &str, label: String, series: usize, kind: TaskKind, input: TaskInput, keep: bool) -> Task {
    let fields = SortedFields::of_inputs(&input);
    let key = key_of_sorted(kind, &fields);
    let listed = if keep {
        Listed::kept(EntryParts { kind, study: study.to_string(), label: label.clone(), fields })
    } else {
        Listed::default()
    };
    Task { study: study.to_string(), label, series, kind, input: Box::new(input), key, listed }
}

/// The columns of a task's result, in order.
pub fn task_columns(task: &Task) -> &'static [&'static str] {
    task.kind.columns(&task.input)
}

impl Task {
    /// Drops the kept fields (a search keeps its 100,000 tasks, not their fields).
    pub fn forget_listed(&mut self) {
        self.listed = Listed::default();
    }

    /// The resolved inputs the key was made of, found again from the inputs (wanted only to
    /// store an entry's metadata or to say why it reruns, so not kept with every task).
    pub fn fields(&self) -> Fields {
        fields_of(&*self.input)
    }
}

/// One input that differs from an earlier computation of the same study and label.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    pub path: String,
    pub before: Option<Field>,
    pub after: Option<Field>,
}

impl fmt::Display for Change {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let show = |v: &Option<Field>| v.as_ref().map_or_else(|| "(absent)".to_string(), |v| v.to_string());
        write!(f, "{} {} -> {}", self.path, show(&self.before), show(&self.after))
    }
}

/// Fields that differ between an earlier entry's inputs and a task's.
pub fn changes(before: &Fields, after: &Fields) -> Vec<Change> {
    let mut out = Vec::new();
    for (path, b) in before {
        match after.get(path) {
            Some(a) if a.same(b) => {}
            a => out.push(Change { path: path.clone(), before: Some(b.clone()), after: a.cloned() }),
        }
    }
    for (path, a) in after {
        if !before.contains_key(path) {
            out.push(Change { path: path.clone(), before: None, after: Some(a.clone()) });
        }
    }
    out
}

/// The sidecar metadata of a task's entry: who wrote it and from what.
pub fn entry_meta(task: &Task) -> serde_json::Value {
    let fields: serde_json::Map<String, serde_json::Value> =
        task.fields().iter().map(|(k, v)| (k.clone(), v.to_json())).collect();
    serde_json::json!({
        "kind": task.kind.as_str(),
        "model_version": task.kind.version(),
        "study": task.study,
        "label": task.label,
        "fields": fields,
    })
}

/// The sidecar metadata of tasks packed together, as what they share and what each has of
/// its own: `merge(common, own[i])` (`cache::pack`) is `entry_meta` of the i-th task. Split
/// field by field (a field is shared when every task has it with the same bits), so a pack of
/// an optimisation's candidates writes their common inputs once, and only the variables for each.
/// Each task comes in its parts ([`EntryParts::of`]), listed on the core that computed its
/// result.
pub fn entry_metas_split<'a>(pack: &[&'a EntryParts]) -> MetaSplit<'a> {
    let Some(&first) = pack.first() else {
        let common =
            CommonMeta { fields: FieldMap(Vec::new()), kind: None, model_version: None, study: None };
        return MetaSplit { common, own: Vec::new() };
    };
    // Each task's fields as one sorted list, not a map: a pack splits thousands of them.
    let lists: Vec<Vec<(&str, &Field)>> = pack.iter().map(|p| p.fields.list()).collect();
    // The same bits, as the JSON text is the same (`-0` is not `0` there, though it keys alike).
    let same = |a: &Field, b: &Field| match (a, b) {
        (Field::Num(x), Field::Num(y)) => x.to_bits() == y.to_bits(),
        (Field::Nums(x), Field::Nums(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits())
        }
        _ => a == b,
    };
    // `path` in a sorted list, looked for at `at` first: tasks of one study list the same paths.
    fn find<'a>(list: &[(&str, &'a Field)], at: usize, path: &str) -> Option<&'a Field> {
        match list.get(at) {
            Some(&(p, f)) if p == path => Some(f),
            _ => list.binary_search_by(|(p, _)| (*p).cmp(path)).ok().map(|i| list[i].1),
        }
    }
    // Sorted, as the first task's fields are.
    let shared: Vec<(&str, &Field)> = lists[0]
        .iter()
        .enumerate()
        .filter(|&(at, &(path, f))| lists[1..].iter().all(|o| find(o, at, path).is_some_and(|g| same(f, g))))
        .map(|(_, &pair)| pair)
        .collect();
    // A kind or study the tasks do not all share goes with each task, as the label does.
    let kind_shared = pack.iter().all(|t| t.kind == first.kind);
    let study_shared = pack.iter().all(|t| t.study == first.study);
    let is_shared = |path: &str| shared.binary_search_by(|(p, _)| (*p).cmp(path)).is_ok();
    let own = pack
        .iter()
        .zip(lists)
        .map(|(&t, list)| OwnMeta {
            fields: FieldMap(list.into_iter().filter(|(path, _)| !is_shared(path)).collect()),
            kind: (!kind_shared).then(|| t.kind.as_str()),
            label: &t.label,
            model_version: (!kind_shared).then(|| t.kind.version()),
            study: (!study_shared).then_some(t.study.as_str()),
        })
        .collect();
    let common = CommonMeta {
        fields: FieldMap(shared),
        kind: kind_shared.then(|| first.kind.as_str()),
        model_version: kind_shared.then(|| first.kind.version()),
        study: study_shared.then_some(first.study.as_str()),
    };
    MetaSplit { common, own }
}

/// A task's sidecar metadata ([`entry_meta`]) in the parts a pack splits: its kind, study,
/// label and fields (sorted by path, from the task's inputs).
#[derive(Clone)]
pub struct EntryParts {
    kind: TaskKind,
    study: String,
    label: String,
    fields: SortedFields,
}

impl EntryParts {
    pub fn of(task: &Task) -> EntryParts {
        if let Some(kept) = task.listed.take() {
            return *kept;
        }
        EntryParts {
            kind: task.kind,
            study: task.study.clone(),
            label: task.label.clone(),
            fields: SortedFields::of(task),
        }
    }
}

/// [`entry_metas_split`]'s answer, serialized straight from the tasks' field lists: a large
/// optimisation stores 100,000 entries' metadata, and building a `serde_json::Value` tree of
/// each first was most of the cost of storing them. The text is the same as that tree's (the
/// pack module's test holds it so), members in the sorted order a JSON map keeps.
pub struct MetaSplit<'a> {
    pub common: CommonMeta<'a>,
    pub own: Vec<OwnMeta<'a>>,
}

/// What the packed entries' metadata share (see [`entry_meta`] for the whole of one).
#[derive(serde::Serialize)]
pub struct CommonMeta<'a> {
    fields: FieldMap<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kind: Option<&'a str>,
    /// The kind's version, with the kind where the kind is shared.
    #[serde(skip_serializing_if = "Option::is_none")]
    model_version: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    study: Option<&'a str>,
}

/// One packed entry's own part of its metadata.
#[derive(serde::Serialize)]
pub struct OwnMeta<'a> {
    fields: FieldMap<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kind: Option<&'a str>,
    label: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    model_version: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    study: Option<&'a str>,
}

/// Fields sorted by path, written as the map of [`Field::to_json`] values.
struct FieldMap<'a>(Vec<(&'a str, &'a Field)>);

impl serde::Serialize for FieldMap<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (path, field) in &self.0 {
            map.serialize_entry(path, &FieldJson(field))?;
        }
        map.end()
    }
}

/// [`Field::to_json`] written without building it.
struct FieldJson<'a>(&'a Field);

impl serde::Serialize for FieldJson<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(1))?;
        /// A value's text written straight into the JSON (`collect_str`), no `String` first.
        struct Text(f64);
        impl serde::Serialize for Text {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.collect_str(&crate::format::ValueText(self.0))
            }
        }
        match self.0 {
            Field::Num(x) => map.serialize_entry("f64", &Text(*x))?,
            Field::Int(n) => map.serialize_entry("u64", n)?,
            Field::Text(s) => map.serialize_entry("text", s)?,
            Field::Nums(xs) => {
                let texts: Vec<String> = xs.iter().map(|x| format_value(*x)).collect();
                map.serialize_entry("f64s", &texts)?
            }
        }
        map.end()
    }
}

/// A task's fields as one list sorted by path: the direct form's, or the JSON walk's where
/// that form does not mirror the inputs ([`Task::fields`] as a list, without a map).
#[derive(Clone)]
pub struct SortedFields(Sorted);

#[derive(Clone)]
enum Sorted {
    Direct(fields::Sink),
    Walked(Fields),
}

impl SortedFields {
    pub fn of(task: &Task) -> SortedFields {
        SortedFields::of_inputs(&*task.input)
    }

    /// The one place the direct form is chosen, and the JSON walk where it does not mirror.
    fn of_inputs(inputs: &impl serde::Serialize) -> SortedFields {
        SortedFields(match fields::direct(inputs) {
            Ok(sink) => Sorted::Direct(sink),
            Err(_) => Sorted::Walked(fields_of_json(inputs)),
        })
    }

    fn list(&self) -> Vec<(&str, &Field)> {
        match &self.0 {
            Sorted::Direct(sink) => sink.sorted().collect(),
            Sorted::Walked(map) => map.iter().map(|(k, v)| (k.as_str(), v)).collect(),
        }
    }
}

/// Why a task whose last computation (for its study and label) had `meta` as sidecar
/// metadata now has another key: the inputs that differ, and the model version if it moved.
/// `None` when the metadata is unreadable.
pub fn changes_since(meta: &serde_json::Value, task: &Task) -> Option<Vec<Change>> {
    let fields = meta
        .get("fields")?
        .as_object()?
        .iter()
        .map(|(k, v)| Field::from_json(v).map(|f| (k.clone(), f)))
        .collect::<Option<Fields>>()?;
    let mut out = changes(&fields, &task.fields());
    let version = meta.get("model_version").and_then(|v| v.as_u64());
    let now = u64::from(task.kind.version());
    if version != Some(now) {
        out.push(Change {
            path: format!("version of the {} computation", task.kind.as_str()),
            before: version.map(Field::Int),
            after: Some(Field::Int(now)),
        });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::flywheel::FlywheelDesign;

    #[test]
    fn sidecar_fields_keep_every_bit() {
        for x in [0.1 + 0.2, 1e-300, 5e-324, -0.0, 1030.0, 2.0f64.sqrt(), 1e22, f64::MAX] {
            let back = Field::from_json(&Field::Num(x).to_json()).unwrap();
            assert!(back.same(&Field::Num(x)), "{x:e} came back as {back:?}");
        }
        let xs = Field::Nums(vec![0.0, 0.25, 1.0 / 3.0]);
        assert!(Field::from_json(&xs.to_json()).unwrap().same(&xs));
    }

    #[test]
    fn keys_separate_kinds_values_and_paths() {
        let fields = |path: &str, x: f64| Fields::from([(path.to_string(), Field::Num(x))]);
        let a = key_of(crate::compute::SIMULATION, &fields("duration", 0.5));
        assert_eq!(a, key_of(crate::compute::SIMULATION, &fields("duration", 5e-1)));
        assert_ne!(a, key_of(crate::compute::SUSPENSION_POINT, &fields("duration", 0.5)));
        assert_ne!(a, key_of(crate::compute::SIMULATION, &fields("duration", 0.5000000000000001)));
        assert_ne!(a, key_of(crate::compute::SIMULATION, &fields("sample_rate", 0.5)));
        let zero = key_of(crate::compute::SIMULATION, &fields("road.step.height", 0.0));
        assert_eq!(zero, key_of(crate::compute::SIMULATION, &fields("road.step.height", -0.0)));
        let text = |s: &str| Fields::from([("inerter".to_string(), Field::Text(s.into()))]);
        assert_ne!(
            key_of(crate::compute::SIMULATION, &text("none")),
            key_of(crate::compute::SIMULATION, &text("passive"))
        );
    }

    #[test]
    fn key_fields_are_named_by_the_vary_paths() {
        use crate::model::quarter_car::Inerter;
        let flywheel = FlywheelDesign::TABLE4;
        let sliders = crate::model::quarter_car::VariableInerter {
            model: crate::model::quarter_car::VariableModel::SliderDynamics,
            slider_damping: 0.3,
            flywheel,
        };
        let inerters = [
            Inerter::None,
            Inerter::Passive { inertance: 6.0 },
            Inerter::variable(flywheel),
            Inerter::Variable(sliders),
        ];
        for inerter in inerters {
            let sim = Simulation::paper(inerter);
            let fields = simulation_fields(&sim);
            for path in crate::inputs::simulation_paths() {
                match crate::inputs::get(&sim, &path) {
                    Some(v) if path.ends_with("slot_count") => {
                        assert_eq!(fields[&path], Field::Int(v as u64))
                    }
                    Some(v) => assert!(fields[&path].same(&Field::Num(v)), "{path}"),
                    None => assert!(!fields.contains_key(&path), "{path}"),
                }
            }
        }
        let none = simulation_fields(&Simulation::paper(Inerter::None));
        assert_eq!(none["inerter"], Field::Text("none".into()));
    }

    #[test]
    fn changes_name_added_removed_and_altered_fields() {
        let before = Fields::from([("a".into(), Field::Num(1.0)), ("b".into(), Field::Int(4))]);
        let after = Fields::from([("a".into(), Field::Num(2.0)), ("c".into(), Field::Text("x".into()))]);
        let text: Vec<String> = changes(&before, &after).iter().map(|c| c.to_string()).collect();
        assert_eq!(text, ["a 1 -> 2", "b 4 -> (absent)", "c (absent) -> x"]);
    }
}
