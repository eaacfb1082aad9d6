//! `auv plan`: the files it writes, the exit code of a plan that did not converge, and bad
//! input. Planning runs at 10 nodes in the paper formulation (well under a second), the
//! rest of the pipeline is the same at any size.

use std::path::Path;

use crate::{
    PLAN_SUMMARY_HEADER, STARTS_HEADER, TRAJECTORY_HEADER, assert_no_panic, auv, first_line,
    is_success, join_wrapped, num, outcome, paper_variant, read_csv, scratch_dir,
};

fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// Rows of a trajectory CSV as numbers, checking the header and the row width.
fn trajectory_rows(path: &Path) -> Vec<Vec<f64>> {
    assert_eq!(first_line(path), TRAJECTORY_HEADER, "{}", path.display());
    let (_, rows) = read_csv(path);
    rows.iter()
        .map(|r| {
            TRAJECTORY_HEADER
                .split(',')
                .map(|c| num(r, c))
                .collect::<Vec<f64>>()
        })
        .collect()
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} ± {tol}"
    );
}

#[test]
fn plan_writes_nodes_dense_and_summary_with_exact_headers() {
    let dir = scratch_dir("plan-ok");
    let out = dir.join("out");
    let (code, stdout, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--objective",
        "min-time",
        "--nodes",
        "10",
        "--formulation",
        "paper",
        "--out",
        &path_str(&out),
    ]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    for label in [
        "status:",
        "iterations:",
        "warm start:",
        "solve time:",
        "tf:",
        "J:",
        "energy:",
        "mean Tu:",
        "clearance nodes:",
        "clearance path:",
        "max violation:",
        "max ODE error:",
    ] {
        assert!(stdout.contains(label), "stdout lacks {label:?}:\n{stdout}");
    }
    // summary.csv: exact header, one row describing this plan
    assert_eq!(first_line(&out.join("summary.csv")), PLAN_SUMMARY_HEADER);
    let (_, rows) = read_csv(&out.join("summary.csv"));
    assert_eq!(rows.len(), 1);
    let row = &rows[0];
    assert!(is_success(&row["status"]), "{row:?}");
    assert!(
        stdout.contains(&format!("status:           {}", row["status"])),
        "{stdout}"
    );
    for (column, want) in [
        ("scenario", "paper"),
        ("objective", "min-time"),
        ("formulation", "paper"),
        // the default solver: paper.toml sets no planner.solver, no --solver given
        ("solver", "ipm"),
        // the default portfolio: 8 starts
        ("starts", "8"),
        ("nodes", "10"),
        // the automatic mesh: one segment below 20 points
        ("segments", "1"),
        // minimum time from the spline guess: no earlier stage
        ("warm_start", "none"),
        ("warm_start_nodes", ""),
    ] {
        assert_eq!(row[column], want, "{column}");
    }
    // the reported plan is the winner's, from its guess
    assert_eq!(row["guess"], row["winner"]);
    assert!(num(row, "portfolio_time_s") >= num(row, "solve_time_s"));
    assert_eq!(first_line(&out.join("starts.csv")), STARTS_HEADER);
    assert!(num(row, "iterations") >= 1.0);
    assert!(num(row, "solve_time_s") > 0.0);
    assert!(num(row, "max_violation") <= 1e-6, "{row:?}");
    // a min-time plan on 10 points: a bang-bang thrust no polynomial resolves (about 0.3)
    let ode = num(row, "max_ode_error");
    assert!(ode.is_finite() && ode > 0.0, "{row:?}");
    // min time: J = tf, Tu mostly at its bound
    assert_eq!(num(row, "cost").to_bits(), num(row, "tf_s").to_bits());
    assert!(num(row, "mean_tu_n") > 0.0 && num(row, "mean_tu_n") <= 74.0 + 1e-6);
    // paper formulation: the point vehicle at the nodes is outside every obstacle
    assert!(num(row, "min_clearance_nodes_m") >= -1e-6, "{row:?}");
    assert!(num(row, "min_clearance_path_m") <= num(row, "min_clearance_nodes_m"));
    // plan.csv: start, 10 LG points, goal; times increasing from 0 to tf
    let sc = model::Scenario::paper();
    let nodes = trajectory_rows(&out.join("plan.csv"));
    assert_eq!(nodes.len(), 12);
    let tf = num(row, "tf_s");
    assert_eq!(nodes[0][0].to_bits(), 0.0_f64.to_bits());
    assert_close("last t_s", nodes[11][0], tf, 1e-9 * tf);
    assert!(nodes.windows(2).all(|w| w[1][0] > w[0][0]));
    for i in 0..6 {
        assert_close(
            &format!("start state {i}"),
            nodes[0][1 + i],
            sc.start[i],
            1e-6,
        );
        assert_close(
            &format!("goal state {i}"),
            nodes[11][1 + i],
            sc.goal[i],
            1e-6,
        );
    }
    // plan_dense.csv: 1000 samples over [0, tf], thrust inside the bounds
    let dense = trajectory_rows(&out.join("plan_dense.csv"));
    assert_eq!(dense.len(), 1000);
    assert_close("dense end", dense[999][0], tf, 1e-9 * tf);
    for r in &dense {
        for j in 0..3 {
            assert!(
                r[7 + j] >= sc.bounds.thrust_lb[j] - 1e-6
                    && r[7 + j] <= sc.bounds.thrust_ub[j] + 1e-6,
                "thrust {j} out of bounds: {r:?}"
            );
        }
    }
    // no temporary files left behind
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .expect("list out")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".auv-output",
            "costates.csv",
            "plan.csv",
            "plan_dense.csv",
            "starts.csv",
            "summary.csv"
        ]
    );

    // warm start from the plan just written: same optimum, few iterations
    let out2 = dir.join("warm");
    let guess = path_str(&out.join("plan.csv"));
    let (code, stdout, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--nodes",
        "10",
        "--formulation",
        "paper",
        "--guess",
        &guess,
        "--out",
        &path_str(&out2),
    ]));
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let (_, warm) = read_csv(&out2.join("summary.csv"));
    assert!(is_success(&warm[0]["status"]), "{warm:?}");
    assert_eq!(warm[0]["guess"], "plan.csv");
    assert_close("warm-started tf", num(&warm[0], "tf_s"), tf, 1e-4 * tf);
    assert!(
        num(&warm[0], "iterations") <= num(row, "iterations"),
        "warm start took more iterations than the cold one: {warm:?} vs {row:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `warm_start` names the stage the solve on the plan's mesh started from, and `iterations` counts it:
/// the coarse solve for minimum time from the linear guess (none with `--coarse-nodes 0`),
/// the mesh sequence's plan for the joint objective on 4x `--intermediate-nodes` points.
#[test]
fn summary_names_the_warm_start_of_the_final_solve() {
    let dir = scratch_dir("plan-warm-start");
    let cases: [(&str, &[&str], &str, &str); 3] = [
        ("min-time", &["--guess", "linear"], "coarse", "10"),
        (
            "min-time",
            &["--guess", "linear", "--coarse-nodes", "0"],
            "none",
            "",
        ),
        (
            "joint",
            &["--guess", "spline", "--intermediate-nodes", "5"],
            "mesh_sequence",
            "5",
        ),
    ];
    for (k, (objective, extra, stage, stage_nodes)) in cases.iter().enumerate() {
        let out = dir.join(format!("case{k}"));
        let mut args = vec![
            "plan",
            "scenarios/paper.toml",
            "--objective",
            objective,
            "--nodes",
            "20",
            "--formulation",
            "paper",
            "--starts",
            "1",
            "--out",
        ];
        let o = path_str(&out);
        args.push(&o);
        args.extend(extra.iter());
        let (code, stdout, stderr) = outcome(&auv(&args));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(0), "auv {args:?}: {stdout}{stderr}");
        let (_, rows) = read_csv(&out.join("summary.csv"));
        let row = &rows[0];
        assert_eq!(
            row["segments"], "2",
            "auv {args:?}: 20 points in segments of 10"
        );
        assert_eq!(row["warm_start"], *stage, "auv {args:?}");
        assert_eq!(row["warm_start_nodes"], *stage_nodes, "auv {args:?}");
        // the printed line gives the earlier stage's share of the iterations
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with("warm start:"))
            .unwrap_or_else(|| panic!("no warm start line: {stdout}"));
        let total = num(row, "iterations");
        if *stage == "none" {
            assert!(line.contains("none"), "{line}");
        } else {
            let earlier: f64 = line
                .split('(')
                .nth(1)
                .and_then(|t| t.split_whitespace().next())
                .and_then(|t| t.parse().ok())
                .unwrap_or_else(|| panic!("no iteration count in {line:?}"));
            assert!(
                earlier >= 1.0 && earlier < total,
                "{line}: {earlier} of {total} iterations"
            );
        }
    }
}

