//! Executes plans: validates every spec first (a bad spec touches nothing), looks each task
//! up in the cache, computes the missing ones in parallel (one plain thread a core, with an
//! indicatif bar),
//! assembles one `StudyOutput` per study and hands them to the reports.
//!
//! Every frame a study sees has been read back through the cache, whether it was computed
//! now or long ago, so the two cases cannot differ by a bit.

use crate::cache::{Cache, CacheError, Lookup};
use crate::compute::{Computed, TaskInput};
use crate::format::format_value;
use crate::freshness;
use crate::model::quarter_car;
use crate::parallel::{parallel_each, parallel_map};
use crate::plan::{self, task_columns, Change, Task};
use crate::results::{SeriesSource, StudyOutput};
use crate::shard::Shard;
use crate::spec::{self, SpecError};
use crate::study::{self, Failure, Study};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use polars::prelude::DataFrame;
use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Set by [`request_stop`] (the CLI's Ctrl-C handler): workers take no new task, the ones
/// in flight finish and store their result, and `run` returns [`RunError::Interrupted`].
static STOP: AtomicBool = AtomicBool::new(false);

/// Asks a `run` in progress to stop after its in-flight tasks. Returns whether a stop had
/// already been asked for (a second Ctrl-C). It holds for the rest of the process: the CLI
/// does one run per process, and a Ctrl-C that lands while specs load must not be lost.
pub fn request_stop() -> bool {
    STOP.swap(true, Ordering::SeqCst)
}

/// Whether a stop was asked for (Ctrl-C, SIGTERM, SIGHUP).
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Where a run reads and writes.
#[derive(Debug, Clone, PartialEq)]
pub struct Paths {
    /// The project root; spec files are named relative to it.
    pub root: PathBuf,
    /// Holds the study specs and `presets/`.
    pub experiments: PathBuf,
    pub cache: PathBuf,
    pub reports: PathBuf,
}

impl Paths {
    /// `experiments/`, `cache/` and `reports/` under `root`.
    pub fn at(root: &Path) -> Paths {
        Paths {
            root: root.to_path_buf(),
            experiments: root.join("experiments"),
            cache: root.join("cache"),
            reports: root.join("reports"),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error("cache: {0}")]
    Cache(#[from] CacheError),
    #[error("{study} / {label}: {message}")]
    Compute { study: String, label: String, message: String },
    #[error("reports: {0}")]
    Report(String),
    /// A command asked for something the specs do not have (a study or series name).
    #[error("{0}")]
    Usage(String),
    #[error("{missing} of the {total} tasks of `{study}` are not cached: run `inerterlab run` first")]
    NotCached { study: String, missing: usize, total: usize },
    /// Entries a read needs are there but corrupt (`run` recomputes them): each as (label,
    /// key, reason); `missing` more are not cached at all.
    #[error("{}", corrupt_message(study, corrupt, *missing, *total))]
    Corrupt { study: String, corrupt: Vec<(String, String, String)>, missing: usize, total: usize },
    /// Over the memory budget or the time limit, found before anything was computed.
    #[error(transparent)]
    Budget(#[from] crate::budget::BudgetError),
    /// Stopped by [`request_stop`]; every task finished before it is in the cache.
    #[error("interrupted: computed {computed} tasks, kept in cache")]
    Interrupted { computed: usize },
}

/// "1 of the 3 entries of `car` is corrupt: Passive inerter (key 8854db47058b: ...); run ..."
/// naming the first few.
fn corrupt_message(
    study: &str,
    corrupt: &[(String, String, String)],
    missing: usize,
    total: usize,
) -> String {
    const NAMED: usize = 3;
    let verb = if corrupt.len() == 1 { "is" } else { "are" };
    let named: Vec<String> = corrupt
        .iter()
        .take(NAMED)
        .map(|(label, key, reason)| format!("{label} (key {}: {reason})", key.get(..12).unwrap_or(key)))
        .collect();
    let more = corrupt.len().saturating_sub(NAMED);
    let more = if more > 0 { format!(" and {more} more") } else { String::new() };
    let them = if corrupt.len() == 1 && missing == 0 { "it" } else { "them" };
    let missing = if missing > 0 { format!("; {missing} more are not cached") } else { String::new() };
    format!(
        "{} of the {total} entries of `{study}` {verb} corrupt: {}{more}{missing}; `inerterlab run` recomputes {them}",
        corrupt.len(),
        named.join(", ")
    )
}

impl RunError {
    /// 2 for input the user must fix, 130 for an interrupt (as shells report SIGINT), 1 for
    /// everything else.
    pub fn exit_code(&self) -> i32 {
        match self {
            RunError::Spec(_) | RunError::Usage(_) | RunError::Budget(_) => 2,
            RunError::Interrupted { .. } => 130,
            _ => 1,
        }
    }
}

/// Loads and validates the given specs, or every `experiments/*.yaml` when none are given.
pub fn load(paths: &Paths, specs: &[PathBuf]) -> Result<Vec<Study>, SpecError> {
    let files = if specs.is_empty() { spec::default_spec_files(&paths.experiments)? } else { specs.to_vec() };
    study::load_studies(&paths.experiments, &files, &paths.root)
}

fn expected_rows(task: &Task) -> usize {
    task.kind.rows(&task.input)
}

/// Whether a frame from the cache has the shape its task produces (a long series' plot
/// subsample its columns: its rows were checked against the footer).
fn fits(task: &Task, frame: &DataFrame) -> bool {
    let names: Vec<&str> = frame.get_column_names().iter().map(|c| c.as_str()).collect();
    names == task_columns(task) && (long_series(task) || frame.height() == expected_rows(task))
}

/// Whether a task's result is a long time series: stored, checked and read back a chunk at a
/// time, only a plot subsample held ([`crate::results::LONG_SERIES_ROWS`]).
fn long_series(task: &Task) -> bool {
    series_simulation(task).is_some_and(|s| s.sample_count() >= crate::results::LONG_SERIES_ROWS)
}

/// Where a long series task's samples are read from.
fn source_of(cache: &Cache, task: &Task) -> Option<SeriesSource> {
    long_series(task).then(|| SeriesSource {
        cache: cache.clone(),
        key: task.key.clone(),
        rows: expected_rows(task),
        columns: task_columns(task),
    })
}

/// The simulation whose samples are a series task's result: what is streamed to the cache a
/// chunk at a time.
fn series_simulation(task: &Task) -> Option<&quarter_car::Simulation> {
    task.kind.series(&task.input)
}

/// A result as its row of values in `names` order.
fn into_row(computed: Computed, names: &[&str]) -> Result<Vec<f64>, String> {
    match computed {
        Computed::Row(row) => Ok(row),
        Computed::Frame(frame) => crate::cache::row_of(&frame, names),
    }
}

/// A result as stored: a row when summary-sized (`cache::packable`), else a frame.
fn into_stored(computed: Computed, names: &[&str]) -> Result<Computed, String> {
    match computed {
        Computed::Row(row) if row.len() > crate::cache::MAX_PACKED_COLUMNS => {
            Computed::Row(row).into_frame(names).map(Computed::Frame)
        }
        Computed::Frame(frame) if crate::cache::packable(&frame) => {
            crate::cache::row_of(&frame, names).map(Computed::Row)
        }
        other => Ok(other),
    }
}

/// Computes one task's frame with the model (no cache involved): a series task's whole.
pub fn compute(task: &Task) -> Result<DataFrame, String> {
    compute_result(task)?.into_frame(task_columns(task))
}

fn compute_result(task: &Task) -> Result<Computed, String> {
    task.kind.compute(&task.input).map_err(|e| e.to_string())
}

/// Simulates a series task straight into its cache entry, a chunk (a row group) at a time:
/// its samples are never all in memory. A non-finite sample is the task's error.
fn store_series(cache: &Cache, task: &Task, sim: &quarter_car::Simulation) -> Result<(), RunError> {
    let shape = crate::cache::Shape { rows: sim.sample_count(), columns: task_columns(task) };
    let simulated = cache.put_series(&task.key, shape, plan::entry_meta(task), |writer| {
        quarter_car::simulate_chunks(sim, &mut |chunk| writer.write(&chunk.columns())).map(drop)
    })?;
    simulated.map(drop).map_err(|e| compute_error(task, e.to_string()))
}

/// What `run` did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Distinct tasks computed now (including corrupt entries recomputed) and reused, an
    /// optimisation's evaluations included.
    pub computed: usize,
    pub reused: usize,
    /// Keys whose entries were corrupt, and why.
    pub corrupt: Vec<(String, String)>,
    pub outputs: Vec<StudyOutput>,
    /// The other studies of `experiments/` in the reports of the specs run, read back from
    /// the cache to render those reports whole (empty for a whole-project run).
    pub companions: Vec<StudyOutput>,
    pub reports: Vec<PathBuf>,
    /// Reports rendered without some of their studies, which are not cached (or whose search
    /// has not run to its end): (report, studies missing).
    pub partial_reports: Vec<(String, Vec<String>)>,
}

/// What [`evaluate`] found and did: every task's frame, read back through the cache.
#[derive(Debug, Clone, Default)]
pub struct Evaluated {
    pub frames: HashMap<String, DataFrame>,
    /// Distinct tasks computed now (including corrupt entries recomputed) and reused.
    pub computed: usize,
    pub reused: usize,
    /// Keys whose entries were corrupt, and why.
    pub corrupt: Vec<(String, String)>,
}

/// How [`evaluate`] shows its progress.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// Nothing.
    Quiet,
    /// An indicatif bar on a terminal, nothing otherwise (an interactive `run`).
    Bar,
    /// The bar on a terminal; otherwise a plain line on stderr now and then, prefixed (a
    /// batch job's log).
    Lines(String),
}

/// Looks every task up in `cache` and computes the missing ones (in parallel, within the
/// memory budget, stopping at Ctrl-C), storing each: the frames of all of them, keyed by task
/// key. Duplicated keys are computed once. The batch entry point of the pipeline, for `run`,
/// its shards and studies that compute in rounds.
pub fn evaluate(cache: &Cache, tasks: &[&Task], progress: Progress) -> Result<Evaluated, RunError> {
    evaluate_within(cache, tasks, progress, &BTreeMap::new())
}

/// Study names to their spec's `budget:` (seconds), for [`evaluate_within`].
pub fn budgets(studies: &[Study]) -> BTreeMap<String, f64> {
    studies.iter().filter_map(|s| Some((s.name.clone(), s.budget?))).collect()
}

/// [`evaluate`], holding the studies named in `budgets` to their own time budgets instead
/// of the run's limit (`budget::check`).
pub fn evaluate_within(
    cache: &Cache,
    tasks: &[&Task],
    progress: Progress,
    budgets: &BTreeMap<String, f64>,
) -> Result<Evaluated, RunError> {
    let mut unique: BTreeMap<&str, &Task> = BTreeMap::new();
    for &task in tasks {
        unique.entry(task.key.as_str()).or_insert(task);
    }
    let unique: Vec<&Task> = unique.into_values().collect();
    let looked_up: Vec<(&Task, Lookup)> = parallel_each(&unique, |t| (*t, lookup(cache, t)));
    let mut frames: HashMap<String, DataFrame> = HashMap::new();
    let mut missing = Vec::new();
    let mut corrupt = Vec::new();
    for (task, found) in looked_up {
        match found {
            Lookup::Hit(frame) => {
                frames.insert(task.key.clone(), frame);
            }
            Lookup::Missing => missing.push(task),
            Lookup::Corrupt(reason) => {
                corrupt.push((task.key.clone(), reason));
                missing.push(task);
            }
        }
    }
    let reused = frames.len();
    // Refused whole before anything is computed when over budget; then tasks start only
    // while their estimated memory fits beside those in flight.
    let estimate = crate::budget::check(unique.iter().copied(), &missing, budgets)?;
    crate::budget::check_disk(&missing, crate::budget::free_disk(cache.dir()))?;
    let gate = crate::budget::Gate::new(estimate.held);
    let bar = Ticker::new(missing.len(), progress);
    let packer = Packer::new(cache);
    let computed = compute_and_store(cache, &missing, Some(&gate), Some(&bar), &packer);
    bar.finish();
    let computed = read_back(packer, computed)?;
    let computed_count = computed.len();
    for (task, result) in computed {
        let frame = result.into_frame(task_columns(task)).map_err(|m| compute_error(task, m))?;
        frames.insert(task.key.clone(), frame);
    }
    Ok(Evaluated { frames, computed: computed_count, reused, corrupt })
}

/// Computes `missing` in parallel and stores each result: summary-sized ones through
/// `packer` (which stores them a pack at a time), the rest as loose entries; every task with
/// its result (a row or a frame; loose ones as read back). What was computed is kept whatever
/// stopped the batch; an interruption counts the loose entries stored, to which the packer
/// adds its own. `gate` holds each task to the memory budget, `bar` ticks as each finishes.
fn compute_and_store<'t>(
    cache: &Cache,
    missing: &[&'t Task],
    gate: Option<&crate::budget::Gate>,
    bar: Option<&Ticker>,
    packer: &Packer<'_>,
) -> Result<Vec<(&'t Task, Computed)>, RunError> {
    let stored = AtomicUsize::new(0);
    let computed = parallel_map(missing, |&task| {
        if stop_requested() {
            return Err(RunError::Interrupted { computed: 0 });
        }
        let _memory = gate.map(|g| g.enter(task));
        if let Some(sim) = series_simulation(task) {
            store_series(cache, task, sim)?;
            if let Some(bar) = bar {
                bar.tick();
            }
            stored.fetch_add(1, Ordering::SeqCst);
            return match lookup(cache, task) {
                Lookup::Hit(frame) => Ok((task, Computed::Frame(frame))),
                Lookup::Missing => {
                    Err(compute_error(task, "the entry vanished right after it was written".into()))
                }
                Lookup::Corrupt(reason) => {
                    Err(compute_error(task, format!("the entry just written reads back corrupt: {reason}")))
                }
            };
        }
        let names = task_columns(task);
        let result = compute_result(task).and_then(|r| into_stored(r, names));
        let result = result.map_err(|message| compute_error(task, message))?;
        // A NaN or infinity is this task's error, never a stored result.
        let non_finite = match &result {
            Computed::Row(row) => crate::cache::first_non_finite_row(names, row),
            Computed::Frame(frame) => crate::cache::first_non_finite(frame),
        };
        if let Some(bad) = non_finite {
            return Err(compute_error(task, format!("non-finite result: {bad}")));
        }
        if let Some(bar) = bar {
            bar.tick();
        }
        match result {
            Computed::Row(row) => {
                packer.push(task, task_columns(task), &row)?;
                Ok((task, Computed::Row(row)))
            }
            Computed::Frame(frame) => {
                let frame = cache.put(&task.key, &frame, plan::entry_meta(task))?;
                stored.fetch_add(1, Ordering::SeqCst);
                Ok((task, Computed::Frame(frame)))
            }
        }
    });
    computed.map_err(|e| match e {
        RunError::Interrupted { .. } => RunError::Interrupted { computed: stored.load(Ordering::SeqCst) },
        e => e,
    })
}

/// Stores what `packer` still holds once `computed` is done, and gives each packed result
/// as read back from its pack; an interruption counts every result that reached the cache.
fn read_back<'t>(
    packer: Packer<'_>,
    computed: Result<Vec<(&'t Task, Computed)>, RunError>,
) -> Result<Vec<(&'t Task, Computed)>, RunError> {
    let stored = packer.flush_all();
    let (results, stored) = match (computed, stored) {
        // An interruption whose last pack could not be stored lost results: that error, not
        // a count of what was kept.
        (Err(RunError::Interrupted { computed }), Ok(stored)) => {
            return Err(RunError::Interrupted { computed: computed + stored.len() });
        }
        (Err(RunError::Interrupted { .. }), Err(e)) | (Err(e), _) | (Ok(_), Err(e)) => return Err(e),
        (Ok(results), Ok(stored)) => (results, stored),
    };
    let mut rows: HashMap<String, Vec<f64>> = stored.into_iter().collect();
    results
        .into_iter()
        .map(|(task, result)| match result {
            Computed::Row(_) => match rows.remove(&task.key) {
                Some(row) => Ok((task, Computed::Row(row))),
                None => Err(compute_error(task, "its pack was not stored".into())),
            },
            frame => Ok((task, frame)),
        })
        .collect()
}

/// Gathers summary-sized results and stores them a pack at a time: every [`PACK_BATCH`]
/// results or [`PACK_EVERY`], and whatever is left when its owner flushes it (a run's batch
/// of tasks, or an optimisation's whole search), so a killed run loses at most that much.
/// Packs are written on a thread of their own, beside the computing: an optimisation's
/// serial steps (selection, bookkeeping) leave a core free for it. Every row stored comes back
/// as read from its pack.
struct Packer<'c> {
    cache: &'c Cache,
    /// Results not stored yet, and when the last pack was stored.
    pending: Mutex<(Vec<Pending>, Instant)>,
    /// The thread storing packs, `None` where none could be started (they are stored inline).
    writer: Option<Writer>,
    /// The first error in storing a pack, for the next `push` (or `flush_all`) to report.
    failure: std::sync::Arc<Mutex<Option<RunError>>>,
    /// Each stored result's key and row, as read back (inline storing).
    done: Mutex<Vec<(String, Vec<f64>)>>,
}

/// The pack-writing thread: batches in, each stored result's key and row (as read back) out.
struct Writer {
    batches: std::sync::mpsc::Sender<Vec<Pending>>,
    thread: std::thread::JoinHandle<Vec<(String, Vec<f64>)>>,
}

/// A result waiting for its pack: its key, columns and row, and its task's metadata in the
/// parts a pack splits, listed on the core that computed it.
struct Pending {
    key: String,
    columns: &'static [&'static str],
    row: Vec<f64>,
    meta: plan::EntryParts,
}

