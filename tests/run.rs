//! `auv run`: the must-holds of the pipeline on every shipped scenario (issue 5), the
//! certifier's report of a paper-formulation plan that cuts an obstacle, and bad input.
//!
//! [`every_scenario_plans_certifies_and_tracks`] runs the binary once over all of
//! `scenarios/*.toml` (every objective, default formulation) and checks the written
//! summary; it is the expensive test of the suite (minutes: one plan per scenario ×
//! objective plus two simulated runs of each).

use std::collections::HashMap;
use std::path::Path;

use crate::{
    PLAN_CASE_FILES, RUN_SUMMARY_HEADER, TRACK_CASE_FILES, TRAJECTORY_HEADER, assert_no_panic, auv,
    first_line, is_success, num, outcome, paper_variant, read_csv, repo_path, scratch_dir,
    toml_files,
};

fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// Header of the tracked time series.
const TRACK_HEADER: &str = "t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,tu_n,tv_n,tr_nm,\
x_ref_m,y_ref_m,psi_ref_rad,u_ref_mps,v_ref_mps,r_ref_radps,\
pos_err_m,cross_track_m,along_track_m,min_clearance_m,sat_tu,sat_tv,sat_tr,saturated";

/// Largest PD (and smooth-plan open-loop) terminal position error, m (issue 5).
const ARRIVAL_TOL_M: f64 = 0.1;

fn key(row: &HashMap<String, String>) -> (String, String) {
    (row["scenario"].clone(), row["objective"].clone())
}

/// Issue 5's proof that planned paths stay collision-free in simulation, for the joint
/// (time + energy) objective of every scenario.
#[test]
fn every_scenario_plans_certifies_and_tracks_joint() {
    every_scenario_plans_certifies_and_tracks("joint");
}

/// The same for the minimum-time objective (bang-bang thrust: the safe formulation's
/// `planner.thrust_reserve` leaves the PD tracker the authority to arrive).
#[test]
fn every_scenario_plans_certifies_and_tracks_min_time() {
    every_scenario_plans_certifies_and_tracks("min-time");
}

