//! `auv bench`: the files it writes, the exit code when a plan fails, and bad arguments.
//! Each run is one or two plans of the joint objective at 10 LG points (well under a second).

use std::path::Path;

use crate::{
    assert_no_panic, auv, first_line, is_success, join_wrapped, num, outcome, read_csv, scratch_dir,
};

/// The exact header of bench.csv.
const BENCH_CSV_HEADER: &str = "sweep,scenario,obstacles,nodes,segments,objective,guess,\
formulation,solver,runs,failed,status,solve_time_median_s,solve_time_min_s,solve_time_max_s,\
sqp_iterations,last_solve_sqp_iterations,qp_solves,qp_ip_iterations,qp_by_active_set,\
active_set_factorizations,active_set_updates,pd_tests,deriv_time_s,qp_setup_time_s,qp_solve_time_s,kkt_factor_time_s,line_search_time_s,\
other_sqp_time_s,outside_sqp_time_s,tf_s,cost";

/// `auv bench` on the smallest configuration: N = 10 and 4 obstacles at N = 10, one run of
/// the joint objective from the spline guess, plus `extra` arguments.
fn tiny_bench(out: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let out = out.to_string_lossy().into_owned();
    let mut args = vec![
        "bench",
        "--quick",
        "--nodes",
        "10",
        "--obstacles",
        "4",
        "--obstacle-nodes",
        "10",
        "--objectives",
        "joint",
        "--guesses",
        "spline",
        "--out",
        &out,
    ];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = outcome(&auv(&args));
    assert_no_panic(&stdout, &stderr);
    (code, stdout, stderr)
}

