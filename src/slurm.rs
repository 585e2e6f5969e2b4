//! `inerterlab slurm`: a sweep as a Slurm job array, one array task per shard (`run --shard
//! K/N`, see `shard.rs`), and a report job that runs after every shard succeeded
//! (`--dependency=afterok`). Slurm is the engine: we write its scripts, submit them with
//! `sbatch --parsable` and read its state back (`sacct`, or `scontrol` where accounting is
//! disabled); no scheduling of our own.
//!
//! The scripts name everything by absolute path (the binary, the project's folders, the
//! specs), since the jobs start elsewhere; on a cluster all of them must be on the shared file
//! system. They live in `cache/slurm/<id>/` with the logs, `<id>` a hash of what they run, so
//! the same command writes the same scripts and a rerun of some array tasks finds them.

use crate::run::{self, Paths, RunError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// What each job asks Slurm for.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Options {
    /// Array tasks, so shards.
    pub jobs: u64,
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus: Option<u32>,
}

#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error("{0}")]
    Usage(String),
    /// A Slurm command failed or could not be started.
    #[error("`{command}`: {message}")]
    Command { command: String, message: String },
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
}

impl SlurmError {
    /// 2 for input to fix, 130 for Ctrl-C while waiting, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            SlurmError::Run(e) => e.exit_code(),
            SlurmError::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// The written scripts.
#[derive(Debug, Clone)]
pub struct Scripts {
    pub dir: PathBuf,
    pub array: PathBuf,
    pub report: PathBuf,
    pub logs: PathBuf,
    pub jobs: u64,
    /// Distinct tasks of the specs, and how many are not cached yet.
    pub tasks: usize,
    pub missing: usize,
    pub cache: PathBuf,
}

/// `text` as one shell word: as it is when plain, else single-quoted (inside single quotes
/// bash takes every byte as it is, a newline, `$(...)` and `%` included; a `'` is closed,
/// escaped and reopened).
fn quote(text: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_./:=@%+-".contains(c);
    if !text.is_empty() && text.chars().all(plain) {
        return text.to_string();
    }
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn absolute(path: &Path) -> Result<PathBuf, SlurmError> {
    let io = |source| SlurmError::Io { path: path.to_path_buf(), source };
    if path.exists() {
        return path.canonicalize().map_err(io);
    }
    Ok(std::env::current_dir().map_err(io)?.join(path))
}

/// An `#SBATCH` value: one plain word (a newline would smuggle a line into the script).
fn sbatch_value(flag: &str, value: &str) -> Result<String, SlurmError> {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_:.,+@=".contains(c);
    if value.is_empty() || !value.chars().all(plain) {
        return Err(SlurmError::Usage(format!(
            "--{flag} `{value}`: expected one plain word (letters, digits, - _ : . , + @ =)"
        )));
    }
    Ok(value.to_string())
}

/// A path for an `#SBATCH` filename pattern (`--output=<dir>/%A_%a.out`): sbatch reads the
/// line as words of its own (no shell quoting survives it, and a newline would end the line,
/// the rest run as a command when the script runs) and expands `%` patterns. So each `%` is
/// written `%%` (a literal `%` to Slurm), and a path with anything but letters, digits and
/// `/ . _ - + , : @ = ~ %` is refused.
fn sbatch_path(path: &Path) -> Result<String, SlurmError> {
    let text = path.to_str().unwrap_or("");
    let plain = |c: char| c.is_ascii_alphanumeric() || "/._-+,:@=~%".contains(c);
    if text.is_empty() || !text.chars().all(plain) {
        return Err(SlurmError::Usage(format!(
            "the log folder {:?} cannot be written into an #SBATCH line safely (only letters, digits and / . _ - + , : @ = ~ %): \
             give --cache-dir a plain path",
            path.display().to_string()
        )));
    }
    Ok(text.replace('%', "%%"))
}

/// The most shards `--jobs` takes: Slurm's largest `MaxArraySize` less one (array indices run
/// from 0 to MaxArraySize - 1; ours from 1).
pub const MAX_JOBS: u64 = 4_000_000;

/// Validates the specs (a bad one is exit 2, nothing written), then writes the array script and
/// the report script into `cache/slurm/<id>/`.
pub fn write_scripts(paths: &Paths, specs: &[PathBuf], options: &Options) -> Result<Scripts, SlurmError> {
    if options.jobs == 0 {
        return Err(SlurmError::Usage("--jobs must be at least 1".into()));
    }
    // Slurm's own ceiling on an array (MaxArraySize is at most 4,000,001); more shards than
    // that cannot be submitted, and a shard with nothing to do is a wasted job anyway.
    if options.jobs > MAX_JOBS {
        return Err(SlurmError::Usage(format!("--jobs must be at most {MAX_JOBS}, got {}", options.jobs)));
    }
    let items = run::plan(paths, specs)?;
    let mut keys: BTreeMap<&str, bool> = BTreeMap::new();
    for item in &items {
        keys.insert(&item.task.key, item.status == run::Status::Cached);
    }
    let missing = keys.values().filter(|cached| !**cached).count();
    let mut header = Vec::new();
    if let Some(p) = &options.partition {
        header.push(format!("#SBATCH --partition={}", sbatch_value("partition", p)?));
    }
    if let Some(t) = &options.time {
        header.push(format!("#SBATCH --time={}", sbatch_value("time", t)?));
    }
    if let Some(c) = options.cpus {
        if c == 0 {
            return Err(SlurmError::Usage("--cpus must be at least 1".into()));
        }
        header.push(format!("#SBATCH --cpus-per-task={c}"));
    }
    // The logs lie under the cache: a path that cannot be written is refused before the cache
    // is made (and again below, as resolved once it exists).
    sbatch_path(&absolute(&paths.cache)?)?;
    std::fs::create_dir_all(&paths.cache)
        .map_err(|source| SlurmError::Io { path: paths.cache.clone(), source })?;
    let exe =
        std::env::current_exe().map_err(|source| SlurmError::Io { path: "inerterlab".into(), source })?;
    let mut args = vec![
        "--root".to_string(),
        absolute(&paths.root)?.display().to_string(),
        "--experiments-dir".into(),
        absolute(&paths.experiments)?.display().to_string(),
        "--cache-dir".into(),
        absolute(&paths.cache)?.display().to_string(),
        "--reports-dir".into(),
        absolute(&paths.reports)?.display().to_string(),
    ];
    for spec in specs {
        args.push(absolute(spec)?.display().to_string());
    }
    let args_text: Vec<String> = args.iter().map(|a| quote(a)).collect();
    let args_text = args_text.join(" ");
    let exe_text = quote(&exe.display().to_string());
    let id = blake3::hash(format!("{exe_text} {args_text} {header:?} {}", options.jobs).as_bytes()).to_hex();
    let dir = absolute(&paths.cache)?.join("slurm").join(&id.as_str()[..12]);
    let logs = dir.join("logs");
    // Refused before anything is written.
    let logs_text = sbatch_path(&logs)?;
    std::fs::create_dir_all(&logs).map_err(|source| SlurmError::Io { path: logs.clone(), source })?;
    let header = header.iter().map(|h| format!("{h}\n")).collect::<String>();
    let jobs = options.jobs;
    // The shard count is written out, not read from SLURM_ARRAY_TASK_COUNT: a resubmission of
    // some indices (`sbatch --array=3`) is an array of its own, with its own count.
    let array = format!(
        "#!/bin/bash\n# inerterlab: {jobs} shards of the specs' missing tasks into one cache (renders nothing).\n\
         #SBATCH --job-name=inerterlab\n#SBATCH --array=1-{jobs}\n#SBATCH --output={logs_text}/%A_%a.out\n{header}\
         set -eu\nexec {exe_text} run --shard \"$SLURM_ARRAY_TASK_ID/{jobs}\" {args_text}\n"
    );
    let report = format!(
        "#!/bin/bash\n# inerterlab: the reports, from the cache the shards filled (submit with --dependency=afterok:<array job>).\n\
         #SBATCH --job-name=inerterlab-report\n#SBATCH --output={logs_text}/report-%j.out\n{header}\
         set -eu\nexec {exe_text} run {args_text}\n"
    );
    let write = |name: &str, text: &str| -> Result<PathBuf, SlurmError> {
        use std::io::Write as _;
        use std::os::unix::fs::PermissionsExt as _;
        let path = dir.join(name);
        let io = |source| SlurmError::Io { path: path.clone(), source };
        let mut staged = crate::safe_fs::Staged::new(&path).map_err(io)?;
        staged.file().write_all(text.as_bytes()).map_err(io)?;
        // On the open file (fchmod), not by name: nothing at the name is followed.
        staged.file().set_permissions(std::fs::Permissions::from_mode(0o755)).map_err(io)?;
        staged.commit().map_err(io)?;
        Ok(path)
    };
    let array = write("array.sh", &array)?;
    let report = write("report.sh", &report)?;
    Ok(Scripts { dir, array, report, logs, jobs, tasks: keys.len(), missing, cache: absolute(&paths.cache)? })
}

impl Scripts {
    /// What was written, the scripts' text, and how to submit them by hand.
    pub fn describe(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{} tasks, {} to compute, in {} array tasks; scripts in {}",
            self.tasks,
            self.missing,
            self.jobs,
            self.dir.display()
        );
        for path in [&self.array, &self.report] {
            let _ = writeln!(out, "--- {}", path.display());
            out.push_str(&std::fs::read_to_string(path).unwrap_or_default());
        }
        let _ = writeln!(out, "---\nsubmit: {}", self.submit_command(None));
        out
    }

    /// The shell line that submits the array (or only `indices` of it) and the report after it.
    pub fn submit_command(&self, indices: Option<&[u64]>) -> String {
        let only = indices.map_or_else(String::new, |i| {
            format!("--array={} ", i.iter().map(u64::to_string).collect::<Vec<_>>().join(","))
        });
        format!(
            "id=$(sbatch --parsable {only}{}) && sbatch --parsable --dependency=afterok:${{id%%;*}} {}",
            quote(&self.array.display().to_string()),
            quote(&self.report.display().to_string())
        )
    }

    pub fn log_of(&self, array_job: &str, index: u64) -> PathBuf {
        self.logs.join(format!("{array_job}_{index}.out"))
    }
}

/// One array task's (or job's) state as Slurm reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskState {
    pub state: String,
    pub exit_code: String,
}

