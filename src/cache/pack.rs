//! Packs: summary-sized entries (a row of metrics, a few values) stored many to one Parquet
//! file, so 100,000 small results are a few dozen files, not 200,000. A pack is
//! `cache/pack-<id>.parquet` (the entries' rows one after another, uncompressed f64 as every
//! entry) and `cache/pack-<id>.json`, its index: the columns, each entry's key, rows and
//! checksum, and the entries' metadata (what the packed entries share stored once, each
//! entry's own part beside its key). `<id>` is the start of a blake3 over the pack's content
//! and its keys, so the same results packed twice land under one name, and a file renamed
//! to another pack's name reads as corrupt.
//!
//! Written as loose entries are: the Parquet first, then the index, each to a temp name in
//! the cache directory and renamed. A reader trusts an entry only once the whole pack decodes,
//! agrees with its index (footer, shape, pack checksum) and the entry's own rows hash to its
//! checksum; a pack that fails is corrupt for every entry in it (they are recomputed).

use super::{content_checksum_of, footer_fits, io, valid_key, Cache, CacheError, Entry};
use crate::safe_fs::{self, Links};
use polars::prelude::*;
use std::collections::HashMap;
use std::fs;
use std::path::Path;
use std::sync::{Arc, OnceLock, PoisonError, RwLock};

/// Whether a result is summary-sized, so packed: one row (a point's metrics, an evaluation's
/// objectives) of at most 64 columns. Anything longer is a series and stays a loose entry.
pub fn packable(frame: &DataFrame) -> bool {
    frame.height() == 1 && frame.width() <= MAX_PACKED_COLUMNS
}
pub const MAX_PACKED_COLUMNS: usize = 64;
pub const PACK_PREFIX: &str = "pack-";
const PACK_FORMAT: u64 = 1;

/// One entry's place in its pack.
#[derive(Debug)]
struct Slot {
    key: String,
    rows: usize,
    offset: usize,
    checksum: String,
}

/// The entries' metadata: what they share, and each entry's own part. Read from the index only
/// when asked for (`cache ls`, why a task reruns), since reading a result never needs it.
#[derive(Debug)]
struct Metas {
    common: serde_json::Value,
    own: Vec<serde_json::Value>,
}

/// A pack's index, and its columns once read and checked.
#[derive(Debug)]
pub(super) struct Pack {
    id: String,
    columns: Vec<String>,
    rows: usize,
    slots: Vec<Slot>,
    metas: OnceLock<Metas>,
    values: OnceLock<Result<Loaded, String>>,
}

/// A pack's columns once decoded and checked, with each entry's own verdict (its rows hash to
/// its checksum and are finite), found once per pack rather than at every read.
#[derive(Debug)]
struct Loaded {
    columns: Vec<Vec<f64>>,
    slot_errors: Vec<Option<String>>,
}

/// A pack index as stored (see the module's doc) without the metadata, which serde skips over
/// unparsed: a thousand indexes read in a fraction of the time.
#[derive(serde::Deserialize)]
struct IndexFile {
    format: u64,
    id: String,
    columns: Vec<String>,
    checksum: String,
    entries: Vec<IndexEntry>,
}

#[derive(serde::Deserialize)]
struct IndexEntry {
    key: String,
    rows: u64,
    checksum: String,
}

/// A pack index as written: [`IndexFile`] with the metadata, written straight from the
/// parts (a `json!` tree would copy every entry's metadata once more). Keys in sorted order,
/// as a JSON map writes them.
#[derive(serde::Serialize)]
struct IndexOut<'a, C, O> {
    checksum: &'a str,
    columns: &'a [String],
    common: &'a C,
    entries: Vec<IndexEntryOut<'a, O>>,
    format: u64,
    id: &'a str,
}

#[derive(serde::Serialize)]
struct IndexEntryOut<'a, O> {
    checksum: &'a str,
    key: &'a str,
    meta: &'a O,
    rows: usize,
}

/// The metadata part of a pack index.
#[derive(serde::Deserialize)]
struct IndexMetas {
    #[serde(default)]
    common: serde_json::Value,
    entries: Vec<EntryMeta>,
}

#[derive(serde::Deserialize)]
struct EntryMeta {
    #[serde(default)]
    meta: serde_json::Value,
}

