//! Shared by the hardening tests: a temp project (the repo's presets plus given specs), the
//! real binary run on it, and byte-level snapshots of directory trees.

#![allow(dead_code)] // each test file uses a different part

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use tempfile::TempDir;

// A small inertance sweep, quarter car and suspension study: every task kind, ~1 s in debug.
pub const SWEEP: &str = "name: sweep
title: Two materials
study: inertance-sweep
flywheel: table2
vary:
  density: { PLA: 1240, Steel: 8000 }   # kg/m^3
omega: { from: 0, to: 150, step: 5 }
";

pub const CAR: &str = "name: car
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 0.5
sample_rate: 200
configurations:
  Without inerter: { inerter: none }
  Passive inerter: { inerter: { passive: { inertance: 6 } } }
  Variable inerter: { inerter: { variable: { flywheel: table4 } } }
";

pub const STUDY: &str = "name: study
study: suspension-study
duration: 0.5
sample_rate: 200
flywheel: table4
parameters:
  density: [1000, 2000, 3000]
  pitch: { from: 0.04, to: 0.06, step: 0.01 }
";

/// The H2 study of tests/benches/README.md's scale figures: NSGA-II on a series damper-inerter strut on
/// the linear model, 100 candidates over 1,000 generations (minutes in a debug build).
pub const H2_SEARCH: &str = "name: h2big
study: optimisation
vehicle: table3
configuration:
  strut:
    parallel:
      - { spring: 20000, name: k }
      - series: [ { damper: 1500, name: c }, { inerter: 10, name: b } ]
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
algorithm: { nsga2: { population: 100, generations: 999, seed: 1 } }
";

/// [`H2_SEARCH`] renamed `name`, with `population` candidates over `generations` generations
/// (the small searches of the tests that need one beside their own studies).
pub fn h2_search(name: &str, population: usize, generations: usize) -> String {
    H2_SEARCH.replace("name: h2big", &format!("name: {name}")).replace(
        "population: 100, generations: 999",
        &format!("population: {population}, generations: {generations}"),
    )
}