const TERMINAL: [&str; 10] = [
    "COMPLETED",
    "FAILED",
    "CANCELLED",
    "TIMEOUT",
    "OUT_OF_MEMORY",
    "NODE_FAIL",
    "PREEMPTED",
    "BOOT_FAIL",
    "DEADLINE",
    "REVOKED",
];

impl TaskState {
    pub fn finished(&self) -> bool {
        TERMINAL.contains(&self.state.as_str())
    }
}

/// How the jobs ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub array_job: String,
    pub report_job: String,
    /// Array tasks that did not complete: (index, state).
    pub failed: Vec<(u64, TaskState)>,
    pub report_ok: bool,
    pub report_state: Option<TaskState>,
    /// Where the states came from (`sacct`, or `scontrol` when accounting is disabled).
    pub source: &'static str,
}

impl Outcome {
    pub fn describe(&self, scripts: &Scripts) -> String {
        let mut out = String::new();
        let done = scripts.jobs as usize - self.failed.len();
        let _ = writeln!(
            out,
            "array job {}: {done} of {} array tasks completed (states from {})",
            self.array_job, scripts.jobs, self.source
        );
        for (index, s) in &self.failed {
            let _ = writeln!(
                out,
                "failed: array task {index}: {} (exit code {}), log {}",
                s.state,
                s.exit_code,
                scripts.log_of(&self.array_job, *index).display()
            );
        }
        if self.failed.is_empty() {
            let state = self.report_state.as_ref().map_or("gone", |s| s.state.as_str());
            let _ = writeln!(
                out,
                "report job {}: {state}, log {}",
                self.report_job,
                scripts.logs.join(format!("report-{}.out", self.report_job)).display()
            );
        } else {
            let indices: Vec<u64> = self.failed.iter().map(|(i, _)| *i).collect();
            let _ = writeln!(
                out,
                "report job {} cancelled (it runs only after every array task succeeded)\n\
                 rerun only the failed array tasks (the others' results are cached):\n  {}",
                self.report_job,
                scripts.submit_command(Some(&indices))
            );
        }
        out
    }
}