/// Each key's copies in the packs, as (pack, slot), filed under a 64-bit digest of the key
/// so that a replay's 100,000 keys cost no allocation each; a lookup checks the whole key
/// against the slot's. Most keys have one copy, kept inline.
#[derive(Debug, Default)]
struct ByKey {
    first: HashMap<u64, (Arc<Pack>, usize)>,
    /// Copies after the first of a digest: the same key packed again, or another key with the
    /// same digest.
    more: HashMap<u64, Vec<(Arc<Pack>, usize)>>,
}

/// The digest a key is filed under: its first 16 hex digits (keys are blake3, so uniform),
/// or for a key that is not so long, the std hash of it.
fn digest(key: &str) -> u64 {
    match key.get(..16).and_then(|h| u64::from_str_radix(h, 16).ok()) {
        Some(d) => d,
        None => {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            key.hash(&mut h);
            h.finish()
        }
    }
}

impl ByKey {
    fn add(&mut self, pack: Arc<Pack>) {
        for (i, s) in pack.slots.iter().enumerate() {
            let d = digest(&s.key);
            match self.first.entry(d) {
                std::collections::hash_map::Entry::Vacant(v) => {
                    v.insert((pack.clone(), i));
                }
                std::collections::hash_map::Entry::Occupied(_) => {
                    self.more.entry(d).or_default().push((pack.clone(), i));
                }
            }
        }
    }

    /// `key`'s copies, in the order they were added.
    fn copies<'m>(&'m self, key: &'m str) -> impl Iterator<Item = &'m (Arc<Pack>, usize)> + 'm {
        let d = digest(key);
        self.first
            .get(&d)
            .into_iter()
            .chain(self.more.get(&d).into_iter().flatten())
            .filter(move |(pack, slot)| pack.slots[*slot].key == key)
    }

    /// Every key, each once.
    fn keys(&self) -> Vec<String> {
        let all = self.first.values().chain(self.more.values().flatten());
        let keys: std::collections::BTreeSet<&str> =
            all.map(|(p, slot)| p.slots[*slot].key.as_str()).collect();
        keys.into_iter().map(str::to_string).collect()
    }
}

/// Every pack of a cache directory by key, read at first use (packs written later by other
/// processes are not seen: their keys read as missing, and computing one again is harmless).
#[derive(Debug, Default)]
pub(super) struct Packs {
    by_key: OnceLock<RwLock<ByKey>>,
    /// The keys with a file of their own (a sidecar or a frame) when first asked, so a cold
    /// optimisation's 100,000 keys that are nowhere cost no file lookups each.
    loose: OnceLock<std::collections::HashSet<String>>,
}

/// The checksum binding a pack's values to its keys: blake3 over the values' checksum and
/// every (key, rows, entry checksum).
fn pack_checksum(values: &str, slots: &[Slot]) -> String {
    let mut h = blake3::Hasher::new();
    h.update(values.as_bytes());
    for s in slots {
        for part in [s.key.as_bytes(), &(s.rows as u64).to_le_bytes(), s.checksum.as_bytes()] {
            h.update(&(part.len() as u64).to_le_bytes());
            h.update(part);
        }
    }
    h.finalize().to_hex().to_string()
}

/// `common` with `own` laid over it: an entry's metadata from the parts its pack stores
/// (`plan::entry_metas_split` splits them so).
fn merge(common: &serde_json::Value, own: &serde_json::Value) -> serde_json::Value {
    match (common, own) {
        (serde_json::Value::Object(c), serde_json::Value::Object(o)) => {
            let mut out = c.clone();
            for (k, v) in o {
                let merged = match out.get(k) {
                    Some(base) => merge(base, v),
                    None => v.clone(),
                };
                out.insert(k.clone(), merged);
            }
            serde_json::Value::Object(out)
        }
        (_, o) => o.clone(),
    }
}

impl Pack {
    fn parquet_path(&self, dir: &Path) -> std::path::PathBuf {
        dir.join(format!("{PACK_PREFIX}{}.parquet", self.id))
    }

