//! Memory and time budgets, estimated before anything is computed.
//!
//! Each task's memory is estimated from its shape (samples or speeds times the bytes each
//! one costs while it is computed, stored and read back, measured with `/usr/bin/time -v` on
//! the release build and rounded up), and so is its work (solver steps and samples, at
//! measured nanoseconds each). `run` refuses a run whose estimated peak exceeds the memory
//! budget (by default half the machine's memory, `--memory` to change it) and one whose
//! estimated time exceeds the time limit unless told `--yes`; while it runs, tasks start only
//! when their estimates fit in the budget beside those in flight, so the concurrent sum stays
//! within it.
//!
//! The limits are process-wide (the CLI sets them from its flags before a run, as it does the
//! Ctrl-C flag), so library callers and tests get the defaults.

use crate::compute::cost::{Cost, TASK_OVERHEAD_BYTES};
use crate::plan::Task;
use std::collections::BTreeMap;
use std::sync::{Condvar, Mutex};

/// How much a run may use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Bytes the concurrent tasks and the kept frames may use together.
    pub memory: u64,
    /// Seconds of estimated work (on the machine's cores) a run may take without `--yes`.
    pub seconds: f64,
    /// `--yes`: the time limit is waived (the memory budget never is; raise it instead).
    pub accept_long: bool,
}

/// One hour: anything longer is more likely a typo in `max_step` or a grid than a plan.
pub const DEFAULT_SECONDS: f64 = 3600.0;

impl Default for Limits {
    fn default() -> Limits {
        Limits { memory: default_memory(), seconds: DEFAULT_SECONDS, accept_long: false }
    }
}

/// Half the machine's memory (`MemTotal` of /proc/meminfo), or 4 GiB when it cannot be read.
pub fn default_memory() -> u64 {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
        let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib * 1024)
    });
    total.map_or(4 << 30, |t| t / 2)
}

static LIMITS: Mutex<Option<Limits>> = Mutex::new(None);

/// Sets the limits of this process's runs (the CLI's `--memory` and `--yes`).
pub fn set_limits(limits: Limits) {
    *LIMITS.lock().unwrap_or_else(|p| p.into_inner()) = Some(limits);
}

/// The limits in force.
pub fn limits() -> Limits {
    LIMITS.lock().unwrap_or_else(|p| p.into_inner()).unwrap_or_default()
}

/// The estimate of one task, from its inputs alone (its computation's cost model).
pub fn cost(task: &Task) -> Cost {
    task.kind.cost(&task.input)
}

/// The estimate of a run: every task's result kept, plus the largest tasks in flight at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub tasks: usize,
    /// Bytes at the run's peak, and of it the results kept for the reports.
    pub memory: u64,
    pub held: u64,
    /// Solver steps of the tasks to compute.
    pub steps: f64,
    /// Seconds on `threads` cores.
    pub seconds: f64,
    pub threads: usize,
}

/// The cores a run computes on (one worker thread each).
pub fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Estimates a run that computes `missing` and keeps the results of `all` (cached included).
pub fn estimate<'a>(all: impl IntoIterator<Item = &'a Task>, missing: &[&Task]) -> Estimate {
    let threads = threads().min(missing.len()).max(1);
    let held: u64 = all.into_iter().map(|t| cost(t).held).sum();
    let mut peaks: Vec<u64> = missing.iter().map(|t| cost(t).peak).collect();
    peaks.sort_unstable_by(|a, b| b.cmp(a));
    let in_flight: u64 = peaks.iter().take(threads).sum();
    let costs = missing.iter().map(|t| cost(t));
    let (steps, seconds) = costs.fold((0.0, 0.0), |(s, t), c| (s + c.steps, t + c.seconds()));
    Estimate {
        tasks: missing.len(),
        memory: held + in_flight,
        held,
        steps,
        seconds: seconds / threads as f64,
        threads,
    }
}

