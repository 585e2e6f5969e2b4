//! The declarative pipeline end to end, in temp projects with small specs: what is computed,
//! what is reused, what a bad spec or a damaged cache does.

use crate::support;

use inerterlab::cache::Cache;
use inerterlab::plan;
use inerterlab::results::StudyOutput;
use inerterlab::run::{self, Paths, RunError, Status};
use inerterlab::spec;
use inerterlab::study;
use polars::prelude::DataFrame;
use std::fs;
use std::path::{Path, PathBuf};
use support::Project;

/// Tasks of the three specs: 2 designs + 3 configurations + 6 suspension points.
const TASKS: usize = 11;

/// What these library-level tests add to the shared temp project (support::Project: the
/// repo's presets plus the three small specs).
trait LibraryRuns {
    fn paths(&self) -> Paths;
    fn spec_path(&self, name: &str) -> PathBuf;
    fn edit(&self, name: &str, from: &str, to: &str);
    fn run(&self) -> run::RunSummary;
    fn counts(&self) -> (usize, usize);
}

impl LibraryRuns for Project {
    fn paths(&self) -> Paths {
        Paths::at(self.root())
    }

    fn spec_path(&self, name: &str) -> PathBuf {
        self.root().join("experiments").join(name)
    }

    fn edit(&self, name: &str, from: &str, to: &str) {
        let text = fs::read_to_string(self.spec_path(name)).unwrap();
        assert!(text.contains(from), "{name} lacks {from:?}");
        self.write(name, &text.replacen(from, to, 1));
    }

    fn run(&self) -> run::RunSummary {
        run::run(&self.paths(), &[], false).unwrap()
    }

    fn counts(&self) -> (usize, usize) {
        let s = self.run();
        (s.computed, s.reused)
    }
}

/// A frame as (column, value bits) pairs, to compare bit for bit.
type FrameBits = Vec<(String, Vec<u64>)>;

fn bits(frame: &DataFrame) -> FrameBits {
    frame
        .columns()
        .iter()
        .map(|c| (c.name().to_string(), c.f64().unwrap().into_no_null_iter().map(f64::to_bits).collect()))
        .collect()
}

fn series_bits(outputs: &[StudyOutput]) -> Vec<(String, String, FrameBits)> {
    outputs
        .iter()
        .flat_map(|o| o.series.iter().map(move |s| (o.name.clone(), s.label.clone(), bits(&s.frame))))
        .collect()
}

#[test]
fn a_second_run_computes_nothing() {
    let p = Project::new();
    assert_eq!(p.counts(), (TASKS, 0));
    assert_eq!(p.counts(), (0, TASKS));
}

#[test]
fn changing_one_configuration_recomputes_only_its_task_and_plan_says_why() {
    let p = Project::new();
    p.run();
    p.edit("car.yaml", "inertance: 6 }", "inertance: 7 }");
    let items = run::plan(&p.paths(), &[]).unwrap();
    let uncached: Vec<_> = items.iter().filter(|i| i.status != Status::Cached).collect();
    assert_eq!(uncached.len(), 1);
    assert_eq!(uncached[0].task.label, "Passive inerter");
    match &uncached[0].status {
        Status::Changed(changes) => {
            let text: Vec<String> = changes.iter().map(|c| c.to_string()).collect();
            assert_eq!(text, ["inerter.passive.inertance 6 -> 7"]);
        }
        other => panic!("expected a change, got {other:?}"),
    }
    assert_eq!(p.counts(), (1, TASKS - 1));
}

