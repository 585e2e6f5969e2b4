//! More low-severity defects of issue 27 (item 21), each mended as a class, through the real
//! binary:
//! - `cache verify` counts what it cannot read: a pack whose index is broken is reported, its
//!   entries (as far as the index still names them) counted corrupt, never skipped;
//! - something not a regular file (a directory) at an entry's name is a corrupt entry: set
//!   aside alone, the entry recomputed, the run succeeds;
//! - `results` on a corrupt entry says so, naming it and how to recover, not "not cached";
//! - `plan` is linear in a strut's named elements (it was quadratic: names and paths checked
//!   against lists);
//! - a measured road's file enters the cache key by its contents only (moving it reruns
//!   nothing), and the report reads the profile the simulation ran on, from any working
//!   directory;
//! - `results --output` replaces only a regular file or a link (a FIFO became a file, and
//!   `/dev/full` a regular file, as root);
//! - `slurm --jobs` takes at most what Slurm can submit as one array (it wrote
//!   `--array=1-18446744073709551615`);
//! - `cache gc` counts every entry it removes: those a broken pack held (it said "removed 1
//!   entries" for a pack of 12) and kept ones that no longer read;
//! - the crest factor of a signal that is zero throughout (0/0) is shown as missing in
//!   `simulate`, `results` and the report, not as 0 (no defined crest factor is below 1);
//! - `results --all` of a study that is not an optimisation says what `--all` is for (it said
//!   the study "has no series `all evaluations`").

use crate::support;

use std::fs;
use std::os::unix::fs::FileTypeExt as _;
use std::path::Path;
use std::process::Command;
use std::time::Duration;
use support::Project;

const LIMIT: Duration = Duration::from_secs(60);

fn cache_files(p: &Project, suffix: &str) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(p.path("cache"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(suffix))
        .collect();
    names.sort();
    names
}

/// Changes one digit of one key in the first pack's index: it still parses, but no longer
/// hashes to its name. Returns the index's file name, its text before, and the changed key.
fn break_a_pack_index(p: &Project) -> (String, String, String) {
    let index = cache_files(p, ".json").into_iter().find(|n| n.starts_with("pack-")).unwrap();
    let path = p.path("cache").join(&index);
    let text = fs::read_to_string(&path).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let key = doc["entries"][0]["key"].as_str().unwrap().to_string();
    let flipped = format!("{}{}", if key.starts_with('0') { '1' } else { '0' }, &key[1..]);
    fs::write(&path, text.replace(&key, &flipped)).unwrap();
    (index, text, flipped)
}