/// The count of an interrupted run's last line (`interrupted: computed N tasks, kept in cache`).
pub fn interrupted_count(stderr: &str) -> usize {
    stderr
        .trim_end()
        .strip_prefix("interrupted: computed ")
        .and_then(|r| r.strip_suffix(" tasks, kept in cache"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{stderr}"))
}

/// Enough suspension-study points that a run lasts seconds (about 7 s in the test build), so a
/// signal lands mid-run: after the first pack of results is stored (2 s in), well before the end.
pub const LONG: &str = "name: long
study: suspension-study
duration: 40
sample_rate: 100
flywheel: table4
parameters:
  density: { from: 1000, to: 7000, step: 1 }
";
pub const LONG_TASKS: usize = 6001;

/// A passive quarter car stepped over `duration` s at 10 kHz: cheap to solve, long to record
/// (1e4 samples a second).
pub fn record(duration: u32) -> String {
    format!(
        "name: record
study: quarter-car
duration: {duration}
sample_rate: 10000
configurations:
  Passive: {{ inerter: {{ passive: {{ inertance: 6 }} }} }}
"
    )
}

/// A suspension study of densities 1000 to `to` kg/m^3 in steps of 100: summary-sized
/// points, stored in packs.
pub fn points(to: u32) -> String {
    format!(
        "name: points
study: suspension-study
duration: 0.2
sample_rate: 100
flywheel: table4
parameters:
  density: {{ from: 1000, to: {to}, step: 100 }}
"
    )
}

/// A quarter car on the measured road profile `file` (relative to the project root).
pub fn measured_road(file: &str) -> String {
    format!(
        "name: measured
study: quarter-car
road: {{ speed: 10, profile: {{ file: {file} }} }}
duration: 1.0
sample_rate: 100
configurations:
  Without inerter: {{ inerter: none }}
  Passive inerter: {{ inerter: {{ passive: {{ inertance: 6 }} }} }}
"
    )
}

pub const SPECS: [(&str, &str); 3] = [("sweep.yaml", SWEEP), ("car.yaml", CAR), ("study.yaml", STUDY)];

pub struct Project {
    pub dir: TempDir,
}

impl Project {
    /// The repo's presets and the given `(file name, text)` specs under `experiments/`.
    pub fn with(specs: &[(&str, &str)]) -> Project {
        let dir = tempfile::tempdir().unwrap();
        let presets = dir.path().join("experiments/presets");
        fs::create_dir_all(&presets).unwrap();
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/presets");
        for name in ["flywheels.yaml", "vehicles.yaml"] {
            fs::copy(repo.join(name), presets.join(name)).unwrap();
        }
        let p = Project { dir };
        for (name, text) in specs {
            p.write(name, text);
        }
        p
    }

    pub fn new() -> Project {
        Project::with(&SPECS)
    }

    pub fn root(&self) -> &Path {
        self.dir.path()
    }

    pub fn path(&self, rel: &str) -> PathBuf {
        self.root().join(rel)
    }

    pub fn write(&self, name: &str, text: &str) {
        fs::write(self.root().join("experiments").join(name), text).unwrap();
    }

    fn command(&self, args: &[&str]) -> Command {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_inerterlab"));
        cmd.args(args).arg("--root").arg(self.root());
        cmd
    }

    /// Runs the binary to completion: (exit code, stdout, stderr).
    pub fn cli(&self, args: &[&str]) -> (i32, String, String) {
        let out: Output = self.command(args).output().unwrap();
        let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
        (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
    }

    /// Starts `run` without waiting.
    pub fn spawn_run(&self) -> Child {
        self.command(&["run"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
    }

    /// `run` must succeed; its stdout.
    pub fn run_ok(&self) -> String {
        let (code, out, err) = self.cli(&["run"]);
        assert_eq!(code, 0, "run failed:\n{out}{err}");
        out
    }
}

/// Every file under `dir` (relative path -> bytes), so two trees compare byte for byte.
pub fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        let Ok(entries) = fs::read_dir(dir) else { return };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(base, &path, out);
            } else {
                let rel = path.strip_prefix(base).unwrap().display().to_string();
                out.insert(rel, fs::read(&path).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// The names of files differing between two trees (added, removed or changed).
pub fn differences(a: &BTreeMap<String, Vec<u8>>, b: &BTreeMap<String, Vec<u8>>) -> Vec<String> {
    let mut names: Vec<&String> = a.keys().chain(b.keys()).collect();
    names.sort();
    names.dedup();
    names.into_iter().filter(|n| a.get(*n) != b.get(*n)).cloned().collect()
}

/// Report text must never show a number that failed to compute.
pub fn assert_no_non_finite_text(reports: &BTreeMap<String, Vec<u8>>) {
    for (name, bytes) in reports {
        let text = String::from_utf8_lossy(bytes);
        for bad in ["NaN", "inf"] {
            // "inf" as a word: not inside e.g. "information" or "infinite".
            let hit = text.match_indices(bad).any(|(i, _)| {
                let before = text[..i].chars().next_back().is_some_and(|c| c.is_alphanumeric());
                let after = text[i + bad.len()..].chars().next().is_some_and(|c| c.is_alphanumeric());
                !before && !after
            });
            assert!(!hit, "{name} shows `{bad}`");
        }
    }
}

impl Project {
    /// Runs the binary with `args` (and `--root`), killing it if it is still going after
    /// `limit`: a hang fails the test instead of stalling the suite. (exit code, stdout, stderr)
    pub fn cli_within(&self, args: &[&str], limit: std::time::Duration) -> (i32, String, String) {
        let child = self.command(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        finish_within(child, limit, &format!("{args:?}"))
    }

    /// As `cli_within`, for the one-shot commands (no `--root`), started in the project root.
    pub fn oneshot_within(&self, args: &[&str], limit: std::time::Duration) -> (i32, String, String) {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_inerterlab"));
        cmd.args(args).current_dir(self.root());
        let child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        finish_within(child, limit, &format!("{args:?}"))
    }

    /// Starts the binary with `args` (and `--root`) without waiting.
    pub fn spawn(&self, args: &[&str]) -> Child {
        self.command(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
    }
}

/// Waits for a child with piped output, killing it (and failing) after `limit`.
pub fn finish_within(mut child: Child, limit: std::time::Duration, what: &str) -> (i32, String, String) {
    let read = |pipe: Option<Box<dyn std::io::Read + Send>>| {
        std::thread::spawn(move || {
            let mut text = Vec::new();
            if let Some(mut p) = pipe {
                let _ = p.read_to_end(&mut text);
            }
            String::from_utf8_lossy(&text).into_owned()
        })
    };
    let out = read(child.stdout.take().map(|p| Box::new(p) as Box<dyn std::io::Read + Send>));
    let err = read(child.stderr.take().map(|p| Box::new(p) as Box<dyn std::io::Read + Send>));
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} was still running after {limit:?} (a hang); killed");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    (status.code().unwrap_or(-1), out.join().unwrap(), err.join().unwrap())
}

/// Sidecars of the cache by their `meta.label`: label -> key.
/// Each pack of a cache (`pack-<id>`, without extension) with the labels of its entries.
pub fn packs_with_labels(cache: &Path) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for entry in fs::read_dir(cache).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        if stem.starts_with("pack-") && path.extension().is_some_and(|e| e == "json") {
            let v: serde_json::Value = serde_json::from_slice(&fs::read(&path).unwrap()).unwrap();
            let common = v["common"]["label"].as_str().map(str::to_string);
            let labels = v["entries"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| {
                    e["meta"]["label"].as_str().map(str::to_string).or(common.clone()).unwrap_or_default()
                })
                .collect();
            out.insert(stem, labels);
        }
    }
    out
}

pub fn keys_by_label(cache: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for entry in fs::read_dir(cache).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let v: serde_json::Value = serde_json::from_slice(&fs::read(&path).unwrap()).unwrap();
            let label = v["meta"]["label"].as_str().unwrap_or_default().to_string();
            out.insert(label, path.file_stem().unwrap().to_string_lossy().into_owned());
        }
    }
    out
}
