//! Reports as cached products: whether a report rendered by an earlier `run` is still what this
//! run would render, so that a run with nothing to do neither replays its searches, nor reads
//! its results back, nor rewrites a file (cargo's fingerprints, applied to reports).
//!
//! A report's key is the full description of what it is made from:
//! - the tool itself (the running binary's path, size, modification and change times: a rebuilt
//!   binary, with any formula or layout change, is a new tool);
//! - the templates (every file of the project's `templates/`, or the built-in copies, which are
//!   part of the binary);
//! - the presets (every file of `experiments/presets/`, which specs may name);
//! - each of its studies: name, spec file and the blake3 of the spec's bytes and of every file
//!   the spec reads (a road profile: `spec::Doc::inputs_hash`).
//!
//! Results are a deterministic function of these (the cache's keys are derived from the specs),
//! provided the cache still holds them. So the record also keeps the cache directory's listing
//! (name, size, inode, modification and change time of each file): if any recorded file is gone
//! or changed (`cache gc`, a deleted or rewritten entry), no report is taken as fresh and the
//! run does its whole work. A change time cannot be set back by a user, so an edited file is
//! always seen. Files added since are fine: they belong to other studies.
//!
//! A report is fresh when its key equals the recorded one and each of its files in `reports/`
//! is the regular file that was written (same size, inode and times). The record lives in
//! `cache/index/.rendered-<reports dir>.json`, beside the studies' own indexes: one per reports
//! directory, so that `check` (which renders into a scratch directory) or a run with
//! `--reports-dir` never takes the place of the project's own reports' record.

use crate::study::Study;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::os::unix::fs::MetadataExt as _;
use std::path::{Path, PathBuf};

/// Bumped when the record's layout or the key's recipe changes (an old record is then ignored).
const RECORD_FORMAT: u64 = 1;

/// The record file of the reports rendered into `reports_dir`, under the cache directory: its
/// name holds the blake3 of the directory's absolute path, and starts with a dot, so it can
/// never be a study's index (`index/<slug>.json`).
fn record_path(cache_dir: &Path, reports_dir: &Path) -> PathBuf {
    let dir = std::path::absolute(reports_dir).unwrap_or_else(|_| reports_dir.to_path_buf());
    let tag = blake3::hash(dir.as_os_str().as_encoded_bytes()).to_hex();
    cache_dir.join("index").join(format!(".rendered-{}.json", &tag[..16]))
}

/// Drops the record of `reports_dir` (a scratch directory deleted after use, as `check`'s).
pub fn forget(cache_dir: &Path, reports_dir: &Path) {
    let _ = fs::remove_file(record_path(cache_dir, reports_dir));
}

/// What a file looked like when it was last written or checked.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stamp {
    pub len: u64,
    pub inode: u64,
    pub modified_ns: i128,
    pub changed_ns: i128,
}

impl Stamp {
    /// The stamp of a regular file (not followed through a link), or `None`.
    pub fn of(path: &Path) -> Option<Stamp> {
        let m = fs::symlink_metadata(path).ok()?;
        if !m.file_type().is_file() {
            return None;
        }
        Some(Stamp {
            len: m.len(),
            inode: m.ino(),
            modified_ns: i128::from(m.mtime()) * 1_000_000_000 + i128::from(m.mtime_nsec()),
            changed_ns: i128::from(m.ctime()) * 1_000_000_000 + i128::from(m.ctime_nsec()),
        })
    }
}

/// One rendered report: its key, its files (relative to `reports/`) and how many tasks its
/// studies had (what `run` counts as reused when it leaves the report alone).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rendered {
    pub key: String,
    pub files: BTreeMap<String, Stamp>,
    pub tasks: usize,
}

/// The record of the last run's reports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub format: u64,
    /// The cache directory's files when the record was written (name -> stamp).
    pub cache: BTreeMap<String, Stamp>,
    pub reports: BTreeMap<String, Rendered>,
    /// The distinct tasks of the run that wrote the record (what a run that finds every report
    /// fresh prints as reused: tasks shared between reports are counted once).
    pub tasks: usize,
}

impl Record {
    /// The record of `reports_dir` under `cache_dir`, or an empty one (none yet, unreadable,
    /// another format).
    pub fn read(cache_dir: &Path, reports_dir: &Path) -> Record {
        let path = record_path(cache_dir, reports_dir);
        crate::safe_fs::read_capped(&path, crate::safe_fs::Links::Refuse, 64 << 20)
            .ok()
            .and_then(|bytes| serde_json::from_slice::<Record>(&bytes).ok())
            .filter(|r| r.format == RECORD_FORMAT)
            .unwrap_or_default()
    }

    /// Whether every cache file the record lists is still there, unchanged.
    pub fn cache_intact(&self, cache_dir: &Path) -> bool {
        let now = cache_listing(cache_dir);
        self.cache.iter().all(|(name, stamp)| now.get(name) == Some(stamp))
    }

    /// The reports of `keys` (report -> key) that are fresh: same key, files untouched, and the
    /// cache intact. Empty when the cache is not.
    pub fn fresh(
        &self,
        keys: &BTreeMap<String, String>,
        cache_dir: &Path,
        reports_dir: &Path,
    ) -> BTreeSet<String> {
        if self.reports.is_empty() || !self.cache_intact(cache_dir) {
            return BTreeSet::new();
        }
        keys.iter()
            .filter(|(report, key)| {
                self.reports.get(*report).is_some_and(|r| {
                    &r.key == *key
                        && r.files
                            .iter()
                            .all(|(file, stamp)| Stamp::of(&reports_dir.join(file)).as_ref() == Some(stamp))
                })
            })
            .map(|(report, _)| report.clone())
            .collect()
    }

