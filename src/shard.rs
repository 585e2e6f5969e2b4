//! Shards: the K-th of N deterministic slices of a run's tasks, so a job array (Slurm, GNU
//! parallel, a Kubernetes indexed Job, a CI matrix) can split one sweep over machines that
//! share one cache.
//!
//! A task belongs to a shard by its key alone (the key's first 64 bits modulo N), never by
//! its position among the specs or among the tasks still missing: the shards of one array
//! start at different times, each seeing a different set of tasks already cached, and they
//! must still agree on who computes what. So the slices are disjoint and cover every task
//! however the specs are ordered, listed or partly computed; keys are uniform hashes, so the
//! slices are even to within sampling noise.

use std::fmt;

/// One slice of N, numbered from 1 (`--shard 1/4` .. `--shard 4/4`, as Slurm's `--array=1-4`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

/// A `--shard` that cannot be used, with why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--shard {given}: {reason}")]
pub struct ShardError {
    pub given: String,
    pub reason: String,
}

/// Slurm's variables for `--shard slurm`.
pub const SLURM_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
pub const SLURM_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";

impl Shard {
    /// `K/N` (1 <= K <= N), or `slurm`: `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`
    /// read through `env` (the array numbered from 1, `--array=1-N`).
    pub fn parse(text: &str, env: impl Fn(&str) -> Option<String>) -> Result<Shard, ShardError> {
        let fail = |reason: String| ShardError { given: text.to_string(), reason };
        if text == "slurm" {
            let var = |name: &str| {
                env(name).ok_or_else(|| fail(format!("`{name}` is not set (not inside a Slurm job array?)")))
            };
            let (id, count) = (var(SLURM_TASK_ID)?, var(SLURM_TASK_COUNT)?);
            return Shard::parse_fraction(&format!("{id}/{count}")).map_err(|e| {
                fail(format!(
                    "{SLURM_TASK_ID}={id}, {SLURM_TASK_COUNT}={count}: {} (number the array from 1, \
                     `--array=1-N`; a resubmitted part of an array has its own count, so give \
                     `--shard $SLURM_ARRAY_TASK_ID/N` there)",
                    e.reason
                ))
            });
        }
        Shard::parse_fraction(text)
    }

    /// `K/N` alone.
    fn parse_fraction(text: &str) -> Result<Shard, ShardError> {
        let fail = |reason: String| ShardError { given: text.to_string(), reason };
        let (k, n) = text.split_once('/').ok_or_else(|| fail("expected K/N (e.g. 2/4) or `slurm`".into()))?;
        let number = |s: &str, what: &str| {
            s.trim().parse::<u64>().map_err(|_| fail(format!("{what} `{s}` is not a whole number")))
        };
        let (index, count) = (number(k, "K")?, number(n, "N")?);
        if count == 0 || index == 0 || index > count {
            return Err(fail(format!("K must be 1 to N (N >= 1), got {index}/{count}")));
        }
        Ok(Shard { index, count })
    }

    /// Whether the task of `key` (lowercase hex, as every task key is) is this shard's.
    pub fn owns(&self, key: &str) -> bool {
        let head = key.get(..16).and_then(|h| u64::from_str_radix(h, 16).ok()).unwrap_or(0);
        head % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
