//! Writing outputs whole or not at all.
//!
//! - [`write_files`]: a few files into a directory, each written under a temporary name
//!   and renamed into place only after all of them were written (`auv plan`).
//! - [`StagedDir`]: a whole output directory built under a temporary sibling name and
//!   renamed into place at the end (`auv run`, `auv paper`). An existing non-empty target
//!   is refused unless the caller asked to replace it; it is then replaced whole, never
//!   mixed with old results. Dropping an uncommitted [`StagedDir`] deletes the staging
//!   directory.

use std::ffi::OsString;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::error::invalid_input;

/// `dir/.name.<tag>-<pid>`: a sibling of `dir/name` that no other run of ours uses.
fn sibling(path: &Path, tag: &str) -> anyhow::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        invalid_input(format!("{}: not a file or directory name", path.display()))
    })?;
    let mut s = OsString::from(".");
    s.push(name);
    s.push(format!(".{tag}-{}", std::process::id()));
    Ok(path.with_file_name(s))
}

/// Writes `files` (name, content) into `dir`, creating it if needed. Every file is first
/// written completely under a temporary name in `dir`; only then are they renamed into
/// place, so a failure never leaves a half-written file under a final name.
///
/// # Errors
/// When `dir` cannot be created or a file cannot be written (the temporary files are
/// removed).
pub fn write_files(dir: &Path, files: &[(&str, &[u8])]) -> anyhow::Result<Vec<PathBuf>> {
    fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create directory", dir.display()))?;
    let mut staged = Vec::with_capacity(files.len());
    let cleanup = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = fs::remove_file(tmp);
        }
    };
    for (name, content) in files {
        let target = dir.join(name);
        let tmp = sibling(&target, "partial")?;
        if let Err(e) = fs::write(&tmp, content) {
            let _ = fs::remove_file(&tmp);
            cleanup(&staged);
            return Err(e).with_context(|| format!("{}: cannot write", target.display()));
        }
        staged.push((tmp, target));
    }
    let mut written = Vec::with_capacity(staged.len());
    for (k, (tmp, target)) in staged.iter().enumerate() {
        if let Err(e) = fs::rename(tmp, target) {
            cleanup(&staged[k..]);
            return Err(e).with_context(|| format!("{}: cannot write", target.display()));
        }
        written.push(target.clone());
    }
    Ok(written)
}

/// True when `path` is a directory with at least one entry.
fn non_empty_dir(path: &Path) -> io::Result<bool> {
    Ok(fs::read_dir(path)?.next().is_some())
}

/// An output directory under construction; see the module docs.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    replace: bool,
    committed: bool,
}

impl StagedDir {
    /// Checks that `target` may be written and creates the staging directory next to it.
    ///
    /// # Errors
    /// Invalid input when `target` exists and is not a directory, or is a non-empty
    /// directory and `replace` is false; an I/O error when the staging directory cannot be
    /// created.
    pub fn new(target: &Path, replace: bool) -> anyhow::Result<Self> {
        Self::check_target(target, replace)?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent)
            .with_context(|| format!("{}: cannot create directory", parent.display()))?;
        let staging = sibling(target, "partial")?;
        if staging.exists() {
            fs::remove_dir_all(&staging).with_context(|| {
                format!(
                    "{}: cannot remove a stale staging directory",
                    staging.display()
                )
            })?;
        }
        fs::create_dir(&staging)
            .with_context(|| format!("{}: cannot create directory", staging.display()))?;
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            replace,
            committed: false,
        })
    }

    fn check_target(target: &Path, replace: bool) -> anyhow::Result<()> {
        match fs::symlink_metadata(target) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(e).with_context(|| format!("{}: cannot inspect", target.display())),
            Ok(meta) if !meta.is_dir() => Err(invalid_input(format!(
                "--out {}: exists and is not a directory",
                target.display()
            ))),
            Ok(_) => {
                let full = non_empty_dir(target)
                    .with_context(|| format!("{}: cannot list", target.display()))?;
                if full && !replace {
                    Err(invalid_input(format!(
                        "--out {}: directory exists and is not empty; choose another \
                         directory or pass --force to replace it whole",
                        target.display()
                    )))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// The staging directory: write everything here.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final directory.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the staging directory into place, replacing an existing target whole (it was
    /// checked at [`StagedDir::new`] and is checked again here).
    ///
    /// # Errors
    /// Invalid input when the target became non-empty meanwhile and replacing was not
    /// allowed; an I/O error when a rename fails (the old target is then restored).
    pub fn commit(mut self) -> anyhow::Result<PathBuf> {
        Self::check_target(&self.target, self.replace)?;
        let old = if self.target.exists() {
            let old = sibling(&self.target, "old")?;
            if old.exists() {
                fs::remove_dir_all(&old)
                    .with_context(|| format!("{}: cannot remove", old.display()))?;
            }
            fs::rename(&self.target, &old).with_context(|| {
                format!(
                    "{}: cannot move the old results away",
                    self.target.display()
                )
            })?;
            Some(old)
        } else {
            None
        };
        if let Err(e) = fs::rename(&self.staging, &self.target) {
            if let Some(old) = &old {
                let _ = fs::rename(old, &self.target);
            }
            return Err(e).with_context(|| {
                format!(
                    "{}: cannot move the results into place",
                    self.target.display()
                )
            });
        }
        self.committed = true;
        if let Some(old) = old {
            fs::remove_dir_all(&old).with_context(|| {
                format!(
                    "{}: results are in place, but the old ones could not be removed",
                    old.display()
                )
            })?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("auv-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).expect("scratch dir");
        d
    }

    #[test]
    fn staged_dir_refuses_replaces_and_cleans_up() {
        let root = scratch("staged");
        let target = root.join("out");
        // a fresh target
        let s = StagedDir::new(&target, false).expect("fresh target");
        fs::write(s.path().join("a.txt"), "1").expect("write");
        assert!(!target.exists(), "nothing appears before commit");
        s.commit().expect("commit");
        assert_eq!(fs::read_to_string(target.join("a.txt")).expect("a"), "1");
        // now non-empty: refused without replace
        let err = StagedDir::new(&target, false).expect_err("refused");
        assert!(crate::error::is_user_error(&err));
        assert!(err.to_string().contains("--force"), "{err}");
        // replaced whole with replace
        let s = StagedDir::new(&target, true).expect("replace allowed");
        fs::write(s.path().join("b.txt"), "2").expect("write");
        s.commit().expect("commit");
        assert!(!target.join("a.txt").exists(), "old results are gone");
        assert!(target.join("b.txt").exists());
        // dropped without commit: no trace
        let s = StagedDir::new(&root.join("other"), false).expect("fresh");
        let staging = s.path().to_path_buf();
        drop(s);
        assert!(!staging.exists());
        assert!(!root.join("other").exists());
        let left: Vec<_> = fs::read_dir(&root).expect("list").collect();
        assert_eq!(left.len(), 1, "only `out` remains: {left:?}");
        // a file in the way
        fs::write(root.join("file"), "x").expect("write");
        assert!(crate::error::is_user_error(
            &StagedDir::new(&root.join("file"), true).expect_err("a file")
        ));
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn write_files_leaves_no_temporaries() {
        let root = scratch("files");
        let dir = root.join("a/b");
        let written = write_files(&dir, &[("x.csv", b"1\n"), ("y.csv", b"2\n")]).expect("write");
        assert_eq!(written.len(), 2);
        let mut names: Vec<String> = fs::read_dir(&dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["x.csv", "y.csv"]);
        let _ = fs::remove_dir_all(&root);
    }
}
