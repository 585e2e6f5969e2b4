//! Work spread over the machine's cores on plain threads: the tasks of a run, the lookups of
//! a batch, the keys of an optimisation's generation.
//!
//! The helper threads are started once and kept, woken per call: an optimisation makes two
//! calls per generation, 2,000 in a search of 100,000 evaluations, and starting threads for
//! each cost more than the work of many (a generation of H2 candidates is half a millisecond).

use std::any::Any;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Sender};
use std::sync::{Mutex, OnceLock};

/// The cores to use, asked once (the answer reads cgroup files, and a replay asks per batch).
pub fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `f` over `items` on one plain thread a core, results in order; the first error stops
/// every thread from taking another item. Not rayon: polars runs its own rayon pool, and a
/// rayon worker blocked on it steals our next task onto the same stack, nesting one task per
/// frame chain until a study of a few hundred tasks overflows the stack.
pub fn parallel_map<T: Sync, R: Send, E: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let first_error: Mutex<Option<E>> = Mutex::new(None);
    let done: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::with_capacity(items.len()));
    let threads = cores().min(items.len()).max(1);
    let work = || {
        let mut out = Vec::new();
        while !failed.load(Ordering::SeqCst) {
            let i = next.fetch_add(1, Ordering::SeqCst);
            let Some(item) = items.get(i) else { break };
            match f(item) {
                Ok(r) => out.push((i, r)),
                Err(e) => {
                    failed.store(true, Ordering::SeqCst);
                    first_error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                }
            }
        }
        done.lock().unwrap_or_else(|p| p.into_inner()).extend(out);
    };
    // The calling thread is one of the workers (on one core, the only one).
    if threads > 1 {
        on_helpers(threads - 1, &work);
    } else {
        work();
    }
    if let Some(e) = first_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let mut done = done.into_inner().unwrap_or_else(|p| p.into_inner());
    done.sort_by_key(|(i, _)| *i);
    Ok(done.into_iter().map(|(_, r)| r).collect())
}

/// [`parallel_map`] of work that cannot fail.
pub fn parallel_each<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    match parallel_map(items, |t| Ok::<R, std::convert::Infallible>(f(t))) {
        Ok(v) => v,
        Err(never) => match never {},
    }
}

/// Runs `work` on the calling thread and on `helpers` kept threads at once, and returns when
/// every one has finished it. A worker that panicked has a bug to show: its panic is passed on
/// (after all have finished). When the kept threads are busy (a call from inside a call, or
/// from two threads at once), scoped threads are started for this call instead.
fn on_helpers(helpers: usize, work: &(dyn Fn() + Sync)) {
    static POOL: OnceLock<Mutex<Vec<Sender<Job>>>> = OnceLock::new();
    let pool = POOL.get_or_init(|| Mutex::new(start_helpers(cores().saturating_sub(1))));
    let Ok(pool) = pool.try_lock() else {
        return on_scoped_threads(helpers, work);
    };
    // SAFETY: the job is only run by helpers that received it, and each reports back after
    // its last use of `work`; below, every helper that received it is waited for before this
    // function returns or unwinds (the calling thread's own run is caught), so `work` outlives
    // every use. A helper whose thread ended drops the job unrun, which the channel reports.
    let job: &'static (dyn Fn() + Sync) = unsafe { std::mem::transmute(work) };
    let (report, reports) = channel();
    let sent = pool
        .iter()
        .take(helpers)
        .filter(|helper| helper.send(Job { work: job, report: report.clone() }).is_ok())
        .count();
    drop(report);
    let mine = catch_unwind(AssertUnwindSafe(work));
    let mut panic = mine.err();
    for _ in 0..sent {
        match reports.recv() {
            Ok(Some(p)) => panic = panic.or(Some(p)),
            Ok(None) => {}
            // Every job not yet reported was dropped unrun: nothing uses `work` any more.
            Err(_) => break,
        }
    }
    drop(pool);
    if let Some(p) = panic {
        resume_unwind(p);
    }
}

/// One call's work for a kept helper, and where it reports that it is done (with its panic).
struct Job {
    work: &'static (dyn Fn() + Sync),
    report: Sender<Option<Box<dyn Any + Send>>>,
}

/// Starts up to `n` kept helper threads (fewer where the system allows no more).
fn start_helpers(n: usize) -> Vec<Sender<Job>> {
    (0..n)
        .filter_map(|i| {
            let (send, jobs) = channel::<Job>();
            std::thread::Builder::new()
                .name(format!("worker {}", i + 1))
                .spawn(move || {
                    for job in jobs {
                        let outcome = catch_unwind(AssertUnwindSafe(job.work));
                        let _ = job.report.send(outcome.err());
                    }
                })
                .ok()
                .map(|_| send)
        })
        .collect()
}

/// [`on_helpers`] on threads started for this call.
fn on_scoped_threads(helpers: usize, work: &(dyn Fn() + Sync)) {
    std::thread::scope(|scope| {
        let started: Vec<_> = (0..helpers).map(|_| scope.spawn(work)).collect();
        let mine = catch_unwind(AssertUnwindSafe(work));
        let mut panic = mine.err();
        for h in started {
            if let Err(p) = h.join() {
                panic = panic.or(Some(p));
            }
        }
        if let Some(p) = panic {
            resume_unwind(p);
        }
    });
}