/// Why a run was refused before it started.
#[derive(Debug, thiserror::Error)]
pub enum BudgetError {
    #[error(
        "{who}: this run needs about {} of memory ({what}), over the budget of {}; \
         shorten or thin it, or raise the budget with --memory",
        bytes(*.needed), bytes(*.budget)
    )]
    Memory {
        /// `study / label` of the largest task or search, or what holds the memory when
        /// nothing is left to compute.
        who: String,
        what: String,
        needed: u64,
        budget: u64,
    },
    #[error(
        "{study} / {label}: this run would take about {} on {threads} cores ({tasks} tasks, {steps:.3e} solver steps), \
         over {}, {advice}",
        duration(*.seconds), duration(*.limit)
    )]
    Time {
        study: String,
        label: String,
        tasks: usize,
        steps: f64,
        seconds: f64,
        limit: f64,
        threads: usize,
        /// What to do: raise the study's own `budget:`, or give it one.
        advice: &'static str,
    },
    #[error(
        "{study} / {label}: this run would write about {} to the cache, more than the {} free there \
         (less a tenth kept free); shorten or thin it, or free the disk",
        bytes(*.needed), bytes(*.free)
    )]
    Disk { study: String, label: String, needed: u64, free: u64 },
}

/// Bytes free for an unprivileged user on the file system holding `dir`, if it can be read.
pub fn free_disk(dir: &std::path::Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt as _;
    let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `path` is a NUL-terminated string and `stat` a valid out-parameter.
    if unsafe { libc::statvfs(path.as_ptr(), &mut stat) } != 0 {
        return None;
    }
    Some((stat.f_bavail as u64).saturating_mul(stat.f_frsize as u64))
}

/// Refuses a run whose results would not fit on the cache's disk (a long series is written
/// to it a chunk at a time, so the disk, not memory, bounds its length): the estimated bytes
/// of the tasks to compute against nine tenths of what is free. Names the largest task.
pub fn check_disk(missing: &[&Task], free: Option<u64>) -> Result<(), BudgetError> {
    let Some(free) = free else { return Ok(()) };
    let needed: u64 = missing.iter().map(|t| cost(t).disk).sum();
    if needed <= free / 10 * 9 {
        return Ok(());
    }
    let big = missing.iter().max_by_key(|t| cost(t).disk);
    let (study, label) = big.map_or((String::new(), String::new()), |t| (t.study.clone(), t.label.clone()));
    Err(BudgetError::Disk { study, label, needed, free })
}

/// Refuses a run over the limits in force; names its costliest task. A study named in
/// `budgets` (its spec's `budget:`, seconds) is held to that budget instead of the run's time
/// limit, and its tasks do not count against the run's.
pub fn check<'a>(
    all: impl IntoIterator<Item = &'a Task>,
    missing: &[&Task],
    budgets: &BTreeMap<String, f64>,
) -> Result<Estimate, BudgetError> {
    let limits = limits();
    let estimate = estimate(all, missing);
    if !limits.accept_long {
        for (study, &budget) in budgets {
            let own: Vec<&Task> = missing.iter().copied().filter(|t| &t.study == study).collect();
            let e = self::estimate(own.iter().copied(), &own);
            if e.seconds > budget {
                let label = own
                    .iter()
                    .max_by(|a, b| cost(a).seconds().total_cmp(&cost(b).seconds()))
                    .map_or_else(String::new, |t| t.label.clone());
                return Err(BudgetError::Time {
                    study: study.clone(),
                    label,
                    tasks: e.tasks,
                    steps: e.steps,
                    seconds: e.seconds,
                    limit: budget,
                    threads: e.threads,
                    advice: "its spec's `budget:` (seconds); raise that, or pass --yes, to run it anyway",
                });
            }
        }
    }
    let unbudgeted: Vec<&Task> =
        missing.iter().copied().filter(|t| !budgets.contains_key(&t.study)).collect();
    let timed = self::estimate(std::iter::empty(), &unbudgeted);
    let costliest = |key: fn(&Cost) -> f64| {
        missing.iter().max_by(|a, b| key(&cost(a)).total_cmp(&key(&cost(b)))).copied()
    };
    let name =
        |t: Option<&Task>| t.map_or((String::new(), String::new()), |t| (t.study.clone(), t.label.clone()));
    if estimate.memory > limits.memory {
        let big = costliest(|c| c.peak as f64);
        let (who, what) = match big {
            Some(t) => {
                let c = cost(t);
                let what = format!("its largest task {} rows at about {} at its peak", c.rows, bytes(c.peak));
                (format!("{} / {}", t.study, t.label), what)
            }
            // Nothing to compute: the cached results the run reads back are what it holds.
            None => ("the run".to_string(), "the cached results it reads back".to_string()),
        };
        return Err(BudgetError::Memory { who, what, needed: estimate.memory, budget: limits.memory });
    }
    if timed.seconds > limits.seconds && !limits.accept_long {
        let longest =
            unbudgeted.iter().max_by(|a, b| cost(a).seconds().total_cmp(&cost(b).seconds())).copied();
        let (study, label) = name(longest);
        return Err(BudgetError::Time {
            study,
            label,
            tasks: timed.tasks,
            steps: timed.steps,
            seconds: timed.seconds,
            limit: limits.seconds,
            threads: timed.threads,
            advice: "the run's limit; pass --yes, or give the study a `budget:` in seconds, to run it anyway",
        });
    }
    Ok(estimate)
}