#[test]
fn changing_a_preset_recomputes_exactly_the_tasks_that_use_it() {
    let p = Project::new();
    p.run();
    let presets = p.root().join("experiments/presets/flywheels.yaml");
    let text = fs::read_to_string(&presets).unwrap();
    // Table 4's spring: the variable configuration and all six suspension points use it.
    let edited = text.replacen(
        "spring_constant: 1030\n  slot_count: 4\n",
        "spring_constant: 1100\n  slot_count: 4\n",
        2,
    );
    let table4_only = edited.replacen("spring_constant: 1100", "spring_constant: 1030", 1);
    fs::write(&presets, table4_only).unwrap();
    assert_eq!(p.counts(), (1 + 6, TASKS - 7));
    // Table 4's density: the density points override it, so only the pitch points and the
    // variable configuration depend on it.
    let text = fs::read_to_string(&presets).unwrap();
    fs::write(&presets, text.replacen("density: 1240", "density: 1300", 1)).unwrap();
    assert_eq!(p.counts(), (1 + 3, TASKS - 4));
    let items = run::plan(&p.paths(), &[]).unwrap();
    assert!(items.iter().all(|i| i.status == Status::Cached));
}

#[test]
fn renaming_labels_and_titles_or_rewriting_numbers_recomputes_nothing() {
    let p = Project::new();
    let before = p.run();
    p.edit("car.yaml", "Passive inerter:", "Soong's passive inerter:");
    p.edit("sweep.yaml", "PLA:", "Polylactide:");
    p.edit("sweep.yaml", "title: Two materials", "title: Two flywheel materials");
    p.edit("study.yaml", "density: [1000, 2000, 3000]", "density: [1.0e3, 2000.0, 3e3]");
    p.edit("sweep.yaml", "step: 5 }", "step: 5.0 }");
    let after = p.run();
    assert_eq!((after.computed, after.reused), (0, TASKS));
    let car = after.outputs.iter().find(|o| o.name == "car").unwrap();
    assert_eq!(car.series[1].label, "Soong's passive inerter");
    let car_before = before.outputs.iter().find(|o| o.name == "car").unwrap();
    assert_eq!(bits(&car.series[1].frame), bits(&car_before.series[1].frame));
}

#[test]
fn a_truncated_entry_is_recomputed_and_equals_the_original() {
    let p = Project::new();
    let first = p.run();
    let car = first.outputs.iter().find(|o| o.name == "car").unwrap();
    let key = car.series[2].keys[0].clone();
    let cache = Cache::open(&p.paths().cache).unwrap();
    let path = cache.frame_path(&key);
    let bytes = fs::read(&path).unwrap();
    fs::write(&path, &bytes[..bytes.len() / 3]).unwrap();
    // And a sidecar cut short, of another entry.
    let other = car.series[0].keys[0].clone();
    let sidecar = cache.sidecar_path(&other);
    let text = fs::read(&sidecar).unwrap();
    fs::write(&sidecar, &text[..text.len() / 2]).unwrap();
    let second = p.run();
    assert_eq!((second.computed, second.reused), (2, TASKS - 2));
    let mut corrupt: Vec<&str> = second.corrupt.iter().map(|(k, _)| k.as_str()).collect();
    corrupt.sort();
    let mut want = [key.as_str(), other.as_str()];
    want.sort();
    assert_eq!(corrupt, want);
    assert_eq!(series_bits(&second.outputs), series_bits(&first.outputs));
    assert_eq!(
        run::cache_verify(&p.paths()).unwrap(),
        run::Verified { entries: TASKS, ..Default::default() }
    );
}

#[test]
fn an_entry_of_the_wrong_shape_is_not_trusted() {
    let p = Project::new();
    let first = p.run();
    let sweep = &first.outputs.iter().find(|o| o.name == "sweep").unwrap().series;
    // A self-consistent entry (frame and checksum agree) that is not the frame its task
    // makes: three rows of a time series where a 31-speed sweep belongs.
    // (Stored as a frame that is no task's, so the cache lets it in at all.)
    let cache = Cache::open(&p.paths().cache).unwrap().proving(inerterlab::cache::Proof::SidecarKey);
    let car = &first.outputs.iter().find(|o| o.name == "car").unwrap().series;
    let short = car[0].frame.head(Some(3));
    cache.put(&sweep[0].keys[0], &short, serde_json::Value::Null).unwrap();
    let second = p.run();
    assert_eq!(second.computed, 1);
    assert_eq!(series_bits(&second.outputs), series_bits(&first.outputs));
}