    /// Writes the record (unsynced: losing it costs one full run, never a wrong report).
    pub fn write(mut self, cache_dir: &Path, reports_dir: &Path) -> std::io::Result<()> {
        self.format = RECORD_FORMAT;
        self.cache = cache_listing(cache_dir);
        let text = serde_json::to_vec(&self).map_err(std::io::Error::other)?;
        let path = record_path(cache_dir, reports_dir);
        let dir = path.parent().unwrap_or(cache_dir);
        crate::safe_fs::real_dir(dir)?;
        if crate::safe_fs::read_capped(&path, crate::safe_fs::Links::Refuse, 64 << 20)
            .is_ok_and(|old| old == text)
        {
            return Ok(());
        }
        let tmp = crate::safe_fs::temp_name(dir, ".rendered.json");
        crate::safe_fs::create_new_unsynced(&tmp, &text)?;
        fs::rename(&tmp, &path).inspect_err(|_| {
            let _ = fs::remove_file(&tmp);
        })
    }
}

/// The stamps of a report's files as they are now (those that exist).
pub fn stamps(reports_dir: &Path, files: &[PathBuf]) -> BTreeMap<String, Stamp> {
    files
        .iter()
        .filter_map(|f| {
            let rel = f.strip_prefix(reports_dir).unwrap_or(f);
            Some((rel.to_string_lossy().into_owned(), Stamp::of(&reports_dir.join(rel))?))
        })
        .collect()
}

/// The cache directory's own files (not temps, leases or locks, whose names start with a dot).
fn cache_listing(cache_dir: &Path) -> BTreeMap<String, Stamp> {
    let Ok(entries) = fs::read_dir(cache_dir) else { return BTreeMap::new() };
    entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                return None;
            }
            Some((name, Stamp::of(&e.path())?))
        })
        .collect()
}

/// What every report's key is made from, besides its studies.
pub struct KeyInputs {
    shared: blake3::Hash,
}

impl KeyInputs {
    /// The tool, the templates directory (when it exists) and the presets directory.
    pub fn new(templates_dir: &Path, presets_dir: &Path) -> KeyInputs {
        let mut h = blake3::Hasher::new();
        h.update(format!("inerterlab report key {RECORD_FORMAT}\n").as_bytes());
        let exe = std::env::current_exe().ok();
        let stamp = exe
            .as_deref()
            .and_then(|e| fs::metadata(e).ok())
            .map(|m| format!("{} {} {} {} {}", m.len(), m.ino(), m.mtime(), m.mtime_nsec(), m.ctime_nsec()));
        h.update(format!("tool {:?} {:?}\n", exe, stamp).as_bytes());
        for (what, dir) in [("templates", templates_dir), ("presets", presets_dir)] {
            h.update(what.as_bytes());
            h.update(directory_digest(dir).as_bytes());
        }
        KeyInputs { shared: h.finalize() }
    }

    /// Each report's key from the studies that make it (grouped by `Study::report`).
    pub fn report_keys(&self, studies: &[Study]) -> BTreeMap<String, String> {
        let mut groups: BTreeMap<&str, Vec<&Study>> = BTreeMap::new();
        for s in studies {
            groups.entry(s.report.as_str()).or_default().push(s);
        }
        groups
            .into_iter()
            .map(|(report, mut group)| {
                group.sort_by(|a, b| a.name.cmp(&b.name));
                let mut h = blake3::Hasher::new();
                h.update(self.shared.as_bytes());
                for s in group {
                    h.update(format!("study {:?} {:?} {}\n", s.name, s.spec_file, s.spec_hash).as_bytes());
                }
                (report.to_string(), h.finalize().to_hex().to_string())
            })
            .collect()
    }
}

/// blake3 over the names and bytes of a directory's files, recursively, in name order ("absent"
/// when it is not a directory). Links are hashed by their target's text, not followed.
fn directory_digest(dir: &Path) -> String {
    fn walk(dir: &Path, rel: &str, h: &mut blake3::Hasher) {
        let Ok(entries) = fs::read_dir(dir) else { return };
        let mut entries: Vec<_> = entries.flatten().collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let name = format!("{rel}/{}", e.file_name().to_string_lossy());
            let Ok(kind) = e.file_type() else { continue };
            h.update(name.as_bytes());
            if kind.is_dir() {
                h.update(b" dir\n");
                walk(&e.path(), &name, h);
            } else if kind.is_symlink() {
                h.update(format!(" link {:?}\n", fs::read_link(e.path()).ok()).as_bytes());
            } else {
                // A FIFO or a device is hashed by its error, never read (it could block).
                match crate::safe_fs::read_capped(&e.path(), crate::safe_fs::Links::Refuse, 64 << 20) {
                    Ok(bytes) => {
                        h.update(format!(" {} bytes\n", bytes.len()).as_bytes());
                        h.update(&bytes);
                    }
                    Err(err) => {
                        h.update(format!(" unreadable {err}\n").as_bytes());
                    }
                }
            }
        }
    }
    if !dir.is_dir() {
        return "absent".into();
    }
    let mut h = blake3::Hasher::new();
    walk(dir, "", &mut h);
    h.finalize().to_hex().to_string()
}