#[test]
fn plan_that_does_not_converge_exits_3_and_is_written_with_its_status() {
    let dir = scratch_dir("plan-max-iter");
    let file = dir.join("one_iteration.toml");
    std::fs::write(&file, paper_variant(10, "[planner]\nmax_iter = 1")).expect("write scenario");
    let out = dir.join("out");
    let (code, stdout, stderr) =
        outcome(&auv(&["plan", &path_str(&file), "--out", &path_str(&out)]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(3), "{stdout}{stderr}");
    assert!(stderr.contains("did not converge"), "{stderr}");
    assert_eq!(first_line(&out.join("summary.csv")), PLAN_SUMMARY_HEADER);
    let (_, rows) = read_csv(&out.join("summary.csv"));
    assert_eq!(rows.len(), 1);
    let status = &rows[0]["status"];
    assert!(!is_success(status), "{status}");
    assert_eq!(status, "max_iterations");
    assert_eq!(rows[0]["iterations"], "1");
    assert!(
        stdout.contains("status:           max_iterations"),
        "{stdout}"
    );
    assert_eq!(first_line(&out.join("plan.csv")), TRAJECTORY_HEADER);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_plan_input_exits_2_naming_the_culprit_and_writes_nothing() {
    let dir = scratch_dir("plan-bad");
    let out = dir.join("out");
    let o = path_str(&out);
    let missing_guess = path_str(&dir.join("no_such_guess.csv"));
    let bad_guess = dir.join("bad_guess.csv");
    std::fs::write(&bad_guess, "t_s,x_m\n0,1\n").expect("write guess");
    let bad_guess = path_str(&bad_guess);
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--objective", "fastest"],
            vec![
                "scenarios/paper.toml",
                "objective",
                "\"fastest\"",
                "min-time, joint",
            ],
        ),
        (vec!["--nodes", "1"], vec!["--nodes", "1"]),
        (vec!["--nodes", "401"], vec!["--nodes", "401"]),
        (vec!["--nodes", "many"], vec!["--nodes", "many"]),
        (
            vec!["--formulation", "exact"],
            vec!["--formulation", "exact"],
        ),
        (
            vec!["--solver", "bogus"],
            vec!["--solver", "bogus", "[possible values: sqp, ipm]"],
        ),
        (
            vec!["--guess", &missing_guess],
            vec![&missing_guess, "cannot read"],
        ),
        (
            vec!["--guess", &bad_guess],
            vec![&bad_guess, "missing column"],
        ),
    ];
    for (extra, needles) in cases {
        let mut args = vec!["plan", "scenarios/paper.toml", "--out", &o];
        args.extend(&extra);
        let (code, stdout, stderr) = outcome(&auv(&args));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(2), "auv {args:?}: {stdout}{stderr}");
        assert!(stderr.contains("error:"), "auv {args:?}: {stderr}");
        for n in needles {
            assert!(
                stderr.contains(n),
                "auv {args:?}: stderr lacks {n:?}:\n{stderr}"
            );
        }
        assert!(!out.exists(), "auv {args:?} created {o}");
    }
    // an invalid scenario file: the error of `auv check`
    let (code, _, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/invalid/radii_zero.toml",
        "--out",
        &o,
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("error: scenarios/invalid/radii_zero.toml: obstacles[1].radii:"),
        "{stderr}"
    );
    // --out is a file
    let file = dir.join("a_file");
    std::fs::write(&file, "x").expect("write");
    let (code, _, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--out",
        &path_str(&file),
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("not a directory"), "{stderr}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_help_documents_outputs_and_default_directory() {
    let (code, out, err) = outcome(&auv(&["plan", "--help"]));
    assert_eq!(code, Some(0), "{err}");
    for needle in [
        "Usage: auv plan [OPTIONS] <SCENARIO.toml>",
        "--objective <NAME>",
        "--guess <linear|spline|FILE.csv>",
        "--nodes <N>",
        "--formulation <FORMULATION>",
        "--solver <SOLVER>",
        "--out <DIR>",
        "reports/plan/<scenario>/<objective>",
        "plan.csv",
        "plan_dense.csv",
        "summary.csv",
        "starts.csv",
        "--starts <K>",
        "--threads <N>",
        "--budget-s <S>",
        "3 it did not",
    ] {
        assert!(out.contains(needle), "plan --help lacks {needle:?}:\n{out}");
    }
    // the help lists summary.csv's columns as the command writes them (the list is made
    // from the file's table and wraps after a comma)
    let joined = join_wrapped(&out);
    assert!(
        joined.contains(&format!("one row: {PLAN_SUMMARY_HEADER}\n")),
        "plan --help lists other summary.csv columns than {PLAN_SUMMARY_HEADER}:\n{out}"
    );
}

