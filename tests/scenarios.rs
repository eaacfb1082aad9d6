//! The scenario files: every file in `scenarios/` is valid and is what its header says; every
//! file in `scenarios/invalid/` fails with its expected field and reason, through the library
//! and through `auv check`.

use std::path::Path;

use approx::relative_eq;
use model::{Scenario, ScenarioError};

use crate::{assert_no_panic, auv, outcome, repo_path, toml_files};

/// Each broken file, the field its error must name and a fragment of the reason.
const INVALID: &[(&str, &str, &str)] = &[
    (
        "bad_initial_guess",
        "initial_guess",
        "unknown variant `cubic`",
    ),
    (
        "bad_name",
        "name",
        "must be 1 to 64 characters of [a-z0-9_-] (it names output directories), \
         got \"Broken Scenario\"",
    ),
    (
        "bad_solver",
        "planner.solver",
        "expected one of \"sqp\" (sequential quadratic programming), \"ipm\" (interior \
         point), got the string \"bogus\"",
    ),
    ("bound_inf", "bounds.x[1]", "must be a finite number"),
    ("bounds_inverted", "bounds.y", "must be < upper bound"),
    (
        "bounds_not_a_table",
        "bounds",
        "must be a table with keys x, y, psi, u, v, r, thrust_lb, thrust_ub, got an array",
    ),
    (
        "bounds_x_three_values",
        "bounds.x",
        "expected 2 numbers (lower, upper), got 3",
    ),
    (
        "coarse_nodes_fraction",
        "planner.coarse_nodes",
        "expected a whole number of LG points: 0 (off) or 3..=400, got 2.5",
    ),
    (
        "current_field_too_fast",
        "current",
        "the field's largest speed (|uniform_mps| + |shear.speed_mps| + \
         |vortex.peak_speed_mps|) must be at most 5 m/s, got 5.5 m/s",
    ),
    (
        "current_shear_unknown_key",
        "current.shear.width",
        "unknown field `width`",
    ),
    (
        "current_too_fast",
        "sim.current_mps",
        "the current's speed must be at most 5 m/s, got 2000 m/s",
    ),
    (
        "current_vortex_core_zero",
        "current.vortex.core_radius_m",
        "must be > 0 m, got 0",
    ),
    (
        "current_start_beyond_bounds",
        "start[4]",
        "relative to the known current ([current] boundary_velocities = \"ground\") v = ",
    ),
    (
        "description_too_long",
        "description",
        "must be at most 4096 characters, got 5000",
    ),
    ("duplicate_key", ".", "duplicate key `nodes`"),
    (
        "duplicate_objective",
        "objectives[1].name",
        "duplicate objective name",
    ),
    ("empty", "name", "missing field `name`"),
    ("goal_in_obstacle", "goal", "inside obstacles[1]"),
    ("goal_nan", "goal[2]", "must be a finite number"),
    ("goal_too_close", "goal", "closer than the safe clearance"),
    (
        "hydro_scale_too_large",
        "sim.hydro_scale",
        "must be in [0.1, 10], got 1000",
    ),
    (
        "hull_wider_than_long",
        "hull.length_m",
        "must be >= hull.width_m",
    ),
    (
        "max_iter_negative",
        "planner.max_iter",
        "expected a whole number of SQP iterations in 1..=100000, got -1",
    ),
    (
        "max_iter_too_many",
        "planner.max_iter",
        "must be in 1..=100000, got 1000000",
    ),
    ("missing_bounds_key", "bounds.r", "missing field `r`"),
    (
        "starts_negative",
        "planner.starts",
        "expected a whole number of starts: 0 (automatic) or 1..=256, got -2",
    ),
    (
        "starts_too_many",
        "planner.starts",
        "0 (automatic) or 1..=256, got 1000",
    ),
    ("missing_nodes", "nodes", "missing field `nodes`"),
    (
        "missing_objectives",
        "objectives",
        "missing field `objectives`",
    ),
    (
        "name_too_long",
        "name",
        "must be 1 to 64 characters of [a-z0-9_-] (it names output directories), \
         got 300 characters",
    ),
    (
        "nodes_fraction",
        "nodes",
        "expected a whole number of LG points in 2..=400, got 50.5",
    ),
    (
        "nodes_negative",
        "nodes",
        "expected a whole number of LG points in 2..=400, got -5",
    ),
    (
        "nodes_too_few",
        "nodes",
        "expected a whole number of LG points in 2..=400, got 1",
    ),
    (
        "nodes_too_many",
        "nodes",
        "expected a whole number of LG points in 2..=400, got 401",
    ),
    (
        "nodes_wrong_type",
        "nodes",
        "expected a whole number of LG points in 2..=400, got the string \"50\"",
    ),
    (
        "noise_negative",
        "sim.noise_position_m",
        "a noise standard deviation must be in [0, 5] m, got -0.05",
    ),
    (
        "objective_bad_name",
        "objectives[1].name",
        "must be 1 to 64 characters of [a-z0-9_-]",
    ),
    (
        "obstacles_not_tables",
        "obstacles[0]",
        "must be a table with keys center, radii, p, rotation_deg, velocity, waypoints, got an array",
    ),
    (
        "radii_negative",
        "obstacles[0].radii",
        "semi-axes must be > 0",
    ),
    (
        "radii_one_value",
        "obstacles[0].radii",
        "expected 2 numbers (a along x, b along y), got 1",
    ),
    (
        "radii_three_values",
        "obstacles[0].radii",
        "expected 2 numbers (a along x, b along y), got 3",
    ),
    ("radii_zero", "obstacles[1].radii", "semi-axes must be > 0"),
    (
        "obstacle_p_odd",
        "obstacles[1].p",
        "exponent must be even and in 2..=12",
    ),
    (
        "obstacle_p_too_large",
        "obstacles[1].p",
        "exponent must be even and in 2..=12",
    ),
    (
        "obstacle_p_fraction",
        "obstacles[1].p",
        "expected a whole number p (even, 2..=12), got 4.5",
    ),
    (
        "obstacle_rotation_nan",
        "obstacles[1].rotation_deg",
        "must be finite and in -360..=360 degrees",
    ),
    (
        "obstacle_rotation_large",
        "obstacles[1].rotation_deg",
        "must be finite and in -360..=360 degrees, got 720",
    ),
    (
        "obstacle_velocity_and_waypoints",
        "obstacles[1].velocity",
        "give either velocity or waypoints, not both",
    ),
    (
        "obstacle_velocity_three_values",
        "obstacles[1].velocity",
        "expected 2 numbers (east, north), got 3",
    ),
    (
        "obstacle_waypoints_not_increasing",
        "obstacles[1].waypoints[1]",
        "times must increase strictly",
    ),
    (
        "obstacle_waypoint_two_values",
        "obstacles[1].waypoints[0]",
        "expected 3 numbers (t_s, x, y), got 2",
    ),
    (
        "obstacle_leaves_bounds",
        "obstacles[1]",
        "the moving obstacle's centre leaves the bounds",
    ),
    (
        "mass_scale_zero",
        "sim.mass_scale",
        "must be in [0.1, 10], got 0",
    ),
    (
        "thrust_noise_negative",
        "sim.noise_thrust_n",
        "a noise standard deviation must be in [0, 50] N, got -1",
    ),
    (
        "guidance_period_too_short",
        "guidance.replan_period_s",
        "must be a finite number from sim.dt_s = 0.01 s to 3600 s, got 0.001",
    ),
    (
        "guidance_budget_zero",
        "guidance.budget_s",
        "must be a finite number > 0 and <= 600 s, got 0",
    ),
    (
        "guidance_horizon_short",
        "guidance.horizon_s",
        "must be a finite number at least replan_period_s = 5 s",
    ),
    (
        "guidance_latency_too_long",
        "guidance.latency_s",
        "must be a finite number >= 0 s and less than replan_period_s = 2 s, got 2",
    ),
    (
        "guidance_unknown_key",
        "guidance.period_s",
        "unknown field `period_s`",
    ),
    ("sim_step_too_large", "sim.dt_s", "must be in [1e-4, 0.1] s"),
    ("start_outside_bounds", "start[0]", "outside bounds.x"),
    (
        "segments_wrong_type",
        "planner.segments",
        "expected a whole number of LG segments: 0 (automatic) or 1..=nodes/2, got the \
         string \"auto\"",
    ),
    (
        "start_short",
        "start",
        "expected 6 numbers (x, y, psi, u, v, r), got 5",
    ),
    (
        "start_too_long",
        "start",
        "expected 6 numbers (x, y, psi, u, v, r), got 7",
    ),
    ("syntax_error", ".", "invalid TOML"),
    (
        "thrust_lb_four_values",
        "bounds.thrust_lb",
        "expected 3 numbers (Tu, Tv, Tr), got 4",
    ),
    (
        "thrust_excludes_zero",
        "bounds.thrust_lb[0]",
        "must include zero",
    ),
    (
        "unknown_obstacle_key",
        "obstacles[1].color",
        "unknown field `color`",
    ),
    (
        "unknown_planner_key",
        "planner.margin",
        "unknown field `margin`",
    ),
    (
        "unknown_top_key",
        "descripton",
        "unknown field `descripton`",
    ),
    (
        "time_limit_too_long",
        "planner.time_limit_s",
        "must be > 0 s and at most 86400 s (one day), got 1000000",
    ),
    (
        "vehicle_too_stiff",
        "vehicle.Yvv",
        "damping too stiff for the simulation",
    ),
    ("vehicle_negative_mass", "vehicle.m", "mass must be > 0"),
    ("weight_negative", "objectives[1].w2", "weight must be >= 0"),
    ("weights_both_zero", "objectives[0]", "both zero"),
];

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn close(a: f64, b: f64) -> bool {
    relative_eq!(a, b, epsilon = 1e-12, max_relative = 1e-12)
}