#[test]
fn results_read_back_from_the_cache_are_bit_identical_to_fresh_ones() {
    let p = Project::new();
    let cold = p.run();
    let warm = p.run();
    assert_eq!(series_bits(&cold.outputs), series_bits(&warm.outputs));
    let studies = run::load(&p.paths(), &[]).unwrap();
    let cache = Cache::open(&p.paths().cache).unwrap();
    for task in studies.iter().flat_map(study::tasks) {
        let fresh = run::compute(&task).unwrap();
        match cache.get(&task.key) {
            inerterlab::cache::Lookup::Hit(cached) => {
                assert_eq!(bits(&cached), bits(&fresh), "{}", task.label)
            }
            other => panic!("{}: {other:?}", task.label),
        }
    }
}

#[test]
fn outputs_follow_the_documented_shapes() {
    let p = Project::new();
    p.write("lengths.yaml", "name: lengths\nstudy: inertance-sweep\nflywheel: table2\nvary:\n  slot_length: [0.045, 0.05]\n  pitch: [0.02]\nomega: [0, 50, 100]\n");
    let out = p.run().outputs;
    let get = |name: &str| out.iter().find(|o| o.name == name).unwrap();
    let sweep = get("sweep");
    assert_eq!(sweep.kind, "inertance-sweep");
    assert_eq!(sweep.report, "sweep");
    let labels: Vec<&str> = sweep.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["PLA", "Steel"]);
    assert_eq!(sweep.series[1].parameters["density"], 8000.0);
    assert_eq!(sweep.series[0].frame.height(), 31);
    assert_eq!(sweep.inputs["flywheel_preset"], "table2");
    assert_eq!(sweep.inputs["vary"]["density"], serde_json::json!([1240.0, 8000.0]));
    assert_eq!(sweep.inputs["omega"].as_array().unwrap().len(), 31);
    let lengths = get("lengths");
    let labels: Vec<&str> = lengths.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["slot_length = 0.045, pitch = 0.02", "slot_length = 0.05, pitch = 0.02"]);
    let car = get("car");
    let cols: Vec<String> = car.series[0].frame.get_column_names().iter().map(|c| c.to_string()).collect();
    assert_eq!(
        cols,
        [
            "time",
            "body_acceleration",
            "dynamic_tire_load",
            "suspension_travel",
            "inertance",
            "flywheel_speed"
        ]
    );
    assert_eq!(car.series[0].frame.height(), 101);
    assert_eq!(
        car.inputs["configurations"]["Passive inerter"],
        serde_json::json!({"inerter": "passive", "inertance": 6.0})
    );
    assert_eq!(car.inputs["configurations"]["Variable inerter"]["flywheel_preset"], "table4");
    assert_eq!(car.inputs["road"], serde_json::json!({"step": {"height": 0.1}}));
    assert_eq!(car.inputs["vehicle_preset"], "table3");
    // Table 4's slots run past the rim: the warning travels with the series.
    assert!(
        car.series[2].warnings.iter().any(|w| w.contains("past the rim")),
        "{:?}",
        car.series[2].warnings
    );
    let study = get("study");
    let labels: Vec<&str> = study.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["density", "pitch"]);
    let cols: Vec<String> = study.series[1].frame.get_column_names().iter().map(|c| c.to_string()).collect();
    assert_eq!(
        cols,
        [
            "value",
            "rms_body_acceleration",
            "rms_dynamic_tire_load",
            "peak_suspension_travel",
            "min_inertance",
            "max_inertance"
        ]
    );
    let values: Vec<f64> =
        study.series[1].frame.column("value").unwrap().f64().unwrap().into_no_null_iter().collect();
    assert_eq!(values.len(), 3);
    assert!((values[2] - 0.06).abs() < 1e-12);
    assert_eq!(study.series[1].keys.len(), 3);
    let rms: Vec<f64> = study.series[0]
        .frame
        .column("rms_body_acceleration")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert!(rms.iter().all(|v| v.is_finite() && *v > 0.0));
    // A heavier flywheel has more inertance at rest.
    let min_b: Vec<f64> =
        study.series[0].frame.column("min_inertance").unwrap().f64().unwrap().into_no_null_iter().collect();
    assert!(min_b[0] < min_b[1] && min_b[1] < min_b[2], "{min_b:?}");
}