/// Lets tasks start only while the estimated peaks of those in flight fit in the budget
/// beside the results already kept. A task larger than what is free waits for the others;
/// one alone always runs (`check` has already refused a run that cannot fit at all).
#[derive(Debug)]
pub struct Gate {
    free: Mutex<u64>,
    changed: Condvar,
    budget: u64,
}

/// Memory a task holds in a [`Gate`], given back when dropped.
#[derive(Debug)]
pub struct Permit<'a> {
    gate: &'a Gate,
    bytes: u64,
}

impl Gate {
    /// A gate over the budget in force, less `reserved` bytes (the kept results).
    pub fn new(reserved: u64) -> Gate {
        let budget = limits().memory.saturating_sub(reserved);
        Gate { free: Mutex::new(budget), changed: Condvar::new(), budget }
    }

    /// Waits until `task`'s estimated peak fits, and holds it.
    pub fn enter(&self, task: &Task) -> Permit<'_> {
        let bytes = cost(task).peak.min(self.budget);
        let mut free = self.free.lock().unwrap_or_else(|p| p.into_inner());
        while *free < bytes {
            free = self.changed.wait(free).unwrap_or_else(|p| p.into_inner());
        }
        *free -= bytes;
        Permit { gate: self, bytes }
    }
}

impl Drop for Permit<'_> {
    fn drop(&mut self) {
        *self.gate.free.lock().unwrap_or_else(|p| p.into_inner()) += self.bytes;
        self.gate.changed.notify_all();
    }
}

/// Bytes each evaluation of a search holds until its study is assembled: its row in the
/// drive's map, its task (a simulation's inputs), its record in the search. Measured with
/// `/usr/bin/time -v` (release) between 2e4 and 1e5 evaluations of an H2 NSGA-II (2.1 KB
/// each) and 1e4 and 3e4 of a time-domain one (3.0 KB each); rounded up.
pub const SEARCH_BYTES_PER_EVALUATION: u64 = 4 << 10;
/// Bytes each evaluation takes in the cache's packs (measured 350 and 470 B; rounded up).
pub const SEARCH_DISK_PER_EVALUATION: u64 = 512;

/// An iterative study's search (an optimisation), sized before it runs: at most `evaluations`
/// in all, of which `missing` are not cached, each costing about what `like` does.
#[derive(Debug, Clone)]
pub struct Search {
    pub study: String,
    pub evaluations: usize,
    pub missing: usize,
    pub like: Task,
    /// Its spec's `budget:` (seconds), held to instead of the run's time limit.
    pub budget: Option<f64>,
}

