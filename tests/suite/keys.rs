//! Task keys. `plan::fields_of` writes a task's fields straight from its serializer; the
//! definition is the walk of its `serde_json::Value` (`plan::fields_of_json`), by which every
//! key already in a cache was made. The two must give the same canonical bytes for every task
//! the project's own specs plan, and for the odd serde shapes no model type has yet; and keys
//! taken from a cache written before the direct form existed must not move.

use crate::support;

use inerterlab::compute::TaskInput;
use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::quarter_car::{Inerter, Simulation};
use inerterlab::plan::{self, canonical_bytes, fields_of, fields_of_json, Fields};
use inerterlab::run::{load, Paths};
use inerterlab::study;
use serde::ser::{SerializeMap, SerializeStruct};
use std::collections::BTreeMap;
use std::path::Path;

/// The fields of a task's input by the definition (`plan::task` keys a sweep's design and
/// omega together, in this shape).
fn json_fields(input: &TaskInput) -> Fields {
    #[derive(serde::Serialize)]
    struct SweepInputs<'a> {
        flywheel: &'a FlywheelDesign,
        omega: &'a [f64],
    }
    /// A run summary's: the simulation's fields and `metrics.*` beside them.
    #[derive(serde::Serialize)]
    struct SummaryInputs<'a> {
        #[serde(flatten)]
        simulation: &'a Simulation,
        metrics: &'a inerterlab::model::metrics::MetricSettings,
    }
    let mut fields = match input {
        TaskInput::Sweep { design, omega } => fields_of_json(&SweepInputs { flywheel: design, omega }),
        TaskInput::Summary { simulation, metrics } => fields_of_json(&SummaryInputs { simulation, metrics }),
        TaskInput::Simulation(sim) => fields_of_json(sim),
        TaskInput::Frequency(sweep) => fields_of_json(sweep),
        TaskInput::Describing(sweep) => fields_of_json(sweep),
        TaskInput::Linear(m) => fields_of_json(m),
        TaskInput::Identification(fit) => fields_of_json(fit),
    };
    // The key holds what the computation uses: the model type's every field but these.
    for unused in input.unused() {
        assert!(fields.remove(unused.path).is_some(), "{} is not an input", unused.path);
    }
    fields
}

#[test]
fn every_task_of_the_projects_specs_keys_as_its_json_form() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut studies = load(&Paths::at(root), &[]).unwrap();
    // An optimisation's first generation is planned without a cache.
    for s in &mut studies {
        let name = s.name.clone();
        s.kind.drive(&name, &mut |_| None);
    }
    let mut kinds = BTreeMap::new();
    for s in studies {
        for t in study::tasks_and_evaluations(s) {
            let json = json_fields(&t.input);
            assert_eq!(
                canonical_bytes(t.kind, &t.fields()),
                canonical_bytes(t.kind, &json),
                "{} / {}: {:?} against {json:?}",
                t.study,
                t.label,
                t.fields()
            );
            assert_eq!(t.key, plan::key_of(t.kind, &json));
            *kinds.entry(t.kind.as_str()).or_insert(0) += 1;
        }
    }
    // Every kind of task is among them, so every model type's serde form was compared.
    assert_eq!(kinds.len(), inerterlab::compute::ALL.len(), "{kinds:?}");
}

/// Serde shapes beyond the model's: negative and small integers, booleans, chars, non-finite
/// floats, options, unit and newtype structs, every variant form, lists of mixed things, an
/// empty map; and what the direct form hands back to the JSON walk (repeated and dotted map
/// keys, numeric map keys, nested lists, bytes, 128-bit integers).
struct Odd(u8);

#[derive(serde::Serialize)]
struct Unit;

#[derive(serde::Serialize)]
struct Wrapped(f64);

#[derive(serde::Serialize)]
enum Shape {
    Plain,
    Newtype(f32),
    Tuple(f64, i32),
    Struct { a: u16, b: Option<f64> },
}

