//! End-to-end tests of the root package: the scenario files in `scenarios/` and the `auv`
//! command line (one test binary, one module per concern).

#![deny(clippy::float_cmp)]

mod cli;
mod scenarios;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A path relative to the repository root.
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The `*.toml` files of a directory below the repository root, sorted.
pub fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo_path(dir))
        .unwrap_or_else(|e| panic!("cannot list {dir}: {e}"))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Runs the `auv` binary built for these tests, from the repository root.
pub fn auv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_auv"))
        .args(args)
        .current_dir(repo_path("."))
        .output()
        .expect("the auv binary runs")
}

/// Exit code, stdout and stderr of a finished `auv` run.
pub fn outcome(out: &Output) -> (Option<i32>, String, String) {
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts that nothing in a run's output looks like a panic.
pub fn assert_no_panic(stdout: &str, stderr: &str) {
    for text in [stdout, stderr] {
        assert!(
            !text.contains("panicked") && !text.contains("RUST_BACKTRACE"),
            "the binary panicked:\n{text}"
        );
    }
}
