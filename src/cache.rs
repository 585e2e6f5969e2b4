//! A content-addressed store of result frames: `cache/<key>.parquet` plus a sidecar
//! `cache/<key>.json` holding the frame's shape, a blake3 checksum of the Parquet file's bytes
//! and the caller's metadata (the plan keeps the task's canonical fields there, so "why did this
//! rerun" can be answered later). Knows nothing of physics.
//!
//! A long series is written a chunk at a time, each a Parquet row group, hashed as its bytes
//! go out ([`Cache::put_series`]), and read back a row group at a time after the whole file
//! hashed to its checksum ([`Cache::series`]): its memory is a chunk's, whatever its length.
//!
//! Writes go to a temp file unique to the process and thread, then are renamed into place:
//! a reader sees a whole old file or a whole new one, never a part. Two processes writing one
//! key write identical bytes, so whichever rename lands last is as good as the other. Every
//! read checks the Parquet decodes, has the recorded columns and rows, and hashes to the
//! recorded checksum; anything else is reported as corrupt, never trusted.
//!
//! An entry must also prove it is the one asked for: its sidecar names the key it was
//! written under, and (for task entries, the default [`Proof`]) the kind and canonical fields
//! it records hash to that key, so files swapped or copied between keys are corrupt. Entry
//! files are opened without following symlinks, and the Parquet footer's row count and
//! columns are checked against the sidecar before a single value is decoded.

mod pack;

pub use pack::{packable, BrokenPack, MAX_PACKED_COLUMNS, PACK_PREFIX};

use crate::safe_fs::{self, Links};
use polars::prelude::*;
use std::collections::HashSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// Rows from which `verify` reads an entry a row group at a time (a long series' chunk).
const STREAMED_ROWS: usize = crate::model::quarter_car::CHUNK_ROWS;

/// Version of the sidecar layout (2: the checksum is of the file's bytes, so a series can be
/// hashed as it is streamed out and in).
const SIDECAR_FORMAT: u64 = 2;
const TEMP_PREFIX: &str = ".tmp-";

/// Sidecars and index documents are small (a 20-million-speed sweep's fields are about
/// 0.5 GB of text at most); anything larger is not ours and is not read.
const SIDECAR_CAP: u64 = 1 << 30;

/// How an entry proves it is the one its key names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proof {
    /// The sidecar names the key, and its `meta` holds a task's `kind` and canonical `fields`
    /// that hash to it (`plan::key_of`). What `Cache::open` uses.
    TaskFields,
    /// Only the sidecar's own key must match: for frames that are not plan tasks.
    SidecarKey,
}

/// A cache directory.
#[derive(Debug, Clone)]
pub struct Cache {
    dir: PathBuf,
    proof: Proof,
    /// The packs of summary-sized entries (`pack.rs`), indexed at first use.
    packs: std::sync::Arc<pack::Packs>,
}

/// The shape a reader expects of an entry, checked against the sidecar and the Parquet footer
/// before anything is decoded (a forged entry of a billion rows is refused unread).
#[derive(Debug, Clone, Copy)]
pub struct Shape<'a> {
    pub rows: usize,
    pub columns: &'a [&'a str],
}

/// The outcome of reading one key: its frame, or a one-row entry's values ([`Cache::get_row`]).
#[derive(Debug, Clone)]
pub enum Lookup<T = DataFrame> {
    Hit(T),
    Missing,
    /// Present but unusable: truncated, unreadable, wrong shape or checksum, a symlink, or
    /// an entry that cannot prove it is the one asked for.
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
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for column in frame.columns() {
        let name = column.name().as_str();
        let values = column.f64().map_err(|_| format!("column `{name}` is {}, not f64", column.dtype()))?;
        if values.null_count() > 0 {
            return Err(format!("column `{name}` has nulls"));
        }
        names.push(name.to_string());
        columns.push(values.into_no_null_iter().collect::<Vec<f64>>());
    }
    let slices: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    Ok(content_checksum_of(&names, &slices))
}