fn command_output(program: &str, args: &[&str]) -> Result<String, SlurmError> {
    let line = format!("{program} {}", args.join(" "));
    let out = Command::new(program).args(args).output().map_err(|e| SlurmError::Command {
        command: line.clone(),
        message: format!("{e} (is Slurm installed here?)"),
    })?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(SlurmError::Command { command: line, message: err.trim().to_string() });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// `sbatch --parsable`'s answer: `<id>` or `<id>;<cluster>`.
fn submit(args: &[&str]) -> Result<String, SlurmError> {
    let mut full = vec!["--parsable"];
    full.extend_from_slice(args);
    let out = command_output("sbatch", &full)?;
    let id = out.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(SlurmError::Command {
            command: format!("sbatch {}", full.join(" ")),
            message: format!("answered `{}`", out.trim()),
        });
    }
    Ok(id)
}

/// Array indices of a Slurm id list: `3`, `1-4`, `[1-2,5]`, `1-8%2` (a throttle).
fn indices(text: &str) -> Vec<u64> {
    let text = text.trim_start_matches('[').trim_end_matches(']');
    let text = text.split('%').next().unwrap_or("");
    let mut out = Vec::new();
    for part in text.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                if let (Ok(a), Ok(b)) = (a.parse::<u64>(), b.parse::<u64>()) {
                    out.extend(a..=b.min(a.saturating_add(1_000_000)));
                }
            }
            None => out.extend(part.parse::<u64>().ok()),
        }
    }
    out
}