fn assert_all_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w), "{what}[{i}] = {g}, want {w}");
    }
}

fn load(file: &Path) -> Scenario {
    Scenario::from_file(file).unwrap_or_else(|e| panic!("{} must be valid: {e}", file.display()))
}

#[test]
fn every_scenario_file_is_valid() {
    let files = toml_files("scenarios");
    assert!(files.len() >= 5, "expected paper + 4 more, got {files:?}");
    for file in &files {
        let sc = load(file);
        assert_eq!(
            sc.name,
            stem(file),
            "scenario name should match its file name"
        );
    }
}

#[test]
fn every_scenario_file_starts_with_a_comment_giving_purpose_and_units() {
    for file in toml_files("scenarios") {
        let text = std::fs::read_to_string(&file).expect("readable");
        let header: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
        assert!(header.len() >= 2, "{}: no header comment", file.display());
        assert!(
            header.iter().any(|l| l.contains("Units:")),
            "{}: header does not state the units",
            file.display()
        );
    }
}

#[test]
fn scenarios_are_solvable_setups() {
    for file in toml_files("scenarios") {
        let sc = load(&file);
        let name = stem(&file);
        let min_time = sc.objective("min-time").expect("a min-time objective");
        assert!(close(min_time.w1, 1.0) && close(min_time.w2, 0.0), "{name}");
        let joint = sc.objective("joint").expect("a joint objective");
        assert!(close(joint.w1, 1.0), "{name}");
        assert!(
            (2e-3..3.5e-3).contains(&joint.w2),
            "{name}: joint w2 {}",
            joint.w2
        );
        // start and goal well clear of every obstacle surface
        for (what, st) in [("start", sc.start), ("goal", sc.goal)] {
            for (k, e) in sc.obstacles.iter().enumerate() {
                let d = e.signed_distance_at(st[0], st[1], 0.0);
                assert!(d > 1.0, "{name}: {what} only {d:.3} m from obstacles[{k}]");
            }
        }
        match name.as_str() {
            "crossing" => assert!((60..=80).contains(&sc.nodes), "{name}: nodes {}", sc.nodes),
            "harbour" | "crossing_traffic" => assert_eq!(sc.nodes, 60, "{name}"),
            _ => assert_eq!(sc.nodes, 50, "{name}"),
        }
    }
}