/// [`content_checksum`] of columns given as (name, values) slices of equal length.
pub(crate) fn content_checksum_of(names: &[String], columns: &[&[f64]]) -> String {
    let mut h = blake3::Hasher::new();
    h.update(&(columns.len() as u64).to_le_bytes());
    h.update(&(columns.first().map_or(0, |c| c.len()) as u64).to_le_bytes());
    for (name, values) in names.iter().zip(columns) {
        h.update(&(name.len() as u64).to_le_bytes());
        h.update(name.as_bytes());
        let mut bytes = Vec::with_capacity(values.len() * 8);
        for v in *values {
            bytes.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        h.update(&bytes);
    }
    h.finalize().to_hex().to_string()
}

/// The values of a one-row frame, in `columns` order.
pub fn row_of(frame: &DataFrame, columns: &[&str]) -> Result<Vec<f64>, String> {
    if frame.height() != 1 {
        return Err(format!("a frame of {} rows where one belongs", frame.height()));
    }
    columns
        .iter()
        .map(|name| {
            let column = frame.column(name).map_err(|e| e.to_string())?;
            let values = column.f64().map_err(|e| e.to_string())?;
            values.get(0).ok_or_else(|| format!("column `{name}` is null"))
        })
        .collect()
}

/// [`first_non_finite`] of a one-row result given as its values in `names` order.
pub fn first_non_finite_row<S: AsRef<str>>(names: &[S], row: &[f64]) -> Option<String> {
    let (name, v) = names.iter().zip(row).find(|(_, v)| !v.is_finite())?;
    Some(format!("column `{}` is {v} at row 0", name.as_ref()))
}

/// The first NaN or infinity of a frame, named by column and row: results must be finite
/// (a non-finite value is an error where it is computed, never a stored result).
pub fn first_non_finite(frame: &DataFrame) -> Option<String> {
    for column in frame.columns() {
        let Ok(values) = column.f64() else { continue };
        if values.null_count() > 0 {
            return Some(format!("column `{}` has nulls", column.name()));
        }
        if let Some((row, v)) = values.into_no_null_iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Some(format!("column `{}` is {v} at row {row}", column.name()));
        }
    }
    None
}

/// The key a task entry's sidecar metadata hashes to: its kind and canonical fields through
/// `plan::key_of`, exactly as the plan keyed the task.
fn task_key(meta: &serde_json::Value) -> Result<String, String> {
    use crate::compute::TaskKind;
    use crate::plan::{key_of, Field, Fields};
    let kind = meta.get("kind").and_then(|k| k.as_str()).ok_or("its sidecar names no task kind")?;
    let kind =
        TaskKind::named(kind).ok_or_else(|| format!("its sidecar names an unknown task kind `{kind}`"))?;
    let version = meta.get("model_version").and_then(|v| v.as_u64());
    if version != Some(u64::from(kind.version())) {
        return Err(format!(
            "it was written by version {} of the {} computation, not the current {}",
            version.map_or("?".to_string(), |v| v.to_string()),
            kind.as_str(),
            kind.version()
        ));
    }
    let fields = meta
        .get("fields")
        .and_then(|f| f.as_object())
        .ok_or("its sidecar records no input fields")?
        .iter()
        .map(|(k, v)| Field::from_json(v).map(|f| (k.clone(), f)))
        .collect::<Option<Fields>>()
        .ok_or("its sidecar's input fields are unreadable")?;
    Ok(key_of(kind, &fields))
}

/// The Parquet footer agrees with the sidecar (rows, columns) and the file is what `put`
/// writes (uncompressed, so at least 8 bytes a value on disk), read from the metadata alone:
/// a small compressed file claiming a billion rows is refused before any page is decoded.
fn footer_fits(
    reader: &mut ParquetReader<std::fs::File>,
    entry: &Entry,
    file_len: u64,
) -> Result<(), String> {
    let unreadable = |e: PolarsError| format!("unreadable Parquet footer: {e}");
    let metadata = reader.get_metadata().map_err(unreadable)?.clone();
    if metadata.num_rows != entry.rows {
        return Err(format!(
            "its Parquet footer says {} rows, its sidecar {}",
            metadata.num_rows, entry.rows
        ));
    }
    let compressed = metadata
        .row_groups
        .iter()
        .flat_map(|g| g.parquet_columns())
        .any(|c| c.compressed_size() != c.uncompressed_size());
    if compressed {
        return Err("its Parquet file is compressed, which the cache never writes".into());
    }
    let values = (entry.rows as u64).saturating_mul(entry.columns.len() as u64);
    if values.saturating_mul(8) > file_len {
        return Err(format!("its Parquet file of {file_len} bytes is too small for {values} values"));
    }
    let schema = reader.schema().map_err(unreadable)?;
    let names: Vec<&str> = schema.iter_names().map(|n| n.as_str()).collect();
    if names != entry.columns {
        return Err(format!("its Parquet columns {names:?} differ from the recorded {:?}", entry.columns));
    }
    Ok(())
}

/// blake3 of a file's bytes, read from its start in blocks (never held whole); the file is
/// left at its start.
fn file_checksum(file: &mut std::fs::File) -> std::io::Result<String> {
    use std::io::{Seek as _, SeekFrom};
    file.seek(SeekFrom::Start(0))?;
    let mut hasher = blake3::Hasher::new();
    std::io::copy(&mut std::io::BufReader::with_capacity(1 << 20, &mut *file), &mut hasher)?;
    file.seek(SeekFrom::Start(0))?;
    Ok(hasher.finalize().to_hex().to_string())
}

/// A loose entry's Parquet file checked before any value is decoded: its footer against the
/// sidecar, then its bytes against the checksum. The reader, and a handle on the same file.
fn checked_file(
    file: std::fs::File,
    entry: &Entry,
) -> Result<(ParquetReader<std::fs::File>, std::fs::File), String> {
    let file_len = file.metadata().map_or(0, |m| m.len());
    let mut again = file.try_clone().map_err(|e| e.to_string())?;
    let mut reader = ParquetReader::new(file);
    footer_fits(&mut reader, entry, file_len)?;
    if file_checksum(&mut again).map_err(|e| e.to_string())? != entry.checksum {
        return Err("content does not match its checksum".into());
    }
    Ok((reader, again))
}