    /// Reads a pack's index; why not, for a file that is not a readable pack index.
    fn read_index(dir: &Path, id: &str) -> Result<Pack, String> {
        let bytes = index_bytes(dir, id)?;
        let index: IndexFile =
            serde_json::from_slice(&bytes).map_err(|e| format!("its index is not a pack index: {e}"))?;
        if index.format != PACK_FORMAT {
            return Err(format!("its index is of format {}, not {PACK_FORMAT}", index.format));
        }
        if index.id != id {
            return Err(format!("its index names pack {}", super::short(&index.id)));
        }
        let mut offset = 0;
        let mut slots = Vec::with_capacity(index.entries.len());
        for e in index.entries {
            if !valid_key(&e.key) {
                return Err("its index holds a key that is not lowercase hex".into());
            }
            let rows = e.rows as usize;
            slots.push(Slot { key: e.key, rows, offset, checksum: e.checksum });
            offset += rows;
        }
        // The index's own keys and checksums must hash to the name it is stored under.
        if !pack_checksum(&index.checksum, &slots).starts_with(id) {
            return Err("its index's keys and checksums do not hash to its name".into());
        }
        Ok(Pack {
            id: id.to_string(),
            columns: index.columns,
            rows: offset,
            slots,
            metas: OnceLock::new(),
            values: OnceLock::new(),
        })
    }

    /// The pack's columns, decoded and checked against the index once.
    fn values(&self, dir: &Path) -> Result<&Loaded, String> {
        let loaded = self.values.get_or_init(|| {
            let path = self.parquet_path(dir);
            let file = safe_fs::open_regular(&path, Links::Refuse).map_err(|e| format!("its pack: {e}"))?;
            let file_len = file.metadata().map_or(0, |m| m.len());
            let mut reader = ParquetReader::new(file);
            let shape = Entry {
                key: String::new(),
                rows: self.rows,
                columns: self.columns.clone(),
                checksum: String::new(),
                meta: serde_json::Value::Null,
            };
            footer_fits(&mut reader, &shape, file_len).map_err(|r| format!("its pack: {r}"))?;
            let frame = reader
                .read_parallel(ParallelStrategy::None)
                .finish()
                .map_err(|e| format!("its pack is unreadable: {e}"))?;
            let mut columns = Vec::new();
            for name in &self.columns {
                let c = frame
                    .column(name)
                    .and_then(|c| c.f64().cloned())
                    .map_err(|e| format!("its pack: {e}"))?;
                if c.null_count() > 0 || c.len() != self.rows {
                    return Err("its pack has nulls or the wrong length".into());
                }
                columns.push(c.into_no_null_iter().collect::<Vec<f64>>());
            }
            let slices: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
            let values = content_checksum_of(&self.columns, &slices);
            if !pack_checksum(&values, &self.slots).starts_with(&self.id) {
                return Err("its pack does not match its checksum".into());
            }
            let slot_errors = self.slots.iter().map(|s| slot_error(&self.columns, &columns, s)).collect();
            Ok(Loaded { columns, slot_errors })
        });
        loaded.as_ref().map_err(Clone::clone)
    }

    /// One entry's frame, its rows checked against its own checksum.
    fn frame(&self, dir: &Path, slot: usize) -> Result<DataFrame, String> {
        let loaded = self.values(dir)?;
        if let Some(reason) = &loaded.slot_errors[slot] {
            return Err(reason.clone());
        }
        let s = &self.slots[slot];
        let columns = self
            .columns
            .iter()
            .zip(&loaded.columns)
            .map(|(n, v)| Column::new(n.as_str().into(), v[s.offset..s.offset + s.rows].to_vec()))
            .collect();
        DataFrame::new(s.rows, columns).map_err(|e| e.to_string())
    }

    /// A one-row entry's values in column order, checked as [`Pack::frame`] checks, without a
    /// frame: an optimisation's replay reads 100,000 of them.
    fn row(&self, dir: &Path, slot: usize) -> Result<Vec<f64>, String> {
        let loaded = self.values(dir)?;
        if let Some(reason) = &loaded.slot_errors[slot] {
            return Err(reason.clone());
        }
        let s = &self.slots[slot];
        if s.rows != 1 {
            return Err(format!("its pack records {} rows where one belongs", s.rows));
        }
        Ok(loaded.columns.iter().map(|c| c[s.offset]).collect())
    }

    /// Whether the entry in `slot` has `shape`'s rows and columns; the reason when not.
    fn misfit(&self, slot: usize, shape: &super::Shape<'_>) -> Option<String> {
        let rows = self.slots[slot].rows;
        (rows != shape.rows || self.columns != shape.columns).then(|| {
            format!(
                "its pack records {rows} rows of {:?} where {} rows of {:?} belong",
                self.columns, shape.rows, shape.columns
            )
        })
    }

