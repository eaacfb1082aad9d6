//! Writing outputs whole or not at all, and never over somebody else's files.
//!
//! - [`StagedDir`]: a whole output directory built under a temporary sibling name
//!   (`.DIR.partial-PID`) and renamed into place at the end (`auv run`, `auv paper`,
//!   `auv plan`). Every directory it creates holds a marker file [`MARKER`] naming the
//!   command and version that wrote it. An existing target is replaced whole (never mixed
//!   with old results) only when it is empty, or holds the marker and the caller may replace
//!   it ([`Rules`]); a non-empty directory without the marker is never replaced, and neither
//!   is a directory that contains the current directory or a protected file (the scenario
//!   files). Dropping an uncommitted [`StagedDir`] deletes the staging directory; the
//!   leftovers of a run that was killed (`.DIR.partial-PID`, `.DIR.old-PID` whose process
//!   PID is no longer running) are removed by the next run into the same place.
//! - [`write_files`]: a few files into a directory, each written under a temporary name
//!   and renamed into place only after all of them were written (`auv plan --guess-out`,
//!   `auv bench`).

use std::ffi::OsString;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::error::invalid_input;

/// Name of the marker file in every output directory `auv` creates.
pub const MARKER: &str = ".auv-output";

/// The first line of [`MARKER`] for `command` (`run`, `paper`, `plan`).
fn marker_text(command: &str) -> String {
    format!(
        "auv output of `auv {command}` (auv {})\n\
         `auv {command} --force` replaces a directory only when it holds this file.\n",
        env!("CARGO_PKG_VERSION")
    )
}

/// The command named by the marker file of `dir`, if it has a valid one.
pub fn marker_command(dir: &Path) -> Option<String> {
    let path = dir.join(MARKER);
    let meta = fs::symlink_metadata(&path).ok()?;
    if !meta.is_file() || meta.len() > 4096 {
        return None;
    }
    let text = fs::read_to_string(&path).ok()?;
    let rest = text.lines().next()?.strip_prefix("auv output of `auv ")?;
    let command = rest.split('`').next()?;
    (!command.is_empty() && command.bytes().all(|c| c.is_ascii_lowercase()))
        .then(|| command.to_string())
}

/// `dir/.name.<tag>-<pid>`: a sibling of `dir/name` that no other run of ours uses.
fn sibling(path: &Path, tag: &str) -> anyhow::Result<PathBuf> {
    sibling_of(path, tag, std::process::id())
}

fn sibling_of(path: &Path, tag: &str, pid: u32) -> anyhow::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        invalid_input(format!("{}: not a file or directory name", path.display()))
    })?;
    let mut s = OsString::from(".");
    s.push(name);
    s.push(format!(".{tag}-{pid}"));
    Ok(path.with_file_name(s))
}

/// Whether process `pid` is running. Where that cannot be told, it is taken to be running
/// (so its files are kept).
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    if Path::new("/proc/self").exists() {
        return Path::new("/proc").join(pid.to_string()).exists();
    }
    if cfg!(unix) {
        // `kill -0` tells whether the process exists without signalling it
        return match std::process::Command::new("kill")
            .args(["-0", &pid.to_string()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
        {
            Ok(status) => status.success(),
            Err(_) => true,
        };
    }
    true
}

/// The parent directory of `path` (`.` for a bare name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Removes the leftovers of earlier runs that were killed while writing `target`: siblings
/// named `.NAME.partial-PID` or `.NAME.old-PID` (NAME = `target`'s file name) whose
/// process PID is this one or no longer running. Nothing else is touched; returns what was
/// removed.
///
/// # Errors
/// When a leftover cannot be removed.
pub fn remove_leftovers(target: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(Vec::new());
    };
    let parent = parent_of(target);
    let Ok(entries) = fs::read_dir(&parent) else {
        return Ok(Vec::new());
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(f) = file_name.to_str() else {
            continue;
        };
        let Some(rest) = f
            .strip_prefix('.')
            .and_then(|r| r.strip_prefix(name.as_str()))
        else {
            continue;
        };
        let Some(pid) = rest
            .strip_prefix(".partial-")
            .or_else(|| rest.strip_prefix(".old-"))
        else {
            continue;
        };
        if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid != std::process::id() && process_alive(pid) {
            continue;
        }
        let path = entry.path();
        let meta = fs::symlink_metadata(&path)
            .with_context(|| format!("{}: cannot inspect", path.display()))?;
        let result = if meta.is_dir() {
            fs::remove_dir_all(&path)
        } else {
            fs::remove_file(&path)
        };
        result.with_context(|| {
            format!(
                "{}: cannot remove the leftover of an interrupted run",
                path.display()
            )
        })?;
        removed.push(path);
    }
    Ok(removed)
}