/// Renames a written temp file to its entry's `path`. A rename replaces a file or a link
/// there, not a directory: one at an entry's name (which every read reports as corrupt) is
/// moved out of the way, alone, and the rename tried again ([`set_aside`]).
fn rename_into_place(tmp: &Path, path: &Path) -> Result<(), CacheError> {
    match fs::rename(tmp, path) {
        Err(_) if fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) => {
            set_aside(path).map_err(io(path))?;
            fs::rename(tmp, path).map_err(io(path))
        }
        done => done.map_err(io(path)),
    }
}

/// Moves what sits at `path` aside: removed if it is an empty directory (nothing is lost),
/// else renamed to `<name>.set-aside-<unique>` beside it, a name no entry, temp file or pack
/// has (so neither a read nor gc touches it), and said on stderr so it can be looked at.
fn set_aside(path: &Path) -> std::io::Result<()> {
    if fs::remove_dir(path).is_ok() {
        return Ok(());
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let aside = path.with_file_name(format!("{name}.set-aside-{}", safe_fs::unique()));
    match fs::rename(path, &aside) {
        // Another writer set it aside first.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        done => done?,
    }
    eprintln!(
        "warning: {} was not a file but is where a cache entry belongs: set aside as {}",
        path.display(),
        aside.display()
    );
    Ok(())
}

/// The file a series is written to, hashing its bytes on their way out.
struct HashingFile {
    file: std::io::BufWriter<std::fs::File>,
    hasher: blake3::Hasher,
}

impl std::io::Write for HashingFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.hasher.update(&buf[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

/// Takes a series' chunks for [`Cache::put_series`], each a row group.
pub struct SeriesWriter<'a> {
    batched: polars::io::parquet::write::BatchedWriter<&'a mut HashingFile>,
    columns: &'a [&'a str],
    rows: usize,
    failed: Option<String>,
}

impl SeriesWriter<'_> {
    /// Writes the next rows: one slice per column, in the entry's column order, of one length.
    /// A non-finite value is refused (results must be finite), and so is every later chunk.
    pub fn write(&mut self, columns: &[&[f64]]) -> Result<(), String> {
        if let Some(reason) = &self.failed {
            return Err(reason.clone());
        }
        let result = self.write_chunk(columns);
        if let Err(reason) = &result {
            self.failed = Some(reason.clone());
        }
        result
    }

    fn write_chunk(&mut self, columns: &[&[f64]]) -> Result<(), String> {
        let len = columns.first().map_or(0, |c| c.len());
        if columns.len() != self.columns.len() || columns.iter().any(|c| c.len() != len) {
            return Err(format!("a chunk of {} columns where {} belong", columns.len(), self.columns.len()));
        }
        let frame_columns: Vec<Column> = self
            .columns
            .iter()
            .zip(columns)
            .map(|(name, values)| Column::new((*name).into(), *values))
            .collect();
        let frame = DataFrame::new(len, frame_columns).map_err(|e| e.to_string())?;
        if let Some(bad) = first_non_finite(&frame) {
            return Err(format!("non-finite result: {bad} of the chunk from row {}", self.rows));
        }
        self.batched.write_batch(&frame).map_err(|e| e.to_string())?;
        self.rows += len;
        Ok(())
    }
}

/// A series entry checked whole and read a row group at a time.
pub struct StoredSeries {
    file: std::fs::File,
    /// The file's metadata without its row groups, and the row groups: each read is given a
    /// copy naming only its own group, so the reader touches (and keeps resident) that
    /// group's pages alone (given the whole file's, a read of a slice late in a long file
    /// touched every earlier group's page headers: 1 GB resident for a 1e8-row series).
    layout: FileMetadata,
    whole: polars::io::parquet::metadata::FileMetadataRef,
    pub rows: usize,
    pub columns: Vec<String>,
}

type FileMetadata = polars::io::parquet::read::FileMetadata;

impl StoredSeries {
    fn new(
        file: std::fs::File,
        whole: polars::io::parquet::metadata::FileMetadataRef,
        entry: Entry,
    ) -> StoredSeries {
        let layout = FileMetadata { row_groups: Vec::new(), ..(*whole).clone() };
        StoredSeries { file, layout, whole, rows: entry.rows, columns: entry.columns }
    }