const PACK_BATCH: usize = 4096;
const PACK_EVERY: Duration = Duration::from_secs(2);

impl<'c> Packer<'c> {
    fn new(cache: &'c Cache) -> Packer<'c> {
        let failure = std::sync::Arc::new(Mutex::new(None));
        let (batches, queue) = std::sync::mpsc::channel::<Vec<Pending>>();
        let (writer_cache, writer_failure) = (cache.clone(), failure.clone());
        let thread = std::thread::Builder::new().name("pack writer".into()).spawn(move || {
            // A low priority (on Linux a thread's nice value is its own; best effort): packs
            // are written mostly with the cores the computing leaves idle, yet still get a
            // share while every core computes (at nice 19, about 1.5 % of one).
            // SAFETY: setpriority only reads its arguments.
            let _ = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, 10) };
            let mut done = Vec::new();
            let failure = || writer_failure.lock().unwrap_or_else(|p| p.into_inner());
            for batch in queue {
                // While a failure waits to be reported, nothing more is stored. (Not locked
                // while storing: `push` looks at it after handing on each batch.)
                if failure().is_some() {
                    continue;
                }
                if let Err(e) = store_packs(&writer_cache, batch, &mut done) {
                    failure().get_or_insert(e);
                }
            }
            done
        });
        Packer {
            cache,
            pending: Mutex::new((Vec::new(), Instant::now())),
            writer: thread.ok().map(|thread| Writer { batches, thread }),
            failure,
            done: Mutex::new(Vec::new()),
        }
    }

    /// Queues one result; hands the queue on to be stored when it is due. Reports a pack that
    /// could not be stored since the last call.
    fn push(&self, task: &Task, columns: &'static [&'static str], row: &[f64]) -> Result<(), RunError> {
        let pending =
            Pending { key: task.key.clone(), columns, row: row.to_vec(), meta: plan::EntryParts::of(task) };
        let batch = {
            let mut queue = self.pending.lock().unwrap_or_else(|p| p.into_inner());
            queue.0.push(pending);
            if queue.0.len() < PACK_BATCH && queue.1.elapsed() < PACK_EVERY {
                return Ok(());
            }
            queue.1 = Instant::now();
            std::mem::take(&mut queue.0)
        };
        self.store(batch)?;
        match self.failure.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Stores `batch` on the writer thread, or here where there is none.
    fn store(&self, batch: Vec<Pending>) -> Result<(), RunError> {
        let batch = match &self.writer {
            Some(writer) => match writer.batches.send(batch) {
                Ok(()) => return Ok(()),
                // The writer is gone (it panicked): stored here instead.
                Err(std::sync::mpsc::SendError(batch)) => batch,
            },
            None => batch,
        };
        store_packs(self.cache, batch, &mut self.done.lock().unwrap_or_else(|p| p.into_inner()))
    }

    /// Stores what is queued and waits for the writer; every result stored by this packer,
    /// as read back, or the error that stopped a pack being stored.
    fn flush_all(self) -> Result<Vec<(String, Vec<f64>)>, RunError> {
        let batch = std::mem::take(&mut self.pending.lock().unwrap_or_else(|p| p.into_inner()).0);
        self.store(batch)?;
        let mut done = self.done.into_inner().unwrap_or_else(|p| p.into_inner());
        if let Some(Writer { batches, thread }) = self.writer {
            drop(batches);
            // A writer that panicked has a bug to show: pass its panic on.
            done.extend(thread.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
        }
        match self.failure.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(e) => Err(e),
            None => Ok(done),
        }
    }
}