#[test]
fn a_bad_spec_is_reported_with_its_place_and_touches_nothing() {
    let p = Project::new();
    p.write("bad.yaml", "name: bad\nstudy: quarter-car\nconfigurations:\n  Passive inerter: { inerter: { passive: { inertance: -6 } } }\n");
    let err = run::run(&p.paths(), &[], false).unwrap_err();
    assert!(matches!(err, RunError::Spec(_)));
    assert_eq!(err.exit_code(), 2);
    let file = Path::new("experiments").join("bad.yaml").display().to_string();
    assert_eq!(
        err.to_string(),
        format!(
            "{file}:4:55: configurations.Passive inerter.inerter.passive.inertance: must be >= 0 kg, got -6"
        )
    );
    assert!(!p.paths().cache.exists(), "a bad spec must not create the cache");
    assert!(run::cache_gc(&p.paths(), &[]).is_err(), "gc must refuse to run on a bad spec");
}

fn parse_error(src: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = spec::Presets::load(&root.join("experiments"), root).unwrap();
    study::parse_study("s.yaml", src, &presets).unwrap_err().to_string()
}

#[test]
fn spec_errors_name_file_line_column_and_field() {
    let cases = [
        (
            "name: x\nstudy: inertance-sweep\nflywheel: { preset: table2, densty: 3 }\nomega: [1]\n",
            "s.yaml:3:29: flywheel.densty: unknown key `densty`; did you mean `density`?",
        ),
        ("name: x\nstudy: quarter-car\nsample_rte: 3\n", "s.yaml:3:1: sample_rte: unknown key `sample_rte`; did you mean `sample_rate`?"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table9\nomega: [1]\n", "s.yaml:3:11: flywheel: unknown flywheel preset `table9`"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table2\nvary: { density: [] }\nomega: [1]\n", "s.yaml:4:18: vary.density: no values"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table2\nomega: { from: 0, to: 10, step: 0 }\n", "s.yaml:4:33: omega.step: must be > 0 rad/s, got 0"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table2\nomega: { from: 5, to: 1, step: 1 }\n", "s.yaml:4:23: omega.to: must not be below `from` (5), got 1"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table2\nomega: [-1]\n", "s.yaml:4:9: omega.0: must be >= 0 rad/s, got -1"),
        ("name: x\nstudy: inertance-sweep\nflywheel: { preset: table2, density: -2700 }\nomega: [1]\n", "s.yaml:3:38: flywheel.density: must be > 0 kg/m^3, got -2700"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table2\nvary: { pitch: [0.02, 0.02] }\nomega: [1]\n", "s.yaml:4:23: vary.pitch.1: value 0.02 appears twice"),
        ("name: x\nstudy: inertance-sweep\nflywheel: table2\nvary: { pich: [0.02] }\nomega: [1]\n", "s.yaml:4:9: vary.pich: unknown flywheel parameter `pich`; did you mean `pitch`?"),
        ("name: x\nstudy: quarter-car\nduration: 0\nconfigurations: { a: { inerter: none } }\n", "s.yaml:3:11: duration: must be > 0 s, got 0"),
        ("name: x\nstudy: quarter-car\nsample_rate: -5\nconfigurations: { a: { inerter: none } }\n", "s.yaml:3:14: sample_rate: must be > 0 Hz, got -5"),
        ("name: x\nstudy: quarter-car\nconfigurations: {}\n", "s.yaml:3:17: configurations: no configurations"),
        (
            "name: x\nstudy: quarter-car\nmetrics: { step_after_first_sample: 1 }\nconfigurations: { a: { inerter: none } }\n",
            "s.yaml:3:37: metrics.step_after_first_sample: expected true or false, got 1",
        ),
        ("name: x\nstudy: quarter-car\nconfigurations: { a: { inerter: passiv } }\n", "s.yaml:3:33: configurations.a.inerter: `passiv` is not an inerter"),
        ("name: x\nstudy: quarter-car\nvehicle: { preset: table3, sprung_mass: 0 }\nconfigurations: { a: { inerter: none } }\n", "s.yaml:3:41: vehicle.sprung_mass: must be > 0 kg, got 0"),
        ("name: x\nstudy: quarter-car\nconfigurations: { a: { inerter: none }, a: { inerter: none } }\n", "s.yaml:3:17: configurations.a: `a` appears twice"),
        (
            "name: x\nstudy: inertance-sweep\nflywheel: table2\nvary: { slot_length: [0.001] }\nomega: [1]\n",
            "s.yaml:4:23: vary.slot_length.0: a slot of 0.001 m cannot hold a slider",
        ),
        ("name: ../x\nstudy: quarter-car\n", "s.yaml:1:7: name: must be a slug"),
        ("name: x\nstudy: quater-car\n", "s.yaml:2:8: study: unknown study kind `quater-car`; did you mean `quarter-car`?"),
        ("name: x\nstudy: quarter-car\n", "s.yaml:1:1: missing required key `configurations`"),
        ("name: [x\n", "s.yaml:2:1: did not find expected"),
        ("- just a list\n", "s.yaml:1:1: expected a study map, got a list"),
    ];
    for (src, want) in cases {
        let got = parse_error(src);
        assert!(got.starts_with(want), "spec:\n{src}\nwant: {want}\ngot:  {got}");
    }
}

#[test]
fn missing_presets_name_the_known_ones() {
    let got = parse_error(
        "name: x\nstudy: quarter-car\nvehicle: sedan\nconfigurations: { a: { inerter: none } }\n",
    );
    assert_eq!(got, "s.yaml:3:10: vehicle: unknown vehicle preset `sedan`; known: table3");
}

#[test]
fn a_bad_spec_exits_2_with_one_line_on_stderr() {
    let p = Project::new();
    p.edit("car.yaml", "duration: 0.5", "duration: -0.5");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["run", "--root"])
        .arg(p.root())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("car.yaml:5:11: duration: must be > 0 s, got -0.5"), "{stderr}");
}

