//! Command-line interface. Thin: parse, call the library, print. Bad input exits 2 with one
//! line on stderr that names what is wrong and where.

use crate::compute::TaskInput;
use crate::format::terminal_safe as safe;
use crate::model::flywheel::{FlywheelDesign, SliderStop};
use crate::model::metrics::{MetricSettings, SignalMetrics};
use crate::model::ode::Tolerances;
use crate::model::quarter_car::{self, Inerter, Simulation, Vehicle};
use crate::model::road::Road;
use crate::run::{self as pipeline, RunError, Status};
use crate::spec::Presets;
use clap::{Parser, Subcommand, ValueEnum};
use polars::prelude::DataFrame;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(name = "inerterlab", version, about = "Variable-inertia inerter and quarter-car studies")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Format {
    Json,
    Csv,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum TableFormat {
    Csv,
    Json,
    Parquet,
}

#[derive(Subcommand)]
enum Command {
    /// Inertance of one flywheel over a list or grid of speeds (Eqs 2-8).
    Inertance {
        /// A preset (table2, table4) or a YAML file of flywheel parameters.
        #[arg(long)]
        flywheel: String,
        /// Override a parameter, e.g. --set density=8000 or --set slider_stop=slot_end (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Speeds [rad/s]: `v1,v2,...` or `from:to:step`.
        #[arg(long)]
        omega: String,
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
        /// Memory budget, e.g. 8G [default: half the machine's memory].
        #[arg(long, value_name = "SIZE")]
        memory: Option<String>,
    },
    /// One quarter-car simulation (Eqs 9-10).
    Simulate {
        /// A preset (table3), a map such as '{ preset: table3, sprung_mass: 400 }' or a YAML file
        /// of one (the spring and damper may be left out with --strut).
        #[arg(long, default_value = "table3")]
        vehicle: String,
        /// none | passive:<b kg> | variable:<preset or file.yaml>
        #[arg(long, default_value = "none")]
        inerter: String,
        /// The whole suspension as a network instead (the vehicle's spring and damper unused),
        /// e.g. '{parallel: [{spring: 22000}, {series: [{damper: 1500}, {inerter: 300}]}]}'.
        #[arg(long)]
        strut: Option<String>,
        /// Override a parameter of the variable inerter's flywheel (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// step:<height m>, or a road map as YAML, e.g. `{ speed: 20, iso8608: { class: C, seed: 1 } }`
        #[arg(long, default_value = "step:0.1")]
        road: String,
        /// [s]
        #[arg(long, default_value_t = quarter_car::DEFAULT_DURATION, allow_negative_numbers = true)]
        duration: f64,
        /// [Hz]
        #[arg(long = "sample-rate", default_value_t = quarter_car::DEFAULT_SAMPLE_RATE, allow_negative_numbers = true)]
        sample_rate: f64,
        /// Every metric over this time window only, FROM:TO [s] (JSON output).
        #[arg(long, value_name = "FROM:TO")]
        window: Option<String>,
        /// Solver relative tolerance.
        #[arg(long, default_value_t = Tolerances::default().rtol, allow_negative_numbers = true)]
        rtol: f64,
        /// Solver absolute tolerance.
        #[arg(long, default_value_t = Tolerances::default().atol, allow_negative_numbers = true)]
        atol: f64,
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
        /// Memory budget, e.g. 8G [default: half the machine's memory].
        #[arg(long, value_name = "SIZE")]
        memory: Option<String>,
    },
    /// Frequency response, modes and H2 measures (J1, J3, J5) of the linear quarter car; with
    /// a variable inerter, its describing function (simulated) at `--amplitude`.
    Response {
        /// A preset (table3), a map such as '{ preset: table3, sprung_mass: 400 }' or a YAML file
        /// of one (the spring and damper may be left out with --strut).
        #[arg(long, default_value = "table3")]
        vehicle: String,
        /// none | passive:<b kg> | variable:<flywheel preset or file> (beside the vehicle's
        /// spring and damper).
        #[arg(long)]
        inerter: Option<String>,
        /// The whole suspension as a network, e.g. '{parallel: [{spring: 22000}, {damper: 1500}]}'.
        #[arg(long)]
        strut: Option<String>,
        /// Frequencies [Hz]: `f1,f2,...` or `from:to:points` (log-spaced).
        #[arg(long, default_value = "0.1:30:200")]
        frequency: String,
        /// Road roughness of the H2 measures [m^3/cycle].
        #[arg(long, default_value_t = crate::model::linear::DEFAULT_KAPPA, allow_negative_numbers = true)]
        kappa: f64,
        /// Vehicle speed of the H2 measures [m/s].
        #[arg(long, default_value_t = crate::model::linear::DEFAULT_SPEED, allow_negative_numbers = true)]
        speed: f64,
        /// Sine road amplitude of a variable inerter's describing function [m].
        #[arg(long, default_value_t = crate::study::frequency_response::DEFAULT_AMPLITUDE, allow_negative_numbers = true)]
        amplitude: f64,
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
        /// Memory budget, e.g. 8G [default: half the machine's memory].
        #[arg(long, value_name = "SIZE")]
        memory: Option<String>,
        /// Simulate even if the describing function's estimated time exceeds an hour.
        #[arg(long)]
        yes: bool,
    },
    /// A virtual test rig: sine records of a device (noise on the force, seeded), one CSV a
    /// frequency, as `study: identification` reads them.
    Rig {
        /// The device: one element or `parallel:` of `inerter`, `damper`, `spring`, `coulomb`,
        /// `variable_inerter`, `dahl`, `bouc_wen` and a backlash in series
        /// (`{series: [{backlash: {gap: 0.001, stiffness: 2e6, damping: 20}}, {inerter: 100}]}`), e.g.
        /// '{parallel: [{inerter: 300}, {damper: 150}, {coulomb: 20}]}'.
        #[arg(long)]
        device: String,
        /// Drive frequencies [Hz], `f1,f2,...`.
        #[arg(long)]
        frequency: String,
        /// Drive amplitude [m].
        #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
        amplitude: f64,
        /// Each record's length [s].
        #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
        duration: f64,
        /// [Hz]
        #[arg(long, default_value_t = 2000.0, allow_negative_numbers = true)]
        sample_rate: f64,
        /// Standard deviation of the force noise [N].
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        noise: f64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The directory the records are written to (created when missing).
        #[arg(long)]
        output: PathBuf,
    },
    /// Each task of the specs, cached or not, and why an uncached one must be computed.
    Plan {
        /// Spec files (default: every experiments/*.yaml).
        specs: Vec<PathBuf>,
        #[command(flatten)]
        dirs: Dirs,
    },
    /// Compute the missing tasks of the specs in parallel, then render the reports.
    Run {
        /// Spec files (default: every experiments/*.yaml).
        specs: Vec<PathBuf>,
        #[command(flatten)]
        dirs: Dirs,
        /// Memory budget, e.g. 8G [default: half the machine's memory].
        #[arg(long, value_name = "SIZE")]
        memory: Option<String>,
        /// Run even if the estimated time exceeds an hour.
        #[arg(long)]
        yes: bool,
        /// Compute only the K-th of N slices (by key) of the missing tasks, render nothing:
        /// `K/N` (1 <= K <= N), or `slurm` for $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT.
        #[arg(long, value_name = "K/N|slurm")]
        shard: Option<String>,
    },
    /// Write a Slurm job array (one array task per shard) and a report job that depends on it;
    /// with --submit, submit both, wait, and report progress and failed array tasks.
    Slurm {
        /// Spec files (default: every experiments/*.yaml).
        specs: Vec<PathBuf>,
        /// Array tasks (shards).
        #[arg(long)]
        jobs: u64,
        /// Slurm partition (sbatch --partition).
        #[arg(long)]
        partition: Option<String>,
        /// Time limit of each job (sbatch --time), e.g. 1:00:00.
        #[arg(long)]
        time: Option<String>,
        /// CPUs of each array task (sbatch --cpus-per-task).
        #[arg(long)]
        cpus: Option<u32>,
        /// Submit with `sbatch --parsable` and wait for the jobs.
        #[arg(long)]
        submit: bool,
        #[command(flatten)]
        dirs: Dirs,
    },
    /// A study's results as a tidy table (one row per simulation), read from the cache.
    Results {
        /// The study's `name`.
        study: String,
        #[arg(long, value_enum, default_value = "csv")]
        format: TableFormat,
        /// Write to this file instead of standard output (required for parquet).
        #[arg(long)]
        output: Option<PathBuf>,
        /// One simulation's time series (its label, as `plan` lists it) instead of the summary.
        #[arg(long)]
        series: Option<String>,
        /// An optimisation's every evaluation, with its generation, instead of its Pareto set.
        #[arg(long, conflicts_with = "series")]
        all: bool,
        /// A frequency-response study's gains, a row per run and frequency, instead of the summary.
        #[arg(long, conflicts_with = "series")]
        frequencies: bool,
        /// An identification's fits, a row per record and model, instead of its parameters.
        #[arg(long, conflicts_with_all = ["series", "frequencies"])]
        fits: bool,
        /// Memory budget, e.g. 8G [default: half the machine's memory].
        #[arg(long, value_name = "SIZE")]
        memory: Option<String>,
        /// Spec files to find the study in (default: experiments/*.yaml, then the spec the
        /// cache last ran the study from).
        specs: Vec<PathBuf>,
        #[command(flatten)]
        dirs: Dirs,
    },
    /// Inspect or clean the result cache.
    Cache {
        #[command(subcommand)]
        action: CacheAction,
        #[command(flatten)]
        dirs: Dirs,
    },
    /// Lay out a project in DIR: experiments/ (presets, reference, an example study),
    /// templates/ and a .gitignore. Never overwrites a file.
    Init {
        /// The project folder (created if missing).
        dir: PathBuf,
    },
    /// Run every spec, then write reports/<report>.numbers.json: every number the report
    /// prints, as printed, by a stable id. Meant to be committed.
    Snapshot {
        /// Only this report (default: every report), and/or spec files to run instead of
        /// experiments/*.yaml (their reports only).
        #[arg(value_name = "REPORT|SPEC")]
        targets: Vec<String>,
        #[command(flatten)]
        dirs: Dirs,
    },
    /// Recompute the numbers (computing what is not cached; no report is written) and compare
    /// them with reports/<report>.numbers.json: exit 0 when equal, 1 with the differences.
    Check {
        /// Only this report (default: every reports/*.numbers.json), and/or spec files to run
        /// instead of experiments/*.yaml (their reports only).
        #[arg(value_name = "REPORT|SPEC")]
        targets: Vec<String>,
        /// Relative tolerance on each printed number: |after - before| <= atol + rtol |before|.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        rtol: f64,
        /// Absolute tolerance on each printed number.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        atol: f64,
        #[command(flatten)]
        dirs: Dirs,
    },
}

#[derive(Subcommand)]
enum CacheAction {
    /// Every entry: key, kind, study, label, rows, size.
    Ls,
    /// Re-read every entry and check it against its checksum; exit 1 if any is corrupt.
    Verify,
    /// Drop the entries that no spec of experiments/ (nor a given spec file) references.
    Gc {
        /// Spec files whose entries are kept too (default: only experiments/*.yaml).
        specs: Vec<PathBuf>,
        /// Keep only the entries of the given spec files, dropping the rest of experiments/'s.
        #[arg(long)]
        only_these: bool,
    },
}

/// Where the pipeline reads and writes (tests point these at temp dirs).
#[derive(clap::Args)]
struct Dirs {
    /// Project root holding experiments/, cache/ and reports/.
    #[arg(long, default_value = ".", global = true)]
    root: PathBuf,
    /// Study specs and presets/ [default: ROOT/experiments].
    #[arg(long, global = true)]
    experiments_dir: Option<PathBuf>,
    /// [default: ROOT/cache]
    #[arg(long, global = true)]
    cache_dir: Option<PathBuf>,
    /// [default: ROOT/reports]
    #[arg(long, global = true)]
    reports_dir: Option<PathBuf>,
}

impl Dirs {
    fn paths(self) -> pipeline::Paths {
        let mut paths = pipeline::Paths::at(&self.root);
        if let Some(d) = self.experiments_dir {
            paths.experiments = d;
        }
        if let Some(d) = self.cache_dir {
            paths.cache = d;
        }
        if let Some(d) = self.reports_dir {
            paths.reports = d;
        }
        paths
    }
}

/// A user-input error: printed as one line, exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            let _ = e.print(); // --help, --version
            return 0;
        }
        Err(e) => {
            // clap's message is several lines (tip, usage); the contract is one line.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: bad arguments");
            eprintln!("{first} (see --help)");
            return 2;
        }
    };
    let (out, error, code) = match cli.command {
        Command::Plan { specs, dirs } => pipeline_command(plan(&dirs.paths(), &specs)),
        Command::Run { specs, dirs, memory, yes, shard } => match set_limits(memory.as_deref(), yes) {
            Ok(()) => match shard {
                None => pipeline_command(run_specs(&dirs.paths(), &specs)),
                Some(shard) => pipeline_command(run_shard(&dirs.paths(), &specs, &shard)),
            },
            Err(UsageError(msg)) => (String::new(), Some(msg), 2),
        },
        Command::Slurm { specs, jobs, partition, time, cpus, submit, dirs } => {
            let options = crate::slurm::Options { jobs, partition, time, cpus };
            slurm(&dirs.paths(), &specs, &options, submit)
        }
        Command::Cache { action, dirs } => pipeline_command(cache(action, &dirs.paths())),
        Command::Results { study, format, output, series, all, frequencies, fits, memory, specs, dirs } => {
            match set_limits(memory.as_deref(), false) {
                Ok(()) => {
                    let series = if all {
                        Some(crate::study::optimisation::ALL_EVALUATIONS)
                    } else {
                        series.as_deref()
                    };
                    pipeline_command(results(
                        &dirs.paths(),
                        (&study, &specs),
                        format,
                        output.as_deref(),
                        series,
                        (frequencies, fits),
                    ))
                }
                Err(UsageError(msg)) => (String::new(), Some(msg), 2),
            }
        }
        Command::Init { dir } => init(&dir),
        Command::Snapshot { targets, dirs } => match report_and_specs(&targets) {
            Ok((report, specs)) => snapshot(&dirs.paths(), report.as_deref(), &specs),
            Err(UsageError(msg)) => (String::new(), Some(msg), 2),
        },
        Command::Check { targets, rtol, atol, dirs } => match report_and_specs(&targets) {
            Ok((report, specs)) => check(&dirs.paths(), (report.as_deref(), &specs), rtol, atol),
            Err(UsageError(msg)) => (String::new(), Some(msg), 2),
        },
        command => match run(command) {
            Ok(out) => (out, None, 0),
            Err(UsageError(msg)) => (String::new(), Some(msg), 2),
        },
    };
    let code = match print_out(&out) {
        Ok(()) => code,
        Err(e) => {
            eprintln!("error: writing the standard output: {e}");
            code.max(1)
        }
    };
    // Labels and file names reach messages: no terminal escapes from them.
    match error.map(|m| safe(&m)) {
        // An interrupt is not a failure of the run's input or machinery: say what was kept.
        Some(msg) if code == INTERRUPTED => {
            eprintln!("{msg}");
            // 128 + the signal that stopped the run, as shells report it (130, 143 or 129).
            return 128 + STOP_SIGNAL.load(std::sync::atomic::Ordering::SeqCst);
        }
        Some(msg) => eprintln!("error: {msg}"),
        None => {}
    }
    code
}