impl Search {
    /// (tasks, solver steps, seconds on `threads` cores) of its missing evaluations, each
    /// costed as `like`.
    pub fn work(&self, threads: usize) -> (usize, f64, f64) {
        let c = cost(&self.like);
        let n = self.missing as f64;
        (self.missing, n * c.steps, n * c.seconds() / threads.max(1) as f64)
    }
}

/// Refuses, before any search runs, searches over the memory budget (every evaluation is
/// held, cached or not, so all of them count) and, when they will compute (`compute`), over
/// the time limit, their specs' `budget:`s, or the cache's free disk (only the missing ones
/// count). The searches are costed as [`check`] costs tasks: `missing` tasks like `like`.
pub fn check_searches(searches: &[Search], compute: bool, free_disk: Option<u64>) -> Result<(), BudgetError> {
    let limits = limits();
    let threads = threads();
    let label = |s: &Search| format!("its search (at most {} evaluations)", s.evaluations);
    let held: u64 = searches.iter().map(|s| s.evaluations as u64 * SEARCH_BYTES_PER_EVALUATION).sum();
    let in_flight = searches.iter().map(|s| cost(&s.like).peak * threads as u64).max().unwrap_or(0);
    if held + in_flight > limits.memory {
        let big = searches.iter().max_by_key(|s| s.evaluations);
        return Err(BudgetError::Memory {
            who: big.map_or_else(|| "the searches".to_string(), |s| format!("{} / {}", s.study, label(s))),
            what: format!("{} a held evaluation", bytes(SEARCH_BYTES_PER_EVALUATION)),
            needed: held + in_flight,
            budget: limits.memory,
        });
    }
    if !compute {
        return Ok(());
    }
    let work = |s: &Search| s.work(threads);
    let time_error = |s: &Search, (tasks, steps, seconds), limit, advice| BudgetError::Time {
        study: s.study.clone(),
        label: label(s),
        tasks,
        steps,
        seconds,
        limit,
        threads,
        advice,
    };
    if !limits.accept_long {
        for s in searches {
            if let Some(budget) = s.budget.filter(|&b| work(s).2 > b) {
                let advice = "its spec's `budget:` (seconds); raise that, or pass --yes, to run it anyway";
                return Err(time_error(s, work(s), budget, advice));
            }
        }
        let unbudgeted: Vec<&Search> = searches.iter().filter(|s| s.budget.is_none()).collect();
        let total =
            unbudgeted.iter().map(|s| work(s)).fold((0, 0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2));
        if let Some(longest) = unbudgeted.iter().max_by(|a, b| work(a).2.total_cmp(&work(b).2)) {
            if total.2 > limits.seconds {
                let advice =
                    "the run's limit; pass --yes, or give the study a `budget:` in seconds, to run it anyway";
                return Err(time_error(longest, total, limits.seconds, advice));
            }
        }
    }
    let Some(free) = free_disk else { return Ok(()) };
    let needed: u64 = searches.iter().map(|s| s.missing as u64 * SEARCH_DISK_PER_EVALUATION).sum();
    match searches.iter().max_by_key(|s| s.missing) {
        Some(big) if needed > free / 10 * 9 => {
            Err(BudgetError::Disk { study: big.study.clone(), label: label(big), needed, free })
        }
        _ => Ok(()),
    }
}

/// Bytes a row of `simulate` costs: its six samples, and their CSV text.
pub const SIMULATE_BYTES_PER_ROW: u64 = 6 * 8 + 160;
/// Bytes a row of `results --frequencies` costs: its tidy row and its text (measured 706 B a
/// row, 2.26 GB resident for 3.2 million rows; rounded up).
pub const GAIN_BYTES_PER_ROW: u64 = 800;
/// Bytes a row of `inertance` costs: its state, the JSON value and its pretty text.
pub const INERTANCE_BYTES_PER_ROW: u64 = 4 * 8 + 600;

/// Refuses a one-shot command of `rows` rows at `per_row` bytes each over the memory budget.
pub fn check_rows(rows: usize, per_row: u64) -> Result<(), String> {
    let needed = (rows as u64).saturating_mul(per_row).saturating_add(TASK_OVERHEAD_BYTES);
    let budget = limits().memory;
    if needed > budget {
        return Err(format!(
            "{rows} rows need about {}, over the memory budget of {} (--memory to change it)",
            bytes(needed),
            bytes(budget)
        ));
    }
    Ok(())
}