    /// Its rows in order, a row group (a chunk as written by [`Cache::put_series`]) at a
    /// time, each checked finite.
    pub fn chunks(&self) -> impl Iterator<Item = Result<DataFrame, String>> + '_ {
        let mut offset = 0;
        self.whole.row_groups.iter().map(move |group| {
            use std::io::{Seek as _, SeekFrom};
            let from = offset;
            offset += group.num_rows();
            let mut file = self.file.try_clone().map_err(|e| e.to_string())?;
            // Polars maps the file from its current position.
            file.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
            let mut reader = ParquetReader::new(file);
            let only = FileMetadata {
                num_rows: group.num_rows(),
                row_groups: vec![group.clone()],
                ..self.layout.clone()
            };
            reader.set_metadata(std::sync::Arc::new(only));
            let frame = reader
                .read_parallel(ParallelStrategy::None)
                .finish()
                .map_err(|e| format!("unreadable Parquet: {e}"))?;
            if let Some(bad) = first_non_finite(&frame) {
                return Err(format!("it holds a non-finite value: {bad} of rows from {from}"));
            }
            Ok(frame)
        })
    }
}

fn short(key: &str) -> &str {
    key.get(..12).unwrap_or(key)
}

impl Cache {
    /// Opens (creating) a cache directory.
    pub fn open(dir: &Path) -> Result<Cache, CacheError> {
        fs::create_dir_all(dir).map_err(io(dir))?;
        Ok(Cache { dir: dir.to_path_buf(), proof: Proof::TaskFields, packs: Default::default() })
    }

    /// The same directory with another rule for what an entry must prove.
    pub fn proving(self, proof: Proof) -> Cache {
        Cache { proof, ..self }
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
        self.get_expecting(key, None)
    }