    /// The entries' metadata, read from the index at first use (null where it cannot be).
    fn metas(&self, dir: &Path) -> &Metas {
        self.metas.get_or_init(|| {
            let read =
                index_bytes(dir, &self.id).ok().and_then(|b| serde_json::from_slice::<IndexMetas>(&b).ok());
            match read.filter(|m| m.entries.len() == self.slots.len()) {
                Some(m) => Metas { common: m.common, own: m.entries.into_iter().map(|e| e.meta).collect() },
                None => Metas {
                    common: serde_json::Value::Null,
                    own: vec![serde_json::Value::Null; self.slots.len()],
                },
            }
        })
    }

    fn entry(&self, dir: &Path, slot: usize) -> Entry {
        let s = &self.slots[slot];
        let metas = self.metas(dir);
        let own = &metas.own[slot];
        Entry {
            key: s.key.clone(),
            rows: s.rows,
            columns: self.columns.clone(),
            checksum: s.checksum.clone(),
            meta: if own.is_null() { metas.common.clone() } else { merge(&metas.common, own) },
        }
    }
}

/// Why an entry's rows cannot be trusted: they do not hash to its checksum, or one is not
/// finite. `None` when they can.
fn slot_error(names: &[String], columns: &[Vec<f64>], s: &Slot) -> Option<String> {
    let parts: Vec<&[f64]> = columns.iter().map(|c| &c[s.offset..s.offset + s.rows]).collect();
    if content_checksum_of(names, &parts) != s.checksum {
        return Some("its packed rows do not match its checksum".into());
    }
    let bad = names
        .iter()
        .zip(&parts)
        .find_map(|(n, v)| v.iter().enumerate().find(|(_, x)| !x.is_finite()).map(|(row, x)| (n, row, x)));
    bad.map(|(n, row, x)| format!("it holds a non-finite value: column `{n}` is {x} at row {row}"))
}

impl Packs {
    fn map(&self, dir: &Path) -> &RwLock<ByKey> {
        self.by_key.get_or_init(|| {
            // A thousand indexes of an optimisation's generations: read on every core.
            let ids = pack_ids(dir);
            let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(ids.len().max(1));
            let packs: Vec<Pack> = std::thread::scope(|scope| {
                let chunks = ids.chunks(ids.len().div_ceil(threads).max(1));
                let readers: Vec<_> = chunks
                    .map(|chunk| {
                        scope.spawn(move || {
                            chunk.iter().filter_map(|id| Pack::read_index(dir, id).ok()).collect::<Vec<_>>()
                        })
                    })
                    .collect();
                readers.into_iter().flat_map(|r| r.join().unwrap_or_default()).collect()
            });
            let mut map = ByKey::default();
            for pack in packs {
                map.add(Arc::new(pack));
            }
            RwLock::new(map)
        })
    }

    fn slots(&self, dir: &Path, key: &str) -> Vec<(Arc<Pack>, usize)> {
        self.map(dir).read().unwrap_or_else(PoisonError::into_inner).copies(key).cloned().collect()
    }

    /// The first of `key`'s copies for which `read` gives an answer (`Some`), looked at in place:
    /// a replay looks 100,000 keys up, most with one copy.
    fn find<T>(&self, dir: &Path, key: &str, mut read: impl FnMut(&Pack, usize) -> Option<T>) -> Option<T> {
        let map = self.map(dir).read().unwrap_or_else(PoisonError::into_inner);
        let found = map.copies(key).find_map(|(pack, slot)| read(pack, *slot));
        found
    }

    pub(super) fn keys(&self, dir: &Path) -> Vec<String> {
        self.map(dir).read().unwrap_or_else(PoisonError::into_inner).keys()
    }

    /// Whether `key` had a file of its own when the directory was first listed. Entries
    /// written loose since by this process are series, never looked up as one row; by
    /// others, not seen (as their packs are not), and computing one again is harmless.
    pub(super) fn had_loose_file(&self, dir: &Path, key: &str) -> bool {
        self.loose
            .get_or_init(|| {
                fs::read_dir(dir)
                    .map(|d| {
                        d.flatten()
                            .filter_map(|e| {
                                let name = e.file_name().to_string_lossy().into_owned();
                                let stem =
                                    name.strip_suffix(".json").or_else(|| name.strip_suffix(".parquet"))?;
                                valid_key(stem).then(|| stem.to_string())
                            })
                            .collect()
                    })
                    .unwrap_or_default()
            })
            .contains(key)
    }
}

