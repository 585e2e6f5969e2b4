//! Work spread over the machine's cores on plain threads: the tasks of a run, the lookups of
//! a batch, the keys of an optimisation's generation.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
        out
    };
    // The calling thread is one of the workers: a replay's thousand small batches spawn one
    // thread fewer each (none on one core).
    let mut done: Vec<(usize, R)> = std::thread::scope(|scope| {
        let helpers: Vec<_> = (1..threads).map(|_| scope.spawn(work)).collect();
        let mut done = work();
        // A worker that panicked has a bug to show: pass its panic on.
        for h in helpers {
            done.extend(h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
        }
        done
    });
    if let Some(e) = first_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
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