#[test]
fn two_processes_running_the_same_specs_both_succeed_and_leave_a_valid_cache() {
    let p = Project::new();
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
            .args(["run", "--root"])
            .arg(p.root())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    for child in [a, b] {
        let out = child.wait_with_output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
        let last = stdout.lines().last().unwrap_or_default().to_string();
        assert!(last.starts_with("computed ") && last.contains(", reused "), "{last}");
    }
    assert_eq!(
        run::cache_verify(&p.paths()).unwrap(),
        run::Verified { entries: TASKS, ..Default::default() }
    );
    assert_eq!(p.counts(), (0, TASKS));
    let leftovers: Vec<_> = fs::read_dir(&p.paths().cache)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn the_binary_prints_computed_and_reused() {
    let p = Project::new();
    let run = || {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
            .args(["run", "--root"])
            .arg(p.root())
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap().lines().last().unwrap().to_string()
    };
    assert_eq!(run(), format!("computed {TASKS}, reused 0"));
    assert_eq!(run(), format!("computed 0, reused {TASKS}"));
}

#[test]
fn gc_drops_only_unreferenced_entries() {
    let p = Project::new();
    p.run();
    p.edit("car.yaml", "inertance: 6 }", "inertance: 7 }");
    assert_eq!(p.counts(), (1, TASKS - 1));
    let removed = run::cache_gc(&p.paths(), &[]).unwrap();
    assert_eq!(removed.len(), 1);
    assert_eq!(
        run::cache_verify(&p.paths()).unwrap(),
        run::Verified { entries: TASKS, ..Default::default() }
    );
    assert_eq!(p.counts(), (0, TASKS));
}

#[test]
fn the_experiments_folder_is_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let studies = run::load(&Paths::at(root), &[]).unwrap();
    let names: Vec<&str> = studies.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "damping-sweep",
            "fig2-inertance",
            "fig3-density",
            "fig4-slot-length",
            "fig5-thickness",
            "fig6-pitch",
            "fig7-spring",
            "half-car",
            "rig-identification",
            "inerter-models-road",
            "inerter-models-step",
            "networks",
            "optimal-h2",
            "optimisation-damping",
            "optimisation-passive",
            "optimisation-road-damping",
            "optimisation-road-passive",
            "optimisation-road-series",
            "optimisation-road-time-damping",
            "optimisation-road-time-passive",
            "optimisation-road-time-variable",
            "optimisation-series",
            "optimisation-stiffness",
            "optimisation-variable",
            "passive-inertance-sweep",
            "roads-bump",
            "roads-iso",
            "roads-sweep",
            "sensitivity",
            "step-response",
            "suspension-study",
            "variable-inerter-response"
        ]
    );
    let tasks: Vec<plan::Task> = studies.iter().flat_map(study::tasks).collect();
    // The paper's studies (the step response with its 83 constant-inertance companions for the
    // Table 6 explanation), then the damping sweep (15 x 3), the passive-inertance grid (11 x 3)
    // the roads: a bump at 5 speeds, ISO classes A-E at 3 speeds, a sine sweep (x 3 each), and
    // the networks' frequency responses (the conventional car, then 3 layouts x 6 inertances),
    // and the variable inerter's (3 linear runs, its describing function at 3 amplitudes), and
    // the variable inerter's models (4 runs on the step, 4 on the ISO road), and the
    // sensitivity study (the passive car and 5 + 1 inputs, the variable one and 5 + 5, each
    // input moved both ways), and the rig identification (3 models, statistics and samples
    // each), and the half car's three configurations at three speeds. Optimisations plan their
    // evaluations only as they are driven.
    assert_eq!(
        tasks.len(),
        1 + 3 * 5
            + (3 + 83)
            + (15 + 13 + 9 + 17 + 15)
            + 45
            + 33
            + 15
            + 45
            + 3
            + 19
            + 6
            + 8
            + (13 + 21)
            + 3 * 2
            + 3 * 3
    );
    // Table 2 itself appears in Figs 2-7; its sweep is one task.
    let table2 = &tasks.iter().find(|t| t.study == "fig2-inertance").unwrap().key;
    assert_eq!(tasks.iter().filter(|t| &t.key == table2).count(), 6);
}