#[test]
fn cluttered_has_ten_plus_mixed_obstacles_with_open_corridors() {
    let sc = load(&repo_path("scenarios/cluttered.toml"));
    let n_circles = sc.obstacles.iter().filter(|e| e.is_circle()).count();
    assert!(sc.obstacles.len() >= 10);
    assert!(n_circles >= 3 && sc.obstacles.len() - n_circles >= 3);
    // every pair apart by more than two safe clearances (sampled on the first boundary)
    let gap_needed = 2.0 * sc.safe_clearance_m();
    for (i, a) in sc.obstacles.iter().enumerate() {
        for (j, b) in sc.obstacles.iter().enumerate().skip(i + 1) {
            let gap = (0..720)
                .map(|k| {
                    let p = a
                        .shape()
                        .boundary_point(k as f64 * std::f64::consts::TAU / 720.0);
                    b.signed_distance_at(p[0], p[1], 0.0)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                gap > gap_needed,
                "obstacles[{i}] and [{j}] only {gap:.3} m apart"
            );
        }
    }
    assert!(!sc.blocking_obstacles().is_empty());
}

#[test]
fn narrow_has_a_single_gap_wide_enough_for_the_default_hull() {
    let sc = load(&repo_path("scenarios/narrow.toml"));
    let [lo, hi] = [&sc.obstacles[0], &sc.obstacles[1]];
    assert!(close(lo.center[0], hi.center[0]), "the two walls share x");
    let gap = (hi.center[1] - hi.radii[1]) - (lo.center[1] + lo.radii[1]);
    assert!((2.5 - 1e-9..3.0).contains(&gap), "gap {gap} m");
    assert!(
        gap > 2.0 * sc.safe_clearance_m() + 1.0,
        "gap {gap} m too narrow"
    );
    // the walls reach past both y bounds: no way around
    assert!(lo.center[1] - lo.radii[1] < sc.bounds.y[0]);
    assert!(hi.center[1] + hi.radii[1] > sc.bounds.y[1]);
    assert_eq!(sc.blocking_obstacles(), vec![1]);
}

#[test]
fn crossing_spans_sixty_metres_and_moving_start_moves() {
    let sc = load(&repo_path("scenarios/crossing.toml"));
    assert_all_close("bounds.x", &sc.bounds.x, &[0.0, 60.0]);
    assert_all_close("bounds.y", &sc.bounds.y, &[0.0, 60.0]);
    assert!(sc.straight_distance_m() > 70.0);
    let sc = load(&repo_path("scenarios/moving_start.toml"));
    assert!(close(sc.start[3], 0.4), "start surge {}", sc.start[3]);
    assert!(sc.start[3] > 0.0 && sc.goal[3].abs() < 1e-12);
}

#[test]
fn harbour_has_rotated_rectangles_that_block_the_line() {
    let sc = load(&repo_path("scenarios/harbour.toml"));
    assert!(sc.obstacles.iter().all(|e| e.p >= 4 && !e.is_moving()));
    assert!(
        sc.obstacles
            .iter()
            .filter(|e| e.rotation_deg != 0.0)
            .count()
            >= 2
    );
    assert!(
        sc.obstacles.iter().any(|e| e.p >= 8),
        "a pier close to a rectangle"
    );
    assert!(!sc.blocking_obstacles().is_empty());
}

#[test]
fn crossing_traffic_moves_two_vessels_across_the_line() {
    let sc = load(&repo_path("scenarios/crossing_traffic.toml"));
    assert_eq!(sc.obstacles.iter().filter(|e| e.is_moving()).count(), 2);
    // neither is on the line at the start; each is across it at some time of the horizon
    assert!(sc.blocking_obstacles().is_empty());
    let (p0, p1) = ([sc.start[0], sc.start[1]], [sc.goal[0], sc.goal[1]]);
    for (k, e) in sc.obstacles.iter().enumerate() {
        let across = (0..=1000)
            .map(|j| sc.planner.tf_bounds_s[1] * j as f64 / 1000.0)
            .any(|t| e.at(t).segment_enters(p0, p1));
        assert!(across, "obstacles[{k}] never crosses the line");
    }
}

#[test]
fn embedded_paper_toml_is_the_file() {
    let on_disk = std::fs::read_to_string(repo_path("scenarios/paper.toml")).expect("readable");
    assert_eq!(model::scenario::PAPER_TOML, on_disk);
    assert_eq!(Scenario::paper(), load(&repo_path("scenarios/paper.toml")));
}

#[test]
fn paper_scenario_matches_design_section_1() {
    use std::f64::consts::PI;
    let sc = Scenario::paper();
    assert_eq!(sc.name, "paper");
    assert_eq!(sc.nodes, 50);
    assert_all_close("start", &sc.start, &[0.0, 0.0, PI / 3.0, 0.0, 0.0, 0.0]);
    assert_all_close("goal", &sc.goal, &[25.0, 25.0, PI / 6.0, 0.0, 0.0, 0.0]);
    let b = &sc.bounds;
    assert_all_close("x", &b.x, &[0.0, 30.0]);
    assert_all_close("y", &b.y, &[0.0, 30.0]);
    assert_all_close("psi", &b.psi, &[-PI, PI]);
    assert_all_close("u", &b.u, &[-1.0, 1.0]);
    assert_all_close("v", &b.v, &[-1.0, 1.0]);
    assert_all_close("r", &b.r, &[-PI / 6.0, PI / 6.0]);
    assert_all_close("thrust_lb", &b.thrust_lb, &[-53.0; 3]);
    assert_all_close("thrust_ub", &b.thrust_ub, &[74.0; 3]);
    let v = &sc.vehicle;
    let table1 = [
        v.m, v.iz, v.x_udot, v.y_vdot, v.n_rdot, v.x_u, v.y_v, v.n_r, v.x_uu, v.y_vv, v.n_rr,
    ];
    let want = [
        185.0, 50.0, -30.0, -80.0, -30.0, -70.0, -100.0, -50.0, -100.0, -200.0, -100.0,
    ];
    assert_all_close("Table 1", &table1, &want);
    assert_eq!(
        *v,
        model::VehicleParams::default(),
        "file = Table 1 defaults"
    );
    assert_all_close(
        "m_u m_v m_r m_uv",
        &[v.m_u(), v.m_v(), v.m_r(), v.m_uv()],
        &[215.0, 265.0, 80.0, -50.0],
    );
    let obstacles: Vec<[f64; 3]> = sc
        .obstacles
        .iter()
        .map(|e| {
            assert!(e.is_circle());
            [e.center[0], e.center[1], e.radii[0]]
        })
        .collect();
    let table2 = [
        [10.0, 10.0, 2.0],
        [12.0, 15.0, 1.0],
        [17.0, 14.0, 1.0],
        [20.0, 20.0, 2.0],
    ];
    assert_eq!(obstacles.len(), table2.len());
    for (got, want) in obstacles.iter().zip(&table2) {
        assert_all_close("Table 2", got, want);
    }
    let names: Vec<&str> = sc.objectives.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["min-time", "joint"]);
    let joint = sc.objective("joint").expect("joint");
    assert!(close(joint.w1, 1.0) && close(joint.w2, 2.6853e-3));
}