/// The signal that asked the run to stop (SIGINT unless SIGTERM or SIGHUP came first).
static STOP_SIGNAL: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(libc::SIGINT);

/// The exit code of a run stopped by Ctrl-C (128 + SIGINT, as shells report it).
const INTERRUPTED: i32 = 130;

/// First Ctrl-C (or SIGTERM, SIGHUP): the run finishes its in-flight tasks, keeps them and
/// stops. A second one leaves at once (cache writes are temp file + rename, so even that
/// leaves nothing half-written that a later run would trust). Only async-signal-safe calls
/// in here.
#[cfg(unix)]
extern "C" fn on_sigint(signal: libc::c_int) {
    if pipeline::request_stop() {
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(128 + signal) }
    }
    STOP_SIGNAL.store(signal, std::sync::atomic::Ordering::SeqCst);
}

fn install_sigint_handler() {
    #[cfg(unix)]
    // SAFETY: a zeroed sigaction is a valid "no flags, empty mask" value; the handler only
    // touches an atomic and `_exit`.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t;
        action.sa_flags = libc::SA_RESTART;
        libc::sigemptyset(&mut action.sa_mask);
        // A service manager's stop (SIGTERM) and a closed terminal (SIGHUP) mean what Ctrl-C does.
        for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

/// The budgets of this process's run: `--memory` (or the default) and `--yes`.
fn set_limits(memory: Option<&str>, yes: bool) -> Result<(), UsageError> {
    let mut limits = crate::budget::Limits { accept_long: yes, ..Default::default() };
    if let Some(text) = memory {
        limits.memory = crate::budget::parse_size(text).map_err(|e| UsageError(format!("--memory: {e}")))?;
    }
    crate::budget::set_limits(limits);
    Ok(())
}

/// What a pipeline command printed, and its exit code when it did not fail outright.
enum Outcome {
    Done(String),
    Failed(String, i32),
}

/// (stdout, one-line error, exit code): spec errors are the user's to fix (2), the rest 1.
fn pipeline_command(r: Result<Outcome, RunError>) -> (String, Option<String>, i32) {
    match r {
        Ok(Outcome::Done(out)) => (out, None, 0),
        Ok(Outcome::Failed(out, code)) => (out, None, code),
        Err(e) => (String::new(), Some(e.to_string()), e.exit_code()),
    }
}

fn plan(paths: &pipeline::Paths, specs: &[PathBuf]) -> Result<Outcome, RunError> {
    use crate::format::thousands as n;
    let pipeline::Plan { items, searches } = pipeline::plan_with_searches(paths, specs)?;
    let mut out = String::new();
    let mut uncached = 0;
    for item in &items {
        let t = &item.task;
        let status = match &item.status {
            Status::Cached => format!("cached {}", &t.key[..12]),
            Status::New => "new".to_string(),
            Status::Changed(changes) => {
                let list: Vec<String> = changes.iter().map(|c| c.to_string()).collect();
                format!("changed: {}", list.join(", "))
            }
            Status::Corrupt(reason) => format!("corrupt entry, recompute: {reason}"),
        };
        uncached += usize::from(item.status != Status::Cached && !item.evaluation);
        // An unused input's change is said, and that it computes nothing.
        let unused = match item.unused.as_slice() {
            [] => String::new(),
            changes => format!("; changed, computing nothing: {}", changes.join(", ")),
        };
        let derived = derived_defaults(&t.input, &item.status);
        let _ = writeln!(
            out,
            "{} / {} [{}]: {status}{unused}{derived}",
            safe(&t.study),
            safe(&t.label),
            t.kind.as_str()
        );
    }
    // A search's evaluations are costed with the search (all it may still make), not as the
    // first batch listed above, which is all a read-only drive can name.
    let missing: Vec<&crate::plan::Task> =
        items.iter().filter(|i| i.status != Status::Cached && !i.evaluation).map(|i| &i.task).collect();
    let e = crate::budget::estimate(items.iter().map(|i| &i.task), &missing);
    for s in &searches {
        let size = if s.capped { "up to" } else { "about" };
        let line = if s.finished {
            format!("finished from the cache ({} evaluations)", n(s.cached))
        } else {
            let designs = match s.designs {
                0 => String::new(),
                d => format!(" and {d} simulations of the report's designs"),
            };
            format!(
                "{size} {} evaluations{designs}, {} cached, about {} for the rest",
                n(s.evaluations),
                n(s.cached),
                crate::budget::duration(s.seconds)
            )
        };
        let _ = writeln!(out, "{} [search]: {line}", safe(&s.study));
    }
    let search_steps: f64 = searches.iter().map(|s| s.steps).sum();
    let search_seconds: f64 = searches.iter().map(|s| s.seconds).sum();
    let to_compute = uncached + searches.iter().map(|s| s.to_compute()).sum::<usize>();
    if to_compute > 0 {
        let held: u64 = searches.iter().map(|s| s.evaluations as u64).sum::<u64>()
            * crate::budget::SEARCH_BYTES_PER_EVALUATION;
        let _ = writeln!(
            out,
            "estimate: {} solver steps, about {} on {} cores{}, peak memory about {} (budget {})",
            crate::format::format_value((e.steps + search_steps).round()),
            crate::budget::duration(e.seconds + search_seconds),
            crate::budget::threads(),
            if searches.iter().all(|s| s.finished) {
                String::new()
            } else {
                format!(
                    " (the searches about {} of it, counted to their caps: most stop sooner, converged)",
                    crate::budget::duration(search_seconds)
                )
            },
            crate::budget::bytes(e.memory + held),
            crate::budget::bytes(crate::budget::limits().memory)
        );
    }
    // Tasks: the independent ones, and each search's evaluations (at most, when not finished).
    let own = items.iter().filter(|i| !i.evaluation).count();
    let evaluations: usize = searches.iter().map(|s| s.cached + s.to_compute()).sum();
    let total = own + evaluations;
    let at_most = if searches.iter().all(|s| s.finished) { "" } else { " at most" };
    let _ = writeln!(out, "{total} tasks{at_most}: {} cached, {to_compute} to compute", total - to_compute);
    // The process ends once this is printed: freeing 100,000 tasks one allocation at a time
    // would cost more than planning them did.
    std::mem::forget(items);
    Ok(Outcome::Done(out))
}

/// The inputs of a task that default from others, as `plan` says them: a random road's length
/// is speed x duration unless given, so a change of either is a new road, said beside it.
fn derived_defaults(input: &crate::compute::TaskInput, status: &Status) -> String {
    use crate::compute::TaskInput;
    use crate::model::road::Profile;
    let sim = match input {
        TaskInput::Simulation(sim) | TaskInput::Summary { simulation: sim, .. } => sim,
        _ => return String::new(),
    };
    let (Profile::Iso8608(road), Some(speed)) = (&sim.road.profile, sim.road.speed) else {
        return String::new();
    };
    if road.length.is_some() {
        return String::new();
    }
    let fmt = crate::format::format_value;
    let length = speed * sim.duration;
    let moved = match status {
        Status::Changed(changes) => {
            let before = |path: &str, now: f64| {
                changes.iter().find(|c| c.path == path).map_or(Some(now), |c| match &c.before {
                    Some(crate::plan::Field::Num(x)) => Some(*x),
                    _ => None,
                })
            };
            match (before("road.speed", speed), before("duration", sim.duration)) {
                (Some(v), Some(d)) if (v * d).to_bits() != length.to_bits() => {
                    format!(", was {} m: a new random road", fmt(v * d))
                }
                _ => String::new(),
            }
        }
        _ => String::new(),
    };
    format!("; road length {} m (speed x duration{moved})", fmt(length))
}

fn run_specs(paths: &pipeline::Paths, specs: &[PathBuf]) -> Result<Outcome, RunError> {
    install_sigint_handler();
    let summary = pipeline::run_leaving_fresh_reports(paths, specs, true)?;
    for (key, reason) in &summary.corrupt {
        eprintln!("warning: cache entry {key} was corrupt ({reason}); recomputed");
    }
    let mut out = String::new();
    for (report, studies) in &summary.partial_reports {
        eprintln!(
            "warning: reports/{report} rendered without its studies {}: they are not computed (run them, or `inerterlab run`, to render it whole)",
            studies.join(", ")
        );
    }
    for line in study_warnings(&summary.outputs) {
        eprintln!("{line}");
    }
    for report in &summary.reports {
        let _ = writeln!(out, "wrote {}", report.display());
    }
    let _ = writeln!(out, "computed {}, reused {}", summary.computed, summary.reused);
    Ok(Outcome::Done(out))
}

/// Each run study's warnings as its report says them (`report::data::warnings`), one line
/// each, `warning: STUDY: sentence`: what a report warns of (a candidate model not fitted, a
/// flywheel that cannot be built) is said where the run is watched too, not only in the report.
pub(crate) fn study_warnings(outputs: &[crate::results::StudyOutput]) -> Vec<String> {
    outputs
        .iter()
        .flat_map(|o| {
            crate::report::data::warnings(o).into_iter().map(move |w| format!("warning: {}: {w}", o.name))
        })
        .collect()
}

fn run_shard(paths: &pipeline::Paths, specs: &[PathBuf], shard: &str) -> Result<Outcome, RunError> {
    let shard = crate::shard::Shard::parse(shard, |name| std::env::var(name).ok())
        .map_err(|e| RunError::Usage(e.to_string()))?;
    install_sigint_handler();
    let s = pipeline::run_shard(paths, specs, shard, true)?;
    for (key, reason) in &s.corrupt {
        eprintln!("warning: cache entry {key} was corrupt ({reason}); recomputed");
    }
    Ok(Outcome::Done(format!(
        "shard {}: {} of {} tasks and {} of {} searches are this shard's: computed {}, reused {} (reports: a plain `inerterlab run` after the last shard)\n",
        s.shard, s.owned, s.tasks, s.searches.0, s.searches.1, s.computed, s.reused
    )))
}

/// `slurm`: the scripts printed (and written); with `--submit`, submitted and waited for.
fn slurm(
    paths: &pipeline::Paths,
    specs: &[PathBuf],
    options: &crate::slurm::Options,
    submit: bool,
) -> (String, Option<String>, i32) {
    let scripts = match crate::slurm::write_scripts(paths, specs, options) {
        Ok(s) => s,
        Err(e) => return (String::new(), Some(e.to_string()), e.exit_code()),
    };
    let mut out = scripts.describe();
    if !submit {
        return (out, None, 0);
    }
    if let Err(e) = print_out(&out) {
        eprintln!("error: writing the standard output: {e}");
    }
    out.clear();
    install_sigint_handler();
    match crate::slurm::submit_and_wait(&scripts) {
        Ok(outcome) => {
            let code = if outcome.failed.is_empty() && outcome.report_ok { 0 } else { 1 };
            (outcome.describe(&scripts), None, code)
        }
        Err(e) => (String::new(), Some(e.to_string()), e.exit_code()),
    }
}

/// `snapshot`/`check`'s arguments: spec files (a `.yaml`/`.yml` name or an existing file) and
/// at most one report name.
fn report_and_specs(targets: &[String]) -> Result<(Option<String>, Vec<PathBuf>), UsageError> {
    let (specs, reports): (Vec<&String>, Vec<&String>) =
        targets.iter().partition(|t| is_yaml_path(t) || Path::new(t.as_str()).is_file());
    if reports.len() > 1 {
        return Err(UsageError(format!(
            "give at most one report name, got {} (a spec file's name ends in .yaml)",
            reports.iter().map(|r| format!("`{r}`")).collect::<Vec<_>>().join(", ")
        )));
    }
    Ok((reports.first().map(|r| r.to_string()), specs.into_iter().map(PathBuf::from).collect()))
}

fn results(
    paths: &pipeline::Paths,
    (study, specs): (&str, &[PathBuf]),
    format: TableFormat,
    output: Option<&Path>,
    series: Option<&str>,
    (frequencies, fits): (bool, bool),
) -> Result<Outcome, RunError> {
    if format == TableFormat::Parquet && output.is_none() {
        return Err(RunError::Usage("parquet is binary: give --output FILE".into()));
    }
    // The table is written beside its target and renamed over it: whatever is there goes. A
    // FIFO, a device or a directory is not a file to replace (`--output /dev/full` replaced
    // the device node), so only a new name, a regular file or a link (itself replaced, never
    // followed) is taken.
    if let Some(path) = output {
        if let Ok(m) = std::fs::symlink_metadata(path) {
            let kind = m.file_type();
            if !kind.is_file() && !kind.is_symlink() {
                return Err(RunError::Usage(format!(
                    "--output {}: not a regular file (a directory, FIFO or device); give a file's path",
                    path.display()
                )));
            }
        }
    }
    let mut out = pipeline::cached_output(paths, study, specs)?;
    if frequencies && out.kind != "frequency-response" {
        return Err(RunError::Usage(format!(
            "--frequencies: study `{study}` is a {} study; only frequency-response studies have gain rows",
            out.kind
        )));
    }
    // `--all` reads an optimisation's every evaluation; another kind's summary already holds
    // all its rows, so "no series `all evaluations`" would send the user looking for one.
    if series == Some(crate::results::ALL_EVALUATIONS) && out.kind != crate::study::optimisation::KIND.name {
        return Err(RunError::Usage(format!(
            "--all: study `{study}` is a {} study; only an optimisation keeps every evaluation \
             (this study's summary, `results {study}`, already has a row per run)",
            out.kind
        )));
    }
    let identification = crate::study::identification::KIND.name;
    if fits && out.kind != identification {
        return Err(RunError::Usage(format!(
            "--fits: study `{study}` is a {} study; only an identification has fits",
            out.kind
        )));
    }
    let mut frame = match series {
        None if fits => crate::study::identification::fit_rows(&out).map_err(RunError::Usage)?,
        None if frequencies => {
            // A row per run and frequency, built whole before it is written: held to the budget
            // first (3.2 million rows took 2.3 GB).
            let rows: usize = out.series.iter().map(|s| s.frame.height()).sum();
            crate::budget::check_rows(rows, crate::budget::GAIN_BYTES_PER_ROW)
                .map_err(|e| RunError::Usage(format!("--frequencies: {e}")))?;
            crate::study::frequency_response::gain_rows(&out).map_err(RunError::Usage)?
        }
        None => out.summary,
        Some(label) => match out.series.iter().position(|s| s.label == label).map(|i| out.series.swap_remove(i)) {
            Some(s) if s.source.is_some() => return stream_series(&s, format, output),
            Some(s) if s.frame.width() == 0 => {
                return Err(RunError::Usage(format!(
                    "the time series of `{label}` is not stored: a study of more than {} runs keeps the samples of those its report draws, and its metrics for the rest (`results {study}`); `time_series: all` in its spec keeps every run's",
                    crate::results::MAX_TIME_SERIES
                )))
            }
            Some(s) => s.frame,
            None => {
                // Its own labels, not `plan`'s: plan also lists tasks that are no series of the
                // study (an add-on's companion runs, a search's evaluations).
                let labels: Vec<&str> = out.series.iter().map(|s| s.label.as_str()).collect();
                let shown = labels.iter().take(8).map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", ");
                let more = if labels.len() > 8 { format!(", ... ({} in all)", labels.len()) } else { String::new() };
                return Err(RunError::Usage(format!("study `{study}` has no series `{label}`; its series: {shown}{more}")));
            }
        },
    };
    let write_err =
        |path: &Path, e: &dyn std::fmt::Display| RunError::Usage(format!("writing {}: {e}", path.display()));
    let text = match format {
        TableFormat::Csv => crate::results::tidy::to_csv(&frame),
        TableFormat::Json => crate::results::tidy::to_json(&frame),
        TableFormat::Parquet => {
            let path = output.unwrap_or(Path::new("-"));
            let mut staged = crate::safe_fs::Staged::new(path).map_err(|e| write_err(path, &e))?;
            polars::prelude::ParquetWriter::new(staged.file())
                .finish(&mut frame)
                .map_err(|e| write_err(path, &e))?;
            staged.commit().map_err(|e| write_err(path, &e))?;
            return Ok(Outcome::Done(format!("wrote {} ({} rows)\n", path.display(), frame.height())));
        }
    };
    match output {
        None => Ok(Outcome::Done(text)),
        Some(path) => {
            crate::safe_fs::replace(path, text.as_bytes()).map_err(|e| write_err(path, &e))?;
            Ok(Outcome::Done(format!("wrote {} ({} rows)\n", path.display(), frame.height())))
        }
    }
}

