//! Data lost, and the filesystem (issue 27, third hostile pass), through the real binary:
//! `cache gc` after one flipped byte in a search's pack keeps every entry it cannot prove
//! unreferenced; every write outside the cache (snapshots, `results --output`) goes to a new
//! name of its own and is renamed, never written through a link; and the Slurm scripts, run by
//! bash, execute nothing a hostile path spells.

use crate::support;

use std::collections::BTreeMap;
use std::fs;
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::Command;
use support::{packs_with_labels, Project, CAR};

/// A small NSGA-II search on the linear model (H2 measures: no time simulation), a pack of
/// evaluations per generation or so.
fn search() -> String {
    support::h2_search("search", 8, 5)
}

fn pack_keys(cache: &Path) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for stem in packs_with_labels(cache).into_keys() {
        let v: serde_json::Value =
            serde_json::from_slice(&fs::read(cache.join(format!("{stem}.json"))).unwrap()).unwrap();
        let keys = v["entries"].as_array().unwrap().iter().map(|e| e["key"].as_str().unwrap().to_string());
        out.insert(stem, keys.collect());
    }
    out
}

#[test]
fn gc_after_a_flipped_byte_in_a_searchs_first_pack_removes_that_packs_entries_alone() {
    let p = Project::with(&[("search.yaml", &search())]);
    p.run_ok();
    let cache = p.path("cache");
    let packs = pack_keys(&cache);
    assert!(packs.len() >= 2, "want several packs: {packs:?}");
    // The first pack written: the first generation's, where the replay of the search begins.
    let first = packs
        .keys()
        .min_by_key(|stem| fs::metadata(cache.join(format!("{stem}.parquet"))).unwrap().modified().unwrap())
        .unwrap()
        .clone();
    let parquet = cache.join(format!("{first}.parquet"));
    let mut bytes = fs::read(&parquet).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x01;
    fs::write(&parquet, bytes).unwrap();

    let (code, out, err) = p.cli(&["cache", "gc"]);
    assert_eq!(code, 0, "{out}{err}");
    let after = pack_keys(&cache);
    let kept: std::collections::BTreeSet<&String> = after.values().flatten().collect();
    for (stem, keys) in packs.iter().filter(|(stem, _)| **stem != first) {
        for key in keys {
            assert!(kept.contains(key), "gc deleted {key} of the intact {stem}:\n{out}");
        }
    }
    // `removed KEY` or `removed KEY: corrupt (...)`, then the count.
    let removed: Vec<&str> = out
        .lines()
        .filter_map(|l| l.strip_prefix("removed "))
        .map(|l| l.split(':').next().unwrap())
        .collect();
    for key in removed.iter().filter(|l| !l.ends_with("entries")) {
        assert!(packs[&first].iter().any(|k| k == key), "removed {key}, not of the corrupt pack:\n{out}");
    }
    assert!(out.contains("kept every intact entry: the search of search stops"), "{out}");
    // A run recomputes the corrupt pack's entries alone, and gc then has nothing to remove.
    p.run_ok();
    let (code, out, _) = p.cli(&["cache", "gc"]);
    assert_eq!(code, 0);
    assert!(out.ends_with("removed 0 entries\n"), "{out}");
}

/// A file outside the project that a planted link points at, and must keep its bytes.
fn outside() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("precious");
    fs::write(&target, "keep").unwrap();
    (dir, target)
}