impl serde::Serialize for Odd {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            0 => {
                let mut m = s.serialize_struct("Odd", 0)?;
                m.serialize_field("neg", &-3i64)?;
                m.serialize_field("small", &7u8)?;
                m.serialize_field("i8", &-1i8)?;
                m.serialize_field("flag", &true)?;
                m.serialize_field("letter", &'x')?;
                m.serialize_field("nan", &f64::NAN)?;
                m.serialize_field("inf", &f64::NEG_INFINITY)?;
                m.serialize_field("f32", &0.1f32)?;
                m.serialize_field("none", &None::<f64>)?;
                m.serialize_field("some", &Some(-0.0f64))?;
                m.serialize_field("unit", &())?;
                m.serialize_field("unit_struct", &Unit)?;
                m.serialize_field("wrapped", &Wrapped(2.5))?;
                m.serialize_field("shapes", &[Shape::Plain])?;
                m.serialize_field("plain", &Shape::Plain)?;
                m.serialize_field("newtype", &Shape::Newtype(1.5))?;
                m.serialize_field("tuple", &Shape::Tuple(1.0, -2))?;
                m.serialize_field("struct", &Shape::Struct { a: 3, b: None })?;
                m.serialize_field("list", &(1u64, -2i64, 0.5f64, f64::INFINITY, None::<f64>, "a", true))?;
                m.serialize_field("empty_list", &Vec::<f64>::new())?;
                m.serialize_field("empty_map", &BTreeMap::<String, f64>::new())?;
                m.serialize_field("", &1.0)?;
                m.end()
            }
            1 => {
                let mut m = s.serialize_map(None)?;
                m.serialize_entry("a", &BTreeMap::from([("b", 1.0)]))?;
                m.serialize_entry("a", &2.0)?;
                m.end()
            }
            2 => {
                let mut m = s.serialize_map(None)?;
                m.serialize_entry("a.b", &1.0)?;
                m.serialize_entry("a", &BTreeMap::from([("b", 2.0)]))?;
                m.end()
            }
            3 => BTreeMap::from([(1u32, 2.0)]).serialize(s),
            4 => {
                let mut m = s.serialize_map(None)?;
                m.serialize_entry("nested", &vec![vec![1.0], vec![]])?;
                m.serialize_entry("maps", &vec![BTreeMap::from([("a", 1.0)])])?;
                m.end()
            }
            5 => s.serialize_bytes(&[1, 2, 3]),
            6 => s.serialize_i128(-5),
            7 => s.serialize_u128(u128::MAX),
            _ => s.serialize_f64(1.25),
        }
    }
}

#[test]
fn odd_serde_shapes_key_as_their_json_form() {
    for i in 0..=8 {
        let (direct, json) = (fields_of(&Odd(i)), fields_of_json(&Odd(i)));
        assert_eq!(
            canonical_bytes(inerterlab::compute::SIMULATION, &direct),
            canonical_bytes(inerterlab::compute::SIMULATION, &json),
            "shape {i}: {direct:?} against {json:?}"
        );
    }
    // Not trivially equal: the first shape has all its leaves, the repeated key its last value.
    let all = fields_of(&Odd(0));
    assert_eq!(all.len(), 22, "{all:?}");
    assert_eq!(all["neg"], plan::Field::Num(-3.0));
    assert_eq!(all["small"], plan::Field::Int(7));
    assert_eq!(all["tuple.Tuple"], plan::Field::Nums(vec![1.0, -2.0]));
    assert_eq!(fields_of(&Odd(1)), Fields::from([("a".to_string(), plan::Field::Num(2.0))]));
}