#[test]
fn plan_says_new_or_names_the_changed_inputs_and_writes_nothing() {
    let p = Project::new();
    let items = run::plan(&p.paths(), &[]).unwrap();
    assert_eq!(items.len(), TASKS);
    assert!(items.iter().all(|i| i.status == Status::New));
    assert!(!p.paths().cache.exists(), "plan only reads");
    p.run();
    p.edit(
        "car.yaml",
        "  Without inerter: { inerter: none }\n",
        "  Without inerter: { inerter: none }\n  Heavy: { inerter: { passive: { inertance: 60 } } }\n",
    );
    // Aluminium is Table 2 itself, a task that another label's entry may share.
    p.edit("sweep.yaml", "PLA: 1240, Steel: 8000", "PLA: 1300, Steel: 8000, Aluminium: 2700");
    p.edit("study.yaml", "step: 0.01 }", "step: 0.01 }\nsolver: { rtol: 1.0e-8 }");
    let items = run::plan(&p.paths(), &[]).unwrap();
    let status = |study: &str, label: &str| {
        let item = items.iter().find(|i| i.task.study == study && i.task.label == label).unwrap();
        match &item.status {
            Status::Changed(c) => {
                format!("changed: {}", c.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", "))
            }
            other => format!("{other:?}"),
        }
    };
    assert_eq!(status("car", "Heavy"), "New");
    assert_eq!(status("car", "Passive inerter"), "Cached");
    assert_eq!(status("sweep", "PLA"), "changed: flywheel.density 1240 -> 1300");
    assert_eq!(status("sweep", "Aluminium"), "New");
    assert_eq!(status("study", "pitch = 0.05"), "changed: solver.rtol 1e-9 -> 1e-8");
    assert_eq!(p.counts(), (1 + 2 + 6, 3 + 1));
}

