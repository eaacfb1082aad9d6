//! Records the git commit the binary is built from (`AUV_BUILD_COMMIT`), so that `auv bench`
//! reports the code it measured, not whatever the working directory holds when it runs.

use std::path::Path;
use std::process::Command;

/// The trimmed standard output of a successful `git` call.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The paths whose contents make the binary (a change elsewhere, e.g. in the docs, does not).
const CODE: [&str; 8] = [
    "Cargo.toml",
    "Cargo.lock",
    "build.rs",
    "src",
    "model",
    "planner",
    "sim",
    "tracker",
];

fn main() {
    // rebuild the note when a commit is made or the code changes (paths that exist only: a
    // missing one would rerun this script on every build)
    let git_state = [".git/HEAD", ".git/index", ".git/refs", ".git/packed-refs"];
    for path in git_state.iter().chain(&CODE) {
        if Path::new(path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    let commit = match git(&["rev-parse", "HEAD"]) {
        Some(c) if !c.is_empty() => {
            let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--"];
            status.extend(CODE);
            let dirty = git(&status).is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c} (uncommitted changes to the code)")
            } else {
                c
            }
        }
        _ => "unknown (git rev-parse HEAD failed at build time)".into(),
    };
    println!("cargo:rustc-env=AUV_BUILD_COMMIT={commit}");
}