/// The bytes of pack `id`'s index.
fn index_bytes(dir: &Path, id: &str) -> Result<Vec<u8>, String> {
    let path = dir.join(format!("{PACK_PREFIX}{id}.json"));
    safe_fs::read_capped(&path, Links::Refuse, super::SIDECAR_CAP).map_err(|e| format!("its index: {e}"))
}

/// Whether pack `id`'s index reads as JSON naming a format other than this version's.
fn of_another_format(dir: &Path, id: &str) -> bool {
    let doc = index_bytes(dir, id).ok().and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok());
    doc.and_then(|d| d.get("format")?.as_u64()).is_some_and(|f| f != PACK_FORMAT)
}

/// A pack whose index cannot be read (so none of its entries can), found by
/// [`Cache::broken_packs`] for `cache verify`, which never passes over what it cannot read.
#[derive(Debug, Clone, PartialEq)]
pub struct BrokenPack {
    /// `pack-<id>`, the stem of its two files.
    pub name: String,
    pub reason: String,
    /// The keys its index still names, read as loosely as JSON allows (so as far as they are
    /// knowable: a damaged key is listed as it now reads); `None` when it is not JSON at all.
    pub keys: Option<Vec<String>>,
}

/// The ids of the pack indexes in `dir`, sorted.
fn pack_ids(dir: &Path) -> Vec<String> {
    let mut ids: Vec<String> = fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    let id = name.strip_prefix(PACK_PREFIX)?.strip_suffix(".json")?.to_string();
                    valid_key(&id).then_some(id)
                })
                .collect()
        })
        .unwrap_or_default();
    ids.sort();
    ids
}

/// What a packed key reads as: a frame, or a one-row entry's values.
pub(super) enum Found<T = DataFrame> {
    NotPacked,
    Hit(T),
    Corrupt(String),
}

impl Cache {
    /// A packed entry of `key`: the first of its copies that reads whole and, when `shape` is
    /// given, has that shape.
    pub(super) fn packed(&self, key: &str, shape: Option<&super::Shape<'_>>) -> Found {
        self.packed_as(key, shape, |pack, slot| pack.frame(&self.dir, slot))
    }

    /// [`Cache::packed`] of a one-row entry of `shape`: its values, in `shape`'s column order.
    pub(super) fn packed_row(&self, key: &str, shape: &super::Shape<'_>) -> Found<Vec<f64>> {
        self.packed_as(key, Some(shape), |pack, slot| pack.row(&self.dir, slot))
    }

    /// Whether `key` had a loose file when the cache directory was first listed.
    pub(super) fn had_loose_file(&self, key: &str) -> bool {
        self.packs.had_loose_file(&self.dir, key)
    }

    fn packed_as<T>(
        &self,
        key: &str,
        shape: Option<&super::Shape<'_>>,
        read: impl Fn(&Pack, usize) -> Result<T, String>,
    ) -> Found<T> {
        let mut reason = None;
        let hit = self.packs.find(&self.dir, key, |pack, slot| {
            if let Some(misfit) = shape.and_then(|shape| pack.misfit(slot, shape)) {
                reason = Some(misfit);
                return None;
            }
            read(pack, slot).map_err(|r| reason = Some(r)).ok()
        });
        match (hit, reason) {
            (Some(found), _) => Found::Hit(found),
            (None, Some(reason)) => Found::Corrupt(reason),
            (None, None) => Found::NotPacked,
        }
    }

    /// Every pack whose index cannot be read, with the keys it still names (see [`BrokenPack`]).
    pub fn broken_packs(&self) -> Vec<BrokenPack> {
        let keys_named = |id: &str| {
            let doc: serde_json::Value = serde_json::from_slice(&index_bytes(&self.dir, id).ok()?).ok()?;
            let entries = doc.get("entries")?.as_array()?;
            let keys = entries.iter().filter_map(|e| e.get("key")?.as_str().filter(|k| valid_key(k)));
            Some(keys.map(str::to_string).collect())
        };
        pack_ids(&self.dir)
            .into_iter()
            .filter_map(|id| {
                let reason = Pack::read_index(&self.dir, &id).err()?;
                Some(BrokenPack { name: format!("{PACK_PREFIX}{id}"), reason, keys: keys_named(&id) })
            })
            .collect()
    }