/// States per array index from `sacct -P` lines `JobID|State|ExitCode` (`12_3`, `12_[4-6]`).
fn parse_sacct(text: &str, job: &str) -> BTreeMap<u64, TaskState> {
    let mut out = BTreeMap::new();
    for line in text.lines() {
        let cols: Vec<&str> = line.split('|').collect();
        let [id, state, exit] = cols[..] else { continue };
        let Some(tail) = id.strip_prefix(job).and_then(|t| t.strip_prefix('_')) else { continue };
        let state = TaskState {
            state: state.split_whitespace().next().unwrap_or("").to_string(),
            exit_code: exit.to_string(),
        };
        for i in indices(tail) {
            out.insert(i, state.clone());
        }
    }
    out
}

/// States per array index from `scontrol show job -o` (one record a line, `Key=Value` words).
fn parse_scontrol(text: &str) -> (BTreeMap<u64, TaskState>, Option<TaskState>) {
    let mut out = BTreeMap::new();
    let mut plain = None;
    for line in text.lines() {
        let field = |key: &str| {
            line.split_whitespace().find_map(|w| w.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
        };
        let Some(state) = field("JobState") else { continue };
        let state =
            TaskState { state: state.to_string(), exit_code: field("ExitCode").unwrap_or("?").to_string() };
        match field("ArrayTaskId") {
            Some(ids) => {
                for i in indices(ids) {
                    out.insert(i, state.clone());
                }
            }
            None => plain = Some(state),
        }
    }
    (out, plain)
}

/// Reads job states, from `sacct` while it answers, else from `scontrol` (accounting
/// disabled: Slurm keeps finished jobs there for `MinJobAge`, 300 s by default).
struct Watcher {
    sacct: bool,
}

impl Watcher {
    fn source(&self) -> &'static str {
        if self.sacct {
            "sacct"
        } else {
            "scontrol"
        }
    }

    /// Array tasks' states by index, and the state of a plain (non-array) job.
    fn states(&mut self, job: &str) -> (BTreeMap<u64, TaskState>, Option<TaskState>) {
        if self.sacct {
            match command_output("sacct", &["-n", "-P", "-X", "-j", job, "-o", "JobID,State,ExitCode"]) {
                Ok(text) => {
                    let array = parse_sacct(&text, job);
                    let plain = text.lines().find_map(|l| {
                        let cols: Vec<&str> = l.split('|').collect();
                        match cols[..] {
                            [id, state, exit] if id == job => Some(TaskState {
                                state: state.split_whitespace().next().unwrap_or("").to_string(),
                                exit_code: exit.to_string(),
                            }),
                            _ => None,
                        }
                    });
                    if !array.is_empty() || plain.is_some() {
                        return (array, plain);
                    }
                    // A job sacct does not know (yet): scontrol knows it at once.
                }
                Err(_) => self.sacct = false,
            }
        }
        match command_output("scontrol", &["show", "job", "-o", job]) {
            Ok(text) => parse_scontrol(&text),
            Err(_) => (BTreeMap::new(), None),
        }
    }
}