/// A pack per set of columns, the metadata split at the inputs (`plan::entry_metas_split`);
/// each stored result's key and row, as read back, added to `done`.
fn store_packs(
    cache: &Cache,
    batch: Vec<Pending>,
    done: &mut Vec<(String, Vec<f64>)>,
) -> Result<(), RunError> {
    let mut groups: BTreeMap<&[&str], Vec<&Pending>> = BTreeMap::new();
    for pending in &batch {
        groups.entry(pending.columns).or_default().push(pending);
    }
    for (columns, group) in groups {
        let parts: Vec<&plan::EntryParts> = group.iter().map(|p| &p.meta).collect();
        let metas = plan::entry_metas_split(&parts);
        let items: Vec<(&String, &[f64])> = group.iter().map(|p| (&p.key, p.row.as_slice())).collect();
        let rows = cache.put_pack(columns, &items, &metas.common, &metas.own)?;
        done.extend(group.iter().map(|p| p.key.clone()).zip(rows));
    }
    Ok(())
}

/// Runs studies: validate all, reuse what is cached, compute the rest, render the reports.
/// Every study's output is in the summary (what `check` and `snapshot` compare).
pub fn run(paths: &Paths, specs: &[PathBuf], progress: bool) -> Result<RunSummary, RunError> {
    run_with(paths, specs, progress, false)
}

/// As [`run`], except that a whole-project run leaves alone each report that is still fresh
/// (`freshness`): its studies are neither driven, nor planned, nor read back, and their outputs
/// are not in the summary. What `inerterlab run` does.
pub fn run_leaving_fresh_reports(
    paths: &Paths,
    specs: &[PathBuf],
    progress: bool,
) -> Result<RunSummary, RunError> {
    run_with(paths, specs, progress, true)
}