/// Writes `files` (name, content) into `dir`, creating it if needed. Every file is first
/// written completely under a temporary name in `dir`; only then are they renamed into
/// place, so a failure never leaves a half-written file under a final name. Temporary
/// files of earlier, killed runs are removed first ([`remove_leftovers`]).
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
        remove_leftovers(&target)?;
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

/// When a [`StagedDir`] may replace an existing directory.
#[derive(Debug, Clone)]
pub struct Rules {
    /// The command writing the output (`run`, `paper`, `plan`); named in the marker.
    pub command: &'static str,
    /// `--force`: replace a non-empty directory that holds the marker of any command.
    pub force: bool,
    /// Replace an earlier output of this same command without `--force` (`auv plan`, whose
    /// documented behaviour is to replace its files), and a directory that holds nothing
    /// but files named in `own_files` (its outputs from before the marker existed).
    pub replace_own: bool,
    /// The files `replace_own` recognizes as this command's outputs without a marker.
    pub own_files: &'static [&'static str],
    /// Files that must survive: a target that contains one is never replaced (the
    /// scenario files). The current directory is always protected.
    pub protect: Vec<PathBuf>,
}

impl Rules {
    /// The rules of `command`: replace only with `force`, protect nothing but the current
    /// directory.
    pub fn new(command: &'static str, force: bool) -> Self {
        Self {
            command,
            force,
            replace_own: false,
            own_files: &[],
            protect: Vec::new(),
        }
    }

    /// These rules, also protecting `files`.
    pub fn protecting(mut self, files: &[PathBuf]) -> Self {
        self.protect.extend(files.iter().cloned());
        self
    }
}

/// Whether `dir` holds only regular files named in `names` (and at least one entry).
fn only_files(dir: &Path, names: &[&str]) -> io::Result<bool> {
    let mut any = false;
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let ok = entry.file_type()?.is_file()
            && entry
                .file_name()
                .to_str()
                .is_some_and(|n| names.contains(&n));
        if !ok {
            return Ok(false);
        }
        any = true;
    }
    Ok(any)
}

/// True when `path` is a directory with at least one entry.
fn non_empty_dir(path: &Path) -> io::Result<bool> {
    Ok(fs::read_dir(path)?.next().is_some())
}

/// Checks that `target` may be written under `rules`: it does not exist, or is an empty
/// directory, or a directory the rules allow to replace; see the module docs.
///
/// # Errors
/// Invalid input (exit 2) saying why not and what to do; an I/O error when `target`
/// cannot be inspected.
pub fn check_target(target: &Path, rules: &Rules) -> anyhow::Result<()> {
    let shown = target.display();
    let meta = match fs::symlink_metadata(target) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("{shown}: cannot inspect")),
        Ok(meta) => meta,
    };
    if !meta.is_dir() {
        return Err(invalid_input(format!(
            "--out {shown}: exists and is not a directory"
        )));
    }
    let canon = fs::canonicalize(target).with_context(|| format!("{shown}: cannot inspect"))?;
    let cwd = std::env::current_dir().ok();
    let protected = cwd
        .iter()
        .map(|d| (d.as_path(), "the current directory"))
        .chain(
            rules
                .protect
                .iter()
                .map(|f| (f.as_path(), "the input file")),
        );
    for (p, what) in protected {
        if let Ok(pc) = fs::canonicalize(p)
            && pc.starts_with(&canon)
        {
            return Err(invalid_input(format!(
                "--out {shown}: contains {what} {}; replacing {shown} would delete it, so it is \
                 left alone; choose an output directory outside it",
                p.display()
            )));
        }
    }
    if !non_empty_dir(target).with_context(|| format!("{shown}: cannot list"))? {
        return Ok(());
    }
    let marker = marker_command(target);
    let command = rules.command;
    match marker {
        Some(_) if rules.force => Ok(()),
        Some(c) if rules.replace_own && c == command => Ok(()),
        Some(c) => Err(invalid_input(format!(
            "--out {shown}: directory holds an earlier `auv {c}` output; pass --force to \
             replace it whole, or choose another directory"
        ))),
        None if rules.replace_own
            && only_files(target, rules.own_files)
                .with_context(|| format!("{shown}: cannot list"))? =>
        {
            Ok(())
        }
        None => Err(invalid_input(format!(
            "--out {shown}: directory exists, is not empty and was not written by auv (it has \
             no {MARKER} file); --force replaces only a directory auv wrote, or an empty one, \
             so nothing was changed; choose another directory, or empty or remove {shown} \
             yourself"
        ))),
    }
}

/// An output directory under construction; see the module docs.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    rules: Rules,
    committed: bool,
}