/// The multistart portfolio's promise on the paper scenario: with the default starts the
/// minimum-time plan in the paper's formulation on one segment of 50 LG points reaches the
/// best known optimum (53.039 s, IPOPT's best of 136 starts; the single plan from the
/// spline guess ends at 53.105 s), and the plan is bit-identical on 1 and on 2 threads.
#[test]
fn the_default_portfolio_finds_the_best_known_minimum_time_on_any_thread_count() {
    let dir = scratch_dir("plan-portfolio");
    let mut plans = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("threads-{threads}"));
        let (code, stdout, stderr) = outcome(&auv(&[
            "plan",
            "scenarios/paper.toml",
            "--objective",
            "min-time",
            "--formulation",
            "paper",
            "--segments",
            "1",
            "--threads",
            threads,
            "--out",
            &path_str(&out),
        ]));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(0), "{stdout}{stderr}");
        let (_, summary) = read_csv(&out.join("summary.csv"));
        let tf = num(&summary[0], "tf_s");
        assert!(tf <= 53.05, "tf {tf} s with {threads} threads");
        assert_eq!(summary[0]["starts"], "8");
        // starts.csv: one winner, the one summary.csv names, with the plan's J
        let (_, starts) = read_csv(&out.join("starts.csv"));
        assert_eq!(starts.len(), 8);
        let winners: Vec<_> = starts.iter().filter(|r| r["winner"] == "true").collect();
        assert_eq!(winners.len(), 1);
        assert_eq!(winners[0]["label"], summary[0]["winner"]);
        assert_eq!(winners[0]["cost"], summary[0]["cost"]);
        for r in &starts {
            if is_success(&r["status"]) {
                assert!(num(r, "cost") >= num(&summary[0], "cost"), "{r:?}");
            }
        }
        // the first start is the single plan from the scenario's guess
        assert_eq!(starts[0]["label"], "spline");
        plans.push(std::fs::read(out.join("plan.csv")).expect("plan.csv"));
    }
    assert!(
        plans[0] == plans[1],
        "plan.csv differs between 1 and 2 threads"
    );
}

#[test]
fn bad_portfolio_options_are_refused_before_planning() {
    for (flag, value, says) in [
        ("--starts", "257", "257"),
        ("--budget-s", "0", "must be in (0, 86400] s"),
        ("--budget-s", "nan", "must be in (0, 86400] s"),
        ("--threads", "many", "many"),
    ] {
        let (code, stdout, stderr) = outcome(&auv(&[
            "plan",
            "scenarios/paper.toml",
            flag,
            value,
            "--out",
            "/nonexistent/never-written",
        ]));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(2), "{flag} {value}: {stdout}{stderr}");
        assert!(stderr.contains(flag) && stderr.contains(says), "{stderr}");
    }
}