fn every_scenario_plans_certifies_and_tracks(objective: &str) {
    let dir = scratch_dir(&format!("run-all-{objective}"));
    let out = dir.join("out");
    let files = toml_files("scenarios");
    let mut args = vec!["run".to_string()];
    args.extend(files.iter().map(|f| path_str(f)));
    args.extend(["--objective".to_string(), objective.to_string()]);
    args.extend(["--out".to_string(), path_str(&out)]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let started = std::time::Instant::now();
    let (code, stdout, stderr) = outcome(&auv(&args));
    eprintln!(
        "auv run over {} scenarios took {:.1} s\n{stdout}{stderr}",
        files.len(),
        started.elapsed().as_secs_f64()
    );
    assert_no_panic(&stdout, &stderr);
    assert!(code == Some(0) || code == Some(3), "{stderr}");
    assert_eq!(first_line(&out.join("summary.csv")), RUN_SUMMARY_HEADER);
    let (_, rows) = read_csv(&out.join("summary.csv"));
    let (_, certs) = read_csv(&out.join("certificates.csv"));
    let mut failures: Vec<String> = Vec::new();
    let mut n_cases = 0;
    for file in &files {
        let sc = model::Scenario::from_file(file).expect("shipped scenarios are valid");
        for obj in sc.objectives.iter().filter(|o| o.name == objective) {
            n_cases += 1;
            let case = format!("{}/{}", sc.name, obj.name);
            let want = (sc.name.clone(), obj.name.clone());
            let plan_rows: Vec<&HashMap<String, String>> =
                rows.iter().filter(|r| key(r) == want).collect();
            if plan_rows.len() != 2 {
                failures.push(format!(
                    "{case}: {} summary rows, expected 2",
                    plan_rows.len()
                ));
                continue;
            }
            let status = &plan_rows[0]["status"];
            if !is_success(status) {
                failures.push(format!("{case}: plan did not converge (status {status})"));
                continue;
            }
            // issue 3: the safe formulation keeps the configured clearance on the whole path
            let clear = num(plan_rows[0], "min_clearance_path_m");
            if clear < sc.planner.margin_m - 1e-6 {
                failures.push(format!(
                    "{case}: path clearance {clear:.4} m < configured {} m",
                    sc.planner.margin_m
                ));
            }
            match certs.iter().find(|c| key(c) == want) {
                None => failures.push(format!("{case}: no certificate row")),
                Some(c) if c["hull_contact"] != "no" => failures.push(format!(
                    "{case}: the certifier finds hull contact at t = {} s with obstacle {} \
                     (min clearance {} m)",
                    c["hull_first_contact_s"],
                    c["hull_first_contact_obstacle"],
                    c["hull_min_clearance_m"]
                )),
                Some(_) => {}
            }
            for r in &plan_rows {
                let tracker = r["tracker"].as_str();
                let err = num(r, "terminal_pos_err_m");
                let collisions = num(r, "collisions");
                match tracker {
                    "pd" => {
                        if collisions > 0.0 {
                            failures.push(format!("{case}: PD run has {collisions} collisions"));
                        }
                        if err > ARRIVAL_TOL_M {
                            failures.push(format!(
                                "{case}: PD terminal position error {err:.4} m > {ARRIVAL_TOL_M} m"
                            ));
                        }
                    }
                    "open-loop" => {
                        // smooth thrust arrives open loop; min-time (bang-bang) is only reported
                        if obj.name == "joint" && err > ARRIVAL_TOL_M {
                            failures.push(format!(
                                "{case}: open-loop terminal position error {err:.4} m > {ARRIVAL_TOL_M} m"
                            ));
                        }
                    }
                    other => failures.push(format!("{case}: unknown tracker {other:?}")),
                }
            }
            let case_dir = out.join(&sc.name).join(&obj.name);
            for f in TRACK_CASE_FILES.iter().chain(&PLAN_CASE_FILES) {
                let p = case_dir.join(f);
                if !p.is_file() || std::fs::metadata(&p).map_or(0, |m| m.len()) == 0 {
                    failures.push(format!("{case}: {f} missing or empty"));
                }
            }
            if case_dir.join("plan.csv").is_file() {
                assert_eq!(first_line(&case_dir.join("plan.csv")), TRAJECTORY_HEADER);
                assert_eq!(first_line(&case_dir.join("track_pd.csv")), TRACK_HEADER);
            }
        }
    }
    assert_eq!(
        rows.len(),
        2 * n_cases,
        "one row per scenario × objective × tracker"
    );
    assert_eq!(certs.len(), n_cases);
    if failures.is_empty() {
        assert_eq!(code, Some(0), "every plan converged, so exit 0: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        failures.is_empty(),
        "{} must-hold failures:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
}

#[test]
fn a_paper_formulation_plan_that_cuts_an_obstacle_is_reported() {
    // 10 nodes in the paper's formulation: the path between the nodes cuts into the
    // obstacles by decimetres (docs/reference/README.md: 0.7-1.7 m at N = 10)
    let dir = scratch_dir("run-cut");
    let file = dir.join("paper_n10.toml");
    std::fs::write(
        &file,
        paper_variant(10, "[planner]\nformulation = \"paper\"")
            .replace("name = \"paper\"", "name = \"paper-n10\""),
    )
    .expect("write scenario");
    let out = dir.join("out");
    let (code, stdout, stderr) = outcome(&auv(&[
        "run",
        &path_str(&file),
        "--objective",
        "min-time",
        "--out",
        &path_str(&out),
    ]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let (_, rows) = read_csv(&out.join("summary.csv"));
    assert_eq!(rows.len(), 2);
    assert!(is_success(&rows[0]["status"]), "{rows:?}");
    assert_eq!(rows[0]["formulation"], "paper");
    assert_eq!(rows[0]["solver"], "ipm");
    // the summary: the continuous path comes closer than the nodes do, inside an obstacle
    let path = num(&rows[0], "min_clearance_path_m");
    assert!(path < -0.05, "planner's path clearance {path} m");
    assert!(num(&rows[0], "min_clearance_nodes_m") >= -1e-6);
    // the certifier: the path itself and the hull
    let (_, certs) = read_csv(&out.join("certificates.csv"));
    assert_eq!(certs.len(), 1);
    let c = &certs[0];
    assert_eq!(c["path_cuts_obstacle"], "yes", "{c:?}");
    assert_eq!(c["hull_contact"], "yes", "{c:?}");
    assert!(!c["hull_first_contact_s"].is_empty());
    let cert_path = num(c, "path_min_clearance_m");
    // the certifier and the planner's own scan measure the same path
    assert!(
        (cert_path - path).abs() < 0.02,
        "certifier {cert_path} m, planner {path} m"
    );
    assert!(stdout.contains("CONTACT"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_refuses_a_non_empty_out_dir_unless_forced() {
    let dir = scratch_dir("run-exists");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).expect("mkdir");
    std::fs::write(out.join("keep.txt"), "old").expect("write");
    let o = path_str(&out);
    let (code, stdout, stderr) = outcome(&auv(&["run", "scenarios/paper.toml", "--out", &o]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(
        stderr.contains(&o) && stderr.contains("--force"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("keep.txt")).expect("kept"),
        "old"
    );
    // nothing was staged next to it
    let entries: Vec<_> = std::fs::read_dir(&dir).expect("list").collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_run_input_exits_2_before_any_work() {
    let dir = scratch_dir("run-bad");
    let o = path_str(&dir.join("out"));
    let paper = path_str(&repo_path("scenarios/paper.toml"));
    let missing = path_str(&dir.join("missing.csv"));
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["scenarios/paper.toml", "--objective", "fastest"],
            vec!["\"fastest\"", "objective"],
        ),
        (
            vec!["scenarios/paper.toml", "scenarios/paper.toml"],
            vec!["\"paper\"", "name"],
        ),
        (vec!["scenarios/paper.toml", &paper], vec!["\"paper\""]),
        (
            vec!["scenarios/paper.toml", "--guess", &missing],
            vec![&missing, "cannot read"],
        ),
        (
            vec!["scenarios/paper.toml", "scenarios/invalid/radii_zero.toml"],
            vec!["scenarios/invalid/radii_zero.toml: obstacles[1].radii"],
        ),
        (
            vec!["scenarios/paper.toml", "--tracker", "pd,lqr"],
            vec!["--tracker", "lqr"],
        ),
    ];
    for (extra, needles) in cases {
        let mut args = vec!["run", "--out", &o];
        args.extend(&extra);
        let (code, stdout, stderr) = outcome(&auv(&args));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(2), "auv {args:?}: {stdout}{stderr}");
        for n in needles {
            assert!(
                stderr.contains(n),
                "auv {args:?}: stderr lacks {n:?}:\n{stderr}"
            );
        }
        assert!(!dir.join("out").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper scenario in a 0.2 m/s cross current with drag 20 % low and sensor noise,
/// written into `dir`.
fn paper_in_a_current(dir: &Path) -> std::path::PathBuf {
    let file = dir.join("paper_current.toml");
    let text = std::fs::read_to_string(repo_path("scenarios/paper.toml")).expect("paper");
    std::fs::write(
        &file,
        text.replace("name = \"paper\"", "name = \"paper-current\"")
            + "\n[sim]\ncurrent_mps = [-0.1414, 0.1414]\nhydro_scale = 0.8\n\
               noise_position_m = 0.01\nnoise_seed = 3\n",
    )
    .expect("write scenario");
    file
}

/// `auv run` of `file`'s joint objective with `--tracker open-loop,replan` into `out`.
fn run_replan(file: &Path, out: &Path) {
    let (code, stdout, stderr) = outcome(&auv(&[
        "run",
        &path_str(file),
        "--objective",
        "joint",
        "--tracker",
        "open-loop,replan",
        "--out",
        &path_str(out),
    ]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
}

/// The replanning loop through the command line: in a 0.2 m/s cross current and drag 20 %
/// off that the planner does not know, `--tracker open-loop,replan` writes the loop's run,
/// its replans and their figure; open loop misses, the loop arrives. Twice, the same: the
/// run's CSV bit for bit, the replans' but for their wall times.
#[test]
fn run_with_the_replanning_loop_writes_its_run_and_replans() {
    let dir = scratch_dir("run-replan");
    let file = paper_in_a_current(&dir);
    let out = dir.join("out");
    run_replan(&file, &out);
    let again = dir.join("again");
    run_replan(&file, &again);
    let case = |d: &Path, f: &str| {
        std::fs::read(d.join("paper-current/joint").join(f)).expect("a case file")
    };
    assert!(
        case(&out, "track_replan.csv") == case(&again, "track_replan.csv"),
        "the loop's run differs between two runs"
    );
    let without_times = |d: &Path| {
        let (_, rows) = read_csv(&d.join("paper-current/joint/replans.csv"));
        rows.into_iter()
            .map(|mut r| {
                r.remove("solve_time_s");
                let mut v: Vec<(String, String)> = r.into_iter().collect();
                v.sort();
                v
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(without_times(&out), without_times(&again));
    let (_, rows) = read_csv(&out.join("summary.csv"));
    let trackers: Vec<&str> = rows.iter().map(|r| r["tracker"].as_str()).collect();
    assert_eq!(trackers, ["open-loop", "replan"]);
    let (open, replan) = (&rows[0], &rows[1]);
    assert!(num(open, "terminal_pos_err_m") > 1.0, "{open:?}");
    assert!(open["replans"].is_empty() && open["replan_solve_max_s"].is_empty());
    assert!(
        num(replan, "terminal_pos_err_m") < ARRIVAL_TOL_M,
        "{replan:?}"
    );
    assert!(num(replan, "terminal_heading_err_rad") < 0.05);
    assert_eq!(replan["collisions"], "0");
    assert!(num(replan, "min_clearance_sim_m") >= 0.0);
    assert!(!replan["arrival_time_s"].is_empty(), "{replan:?}");
    let replans = num(replan, "replans");
    assert!(replans >= 50.0, "{replan:?}");
    assert!(num(replan, "replan_solve_median_s") <= num(replan, "replan_solve_max_s"));
    let case = out.join("paper-current/joint");
    let (header, per_replan) = read_csv(&case.join("replans.csv"));
    assert_eq!(
        header.join(","),
        "t_s,status,solve_time_s,iterations,tf_s,t_end_s,current_east_mps,current_north_mps,\
         reason"
    );
    // the disturbance is the sim's 0.2 m/s current to the north-west with drag 20 % low:
    // near the goal, where the vehicle is slow, the current that pushes as hard in the
    // planner's model is about 0.8 x 0.2 = 0.16 m/s (measured 0.154 along, 0.027 across)
    let last = per_replan.last().expect("replans");
    let estimate = [
        num(last, "current_east_mps"),
        num(last, "current_north_mps"),
    ];
    let along = (estimate[1] - estimate[0]) / 2f64.sqrt();
    let across = (estimate[1] + estimate[0]) / 2f64.sqrt();
    assert!(along > 0.12 && along < 0.2, "{estimate:?}");
    assert!(across.abs() < 0.05, "{estimate:?}");
    assert_eq!(per_replan.len().to_string(), replan["replans"]);
    let failures = per_replan.iter().filter(|r| r["status"] != "ok").count();
    assert_eq!(replan["replan_failures"], failures.to_string());
    // the trajectories flown: the plan (0) and one per accepted replan, from its fix
    let (_, flown) = read_csv(&case.join("replanned.csv"));
    let mut starts: Vec<(String, String)> = flown
        .iter()
        .map(|r| (r["replan"].clone(), r["t_from_s"].clone()))
        .collect();
    starts.dedup();
    let accepted: Vec<&String> = per_replan
        .iter()
        .filter(|r| r["status"] == "ok")
        .map(|r| &r["t_s"])
        .collect();
    assert_eq!(starts.len(), accepted.len() + 1);
    assert_eq!(starts[0], ("0".to_string(), "0".to_string()));
    for (k, ((index, from), t_fix)) in starts[1..].iter().zip(&accepted).enumerate() {
        assert_eq!(*index, (k + 1).to_string());
        assert!((from.parse::<f64>().expect("t") - t_fix.parse::<f64>().expect("t")).abs() < 1e-9);
    }
    for f in [
        "track_open-loop.csv",
        "track_replan.csv",
        "replans.png",
        "replans.svg",
    ] {
        assert!(case.join(f).is_file(), "{f}");
    }
    assert!(!case.join("track_pd.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