/// Submits the array and the report job after it, then waits for them, showing progress
/// (an indicatif bar on a terminal, a line a change otherwise). While it waits it holds a
/// lease on the cache, so `cache gc` keeps what the shards write. A failed array task
/// cancels the report job (it would never start); Ctrl-C stops waiting, not the jobs.
pub fn submit_and_wait(scripts: &Scripts) -> Result<Outcome, SlurmError> {
    let cache = crate::cache::Cache::open(&scripts.cache).map_err(RunError::from)?;
    let _lease = cache.lease().map_err(RunError::from)?;
    let array_job = submit(&[&scripts.array.display().to_string()])?;
    let report_job =
        submit(&[&format!("--dependency=afterok:{array_job}"), &scripts.report.display().to_string()])?;
    eprintln!("submitted array job {array_job} ({} tasks) and report job {report_job}", scripts.jobs);
    let terminal = std::io::stderr().is_terminal();
    let bar = ProgressBar::with_draw_target(
        Some(scripts.jobs),
        if terminal { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() },
    );
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} array tasks {msg}, {elapsed}") {
        bar.set_style(style);
    }
    let mut watcher = Watcher { sacct: true };
    let mut last_line = String::new();
    let all: Vec<u64> = (1..=scripts.jobs).collect();
    let interrupted = || {
        SlurmError::Usage(format!(
            "stopped waiting; the jobs go on (squeue -j {array_job},{report_job}; scancel to stop them)"
        ))
    };
    let states = loop {
        if run::stop_requested() {
            return Err(interrupted());
        }
        let (states, _) = watcher.states(&array_job);
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for i in &all {
            *counts.entry(states.get(i).map_or("PENDING", |s| s.state.as_str())).or_default() += 1;
        }
        let finished = all.iter().filter(|i| states.get(i).is_some_and(TaskState::finished)).count();
        let text =
            counts.iter().map(|(s, n)| format!("{n} {}", s.to_lowercase())).collect::<Vec<_>>().join(", ");
        bar.set_position(finished as u64);
        bar.set_message(format!("({text})"));
        let line = format!("array job {array_job}: {text}");
        if !terminal && line != last_line {
            eprintln!("{line}");
            last_line = line;
        }
        if finished == all.len() {
            break states;
        }
        std::thread::sleep(Duration::from_secs(1));
    };
    bar.finish_and_clear();
    let failed: Vec<(u64, TaskState)> =
        states.into_iter().filter(|(i, s)| all.contains(i) && s.state != "COMPLETED").collect();
    let source = watcher.source();
    if !failed.is_empty() {
        let _ = command_output("scancel", &[&report_job]);
        return Ok(Outcome { array_job, report_job, failed, report_ok: false, report_state: None, source });
    }
    let mut report_state = None;
    for _ in 0..u32::MAX {
        if run::stop_requested() {
            return Err(interrupted());
        }
        let (_, state) = watcher.states(&report_job);
        if state.as_ref().is_some_and(TaskState::finished) {
            report_state = state;
            break;
        }
        if let Some(s) = &state {
            let line = format!("report job {report_job}: {}", s.state.to_lowercase());
            if !terminal && line != last_line {
                eprintln!("{line}");
                last_line = line;
            }
        }
        std::thread::sleep(Duration::from_secs(1));
    }
    let report_ok = report_state.as_ref().is_some_and(|s| s.state == "COMPLETED");
    Ok(Outcome { array_job, report_job, failed, report_ok, report_state, source })
}
