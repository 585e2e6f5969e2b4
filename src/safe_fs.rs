//! File operations for the places a user or an attacker may have left links: `cache/`,
//! `reports/`, `templates/` and spec files. Opens never block on a FIFO (`O_NONBLOCK`, then the
//! opened file must be a regular file), reads are capped, and the cache and reports open with
//! `O_NOFOLLOW` so a symlink planted there is refused rather than followed. New files are
//! created with `O_CREAT | O_EXCL` under a name unique to the process, so nothing that was
//! already at that name (a symlink to elsewhere above all) is written through.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read as _, Write as _};
use std::os::unix::fs::OpenOptionsExt as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Whether the last component of a path may be a symlink to follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Links {
    /// Refuse a symlink (ELOOP): cache entries, report files.
    Refuse,
    /// Follow it, but the target must still be a regular file: a spec or preset a user
    /// linked on purpose.
    Follow,
}

fn not_regular(path: &Path, what: &str) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, format!("{} is {what}, not a regular file", path.display()))
}

/// Opens a regular file for reading. A symlink (with [`Links::Refuse`]), a FIFO, a device or
/// a directory is an error, and opening never blocks.
pub fn open_regular(path: &Path, links: Links) -> io::Result<File> {
    let mut flags = libc::O_NONBLOCK | libc::O_CLOEXEC;
    if links == Links::Refuse {
        flags |= libc::O_NOFOLLOW;
    }
    let file = match OpenOptions::new().read(true).custom_flags(flags).open(path) {
        Ok(f) => f,
        // ELOOP is how O_NOFOLLOW reports a symlink: say so in words.
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) && links == Links::Refuse => {
            return Err(not_regular(path, "a symbolic link (not followed)"))
        }
        Err(e) => return Err(e),
    };
    let kind = file.metadata()?.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() { "a directory" } else { "a device, FIFO or socket" };
        return Err(not_regular(path, what));
    }
    Ok(file)
}

/// The whole of a regular file, refusing one longer than `cap` bytes without reading past it.
pub fn read_capped(path: &Path, links: Links, cap: u64) -> io::Result<Vec<u8>> {
    let file = open_regular(path, links)?;
    let mut bytes = Vec::new();
    file.take(cap.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{} is larger than the limit of {cap} bytes", path.display()),
        ));
    }
    Ok(bytes)
}

/// A file a spec names by a path relative to the project `root` (a measured road profile),
/// read as [`read_capped`] reads (a regular file, never blocking, at most `cap` bytes) and only
/// from inside the project: the path is relative without `..`, and once its links are
/// resolved it is still under `root`, so a spec cannot pull in a file from elsewhere.
pub fn read_inside(root: &Path, relative: &str, cap: u64) -> io::Result<Vec<u8>> {
    let refuse = |why: String| io::Error::new(io::ErrorKind::InvalidInput, why);
    let rel = Path::new(relative);
    if relative.is_empty() || !rel.components().all(|c| matches!(c, std::path::Component::Normal(_))) {
        return Err(refuse(format!(
            "`{relative}` must be a path inside the project, relative to its root, without `..`"
        )));
    }
    // Resolving the links only stats: it never opens the file, so a FIFO cannot block it.
    let target = fs::canonicalize(root.join(rel))?;
    if !target.starts_with(fs::canonicalize(root)?) {
        return Err(refuse(format!("`{relative}` is a link to {}, outside the project", target.display())));
    }
    read_capped(&target, Links::Follow, cap)
}

/// `<pid>-<n>`: text no other process or thread of this one gets at the same time.
pub fn unique() -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    format!("{}-{n}", std::process::id())
}

/// A name in `dir` no other process or thread is using: `.<stem>.tmp-<pid>-<n>`. It does not
/// end in the target's extension, so a directory scan by extension never takes it for one.
pub fn temp_name(dir: &Path, stem: &str) -> PathBuf {
    dir.join(format!(".{stem}.tmp-{}", unique()))
}