/// `results --series` of a long series: its rows read from the cache and written out a chunk
/// at a time (to stdout or `output`), never all in memory.
fn stream_series(
    s: &crate::results::Series,
    format: TableFormat,
    output: Option<&Path>,
) -> Result<Outcome, RunError> {
    use crate::results::tidy;
    use std::io::Write as _;
    let Some(source) = &s.source else {
        return Err(RunError::Usage(format!("series `{}` is not stored", s.label)));
    };
    let shown = output.map_or_else(|| "stdout".to_string(), |p| p.display().to_string());
    let failed = |e: &dyn std::fmt::Display| RunError::Usage(format!("writing {shown}: {e}"));
    let mut staged = output.map(crate::safe_fs::Staged::new).transpose().map_err(|e| failed(&e))?;
    let mut out: Box<dyn std::io::Write + '_> = match &mut staged {
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
        Some(s) => Box::new(std::io::BufWriter::new(s.file())),
    };
    let mut rows = 0;
    match format {
        TableFormat::Parquet => {
            let schema: polars::prelude::Schema = source
                .columns
                .iter()
                .map(|c| polars::prelude::Field::new((*c).into(), polars::prelude::DataType::Float64))
                .collect();
            let mut writer =
                polars::prelude::ParquetWriter::new(&mut out).batched(&schema).map_err(|e| failed(&e))?;
            source
                .for_each(&mut |chunk| {
                    rows += chunk.height();
                    writer.write_batch(chunk).map_err(|e| e.to_string())
                })
                .map_err(|e| failed(&e))?;
            writer.finish().map_err(|e| failed(&e))?;
        }
        TableFormat::Csv | TableFormat::Json => {
            let json = format == TableFormat::Json;
            source
                .for_each(&mut |chunk| {
                    let text = if json {
                        let objects = tidy::json_objects(chunk).join(",\n");
                        format!("{}{objects}", if rows == 0 { "[\n" } else { ",\n" })
                    } else if rows == 0 {
                        tidy::csv_header(chunk) + &tidy::csv_rows(chunk)
                    } else {
                        tidy::csv_rows(chunk)
                    };
                    rows += chunk.height();
                    out.write_all(text.as_bytes()).map_err(|e| e.to_string())
                })
                .map_err(|e| failed(&e))?;
            if json {
                out.write_all(if rows == 0 { b"[]\n" } else { b"\n]\n" }).map_err(|e| failed(&e))?;
            }
        }
    }
    out.flush().map_err(|e| failed(&e))?;
    drop(out);
    if let Some(s) = staged {
        s.commit().map_err(|e| failed(&e))?;
    }
    Ok(Outcome::Done(match output {
        None => String::new(),
        Some(path) => format!("wrote {} ({rows} rows)\n", path.display()),
    }))
}

