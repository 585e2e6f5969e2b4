//! A content-addressed store of result frames: `cache/<key>.parquet` plus a sidecar
//! `cache/<key>.json` holding the frame's shape, a blake3 checksum of its content and the
//! caller's metadata (the plan keeps the task's canonical fields there, so "why did this
//! rerun" can be answered later). Knows nothing of physics.
//!
//! Writes go to a temp file unique to the process and thread, then are renamed into place:
//! a reader sees a whole old file or a whole new one, never a part. Two processes writing one
//! key write identical bytes, so whichever rename lands last is as good as the other. Every
//! read checks the Parquet decodes, has the recorded columns and rows, and hashes to the
//! recorded checksum; anything else is reported as corrupt, never trusted.

use polars::prelude::*;
use std::collections::HashSet;
use std::fs::{self, File};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Version of the sidecar layout.
const SIDECAR_FORMAT: u64 = 1;
const TEMP_PREFIX: &str = ".tmp-";

/// A cache directory.
#[derive(Debug, Clone)]
pub struct Cache {
    dir: PathBuf,
}

/// The outcome of reading one key.
#[derive(Debug, Clone)]
pub enum Lookup {
    Hit(DataFrame),
    Missing,
    /// Present but unusable: truncated, unreadable, wrong shape or checksum.
    Corrupt(String),
}

/// What a sidecar records of its entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub key: String,
    pub rows: usize,
    pub columns: Vec<String>,
    pub checksum: String,
    /// The writer's metadata, verbatim.
    pub meta: serde_json::Value,
}

#[derive(Debug, thiserror::Error)]
pub enum CacheError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("cannot store `{key}`: {reason}")]
    Unstorable { key: String, reason: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CacheError + '_ {
    move |source| CacheError::Io { path: path.to_path_buf(), source }
}

/// Keys name files, so only lowercase hex is accepted (nothing can step outside the dir).
fn valid_key(key: &str) -> bool {
    !key.is_empty()
        && key.len() <= 128
        && key.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// Index names are slugs.
fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_')
}

/// blake3 over every column's name and its values' exact bits. Only non-null f64 columns
/// are stored (all result frames are), so the checksum sees every bit that matters.
pub fn content_checksum(frame: &DataFrame) -> Result<String, String> {
    let mut h = blake3::Hasher::new();
    h.update(&(frame.width() as u64).to_le_bytes());
    h.update(&(frame.height() as u64).to_le_bytes());
    for column in frame.columns() {
        let name = column.name().as_str();
        h.update(&(name.len() as u64).to_le_bytes());
        h.update(name.as_bytes());
        let values = column.f64().map_err(|_| format!("column `{name}` is {}, not f64", column.dtype()))?;
        if values.null_count() > 0 {
            return Err(format!("column `{name}` has nulls"));
        }
        for v in values.into_no_null_iter() {
            h.update(&v.to_bits().to_le_bytes());
        }
    }
    Ok(h.finalize().to_hex().to_string())
}

impl Cache {
    /// Opens (creating) a cache directory.
    pub fn open(dir: &Path) -> Result<Cache, CacheError> {
        fs::create_dir_all(dir).map_err(io(dir))?;
        Ok(Cache { dir: dir.to_path_buf() })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn frame_path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.parquet"))
    }