/// Removes the temp files of `dir` (`temp_name`'s) whose writing process is gone: a run killed
/// outright (SIGKILL, power cut) between staging and renaming leaves them. A live process's
/// temps are left alone, whoever it is; links and directories are never touched.
pub fn remove_orphan_temps(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix('.')
            .and_then(|rest| rest.rsplit_once(".tmp-"))
            .and_then(|(_, tail)| tail.split('-').next())
            .and_then(|pid| pid.parse::<libc::pid_t>().ok())
        else {
            continue;
        };
        // SAFETY: kill with signal 0 only asks whether the process exists.
        let gone = pid > 0
            && unsafe { libc::kill(pid, 0) } == -1
            && io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
        if gone && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Creates `path` (which must not exist: `O_EXCL`, and `O_NOFOLLOW` for a dangling link),
/// writes `bytes` and syncs them.
pub fn create_new(path: &Path, bytes: &[u8]) -> io::Result<()> {
    create_new_file(path, bytes)?.sync_all()
}

/// [`create_new`] without the sync: for files whose readers check them whole (a checksum),
/// so a crash's torn file is caught, never trusted.
pub fn create_new_unsynced(path: &Path, bytes: &[u8]) -> io::Result<()> {
    create_new_file(path, bytes).map(drop)
}

/// An empty file created as [`create_new`] creates one, open for writing, unsynced.
pub fn create_new_empty(path: &Path) -> io::Result<File> {
    create_new_file(path, &[])
}

fn create_new_file(path: &Path, bytes: &[u8]) -> io::Result<File> {
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
        .mode(0o644)
        .open(path)?;
    file.write_all(bytes)?;
    Ok(file)
}

/// A file written under a temp name of its own beside `path` ([`temp_name`], created as
/// [`create_new`] creates one), renamed over `path` by [`Staged::commit`] and removed if dropped
/// before: a reader sees the old file or the whole new one, and neither a link planted at the
/// temp name (it is new, `O_EXCL | O_NOFOLLOW`) nor one at `path` (rename(2) replaces a link,
/// never follows it) is written through. Every write of the tool outside the cache goes this
/// way (reports, snapshots, `results --output`, the Slurm scripts).
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    file: File,
    committed: bool,
}

impl Staged {
    pub fn new(path: &Path) -> io::Result<Staged> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = path.file_name().map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
        let tmp = temp_name(dir, &name);
        let file = create_new_empty(&tmp)?;
        Ok(Staged { tmp, path: path.to_path_buf(), file, committed: false })
    }

    /// The temp file, open for writing.
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// Syncs the temp file and renames it over the target (on failure the temp is removed).
    pub fn commit(mut self) -> io::Result<()> {
        self.file.sync_all()?;
        fs::rename(&self.tmp, &self.path)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// `bytes` written to `path` as [`Staged`] writes: whole or not at all, never through a link.
pub fn replace(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut staged = Staged::new(path)?;
    staged.file().write_all(bytes)?;
    staged.commit()
}

/// A directory that must be a real directory: created when missing; a symlink in its place
/// is replaced by a directory (removing a link deletes nothing it points to), so nothing is
/// ever written or deleted through it.
pub fn real_dir(path: &Path) -> io::Result<()> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            // Another process may be replacing the same link: either of us may remove it and
            // create the directory.
            match fs::remove_file(path) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
            match fs::create_dir(path) {
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && path.is_dir() => Ok(()),
                r => r,
            }
        }
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!("{} is a file where a directory should be", path.display()),
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => fs::create_dir_all(path),
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_fifos_and_devices_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target");
        fs::write(&target, "x").unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        assert!(open_regular(&link, Links::Refuse).is_err());
        assert!(open_regular(&link, Links::Follow).is_ok());
        let fifo = dir.path().join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        assert!(open_regular(&fifo, Links::Follow).is_err());
        assert!(open_regular(Path::new("/dev/zero"), Links::Follow).is_err());
        assert!(read_capped(&target, Links::Follow, 0).is_err());
        assert_eq!(read_capped(&target, Links::Follow, 1).unwrap(), b"x");
    }

    #[test]
    fn read_inside_stays_inside_the_root() {
        let outer = tempfile::tempdir().unwrap();
        let root = outer.path().join("project");
        fs::create_dir_all(root.join("roads")).unwrap();
        fs::write(root.join("roads/a.csv"), "x").unwrap();
        fs::write(outer.path().join("secret"), "s").unwrap();
        std::os::unix::fs::symlink(root.join("roads/a.csv"), root.join("roads/in.csv")).unwrap();
        std::os::unix::fs::symlink(outer.path().join("secret"), root.join("roads/out.csv")).unwrap();
        assert_eq!(read_inside(&root, "roads/a.csv", 10).unwrap(), b"x");
        assert_eq!(read_inside(&root, "roads/in.csv", 10).unwrap(), b"x");
        for bad in ["roads/out.csv", "../secret", "roads/../../secret", "", "/etc/hostname"] {
            let e = read_inside(&root, bad, 10).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{bad}: {e}");
        }
        assert!(read_inside(&root, "roads/a.csv", 0).is_err());
    }

    #[test]
    fn create_new_never_writes_through_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let outside = dir.path().join("outside");
        fs::write(&outside, "keep").unwrap();
        let planted = dir.path().join("planted");
        std::os::unix::fs::symlink(&outside, &planted).unwrap();
        assert!(create_new(&planted, b"evil").is_err());
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).unwrap();
        assert!(create_new(&dangling, b"evil").is_err());
        assert!(!dir.path().join("nowhere").exists());
        assert_eq!(fs::read_to_string(&outside).unwrap(), "keep");
    }
}