fn cache(action: CacheAction, paths: &pipeline::Paths) -> Result<Outcome, RunError> {
    let mut out = String::new();
    match action {
        CacheAction::Ls => {
            for e in pipeline::cache_ls(paths)? {
                let _ = writeln!(
                    out,
                    "{}  {:<16} {:>7} rows {:>9} B  {} / {}",
                    e.key,
                    safe(&e.kind),
                    e.rows,
                    e.bytes,
                    safe(&e.study),
                    safe(&e.label)
                );
            }
        }
        CacheAction::Verify => {
            let verified = pipeline::cache_verify(paths)?;
            for (key, reason) in &verified.corrupt {
                let _ = writeln!(out, "corrupt {key}: {reason}");
            }
            let _ = write!(out, "{} entries, {} corrupt", verified.entries, verified.corrupt_count);
            let _ = match verified.broken_packs {
                0 => writeln!(out),
                1 => writeln!(out, ", 1 pack with a broken index"),
                n => writeln!(out, ", {n} packs with a broken index"),
            };
            if !verified.corrupt.is_empty() {
                return Ok(Outcome::Failed(out, 1));
            }
        }
        CacheAction::Gc { specs, only_these } => {
            let gc = pipeline::cache_gc_report(paths, &specs, only_these)?;
            for key in &gc.removed {
                let _ = writeln!(out, "removed {key}");
            }
            for key in &gc.corrupt {
                let _ = writeln!(out, "removed {key}: corrupt (a run recomputes it)");
            }
            for (pack, entries) in &gc.broken_packs {
                let _ = match entries {
                    Some(n) => writeln!(out, "removed {pack}: its index is broken; it named {n} entries"),
                    None => {
                        writeln!(out, "removed {pack}: its index is broken; its entries cannot be listed")
                    }
                };
            }
            for key in &gc.kept_young {
                let _ = writeln!(out, "kept {key}: written since the oldest live run began");
            }
            if !gc.kept_young.is_empty() {
                let _ = writeln!(
                    out,
                    "kept {} unreferenced entries a live run may be using ({} runs live); run gc again later",
                    gc.kept_young.len(),
                    gc.live_runs
                );
            }
            if !gc.unproven.is_empty() {
                let _ = writeln!(
                    out,
                    "kept every intact entry: the search of {} stops at an entry the cache does not hold (missing or corrupt), so what it evaluates after is unknown; `inerterlab run` recomputes it, then gc again",
                    gc.unproven.join(", ")
                );
            }
            // Every entry gone is counted: unreferenced, corrupt, and those a broken pack held.
            let listed: usize = gc.broken_packs.iter().filter_map(|(_, n)| *n).sum();
            let unlisted = gc.broken_packs.iter().filter(|(_, n)| n.is_none()).count();
            let _ = write!(out, "removed {} entries", gc.removed.len() + gc.corrupt.len() + listed);
            let _ = match unlisted {
                0 => writeln!(out),
                1 => writeln!(out, ", and 1 pack whose entries cannot be listed"),
                n => writeln!(out, ", and {n} packs whose entries cannot be listed"),
            };
        }
    }
    Ok(Outcome::Done(out))
}