#[test]
fn invalid_table_covers_exactly_the_invalid_directory() {
    let on_disk: Vec<String> = toml_files("scenarios/invalid")
        .iter()
        .map(|p| stem(p))
        .collect();
    let mut in_table: Vec<String> = INVALID.iter().map(|(f, _, _)| f.to_string()).collect();
    in_table.sort();
    assert_eq!(
        on_disk, in_table,
        "scenarios/invalid/ and the INVALID table differ"
    );
    assert!(on_disk.len() >= 15);
}

#[test]
fn invalid_files_fail_through_the_library() {
    for (name, field, fragment) in INVALID {
        let path = repo_path(&format!("scenarios/invalid/{name}.toml"));
        let err = match Scenario::from_file(&path) {
            Ok(_) => panic!("{name}.toml must be rejected"),
            Err(e) => e,
        };
        assert!(
            !matches!(err, ScenarioError::Io { .. }),
            "{name}: unexpected I/O error {err}"
        );
        assert_eq!(err.field(), Some(*field), "{name}: {err}");
        let reason = err.reason().unwrap_or_default();
        assert!(
            reason.contains(fragment),
            "{name}: reason {reason:?} lacks {fragment:?}"
        );
        assert!(
            err.to_string().contains(&*path.to_string_lossy()),
            "{name}: {err}"
        );
    }
}

