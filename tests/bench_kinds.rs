//! `auv bench --obstacle-kinds`: the obstacle sweep over obstacle kinds (ellipse, rotated
//! P-criterion shapes, moving obstacles) on the command line: the rows and tables of each
//! kind, the default that keeps the sweep as it was, and bad kinds.

use std::path::Path;

use crate::{assert_no_panic, auv, is_success, outcome, read_csv, scratch_dir};

/// `auv bench` on the obstacle sweep only: 4 obstacles at N = 10, one run of the joint
/// objective from the spline guess, plus `extra` arguments.
fn obstacle_bench(out: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let out = out.to_string_lossy().into_owned();
    let mut args = vec![
        "bench",
        "--sweeps",
        "obstacles",
        "--obstacles",
        "4",
        "--obstacle-nodes",
        "10",
        "--objectives",
        "joint",
        "--guesses",
        "spline",
        "--repeats",
        "1",
        "--out",
        &out,
    ];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = outcome(&auv(&args));
    assert_no_panic(&stdout, &stderr);
    (code, stdout, stderr)
}

#[test]
fn bench_runs_every_obstacle_kind_with_its_rows_and_tables() {
    let dir = scratch_dir("bench-kinds");
    let out = dir.join("out");
    let (code, stdout, stderr) = obstacle_bench(&out, &["--obstacle-kinds", "ellipse,p4,moving"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    for line in [
        "[1/3] obstacles random4-seed1 N=10 joint spline:",
        "[2/3] obstacles random4-p4-seed1 N=10 joint spline:",
        "[3/3] obstacles random4-moving-seed1 N=10 joint spline:",
    ] {
        assert!(stderr.contains(line), "no {line:?} in:\n{stderr}");
    }
    let (_, rows) = read_csv(&out.join("bench.csv"));
    let scenarios: Vec<&str> = rows.iter().map(|r| r["scenario"].as_str()).collect();
    assert_eq!(
        scenarios,
        ["random4-seed1", "random4-p4-seed1", "random4-moving-seed1"]
    );
    for r in &rows {
        assert_eq!(r["sweep"], "obstacles");
        assert_eq!(r["obstacles"], "4");
        assert!(is_success(&r["status"]), "{r:?}");
    }
    let md = std::fs::read_to_string(out.join("bench.md")).expect("bench.md");
    for heading in [
        "## Obstacle sweep: random circles and ellipses in 60 m × 60 m, seed 1, N = 10\n",
        "## Obstacle sweep, kind `p4`: random rotated P-criterion shapes (p = 4) in 60 m × 60 m, \
         seed 1, N = 10\n",
        "## Obstacle sweep, kind `moving`: random circles and ellipses, every other one moving \
         (4-8 m in 30-60 s, then standing) in 60 m × 60 m, seed 1, N = 10\n",
    ] {
        assert!(md.contains(heading), "bench.md lacks {heading:?}:\n{md}");
    }
    // one table per kind, one row each, in the sweep's layout
    assert_eq!(
        md.matches("| obstacles | N | segments |").count(),
        3,
        "{md}"
    );
    let table_rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| 4 | 10 |")).collect();
    assert_eq!(table_rows.len(), 3, "{md}");
    for r in table_rows {
        assert_eq!(r.matches('|').count(), 27, "26 columns: {r}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_without_obstacle_kinds_runs_the_ellipse_field_only() {
    let dir = scratch_dir("bench-kinds-default");
    let (a, b) = (dir.join("default"), dir.join("ellipse"));
    let (code, stdout, stderr) = obstacle_bench(&a, &[]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let (code, stdout, stderr) = obstacle_bench(&b, &["--obstacle-kinds", "ellipse"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    for out in [&a, &b] {
        let (_, rows) = read_csv(&out.join("bench.csv"));
        assert_eq!(rows.len(), 1, "{rows:?}");
        assert_eq!(rows[0]["scenario"], "random4-seed1");
        let md = std::fs::read_to_string(out.join("bench.md")).expect("bench.md");
        assert!(!md.contains("kind `"), "{md}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_rejects_bad_obstacle_kinds_with_2_naming_the_option() {
    let dir = scratch_dir("bench-kinds-bad");
    let out = dir.join("out");
    for (kinds, needle) in [
        ("hexagon", "unknown obstacle kind \"hexagon\""),
        ("ellipse,p3", "must be even and in 2..=12, got 3"),
        ("p14", "must be even and in 2..=12, got 14"),
        ("p4,p4", "--obstacle-kinds: p4 is listed twice"),
    ] {
        let (code, stdout, stderr) = obstacle_bench(&out, &["--obstacle-kinds", kinds]);
        assert_eq!(code, Some(2), "{kinds}: {stdout}{stderr}");
        assert!(stderr.contains("--obstacle-kinds"), "{kinds}: {stderr}");
        assert!(stderr.contains(needle), "{kinds}: {stderr}");
        assert!(!out.exists(), "{kinds}: nothing is written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_help_documents_the_obstacle_kinds_and_their_default() {
    let (code, out, err) = outcome(&auv(&["bench", "--help"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("--obstacle-kinds <KIND,...>"), "{out}");
    assert!(out.contains("[default: ellipse]"), "{out}");
    for kind in ["ellipse", "p<p>", "moving"] {
        assert!(out.contains(kind), "bench --help lacks {kind}:\n{out}");
    }
}