fn init(dir: &Path) -> (String, Option<String>, i32) {
    match crate::project::init(dir) {
        Ok(written) => {
            let mut out = String::new();
            for path in &written {
                let _ = writeln!(out, "created {}", path.display());
            }
            let _ = writeln!(
                out,
                "next: cd {} && inerterlab run   (then edit {})",
                dir.display(),
                crate::project::EXAMPLE_SPEC
            );
            (out, None, 0)
        }
        Err(e) => (String::new(), Some(e.to_string()), e.exit_code()),
    }
}

fn snapshot(
    paths: &pipeline::Paths,
    report: Option<&str>,
    specs: &[PathBuf],
) -> (String, Option<String>, i32) {
    install_sigint_handler();
    match crate::snapshot::snapshot(paths, report, specs, true) {
        Ok(written) => {
            let mut out = String::new();
            for (path, count) in &written {
                let _ = writeln!(out, "wrote {} ({count} numbers)", path.display());
            }
            (out, None, 0)
        }
        Err(e) => (String::new(), Some(e.to_string()), e.exit_code()),
    }
}

/// Exit 0 when every report's numbers equal its snapshot (within the tolerances), 1 otherwise.
fn check(
    paths: &pipeline::Paths,
    (report, specs): (Option<&str>, &[PathBuf]),
    rtol: f64,
    atol: f64,
) -> (String, Option<String>, i32) {
    use crate::snapshot::{self, Difference};
    let checked = snapshot::Tolerance::new(rtol, atol).and_then(|tol| {
        install_sigint_handler();
        snapshot::check(paths, (report, specs), &tol, true)
    });
    let checked = match checked {
        Ok(c) => c,
        Err(e) => return (String::new(), Some(e.to_string()), e.exit_code()),
    };
    let mut out = String::new();
    // Failed: a report moved or has no snapshot; moved: one whose snapshot disagrees.
    let (mut failed, mut moved) = (false, false);
    for c in &checked {
        let count = |f: fn(&Difference) -> bool| c.differences.iter().filter(|d| f(d)).count();
        if c.differences.is_empty() {
            let _ = writeln!(out, "{}: {} numbers match {}", c.report, c.count, c.path.display());
            continue;
        }
        failed = true;
        if c.unsnapshotted {
            let _ = writeln!(
                out,
                "{}: no snapshot ({} does not exist): its {} numbers are unchecked (write it with `inerterlab snapshot`)",
                c.report,
                c.path.display(),
                c.count
            );
            continue;
        }
        moved = true;
        let _ = writeln!(
            out,
            "{}: {} changed, {} new, {} removed (of {} numbers in {})",
            c.report,
            count(|d| matches!(d, Difference::Changed { .. })),
            count(|d| matches!(d, Difference::Added { .. })),
            count(|d| matches!(d, Difference::Removed { .. })),
            c.count,
            c.path.display()
        );
        for d in &c.differences {
            let _ = writeln!(out, "  {d}");
        }
    }
    if moved {
        let _ = writeln!(out, "numbers moved: rerun `inerterlab snapshot` to accept them");
    }
    (out, None, if failed { 1 } else { 0 })
}