    /// As [`Cache::get`], and the entry must have `shape` (checked before decoding).
    pub fn get_expecting(&self, key: &str, shape: Option<Shape<'_>>) -> Lookup {
        if !valid_key(key) {
            return Lookup::Missing;
        }
        let frame_path = self.frame_path(key);
        let packed_reason = match self.packed(key, shape.as_ref()) {
            pack::Found::Hit(frame) => return Lookup::Hit(frame),
            pack::Found::Corrupt(reason) => Some(reason),
            pack::Found::NotPacked => None,
        };
        let entry = match self.loose_entry(key) {
            Ok(None) if packed_reason.is_some() => return Lookup::Corrupt(packed_reason.unwrap_or_default()),
            Ok(Some(e)) => e,
            Ok(None) if fs::symlink_metadata(&frame_path).is_ok() => {
                return Lookup::Corrupt("its sidecar is missing".into())
            }
            Ok(None) => return Lookup::Missing,
            Err(reason) => return Lookup::Corrupt(reason),
        };
        if let Err(reason) = self.prove(key, &entry) {
            return Lookup::Corrupt(reason);
        }
        if let Some(want) = shape {
            if entry.rows != want.rows || entry.columns != want.columns {
                return Lookup::Corrupt(format!(
                    "its sidecar records {} rows of {:?} where {} rows of {:?} belong",
                    entry.rows, entry.columns, want.rows, want.columns
                ));
            }
        }
        let file = match safe_fs::open_regular(&frame_path, Links::Refuse) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Lookup::Corrupt("its Parquet file is missing".into())
            }
            Err(e) => return Lookup::Corrupt(e.to_string()),
        };
        let reader = match checked_file(file, &entry) {
            Ok((reader, _)) => reader,
            Err(reason) => return Lookup::Corrupt(reason),
        };
        // Single-threaded decode: the run already reads many entries in parallel.
        let frame = match reader.read_parallel(ParallelStrategy::None).finish() {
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
        match first_non_finite(&frame) {
            Some(bad) => Lookup::Corrupt(format!("it holds a non-finite value: {bad}")),
            None => Lookup::Hit(frame),
        }
    }

    /// A one-row entry of `shape` (a summary: an evaluation's metrics), its values in `shape`'s
    /// column order, checked as [`Cache::get_expecting`] checks; a packed one is read without a
    /// frame (an optimisation's replay reads 100,000 of them).
    pub fn get_row(&self, key: &str, shape: Shape<'_>) -> Lookup<Vec<f64>> {
        if shape.rows != 1 {
            return Lookup::Corrupt(format!("{} rows asked for as one row", shape.rows));
        }
        if !valid_key(key) {
            return Lookup::Missing;
        }
        match self.packed_row(key, &shape) {
            pack::Found::Hit(row) => return Lookup::Hit(row),
            // Neither packed nor loose: missing, without looking for its files.
            pack::Found::NotPacked if !self.had_loose_file(key) => return Lookup::Missing,
            _ => {}
        }
        // A loose entry, or none, or a packed one that is corrupt: read as a frame says which.
        match self.get_expecting(key, Some(shape)) {
            Lookup::Hit(frame) => row_of(&frame, shape.columns).map_or_else(Lookup::Corrupt, Lookup::Hit),
            Lookup::Missing => Lookup::Missing,
            Lookup::Corrupt(reason) => Lookup::Corrupt(reason),
        }
    }

    /// The sidecar of a loose entry, proven to be `key`'s and of `shape`.
    fn proven_entry(&self, key: &str, shape: Shape<'_>) -> Result<Option<Entry>, String> {
        if !valid_key(key) {
            return Ok(None);
        }
        let Some(entry) = self.loose_entry(key)? else {
            if fs::symlink_metadata(self.frame_path(key)).is_ok() {
                return Err("its sidecar is missing".into());
            }
            return Ok(None);
        };
        self.prove(key, &entry)?;
        if entry.rows != shape.rows || entry.columns != shape.columns {
            return Err(format!(
                "its sidecar records {} rows of {:?} where {} rows of {:?} belong",
                entry.rows, entry.columns, shape.rows, shape.columns
            ));
        }
        Ok(Some(entry))
    }

    /// Checks an entry whole: `Ok(true)` when it is sound, `Ok(false)` when there is none,
    /// the reason when it is corrupt. An entry of [`STREAMED_ROWS`] rows or more is read a
    /// row group at a time ([`Cache::series`]), never held.
    pub fn verify(&self, key: &str) -> Result<bool, String> {
        if let Ok(Some(entry)) = self.loose_entry(key) {
            if entry.rows >= STREAMED_ROWS {
                let columns: Vec<&str> = entry.columns.iter().map(String::as_str).collect();
                let shape = Shape { rows: entry.rows, columns: &columns };
                let Some(stored) = self.series(key, shape)? else { return Ok(false) };
                for chunk in stored.chunks() {
                    chunk?;
                }
                return Ok(true);
            }
        }
        match self.get(key) {
            Lookup::Hit(_) => Ok(true),
            Lookup::Missing => Ok(false),
            Lookup::Corrupt(reason) => Err(reason),
        }
    }

    /// A long series entry of `shape`, checked whole (sidecar, proof, footer, the file's
    /// checksum) but not decoded: its chunks are read one row group at a time
    /// ([`StoredSeries::chunks`]). `Ok(None)` when there is no loose entry for `key`.
    pub fn series(&self, key: &str, shape: Shape<'_>) -> Result<Option<StoredSeries>, String> {
        let Some(entry) = self.proven_entry(key, shape)? else { return Ok(None) };
        let file = match safe_fs::open_regular(&self.frame_path(key), Links::Refuse) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err("its Parquet file is missing".into())
            }
            Err(e) => return Err(e.to_string()),
        };
        let (mut reader, file) = checked_file(file, &entry)?;
        let metadata = reader.get_metadata().map_err(|e| e.to_string())?.clone();
        Ok(Some(StoredSeries::new(file, metadata, entry)))
    }

    /// Stores a series of `shape` under `key` as `fill` produces it: every chunk `fill` hands
    /// to its [`SeriesWriter`] becomes a row group of the temp file, hashed as written; the
    /// file is renamed into place and its sidecar written only when `fill` succeeds with
    /// exactly `shape.rows` rows. Nothing is read back (a reader checks it whole, [`Cache::series`]).
    pub fn put_series<E>(
        &self,
        key: &str,
        shape: Shape<'_>,
        meta: serde_json::Value,
        fill: impl FnOnce(&mut SeriesWriter<'_>) -> Result<(), E>,
    ) -> Result<Result<(), E>, CacheError> {
        let unstorable = |reason: String| CacheError::Unstorable { key: key.to_string(), reason };
        if !valid_key(key) {
            return Err(unstorable("a key must be lowercase hex".into()));
        }
        let path = self.frame_path(key);
        let tmp = self.dir.join(format!("{TEMP_PREFIX}{}-{key}.parquet", safe_fs::unique()));
        let written = (|| {
            let file = safe_fs::create_new_empty(&tmp).map_err(io(&tmp))?;
            let mut out = HashingFile { file: std::io::BufWriter::new(file), hasher: blake3::Hasher::new() };
            let schema: Schema =
                shape.columns.iter().map(|c| Field::new((*c).into(), DataType::Float64)).collect();
            let batched = parquet_writer(&mut out).batched(&schema).map_err(|e| unstorable(e.to_string()))?;
            let mut writer = SeriesWriter { batched, columns: shape.columns, rows: 0, failed: None };
            let filled = fill(&mut writer);
            if filled.is_err() {
                return Ok(filled);
            }
            // A chunk refused that `fill` did not pass on is still a failed write.
            if let Some(reason) = writer.failed.take() {
                return Err(unstorable(reason));
            }
            if writer.rows != shape.rows {
                return Err(unstorable(format!(
                    "{} rows were written where {} belong",
                    writer.rows, shape.rows
                )));
            }
            writer.batched.finish().map_err(|e| unstorable(e.to_string()))?;
            drop(writer);
            std::io::Write::flush(&mut out.file).map_err(io(&tmp))?;
            let checksum = out.hasher.finalize().to_hex().to_string();
            rename_into_place(&tmp, &path)?;
            let columns: Vec<&str> = shape.columns.to_vec();
            self.write_sidecar(key, shape.rows, &columns, &checksum, meta)?;
            Ok(Ok(()))
        })();
        if !matches!(written, Ok(Ok(()))) {
            let _ = fs::remove_file(&tmp);
        }
        written
    }

    /// Writes an entry's sidecar, after its frame is in place.
    fn write_sidecar(
        &self,
        key: &str,
        rows: usize,
        columns: &[&str],
        checksum: &str,
        meta: serde_json::Value,
    ) -> Result<(), CacheError> {
        let sidecar = serde_json::json!({
            "format": SIDECAR_FORMAT,
            "key": key,
            "rows": rows,
            "columns": columns,
            "checksum": checksum,
            "meta": meta,
        });
        let text = serde_json::to_string_pretty(&sidecar)
            .map_err(|e| CacheError::Unstorable { key: key.to_string(), reason: e.to_string() })?;
        self.write_atomic(&self.sidecar_path(key), text.as_bytes())
    }

    /// Whether a sidecar is the one written for `key` (see [`Proof`]).
    fn prove(&self, key: &str, entry: &Entry) -> Result<(), String> {
        if entry.key != key {
            return Err(format!("its sidecar was written for key {}", short(&entry.key)));
        }
        if self.proof == Proof::TaskFields {
            let recomputed = task_key(&entry.meta)?;
            if recomputed != key {
                return Err(format!(
                    "its recorded inputs hash to {}, not to its key (files copied or swapped between entries)",
                    short(&recomputed)
                ));
            }
        }
        Ok(())
    }

    /// An entry's record: its sidecar, or its place in a pack. `Ok(None)` when there is
    /// neither, `Err` when the sidecar is unreadable.
    pub fn entry(&self, key: &str) -> Result<Option<Entry>, String> {
        match self.loose_entry(key) {
            Ok(None) => Ok(self.packed_entry(key)),
            other => other,
        }
    }

    /// Reads a sidecar: `Ok(None)` when there is none, `Err` when it is unreadable.
    fn loose_entry(&self, key: &str) -> Result<Option<Entry>, String> {
        let bytes = match safe_fs::read_capped(&self.sidecar_path(key), Links::Refuse, SIDECAR_CAP) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e.to_string()),
        };
        let v: serde_json::Value =
            serde_json::from_slice(&bytes).map_err(|e| format!("unreadable sidecar: {e}"))?;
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
        if let Some(bad) = first_non_finite(frame) {
            return Err(unstorable(format!("a result must be finite: {bad}")));
        }
        // Only f64 columns without nulls are stored (every result frame is).
        content_checksum(frame).map_err(unstorable)?;
        let mut bytes = Vec::new();
        parquet_writer(&mut bytes).finish(&mut frame.clone()).map_err(|e| unstorable(e.to_string()))?;
        let checksum = blake3::hash(&bytes).to_hex().to_string();
        let columns: Vec<&str> = frame.get_column_names().iter().map(|c| c.as_str()).collect();
        // Frame first: a reader that finds a new sidecar finds the frame it describes.
        self.write_atomic(&self.frame_path(key), &bytes)?;
        self.write_sidecar(key, frame.height(), &columns, &checksum, meta)?;
        match self.get(key) {
            Lookup::Hit(f) => Ok(f),
            Lookup::Missing => Err(unstorable("the entry vanished right after it was written".into())),
            Lookup::Corrupt(reason) => {
                Err(unstorable(format!("the entry just written reads back corrupt: {reason}")))
            }
        }
    }

    /// Writes `bytes` to a new temp file in `path`'s directory (created exclusively under a
    /// name unique to the process, so no planted file or link is written through) and
    /// renames it over `path` (a rename replaces a symlink there rather than following it).
    fn write_atomic(&self, path: &Path, bytes: &[u8]) -> Result<(), CacheError> {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let dir = path.parent().unwrap_or(&self.dir);
        // `.tmp-` first: the names gc knows and `keys` skips.
        let tmp = dir.join(format!("{TEMP_PREFIX}{}-{name}", safe_fs::unique()));
        // Not synced: every read checks the whole entry against its checksum, so a file a
        // power cut left torn after its rename reads as corrupt and is recomputed, and an
        // fsync a file (two a task) cost more wall time than the task's solve.
        let written = safe_fs::create_new_unsynced(&tmp, bytes)
            .map_err(io(&tmp))
            .and_then(|()| rename_into_place(&tmp, path));
        if written.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        written
    }

    /// Opens a cache directory only if it exists (readers must not create it).
    /// A file where the directory should be is an error, not an empty cache.
    pub fn open_existing(dir: &Path) -> Result<Option<Cache>, CacheError> {
        match fs::metadata(dir) {
            Ok(m) if m.is_dir() => Ok(Some(Cache {
                dir: dir.to_path_buf(),
                proof: Proof::TaskFields,
                packs: Default::default(),
            })),
            Ok(_) => Err(io(dir)(std::io::Error::new(
                std::io::ErrorKind::NotADirectory,
                "not a directory (the cache must be one)",
            ))),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(io(dir)(e)),
        }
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
        safe_fs::real_dir(&dir).map_err(io(&dir))?;
        let text = serde_json::to_string_pretty(doc)
            .map_err(|e| CacheError::Unstorable { key: name.to_string(), reason: e.to_string() })?;
        let path = dir.join(format!("{name}.json"));
        // Warm runs rewrite the same index; leave it alone (no fsync) when nothing changed.
        if safe_fs::read_capped(&path, Links::Refuse, SIDECAR_CAP).is_ok_and(|old| old == text.as_bytes()) {
            return Ok(());
        }
        self.write_atomic(&path, text.as_bytes())
    }

    /// A document stored by `put_index`, if it is there and readable.
    pub fn index(&self, name: &str) -> Option<serde_json::Map<String, serde_json::Value>> {
        if !valid_name(name) {
            return None;
        }
        let path = self.dir.join("index").join(format!("{name}.json"));
        let bytes = safe_fs::read_capped(&path, Links::Refuse, SIDECAR_CAP).ok()?;
        match serde_json::from_slice(&bytes).ok()? {
            serde_json::Value::Object(m) => Some(m),
            _ => None,
        }
    }

    /// Every key with a frame or a sidecar, or in a pack, sorted.
    pub fn keys(&self) -> Result<Vec<String>, CacheError> {
        let mut keys = self.loose_keys()?;
        keys.extend(self.packs.keys(&self.dir));
        keys.sort();
        keys.dedup();
        Ok(keys)
    }

    /// The keys with a frame or a sidecar of their own, sorted.
    fn loose_keys(&self) -> Result<Vec<String>, CacheError> {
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

    /// Removes an entry's files (a missing file is fine; a directory at its name is set
    /// aside, [`set_aside`]).
    pub fn remove(&self, key: &str) -> Result<(), CacheError> {
        for path in [self.frame_path(key), self.sidecar_path(key)] {
            match fs::remove_file(&path) {
                Err(_) if fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) => {
                    set_aside(&path).map_err(io(&path))?
                }
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&path)(e)),
                _ => {}
            }
        }
        Ok(())
    }

    /// A lease on this cache for a run: while it is held, `gc` keeps what the run writes.
    pub fn lease(&self) -> Result<crate::lock::Lease, CacheError> {
        crate::lock::Lease::take(&self.dir).map_err(io(&self.dir))
    }

    /// Removes every entry whose key is not in `keep`, except those written since the oldest
    /// live run began, and temp files left by interrupted writes more than an hour ago
    /// (younger ones may belong to a run in progress). Runs cannot start meanwhile (their
    /// leases wait for the directory lock held here).
    pub fn gc(&self, keep: &HashSet<String>) -> Result<GcReport, CacheError> {
        let _no_new_runs = crate::lock::exclude_new_leases(&self.dir).map_err(io(&self.dir))?;
        // Whatever was written since gc began is kept too: a run starting meanwhile (where
        // flock does not hold it off) writes only such entries.
        let began = crate::lock::file_system_now(&self.dir).map_err(io(&self.dir))?;
        let (oldest, live_runs) = crate::lock::oldest_live_lease(&self.dir).map_err(io(&self.dir))?;
        // A second of slack: the lease's and the entries' times are both the file system's,
        // but its clock may be stepped.
        let cutoff: SystemTime =
            oldest.map_or(began, |t| t.min(began + Duration::from_secs(1)) - Duration::from_secs(1));
        let mut report = GcReport { live_runs, ..GcReport::default() };
        for key in self.loose_keys()?.into_iter().filter(|k| !keep.contains(k)) {
            let young = [self.frame_path(&key), self.sidecar_path(&key)]
                .iter()
                .any(|p| fs::symlink_metadata(p).and_then(|m| m.modified()).is_ok_and(|t| t >= cutoff));
            if young {
                report.kept_young.push(key);
            } else {
                self.remove(&key)?;
                report.removed.push(key);
            }
        }
        let packs = self.gc_packs(keep, cutoff)?;
        report.removed.extend(packs.removed);
        report.kept_young.extend(packs.young);
        report.corrupt = packs.corrupt;
        report.broken_packs = packs.broken;
        // A key may have had copies in several packs.
        for keys in [&mut report.removed, &mut report.kept_young, &mut report.corrupt] {
            keys.sort();
            keys.dedup();
        }
        for item in fs::read_dir(&self.dir).map_err(io(&self.dir))? {
            let item = item.map_err(io(&self.dir))?;
            let stale = item
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 3600);
            let name = item.file_name().to_string_lossy().into_owned();
            // Leases are judged by `oldest_live_lease` (heartbeat, host and pid), never here.
            let lease = name.starts_with(crate::lock::LEASE_PREFIX);
            if name.starts_with(TEMP_PREFIX) && !lease && stale {
                let _ = fs::remove_file(item.path());
            }
        }
        Ok(report)
    }
}

