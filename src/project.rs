//! `inerterlab init DIR`: a project folder of one's own. Lays out what every other command
//! reads from the current directory (experiments/ with the presets, the spec reference and one
//! commented example study; templates/; a .gitignore), so that after `cd DIR` no command needs
//! `--root`.
//!
//! Every file is compiled into the binary (`include_str!` of the project's own copies), so an
//! installed `inerterlab` needs no source tree. Nothing is ever overwritten: when any of the
//! files exists already, nothing is written at all.

use crate::report::render;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The example study's file, relative to the project root.
pub const EXAMPLE_SPEC: &str = "experiments/my_study.yaml";

/// Keeps the number snapshots (`inerterlab snapshot`) under version control while the rest of
/// `reports/` and the whole cache stay out: both are recomputed from the specs.
const GITIGNORE: &str = "# Recomputed from experiments/ by `inerterlab run`.\n\
cache/\n\
reports/*\n\
# The numbers the reports print, committed so that `inerterlab check` can compare against them.\n\
!reports/*.numbers.json\n";

/// The files of the project's own experiments/ that every new project starts from.
const EXPERIMENTS: [(&str, &str); 4] = [
    ("experiments/presets/flywheels.yaml", include_str!("../experiments/presets/flywheels.yaml")),
    ("experiments/presets/vehicles.yaml", include_str!("../experiments/presets/vehicles.yaml")),
    ("experiments/REFERENCE.md", include_str!("../experiments/REFERENCE.md")),
    (EXAMPLE_SPEC, include_str!("project/example.yaml")),
];

/// Why `init` wrote nothing (or, for `Write`, stopped part-way).
#[derive(Debug, thiserror::Error)]
pub enum InitError {
    /// The files that would have been overwritten; none was written.
    #[error("{} already exist{}; init never overwrites, nothing was written", list(.paths), if .paths.len() == 1 { "s" } else { "" })]
    Exists { paths: Vec<PathBuf> },
    #[error("`{}` is not a directory", path.display())]
    NotADirectory { path: PathBuf },
    /// A file, or a link, where init would make a folder of its files; none was written.
    #[error("`{}` is in the way: init puts a directory there and never replaces a file or follows a link; nothing was written", path.display())]
    InTheWay { path: PathBuf },
    #[error("writing `{}`: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

impl InitError {
    /// 2 when the user must choose another folder, 1 when the file system failed.
    pub fn exit_code(&self) -> i32 {
        match self {
            InitError::Exists { .. } | InitError::NotADirectory { .. } | InitError::InTheWay { .. } => 2,
            InitError::Write { .. } => 1,
        }
    }
}

fn list(paths: &[PathBuf]) -> String {
    let shown: Vec<String> = paths.iter().take(3).map(|p| format!("`{}`", p.display())).collect();
    let more = paths.len().saturating_sub(shown.len());
    if more > 0 {
        format!("{} and {more} more", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

/// Every file `init` writes: (path relative to the project root, contents), in write order.
pub fn files() -> Vec<(String, &'static str)> {
    let mut files: Vec<(String, &'static str)> =
        EXPERIMENTS.iter().map(|(p, s)| (p.to_string(), *s)).collect();
    files.extend(render::builtin().into_iter().map(|(name, text)| (format!("templates/{name}"), text)));
    files.push((".gitignore".to_string(), GITIGNORE));
    files
}

/// Lays out a project in `dir` (created if missing; it may hold other files). Returns the
/// files written.
pub fn init(dir: &Path) -> Result<Vec<PathBuf>, InitError> {
    if dir.symlink_metadata().is_ok() && !dir.is_dir() {
        return Err(InitError::NotADirectory { path: dir.to_path_buf() });
    }
    let files = files();
    // Checked all at once first, so a refusal leaves the folder exactly as it was.
    let existing: Vec<PathBuf> =
        files.iter().map(|(rel, _)| dir.join(rel)).filter(|p| p.symlink_metadata().is_ok()).collect();
    if !existing.is_empty() {
        return Err(InitError::Exists { paths: existing });
    }
    // Every folder the files go in must be a real directory or not yet exist: a file there
    // would stop the writing part-way, a link would send it elsewhere.
    for (rel, _) in &files {
        let mut folder = PathBuf::new();
        for part in Path::new(rel).parent().into_iter().flat_map(Path::components) {
            folder.push(part);
            let at = dir.join(&folder);
            match at.symlink_metadata() {
                Ok(m) if !m.is_dir() => return Err(InitError::InTheWay { path: at }),
                _ => {}
            }
        }
    }
    let mut written = Vec::with_capacity(files.len());
    for (rel, text) in files {
        let path = dir.join(rel);
        if let Err(source) = write_new(&path, text) {
            // What failed after the checks (a full disk): take back what was written.
            for done in &written {
                let _ = std::fs::remove_file(done);
            }
            return Err(InitError::Write { path, source });
        }
        written.push(path);
    }
    Ok(written)
}

/// Writes a file that must not exist yet (`create_new`: a file appearing since the check above
/// is still not overwritten).
fn write_new(path: &Path, text: &str) -> std::io::Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let mut file = std::fs::OpenOptions::new().write(true).create_new(true).open(path)?;
    file.write_all(text.as_bytes())
}