fn run(command: Command) -> Result<String, UsageError> {
    match command {
        Command::Inertance { flywheel, set, omega, format, memory } => {
            set_limits(memory.as_deref(), false)?;
            let design = load_flywheel(&flywheel, &set)?;
            let warnings = design.check().map_err(|e| UsageError(format!("--flywheel {flywheel}: {e}")))?;
            let omegas = parse_omega(&omega)?;
            crate::budget::check_rows(omegas.len(), crate::budget::INERTANCE_BYTES_PER_ROW)
                .map_err(|e| UsageError(format!("--omega: {e}")))?;
            // Computed as `run` computes an inertance-sweep task.
            let input = TaskInput::Sweep { design, omega: omegas };
            let frame = one_shot(crate::compute::INERTANCE_SWEEP, &input, "--omega")?;
            let column = |name| crate::results::column(&frame, name).map_err(UsageError);
            let [omega, slider_position, moment_of_inertia, inertance] =
                crate::compute::SWEEP_COLUMNS.map(column);
            let (omega, slider_position, moment_of_inertia, inertance) =
                (omega?, slider_position?, moment_of_inertia?, inertance?);
            /// One row of b(omega), as the sweep's frame holds it.
            struct Row {
                omega: f64,
                slider_position: f64,
                moment_of_inertia: f64,
                inertance: f64,
            }
            let rows: Vec<_> = (0..omega.len())
                .map(|i| Row {
                    omega: omega[i],
                    slider_position: slider_position[i],
                    moment_of_inertia: moment_of_inertia[i],
                    inertance: inertance[i],
                })
                .collect();
            // JSON would print a NaN or infinity as `null`: a located error instead.
            let finite = |s: &&Row| {
                [s.slider_position, s.moment_of_inertia, s.inertance].iter().all(|v| v.is_finite())
            };
            if let Some(bad) = rows.iter().find(|s| !finite(s)) {
                return Err(UsageError(format!(
                    "--flywheel {flywheel}: the result is not finite at omega = {} rad/s \
                     (slider position {}, moment of inertia {}, inertance {}); an input is out of range",
                    bad.omega, bad.slider_position, bad.moment_of_inertia, bad.inertance
                )));
            }
            let warnings: Vec<String> = warnings.iter().map(|w| w.to_string()).collect();
            Ok(match format {
                Format::Json => {
                    let rows: Vec<_> = rows
                        .iter()
                        .map(|s| {
                            serde_json::json!({
                                "omega": s.omega,
                                "slider_position": s.slider_position,
                                "moment_of_inertia": s.moment_of_inertia,
                                "inertance": s.inertance,
                            })
                        })
                        .collect();
                    serde_json::to_string_pretty(&serde_json::json!({"rows": rows, "warnings": warnings}))
                        .unwrap()
                        + "\n"
                }
                Format::Csv => {
                    let mut s = String::from("omega,slider_position,moment_of_inertia,inertance\n");
                    for r in rows {
                        let _ = writeln!(
                            s,
                            "{},{},{},{}",
                            r.omega, r.slider_position, r.moment_of_inertia, r.inertance
                        );
                    }
                    for w in warnings {
                        eprintln!("warning: {w}");
                    }
                    s
                }
            })
        }
        Command::Simulate {
            vehicle,
            inerter,
            strut,
            set,
            road,
            duration,
            sample_rate,
            window,
            rtol,
            atol,
            format,
            memory,
        } => {
            set_limits(memory.as_deref(), false)?;
            let vehicle_params = load_vehicle(&vehicle, strut.is_some())?;
            if strut.is_some() && (inerter != "none" || !set.is_empty()) {
                return Err(UsageError(
                    "give --inerter (and --set) or --strut, not both: a strut is the whole suspension".into(),
                ));
            }
            let inerter = parse_inerter(&inerter, &set)?;
            let strut = strut.as_deref().map(parse_strut).transpose()?;
            let road = parse_road(&road, duration)?;
            let sim = Simulation {
                vehicle: vehicle_params,
                inerter,
                strut,
                road,
                duration,
                sample_rate,
                tolerances: Tolerances { rtol, atol, max_step: 0.0 },
            };
            if let Some((field, message)) = sim.settings_error() {
                let flag = match field {
                    "solver.rtol" => "rtol",
                    "solver.atol" => "atol",
                    "sample_rate" => "sample-rate",
                    other => other,
                };
                return Err(UsageError(format!("--{flag} ({field}) {message}")));
            }
            let window = window.as_deref().map(|w| parse_window(w, duration, sample_rate)).transpose()?;
            // The model allocates every sample up front: the size is checked first.
            crate::budget::check_rows(sim.sample_count(), crate::budget::SIMULATE_BYTES_PER_ROW)
                .map_err(|e| UsageError(format!("--duration {duration} --sample-rate {sample_rate}: {e}")))?;
            let r = quarter_car::simulate(&sim).map_err(|e| UsageError(e.to_string()))?;
            let series = [&r.body_acceleration, &r.dynamic_tire_load, &r.suspension_travel, &r.inertance];
            if let Some(i) = series.iter().find_map(|s| s.iter().position(|v| !v.is_finite())) {
                return Err(UsageError(format!(
                    "the simulation's result is not finite at t = {} s; an input is out of range",
                    r.time.get(i).copied().unwrap_or(f64::NAN)
                )));
            }
            let warnings: Vec<String> = r.warnings.iter().map(|w| w.to_string()).collect();
            Ok(match format {
                Format::Json => {
                    let m = MetricSettings { window, ..MetricSettings::default() };
                    let metric = |x: &[f64]| serde_json::json!(SignalMetrics::of(&r.time, x, &m));
                    let static_load = sim.vehicle.static_tire_load();
                    let ride = crate::model::metrics::RideMetrics::of(
                        &r.time,
                        &r.body_acceleration,
                        &r.dynamic_tire_load,
                        static_load,
                        &m,
                    );
                    let mut body = metric(&r.body_acceleration);
                    body["weighted_rms"] = ride.weighted_rms.into();
                    body["comfort"] = crate::model::comfort::comfort_band(ride.weighted_rms).into();
                    body["vdv"] = ride.vdv.into();
                    body["crest_factor"] =
                        crate::quantity::defined("body_acceleration.crest_factor", ride.crest_factor).into();
                    let mut tire = metric(&r.dynamic_tire_load);
                    tire["rms_ratio"] = ride.rms_ratio.into();
                    let mut out = serde_json::json!({
                        "metrics": {
                            "body_acceleration": body,
                            "dynamic_tire_load": tire,
                            "suspension_travel": metric(&r.suspension_travel),
                        },
                        "warnings": warnings,
                    });
                    if let Some(w) = window {
                        out["window"] = serde_json::json!(w);
                    }
                    serde_json::to_string_pretty(&out).unwrap() + "\n"
                }
                Format::Csv => {
                    for w in warnings {
                        eprintln!("warning: {w}");
                    }
                    let mut s = String::from(
                        "time,body_acceleration,dynamic_tire_load,suspension_travel,inertance,flywheel_speed\n",
                    );
                    for i in 0..r.time.len() {
                        let _ = writeln!(
                            s,
                            "{},{},{},{},{},{}",
                            r.time[i],
                            r.body_acceleration[i],
                            r.dynamic_tire_load[i],
                            r.suspension_travel[i],
                            r.inertance[i],
                            r.flywheel_speed[i]
                        );
                    }
                    s
                }
            })
        }
        Command::Response {
            vehicle,
            inerter,
            strut,
            frequency,
            kappa,
            speed,
            amplitude,
            format,
            memory,
            yes,
        } => {
            set_limits(memory.as_deref(), yes)?;
            let (kappa_speed, how) = ((kappa, speed), (amplitude, format));
            response(&vehicle, inerter.as_deref(), strut.as_deref(), &frequency, kappa_speed, how)
        }
        Command::Rig { device, frequency, amplitude, duration, sample_rate, noise, seed, output } => {
            let test = crate::identify::rig::Test { frequency: 0.0, amplitude, duration, sample_rate, noise };
            rig(&device, &frequency, test, seed, &output)
        }
        Command::Plan { .. }
        | Command::Run { .. }
        | Command::Slurm { .. }
        | Command::Cache { .. }
        | Command::Results { .. }
        | Command::Init { .. }
        | Command::Snapshot { .. }
        | Command::Check { .. } => {
            Err(UsageError("internal: pipeline commands are dispatched in main".into()))
        }
    }
}

/// `inerterlab rig`: one record a frequency, written to `output`.
fn rig(
    device: &str,
    frequency: &str,
    test: crate::identify::rig::Test,
    seed: u64,
    output: &Path,
) -> Result<String, UsageError> {
    use crate::identify::{records, rig};
    let terms = rig::parse_device(device).map_err(|e| UsageError(format!("--device: {e}")))?;
    let frequencies =
        frequency.split(',').map(|f| parse_number(f, "--frequency")).collect::<Result<Vec<f64>, _>>()?;
    if !(test.amplitude > 0.0 && test.amplitude <= records::MAX_DISPLACEMENT) {
        return Err(UsageError(format!("--amplitude: must be in (0, 1] m, got {}", test.amplitude)));
    }
    if !(test.noise >= 0.0 && test.noise.is_finite()) {
        return Err(UsageError(format!("--noise: must be >= 0 N, got {}", test.noise)));
    }
    let samples = test.duration * test.sample_rate;
    if !(test.sample_rate > 0.0 && samples >= records::MIN_SAMPLES as f64 && samples <= 1e7) {
        return Err(UsageError(format!(
            "--duration {} --sample-rate {}: a record needs {} to 10,000,000 samples",
            test.duration,
            test.sample_rate,
            records::MIN_SAMPLES
        )));
    }
    for &f in &frequencies {
        // Eight samples a period at least: the derivatives' local polynomial needs them.
        if !(f > 0.0 && 8.0 * f <= test.sample_rate && f * test.duration >= 1.0) {
            return Err(UsageError(format!(
                "--frequency {f}: needs 0 < f <= sample rate / 8 ({} Hz) and at least one period in the {} s record",
                test.sample_rate / 8.0,
                test.duration
            )));
        }
    }
    crate::safe_fs::real_dir(output)
        .map_err(|e| UsageError(format!("--output {}: {e}", output.display())))?;
    let mut random = crate::optimise::Random::new(seed);
    let mut out = String::new();
    for &f in &frequencies {
        let record = rig::record(&terms, &rig::Test { frequency: f, ..test }, &mut random)
            .map_err(|e| UsageError(format!("--device: {e}")))?;
        let about = format!(
            "virtual rig (inerterlab rig): device {device}\nx = {} sin(2 pi {f} t) m, {} Hz, force noise {} N (seed {seed})",
            test.amplitude, test.sample_rate, test.noise
        );
        let path = output.join(format!("rig-{f}hz.csv"));
        crate::safe_fs::replace(&path, rig::to_csv(&record, &about).as_bytes())
            .map_err(|e| UsageError(format!("writing {}: {e}", path.display())))?;
        let _ = writeln!(out, "wrote {} ({} samples)", path.display(), record.time.len());
    }
    Ok(out)
}