    /// The metadata of a packed entry, without reading its values.
    pub(super) fn packed_entry(&self, key: &str) -> Option<Entry> {
        self.packs.slots(&self.dir, key).first().map(|(pack, slot)| pack.entry(&self.dir, *slot))
    }

    /// Stores one-row results that share their `columns` as one pack (each a row of values in
    /// that order), their metadata given already split into what they share and each one's own
    /// part (see [`merge`]); returns each row as read back.
    pub fn put_pack(
        &self,
        columns: &[&str],
        items: &[(&String, &[f64])],
        common: &impl serde::Serialize,
        own: &[impl serde::Serialize],
    ) -> Result<Vec<Vec<f64>>, CacheError> {
        if items.is_empty() {
            return Ok(Vec::new());
        }
        if columns.len() > MAX_PACKED_COLUMNS {
            let reason =
                format!("not summary-sized: one row of at most {MAX_PACKED_COLUMNS} columns is packed");
            return Err(CacheError::Unstorable { key: items[0].0.clone(), reason });
        }
        let columns: Vec<String> = columns.iter().map(|c| c.to_string()).collect();
        let pack = self.write_pack(&columns, items.iter().copied(), common, own)?;
        (0..pack.slots.len())
            .map(|slot| {
                pack.row(&self.dir, slot).map_err(|reason| CacheError::Unstorable {
                    key: pack.slots[slot].key.clone(),
                    reason: format!("the pack just written reads back corrupt: {reason}"),
                })
            })
            .collect()
    }

