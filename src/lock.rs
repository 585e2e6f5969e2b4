//! Advisory locks between concurrent `inerterlab` processes on one project (`flock(2)`, which
//! the kernel drops when the holder exits, however it exits, so a killed run never leaves a
//! lock held).
//!
//! - A report's files are replaced under a lock on the reports directory itself (no lock
//!   file to litter it), so two runs never leave `paper.html` of one beside `paper.md` of
//!   the other.
//! - Each `run` holds a lease, `cache/.tmp-lease-<pid>-<n>`, for as long as it may read or
//!   write entries; `cache gc` keeps every entry written since the oldest live lease began (a
//!   lease whose lock can be taken belongs to a dead process and is removed). The `.tmp-`
//!   prefix marks it as one of the files the cache never reads as an entry. gc holds the
//!   cache directory's exclusive lock while it works, and a lease is taken under its shared
//!   lock, so no run can start unseen in the middle of a gc.

use crate::safe_fs;
use std::fs::{self, File, OpenOptions};
use std::io;
use std::os::unix::fs::OpenOptionsExt as _;
use std::os::unix::io::AsRawFd as _;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// An exclusive lock on a file, held until dropped.
#[derive(Debug)]
pub struct FileLock {
    _file: File,
}

fn flock(file: &File, operation: libc::c_int) -> io::Result<()> {
    loop {
        // SAFETY: flock on a file descriptor we own.
        if unsafe { libc::flock(file.as_raw_fd(), operation) } == 0 {
            return Ok(());
        }
        let e = io::Error::last_os_error();
        // A signal (Ctrl-C's handler) interrupts a wait: wait again.
        if e.kind() != io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
}

fn lock_directory(dir: &Path, operation: libc::c_int) -> io::Result<FileLock> {
    let file = OpenOptions::new().read(true).custom_flags(libc::O_DIRECTORY | libc::O_CLOEXEC).open(dir)?;
    flock(&file, operation)?;
    Ok(FileLock { _file: file })
}

impl FileLock {
    /// Waits for an exclusive lock on the directory `dir` (which must exist).
    pub fn directory(dir: &Path) -> io::Result<FileLock> {
        lock_directory(dir, libc::LOCK_EX)
    }
}

/// A live run's claim on the cache: entries written since it began are not garbage.
#[derive(Debug)]
pub struct Lease {
    path: PathBuf,
    _file: File,
}

/// The name every lease file starts with.
pub const LEASE_PREFIX: &str = ".tmp-lease-";

impl Lease {
    /// Takes a lease on `cache_dir` (which must exist), held until dropped. Waits while a
    /// `cache gc` holds the directory's exclusive lock, so a gc never misses a run that
    /// started after it looked for leases.
    pub fn take(cache_dir: &Path) -> io::Result<Lease> {
        let _no_gc = lock_directory(cache_dir, libc::LOCK_SH)?;
        let path = cache_dir.join(format!("{LEASE_PREFIX}{}", safe_fs::unique()));
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
            .mode(0o644)
            .open(&path)?;
        // Shared: a lease only has to be told apart from a dead one (gc tries LOCK_EX).
        flock(&file, libc::LOCK_SH)?;
        Ok(Lease { path, _file: file })
    }
}

impl Drop for Lease {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// When the oldest live lease on `cache_dir` began (its file's modification time, on the
/// same clock as the entries' files), with how many leases are live. Leases of processes
/// that have died are removed on the way.
pub fn oldest_live_lease(cache_dir: &Path) -> io::Result<(Option<SystemTime>, usize)> {
    let entries = match fs::read_dir(cache_dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok((None, 0)),
        Err(e) => return Err(e),
    };
    let (mut oldest, mut live) = (None::<SystemTime>, 0);
    for entry in entries {
        let entry = entry?;
        if !entry.file_name().to_string_lossy().starts_with(LEASE_PREFIX) {
            continue;
        }
        let path = entry.path();
        let Ok(file) = OpenOptions::new().read(true).custom_flags(libc::O_NOFOLLOW).open(&path) else {
            continue;
        };
        // SAFETY: flock on a file descriptor we own.
        let free = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0;
        if free {
            // Nobody holds it: its run is gone.
            let _ = fs::remove_file(&path);
            continue;
        }
        live += 1;
        if let Ok(t) = file.metadata().and_then(|m| m.modified()) {
            oldest = Some(oldest.map_or(t, |o| o.min(t)));
        }
    }
    Ok((oldest, live))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lease_is_live_until_dropped() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(oldest_live_lease(dir.path()).unwrap(), (None, 0));
        let lease = Lease::take(dir.path()).unwrap();
        let (oldest, live) = oldest_live_lease(dir.path()).unwrap();
        assert!(oldest.is_some());
        assert_eq!(live, 1);
        drop(lease);
        assert_eq!(oldest_live_lease(dir.path()).unwrap(), (None, 0));
        // A lease file nobody holds (its process was killed) is dead and removed.
        let dead = dir.path().join(format!("{LEASE_PREFIX}1-0"));
        fs::write(&dead, "").unwrap();
        assert_eq!(oldest_live_lease(dir.path()).unwrap(), (None, 0));
        assert!(!dead.exists());
    }
}