    pub fn sidecar_path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.json"))
    }

    /// Reads an entry and checks it against its sidecar.
    pub fn get(&self, key: &str) -> Lookup {
        if !valid_key(key) {
            return Lookup::Missing;
        }
        let frame_path = self.frame_path(key);
        let entry = match self.entry(key) {
            Ok(Some(e)) => e,
            Ok(None) if frame_path.exists() => return Lookup::Corrupt("its sidecar is missing".into()),
            Ok(None) => return Lookup::Missing,
            Err(reason) => return Lookup::Corrupt(reason),
        };
        let file = match File::open(&frame_path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Lookup::Corrupt("its Parquet file is missing".into())
            }
            Err(e) => return Lookup::Corrupt(e.to_string()),
        };
        // Single-threaded decode: the run already reads many entries in parallel.
        let frame = match ParquetReader::new(file).read_parallel(ParallelStrategy::None).finish() {
            Ok(f) => f,
            Err(e) => return Lookup::Corrupt(format!("unreadable Parquet: {e}")),
        };
        let columns: Vec<String> = frame.get_column_names().iter().map(|c| c.to_string()).collect();
        if columns != entry.columns || frame.height() != entry.rows {
            return Lookup::Corrupt(format!(
                "shape {}x{:?} differs from the recorded {}x{:?}",
                frame.height(),
                columns,
                entry.rows,
                entry.columns
            ));
        }
        match content_checksum(&frame) {
            Ok(sum) if sum == entry.checksum => Lookup::Hit(frame),
            Ok(_) => Lookup::Corrupt("content does not match its checksum".into()),
            Err(reason) => Lookup::Corrupt(reason),
        }
    }

    /// Reads a sidecar: `Ok(None)` when there is none, `Err` when it is unreadable.
    pub fn entry(&self, key: &str) -> Result<Option<Entry>, String> {
        let text = match fs::read_to_string(self.sidecar_path(key)) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e.to_string()),
        };
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("unreadable sidecar: {e}"))?;
        let bad = || "sidecar lacks a field".to_string();
        if v.get("format").and_then(|f| f.as_u64()) != Some(SIDECAR_FORMAT) {
            return Err("sidecar of an unknown format".into());
        }
        Ok(Some(Entry {
            key: v.get("key").and_then(|k| k.as_str()).ok_or_else(bad)?.to_string(),
            rows: v.get("rows").and_then(|r| r.as_u64()).ok_or_else(bad)? as usize,
            columns: v
                .get("columns")
                .and_then(|c| c.as_array())
                .ok_or_else(bad)?
                .iter()
                .map(|c| c.as_str().map(str::to_string).ok_or_else(bad))
                .collect::<Result<_, _>>()?,
            checksum: v.get("checksum").and_then(|c| c.as_str()).ok_or_else(bad)?.to_string(),
            meta: v.get("meta").cloned().unwrap_or(serde_json::Value::Null),
        }))
    }

    /// Stores `frame` under `key` (replacing whatever is there) and returns it as read back
    /// through the cache, so a fresh result and a reused one are the same bits.
    pub fn put(
        &self,
        key: &str,
        frame: &DataFrame,
        meta: serde_json::Value,
    ) -> Result<DataFrame, CacheError> {
        let unstorable = |reason: String| CacheError::Unstorable { key: key.to_string(), reason };
        if !valid_key(key) {
            return Err(unstorable("a key must be lowercase hex".into()));
        }
        let checksum = content_checksum(frame).map_err(unstorable)?;
        let mut bytes = Vec::new();
        ParquetWriter::new(&mut bytes)
            .with_compression(ParquetCompression::Uncompressed)
            .finish(&mut frame.clone())
            .map_err(|e| unstorable(e.to_string()))?;
        let columns: Vec<String> = frame.get_column_names().iter().map(|c| c.to_string()).collect();
        let sidecar = serde_json::json!({
            "format": SIDECAR_FORMAT,
            "key": key,
            "rows": frame.height(),
            "columns": columns,
            "checksum": checksum,
            "meta": meta,
        });
        let text = serde_json::to_string_pretty(&sidecar).map_err(|e| unstorable(e.to_string()))?;
        // Frame first: a reader that finds a new sidecar finds the frame it describes.
        self.write_atomic(&self.frame_path(key), &bytes)?;
        self.write_atomic(&self.sidecar_path(key), text.as_bytes())?;
        match self.get(key) {
            Lookup::Hit(f) => Ok(f),
            Lookup::Missing => Err(unstorable("the entry vanished right after it was written".into())),
            Lookup::Corrupt(reason) => {
                Err(unstorable(format!("the entry just written reads back corrupt: {reason}")))
            }
        }
    }

    /// Writes `bytes` to a temp file in the cache dir (a name no other process or thread uses
    /// at the same time), syncs it and renames it over `path`.
    fn write_atomic(&self, path: &Path, bytes: &[u8]) -> Result<(), CacheError> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = self.dir.join(format!("{TEMP_PREFIX}{}-{n}-{name}", std::process::id()));
        let written = (|| {
            let mut file = File::create(&tmp).map_err(io(&tmp))?;
            file.write_all(bytes).map_err(io(&tmp))?;
            file.sync_all().map_err(io(&tmp))?;
            fs::rename(&tmp, path).map_err(io(path))
        })();
        if written.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        written
    }

    /// Opens a cache directory only if it exists (readers must not create it).
    pub fn open_existing(dir: &Path) -> Option<Cache> {
        dir.is_dir().then(|| Cache { dir: dir.to_path_buf() })
    }

    /// Stores a small named JSON document beside the entries (`index/<name>.json`).
    pub fn put_index(&self, name: &str, doc: &serde_json::Value) -> Result<(), CacheError> {
        if !valid_name(name) {
            return Err(CacheError::Unstorable {
                key: name.to_string(),
                reason: "not a safe index name".into(),
            });
        }
        let dir = self.dir.join("index");
        fs::create_dir_all(&dir).map_err(io(&dir))?;
        let text = serde_json::to_string_pretty(doc)
            .map_err(|e| CacheError::Unstorable { key: name.to_string(), reason: e.to_string() })?;
        let path = dir.join(format!("{name}.json"));
        // Warm runs rewrite the same index; leave it alone (no fsync) when nothing changed.
        if fs::read(&path).is_ok_and(|old| old == text.as_bytes()) {
            return Ok(());
        }
        self.write_atomic(&path, text.as_bytes())
    }

    /// A document stored by `put_index`, if it is there and readable.
    pub fn index(&self, name: &str) -> Option<serde_json::Map<String, serde_json::Value>> {
        if !valid_name(name) {
            return None;
        }
        let text = fs::read_to_string(self.dir.join("index").join(format!("{name}.json"))).ok()?;
        match serde_json::from_str(&text).ok()? {
            serde_json::Value::Object(m) => Some(m),
            _ => None,
        }
    }

    /// Every key with a frame or a sidecar, sorted.
    pub fn keys(&self) -> Result<Vec<String>, CacheError> {
        let mut keys = HashSet::new();
        for item in fs::read_dir(&self.dir).map_err(io(&self.dir))? {
            let name = item.map_err(io(&self.dir))?.file_name();
            let name = name.to_string_lossy();
            let stem = name.strip_suffix(".parquet").or_else(|| name.strip_suffix(".json"));
            if let Some(stem) = stem.filter(|s| valid_key(s)) {
                keys.insert(stem.to_string());
            }
        }
        let mut keys: Vec<String> = keys.into_iter().collect();
        keys.sort();
        Ok(keys)
    }

    /// Removes an entry's files (a missing file is fine).
    pub fn remove(&self, key: &str) -> Result<(), CacheError> {
        for path in [self.frame_path(key), self.sidecar_path(key)] {
            match fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&path)(e)),
                _ => {}
            }
        }
        Ok(())
    }

    /// Removes every entry whose key is not in `keep`, and temp files left by interrupted
    /// writes more than an hour ago (younger ones may belong to a run in progress).
    /// Returns the removed keys.
    pub fn gc(&self, keep: &HashSet<String>) -> Result<Vec<String>, CacheError> {
        let removed: Vec<String> = self.keys()?.into_iter().filter(|k| !keep.contains(k)).collect();
        for key in &removed {
            self.remove(key)?;
        }
        for item in fs::read_dir(&self.dir).map_err(io(&self.dir))? {
            let item = item.map_err(io(&self.dir))?;
            let stale = item
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 3600);
            if item.file_name().to_string_lossy().starts_with(TEMP_PREFIX) && stale {
                let _ = fs::remove_file(item.path());
            }
        }
        Ok(removed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> DataFrame {
        let a = Column::new("a".into(), vec![0.1, 0.2, f64::MIN_POSITIVE, -0.0]);
        let b = Column::new("b".into(), vec![1e300, 3.0, 5e-2, 7.0]);
        DataFrame::new(4, vec![a, b]).unwrap()
    }

    fn key() -> String {
        "ab".repeat(32)
    }

    #[test]
    fn round_trip_is_bit_identical_and_truncation_is_detected() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(dir.path()).unwrap();
        assert!(matches!(cache.get(&key()), Lookup::Missing));
        let back = cache.put(&key(), &frame(), serde_json::json!({"x": 1})).unwrap();
        assert_eq!(content_checksum(&back), content_checksum(&frame()));
        assert!(matches!(cache.get(&key()), Lookup::Hit(_)));
        let path = cache.frame_path(&key());
        let bytes = fs::read(&path).unwrap();
        fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        assert!(matches!(cache.get(&key()), Lookup::Corrupt(_)));
        assert!(!fs::read_dir(dir.path()).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(TEMP_PREFIX)));
    }

    #[test]
    fn a_flipped_value_fails_the_checksum() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(dir.path()).unwrap();
        cache.put(&key(), &frame(), serde_json::Value::Null).unwrap();
        // A frame of the same shape written over the entry, behind the sidecar's back.
        let mut other = frame();
        other.replace("b", Column::new("b".into(), vec![1e300, 3.0, 5e-2, 8.0])).unwrap();
        let mut file = File::create(cache.frame_path(&key())).unwrap();
        ParquetWriter::new(&mut file).finish(&mut other).unwrap();
        assert!(matches!(cache.get(&key()), Lookup::Corrupt(r) if r.contains("checksum")));
    }

    #[test]
    fn keys_that_are_not_hex_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(dir.path()).unwrap();
        assert!(cache.put("../escape", &frame(), serde_json::Value::Null).is_err());
    }
}
