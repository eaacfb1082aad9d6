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

fn main() {
    // rebuild the note when a commit is made or the sources change (paths that exist only:
    // a missing one would rerun this script on every build)
    for path in [
        ".git/HEAD",
        ".git/index",
        ".git/refs",
        ".git/packed-refs",
        "Cargo.toml",
        "Cargo.lock",
        "src",
        "model",
        "planner",
        "sim",
        "tracker",
    ] {
        if Path::new(path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    let commit = match git(&["rev-parse", "HEAD"]) {
        Some(c) if !c.is_empty() => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c} (uncommitted changes)")
            } else {
                c
            }
        }
        _ => "unknown (git rev-parse HEAD failed at build time)".into(),
    };
    println!("cargo:rustc-env=AUV_BUILD_COMMIT={commit}");
}