/// Keys read from the cache a run made before the direct form existed (commit 20f3bcd, the
/// study above), as MODEL_VERSION 4 (the quintic road, 959126b), 5 (the H2 norms by
/// Bartels-Stewart) and then 6 (linear cars solved exactly, DOP853) renamed them: the same
/// inputs must find them.
#[test]
fn keys_of_existing_caches_do_not_move() {
    let sim = |inerter| {
        let input = TaskInput::Simulation(Simulation::paper(inerter));
        plan::task("s", "l".into(), 0, inerterlab::compute::SIMULATION, input).key
    };
    assert_eq!(
        sim(Inerter::variable(FlywheelDesign::TABLE4)),
        "384a079892dd595e7f30622f4204a48ac1979ccd43f3e173951b3fbd68defe5e"
    );
    assert_eq!(
        sim(Inerter::Passive { inertance: 6.0 }),
        "ab79a29fa01d002dba73b35c255b6564701ad8b776fd3f0f83dae1328e965d08"
    );
    let dir = tempfile::tempdir().unwrap();
    let experiments = dir.path().join("experiments");
    std::fs::create_dir_all(experiments.join("presets")).unwrap();
    let presets = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/presets");
    for name in ["vehicles.yaml", "flywheels.yaml"] {
        std::fs::copy(presets.join(name), experiments.join("presets").join(name)).unwrap();
    }
    std::fs::write(experiments.join("h2big.yaml"), support::H2_SEARCH).unwrap();
    let mut studies = load(&Paths::at(dir.path()), &[]).unwrap();
    studies[0].kind.drive("h2big", &mut |_| None);
    let first = study::tasks_and_evaluations(studies.remove(0));
    // Since the first population is seeded, its candidate 0 is the study's own configuration
    // (c 1500 N s/m, b 10 kg), no longer a random draw: a different design, so a different key
    // from the one MODEL_VERSION 6 first pinned here (c7f18844...), not a moved one.
    let first = first.iter().find(|t| t.label == "generation 0, candidate 0").unwrap();
    assert_eq!(first.kind, inerterlab::compute::LINEAR_EVALUATION);
    let fields = first.fields();
    let value = |suffix: &str| fields.iter().find(|(p, _)| p.ends_with(suffix)).map(|(_, v)| v.to_string());
    assert_eq!(value("damper"), Some("1500".into()), "{fields:?}");
    assert_eq!(value("inerter"), Some("10".into()), "{fields:?}");
    // Under a strut the vehicle's spring and damper are unused (issue 30) and left out of
    // the key: re-keyed on purpose from 8f50311b5056..., which held them.
    assert!(fields.keys().all(|p| !p.starts_with("vehicle.suspension_")), "{fields:?}");
    assert_eq!(first.key, "dafa0bde73783a53080c64b2ae75fc5fe5e3374c741f753319ebac0bf0329247");
}

/// A computation whose formulas changed: the time simulation under a bumped version.
struct BumpedSimulation;

impl inerterlab::compute::Computation for BumpedSimulation {
    fn name(&self) -> &'static str {
        inerterlab::compute::SIMULATION.name()
    }
    fn version(&self) -> u32 {
        inerterlab::compute::SIMULATION.version() + 1
    }
    fn columns(&self, input: &TaskInput) -> &'static [&'static str] {
        inerterlab::compute::SIMULATION.columns(input)
    }
    fn rows(&self, input: &TaskInput) -> usize {
        inerterlab::compute::SIMULATION.rows(input)
    }
    fn cost(&self, input: &TaskInput) -> inerterlab::compute::Cost {
        inerterlab::compute::SIMULATION.cost(input)
    }
    fn compute(
        &self,
        input: &TaskInput,
    ) -> Result<inerterlab::compute::Computed, inerterlab::compute::ComputeError> {
        inerterlab::compute::SIMULATION.compute(input)
    }
}

/// A formula change bumps one computation's version: its keys move and `plan` says why (the
/// other computations' keys are pinned by `keys_of_existing_caches_do_not_move`).
#[test]
fn a_bumped_computation_rekeys_only_its_own_tasks_and_says_so() {
    use inerterlab::compute::{TaskKind, EVALUATION, SIMULATION};
    let bumped = TaskKind::of(&BumpedSimulation);
    let input = || TaskInput::Simulation(Simulation::paper(Inerter::Passive { inertance: 6.0 }));
    let before = plan::task("s", "a".into(), 0, SIMULATION, input());
    let after = plan::task("s", "a".into(), 0, bumped, input());
    assert_ne!(before.key, after.key);
    // Two computations over the same inputs never share a key.
    assert_ne!(plan::task("s", "a".into(), 0, EVALUATION, input()).key, before.key);
    // The entry written before the change explains the rerun by the version alone.
    let changes = plan::changes_since(&plan::entry_meta(&before), &after).unwrap();
    let said: Vec<String> = changes.iter().map(|c| c.to_string()).collect();
    assert_eq!(said, ["version of the simulation computation 6 -> 7"]);
    // Unbumped, the same entry explains nothing.
    assert!(plan::changes_since(&plan::entry_meta(&before), &before).unwrap().is_empty());
}