#[test]
fn invalid_files_fail_through_the_binary() {
    for (name, field, fragment) in INVALID {
        let rel = format!("scenarios/invalid/{name}.toml");
        let (code, out, err) = outcome(&auv(&["check", &rel]));
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(&format!("error: {rel}: {field}: ")),
            "{name}: stderr does not name file and field:\n{err}"
        );
        assert!(err.contains(fragment), "{name}: {err}");
        assert!(
            out.is_empty(),
            "{name}: nothing on stdout for an invalid file:\n{out}"
        );
        assert_no_panic(&out, &err);
    }
}

#[test]
fn check_reports_every_file_and_goes_on_after_errors() {
    let mut args = vec!["check".to_string()];
    args.extend(
        INVALID
            .iter()
            .map(|(n, _, _)| format!("scenarios/invalid/{n}.toml")),
    );
    args.push("scenarios/paper.toml".into());
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, out, err) = outcome(&auv(&argv));
    assert_eq!(code, Some(2));
    for (name, _, _) in INVALID {
        assert!(
            err.contains(&format!("error: scenarios/invalid/{name}.toml: ")),
            "{name}"
        );
    }
    let n = INVALID.len();
    assert!(
        err.contains(&format!("{n} of {} scenario files are invalid", n + 1)),
        "{err}"
    );
    assert!(out.contains("scenarios/paper.toml: ok"), "{out}");
    assert_no_panic(&out, &err);
}

#[test]
fn check_accepts_all_valid_scenarios() {
    let files: Vec<String> = toml_files("scenarios")
        .iter()
        .map(|p| format!("scenarios/{}.toml", stem(p)))
        .collect();
    let mut argv = vec!["check"];
    argv.extend(files.iter().map(String::as_str));
    let (code, out, err) = outcome(&auv(&argv));
    assert_eq!(code, Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
    for f in &files {
        assert!(out.contains(&format!("{f}: ok")), "{f} missing:\n{out}");
    }
    assert!(
        out.contains("obstacles:       14 (7 circles, 7 ellipses)"),
        "{out}"
    );
    assert!(
        out.contains("blocked:         yes, by obstacles[1] at (20, 26.25)"),
        "{out}"
    );
}