fn run_with(
    paths: &Paths,
    specs: &[PathBuf],
    progress: bool,
    skip_fresh: bool,
) -> Result<RunSummary, RunError> {
    let mut studies = load(paths, specs)?;
    let cache = Cache::open(&paths.cache)?;
    // Held until the run returns: `cache gc` keeps whatever this run writes meanwhile.
    let _lease = cache.lease()?;
    // A whole-project run leaves alone each report whose inputs have not changed since it was
    // rendered (`freshness`): its studies are neither driven, nor planned, nor read back.
    let templates_dir = paths.root.join(crate::report::DEFAULT_TEMPLATES_DIR);
    // The templates are the user's input as the specs are: one that does not parse is said
    // before anything is computed, as a spec's error is (exit 2).
    if templates_dir.is_dir() {
        crate::report::render::environment(&templates_dir)
            .map_err(|e| RunError::Usage(format!("reports: {e}")))?;
    }
    let record = if specs.is_empty() {
        freshness::Record::read(&paths.cache, &paths.reports)
    } else {
        Default::default()
    };
    let record =
        if skip_fresh { record } else { freshness::Record { reports: Default::default(), ..record } };
    let report_keys =
        freshness::KeyInputs::new(&templates_dir, &paths.experiments.join("presets")).report_keys(&studies);
    let fresh = record.fresh(&report_keys, &paths.cache, &paths.reports);
    // What the fresh reports' tasks count for: the last run's own total when every report is
    // fresh, else each fresh report's distinct tasks (one shared with another is counted twice).
    let fresh_tasks: usize = if !report_keys.is_empty() && fresh.len() == report_keys.len() {
        record.tasks
    } else {
        fresh.iter().filter_map(|r| record.reports.get(r)).map(|r| r.tasks).sum()
    };
    studies.retain(|s| !fresh.contains(&s.report));
    // Iterative studies (optimisations) compute their rounds first, so their tasks are known.
    let mut driven = Tally::default();
    let mut driven_each = Vec::with_capacity(studies.len());
    for study in &mut studies {
        let t = drive(std::slice::from_mut(study), Some(&cache), true)?;
        driven.computed += t.computed;
        driven.reused += t.reused;
        driven_each.push(t.computed + t.reused);
    }
    let plans: Vec<Vec<Task>> = studies.iter().map(study::tasks).collect();
    let all: Vec<&Task> = plans.iter().flatten().collect();
    let Evaluated { frames, computed: computed_count, reused, corrupt } = evaluate_within(
        &cache,
        &all,
        if progress { Progress::Bar } else { Progress::Quiet },
        &budgets(&studies),
    )?;
    let outputs = studies
        .iter()
        .zip(&plans)
        .map(|(study, tasks)| assemble(study, tasks, &frames, Some(&cache)))
        .collect::<Result<Vec<_>, _>>()?;
    for (study, tasks) in studies.iter().zip(&plans) {
        write_index(&cache, study, tasks)?;
    }
    // A report is rendered from all its studies: those of experiments/ that share it are read
    // back from the cache when only some specs were run; those not cached are left out, and
    // the report says which (its first section's note) as the run does (`partial_reports`).
    let (companions, partial_reports) =
        if specs.is_empty() { (Vec::new(), Vec::new()) } else { report_companions(paths, &cache, &studies)? };
    let mut rendered: Vec<StudyOutput> = outputs.iter().chain(&companions).cloned().collect();
    for (report, missing) in &partial_reports {
        if let Some(first) = rendered.iter_mut().find(|o| &o.report == report) {
            let said = format!(
                "This report is partial: its studies {} are not computed yet (`inerterlab run` renders it whole).",
                missing.join(", ")
            );
            first.note = Some(match first.note.take() {
                Some(note) => format!("{said}\n\n{}", note.trim()),
                None => said,
            });
        }
    }
    let reports = render_reports(&rendered, &paths.reports, &templates_dir)?;
    let total = computed_count + driven.computed + reused + driven.reused + fresh_tasks;
    if specs.is_empty() {
        let kept = Kept { fresh: &fresh, keys: &report_keys, driven: &driven_each, total };
        record_reports(paths, record, kept, &studies, &plans, &reports);
    }
    drop(rendered);
    free_behind((studies, plans, frames));
    Ok(RunSummary {
        computed: computed_count + driven.computed,
        reused: reused + driven.reused + fresh_tasks,
        corrupt,
        outputs,
        companions,
        reports,
        partial_reports,
    })
}

/// What [`record_reports`] keeps of a run besides its studies: the reports found fresh, every
/// report's key, each study's driven evaluations, and the run's distinct tasks.
struct Kept<'a> {
    fresh: &'a std::collections::BTreeSet<String>,
    keys: &'a BTreeMap<String, String>,
    driven: &'a [usize],
    total: usize,
}

/// Records the reports a whole-project run rendered (and keeps the record of those it left
/// alone), so the next run can tell which are still fresh. A record that cannot be written
/// costs the next run its shortcut, nothing else: it is not an error.
fn record_reports(
    paths: &Paths,
    old: freshness::Record,
    kept: Kept<'_>,
    studies: &[Study],
    plans: &[Vec<Task>],
    written: &[PathBuf],
) {
    let Kept { fresh, keys, driven, total } = kept;
    let mut record = freshness::Record {
        reports: old.reports.into_iter().filter(|(r, _)| fresh.contains(r)).collect(),
        tasks: total,
        ..Default::default()
    };
    // Each report's distinct tasks: its studies' planned tasks and their searches' evaluations.
    let mut keys_of: BTreeMap<&str, HashSet<&str>> = BTreeMap::new();
    let mut evaluations: BTreeMap<&str, usize> = BTreeMap::new();
    for ((study, plan), driven) in studies.iter().zip(plans).zip(driven) {
        keys_of.entry(study.report.as_str()).or_default().extend(plan.iter().map(|t| t.key.as_str()));
        *evaluations.entry(study.report.as_str()).or_default() += driven;
    }
    let tasks = keys_of.into_iter().map(|(r, k)| (r, k.len() + evaluations.get(r).copied().unwrap_or(0)));
    for (report, count) in tasks {
        let Some(key) = keys.get(report) else { continue };
        let stem = crate::format::slug(report);
        let own: Vec<PathBuf> = written
            .iter()
            .filter(|f| {
                let rel = f.strip_prefix(&paths.reports).unwrap_or(f);
                let first = rel.components().next().map(|c| c.as_os_str().to_string_lossy().into_owned());
                first.is_some_and(|n| n == stem || n == format!("{stem}.html") || n == format!("{stem}.md"))
            })
            .cloned()
            .collect();
        if own.is_empty() {
            continue;
        }
        let files = freshness::stamps(&paths.reports, &own);
        record
            .reports
            .insert(report.to_string(), freshness::Rendered { key: key.clone(), files, tasks: count });
    }
    let _ = record.write(&paths.cache, &paths.reports);
}

/// Frees `value` on a thread of its own: the tasks and evaluations of a 100,000-evaluation
/// optimisation take a tenth of a second to free, which neither the caller nor a process
/// about to exit needs to wait for.
fn free_behind<T: Send + 'static>(value: T) {
    // Where no thread can be started (a process or thread limit), `spawn` drops the closure,
    // and `value` with it, here: no panic.
    let _ = std::thread::Builder::new().spawn(move || drop(value));
}

/// What one shard of a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardSummary {
    pub shard: Shard,
    /// Distinct tasks of the specs, and how many of them are this shard's.
    pub tasks: usize,
    pub owned: usize,
    /// Searches (iterative studies) this shard drove whole, of all the specs' searches.
    pub searches: (usize, usize),
    /// Of this shard's (a search's evaluations included): computed now (including corrupt entries recomputed) and found cached.
    pub computed: usize,
    pub reused: usize,
    pub corrupt: Vec<(String, String)>,
}

/// One shard of a run: validates every spec, then computes the missing tasks of this shard's
/// slice (by key, see [`Shard`]) into the cache, and renders nothing (a plain [`run`] after
/// the last shard renders the reports from the cache). Only the shard's own slice is looked
/// up, so its start-up is the specs and the plan, and a 1/N part of the cache's checks.
pub fn run_shard(
    paths: &Paths,
    specs: &[PathBuf],
    shard: Shard,
    progress: bool,
) -> Result<ShardSummary, RunError> {
    let mut studies = load(paths, specs)?;
    let cache = Cache::open(&paths.cache)?;
    let _lease = cache.lease()?;
    // A search (an iterative study) is one unit: each generation is bred from the last, so the
    // shard that owns the study's key drives it whole and computes its report's designs too;
    // the other shards leave it alone. Everything else is sliced task by task.
    let is_search: Vec<bool> = studies.iter().map(|s| s.kind.pending().is_some()).collect();
    let owns_search = |s: &Study| shard.owns(&search_key(s));
    let mut driven = Tally::default();
    let mut searches = (0, 0);
    for (study, &search) in studies.iter_mut().zip(&is_search) {
        if search {
            searches.1 += 1;
            if owns_search(study) {
                searches.0 += 1;
                let t = drive(std::slice::from_mut(study), Some(&cache), true)?;
                driven.computed += t.computed;
                driven.reused += t.reused;
            }
        }
    }
    let plans: Vec<Vec<Task>> = studies.iter().map(study::tasks).collect();
    let mut unique: BTreeMap<&str, (&Task, bool)> = BTreeMap::new();
    for ((study, plan), &search) in studies.iter().zip(&plans).zip(&is_search) {
        for task in plan {
            let mine = if search { owns_search(study) } else { shard.owns(&task.key) };
            let entry = unique.entry(task.key.as_str()).or_insert((task, false));
            entry.1 |= mine;
        }
    }
    let owned: Vec<&Task> = unique.values().filter(|(_, mine)| *mine).map(|(t, _)| *t).collect();
    let progress = if progress { Progress::Lines(format!("shard {shard}: ")) } else { Progress::Quiet };
    let done = evaluate_within(&cache, &owned, progress, &budgets(&studies))?;
    Ok(ShardSummary {
        shard,
        tasks: unique.len(),
        owned: owned.len(),
        searches,
        computed: done.computed + driven.computed,
        reused: done.reused + driven.reused,
        corrupt: done.corrupt,
    })
}

