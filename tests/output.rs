//! The output rules of `auv run`, `auv paper` and `auv plan`: `--force` replaces only what
//! auv wrote (its `.auv-output` marker) or an empty directory, never a directory holding
//! the scenario file; an interrupted run's staging directory is removed by the next run
//! into the same place; `auv plan` replaces its three files as one directory.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::{assert_no_panic, auv, outcome, paper_variant, scratch_dir};

fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A quick scenario (10 LG points, the minimum-time objective only) in `dir`.
fn quick_scenario(dir: &Path) -> PathBuf {
    let text = paper_variant(10, "").replace(
        "[[objectives]]\nname = \"joint\"\nw1 = 1.0\nw2 = 2.6853e-3\n",
        "",
    );
    assert!(
        !text.contains("\"joint\""),
        "the joint objective was removed"
    );
    let file = dir.join("quick.toml");
    std::fs::write(&file, text).expect("write scenario");
    file
}

/// `auv run SCENARIO --out OUT [extra]`: exit code and stderr.
fn run(scenario: &Path, out: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let (s, o) = (path_str(scenario), path_str(out));
    let mut args = vec!["run", &s, "--out", &o];
    args.extend(extra);
    let (code, stdout, stderr) = outcome(&auv(&args));
    assert_no_panic(&stdout, &stderr);
    (code, stderr)
}