impl StagedDir {
    /// Checks that `target` may be written ([`check_target`]), removes the leftovers of
    /// killed runs next to it ([`remove_leftovers`]) and creates the staging directory with
    /// its [`MARKER`].
    ///
    /// # Errors
    /// Invalid input when `target` may not be replaced; an I/O error when the staging
    /// directory cannot be created.
    pub fn new(target: &Path, rules: Rules) -> anyhow::Result<Self> {
        check_target(target, &rules)?;
        let parent = parent_of(target);
        fs::create_dir_all(&parent)
            .with_context(|| format!("{}: cannot create directory", parent.display()))?;
        remove_leftovers(target)?;
        let staging = sibling(target, "partial")?;
        fs::create_dir(&staging)
            .with_context(|| format!("{}: cannot create directory", staging.display()))?;
        let staged = Self {
            target: target.to_path_buf(),
            staging,
            rules,
            committed: false,
        };
        let marker = staged.staging.join(MARKER);
        fs::write(&marker, marker_text(staged.rules.command))
            .with_context(|| format!("{}: cannot write", marker.display()))?;
        Ok(staged)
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
    /// Invalid input when the target may no longer be replaced; an I/O error when a rename
    /// fails (the old target is then restored).
    pub fn commit(mut self) -> anyhow::Result<PathBuf> {
        check_target(&self.target, &self.rules)?;
        let old = if fs::symlink_metadata(&self.target).is_ok() {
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

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A PID no process has: above the kernel's largest (`/proc/sys/kernel/pid_max` is at
    /// most 2^22).
    const DEAD_PID: u32 = 4_194_305;

    #[test]
    fn staged_dir_refuses_replaces_and_cleans_up() {
        let root = scratch("staged");
        let target = root.join("out");
        // a fresh target, with the marker
        let s = StagedDir::new(&target, Rules::new("run", false)).expect("fresh target");
        fs::write(s.path().join("a.txt"), "1").expect("write");
        assert!(!target.exists(), "nothing appears before commit");
        s.commit().expect("commit");
        assert_eq!(fs::read_to_string(target.join("a.txt")).expect("a"), "1");
        assert_eq!(marker_command(&target).as_deref(), Some("run"));
        // now non-empty: refused without --force
        let err = StagedDir::new(&target, Rules::new("run", false)).expect_err("refused");
        assert!(crate::error::is_user_error(&err));
        assert!(err.to_string().contains("--force"), "{err}");
        // replaced whole with --force
        let s = StagedDir::new(&target, Rules::new("paper", true)).expect("replace allowed");
        fs::write(s.path().join("b.txt"), "2").expect("write");
        s.commit().expect("commit");
        assert!(!target.join("a.txt").exists(), "old results are gone");
        assert!(target.join("b.txt").exists());
        assert_eq!(marker_command(&target).as_deref(), Some("paper"));
        // dropped without commit: no trace
        let s = StagedDir::new(&root.join("other"), Rules::new("run", false)).expect("fresh");
        let staging = s.path().to_path_buf();
        drop(s);
        assert!(!staging.exists());
        assert!(!root.join("other").exists());
        assert_eq!(names(&root), ["out"], "only `out` remains");
        // a file in the way
        fs::write(root.join("file"), "x").expect("write");
        assert!(crate::error::is_user_error(
            &StagedDir::new(&root.join("file"), Rules::new("run", true)).expect_err("a file")
        ));
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn force_never_replaces_a_directory_auv_did_not_write() {
        let root = scratch("foreign");
        let target = root.join("data");
        fs::create_dir_all(&target).expect("mkdir");
        fs::write(target.join("scenario.toml"), "keep").expect("write");
        let err = StagedDir::new(&target, Rules::new("run", true)).expect_err("refused");
        assert!(crate::error::is_user_error(&err));
        let msg = err.to_string();
        assert!(
            msg.contains("not written by auv") && msg.contains(MARKER),
            "{msg}"
        );
        // a marker that is not ours (a directory, or other text) does not count
        fs::create_dir(target.join(MARKER)).expect("mkdir");
        assert!(StagedDir::new(&target, Rules::new("run", true)).is_err());
        fs::remove_dir(target.join(MARKER)).expect("rmdir");
        fs::write(target.join(MARKER), "hello\n").expect("write");
        assert!(StagedDir::new(&target, Rules::new("run", true)).is_err());
        assert_eq!(names(&target), [MARKER, "scenario.toml"]);
        assert_eq!(names(&root), ["data"], "nothing staged");
        // an empty directory is fine, without --force too
        let empty = root.join("empty");
        fs::create_dir(&empty).expect("mkdir");
        let s = StagedDir::new(&empty, Rules::new("run", false)).expect("empty is fine");
        s.commit().expect("commit");
        assert_eq!(names(&empty), [MARKER]);
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn a_directory_holding_a_protected_file_is_never_replaced() {
        let root = scratch("protect");
        let target = root.join("out");
        let s = StagedDir::new(&target, Rules::new("run", false)).expect("fresh");
        s.commit().expect("commit");
        // an input file inside an earlier output, a level down
        fs::create_dir_all(target.join("sub")).expect("mkdir");
        let input = target.join("sub/in.toml");
        fs::write(&input, "keep").expect("write");
        let rules = Rules::new("run", true).protecting(std::slice::from_ref(&input));
        let err = StagedDir::new(&target, rules).expect_err("protected");
        assert!(crate::error::is_user_error(&err));
        assert!(err.to_string().contains("in.toml"), "{err}");
        assert_eq!(fs::read_to_string(&input).expect("kept"), "keep");
        // the current directory is always protected (the test runs in the package root)
        let cwd = std::env::current_dir().expect("cwd");
        let err = check_target(&cwd, &Rules::new("run", true)).expect_err("cwd");
        assert!(err.to_string().contains("current directory"), "{err}");
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn plan_rules_replace_its_own_outputs_and_legacy_ones_only() {
        let root = scratch("plan");
        let target = root.join("p");
        let rules = |force| Rules {
            replace_own: true,
            own_files: &["plan.csv", "summary.csv"],
            ..Rules::new("plan", force)
        };
        // legacy: only the command's own files, no marker
        fs::create_dir_all(&target).expect("mkdir");
        fs::write(target.join("plan.csv"), "old").expect("write");
        let s = StagedDir::new(&target, rules(false)).expect("legacy plan output");
        s.commit().expect("commit");
        assert_eq!(names(&target), [MARKER]);
        // its own marker: replaced without --force; another command's only with it
        check_target(&target, &rules(false)).expect("own output");
        fs::write(target.join(MARKER), marker_text("run")).expect("write");
        assert!(check_target(&target, &rules(false)).is_err());
        check_target(&target, &rules(true)).expect("forced");
        // a foreign file next to the plan files: never
        fs::remove_file(target.join(MARKER)).expect("rm");
        fs::write(target.join("plan.csv"), "x").expect("write");
        fs::write(target.join("notes.txt"), "mine").expect("write");
        assert!(check_target(&target, &rules(true)).is_err());
        let _ = fs::remove_dir_all(&root);
    }

    #[cfg(unix)]
    #[test]
    fn leftovers_of_dead_runs_are_removed_and_nothing_else() {
        let root = scratch("leftovers");
        let target = root.join("out");
        let dead = sibling_of(&target, "partial", DEAD_PID).expect("name");
        fs::create_dir_all(dead.join("paper/min-time")).expect("mkdir");
        fs::write(dead.join("paper/min-time/plan.csv"), "x").expect("write");
        let dead_old = sibling_of(&target, "old", DEAD_PID).expect("name");
        fs::create_dir_all(&dead_old).expect("mkdir");
        // a live process's staging (our parent's: it runs as long as we do) is kept
        let live_pid = std::os::unix::process::parent_id();
        let live = sibling_of(&target, "partial", live_pid).expect("name");
        fs::create_dir_all(&live).expect("mkdir");
        // look-alikes that are not ours
        let other = root.join(format!(".outer.partial-{DEAD_PID}"));
        let not_pid = root.join(".out.partial-abc");
        let file = root.join("out.partial-1");
        for d in [&other, &not_pid] {
            fs::create_dir_all(d).expect("mkdir");
        }
        fs::write(&file, "x").expect("write");
        let s = StagedDir::new(&target, Rules::new("run", false)).expect("fresh");
        assert!(
            !dead.exists() && !dead_old.exists(),
            "dead leftovers removed"
        );
        assert!(live.exists(), "a live run's staging is kept");
        assert!(other.exists() && not_pid.exists() && file.exists());
        s.commit().expect("commit");
        let mut want = vec![
            ".out.partial-abc".to_string(),
            format!(".out.partial-{live_pid}"),
            format!(".outer.partial-{DEAD_PID}"),
            "out".into(),
            "out.partial-1".into(),
        ];
        want.sort();
        assert_eq!(names(&root), want);
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn write_files_leaves_no_temporaries() {
        let root = scratch("files");
        let dir = root.join("a/b");
        let stale = sibling_of(&dir.join("x.csv"), "partial", DEAD_PID).expect("name");
        fs::create_dir_all(&dir).expect("mkdir");
        fs::write(&stale, "half").expect("write");
        let written = write_files(&dir, &[("x.csv", b"1\n"), ("y.csv", b"2\n")]).expect("write");
        assert_eq!(written.len(), 2);
        assert_eq!(names(&dir), ["x.csv", "y.csv"]);
        let _ = fs::remove_dir_all(&root);
    }
}