#[test]
fn every_run_renders_the_reports_inside_the_reports_dir() {
    let p = Project::new();
    for _ in 0..2 {
        let summary = p.run();
        assert!(!summary.reports.is_empty());
        for path in &summary.reports {
            assert!(path.starts_with(&p.paths().reports), "{} is outside reports/", path.display());
            assert!(path.is_file(), "{}", path.display());
        }
        let names: Vec<String> = summary.outputs.iter().map(|o| o.report.clone()).collect();
        for name in names {
            assert!(
                summary.reports.iter().any(|r| r.file_stem().is_some_and(|s| s == name.as_str())),
                "{name}"
            );
        }
    }
}

fn cli(p: &Project, args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(args)
        .arg("--root")
        .arg(p.root())
        .output()
        .unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

#[test]
fn the_cache_commands_list_verify_and_collect() {
    let p = Project::new();
    assert_eq!(cli(&p, &["cache", "ls"]), (0, String::new(), String::new()));
    p.run();
    let (code, out, _) = cli(&p, &["cache", "ls"]);
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), TASKS);
    assert!(out.lines().any(|l| l.contains("car / Passive inerter")), "{out}");
    let (code, out, _) = cli(&p, &["cache", "verify"]);
    assert_eq!((code, out.lines().last()), (0, Some(format!("{TASKS} entries, 0 corrupt").as_str())));
    let key = &p.run().outputs[0].series[0].keys[0].clone();
    let cache = Cache::open(&p.paths().cache).unwrap();
    fs::write(cache.frame_path(key), b"PAR1 not really").unwrap();
    let (code, out, _) = cli(&p, &["cache", "verify"]);
    assert_eq!(code, 1);
    assert!(out.contains(&format!("corrupt {key}")), "{out}");
    let (code, out, _) = cli(&p, &["plan"]);
    assert_eq!(code, 0);
    assert!(out.contains("corrupt entry, recompute"), "{out}");
    assert_eq!(
        out.lines().last(),
        Some(format!("{TASKS} tasks: {} cached, 1 to compute", TASKS - 1).as_str())
    );
    p.edit("car.yaml", "  Without inerter: { inerter: none }\n", "");
    let (code, out, _) = cli(&p, &["cache", "gc"]);
    assert_eq!((code, out.lines().last()), (0, Some("removed 1 entries")));
}

/// Every file under `dir` (relative path -> modification time).
fn modification_times(dir: &Path) -> std::collections::BTreeMap<String, std::time::SystemTime> {
    support::tree(dir)
        .into_keys()
        .map(|rel| {
            let time = fs::symlink_metadata(dir.join(&rel)).unwrap().modified().unwrap();
            (rel, time)
        })
        .collect()
}

