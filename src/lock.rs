//! Locks and leases between concurrent `inerterlab` processes on one project, possibly on
//! several machines sharing the project over NFS or Lustre.
//!
//! - A report's files are replaced under an advisory lock (`flock(2)`) on the reports
//!   directory itself (no lock file to litter it), so two runs never leave `paper.html` of one
//!   beside `paper.md` of the other.
//! - Each `run` (each shard of a job array, and `slurm --submit` while it waits) holds a lease,
//!   `cache/.tmp-lease-<pid>-<n>`, recording its host, pid and start (on the file system's
//!   clock), and touched every 30 s while it lives. `cache gc` keeps every entry written since
//!   the oldest live lease began, and everything written since gc itself began. The `.tmp-`
//!   prefix marks it as one of the files the cache never reads as an entry.
//!
//! Correctness does not rest on `flock`: on NFS and Lustre it may be unsupported, or local to
//! one client. A lease is live while its heartbeat is fresh (or its flock is held); it is dead
//! only when nobody holds it and its heartbeat is stale, or its host is this one and its
//! process is gone. So a run on another machine is never taken for dead by its lock alone.
//! flock is still taken where it works: a dead run on this host is then seen at once.

use crate::safe_fs;
use std::fs::{self, File, OpenOptions};
use std::io;
use std::os::unix::fs::OpenOptionsExt as _;
use std::os::unix::io::AsRawFd as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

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

/// Whether an error says this file system has no flock (NFS without a lock manager, Lustre
/// mounted without `flock`): then leases fall back on their heartbeats alone.
fn unsupported(e: &io::Error) -> bool {
    matches!(
        e.raw_os_error(),
        Some(libc::ENOLCK) | Some(libc::EOPNOTSUPP) | Some(libc::ENOSYS) | Some(libc::EINVAL)
    )
}

/// [`lock_directory`] where flock works; nothing where it does not.
fn lock_directory_if_supported(dir: &Path, operation: libc::c_int) -> io::Result<Option<FileLock>> {
    match lock_directory(dir, operation) {
        Ok(lock) => Ok(Some(lock)),
        Err(e) if unsupported(&e) => Ok(None),
        Err(e) => Err(e),
    }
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
    stop: std::sync::Arc<(std::sync::Mutex<bool>, std::sync::Condvar)>,
    heartbeat: Option<std::thread::JoinHandle<()>>,
}

/// The name every lease file starts with.
pub const LEASE_PREFIX: &str = ".tmp-lease-";

/// How often a live lease is touched, and when an untouched one is taken for dead.
pub const HEARTBEAT: Duration = Duration::from_secs(30);
pub const STALE_AFTER: Duration = Duration::from_secs(300);