/// The key a search is assigned to a shard by: its name and its spec's bytes (every shard
/// reads the same specs, so all agree on the owner).
fn search_key(study: &Study) -> String {
    let mut h = blake3::Hasher::new();
    h.update(study.name.as_bytes());
    h.update(b"\0");
    h.update(study.spec_hash.as_bytes());
    h.finalize().to_hex().to_string()
}

/// What one study's drive keeps from batch to batch: the packer its evaluations wait in
/// until a pack is due (a pack of a few thousand evaluations, not one of each generation's
/// hundred: each pack costs two files, a Parquet encoding and a read back), and the rows it
/// computed, since a candidate seen again may be in a pack not yet written.
struct Drive<'c> {
    packer: Packer<'c>,
    computed: FxHashMap<String, Result<Vec<f64>, Failure>>,
}

/// One batch of an iterative study (an optimisation's generation): each task read from the
/// cache (or this drive's own results), or computed in parallel and stored when `compute`
/// (nothing else of `run` applies: no reports, no index). Each task's one row of values
/// ([`task_columns`] order), or its [`Failure`], in task order, the same task listed twice
/// computed once; `None` when `compute` is false and any is not cached (or there is no
/// cache). Every task must be summary-sized (one row).
fn evaluate_batch(
    drive: Option<&mut Drive<'_>>,
    tasks: &[Task],
    compute: bool,
    tally: &mut Tally,
) -> Result<Option<Vec<study::TaskOutcome>>, RunError> {
    let Some(drive) = drive else { return Ok(None) };
    let cache = drive.packer.cache;
    if let Some(t) = tasks.iter().find(|t| expected_rows(t) != 1) {
        return Err(compute_error(t, "a batch of an iterative study takes one-row tasks only".into()));
    }
    // Keys are blake3 digests, so a cheap hash spreads them as well as SipHash would: a
    // search looks each of its 100,000 up several times.
    let mut seen: FxHashSet<&str> = FxHashSet::default();
    let unique: Vec<&Task> = tasks.iter().filter(|t| seen.insert(t.key.as_str())).collect();
    let shape = |t: &Task| crate::cache::Shape { rows: 1, columns: task_columns(t) };
    // Read without a frame each (a replay through the cache reads 100,000 of them), on this
    // thread: a generation's hundred lookups cost less than starting one to share them.
    let known = &drive.computed;
    let failure_shape = crate::cache::Shape { rows: 1, columns: &Failure::COLUMNS };
    let mut rows: FxHashMap<&str, Result<Vec<f64>, Failure>> = FxHashMap::default();
    let mut missing = Vec::new();
    for task in unique {
        let found = match known.get(&task.key) {
            Some(row) => Some(row.clone()),
            None => match cache.get_row(&task.key, shape(task)) {
                Lookup::Hit(row) => Some(Ok(row)),
                // Not a result: perhaps the failure this candidate met before.
                _ => match cache.get_row(&task.key, failure_shape) {
                    Lookup::Hit(row) => row.first().copied().and_then(Failure::from_code).map(Err),
                    _ => None,
                },
            },
        };
        match found {
            Some(row) => drop(rows.insert(task.key.as_str(), row)),
            None => missing.push(task),
        }
    }
    if !missing.is_empty() && !compute {
        return Ok(None);
    }
    tally.reused += rows.len();
    let computed = compute_candidates(&missing, &drive.packer)?;
    tally.computed += computed.len();
    for (task, outcome) in computed {
        drive.computed.insert(task.key.clone(), outcome);
    }
    let row = |t: &Task| rows.get(t.key.as_str()).or_else(|| drive.computed.get(&t.key)).cloned();
    Ok(Some(tasks.iter().filter_map(row).collect()))
}

/// Computes the candidates of an iterative batch not cached, each stored in a pack: its row,
/// or, where its model fails (an unstable network, a solver that gives up, a non-finite
/// metric), that [`Failure`] as a one-value entry. A failed candidate is the search's
/// infeasible design, not the run's error.
fn compute_candidates<'t>(
    missing: &[&'t Task],
    packer: &Packer<'_>,
) -> Result<Vec<(&'t Task, study::TaskOutcome)>, RunError> {
    parallel_map(missing, |&task| {
        if stop_requested() {
            return Err(RunError::Interrupted { computed: 0 });
        }
        let names = task_columns(task);
        let outcome = match &*task.input {
            TaskInput::Linear(m) => m.compute().map_err(|e| {
                use crate::model::{linear::LinearError, strut::StrutError};
                match e {
                    // A strut without a static path (no spring) or joining nothing leaves the
                    // body a mode at zero frequency that never decays: unstable, not a failure
                    // of the solver.
                    LinearError::NotStable { .. }
                    | LinearError::Strut(StrutError::NoStaticStiffness | StrutError::Decoupled) => {
                        Failure::Unstable
                    }
                    _ => Failure::Solver,
                }
            }),
            _ => compute_result(task).and_then(|r| into_row(r, names)).map_err(|_| Failure::Solver),
        };
        let outcome = match outcome {
            Ok(row) if crate::cache::first_non_finite_row(names, &row).is_some() => Err(Failure::NonFinite),
            other => other,
        };
        match &outcome {
            Ok(row) => packer.push(task, names, row)?,
            Err(failure) => packer.push(task, &Failure::COLUMNS, &[failure.code()])?,
        }
        Ok((task, outcome))
    })
}

/// Runs the iterative studies (optimisations) of `studies` through [`evaluate_batch`], so that
/// their tasks are known: computing what is missing when `compute`, else as far as the cache
/// goes (what `plan`, `results` and `cache gc` see). Whatever stops a study's search, what it
/// computed is stored before this returns.
fn drive(studies: &mut [Study], cache: Option<&Cache>, compute: bool) -> Result<Tally, RunError> {
    check_searches(studies, cache, compute)?;
    drive_unchecked(studies, cache, compute)
}

/// Refuses searches over the budgets before any of them runs (`budget::check_searches`):
/// sized whole first; when that is over the time limit or the disk and the cache may hold
/// part of them, sized again less what it holds (a read-only drive, what `plan` sees).
fn check_searches(studies: &mut [Study], cache: Option<&Cache>, compute: bool) -> Result<(), RunError> {
    use crate::budget::{BudgetError, Search};
    // `cached`: less what a read-only drive found (a search's evaluations seen so far are
    // its `total` less its `missing`, for either algorithm; `None`, driven to its end).
    let sized = |studies: &[Study], cached: bool| -> Vec<Search> {
        let searches = studies.iter().filter_map(|s| Some((s, s.kind.search_size(&s.name)?)));
        searches
            .map(|(s, study::SearchSize { evaluations, like, .. })| {
                let missing = match (cached, s.kind.pending()) {
                    (false, _) => evaluations,
                    (true, None) => 0,
                    (true, Some((missing, total))) => evaluations.saturating_sub(total - missing),
                };
                Search { study: s.name.clone(), evaluations, missing, like, budget: s.budget }
            })
            .collect()
    };
    let whole = sized(studies, false);
    if whole.is_empty() {
        return Ok(());
    }
    let free = cache.and_then(|c| crate::budget::free_disk(c.dir()));
    match crate::budget::check_searches(&whole, compute, free) {
        Ok(()) => return Ok(()),
        Err(e @ BudgetError::Memory { .. }) => return Err(e.into()),
        Err(e) if cache.is_none() => return Err(e.into()),
        Err(_) => {}
    }
    drive_unchecked(studies, cache, false)?;
    Ok(crate::budget::check_searches(&sized(studies, true), compute, free)?)
}

/// [`drive`] without its budget check.
fn drive_unchecked(studies: &mut [Study], cache: Option<&Cache>, compute: bool) -> Result<Tally, RunError> {
    let mut tally = Tally::default();
    for s in studies {
        let name = s.name.clone();
        let mut failed = None;
        let mut drive = cache.map(|c| Drive { packer: Packer::new(c), computed: FxHashMap::default() });
        let mut short = false;
        s.kind.drive(&name, &mut |tasks| {
            let rows = evaluate_batch(drive.as_mut(), tasks, compute, &mut tally).unwrap_or_else(|e| {
                failed = Some(e);
                None
            });
            short |= rows.is_none();
            rows
        });
        if short && failed.is_none() {
            tally.short.push(name.clone());
        }
        let stored = drive.map(|d| d.packer.flush_all()).transpose();
        match (failed, stored) {
            // As in `read_back`: a last pack that could not be stored is the error.
            (Some(RunError::Interrupted { computed }), Ok(stored)) => {
                let packed = stored.map_or(0, |s| s.len());
                return Err(RunError::Interrupted { computed: computed + packed });
            }
            (Some(RunError::Interrupted { .. }), Err(e)) | (Some(e), _) | (None, Err(e)) => return Err(e),
            (None, Ok(_)) => {}
        }
    }
    Ok(tally)
}