/// `inerterlab response`: gains per unit road displacement, modes and H2 of one suspension.
fn response(
    vehicle: &str,
    inerter: Option<&str>,
    strut: Option<&str>,
    frequency: &str,
    (kappa, speed): (f64, f64),
    (amplitude, format): (f64, Format),
) -> Result<String, UsageError> {
    use crate::model::linear::LinearQuarterCar;
    use crate::model::strut::Suspension;
    // The file or map is read once: a half car, or the quarter car's vehicle.
    let text = vehicle_text(vehicle)?;
    if let Some((what, text)) = &text {
        let half_car = crate::spec::half_car::from_text(what, text, &presets()?);
        if let Some(car) = half_car.map_err(|e| UsageError(e.to_string()))? {
            if inerter.is_some() || strut.is_some() {
                return Err(UsageError(format!(
                    "--vehicle {vehicle} is a half car: its struts are its axles' (`front.strut`, `rear.strut`), not --inerter or --strut"
                )));
            }
            return half_car_response(&car, frequency, (kappa, speed), format);
        }
    }
    let vehicle = vehicle_of(vehicle, text, strut.is_some())?;
    let suspension = match (inerter, strut) {
        (Some(_), Some(_)) => {
            return Err(UsageError(
                "give --inerter or --strut, not both (a strut is the whole suspension)".into(),
            ))
        }
        (_, Some(text)) => Suspension::Strut(parse_strut(text)?),
        (inerter, None) => Suspension::Inerter(parse_inerter(inerter.unwrap_or("none"), &[])?),
    };
    crate::model::linear::check_h2_road(kappa, speed)
        .map_err(|(key, message)| UsageError(format!("--{key}: {message}")))?;
    let frequencies = parse_frequencies(frequency)?;
    if crate::model::describing::is_nonlinear(&suspension) {
        if !(amplitude.is_finite() && amplitude > 0.0 && amplitude <= 1.0) {
            return Err(UsageError(format!("--amplitude: must be in (0, 1] m, got {amplitude}")));
        }
        if let Suspension::Strut(s) = &suspension {
            crate::model::strut_car::supported(s).map_err(|e| UsageError(e.to_string()))?;
        }
        let sweep = crate::model::describing::DescribingSweep {
            vehicle,
            suspension,
            amplitude,
            frequency: frequencies,
            tolerances: Default::default(),
        };
        // Simulated a frequency after another, before anything prints: held to the budgets
        // first, as `run` holds a study.
        let input = TaskInput::Describing(sweep);
        let at = format!("--frequency {frequency} at --amplitude {amplitude}");
        let gains = one_shot(crate::compute::DESCRIBING_FUNCTION, &input, &at)?;
        // No modes or H2 for a non-linear car: the contract's keys stay, empty.
        let extra = serde_json::json!({ "modes": [], "real_poles": [], "h2": null, "amplitude": amplitude });
        return response_text(&gains, &QUARTER_CAR_GAINS, extra, format);
    }
    let car = LinearQuarterCar::new(&vehicle, &suspension).map_err(|e| UsageError(e.to_string()))?;
    let h2 = car.h2(kappa, speed).map_err(|e| UsageError(e.to_string()))?;
    let input = TaskInput::Frequency(crate::model::linear::FrequencySweep {
        vehicle,
        suspension,
        frequency: frequencies,
    });
    let gains = one_shot(crate::compute::FREQUENCY_RESPONSE, &input, &format!("--frequency {frequency}"))?;
    // The oscillating modes (eigenvalue pairs) apart from the real poles, which do not oscillate.
    let modes = serde_json::json!({ "modes": car.pairs(), "real_poles": car.real_poles(), "h2": h2 });
    response_text(&gains, &QUARTER_CAR_GAINS, modes, format)
}

/// The quarter car's gains `response` prints, in its columns' order.
const QUARTER_CAR_GAINS: [&str; 3] = ["body_acceleration", "suspension_travel", "dynamic_tire_load"];

/// One task of `kind` computed as `run` computes it (`compute::Computation`), after its cost
/// is held to the budgets; its result as a frame. `at` names the options in an error.
fn one_shot(kind: crate::compute::TaskKind, input: &TaskInput, at: &str) -> Result<DataFrame, UsageError> {
    crate::budget::check_command(&kind.cost(input)).map_err(|e| UsageError(format!("{at}: {e}")))?;
    let computed = kind.compute(input).map_err(|e| UsageError(e.to_string()))?;
    computed.into_frame(kind.columns(input)).map_err(UsageError)
}

/// A half car's gains per unit road displacement at the front wheel (`HALF_CAR_OUTPUTS`, as
/// positive magnitudes), its modes and its H2 measures at `speed`, the rear wheel's road
/// delayed by wheelbase / speed.
fn half_car_response(
    car: &crate::model::half_car::HalfCar,
    frequency: &str,
    (kappa, speed): (f64, f64),
    format: Format,
) -> Result<String, UsageError> {
    use crate::model::half_car::{HalfCarSweep, LinearHalfCar, HALF_CAR_OUTPUTS};
    crate::model::linear::check_h2_road(kappa, speed)
        .map_err(|(key, message)| UsageError(format!("--{key}: {message}")))?;
    let frequencies = parse_frequencies(frequency)?;
    let linear = LinearHalfCar::new(car, speed).map_err(|e| UsageError(e.to_string()))?;
    let h2 = linear.h2(kappa).map_err(|e| UsageError(e.to_string()))?;
    let input = TaskInput::HalfCar(HalfCarSweep { car: car.clone(), speed, frequency: frequencies });
    let gains = one_shot(crate::compute::HALF_CAR_RESPONSE, &input, &format!("--frequency {frequency}"))?;
    let h2: serde_json::Map<String, serde_json::Value> =
        HALF_CAR_OUTPUTS.iter().zip(h2).map(|(k, v)| ((*k).to_string(), v.into())).collect();
    let extra = serde_json::json!({
        "modes": linear.pairs(),
        "real_poles": linear.real_poles(),
        "h2": h2,
        "delay": linear.delay,
    });
    response_text(&gains, &HALF_CAR_OUTPUTS, extra, format)
}

/// The gain rows, `frequency` and `gains` (magnitudes, columns of the computation's frame),
/// as JSON (`{"rows": [..]}` plus `extra`'s keys) or CSV. A gain that is not finite (an
/// undamped resonance on the grid) is an error, never a number printed.
fn response_text(
    frame: &DataFrame,
    gains: &[&str],
    extra: serde_json::Value,
    format: Format,
) -> Result<String, UsageError> {
    let names: Vec<&str> = std::iter::once("frequency").chain(gains.iter().copied()).collect();
    let columns: Vec<Vec<f64>> = names
        .iter()
        .map(|c| crate::results::column(frame, c))
        .collect::<Result<_, _>>()
        .map_err(UsageError)?;
    let frequency = &columns[0];
    if let Some(i) = (0..frequency.len()).find(|&i| columns.iter().any(|c| !c[i].is_finite())) {
        return Err(UsageError(format!(
            "the response is not finite at {} Hz (an undamped resonance?)",
            frequency[i]
        )));
    }
    Ok(match format {
        Format::Json => {
            let rows: Vec<serde_json::Value> = (0..frequency.len())
                .map(|i| {
                    let row = names.iter().zip(&columns).map(|(n, c)| ((*n).to_string(), c[i].into()));
                    serde_json::Value::Object(row.collect())
                })
                .collect();
            let mut json = serde_json::json!({ "rows": rows });
            if let (Some(map), serde_json::Value::Object(more)) = (json.as_object_mut(), extra) {
                map.extend(more);
            }
            serde_json::to_string_pretty(&json).unwrap_or_default() + "\n"
        }
        Format::Csv => {
            let mut s = names.join(",") + "\n";
            for i in 0..frequency.len() {
                let row: Vec<String> = columns.iter().map(|c| c[i].to_string()).collect();
                let _ = writeln!(s, "{}", row.join(","));
            }
            s
        }
    })
}

/// `f1,f2,...` (rising, > 0) or `from:to:points`, log-spaced with both ends.
fn parse_frequencies(text: &str) -> Result<Vec<f64>, UsageError> {
    let out = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(UsageError(format!("--frequency: `{text}` must be from:to:points")));
        }
        let from = parse_number(parts[0], "--frequency from")?;
        let to = parse_number(parts[1], "--frequency to")?;
        let points: usize =
            parts[2].trim().parse().ok().filter(|n| (2..=100_000).contains(n)).ok_or_else(|| {
                UsageError(format!(
                    "--frequency: points must be a whole number from 2 to 100000, got `{}`",
                    parts[2]
                ))
            })?;
        if !(from > 0.0 && to > from) {
            return Err(UsageError(format!("--frequency: need 0 < from < to, got {from}:{to}")));
        }
        crate::study::frequency_response::grid(from, to, points, true)
    } else {
        text.split(',').map(|p| parse_number(p, "--frequency")).collect::<Result<Vec<f64>, _>>()?
    };
    if let Some(bad) = out.iter().find(|f| **f <= 0.0) {
        return Err(UsageError(format!("--frequency: frequencies must be > 0 Hz, got {bad}")));
    }
    if let Some(message) = out.iter().find_map(|&f| crate::study::frequency_response::frequency_error(f)) {
        return Err(UsageError(format!("--frequency: {message}")));
    }
    // As a spec's `frequency:` list: rising, each once (the rows and their figure follow it).
    if let Some(w) = out.windows(2).find(|w| w[1] <= w[0]) {
        return Err(UsageError(format!("--frequency: frequencies must rise, got {} after {}", w[1], w[0])));
    }
    if out.len() > 100_000 {
        return Err(UsageError("--frequency: at most 100000 frequencies".into()));
    }
    Ok(out)
}

/// A strut written inline as YAML; errors name `--strut`, line and column.
fn parse_strut(text: &str) -> Result<crate::model::strut::Strut, UsageError> {
    crate::spec::strut::parse_text("--strut", text, &presets()?).map_err(|e| UsageError(e.to_string()))
}