/// This machine's name (leases of other hosts cannot be judged by their pid).
fn hostname() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most buf.len() bytes into buf.
    if unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } != 0 {
        return String::new();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

/// Sets a file's times to the file system's now (the server's clock on NFS), as `touch`.
fn touch(file: &File) -> io::Result<()> {
    // SAFETY: futimens with a null times pointer sets both times to now.
    if unsafe { libc::futimens(file.as_raw_fd(), std::ptr::null()) } == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

fn nanos(t: SystemTime) -> u128 {
    t.duration_since(SystemTime::UNIX_EPOCH).map_or(0, |d| d.as_nanos())
}

/// What a lease file records.
#[derive(Debug, PartialEq)]
struct LeaseRecord {
    host: String,
    pid: i32,
    started: SystemTime,
}

impl LeaseRecord {
    fn text(&self) -> String {
        format!("host={}\npid={}\nstarted_ns={}\n", self.host, self.pid, nanos(self.started))
    }

    fn parse(text: &str) -> Option<LeaseRecord> {
        let field = |k: &str| text.lines().find_map(|l| l.strip_prefix(k).and_then(|v| v.strip_prefix('=')));
        let started: u64 = field("started_ns")?.parse::<u128>().ok()?.try_into().ok()?;
        Some(LeaseRecord {
            host: field("host")?.to_string(),
            pid: field("pid")?.parse().ok()?,
            started: SystemTime::UNIX_EPOCH + Duration::from_nanos(started),
        })
    }
}

/// Whether process `pid` of this host is gone.
fn gone(pid: i32) -> bool {
    // SAFETY: kill with signal 0 only asks whether the process exists.
    pid > 0
        && unsafe { libc::kill(pid, 0) } == -1
        && io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
}

impl Lease {
    /// Takes a lease on `cache_dir` (which must exist), held until dropped. Waits while a
    /// `cache gc` holds the directory's exclusive lock where flock works (elsewhere gc keeps
    /// whatever was written since it began, which covers a run starting meanwhile).
    pub fn take(cache_dir: &Path) -> io::Result<Lease> {
        let _no_gc = lock_directory_if_supported(cache_dir, libc::LOCK_SH)?;
        let path = cache_dir.join(format!("{LEASE_PREFIX}{}", safe_fs::unique()));
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
            .mode(0o644)
            .open(&path)?;
        // Shared: a lease only has to be told apart from a dead one (gc tries LOCK_EX).
        match flock(&file, libc::LOCK_SH) {
            Err(e) if !unsupported(&e) => return Err(e),
            _ => {}
        }
        // Its start on the file system's clock, the one that stamps the entries.
        let started = file.metadata()?.modified()?;
        let record = LeaseRecord { host: hostname(), pid: std::process::id() as i32, started };
        std::io::Write::write_all(&mut file, record.text().as_bytes())?;
        let stop = std::sync::Arc::new((std::sync::Mutex::new(false), std::sync::Condvar::new()));
        let beat = file.try_clone()?;
        let signal = stop.clone();
        let heartbeat = std::thread::Builder::new().name("lease heartbeat".into()).spawn(move || {
            let (stopped, wake) = &*signal;
            let mut stopped = stopped.lock().unwrap_or_else(|p| p.into_inner());
            while !*stopped {
                let (guard, timeout) =
                    wake.wait_timeout(stopped, HEARTBEAT).unwrap_or_else(|p| p.into_inner());
                stopped = guard;
                if timeout.timed_out() && !*stopped {
                    let _ = touch(&beat);
                }
            }
        })?;
        Ok(Lease { path, _file: file, stop, heartbeat: Some(heartbeat) })
    }
}

impl Drop for Lease {
    fn drop(&mut self) {
        let (stopped, wake) = &*self.stop;
        *stopped.lock().unwrap_or_else(|p| p.into_inner()) = true;
        wake.notify_all();
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
        let _ = fs::remove_file(&self.path);
    }
}

/// The file system's clock now: the modification time of a file just created in `dir`.
pub fn file_system_now(dir: &Path) -> io::Result<SystemTime> {
    let probe = dir.join(format!("{LEASE_PREFIX}clock-{}", safe_fs::unique()));
    safe_fs::create_new_unsynced(&probe, b"")?;
    let now = fs::symlink_metadata(&probe).and_then(|m| m.modified());
    let _ = fs::remove_file(&probe);
    now
}

/// When the oldest live lease on `cache_dir` began (on the file system's clock, as the
/// entries' times), with how many leases are live. Dead leases are removed on the way.
pub fn oldest_live_lease(cache_dir: &Path) -> io::Result<(Option<SystemTime>, usize)> {
    let entries = match fs::read_dir(cache_dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok((None, 0)),
        Err(e) => return Err(e),
    };
    let now = file_system_now(cache_dir)?;
    let here = hostname();
    let (mut oldest, mut live) = (None::<SystemTime>, 0);
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.starts_with(LEASE_PREFIX) || name.starts_with(&format!("{LEASE_PREFIX}clock-")) {
            continue;
        }
        let path = entry.path();
        let Ok(file) = safe_fs::open_regular(&path, safe_fs::Links::Refuse) else { continue };
        let record = safe_fs::read_capped(&path, safe_fs::Links::Refuse, 4096)
            .ok()
            .and_then(|b| LeaseRecord::parse(&String::from_utf8_lossy(&b)));
        let Ok(touched) = file.metadata().and_then(|m| m.modified()) else { continue };
        // SAFETY: flock on a file descriptor we own.
        let held = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0
            && io::Error::last_os_error().raw_os_error() == Some(libc::EWOULDBLOCK);
        let fresh = now.duration_since(touched).map_or(true, |age| age < STALE_AFTER);
        let dead_here = record.as_ref().is_some_and(|r| r.host == here && gone(r.pid));
        if dead_here || (!held && !fresh) {
            let _ = fs::remove_file(&path);
            continue;
        }
        live += 1;
        let began = record.map_or(touched, |r| r.started.min(touched));
        oldest = Some(oldest.map_or(began, |o| o.min(began)));
    }
    Ok((oldest, live))
}

/// Holds off new leases during a gc where flock works (see [`Lease::take`]).
pub fn exclude_new_leases(cache_dir: &Path) -> io::Result<Option<FileLock>> {
    lock_directory_if_supported(cache_dir, libc::LOCK_EX)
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
        // A lease of a process of this host that has gone (killed) is dead and removed,
        // though its heartbeat is fresh.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id() as i32;
        child.wait().unwrap();
        let record = LeaseRecord { host: hostname(), pid, started: SystemTime::now() };
        let dead = dir.path().join(format!("{LEASE_PREFIX}{pid}-0"));
        fs::write(&dead, record.text()).unwrap();
        assert_eq!(oldest_live_lease(dir.path()).unwrap(), (None, 0));
        assert!(!dead.exists());
        // One of another host, not locked here (NFS without locks): live while fresh.
        let other = LeaseRecord { host: "elsewhere".into(), pid, started: SystemTime::now() };
        let remote = dir.path().join(format!("{LEASE_PREFIX}{pid}-1"));
        fs::write(&remote, other.text()).unwrap();
        assert_eq!(oldest_live_lease(dir.path()).unwrap().1, 1);
        // And dead once its heartbeat is stale.
        let old = SystemTime::now() - STALE_AFTER - Duration::from_secs(60);
        File::options().write(true).open(&remote).unwrap().set_modified(old).unwrap();
        assert_eq!(oldest_live_lease(dir.path()).unwrap(), (None, 0));
        assert!(!remote.exists());
    }
}