/// Distinct evaluations the batches of a drive computed and read back from the cache, and
/// the studies whose search stopped at a batch the cache did not hold whole (without
/// `compute`): what they would evaluate next is unknown.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub computed: usize,
    pub reused: usize,
    pub short: Vec<String>,
}

/// The other studies of `experiments/` in the reports `studies` belong to, read back from the
/// cache; and the reports with a study not cached (or a search not run to its end), each with
/// those studies, which the report is then rendered without.
#[allow(clippy::type_complexity)]
fn report_companions(
    paths: &Paths,
    cache: &Cache,
    studies: &[Study],
) -> Result<(Vec<StudyOutput>, Vec<(String, Vec<String>)>), RunError> {
    if !paths.experiments.is_dir() {
        return Ok((Vec::new(), Vec::new()));
    }
    let touched: HashSet<&str> = studies.iter().map(|s| s.report.as_str()).collect();
    let ran: HashSet<&str> = studies.iter().map(|s| s.name.as_str()).collect();
    let mut outputs = Vec::new();
    let mut missing: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut others = load(paths, &[])?;
    others.retain(|o| touched.contains(o.report.as_str()) && !ran.contains(o.name.as_str()));
    drive(&mut others, Some(cache), false)?;
    for other in others {
        let tasks = study::tasks(&other);
        let frames: HashMap<String, DataFrame> = tasks
            .iter()
            .filter_map(|t| match lookup(cache, t) {
                Lookup::Hit(frame) => Some((t.key.clone(), frame)),
                _ => None,
            })
            .collect();
        // A search's tasks are known only as far as the cache takes it: one not run to its
        // end has no result to show, however many of its tasks are cached.
        let finished = other.kind.pending().is_none();
        if finished && tasks.iter().all(|t| frames.contains_key(&t.key)) {
            outputs.push(assemble(&other, &tasks, &frames, Some(cache))?);
        } else {
            missing.entry(other.report.clone()).or_default().push(other.name.clone());
        }
    }
    Ok((outputs, missing.into_iter().collect()))
}

/// A task that could not be computed, named by study, label and every canonical input, so
/// the failing point of a sweep can be found and rerun alone.
fn compute_error(task: &Task, message: String) -> RunError {
    let inputs: Vec<String> = task.fields().iter().map(|(path, value)| format!("{path}={value}")).collect();
    RunError::Compute {
        study: task.study.clone(),
        label: task.label.clone(),
        message: format!(
            "{message} [{} task {}: {}]",
            task.kind.as_str(),
            &task.key[..12],
            inputs.join(", ")
        ),
    }
}

/// A cache read that also checks the frame has its task's columns and row count.
fn lookup(cache: &Cache, task: &Task) -> Lookup {
    lookup_as(cache, task, true)
}

/// [`lookup`]; without `plot`, a long series is only checked whole (footer, checksum), not
/// decoded, and its hit holds no rows: for `plan`, which asks only whether it is sound.
fn lookup_as(cache: &Cache, task: &Task, plot: bool) -> Lookup {
    let shape = crate::cache::Shape { rows: expected_rows(task), columns: task_columns(task) };
    if long_series(task) {
        return match cache.series(&task.key, shape) {
            Ok(None) => Lookup::Missing,
            Ok(Some(_)) if !plot => Lookup::Hit(DataFrame::empty()),
            Ok(Some(stored)) => match crate::results::plot_rows(&stored) {
                Ok(frame) => Lookup::Hit(frame),
                Err(reason) => Lookup::Corrupt(reason),
            },
            Err(reason) => Lookup::Corrupt(reason),
        };
    }
    match cache.get_expecting(&task.key, Some(shape)) {
        Lookup::Hit(frame) if !fits(task, &frame) => Lookup::Corrupt(format!(
            "a frame of {} rows and columns {:?} does not fit a {} task",
            frame.height(),
            frame.get_column_names(),
            task.kind.as_str()
        )),
        other => other,
    }
}

/// Counts finished tasks: an indicatif bar on a terminal; in a batch job's log (no terminal,
/// [`Progress::Lines`]) a plain line at every tenth of the work or every 10 s, whichever is later.
struct Ticker {
    bar: ProgressBar,
    lines: Option<(String, Mutex<Instant>)>,
}