#[test]
fn force_refuses_a_foreign_directory_and_leaves_it_intact() {
    let dir = scratch_dir("out-foreign");
    let data = dir.join("data");
    std::fs::create_dir_all(&data).expect("mkdir");
    let scenario = quick_scenario(&data);
    std::fs::write(data.join("notes.txt"), "mine").expect("write");
    // the user's own directory, next to the scenario
    let foreign = dir.join("mine");
    std::fs::create_dir_all(foreign.join("sub")).expect("mkdir");
    std::fs::write(foreign.join("sub/a.txt"), "keep").expect("write");
    for target in [&foreign, &data] {
        let (code, err) = run(&scenario, target, &["--force"]);
        assert_eq!(code, Some(2), "{err}");
        assert!(
            err.contains(&format!("error: --out {}", target.display())),
            "{err}"
        );
        assert!(
            err.contains("not written by auv") || err.contains("contains"),
            "{err}"
        );
    }
    assert_eq!(names(&foreign), ["sub"]);
    assert_eq!(
        std::fs::read_to_string(foreign.join("sub/a.txt")).expect("kept"),
        "keep"
    );
    assert_eq!(names(&data), ["notes.txt", "quick.toml"]);
    // nothing staged next to them
    assert_eq!(names(&dir), ["data", "mine"]);
    // `auv paper --force` and `auv plan --force` refuse it the same way
    let f = path_str(&foreign);
    for args in [
        vec!["paper", "--out", &f, "--force"],
        vec!["plan", "scenarios/paper.toml", "--out", &f, "--force"],
    ] {
        let (code, _, err) = outcome(&auv(&args));
        assert_eq!(code, Some(2), "auv {args:?}: {err}");
        assert!(err.contains("not written by auv"), "auv {args:?}: {err}");
    }
    assert_eq!(names(&foreign), ["sub"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_output_holding_the_scenario_file_is_never_replaced() {
    let dir = scratch_dir("out-holds-scenario");
    let out = dir.join("out");
    let setup = quick_scenario(&dir);
    let (code, err) = run(&setup, &out, &[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert!(out.join(".auv-output").is_file());
    // the scenario moved into the earlier output: --force must not delete it
    let scenario = out.join("quick.toml");
    std::fs::rename(&setup, &scenario).expect("move");
    let (code, err) = run(&scenario, &out, &["--force"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("contains the input file") && err.contains("quick.toml"),
        "{err}"
    );
    assert!(scenario.is_file(), "the scenario file was deleted");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_empty_directory_is_accepted_and_an_earlier_output_replaced() {
    let dir = scratch_dir("out-replace");
    let scenario = quick_scenario(&dir);
    let out = dir.join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let (code, err) = run(&scenario, &out, &[]);
    assert!(
        code == Some(0) || code == Some(3),
        "an empty DIR is fine: {err}"
    );
    let marker = std::fs::read_to_string(out.join(".auv-output")).expect("marker");
    assert!(
        marker.starts_with("auv output of `auv run` (auv "),
        "{marker}"
    );
    assert!(out.join("summary.csv").is_file());
    // an earlier output: refused without --force, replaced whole with it
    std::fs::write(out.join("stale.txt"), "old").expect("write");
    let (code, err) = run(&scenario, &out, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("earlier `auv run` output") && err.contains("--force"),
        "{err}"
    );
    assert!(out.join("stale.txt").exists());
    let (code, err) = run(&scenario, &out, &["--force"]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert!(!out.join("stale.txt").exists(), "replaced whole");
    assert!(out.join("summary.csv").is_file() && out.join(".auv-output").is_file());
    assert_eq!(names(&dir), ["out", "quick.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_stale_staging_directory_of_a_dead_run_is_removed() {
    let dir = scratch_dir("out-stale");
    let scenario = quick_scenario(&dir);
    let out = dir.join("out");
    // a PID above the kernel's largest (pid_max <= 2^22): no process has it
    let dead = dir.join(".out.partial-4194305");
    std::fs::create_dir_all(dead.join("quick/min-time")).expect("mkdir");
    std::fs::write(dead.join("quick/min-time/plan.csv"), "half").expect("write");
    let dead_old = dir.join(".out.old-4194305");
    std::fs::create_dir_all(&dead_old).expect("mkdir");
    // look-alikes that are not leftovers of ours
    let other = dir.join(".outer.partial-4194305");
    std::fs::create_dir_all(&other).expect("mkdir");
    let (code, err) = run(&scenario, &out, &[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert!(!dead.exists() && !dead_old.exists(), "leftovers removed");
    assert!(
        other.exists(),
        "another name's staging is not ours to remove"
    );
    assert_eq!(names(&dir), [".outer.partial-4194305", "out", "quick.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_killed_run_leaves_a_staging_directory_that_the_next_run_removes() {
    let dir = scratch_dir("out-killed");
    let out = dir.join("out");
    // the paper scenario at its 50 nodes, both objectives: long enough to be interrupted
    let mut child = Command::new(env!("CARGO_BIN_EXE_auv"))
        .args(["run", "scenarios/paper.toml", "--out", &path_str(&out)])
        .current_dir(crate::repo_path("."))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("auv runs");
    let staging = dir.join(format!(".out.partial-{}", child.id()));
    let started = Instant::now();
    while !staging.join(".auv-output").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no staging directory appeared"
        );
        assert!(
            child.try_wait().expect("wait").is_none(),
            "auv run ended before it could be interrupted"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().expect("kill");
    child.wait().expect("reaped");
    assert!(
        staging.is_dir(),
        "a killed run leaves its staging directory"
    );
    assert!(!out.exists());
    let scenario = quick_scenario(&dir);
    let (code, err) = run(&scenario, &out, &[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert!(!staging.exists(), "the next run removed the leftover");
    assert_eq!(names(&dir), ["out", "quick.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_replaces_its_files_as_one_directory() {
    let dir = scratch_dir("out-plan");
    let scenario = quick_scenario(&dir);
    let s = path_str(&scenario);
    let out = dir.join("p");
    let o = path_str(&out);
    let plan = |extra: &[&str]| {
        let mut args = vec!["plan", &s, "--out", &o];
        args.extend(extra);
        let (code, stdout, stderr) = outcome(&auv(&args));
        assert_no_panic(&stdout, &stderr);
        (code, stderr)
    };
    let (code, err) = plan(&[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert_eq!(
        names(&out),
        [
            ".auv-output",
            "costates.csv",
            "plan.csv",
            "plan_dense.csv",
            "starts.csv",
            "summary.csv"
        ]
    );
    let first = std::fs::read_to_string(out.join("summary.csv")).expect("summary");
    // an earlier plan output is replaced without --force, as documented
    std::fs::write(out.join("plan.csv"), "edited").expect("write");
    let (code, err) = plan(&[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert_ne!(
        std::fs::read_to_string(out.join("plan.csv")).expect("plan"),
        "edited"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("summary.csv"))
            .expect("summary")
            .lines()
            .count(),
        first.lines().count()
    );
    assert_eq!(names(&dir), ["p", "quick.toml"], "nothing staged is left");
    // an output of the plan files from before the marker: replaced too
    std::fs::remove_file(out.join(".auv-output")).expect("rm");
    let (code, err) = plan(&[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert!(out.join(".auv-output").is_file());
    // a foreign file in the directory: never, even with --force
    std::fs::remove_file(out.join(".auv-output")).expect("rm");
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    for extra in [&[][..], &["--force"]] {
        let (code, err) = plan(extra);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(err.contains(&format!("error: --out {o}")), "{err}");
    }
    assert_eq!(
        names(&out),
        [
            "costates.csv",
            "notes.txt",
            "plan.csv",
            "plan_dense.csv",
            "starts.csv",
            "summary.csv"
        ]
    );
    // an `auv run` output: only with --force
    std::fs::remove_dir_all(&out).expect("rm");
    let (code, err) = run(&scenario, &out, &[]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    let (code, err) = plan(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("earlier `auv run` output"), "{err}");
    assert!(out.join("certificates.csv").exists());
    let (code, err) = plan(&["--force"]);
    assert!(code == Some(0) || code == Some(3), "{err}");
    assert_eq!(
        names(&out),
        [
            ".auv-output",
            "costates.csv",
            "plan.csv",
            "plan_dense.csv",
            "starts.csv",
            "summary.csv"
        ]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