/// What `gc` did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GcReport {
    /// Unreferenced entries removed.
    pub removed: Vec<String>,
    /// Unreferenced entries kept because a live run (or one starting) may be using them.
    pub kept_young: Vec<String>,
    /// Referenced entries removed because they no longer read (a run recomputes them).
    pub corrupt: Vec<String>,
    /// Packs removed whole because their index cannot be read: `pack-<id>` and the entries
    /// its index still names (`None`: not even JSON, so they cannot be counted).
    pub broken_packs: Vec<(String, Option<usize>)>,
    /// Runs holding a lease on the cache while gc ran.
    pub live_runs: usize,
    /// Set by the caller: the searches (by study) that could not be replayed through the
    /// cache to their end, for which every intact entry was kept.
    pub unproven: Vec<String>,
}

/// A Parquet writer of cache entries: uncompressed (the numbers do not compress, and reads are
/// on the hot path), and without column statistics: every read takes whole columns, so min,
/// max and a distinct count per column (a tenth of writing a time series) would serve no query.
pub(crate) fn parquet_writer<W: std::io::Write>(out: W) -> ParquetWriter<W> {
    ParquetWriter::new(out)
        .with_compression(ParquetCompression::Uncompressed)
        .with_statistics(polars::prelude::StatisticsOptions::empty())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs::File;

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
        let cache = Cache::open(dir.path()).unwrap().proving(Proof::SidecarKey);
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
        let cache = Cache::open(dir.path()).unwrap().proving(Proof::SidecarKey);
        cache.put(&key(), &frame(), serde_json::Value::Null).unwrap();
        // A frame of the same shape written over the entry, behind the sidecar's back.
        let mut other = frame();
        other.replace("b", Column::new("b".into(), vec![1e300, 3.0, 5e-2, 8.0])).unwrap();
        let mut file = File::create(cache.frame_path(&key())).unwrap();
        parquet_writer(&mut file).finish(&mut other).unwrap();
        assert!(matches!(cache.get(&key()), Lookup::Corrupt(r) if r.contains("checksum")));
    }

    /// Task metadata as the plan writes it, and the key its fields hash to.
    fn task_meta(duration: f64) -> (String, serde_json::Value) {
        use crate::plan::{key_of, Field, Fields};
        let fields = Fields::from([("duration".to_string(), Field::Num(duration))]);
        let json: serde_json::Map<String, serde_json::Value> =
            fields.iter().map(|(k, v)| (k.clone(), v.to_json())).collect();
        let meta = serde_json::json!({
            "kind": "simulation",
            "model_version": crate::compute::SIMULATION.version(),
            "fields": json,
        });
        (key_of(crate::compute::SIMULATION, &fields), meta)
    }

    #[test]
    fn an_entry_must_prove_its_key() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(dir.path()).unwrap();
        let ((a, meta_a), (b, meta_b)) = (task_meta(0.5), task_meta(0.25));
        cache.put(&a, &frame(), meta_a.clone()).unwrap();
        cache.put(&b, &frame(), meta_b).unwrap();
        assert!(matches!(cache.get(&a), Lookup::Hit(_)));
        // A's metadata cannot be stored under another key, nor no metadata at all.
        assert!(cache.put(&b, &frame(), meta_a).is_err());
        assert!(cache.put(&key(), &frame(), serde_json::Value::Null).is_err());
        // A's files copied over B's.
        for path in [cache.frame_path(&a), cache.sidecar_path(&a)] {
            let name = path.file_name().unwrap().to_string_lossy().replace(&a, &b);
            fs::copy(&path, dir.path().join(name)).unwrap();
        }
        assert!(matches!(cache.get(&b), Lookup::Corrupt(r) if r.contains("written for key")));
        // And with the sidecar's key edited to B's: its fields still hash to A's.
        let text = fs::read_to_string(cache.sidecar_path(&b)).unwrap().replace(&a, &b);
        fs::write(cache.sidecar_path(&b), text).unwrap();
        assert!(matches!(cache.get(&b), Lookup::Corrupt(r) if r.contains("hash to")));
        // B's files as links to A's are not followed.
        for (from, to) in
            [(cache.frame_path(&a), cache.frame_path(&b)), (cache.sidecar_path(&a), cache.sidecar_path(&b))]
        {
            fs::remove_file(&to).unwrap();
            std::os::unix::fs::symlink(&from, &to).unwrap();
        }
        assert!(matches!(cache.get(&b), Lookup::Corrupt(r) if r.contains("symbolic link")));
    }

    #[test]
    fn non_finite_values_are_never_stored() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(dir.path()).unwrap().proving(Proof::SidecarKey);
        let mut bad = frame();
        bad.replace("b", Column::new("b".into(), vec![1.0, f64::NAN, 2.0, 3.0])).unwrap();
        let err = cache.put(&key(), &bad, serde_json::Value::Null).unwrap_err().to_string();
        assert!(err.contains("column `b` is NaN at row 1"), "{err}");
        assert!(matches!(cache.get(&key()), Lookup::Missing));
    }

    #[test]
    fn keys_that_are_not_hex_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(dir.path()).unwrap().proving(Proof::SidecarKey);
        assert!(cache.put("../escape", &frame(), serde_json::Value::Null).is_err());
    }
}