#[test]
fn snapshot_never_writes_through_a_link_at_its_temp_or_final_name() {
    let p = Project::with(&[("car.yaml", CAR)]);
    let reports = p.path("reports");
    fs::create_dir_all(&reports).unwrap();
    let (_keep, target) = outside();
    // The temp name the snapshot used to write to, and the final name.
    symlink(&target, reports.join("car.numbers.json.tmp")).unwrap();
    let (code, out, err) = p.cli(&["snapshot"]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(fs::read_to_string(&target).unwrap(), "keep", "written through the temp-name link");
    let final_name = reports.join("car.numbers.json");
    assert!(fs::symlink_metadata(&final_name).unwrap().is_file());

    fs::remove_file(&final_name).unwrap();
    symlink(&target, &final_name).unwrap();
    let (code, out, err) = p.cli(&["snapshot"]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(fs::read_to_string(&target).unwrap(), "keep", "written through the final-name link");
    assert!(fs::symlink_metadata(&final_name).unwrap().is_file(), "the link is replaced by the snapshot");
    assert!(
        snapshot_files_only(&reports),
        "temp files left: {:?}",
        fs::read_dir(&reports).unwrap().collect::<Vec<_>>()
    );
}

fn snapshot_files_only(reports: &Path) -> bool {
    fs::read_dir(reports).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains(".tmp-"))
}

#[test]
fn results_output_never_writes_through_a_link() {
    let p = Project::with(&[("car.yaml", CAR)]);
    p.run_ok();
    let (_keep, target) = outside();
    for (format, name) in [("csv", "out.csv"), ("json", "out.json"), ("parquet", "out.parquet")] {
        let out_path = p.path(name);
        symlink(&target, &out_path).unwrap();
        let (code, out, err) =
            p.cli(&["results", "car", "--format", format, "--output", out_path.to_str().unwrap()]);
        assert_eq!(code, 0, "{format}: {out}{err}");
        assert_eq!(fs::read_to_string(&target).unwrap(), "keep", "{format}: written through the link");
        assert!(fs::symlink_metadata(&out_path).unwrap().is_file(), "{format}");
        // A long series, streamed a chunk at a time, the same way.
        let series = p.path(&format!("series-{name}"));
        symlink(&target, &series).unwrap();
        let (code, out, err) = p.cli(&[
            "results",
            "car",
            "--series",
            "Without inerter",
            "--format",
            format,
            "--output",
            series.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{format} series: {out}{err}");
        assert_eq!(fs::read_to_string(&target).unwrap(), "keep", "{format} series: written through the link");
        assert!(fs::symlink_metadata(&series).unwrap().is_file(), "{format} series");
    }
}

/// A directory name that, pasted unquoted into a script, runs `touch PWNED` (a newline, then
/// a command substitution), and also holds a `%` (a Slurm filename pattern) and a quote.
const HOSTILE: &str = "it's 100% a\n$(touch PWNED)\n`touch PWNED`";

/// Runs a generated script with bash as an array task would, in `cwd`; its exit code.
fn bash(script: &Path, cwd: &Path) -> i32 {
    let out =
        Command::new("bash").arg(script).env("SLURM_ARRAY_TASK_ID", "1").current_dir(cwd).output().unwrap();
    if !out.status.success() {
        eprintln!("{}: {}", script.display(), String::from_utf8_lossy(&out.stderr));
    }
    out.status.code().unwrap_or(-1)
}

#[test]
fn slurm_scripts_run_by_bash_execute_nothing_a_hostile_path_spells() {
    let p = Project::with(&[("car.yaml", CAR)]);
    let cwd = tempfile::tempdir().unwrap();

    // A hostile project folder (specs, reports) with a plain cache: the scripts are written,
    // and run as written they compute and report, executing nothing of the name.
    let hostile = p.path(HOSTILE);
    fs::create_dir_all(hostile.join("experiments/presets")).unwrap();
    for file in ["car.yaml", "presets/flywheels.yaml", "presets/vehicles.yaml"] {
        fs::copy(p.path(&format!("experiments/{file}")), hostile.join(format!("experiments/{file}")))
            .unwrap();
    }
    let cache = p.path("plain-cache");
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["slurm", "--jobs", "1", "--root"])
        .arg(&hostile)
        .arg("--cache-dir")
        .arg(&cache)
        .current_dir(cwd.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let dir = fs::read_dir(cache.join("slurm")).unwrap().next().unwrap().unwrap().path();
    assert_eq!(bash(&dir.join("array.sh"), cwd.path()), 0);
    assert_eq!(bash(&dir.join("report.sh"), cwd.path()), 0);
    assert!(!cwd.path().join("PWNED").exists(), "a script ran a command from the path");
    assert!(
        hostile.join("reports/car.md").is_file(),
        "the paths arrived whole: the report is where the name says"
    );

    // A hostile cache folder, which the `#SBATCH --output` line names: no quoting survives
    // sbatch's reading of it, so it is refused (exit 2), and nothing is written.
    let bad_cache = p.path(&format!("cache {HOSTILE}"));
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["slurm", "--jobs", "1", "--root"])
        .arg(p.root())
        .arg("--cache-dir")
        .arg(&bad_cache)
        .current_dir(cwd.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.success() {
        // Had it been written, running it must still execute nothing.
        let dir = fs::read_dir(bad_cache.join("slurm")).unwrap().next().unwrap().unwrap().path();
        bash(&dir.join("array.sh"), cwd.path());
        assert!(!cwd.path().join("PWNED").exists(), "the #SBATCH line's path ran a command");
    }
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("#SBATCH") && err.lines().count() == 1, "{err}");
    assert!(!bad_cache.exists(), "written before refusing");

    // A `%` alone is written: doubled, which Slurm reads as one `%` (not a job-id pattern).
    let percent = p.path("cache-100%");
    let out = Command::new(env!("CARGO_BIN_EXE_inerterlab"))
        .args(["slurm", "--jobs", "1", "--root"])
        .arg(p.root())
        .arg("--cache-dir")
        .arg(&percent)
        .current_dir(cwd.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let dir = fs::read_dir(percent.join("slurm")).unwrap().next().unwrap().unwrap().path();
    let array = fs::read_to_string(dir.join("array.sh")).unwrap();
    let line = array.lines().find(|l| l.starts_with("#SBATCH --output=")).unwrap();
    assert!(line.contains("/cache-100%%/") && line.ends_with("/logs/%A_%a.out"), "{line}");
}