fn parse_number(text: &str, what: &str) -> Result<f64, UsageError> {
    let v: f64 = text.trim().parse().map_err(|_| UsageError(format!("{what}: `{text}` is not a number")))?;
    if !v.is_finite() {
        return Err(UsageError(format!("{what}: `{text}` is not finite")));
    }
    Ok(v)
}

/// `v1,v2,...` or `from:to:step` (both ends included when the step lands on `to`).
fn parse_omega(text: &str) -> Result<Vec<f64>, UsageError> {
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(UsageError(format!("--omega: `{text}` must be from:to:step")));
        }
        let from = parse_number(parts[0], "--omega from")?;
        let to = parse_number(parts[1], "--omega to")?;
        let step = parse_number(parts[2], "--omega step")?;
        crate::grid::range(from, to, step).map_err(|e| UsageError(format!("--omega: {e}")))
    } else {
        let v: Vec<f64> = text.split(',').map(|p| parse_number(p, "--omega")).collect::<Result<_, _>>()?;
        if let Some(bad) = v.iter().find(|w| **w < 0.0) {
            return Err(UsageError(format!("--omega: speeds must be >= 0 rad/s, got {bad}")));
        }
        // As a spec's `omega:` list: rising, each once.
        if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
            return Err(UsageError(format!("--omega: speeds must rise, got {} after {}", w[1], w[0])));
        }
        Ok(v)
    }
}

fn load_yaml_map<T: serde::de::DeserializeOwned>(path: &str, what: &str) -> Result<T, UsageError> {
    // The same limits as spec files: a regular file, at most 1 MiB, not nested too deep.
    let bytes = crate::spec::guard::read_spec(Path::new(path))
        .map_err(|e| UsageError(format!("{what} {path}: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|_| UsageError(format!("{what} {path}: not UTF-8 text")))?;
    if let Some((line, column)) = crate::spec::guard::too_deep(&text) {
        return Err(UsageError(format!("{path}:{line}:{column}: nested too deep")));
    }
    serde_yaml::from_str(&text).map_err(|e| {
        let at = e.location().map(|l| format!(":{}:{}", l.line(), l.column())).unwrap_or_default();
        UsageError(format!("{path}{at}: {e}"))
    })
}

/// The presets a one-shot command can name: the built-in paper tables, overridden and extended by
/// `experiments/presets/*.yaml` when run from a project folder (the same files the specs use).
fn presets() -> Result<Presets, UsageError> {
    let mut presets = Presets::default();
    presets.flywheels.insert("table2".into(), FlywheelDesign::TABLE2);
    presets.flywheels.insert("table4".into(), FlywheelDesign::TABLE4);
    presets.vehicles.insert("table3".into(), Vehicle::TABLE3);
    let from_files =
        Presets::load(Path::new("experiments"), Path::new(".")).map_err(|e| UsageError(e.to_string()))?;
    presets.flywheels.extend(from_files.flywheels);
    presets.vehicles.extend(from_files.vehicles);
    Ok(presets)
}

fn is_yaml_path(name: &str) -> bool {
    Path::new(name).extension().is_some_and(|e| e == "yaml" || e == "yml")
}

fn known(names: impl Iterator<Item = String>) -> String {
    names.collect::<Vec<_>>().join(", ")
}

fn load_flywheel(name: &str, set: &[String]) -> Result<FlywheelDesign, UsageError> {
    let mut design = if is_yaml_path(name) {
        load_yaml_map(name, "--flywheel")?
    } else {
        let presets = presets()?;
        *presets.flywheels.get(name).ok_or_else(|| {
            UsageError(format!(
                "--flywheel: unknown preset `{name}` (presets: {}; or give a .yaml file)",
                known(presets.flywheels.keys().cloned())
            ))
        })?
    };
    for s in set {
        let (k, v) =
            s.split_once('=').ok_or_else(|| UsageError(format!("--set `{s}`: expected NAME=VALUE")))?;
        // The slider stop is a word, not a number (`SliderStop`).
        if k.trim() == "slider_stop" {
            design.slider_stop = SliderStop::from_name(v.trim()).ok_or_else(|| {
                let names = SliderStop::ALL.map(SliderStop::name).join(", ");
                UsageError(format!("--set {s}: unknown slider stop `{}`; known: {names}", v.trim()))
            })?;
            continue;
        }
        let value = parse_number(v, &format!("--set {k}"))?;
        design.set(k.trim(), value).map_err(|e| UsageError(format!("--set {s}: {e}")))?;
    }
    Ok(design)
}

/// `--vehicle`'s text with the name messages give it: a YAML file's contents, or the inline
/// map itself; `None` for a preset's name.
fn vehicle_text(name: &str) -> Result<Option<(String, String)>, UsageError> {
    if is_yaml_path(name) {
        let bytes = crate::spec::guard::read_spec(Path::new(name))
            .map_err(|e| UsageError(format!("--vehicle {name}: {e}")))?;
        let text =
            String::from_utf8(bytes).map_err(|_| UsageError(format!("--vehicle {name}: not UTF-8 text")))?;
        return Ok(Some((name.to_string(), text)));
    }
    Ok(name.trim_start().starts_with('{').then(|| ("--vehicle".to_string(), name.to_string())))
}

/// `--vehicle`: a preset's name, an inline map (`{ preset: table3, sprung_mass: 400 }`) or a
/// YAML file of one, as a spec's `vehicle:`. With a strut the spring and damper may be left
/// out (the strut replaces them).
fn load_vehicle(name: &str, strut: bool) -> Result<Vehicle, UsageError> {
    vehicle_of(name, vehicle_text(name)?, strut)
}

/// [`load_vehicle`] of `--vehicle`'s text already read ([`vehicle_text`]).
fn vehicle_of(name: &str, text: Option<(String, String)>, strut: bool) -> Result<Vehicle, UsageError> {
    let presets = presets()?;
    if let Some((what, text)) = text {
        return crate::spec::vehicle_from_text(&what, &text, &presets, strut)
            .map_err(|e| UsageError(e.to_string()));
    }
    presets.vehicles.get(name).copied().ok_or_else(|| {
        UsageError(format!(
            "--vehicle: unknown preset `{name}` (presets: {}; or give a map such as `{{ preset: table3, sprung_mass: 400 }}` or a .yaml file)",
            known(presets.vehicles.keys().cloned())
        ))
    })
}

fn parse_inerter(text: &str, set: &[String]) -> Result<Inerter, UsageError> {
    let (kind, arg) = text.split_once(':').unwrap_or((text, ""));
    let inerter = match kind {
        "none" if arg.is_empty() => Inerter::None,
        "passive" => {
            let b = parse_number(arg, "--inerter passive:<b>")?;
            if b < 0.0 {
                return Err(UsageError(format!("--inerter passive:{arg}: inertance must be >= 0 kg")));
            }
            Inerter::Passive { inertance: b }
        }
        "variable" => {
            let design = load_flywheel(if arg.is_empty() { "table4" } else { arg }, set)?;
            design.check().map_err(|e| UsageError(format!("--inerter {text}: {e}")))?;
            Inerter::variable(design)
        }
        _ => {
            return Err(UsageError(format!(
                "--inerter: `{text}` must be none, passive:<b> or variable:<flywheel>"
            )))
        }
    };
    if !set.is_empty() && !matches!(inerter, Inerter::Variable { .. }) {
        return Err(UsageError("--set applies to a variable inerter's flywheel only".into()));
    }
    Ok(inerter)
}

/// `FROM:TO` [s], a metrics window inside the run.
fn parse_window(text: &str, duration: f64, sample_rate: f64) -> Result<[f64; 2], UsageError> {
    let Some((a, b)) = text.split_once(':') else {
        return Err(UsageError(format!("--window: `{text}` must be FROM:TO in seconds")));
    };
    let w = [parse_number(a, "--window FROM")?, parse_number(b, "--window TO")?];
    match crate::model::metrics::window_error(w, duration, sample_rate) {
        Some(message) => Err(UsageError(format!("--window {message}"))),
        None => Ok(w),
    }
}

/// `step:<height>` (the paper's road), or a spec's `road:` map as a YAML flow map, e.g.
/// `{ speed: 20, iso8608: { class: C, seed: 1 } }`.
fn parse_road(text: &str, duration: f64) -> Result<Road, UsageError> {
    if let Some(h) = text.strip_prefix("step:") {
        let road = Road::step(parse_number(h, "--road step:<height>")?);
        road.check(duration).map_err(|e| UsageError(format!("--road: {e}")))?;
        return Ok(road);
    }
    if !text.trim_start().starts_with('{') {
        return Err(UsageError(format!(
            "--road: `{text}` must be step:<height m> or a road map such as `{{ speed: 20, iso8608: {{ class: C, seed: 1 }} }}`"
        )));
    }
    crate::spec::road_from_text("--road", text, std::path::Path::new("."), duration)
        .map_err(|e| UsageError(e.to_string()))
}

/// Writes a command's output to stdout. A reader that went away (`inerterlab plan | head`)
/// ends the output quietly, as ripgrep does, instead of a panic; any other failure is returned.
fn print_out(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}