    /// Writes one pack of rows of `columns`, with their metadata split into what they share
    /// and each one's own part (see [`merge`]), and makes it known to this cache. The metadata
    /// is not kept: it is read from the index when asked for, as any pack's.
    fn write_pack<'a>(
        &self,
        columns: &[String],
        items: impl Iterator<Item = (&'a String, &'a [f64])>,
        common: &impl serde::Serialize,
        own: &[impl serde::Serialize],
    ) -> Result<Arc<Pack>, CacheError> {
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
        let mut slots = Vec::new();
        for (key, row) in items {
            let unstorable = |reason: String| CacheError::Unstorable { key: key.clone(), reason };
            if !valid_key(key) {
                return Err(unstorable("a key must be lowercase hex".into()));
            }
            if row.len() != columns.len() {
                return Err(unstorable(format!("{} values for the pack's columns {columns:?}", row.len())));
            }
            if let Some(bad) = super::first_non_finite_row(columns, row) {
                return Err(unstorable(format!("a result must be finite: {bad}")));
            }
            for (into, v) in values.iter_mut().zip(row) {
                into.push(*v);
            }
            let parts: Vec<&[f64]> = row.iter().map(std::slice::from_ref).collect();
            slots.push(Slot {
                key: key.clone(),
                rows: 1,
                offset: slots.len(),
                checksum: content_checksum_of(columns, &parts),
            });
        }
        if own.len() != slots.len() {
            let reason = format!("{} metadata parts for {} results", own.len(), slots.len());
            let key = slots.first().map_or_else(String::new, |s: &Slot| s.key.clone());
            return Err(CacheError::Unstorable { key, reason });
        }
        let slices: Vec<&[f64]> = values.iter().map(Vec::as_slice).collect();
        let values_sum = content_checksum_of(columns, &slices);
        let id = pack_checksum(&values_sum, &slots)[..32].to_string();
        let rows = slots.iter().map(|s| s.rows).sum();
        let entries = slots
            .iter()
            .zip(own)
            .map(|(s, meta)| IndexEntryOut { checksum: &s.checksum, key: &s.key, meta, rows: s.rows })
            .collect();
        let index =
            IndexOut { checksum: &values_sum, columns, common, entries, format: PACK_FORMAT, id: &id };
        let unstorable =
            |reason: String| CacheError::Unstorable { key: format!("{PACK_PREFIX}{id}"), reason };
        let mut frame = DataFrame::new(
            rows,
            columns.iter().zip(values).map(|(n, v)| Column::new(n.as_str().into(), v)).collect(),
        )
        .map_err(|e| unstorable(e.to_string()))?;
        let mut bytes = Vec::new();
        super::parquet_writer(&mut bytes).finish(&mut frame).map_err(|e| unstorable(e.to_string()))?;
        // Sized for the entries up front (about 350 bytes each), not grown by doubling.
        let mut text = Vec::with_capacity(512 + 400 * slots.len());
        serde_json::to_writer(&mut text, &index).map_err(|e| unstorable(e.to_string()))?;
        let pack = Arc::new(Pack {
            id: id.clone(),
            columns: columns.to_vec(),
            rows,
            slots,
            metas: OnceLock::new(),
            values: OnceLock::new(),
        });
        // Parquet first: an index that is there has its values there.
        self.write_atomic(&pack.parquet_path(&self.dir), &bytes)?;
        self.write_atomic(&self.dir.join(format!("{PACK_PREFIX}{id}.json")), &text)?;
        self.packs.map(&self.dir).write().unwrap_or_else(PoisonError::into_inner).add(pack.clone());
        Ok(pack)
    }

    /// gc of the packs: a pack with no entry to keep is removed, one with some is rewritten
    /// with only those; packs written since `cutoff` are left whole. (removed, kept young) keys.
    pub(super) fn gc_packs(
        &self,
        keep: &std::collections::HashSet<String>,
        cutoff: std::time::SystemTime,
    ) -> Result<PacksCollected, CacheError> {
        let mut out = PacksCollected::default();
        // Kept entries whose pack is left or rewritten with them.
        let mut left = std::collections::HashSet::new();
        for id in pack_ids(&self.dir) {
            let index = self.dir.join(format!("{PACK_PREFIX}{id}.json"));
            let parquet = self.dir.join(format!("{PACK_PREFIX}{id}.parquet"));
            let is_young = [&index, &parquet]
                .iter()
                .any(|p| fs::symlink_metadata(p).and_then(|m| m.modified()).is_ok_and(|t| t >= cutoff));
            let pack = match Pack::read_index(&self.dir, &id) {
                Ok(pack) => pack,
                // An index no version can read: none of its entries can be read (a run
                // recomputes them), so the pack is removed alone, its files only (an index
                // of another format may be a newer version's, and is left).
                Err(_) if !is_young && !of_another_format(&self.dir, &id) => {
                    // What it held, as far as its index still names it (for the count gc prints).
                    let named = self.broken_packs().into_iter().find(|b| b.name.ends_with(&id));
                    let entries = named.and_then(|b| b.keys).map(|k| k.len());
                    for path in [&index, &parquet] {
                        let file = fs::symlink_metadata(path).is_ok_and(|m| !m.is_dir());
                        match fs::remove_file(path) {
                            Err(e) if file && e.kind() != std::io::ErrorKind::NotFound => {
                                return Err(io(path)(e))
                            }
                            _ => {}
                        }
                    }
                    out.broken.push((format!("{PACK_PREFIX}{id}"), entries));
                    continue;
                }
                Err(_) => continue,
            };
            let dropped: Vec<String> =
                pack.slots.iter().filter(|s| !keep.contains(&s.key)).map(|s| s.key.clone()).collect();
            let left_whole = dropped.is_empty() || is_young || pack.slots.iter().any(|s| s.rows != 1);
            if left_whole {
                // Its kept entries stay as they are (another pack's unreadable copy of one is
                // then no loss).
                left.extend(pack.slots.iter().filter(|s| keep.contains(&s.key)).map(|s| s.key.clone()));
            }
            if dropped.is_empty() {
                continue;
            }
            if is_young {
                out.young.extend(dropped);
                continue;
            }
            // Packs hold one-row entries; one that holds others (not written by this version)
            // is left whole rather than rewritten without them.
            if pack.slots.iter().any(|s| s.rows != 1) {
                continue;
            }
            // The kept entries keep their metadata parts: what all of the pack shared, the
            // kept ones share too.
            let metas = pack.metas(&self.dir);
            let (mut kept, mut own): (Vec<(String, Vec<f64>)>, Vec<serde_json::Value>) =
                (Vec::new(), Vec::new());
            for i in (0..pack.slots.len()).filter(|&i| keep.contains(&pack.slots[i].key)) {
                match pack.row(&self.dir, i) {
                    Ok(row) => {
                        left.insert(pack.slots[i].key.clone());
                        kept.push((pack.slots[i].key.clone(), row));
                        own.push(metas.own[i].clone());
                    }
                    // A kept entry that no longer reads is not carried into the new pack: it is
                    // removed (a run recomputes it), and said so.
                    Err(_) => out.corrupt.push(pack.slots[i].key.clone()),
                }
            }
            if !kept.is_empty() {
                let rows = kept.iter().map(|(k, r)| (k, r.as_slice()));
                self.write_pack(&pack.columns, rows, &metas.common, &own)?;
            }
            for path in [&index, &parquet] {
                match fs::remove_file(path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(path)(e)),
                    _ => {}
                }
            }
            out.removed.extend(dropped);
        }
        // A corrupt copy of an entry that another pack still holds is not an entry removed.
        out.corrupt.retain(|k| !left.contains(k));
        Ok(out)
    }
}