/// Refuses a one-shot command's computation (one task, on one core) over the limits in force:
/// its peak over the memory budget, or its time over the time limit unless `--yes`.
pub fn check_command(cost: &Cost) -> Result<(), String> {
    let limits = limits();
    if cost.peak > limits.memory {
        return Err(format!(
            "this needs about {} of memory, over the budget of {} (--memory to change it)",
            bytes(cost.peak),
            bytes(limits.memory)
        ));
    }
    if cost.seconds() > limits.seconds && !limits.accept_long {
        return Err(format!(
            "this would take about {} on one core ({:.3e} solver steps), over {}; fewer or higher \
             frequencies shorten it, or pass --yes to run it anyway",
            duration(cost.seconds()),
            cost.steps,
            duration(limits.seconds)
        ));
    }
    Ok(())
}

/// Parses a `--memory` size: bytes, or with a K, M, G or T suffix (powers of 1024).
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (number, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => (&t[..i], t[i..].to_ascii_uppercase()),
        None => (t, String::new()),
    };
    let scale: u64 = match unit.trim_end_matches("IB").trim_end_matches('B') {
        "" => 1,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return Err(format!("`{text}`: the unit must be K, M, G or T")),
    };
    let value: f64 = number.trim().parse().map_err(|_| format!("`{text}` is not a size such as 8G"))?;
    let bytes = value * scale as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < 2f64.powi(63)) {
        return Err(format!("`{text}` is not a usable size"));
    }
    Ok(bytes as u64)
}

/// `1.5 GiB`, `300 MiB`, `12 KiB`.
pub fn bytes(n: u64) -> String {
    let units = [("TiB", 1u64 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (unit, size) in units {
        if n >= size {
            return format!("{:.1} {unit}", n as f64 / size as f64);
        }
    }
    format!("{n} B")
}

/// `45 s`, `12 min`, `31.0 h`.
pub fn duration(seconds: f64) -> String {
    // Two significant figures under 10 s: a plan of 0.04 s is not "0 s".
    if seconds < 1.0 {
        format!("{seconds:.2} s")
    } else if seconds < 10.0 {
        format!("{seconds:.1} s")
    } else if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gate_keeps_tasks_in_flight_within_the_budget() {
        use crate::model::quarter_car::Simulation;
        let sim =
            Simulation { duration: 10.0, ..Simulation::paper(crate::model::quarter_car::Inerter::None) };
        let task = crate::plan::Task {
            study: "s".into(),
            label: "l".into(),
            series: 0,
            kind: crate::compute::SIMULATION,
            input: Box::new(crate::compute::TaskInput::Simulation(sim)),
            key: String::new(),
            listed: Default::default(),
        };
        let peak = cost(&task).peak;
        // Room for one task and a half: the second waits for the first.
        let gate = Gate { free: Mutex::new(peak * 3 / 2), changed: Condvar::new(), budget: peak * 3 / 2 };
        let first = gate.enter(&task);
        let entered = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|s| {
            s.spawn(|| {
                let _second = gate.enter(&task);
                entered.store(true, std::sync::atomic::Ordering::SeqCst);
            });
            std::thread::sleep(std::time::Duration::from_millis(50));
            assert!(!entered.load(std::sync::atomic::Ordering::SeqCst), "two tasks over budget ran at once");
            drop(first);
        });
        assert!(entered.load(std::sync::atomic::Ordering::SeqCst));
        assert_eq!(*gate.free.lock().unwrap(), peak * 3 / 2);
    }

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse_size("8G"), Ok(8 << 30));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size("1.5k"), Ok(1536));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert!(parse_size("lots").is_err());
        assert!(parse_size("0").is_err());
        assert!(parse_size("1e300G").is_err());
        assert_eq!(bytes(3 << 29), "1.5 GiB");
    }
}