impl Ticker {
    fn new(len: usize, progress: Progress) -> Ticker {
        let terminal = std::io::stderr().is_terminal();
        let target = if progress != Progress::Quiet && terminal {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(Some(len as u64), target);
        if let Ok(style) =
            ProgressStyle::with_template("{prefix}{bar:40} {pos}/{len} tasks, {elapsed} elapsed, ETA {eta}")
        {
            bar.set_style(style);
        }
        let lines = match progress {
            Progress::Lines(prefix) if !terminal => {
                eprintln!("{prefix}{len} tasks to compute");
                Some((prefix, Mutex::new(Instant::now())))
            }
            Progress::Lines(prefix) => {
                bar.set_prefix(prefix);
                None
            }
            _ => None,
        };
        Ticker { bar, lines }
    }

    fn tick(&self) {
        self.bar.inc(1);
        let Some((prefix, last)) = &self.lines else { return };
        let (done, len) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let mut last = last.lock().unwrap_or_else(|p| p.into_inner());
        let step = (len / 10).max(1);
        if done == len || (done % step == 0 && last.elapsed() >= Duration::from_secs(10)) {
            *last = Instant::now();
            eprintln!("{prefix}{done}/{len} tasks, {} s", self.bar.elapsed().as_secs());
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Renders the reports of a run with the project's `templates/` (under `--root`), or the
/// built-in copies (the report module's entry point; the only place `run` knows of it).
pub fn render_reports(
    outputs: &[StudyOutput],
    reports_dir: &Path,
    templates_dir: &Path,
) -> Result<Vec<PathBuf>, RunError> {
    crate::report::render_reports_or_builtin(outputs, reports_dir, templates_dir)
        .map_err(|e| RunError::Report(e.to_string()))
}

/// The per-study index (`cache/index/<study>.json`: kind -> label -> key) that `plan` compares
/// against to say which inputs of a label changed since the last run.
fn write_index(cache: &Cache, study: &Study, tasks: &[Task]) -> Result<(), RunError> {
    let mut doc = serde_json::json!({});
    for t in tasks {
        doc[t.kind.as_str()][&t.label] = t.key.clone().into();
    }
    // The inputs each label's computation does not use, as they were (`plan` says when one
    // changes, and that the change computes nothing).
    for t in tasks {
        for (path, value) in t.input.unused_values() {
            doc[INDEX_UNUSED][&t.label][path] = value.into();
        }
    }
    // Where the spec is, so `results NAME` finds a study run from outside `experiments/`.
    if let Ok(spec) = std::path::absolute(&study.spec_path) {
        doc[INDEX_SPEC] = spec.display().to_string().into();
    }
    cache.put_index(&study.name, &doc)?;
    Ok(())
}

/// The key of a study's index that holds its spec file's path (the others are task kinds,
/// and [`INDEX_UNUSED`]).
const INDEX_SPEC: &str = "spec";

/// The key of a study's index that holds, per label, the inputs its computation does not use.
const INDEX_UNUSED: &str = "unused";

/// The inputs of `task` that its computation does not use and that changed since the run its
/// study's index recorded: each as "path before -> after (unused: because)".
fn unused_changes(index: Option<&serde_json::Map<String, serde_json::Value>>, task: &Task) -> Vec<String> {
    let Some(before) = index.and_then(|i| i.get(INDEX_UNUSED)?.get(&task.label)) else { return Vec::new() };
    let unused = task.input.unused();
    task.input
        .unused_values()
        .into_iter()
        .filter_map(|(path, now)| {
            let was = before.get(path)?.as_f64()?;
            let because = unused.iter().find(|u| u.path == path)?.because;
            (was.to_bits() != now.to_bits())
                .then(|| format!("{path} {} -> {} (unused: {because})", format_value(was), format_value(now)))
        })
        .collect()
}

/// The studies among which `results NAME` looks: the specs given, else those of
/// `experiments/`, and when `name` is in neither, the spec the cache's index recorded for it
/// (a study last run from a spec outside the project), if that file is still there.
fn find_study(paths: &Paths, name: &str, specs: &[PathBuf]) -> Result<Vec<Study>, RunError> {
    let studies =
        if specs.is_empty() && !paths.experiments.is_dir() { Vec::new() } else { load(paths, specs)? };
    if !specs.is_empty() || studies.iter().any(|s| s.name == name) {
        return Ok(studies);
    }
    let recorded = Cache::open_existing(&paths.cache)?
        .and_then(|c| c.index(name))
        .and_then(|index| index.get(INDEX_SPEC)?.as_str().map(PathBuf::from))
        .filter(|spec| spec.is_file());
    match recorded {
        Some(spec) => {
            let found = load(paths, std::slice::from_ref(&spec))?;
            Ok(if found.iter().any(|s| s.name == name) { found } else { studies })
        }
        None => Ok(studies),
    }
}

/// One study's output read back from the cache, computing nothing: the numbers `results`
/// prints are the ones the report shows. The study is looked up by name among `specs` (else
/// `experiments/`'s, else the spec the cache's index recorded for it); every task must
/// already be cached (`run` first).
pub fn cached_output(paths: &Paths, name: &str, specs: &[PathBuf]) -> Result<StudyOutput, RunError> {
    let mut studies = find_study(paths, name, specs)?;
    let Some(study) = studies.iter_mut().find(|s| s.name == name) else {
        let known: Vec<&str> = studies.iter().map(|s| s.name.as_str()).collect();
        let hint = crate::spec::schema::did_you_mean(name, known.iter().copied())
            .map_or_else(String::new, |s| format!("did you mean `{s}`? "));
        return Err(RunError::Usage(format!(
            "no study `{name}` in the specs; {hint}(known: {})",
            known.join(", ")
        )));
    };
    let cache = Cache::open_existing(&paths.cache)?;
    drive(std::slice::from_mut(study), cache.as_ref(), false)?;
    let study = &*study;
    if let Some((missing, total)) = study.kind.pending() {
        return Err(RunError::NotCached { study: name.to_string(), missing, total });
    }
    let tasks = study::tasks(study);
    let found: Vec<Lookup> =
        parallel_each(&tasks, |t| cache.as_ref().map_or(Lookup::Missing, |c| lookup(c, t)));
    let missing = found.iter().filter(|f| matches!(f, Lookup::Missing)).count();
    let corrupt: Vec<(String, String, String)> = tasks
        .iter()
        .zip(&found)
        .filter_map(|(t, f)| match f {
            Lookup::Corrupt(reason) => Some((t.label.clone(), t.key.clone(), reason.clone())),
            _ => None,
        })
        .collect();
    let total = tasks.len();
    if !corrupt.is_empty() {
        return Err(RunError::Corrupt { study: name.to_string(), corrupt, missing, total });
    }
    if missing > 0 {
        return Err(RunError::NotCached { study: name.to_string(), missing, total });
    }
    let frames: HashMap<String, DataFrame> = tasks
        .iter()
        .zip(found)
        .filter_map(|(t, f)| match f {
            Lookup::Hit(frame) => Some((t.key.clone(), frame)),
            _ => None,
        })
        .collect();
    assemble(study, &tasks, &frames, cache.as_ref())
}

/// One study's output from its tasks' frames (shapes and inputs as `results.rs` documents);
/// the study's kind assembles them.
fn assemble(
    study: &Study,
    tasks: &[Task],
    frames: &HashMap<String, DataFrame>,
    cache: Option<&Cache>,
) -> Result<StudyOutput, RunError> {
    let frame = |t: &Task| frames.get(&t.key).cloned().ok_or_else(|| format!("{}: no result", t.label));
    let source = |t: &Task| cache.and_then(|c| source_of(c, t));
    let a = study.kind.assemble(&study.name, tasks, &frame, &source).map_err(|message| {
        RunError::Compute { study: study.name.clone(), label: "assembling its results".into(), message }
    })?;
    Ok(StudyOutput {
        name: study.name.clone(),
        title: study.title.clone(),
        kind: study.kind_name.to_string(),
        report: study.report.clone(),
        report_title: study.report_title.clone(),
        figure: study.figure,
        note: study.note.clone(),
        spec_file: study.spec_file.clone(),
        spec_hash: study.spec_hash.clone(),
        inputs: a.inputs,
        paper: study.paper.clone(),
        series: a.series,
        summary: a.summary,
        varied: a.varied,
        views: a.views,
        companions: a.companions,
        measured_profiles: measured_profiles(tasks),
    })
}

/// The measured road profiles `tasks` simulate on, each once (by digest): what the report
/// draws, the points the simulations ran on, with no file read again.
fn measured_profiles(tasks: &[Task]) -> Vec<crate::model::road::MeasuredProfile> {
    use crate::model::road::Profile;
    let mut out: Vec<crate::model::road::MeasuredProfile> = Vec::new();
    for task in tasks {
        let (TaskInput::Simulation(sim) | TaskInput::Summary { simulation: sim, .. }) = &*task.input else {
            continue;
        };
        if let Profile::Profile(p) = &sim.road.profile {
            if !out.iter().any(|q| q.blake3 == p.blake3) {
                out.push(p.clone());
            }
        }
    }
    out
}

/// Where a planned task stands.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Cached,
    /// Never computed for this study and label.
    New,
    /// Computed before with these inputs different.
    Changed(Vec<Change>),
    /// Its entry exists but cannot be trusted.
    Corrupt(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlanItem {
    pub task: Task,
    pub status: Status,
    /// Inputs the task does not use that changed since the last run (`unused_changes`):
    /// said by `plan`, they change neither the key nor anything computed.
    pub unused: Vec<String>,
    /// An evaluation of a search (the first batch it still needs, or one the cache gave it):
    /// costed with its search ([`PlannedSearch`]), not as a task of its own.
    pub evaluation: bool,
}

/// An iterative study (an optimisation) before it runs: how big its search is, and how far
/// the cache already takes it (a read-only drive, as `run` would replay it).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedSearch {
    pub study: String,
    /// Evaluations in all: the search's cap when `capped`, else a generous typical size.
    pub evaluations: usize,
    pub capped: bool,
    /// Evaluations the cache holds that the search reaches.
    pub cached: usize,
    /// The search runs to its end from the cache alone.
    pub finished: bool,
    /// The first batch it still needs (listed as tasks): it computes at least these.
    pub next: usize,
    /// The report's designs simulated once the search ends, at most (`SearchSize::designs`).
    pub designs: usize,
    /// Of the evaluations at most still to compute: solver steps, and seconds on the run's cores.
    pub steps: f64,
    pub seconds: f64,
}

impl PlannedSearch {
    /// Evaluations at most still to compute.
    pub fn missing(&self) -> usize {
        if self.finished {
            0
        } else {
            self.evaluations.saturating_sub(self.cached).max(self.next)
        }
    }

    /// Tasks at most still to compute: the evaluations, then the report's designs (which a
    /// finished search lists as tasks of its own).
    pub fn to_compute(&self) -> usize {
        if self.finished {
            0
        } else {
            self.missing() + self.designs
        }
    }
}

/// What `plan` prints: every task, and every search sized.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub items: Vec<PlanItem>,
    pub searches: Vec<PlannedSearch>,
}

/// Each task of the specs, cached or not, and for each uncached one why. Reads only.
pub fn plan(paths: &Paths, specs: &[PathBuf]) -> Result<Vec<PlanItem>, RunError> {
    Ok(plan_with_searches(paths, specs)?.items)
}

/// [`plan`], and each search sized and costed with the budget's model (`budget::Search`).
pub fn plan_with_searches(paths: &Paths, specs: &[PathBuf]) -> Result<Plan, RunError> {
    let mut studies = load(paths, specs)?;
    let cache = Cache::open_existing(&paths.cache)?;
    drive(&mut studies, cache.as_ref(), false)?;
    // Sized while the studies still hold their searches; `cached` is filled in below.
    let threads = crate::budget::threads();
    let mut sizes: Vec<Option<(String, study::SearchSize, bool)>> = studies
        .iter()
        .map(|s| Some((s.name.clone(), s.kind.search_size(&s.name)?, s.kind.pending().is_none())))
        .collect();
    // Each study's index read once, not once a task.
    let indexes: HashMap<String, Option<serde_json::Map<String, serde_json::Value>>> = match &cache {
        None => HashMap::new(),
        Some(cache) => studies.iter().map(|s| (s.name.clone(), cache.index(&s.name))).collect(),
    };
    let parts: Vec<study::StudyTasks> = studies.into_iter().map(study::study_tasks).collect();
    let looked_up: Vec<&Task> = parts.iter().flat_map(|p| p.own.iter().chain(&p.pending)).collect();
    let mut statuses = parallel_each(&looked_up, |task| match &cache {
        None => Status::New,
        Some(cache) => match lookup_as(cache, task, false) {
            Lookup::Hit(_) => Status::Cached,
            Lookup::Corrupt(reason) => Status::Corrupt(reason),
            Lookup::Missing => {
                match previous(cache, indexes.get(task.study.as_str()).and_then(Option::as_ref), task) {
                    Some(changes) => Status::Changed(changes),
                    None => Status::New,
                }
            }
        },
    })
    .into_iter();
    drop(looked_up);
    // Moved once into the list, in plan order; the driven evaluations were read whole (hits)
    // while their optimisation was driven above. 100,000 tasks are a lot of bytes to copy.
    let mut items =
        Vec::with_capacity(parts.iter().map(|p| p.own.len() + p.driven.len() + p.pending.len()).sum());
    let mut searches = Vec::new();
    for (part, size) in parts.into_iter().zip(sizes.iter_mut()) {
        if let Some((study, size, finished)) = size.take() {
            let mut planned = PlannedSearch {
                study,
                evaluations: size.evaluations,
                capped: size.capped,
                cached: part.driven.len(),
                finished,
                next: part.pending.len(),
                designs: size.designs,
                steps: 0.0,
                seconds: 0.0,
            };
            let search = crate::budget::Search {
                study: planned.study.clone(),
                evaluations: size.evaluations,
                // The report's designs costed like its candidates (full simulations both,
                // unless the objectives are the linear model's, where they cost more).
                missing: planned.to_compute(),
                like: size.like,
                budget: None,
            };
            (_, planned.steps, planned.seconds) = search.work(threads);
            searches.push(planned);
        }
        let index = |task: &Task| indexes.get(task.study.as_str()).and_then(Option::as_ref);
        let mut looked = |task: Task, evaluation| PlanItem {
            unused: if evaluation { Vec::new() } else { unused_changes(index(&task), &task) },
            task,
            status: statuses.next().unwrap_or(Status::New),
            evaluation,
        };
        items.extend(part.own.into_iter().map(|t| looked(t, false)));
        items.extend(part.driven.into_iter().map(|task| PlanItem {
            task,
            status: Status::Cached,
            unused: Vec::new(),
            evaluation: true,
        }));
        items.extend(part.pending.into_iter().map(|t| looked(t, true)));
    }
    Ok(Plan { items, searches })
}

/// What changed since the last run of this task's study computed its label, if that run's
/// entry is still there to compare with.
fn previous(
    cache: &Cache,
    index: Option<&serde_json::Map<String, serde_json::Value>>,
    task: &Task,
) -> Option<Vec<Change>> {
    let index = index?;
    let key = index.get(task.kind.as_str())?.get(&task.label)?.as_str()?;
    let entry = cache.entry(key).ok()??;
    plan::changes_since(&entry.meta, task).filter(|c| !c.is_empty())
}

/// One line of `cache ls`.
#[derive(Debug, Clone, PartialEq)]
pub struct Listed {
    pub key: String,
    pub kind: String,
    pub study: String,
    pub label: String,
    pub rows: usize,
    pub bytes: u64,
}

pub fn cache_ls(paths: &Paths) -> Result<Vec<Listed>, RunError> {
    let Some(cache) = Cache::open_existing(&paths.cache)? else { return Ok(Vec::new()) };
    let mut out = Vec::new();
    for key in cache.keys()? {
        let entry = cache.entry(&key).ok().flatten();
        let meta = entry.as_ref().map(|e| &e.meta);
        let text = |k: &str| meta.and_then(|m| m.get(k)).and_then(|v| v.as_str()).unwrap_or("?").to_string();
        out.push(Listed {
            kind: text("kind"),
            study: text("study"),
            label: text("label"),
            rows: entry.as_ref().map_or(0, |e| e.rows),
            bytes: std::fs::metadata(cache.frame_path(&key)).map_or(0, |m| m.len()),
            key,
        });
    }
    Ok(out)
}

/// What `cache verify` found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Verified {
    /// Entries checked: every key listed, and those only a broken pack index names.
    pub entries: usize,
    /// The corrupt entries and the broken packs (`pack-<id>`), each with its reason.
    pub corrupt: Vec<(String, String)>,
    /// How many entries are corrupt, a broken pack whose index names no entry readably
    /// counted as one.
    pub corrupt_count: usize,
    /// Packs whose index is broken (each also among `corrupt`).
    pub broken_packs: usize,
}

/// Every entry checked, and every pack whose index cannot be read (its entries cannot be
/// either: as far as the index still names them, they are counted corrupt; when it names none
/// readably, the pack is).
pub fn cache_verify(paths: &Paths) -> Result<Verified, RunError> {
    let Some(cache) = Cache::open_existing(&paths.cache)? else { return Ok(Verified::default()) };
    let keys = cache.keys()?;
    let mut corrupt: Vec<(String, String)> = parallel_each(&keys, |k| match cache.verify(k) {
        Ok(true) => None,
        Ok(false) => Some((k.clone(), "missing".to_string())),
        Err(reason) => Some((k.clone(), reason)),
    })
    .into_iter()
    .flatten()
    .collect();
    let listed: HashSet<&String> = keys.iter().collect();
    let mut entries = keys.len();
    let mut corrupt_count = corrupt.len();
    let broken = cache.broken_packs();
    for pack in &broken {
        let name = &pack.name;
        let recover = "its entries read as missing: `inerterlab run` recomputes them, then `inerterlab cache gc` removes the pack";
        match &pack.keys {
            Some(named) => {
                let only_here: Vec<&String> = named.iter().filter(|k| !listed.contains(k)).collect();
                entries += only_here.len();
                corrupt_count += only_here.len();
                for key in only_here {
                    corrupt.push((key.clone(), format!("its pack {name} has a broken index")));
                }
                corrupt.push((name.clone(), format!("{}; {recover}", pack.reason)));
            }
            None => {
                corrupt_count += 1;
                corrupt.push((
                    name.clone(),
                    format!("{}; its entries cannot be listed; {recover}", pack.reason),
                ));
            }
        }
    }
    Ok(Verified { entries, corrupt, corrupt_count, broken_packs: broken.len() })
}

/// Drops the entries no current spec references: those of `experiments/` and of `specs`
/// (only those of `specs` when `only_these`, the old meaning of `gc FILE`). Refuses to run
/// when a spec is invalid, so a typo cannot empty the cache; entries a live run may be using
/// are kept (see `Cache::gc`).
pub fn cache_gc(paths: &Paths, specs: &[PathBuf]) -> Result<Vec<String>, RunError> {
    Ok(cache_gc_report(paths, specs, false)?.removed)
}

/// [`cache_gc`], `only_these` or not, with what was kept for a live run.
pub fn cache_gc_report(
    paths: &Paths,
    specs: &[PathBuf],
    only_these: bool,
) -> Result<crate::cache::GcReport, RunError> {
    let mut studies = load(paths, specs)?;
    if !specs.is_empty() && !only_these && paths.experiments.is_dir() {
        studies.extend(load(paths, &[])?);
    }
    let Some(cache) = Cache::open_existing(&paths.cache)? else { return Ok(Default::default()) };
    let replayed = drive(&mut studies, Some(&cache), false)?;
    let mut keep: HashSet<String> =
        studies.into_iter().flat_map(study::tasks_and_evaluations).map(|t| t.key).collect();
    if !replayed.short.is_empty() {
        // A search replayed only as far as the cache reads (an entry missing or corrupt) would
        // go on to candidates no one can name without computing them: nothing is proven
        // unreferenced, so every entry is kept but the corrupt ones (a run recomputes them).
        let keys = cache.keys()?;
        let intact = parallel_each(&keys, |k| cache.verify(k).is_ok().then(|| k.clone()));
        keep.extend(intact.into_iter().flatten());
    }
    let mut report = cache.gc(&keep)?;
    report.unproven = replayed.short;
    Ok(report)
}