#[test]
fn a_run_with_nothing_to_do_rewrites_no_file_and_a_changed_spec_renders_its_report_alone() {
    // A small search beside the three studies, so the shortcut is seen to skip a search's replay.
    let search = support::h2_search("search", 8, 4);
    let mut specs = support::SPECS.to_vec();
    specs.push(("search.yaml", &search));
    let p = Project::with(&specs);
    let first = p.run_ok();
    let total: usize = {
        let last = first.lines().last().unwrap();
        let (computed, reused) = last.strip_prefix("computed ").unwrap().split_once(", reused ").unwrap();
        computed.parse::<usize>().unwrap() + reused.parse::<usize>().unwrap()
    };
    let before = (modification_times(&p.path("reports")), modification_times(&p.path("cache")));
    // Coarse file-system clocks: a rewrite a moment later must show in the times.
    std::thread::sleep(std::time::Duration::from_millis(20));
    let second = p.run_ok();
    assert_eq!(second, format!("computed 0, reused {total}\n"), "{second}");
    let after = (modification_times(&p.path("reports")), modification_times(&p.path("cache")));
    assert_eq!(before, after, "a run with nothing to do rewrote files");

    // A changed spec: its report alone is rendered again; the others are left as they were.
    p.edit("car.yaml", "duration: 0.5", "duration: 0.6");
    let third = p.run_ok();
    let wrote: Vec<&str> = third.lines().filter_map(|l| l.strip_prefix("wrote ")).collect();
    assert!(!wrote.is_empty() && wrote.iter().all(|f| f.contains("/car")), "{third}");
    assert!(third.ends_with(&format!("computed 3, reused {}\n", total - 3)), "{third}");
    let sweep_report = p.path("reports/sweep.html");
    assert_eq!(
        modification_times(&p.path("reports"))["sweep.html"],
        before.0["sweep.html"],
        "{sweep_report:?}"
    );

    // A cache entry removed behind the tool's back: no report is taken as fresh, and the entry
    // is computed again.
    let entry = fs::read_dir(p.path("cache"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|f| f.extension().is_some_and(|e| e == "parquet") && !f.to_string_lossy().contains("pack-"))
        .unwrap();
    fs::remove_file(&entry).unwrap();
    let fourth = p.run_ok();
    assert!(fourth.contains("computed 1,"), "{fourth}");
}

/// A study is made from its spec and the files the spec reads: an edited road profile makes
/// its report stale, so `run` computes the new road and renders it (it used to find the report
/// fresh, print `computed 0` and leave the old road's numbers in place while `plan` listed the
/// task as new). The other report is left alone.
#[test]
fn an_edited_road_profile_is_computed_and_rendered_by_the_next_run() {
    let road = "name: measured
study: quarter-car
road: { speed: 10, profile: { file: kerb.csv } }
duration: 1
sample_rate: 100
configurations:
  A: { inerter: none }
";
    let p = Project::with(&[("measured.yaml", road), support::SPECS[1]]);
    let kerb = |height: f64| {
        let mut s = String::from("distance,height\n");
        for i in 0..=200 {
            let x = f64::from(i) * 0.05;
            s.push_str(&format!("{x},{}\n", if (2.0..3.0).contains(&x) { height } else { 0.0 }));
        }
        s
    };
    fs::write(p.path("kerb.csv"), kerb(0.01)).unwrap();
    p.run_ok();
    let rms = |p: &Project| {
        let (code, out, err) = cli(p, &["results", "measured"]);
        assert_eq!(code, 0, "{err}");
        out
    };
    let (low, report_low) = (rms(&p), fs::read_to_string(p.path("reports/measured.md")).unwrap());
    let car_report = modification_times(&p.path("reports"))["car.html"];
    std::thread::sleep(std::time::Duration::from_millis(20));
    fs::write(p.path("kerb.csv"), kerb(0.03)).unwrap();
    let again = p.run_ok();
    assert!(again.contains("computed 1,"), "{again}");
    let (high, report_high) = (rms(&p), fs::read_to_string(p.path("reports/measured.md")).unwrap());
    assert_ne!(low, high);
    assert_ne!(report_low, report_high, "the report still shows the old road");
    assert_eq!(
        modification_times(&p.path("reports"))["car.html"],
        car_report,
        "the other report was rendered again"
    );
}