#[test]
fn cache_verify_counts_the_entries_of_a_pack_whose_index_is_broken() {
    let p = Project::with(&[("points.yaml", &support::points(2100))]);
    p.run_ok();
    let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!((code, out.as_str()), (0, "12 entries, 0 corrupt\n"));
    let (index, text, flipped) = break_a_pack_index(&p);
    let path = p.path("cache").join(&index);
    let (code, out, err) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains(&format!("corrupt {}", index.trim_end_matches(".json"))), "{out}");
    assert!(out.ends_with("12 entries, 12 corrupt, 1 pack with a broken index\n"), "{out}");
    assert!(out.contains(&format!("corrupt {flipped}: ")), "{out}");
    // Cut short: not even JSON, its entries unknown, the pack itself still counted.
    fs::write(&path, &text[..text.len() / 2]).unwrap();
    let (code, out, err) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("its entries cannot be listed"), "{out}");
    assert!(out.ends_with("0 entries, 1 corrupt, 1 pack with a broken index\n"), "{out}");
    // A run recomputes the entries. A pack is named by its contents, so when the 12 come back
    // in the same order the new pack is the old one rewritten whole (repaired); otherwise it is
    // another pack and gc removes the broken one, and only it (gc keeps what is younger than
    // a second before it began, hence the waits).
    std::thread::sleep(Duration::from_millis(1100));
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.ends_with("computed 12, reused 0\n"), "{out}");
    let (code, before_gc, _) = p.cli_within(&["cache", "verify"], LIMIT);
    let repaired = code == 0;
    assert!(repaired || before_gc.ends_with("1 pack with a broken index\n"), "{before_gc}");
    std::thread::sleep(Duration::from_millis(1100));
    let (code, out, err) = p.cli_within(&["cache", "gc"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    if repaired {
        assert_eq!(out.lines().last(), Some("removed 0 entries"), "{out}");
    } else {
        let removed = format!(
            "removed {}: its index is broken; its entries cannot be listed",
            index.trim_end_matches(".json")
        );
        assert_eq!(out.lines().next(), Some(&*removed), "{out}");
        assert_eq!(
            out.lines().last(),
            Some("removed 0 entries, and 1 pack whose entries cannot be listed"),
            "{out}"
        );
    }
    let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!((code, out.as_str()), (0, "12 entries, 0 corrupt\n"));
    let (_, out, _) = p.cli_within(&["run"], LIMIT);
    assert!(out.ends_with("computed 0, reused 12\n"), "{out}");
}

#[test]
fn gc_counts_every_entry_a_broken_pack_held() {
    // A pack's index whose key no longer hashes to its name: its 12 entries are corrupt, and
    // gc removes the pack whole. It said "removed 1 entries" (the pack), not the 12.
    let p = Project::with(&[("points.yaml", &support::points(2100))]);
    p.run_ok();
    let (index, _, _) = break_a_pack_index(&p);
    std::thread::sleep(Duration::from_millis(1100));
    let (code, out, err) = p.cli_within(&["cache", "gc"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let pack = index.trim_end_matches(".json");
    assert!(out.contains(&format!("removed {pack}: its index is broken; it named 12 entries\n")), "{out}");
    assert_eq!(out.lines().last(), Some("removed 12 entries"), "{out}");
    let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!((code, out.as_str()), (0, "0 entries, 0 corrupt\n"));
}

#[test]
fn results_all_of_a_study_that_is_not_an_optimisation_says_what_all_is_for() {
    let p = Project::with(&[("car.yaml", support::CAR)]);
    p.run_ok();
    let (code, out, err) = p.cli_within(&["results", "car", "--all"], LIMIT);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains(
            "--all: study `car` is a quarter-car study; only an optimisation keeps every evaluation"
        ),
        "{err}"
    );
}

#[test]
fn the_crest_factor_of_a_signal_that_never_moves_is_missing_not_zero() {
    // Measured over the second before the tyre reaches the bump: the body does not move.
    let road = "{ speed: 10, bump: { height: 0.05, length: 2, start: 2 } }";
    let p = Project::with(&[(
        "still.yaml",
        &format!(
            "name: still\nstudy: quarter-car\nvehicle: table3\nroad: {road}\nduration: 3\nsample_rate: 200\n\
             metrics: {{ window: [0, 1] }}\nconfigurations:\n  Without inerter: {{ inerter: none }}\n"
        ),
    )]);
    let (code, out, err) =
        p.oneshot_within(&["simulate", "--road", road, "--duration", "3", "--window", "0:1"], LIMIT);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let body = &json["metrics"]["body_acceleration"];
    assert_eq!(body["weighted_rms"].as_f64(), Some(0.0), "{out}");
    assert!(body["crest_factor"].is_null(), "{out}");
    p.run_ok();
    let (code, out, err) = p.cli_within(&["results", "still", "--format", "json"], LIMIT);
    assert_eq!(code, 0, "{err}");
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(rows[0]["body_acceleration.crest_factor"].is_null(), "{out}");
    assert_eq!(rows[0]["body_acceleration.vdv"].as_f64(), Some(0.0), "{out}");
    let report = fs::read_to_string(p.path("reports").join("still.md")).unwrap();
    assert!(report.contains("so its peak over its RMS is not defined"), "{report}");
    // And with a window over the bump, a number (at least 1) again.
    let (_, out, _) =
        p.oneshot_within(&["simulate", "--road", road, "--duration", "3", "--window", "1:3"], LIMIT);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(json["metrics"]["body_acceleration"]["crest_factor"].as_f64().unwrap() >= 1.0, "{out}");
}

/// A loose (series) entry of `support::CAR` by its label.
fn loose_key(p: &Project, label: &str) -> String {
    support::keys_by_label(&p.path("cache")).remove(label).unwrap()
}

#[test]
fn a_directory_at_an_entrys_name_is_a_corrupt_entry_set_aside_alone() {
    let p = Project::with(&[("car.yaml", support::CAR)]);
    p.run_ok();
    let key = loose_key(&p, "Passive inerter");
    let reports = support::tree(&p.path("reports"));
    let cache = p.path("cache");
    for name in [format!("{key}.parquet"), format!("{key}.json")] {
        let at = cache.join(&name);
        fs::remove_file(&at).unwrap();
        fs::create_dir(&at).unwrap();
        fs::write(at.join("keep.txt"), "not the cache's").unwrap();
        let (code, out, err) = p.cli_within(&["cache", "verify"], LIMIT);
        assert_eq!(code, 1, "{out}{err}");
        assert!(out.contains(&format!("corrupt {key}: ")) && out.contains("not a regular file"), "{out}");
        let (code, out, err) = p.cli_within(&["run"], LIMIT);
        assert_eq!(code, 0, "{name}: {out}{err}");
        assert!(err.contains(&format!("cache entry {key} was corrupt")), "{err}");
        assert!(out.ends_with("computed 1, reused 2\n"), "{out}");
        assert_eq!(support::tree(&p.path("reports")), reports, "{name}");
        // Its contents kept, beside the entry, under a name that is no entry's.
        let aside: Vec<String> = cache_files(&p, "")
            .into_iter()
            .filter(|n| n.starts_with(&name) && n.contains("set-aside"))
            .collect();
        assert_eq!(aside.len(), 1, "{aside:?}");
        assert_eq!(fs::read_to_string(cache.join(&aside[0]).join("keep.txt")).unwrap(), "not the cache's");
        fs::remove_dir_all(cache.join(&aside[0])).unwrap();
        let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
        assert_eq!((code, out.as_str()), (0, "3 entries, 0 corrupt\n"));
    }
    // One at the name of an entry no spec references: gc sets it aside, the rest kept.
    let stray = cache.join(format!("{}.parquet", "ab".repeat(32)));
    fs::create_dir(&stray).unwrap();
    fs::write(stray.join("keep.txt"), "not the cache's").unwrap();
    std::thread::sleep(Duration::from_millis(1100));
    let (code, out, err) = p.cli_within(&["cache", "gc"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert!(!stray.exists() && out.contains(&format!("removed {}", "ab".repeat(32))), "{out}");
    let aside = cache_files(&p, "").into_iter().find(|n| n.contains("set-aside")).unwrap();
    assert_eq!(fs::read_to_string(cache.join(aside).join("keep.txt")).unwrap(), "not the cache's");
    let (_, out, _) = p.cli_within(&["run"], LIMIT);
    assert!(out.ends_with("computed 0, reused 3\n"), "{out}");
}

#[test]
fn results_on_a_corrupt_entry_names_it_and_how_to_recover() {
    let p = Project::with(&[("car.yaml", support::CAR), ("points.yaml", &support::points(2100))]);
    p.run_ok();
    let key = loose_key(&p, "Passive inerter");
    let frame = p.path("cache").join(format!("{key}.parquet"));
    let bytes = fs::read(&frame).unwrap();
    fs::write(&frame, &bytes[..bytes.len() / 2]).unwrap();
    let (code, out, err) = p.cli_within(&["results", "car"], LIMIT);
    assert_ne!(code, 0, "{out}{err}");
    assert!(!err.contains("not cached"), "{err}");
    assert!(err.contains("corrupt") && err.contains("Passive inerter") && err.contains(&key[..12]), "{err}");
    assert!(err.contains("inerterlab run"), "{err}");
    // A packed entry too: the pack cut short.
    let pack = cache_files(&p, ".parquet").into_iter().find(|n| n.starts_with("pack-")).unwrap();
    let path = p.path("cache").join(pack);
    let bytes = fs::read(&path).unwrap();
    fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let (code, out, err) = p.cli_within(&["results", "points"], LIMIT);
    assert_ne!(code, 0, "{out}{err}");
    assert!(
        !err.contains("not cached") && err.contains("12 of the 12 entries of `points` are corrupt"),
        "{err}"
    );
    // `run` recomputes them, and `results` reads them again.
    p.run_ok();
    for study in ["car", "points"] {
        let (code, out, err) = p.cli_within(&["results", study], LIMIT);
        assert_eq!(code, 0, "{study}: {out}{err}");
    }
}

#[test]
fn plan_is_not_quadratic_in_a_struts_named_elements() {
    // 30,000 named dampers beside the spring: no states of their own. `plan` took about 12 s
    // for them in a debug build (names and paths each checked against a list of the others,
    // and every node's list position against its siblings'), 0.5 s now: 6 s is far from both.
    let n = 30_000;
    let mut strut = String::from("{ spring: 22000 }, { damper: 1500 }");
    for i in 0..n {
        strut.push_str(&format!(", {{ damper: 0.001, name: d{i} }}"));
    }
    let spec = format!(
        "name: wide\nstudy: frequency-response\nvehicle: table3\nfrequency: {{ from: 1, to: 2, points: 2 }}\n\
         configurations:\n  X:\n    strut: {{ parallel: [ {strut} ] }}\n"
    );
    let p = Project::with(&[("wide.yaml", &spec)]);
    let (code, out, err) = p.cli_within(&["plan"], Duration::from_secs(6));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.ends_with("1 tasks: 0 cached, 1 to compute\n"), "{out}");
    // A name used twice is still refused, at the second use.
    let twice =
        "{ spring: 22000 }, { damper: 1500, name: c }, { damper: 1, name: d }, { damper: 2, name: c }";
    p.write("wide.yaml", &spec.replace(&strut, twice));
    let (code, _, err) = p.cli_within(&["plan"], LIMIT);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("wide.yaml:7:") && err.contains("the name `c` is already used in this strut"),
        "{err}"
    );
}

const PROFILE: &str = "distance,height\n0,0\n5,0.01\n10,-0.01\n20,0\n";

/// The binary with `--root` of `p`, run in `cwd`: (exit code, stdout, stderr).
fn cli_in(p: &Project, cwd: &Path, args: &[&str]) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_inerterlab"));
    cmd.args(args).arg("--root").arg(p.root()).current_dir(cwd);
    let out = cmd.output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

/// A project of `support::measured_road` on roads/a.csv, run from its root.
fn measured_and_run() -> Project {
    let p = Project::with(&[("measured.yaml", &support::measured_road("roads/a.csv"))]);
    fs::create_dir_all(p.path("roads")).unwrap();
    fs::write(p.path("roads/a.csv"), PROFILE).unwrap();
    let (code, out, err) = cli_in(&p, p.root(), &["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.ends_with("computed 2, reused 0\n"), "{out}");
    p
}

#[test]
fn a_road_profile_is_keyed_by_its_contents_not_its_path() {
    let p = measured_and_run();
    // Moved and renamed: the same road, nothing to recompute.
    fs::create_dir_all(p.path("roads/measured")).unwrap();
    fs::rename(p.path("roads/a.csv"), p.path("roads/measured/b.csv")).unwrap();
    p.write("measured.yaml", &support::measured_road("roads/measured/b.csv"));
    let (code, out, err) = cli_in(&p, p.root(), &["plan"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.ends_with("2 tasks: 2 cached, 0 to compute\n"), "{out}");
    // Its contents changed: every task on it reruns.
    fs::write(p.path("roads/measured/b.csv"), PROFILE.replace("0.01", "0.02")).unwrap();
    let (code, out, err) = cli_in(&p, p.root(), &["plan"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.ends_with("2 tasks: 0 cached, 2 to compute\n"), "{out}");
}

#[test]
fn the_report_draws_the_profile_the_simulation_ran_on_from_any_working_directory() {
    let p = measured_and_run();
    let reports = support::tree(&p.path("reports"));
    // Elsewhere, with no roads/ at all, and with another roads/a.csv: the same report.
    let elsewhere = tempfile::tempdir().unwrap();
    let (code, out, err) = cli_in(&p, elsewhere.path(), &["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(support::differences(&support::tree(&p.path("reports")), &reports), Vec::<String>::new());
    fs::create_dir_all(elsewhere.path().join("roads")).unwrap();
    fs::write(elsewhere.path().join("roads/a.csv"), PROFILE.replace("0.01", "0.5")).unwrap();
    fs::remove_dir_all(p.path("reports")).unwrap();
    let (code, out, err) = cli_in(&p, elsewhere.path(), &["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(support::differences(&support::tree(&p.path("reports")), &reports), Vec::<String>::new());
}

#[test]
fn slurm_jobs_are_at_most_what_one_array_can_hold() {
    let p = Project::with(&support::SPECS);
    for jobs in ["4000001", "4294967296", "18446744073709551615"] {
        let (code, _, err) = p.cli_within(&["slurm", "--jobs", jobs], LIMIT);
        assert_eq!(code, 2, "--jobs {jobs}: {err}");
        assert!(err.contains("--jobs must be at most 4000000"), "--jobs {jobs}: {err}");
    }
    assert!(!p.path("cache/slurm").exists(), "a refused --jobs wrote scripts");
    let (code, _, err) = p.cli_within(&["slurm", "--jobs", "4000000"], LIMIT);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn results_output_replaces_only_a_file_never_a_fifo_or_a_directory() {
    let p = Project::with(&support::SPECS);
    p.run_ok();
    let fifo = p.path("out.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    fs::create_dir(p.path("out.dir")).unwrap();
    for target in ["out.fifo", "out.dir"] {
        let path = p.path(target);
        let (code, _, err) = p.cli_within(&["results", "car", "--output", path.to_str().unwrap()], LIMIT);
        assert_eq!(code, 2, "{target}: {err}");
        assert!(err.contains("not a regular file"), "{target}: {err}");
    }
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
    assert!(p.path("out.dir").is_dir());
    let file = p.path("out.csv");
    fs::write(&file, "old").unwrap();
    let (code, _, err) = p.cli_within(&["results", "car", "--output", file.to_str().unwrap()], LIMIT);
    assert_eq!(code, 0, "{err}");
    assert!(fs::read_to_string(&file).unwrap().starts_with("study,"));
}

/// A newcomer's read of the README (stop 37): `check` on a report that has no snapshot yet says
/// so, not "numbers moved"; `results --series` with a label the study has not names the labels
/// it has (it pointed at `plan`, which lists other tasks too); a memory refusal with nothing left
/// to compute names what holds the memory, not an empty "  / :".
#[test]
fn check_series_and_memory_refusals_say_what_they_mean() {
    let p = Project::new();
    let (code, out, err) = p.cli(&["snapshot"]);
    assert_eq!(code, 0, "{out}{err}");
    p.write("mine.yaml", &support::CAR.replace("name: car", "name: mine"));
    let (code, out, err) = p.cli(&["check"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("no snapshot"), "{out}");
    assert!(!out.contains("numbers moved"), "{out}");
    // A label that is no series of the study is answered with the study's own labels.
    let (code, _, err) = p.cli(&["results", "car", "--series", "Passive what-if"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("its series: `Without inerter`, `Passive inerter`, `Variable inerter`"), "{err}");
    let (code, out, err) = p.cli(&["run", "--memory", "1K"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("the run: this run needs about") && !err.contains(" / :"), "{err}");
}