#[test]
fn bench_writes_markdown_and_csv_tables() {
    let dir = scratch_dir("bench-ok");
    let out = dir.join("out");
    // the SQP's columns (QPs, inertia tests, the split of its time) are what is checked
    let (code, stdout, stderr) = tiny_bench(&out, &["--solver", "sqp"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    // one progress line per configuration on stderr
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with('[')).count(),
        2,
        "{stderr}"
    );
    assert!(
        stderr.contains("[1/2] nodes paper N=10 joint spline:"),
        "{stderr}"
    );
    assert!(
        stderr.contains("[2/2] obstacles random4-seed1 N=10 joint spline:"),
        "{stderr}"
    );

    assert_eq!(first_line(&out.join("bench.csv")), BENCH_CSV_HEADER);
    let (_, rows) = read_csv(&out.join("bench.csv"));
    assert_eq!(rows.len(), 2, "{rows:?}");
    for (row, sweep, scenario) in [
        (&rows[0], "nodes", "paper"),
        (&rows[1], "obstacles", "random4-seed1"),
    ] {
        assert_eq!(row["sweep"], sweep);
        assert_eq!(row["scenario"], scenario);
        assert_eq!(row["obstacles"], "4");
        assert_eq!(row["nodes"], "10");
        assert_eq!(row["segments"], "1");
        assert_eq!(row["objective"], "joint");
        assert_eq!(row["guess"], "spline");
        assert_eq!(row["formulation"], "paper");
        assert_eq!(row["solver"], "sqp");
        assert_eq!(row["runs"], "1");
        assert_eq!(row["failed"], "0");
        assert!(is_success(&row["status"]), "{row:?}");
        let t = num(row, "solve_time_median_s");
        assert!(t > 0.0, "{row:?}");
        // one run: min = median = max
        assert_eq!(row["solve_time_min_s"], row["solve_time_median_s"]);
        assert_eq!(row["solve_time_max_s"], row["solve_time_median_s"]);
        assert!(num(row, "sqp_iterations") >= 1.0);
        assert!(num(row, "qp_solves") >= num(row, "last_solve_sqp_iterations"));
        // a QP is answered either by Clarabel (at least one interior-point iteration) or by
        // the active-set shortcut (at least one KKT factorization)
        let by_active_set = num(row, "qp_by_active_set");
        assert!(by_active_set <= num(row, "qp_solves"), "{row:?}");
        assert!(
            num(row, "qp_ip_iterations") + by_active_set >= num(row, "qp_solves"),
            "{row:?}"
        );
        assert!(
            num(row, "active_set_factorizations") >= by_active_set,
            "{row:?}"
        );
        // an iteration of the last solve takes its step either from a QP the active-set
        // shortcut answered at a shift that passed the inertia test of its KKT matrix, or from
        // the shift search, which tests P + δI for positive definiteness at least once
        assert!(
            num(row, "pd_tests") + by_active_set >= num(row, "last_solve_sqp_iterations"),
            "{row:?}"
        );
        // the split adds up to the plan's wall time
        let split: f64 = [
            "deriv_time_s",
            "qp_setup_time_s",
            "qp_solve_time_s",
            "line_search_time_s",
            "other_sqp_time_s",
            "outside_sqp_time_s",
        ]
        .iter()
        .map(|c| num(row, c))
        .sum();
        assert!((split - t).abs() <= 1e-6 + 1e-6 * t, "split {split} vs {t}");
        // the SQP's factorizations are inside its QP solves: the interior point's column is 0
        assert!(num(row, "kkt_factor_time_s") <= 0.0, "{row:?}");
        assert!(num(row, "tf_s") > 0.0);
        assert!(num(row, "cost") >= num(row, "tf_s"), "J = tf + w2·energy");
    }

    let md = std::fs::read_to_string(out.join("bench.md")).expect("bench.md");
    for needle in [
        "# auv bench",
        "- date: ",
        "- command: `",
        "bench --quick --nodes 10",
        "- commit: ",
        "- machine: ",
        "logical CPUs",
        "## Node sweep: scenario `paper` (4 obstacles)",
        "## Obstacle sweep: random circles and ellipses in 60 m × 60 m, seed 1, N = 10",
        "| obstacles | N | segments | objective | guess | runs | status |",
        "## Columns",
    ] {
        assert!(md.contains(needle), "bench.md lacks {needle:?}:\n{md}");
    }
    // one size per sweep: nothing to fit a growth to
    assert!(!md.contains("Growth with"), "{md}");
    let table_rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| 4 | 10 |")).collect();
    assert_eq!(table_rows.len(), 2, "{md}");
    for r in table_rows {
        assert_eq!(r.matches('|').count(), 27, "26 columns: {r}");
        assert!(r.contains("| joint | spline | 1 | converged |"), "{r}");
    }
    // the tables are printed as well
    assert!(stdout.contains("## Node sweep"), "{stdout}");
    assert!(stdout.contains("wrote "), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_counts_a_pd_test_in_every_minimum_time_iteration() {
    // minimum time runs without the inertia test (the planner keeps it for objectives with an
    // energy term only): every iteration of the last solve searches its Hessian shift with
    // at least one positive-definiteness test of P + δI, passed or not
    let dir = scratch_dir("bench-pd");
    let out = dir.join("out");
    let o = out.to_string_lossy().into_owned();
    let (code, stdout, stderr) = outcome(&auv(&[
        "bench",
        "--sweeps",
        "nodes",
        "--nodes",
        "10",
        "--objectives",
        "min-time",
        "--guesses",
        "spline",
        "--repeats",
        "1",
        "--solver",
        "sqp",
        "--out",
        &o,
    ]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let (_, rows) = read_csv(&out.join("bench.csv"));
    assert_eq!(rows.len(), 1, "{rows:?}");
    let row = &rows[0];
    let iterations = num(row, "last_solve_sqp_iterations");
    assert!(iterations >= 1.0, "{row:?}");
    assert!(num(row, "pd_tests") >= iterations, "{row:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_fails_with_3_when_a_plan_does_not_converge_and_still_writes_the_tables() {
    let dir = scratch_dir("bench-fail");
    let out = dir.join("out");
    let (code, stdout, stderr) = tiny_bench(&out, &["--max-iter", "1", "--solver", "sqp"]);
    assert_eq!(code, Some(3), "{stdout}{stderr}");
    assert!(
        stderr.contains("error: 2 of 2 plans did not succeed"),
        "{stderr}"
    );
    let (_, rows) = read_csv(&out.join("bench.csv"));
    assert_eq!(rows.len(), 2);
    for row in &rows {
        assert_eq!(row["status"], "max_iterations", "{row:?}");
        assert_eq!(row["failed"], "1");
        assert_eq!(row["sqp_iterations"], "1");
    }
    let md = std::fs::read_to_string(out.join("bench.md")).expect("bench.md");
    assert!(md.contains("| **max_iterations** |"), "{md}");
    assert!(md.contains("solver sqp, formulation paper"), "{md}");
    assert!(md.contains("SQP max_iter 1"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_rejects_bad_arguments_with_2_naming_the_option() {
    let dir = scratch_dir("bench-bad");
    let out = dir.join("out");
    for (extra, needle) in [
        (&["--nodes", "1"][..], "--nodes"),
        (&["--objectives", "fastest"][..], "--objectives"),
        (&["--segments", "6"][..], "--segments 6"),
        (&["--obstacles", "200"][..], "--obstacles 200"),
        (&["--guesses", "straight"][..], "--guesses"),
        (&["--repeats", "0"][..], "--repeats"),
        (&["--max-iter", "0"][..], "--max-iter"),
        (&["--solver", "bogus"][..], "--solver <SOLVER>"),
    ] {
        let (code, stdout, stderr) = tiny_bench(&out, extra);
        assert_eq!(code, Some(2), "{extra:?}: {stdout}{stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!out.exists(), "{extra:?}: nothing is written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_help_lists_the_sweep_options() {
    let (code, out, err) = outcome(&auv(&["bench", "--help"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("Usage: auv bench [OPTIONS] [SCENARIO.toml]"),
        "{out}"
    );
    for option in [
        "--nodes",
        "--obstacles",
        "--obstacle-nodes",
        "--seed",
        "--guesses",
        "--objectives",
        "--formulation",
        "--solver",
        "--segments",
        "--repeats",
        "--max-iter",
        "--quick",
        "--out",
        "bench.md",
        "bench.csv",
    ] {
        assert!(out.contains(option), "bench --help lacks {option}:\n{out}");
    }
    // the help lists bench.csv's columns as the command writes them (the list is made from
    // the file's table and wraps after a comma)
    assert!(
        join_wrapped(&out).contains(&format!("one row per configuration: {BENCH_CSV_HEADER}\n")),
        "bench --help lists other CSV columns than {BENCH_CSV_HEADER}:\n{out}"
    );
}

#[test]
fn bench_runs_only_the_sweeps_asked_for() {
    let dir = scratch_dir("bench-sweeps");
    for (sweep, scenario) in [("nodes", "paper"), ("obstacles", "random4-seed1")] {
        let out = dir.join(sweep);
        let (code, stdout, stderr) = tiny_bench(&out, &["--sweeps", sweep]);
        assert_eq!(code, Some(0), "{stdout}{stderr}");
        let (_, rows) = read_csv(&out.join("bench.csv"));
        assert_eq!(rows.len(), 1, "{rows:?}");
        assert_eq!(rows[0]["sweep"], sweep);
        assert_eq!(rows[0]["scenario"], scenario);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_fits_the_growth_of_the_time_over_the_sweep() {
    let dir = scratch_dir("bench-growth");
    let out = dir.join("out");
    // `--obstacles 8` adds to the 4 of `tiny_bench`
    let (code, stdout, stderr) = tiny_bench(&out, &["--sweeps", "obstacles", "--obstacles", "8"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let (_, rows) = read_csv(&out.join("bench.csv"));
    assert_eq!(rows.len(), 2, "{rows:?}");
    let t: Vec<f64> = rows.iter().map(|r| num(r, "solve_time_median_s")).collect();
    // two points: the exponent is the slope between them
    let p = (t[1] / t[0]).ln() / 2.0_f64.ln();
    let md = std::fs::read_to_string(out.join("bench.md")).expect("bench.md");
    assert!(md.contains("Growth with obstacles (exponent p"), "{md}");
    assert!(!md.contains("Growth with N"), "{md}");
    let line = md
        .lines()
        .find(|l| l.starts_with("| joint | spline | 4 … 8 (2) |"))
        .unwrap_or_else(|| panic!("no growth row:\n{md}"));
    let cells: Vec<&str> = line.split('|').map(str::trim).collect();
    // | objective | guess | sizes | times | p | p of the two largest | p per iteration |
    let fitted: f64 = cells[5].parse().unwrap_or_else(|_| panic!("{line}"));
    assert!((fitted - p).abs() <= 0.0051, "{line}: p = {p}");
    assert_eq!(cells[5], cells[6], "{line}");
    let _ = std::fs::remove_dir_all(&dir);
}
