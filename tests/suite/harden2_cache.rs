//! Cache entries that are not the one asked for (swapped, copied, re-keyed, symlinked), a
//! forged Parquet footer, non-finite results, and a file where cache/ should be: through the
//! real binary on a temp project.

use crate::support;

use std::fs;
use std::os::unix::fs::symlink;
use std::path::Path;
use std::time::Duration;
use support::{keys_by_label, tree, Project, SWEEP};

const LIMIT: Duration = Duration::from_secs(120);

fn entry(cache: &Path, key: &str, ext: &str) -> std::path::PathBuf {
    cache.join(format!("{key}.{ext}"))
}

/// A project of the two-material sweep after a first run, and its PLA and Steel keys.
fn swept() -> (Project, String, String) {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    p.run_ok();
    let keys = keys_by_label(&p.path("cache"));
    let (pla, steel) = (keys["PLA"].clone(), keys["Steel"].clone());
    (p, pla, steel)
}

/// `cache verify` must name `key` as corrupt with a reason containing `why`; then `run` must
/// recompute it and render the same reports as before the tampering.
fn tampered_entry_is_caught(
    p: &Project,
    key: &str,
    why: &str,
    reports: &std::collections::BTreeMap<String, Vec<u8>>,
) {
    let (code, out, err) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 1, "verify trusted a tampered entry:\n{out}{err}");
    let line =
        out.lines().find(|l| l.starts_with(&format!("corrupt {key}"))).unwrap_or_else(|| panic!("{out}"));
    assert!(line.contains(why), "`{why}` not in {line}");
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.contains(&format!("cache entry {key} was corrupt")), "{err}");
    assert!(out.ends_with("computed 1, reused 1\n"), "{out}");
    assert_eq!(&tree(&p.path("reports")), reports, "reports after recomputing differ");
    assert_eq!(p.cli_within(&["cache", "verify"], LIMIT).0, 0);
}

#[test]
fn swapped_copied_rekeyed_and_symlinked_entries_are_corrupt_and_recomputed() {
    let (p, pla, steel) = swept();
    let cache = p.path("cache");
    let reports = tree(&p.path("reports"));
    let originals: Vec<(String, Vec<u8>)> = [&pla, &steel]
        .iter()
        .flat_map(|k| {
            ["json", "parquet"].map(|e| (format!("{k}.{e}"), fs::read(entry(&cache, k, e)).unwrap()))
        })
        .collect();

    // 1. PLA's files copied over Steel's: its sidecar names PLA's key.
    for ext in ["json", "parquet"] {
        fs::copy(entry(&cache, &pla, ext), entry(&cache, &steel, ext)).unwrap();
    }
    tampered_entry_is_caught(&p, &steel, "sidecar was written for key", &reports);

    // 2. The copy's sidecar re-keyed to Steel: its inputs still hash to PLA's key.
    for ext in ["json", "parquet"] {
        fs::copy(entry(&cache, &pla, ext), entry(&cache, &steel, ext)).unwrap();
    }
    let text = fs::read_to_string(entry(&cache, &steel, "json")).unwrap().replace(&pla, &steel);
    fs::write(entry(&cache, &steel, "json"), text).unwrap();
    tampered_entry_is_caught(&p, &steel, "hash to", &reports);

    // 3. Steel's files as symlinks to PLA's: links in cache/ are not followed.
    for ext in ["json", "parquet"] {
        fs::remove_file(entry(&cache, &steel, ext)).unwrap();
        symlink(entry(&cache, &pla, ext), entry(&cache, &steel, ext)).unwrap();
    }
    tampered_entry_is_caught(&p, &steel, "symbolic link", &reports);

    // 4. Only the Parquet files swapped, sidecars in place: the checksum catches both.
    let (a, b) = (entry(&cache, &pla, "parquet"), entry(&cache, &steel, "parquet"));
    let swap = cache.join("swap");
    fs::rename(&a, &swap).unwrap();
    fs::rename(&b, &a).unwrap();
    fs::rename(&swap, &b).unwrap();
    let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 1);
    assert_eq!(out.lines().last(), Some("2 entries, 2 corrupt"), "{out}");
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.ends_with("computed 2, reused 0\n"), "{out}");
    assert_eq!(tree(&p.path("reports")), reports);
    for (name, bytes) in originals {
        assert_eq!(fs::read(cache.join(&name)).unwrap(), bytes, "{name} recomputed to other bytes");
    }
}

/// A Parquet file of 2 million rows (zstd: a few KB) where a 31-row entry belongs, with the
/// sidecar left alone and then forged to match: refused from the footer, never decoded.
#[test]
fn a_forged_parquet_is_refused_from_its_footer() {
    use polars::prelude::*;
    let (p, pla, _) = swept();
    let cache = p.path("cache");
    let rows = 2_000_000;
    let columns = ["omega", "slider_position", "moment_of_inertia", "inertance"]
        .map(|name| Column::new(name.into(), vec![0.0f64; rows]));
    let mut frame = DataFrame::new(rows, columns.to_vec()).unwrap();
    let mut file = fs::File::create(entry(&cache, &pla, "parquet")).unwrap();
    ParquetWriter::new(&mut file)
        .with_compression(ParquetCompression::Zstd(None))
        .finish(&mut frame)
        .unwrap();
    drop(file);
    assert!(fs::metadata(entry(&cache, &pla, "parquet")).unwrap().len() < 1_000_000);
    let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("footer says 2000000 rows, its sidecar 31"), "{out}");

    // Sidecar forged to agree: `run` knows a 31-speed sweep has 31 rows; verify sees a
    // compressed file the cache never writes.
    let sidecar = entry(&cache, &pla, "json");
    let text = fs::read_to_string(&sidecar).unwrap().replace("\"rows\": 31", "\"rows\": 2000000");
    fs::write(&sidecar, text).unwrap();
    let (code, out, _) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("compressed"), "{out}");
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.contains("sidecar records 2000000 rows"), "{err}");
}

#[test]
fn a_non_finite_result_is_a_located_error_and_never_stored() {
    let p = Project::with(&[(
        "huge.yaml",
        "name: huge
study: inertance-sweep
flywheel: table2
vary:
  density: { Ordinary: 1240, Absurd: 1e308 }
omega: { from: 0, to: 100, step: 50 }
",
    )]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 1, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in ["huge / Absurd", "non-finite", "flywheel.density=1e308"] {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    let keys = keys_by_label(&p.path("cache"));
    assert!(!keys.contains_key("Absurd"), "a non-finite result was stored");
    assert!(tree(&p.path("reports")).is_empty());

    let (code, out, err) = p.oneshot_within(
        &["inertance", "--flywheel", "table2", "--set", "density=1e308", "--omega", "0,50"],
        LIMIT,
    );
    assert_eq!(code, 2, "{out}{err}");
    assert!(out.is_empty() && !out.contains("null"), "{out}");
    assert!(err.starts_with("error: ") && err.contains("not finite"), "{err}");
}

#[test]
fn a_file_where_the_cache_should_be_is_an_error() {
    let p = Project::with(&[("sweep.yaml", SWEEP)]);
    fs::write(p.path("cache"), "not a directory").unwrap();
    for args in [&["cache", "ls"][..], &["cache", "verify"], &["plan"]] {
        let (code, out, err) = p.cli_within(args, LIMIT);
        assert_eq!(code, 1, "{args:?}: {out}{err}");
        assert!(err.contains("not a directory"), "{args:?}: {err}");
    }
}
