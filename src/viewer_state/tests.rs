//! The viewer's state without a window: loading, switching objective, planning in the
//! background, slider and playback, reading a results directory.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use approx::assert_relative_eq;
use model::Trajectory;

use super::*;
use crate::error::is_user_error;
use crate::report;
use crate::table;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn paper() -> PathBuf {
    repo(DEFAULT_SCENARIO)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("auv-viewer-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Polls until the plan in flight answers (or fails the test after `limit`).
fn wait(s: &mut ViewerState, limit: Duration) {
    let started = Instant::now();
    while !s.poll() {
        assert!(
            started.elapsed() < limit,
            "no answer from the planner after {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A straight run from (0, 0) to (tf/4, tf/4) in `n` samples over `tf_s`.
fn straight(n: usize, tf_s: f64, tu_n: f64) -> Trajectory {
    let t: Vec<f64> = (0..n).map(|k| tf_s * k as f64 / (n - 1) as f64).collect();
    Trajectory {
        states: t
            .iter()
            .map(|&t| {
                [
                    t / 4.0,
                    t / 4.0,
                    std::f64::consts::FRAC_PI_4,
                    0.35,
                    0.0,
                    0.0,
                ]
            })
            .collect(),
        controls: vec![[tu_n, 0.0, 0.0]; n],
        t_s: t,
    }
}

/// `plan_dense.csv` of a trajectory.
fn trajectory_csv(tr: &Trajectory) -> Vec<u8> {
    report::trajectory::csv(tr).expect("in memory")
}

/// A tracked-run CSV with the tracked runs' header: the trajectory, zero reference columns
/// and the given clearance (empty cell for `None`).
fn track_csv(tr: &Trajectory, clearance: impl Fn(usize) -> Option<f64>) -> String {
    let mut s = format!("{}\n", table::header(&report::track::COLUMNS));
    for k in 0..tr.len() {
        let x = &tr.states[k];
        let u = &tr.controls[k];
        let c = clearance(k).map(|c| c.to_string()).unwrap_or_default();
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},0,0,0,0,0,0,0,0,0,{c},0,0,0,0\n",
            tr.t_s[k], x[0], x[1], x[2], x[3], x[4], x[5], u[0], u[1], u[2]
        ));
    }
    s
}

/// One summary row per tracker mode for `objective` of scenario `scenario`.
fn summary_rows(scenario: &str, objective: &str, tf_s: f64, collisions: [usize; 2]) -> String {
    let mut s = String::new();
    for (mode, n) in ["open-loop", "pd"].iter().zip(collisions) {
        s.push_str(&format!(
            "{scenario},{objective},spline,safe,sqp,50,5,coarse,10,8,spline,0.4,converged,17,0.25,{tf_s},1.5,1234.5,40,\
             0.3,0.2,1e-9,1e-5,0.01,1e-9,0,{mode},0.01,0.001,0.02,0.05,0.19,{n},1200,195.5,,,,\n"
        ));
    }
    s
}

/// A results directory as `auv run` writes it, for the paper scenario: `joint` (tf 200 s,
/// tracked) and `min-time` (tf 100 s, PD only, no clearance cells).
fn results_dir(name: &str) -> PathBuf {
    let dir = scratch(name);
    let header = table::header(&report::summary::run_columns());
    let summary = format!(
        "{header}\n{}{}",
        summary_rows("paper", "joint", 200.0, [0, 0]),
        summary_rows("paper", "min-time", 100.0, [2, 0])
    );
    fs::write(dir.join("summary.csv"), summary).expect("write summary");
    let joint = dir.join("paper/joint");
    fs::create_dir_all(&joint).expect("mkdir");
    fs::write(
        joint.join("plan_dense.csv"),
        trajectory_csv(&straight(21, 200.0, 40.0)),
    )
    .expect("write");
    fs::write(
        joint.join("track_open-loop.csv"),
        track_csv(&straight(41, 210.0, 41.0), |k| Some(0.5 + k as f64)),
    )
    .expect("write");
    fs::write(
        joint.join("track_pd.csv"),
        track_csv(&straight(41, 205.0, 42.0), |_| Some(0.25)),
    )
    .expect("write");
    let min_time = dir.join("paper/min-time");
    fs::create_dir_all(&min_time).expect("mkdir");
    fs::write(
        min_time.join("plan_dense.csv"),
        trajectory_csv(&straight(11, 100.0, 74.0)),
    )
    .expect("write");
    fs::write(
        min_time.join("track_pd.csv"),
        track_csv(&straight(11, 100.0, 74.0), |_| None),
    )
    .expect("write");
    dir
}

#[test]
fn opens_the_paper_scenario_with_its_defaults() {
    let s = ViewerState::open_scenario(&paper()).expect("paper.toml loads");
    assert_eq!(s.scenario.name, "paper");
    assert_eq!(s.selection.objective, "min-time");
    assert_eq!(s.selection.nodes, s.scenario.nodes);
    assert_eq!(s.selection.guess, s.scenario.initial_guess);
    assert!(s.current().is_none() && !s.is_planning() && s.error().is_none());
    assert!(s.planned_at().is_none());
    let opts = s.selection.options();
    assert_eq!(opts.objective.as_deref(), Some("min-time"));
    assert_eq!(opts.nodes, Some(s.scenario.nodes));
    // a missing file is the user's error, not a panic
    let err = ViewerState::open_scenario(&repo("scenarios/no-such.toml")).expect_err("missing");
    assert!(is_user_error(&err), "{err:#}");
}

#[test]
fn plans_in_the_background_and_shows_the_result() {
    let mut s = ViewerState::open_scenario(&paper()).expect("paper.toml loads");
    let notified = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = notified.clone();
    s.set_notify(std::sync::Arc::new(move || {
        flag.store(true, std::sync::atomic::Ordering::SeqCst)
    }));
    s.selection.objective = "joint".into();
    s.set_nodes(10);
    s.start_plan();
    assert!(s.is_planning());
    assert!(s.status().contains("planning"), "{}", s.status());
    // polling does not block
    let t0 = Instant::now();
    let _ = s.poll();
    assert!(t0.elapsed() < Duration::from_millis(100));
    wait(&mut s, Duration::from_secs(120));
    assert!(!s.is_planning());
    assert!(notified.load(std::sync::atomic::Ordering::SeqCst));
    assert_eq!(s.error(), None, "status: {}", s.status());
    let case = s.current().expect("a case is shown");
    assert_eq!(case.objective, "joint");
    assert_eq!(case.nodes, Some(10));
    assert_eq!(case.origin, Origin::Planned);
    assert!(case.summary.converged, "{:?}", case.summary);
    let tf = case.summary.tf_s.expect("tf");
    assert!(tf > 100.0 && tf < 400.0, "tf {tf}");
    assert_relative_eq!(case.planned.t_end_s(), tf, max_relative = 1e-9);
    assert_eq!(case.tracks.len(), 2, "both modes tracked");
    assert_eq!(case.summary.collisions.len(), 2);
    assert!(case.summary.certification.is_some());
    assert!(case.planned.clearance_m.iter().all(|c| c.is_some()));
    // the slider spans the plan and its runs, the vehicle starts at the start state
    assert!(s.playback.t_end_s() >= tf);
    let (x0, _) = s.planned_at().expect("state at t");
    assert_relative_eq!(x0[0], s.scenario.start[0], epsilon = 1e-6);
    s.playback.set_time(tf);
    let (xf, _) = s.planned_at().expect("state at tf");
    assert_relative_eq!(xf[0], s.scenario.goal[0], epsilon = 1e-6);
    assert_relative_eq!(xf[1], s.scenario.goal[1], epsilon = 1e-6);
    assert!(s.tracked_at(Mode::Pd).is_some());
}

#[test]
fn a_bad_plan_request_arrives_as_an_error_message() {
    let mut s = ViewerState::open_scenario(&paper()).expect("paper.toml loads");
    s.selection.objective = "joint".into();
    s.selection.nodes = 1; // below the planner's range (the control clamps; the field does not)
    s.start_plan();
    wait(&mut s, Duration::from_secs(30));
    let err = s.error().expect("an error message");
    assert!(
        err.contains("nodes") || err.contains("segments"),
        "names the bad setting: {err}"
    );
    assert!(err.contains("paper"), "names the scenario: {err}");
    assert!(s.current().is_none(), "nothing to show");
    assert!(s.status().contains("failed"), "{}", s.status());
    // the control clamps
    s.set_nodes(0);
    assert_eq!(s.selection.nodes, NODES_RANGE[0]);
    s.set_nodes(10_000);
    assert_eq!(s.selection.nodes, NODES_RANGE[1]);
}

#[test]
fn loads_a_results_directory_without_planning() {
    let dir = results_dir("load");
    let s = ViewerState::open_results(&paper(), &dir).expect("results load");
    assert!(!s.is_planning(), "nothing is re-planned");
    assert_eq!(s.cases().len(), 2);
    // shown in the scenario's order: min-time first
    let case = s.current().expect("shown");
    assert_eq!(case.objective, "min-time");
    assert_eq!(
        case.summary.collisions,
        vec![(Mode::OpenLoop, 2), (Mode::Pd, 0)]
    );
    assert!(case.track(Mode::OpenLoop).is_none());
    let pd = case.track(Mode::Pd).expect("pd run");
    assert!(
        pd.clearance_m.iter().all(Option::is_none),
        "empty cells stay empty"
    );
    let joint = &s.cases()[1];
    assert_eq!(joint.objective, "joint");
    assert_eq!(joint.guess, "spline");
    assert_eq!(joint.formulation, "safe");
    assert_eq!(joint.nodes, Some(50));
    let sum = &joint.summary;
    assert!(sum.converged);
    assert_eq!(sum.status, "converged");
    assert_eq!(sum.iterations, Some(17));
    assert_relative_eq!(sum.tf_s.expect("tf"), 200.0);
    assert_relative_eq!(sum.energy.expect("energy"), 1234.5);
    assert_relative_eq!(sum.min_clearance_m.expect("clearance"), 0.2);
    assert_eq!(joint.planned.len(), 21);
    assert_eq!(joint.tracks.len(), 2);
    let ol = joint.track(Mode::OpenLoop).expect("open loop");
    assert_relative_eq!(ol.clearance_m[3].expect("cell"), 3.5);
    assert_relative_eq!(ol.traj.controls[0][0], 41.0);
    // the planned clearance is computed from the scenario's hull and obstacles
    let c0 = joint.planned.clearance_m[0].expect("the paper has obstacles");
    let x0 = joint.planned.traj.states[0];
    let want = min_clearance_m(&s.scenario.hull, &s.scenario.obstacles, 0.0, &x0);
    // heading π/4 at the origin, straight at obstacle 0 (centre (10, 10), radius 2)
    assert_relative_eq!(c0, 200f64.sqrt() - 2.0 - 0.5, epsilon = 1e-9);
    assert_relative_eq!(c0, want.expect("obstacles"), epsilon = 1e-9);
    assert_relative_eq!(joint.t_end_s(), 210.0, epsilon = 1e-9);
    assert!(s.status().contains("loaded 2"), "{}", s.status());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn switching_objective_shows_its_case_or_plans_it() {
    let dir = results_dir("switch");
    let mut s = ViewerState::open_results(&paper(), &dir).expect("results load");
    assert_relative_eq!(s.playback.t_end_s(), 100.0, epsilon = 1e-9);
    s.playback.set_time(80.0);
    s.select_objective("joint").expect("joint exists");
    assert_eq!(s.current().expect("shown").objective, "joint");
    assert_eq!(s.selection.objective, "joint");
    assert!(!s.is_planning(), "loaded objectives are not re-planned");
    assert_relative_eq!(s.playback.t_end_s(), 210.0, epsilon = 1e-9);
    assert_relative_eq!(s.playback.t_s(), 80.0, epsilon = 1e-9);
    // an unknown objective changes nothing
    let err = s
        .select_objective("fastest")
        .expect_err("no such objective");
    assert!(is_user_error(&err));
    assert!(s.error().is_some_and(|e| e.contains("min-time, joint")));
    assert_eq!(s.current().expect("shown").objective, "joint");
    // back: the slider is pulled into the shorter plan
    s.select_objective("min-time").expect("min-time exists");
    assert_eq!(s.error(), None);
    assert_relative_eq!(s.playback.t_s(), 80.0, epsilon = 1e-9);
    s.playback.set_time(150.0);
    assert_relative_eq!(s.playback.t_s(), 100.0, epsilon = 1e-9);
    // in a scenario without results, switching to an objective not planned yet plans it
    let mut fresh = ViewerState::open_scenario(&paper()).expect("paper.toml loads");
    fresh.set_nodes(10);
    fresh.select_objective("joint").expect("joint exists");
    assert!(fresh.is_planning());
    wait(&mut fresh, Duration::from_secs(120));
    assert_eq!(fresh.current().expect("planned").objective, "joint");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_slider_time_gives_the_vehicle_state_and_play_advances_it() {
    let dir = results_dir("slider");
    let mut s = ViewerState::open_results(&paper(), &dir).expect("results load");
    s.select_objective("joint").expect("joint exists");
    // the planned path is x = y = t/4: at t = 50 s the vehicle is at (12.5, 12.5)
    s.playback.set_time(50.0);
    let (x, u) = s.planned_at().expect("state at t");
    assert_relative_eq!(x[0], 12.5, epsilon = 1e-9);
    assert_relative_eq!(x[1], 12.5, epsilon = 1e-9);
    assert_relative_eq!(u[0], 40.0, epsilon = 1e-9);
    // past the plan's end the state is held at the goal
    s.playback.set_time(209.0);
    let (x, _) = s.planned_at().expect("state at t");
    assert_relative_eq!(x[0], 50.0, epsilon = 1e-9);
    let pd = s.tracked_at(Mode::Pd).expect("pd state");
    assert_relative_eq!(pd[0], 205.0 / 4.0, epsilon = 1e-9);
    // play: 2 s of wall time at 10× is 20 s of plan
    s.playback.set_time(0.0);
    s.playback.set_speed(10.0);
    s.playback.play();
    assert!(s.tick(2.0));
    assert_relative_eq!(s.playback.t_s(), 20.0, epsilon = 1e-9);
    let (x, _) = s.planned_at().expect("state at t");
    assert_relative_eq!(x[0], 5.0, epsilon = 1e-9);
    s.playback.pause();
    assert!(!s.tick(2.0));
    assert_relative_eq!(s.playback.t_s(), 20.0, epsilon = 1e-9);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn bad_results_directories_are_reported_not_panicked() {
    // not a results directory
    let empty = scratch("empty");
    let err = ViewerState::open_results(&paper(), &empty).expect_err("no summary");
    assert!(is_user_error(&err));
    assert!(format!("{err:#}").contains("summary.csv"), "{err:#}");
    // results of another scenario
    let other = scratch("other");
    fs::write(
        other.join("summary.csv"),
        format!(
            "{}\n{}",
            table::header(&report::summary::run_columns()),
            summary_rows("narrow", "joint", 50.0, [0, 0])
        ),
    )
    .expect("write");
    let err = ViewerState::open_results(&paper(), &other).expect_err("other scenario");
    let msg = format!("{err:#}");
    assert!(msg.contains("\"paper\"") && msg.contains("narrow"), "{msg}");
    // a broken number names the file, line and column
    let broken = results_dir("broken");
    let dense = broken.join("paper/joint/plan_dense.csv");
    let text = fs::read_to_string(&dense).expect("read");
    let text = text.replacen("\n0,", "\nzero,", 1);
    fs::write(&dense, text).expect("write");
    let err = ViewerState::open_results(&paper(), &broken).expect_err("broken cell");
    let msg = format!("{err:#}");
    assert!(is_user_error(&err));
    assert!(
        msg.contains("plan_dense.csv") && msg.contains("line 2") && msg.contains("t_s"),
        "{msg}"
    );
    // a missing column
    fs::write(&dense, "t_s,x_m\n0,0\n").expect("write");
    let msg = format!(
        "{:#}",
        ViewerState::open_results(&paper(), &broken).expect_err("missing column")
    );
    assert!(msg.contains("y_m"), "{msg}");
    // times that do not increase
    fs::write(
        &dense,
        format!(
            "{}\n1,0,0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0,0,0\n",
            table::header(&report::trajectory::COLUMNS)
        ),
    )
    .expect("write");
    let msg = format!(
        "{:#}",
        ViewerState::open_results(&paper(), &broken).expect_err("time")
    );
    assert!(msg.contains("not increasing"), "{msg}");
    for d in [empty, other, broken] {
        let _ = fs::remove_dir_all(d);
    }
}

#[test]
fn a_replanning_run_is_loaded_for_playback() {
    let dir = results_dir("replan");
    fs::write(
        dir.join("paper/joint/track_replan.csv"),
        track_csv(&straight(41, 210.0, 43.0), |_| Some(0.3)),
    )
    .expect("write");
    let summary = fs::read_to_string(dir.join("summary.csv")).expect("summary");
    let rows = summary_rows("paper", "joint", 200.0, [0, 1]);
    let replan = rows
        .lines()
        .nth(1)
        .expect("the pd row")
        .replace(",pd,", ",replan,");
    fs::write(dir.join("summary.csv"), format!("{summary}{replan}\n")).expect("write");
    let s = ViewerState::open_results(&paper(), &dir).expect("results load");
    let joint = &s.cases()[1];
    assert_eq!(joint.tracks.len(), 3);
    let run = joint.track(Mode::Replan).expect("the replanning run");
    assert_relative_eq!(run.traj.controls[0][0], 43.0);
    assert!(joint.summary.collisions.contains(&(Mode::Replan, 1)));
    assert!(joint.replanned.is_empty(), "no replanned.csv, no paths");
    // the trajectories the loop flew: the plan, and replans from t = 2 s and t = 4 s
    let flown = [
        straight(11, 200.0, 40.0),
        shifted_line(2.0, 200.0),
        shifted_line(4.0, 200.0),
    ];
    fs::write(
        dir.join("paper/joint/replanned.csv"),
        report::replanned::csv(&flown).expect("csv"),
    )
    .expect("write");
    let s = ViewerState::open_results(&paper(), &dir).expect("results load");
    let joint = &s.cases()[1];
    assert_eq!(joint.replanned.len(), 3);
    let starts: Vec<f64> = joint.replanned.iter().map(|r| r.t_from_s).collect();
    assert_eq!(starts, [0.0, 2.0, 4.0]);
    assert_eq!(
        joint.replanned[0].path.len(),
        401,
        "every 0.5 s of 200 s, and the end"
    );
    assert_eq!(
        joint.replanned_by(3.0).len(),
        2,
        "the plan and the replan at 2 s"
    );
    assert_eq!(joint.replanned_by(1.0).len(), 1);
    assert_eq!(joint.replanned_by(500.0).len(), 3);
    // a broken file is an error naming it, not a panic
    fs::write(
        dir.join("paper/joint/replanned.csv"),
        "replan,t_from_s,t_s,x_m,y_m\n1,0,0,0,0\n0,0,1,1,1\n",
    )
    .expect("write");
    let msg = format!(
        "{:#}",
        ViewerState::open_results(&paper(), &dir).expect_err("goes back")
    );
    assert!(
        msg.contains("replanned.csv: line 3, column replan"),
        "{msg}"
    );
}

/// A straight trajectory from `t0_s` to `t_end_s` (replanned from `t0_s`).
fn shifted_line(t0_s: f64, t_end_s: f64) -> Trajectory {
    let mut tr = straight(11, t_end_s - t0_s, 40.0);
    for t in &mut tr.t_s {
        *t += t0_s;
    }
    tr
}