/// What [`Cache::gc_packs`] did.
#[derive(Debug, Default)]
pub(super) struct PacksCollected {
    /// Unreferenced entries removed.
    pub removed: Vec<String>,
    /// Unreferenced entries kept: their pack was written since the oldest live run began.
    pub young: Vec<String>,
    /// Referenced entries removed because their rows no longer read.
    pub corrupt: Vec<String>,
    /// Packs removed whole because their index cannot be read: `pack-<id>`, and how many
    /// entries the index still names (`None`: not even JSON).
    pub broken: Vec<(String, Option<usize>)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tasks_metadata_split_at_their_inputs_merges_back_to_each_ones() {
        use crate::compute::TaskInput;
        use crate::model::quarter_car::{Inerter, Simulation};
        use crate::plan::{entry_meta, entry_metas_split, task, EntryParts};
        let sim = |damping: f64, inertance: f64| {
            let mut s = Simulation::paper(Inerter::Passive { inertance });
            s.vehicle.suspension_damping = damping;
            TaskInput::Simulation(s)
        };
        let tasks = [
            task("a", "one".into(), 0, crate::compute::EVALUATION, sim(1500.0, 6.0)),
            task("a", "two".into(), 0, crate::compute::EVALUATION, sim(1500.0, 2.0)),
            task("a", "three".into(), 0, crate::compute::EVALUATION, sim(900.0, 6.0)),
            // -0 and 0 key alike but are written differently: never shared.
            task("a", "four".into(), 0, crate::compute::EVALUATION, sim(1500.0, -0.0)),
            task("b", "five".into(), 1, crate::compute::SIMULATION, sim(1500.0, 0.0)),
            // Other paths (no inertance): the lists no longer line up field for field.
            task(
                "a",
                "six".into(),
                0,
                crate::compute::EVALUATION,
                TaskInput::Simulation(Simulation::paper(Inerter::None)),
            ),
        ];
        let parts: Vec<EntryParts> = tasks.iter().map(EntryParts::of).collect();
        for n in 1..=tasks.len() {
            let pack: Vec<&EntryParts> = parts[..n].iter().collect();
            let split = entry_metas_split(&pack);
            // Written straight from the field lists, the text is the `Value` tree's.
            let common = serde_json::to_value(&split.common).unwrap();
            let own: Vec<serde_json::Value> =
                split.own.iter().map(|o| serde_json::to_value(o).unwrap()).collect();
            assert_eq!(serde_json::to_string(&split.common).unwrap(), common.to_string());
            for (direct, tree) in split.own.iter().zip(&own) {
                assert_eq!(serde_json::to_string(direct).unwrap(), tree.to_string());
            }
            assert_eq!(own.len(), n);
            for (t, o) in tasks.iter().zip(&own) {
                assert_eq!(merge(&common, o), entry_meta(t), "{n} tasks: {}", t.label);
            }
            if n == 3 {
                // What the three share is written once: not the two inputs that differ.
                let shared = common["fields"].as_object().unwrap();
                assert!(shared.contains_key("vehicle.sprung_mass"), "{common}");
                assert!(!shared.contains_key("vehicle.suspension_damping"), "{common}");
                assert!(!shared.contains_key("inerter.passive.inertance"), "{common}");
                assert_eq!(own[0]["fields"].as_object().unwrap().len(), 2, "{}", own[0]);
            }
        }
        assert_eq!(entry_metas_split(&[]).own.len(), 0);
    }
}
