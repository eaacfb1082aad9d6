//! `auv check`: validate scenario files and print a short summary of each.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use model::{Formulation, Scenario};

use crate::exit::{self, Status};

/// Arguments of `auv check`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Validate scenario files and print a short summary of each",
    long_about = "Validate scenario files without planning anything.\n\n\
        Each file is read, parsed and checked (unknown or missing keys, array lengths, finite \
        numbers, bounds, obstacles, objectives, start and goal clear of obstacles). For every \
        valid file a short summary is printed on stdout: area, obstacles, objectives with \
        their weights, nodes, mesh, solver, the straight start-goal distance and which obstacles block the \
        straight line. Every invalid file is reported on stderr as\n\n    \
        error: <file>: <field>: <reason>\n\n\
        and checking goes on with the next file.",
    after_help = "Exit status: 0 all files valid, 2 at least one file invalid or unreadable, \
        1 internal failure.\n\n\
        Example:\n    auv check scenarios/*.toml"
)]
pub struct Args {
    /// Scenario files to check (TOML; see docs/SCENARIOS.md for the format).
    #[arg(required = true, value_name = "SCENARIO.toml")]
    pub files: Vec<PathBuf>,

    /// Print only the errors, no summaries.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `auv check`.
///
/// # Errors
/// Only for internal failures (stdout cannot be written); invalid files are reported on
/// stderr and give `Ok(Status::InvalidInput)`.
pub fn run(args: &Args) -> anyhow::Result<Status> {
    let stdout = io::stdout();
    let mut out = stdout.lock();
    let mut n_invalid = 0usize;
    let mut n_printed = 0usize;
    for file in &args.files {
        match Scenario::from_file(file) {
            Ok(sc) => {
                if !args.quiet {
                    if n_printed > 0 {
                        writeln!(out).context("writing to stdout")?;
                    }
                    write_summary(&mut out, file, &sc).context("writing to stdout")?;
                    n_printed += 1;
                }
            }
            Err(e) => {
                n_invalid += 1;
                exit::print_error(e);
            }
        }
    }
    out.flush().context("writing to stdout")?;
    if n_invalid == 0 {
        Ok(Status::Success)
    } else {
        if args.files.len() > 1 {
            exit::print_error(format_args!(
                "{n_invalid} of {} scenario files are invalid",
                args.files.len()
            ));
        }
        Ok(Status::InvalidInput)
    }
}

/// Writes the summary of one valid scenario.
///
/// # Errors
/// Only those of `out`.
pub fn write_summary(out: &mut impl Write, file: &Path, sc: &Scenario) -> io::Result<()> {
    fn row(out: &mut impl Write, label: &str, value: impl std::fmt::Display) -> io::Result<()> {
        writeln!(out, "  {:<17}{value}", format!("{label}:"))
    }
    let b = &sc.bounds;
    writeln!(out, "{}: ok", file.display())?;
    row(out, "name", &sc.name)?;
    if let Some(d) = &sc.description {
        row(out, "description", d)?;
    }
    row(
        out,
        "area",
        format_args!(
            "{} m x {} m (x {} .. {} m, y {} .. {} m)",
            b.x[1] - b.x[0],
            b.y[1] - b.y[0],
            b.x[0],
            b.x[1],
            b.y[0],
            b.y[1]
        ),
    )?;
    row(
        out,
        "obstacles",
        format_args!("{} ({})", sc.obstacles.len(), obstacle_kinds(sc)),
    )?;
    // every obstacle that is more than a still, axis-aligned ellipse, one line each
    for (k, e) in sc.obstacles.iter().enumerate() {
        if !is_plain(e) {
            row(out, &format!("  [{k}]"), e.describe())?;
        }
    }
    let objectives: Vec<String> = sc
        .objectives
        .iter()
        .map(|o| format!("{} (w1 = {}, w2 = {})", o.name, o.w1, o.w2))
        .collect();
    row(out, "objectives", objectives.join(", "))?;
    row(
        out,
        "nodes",
        format_args!(
            "{} (initial guess {}, formulation {})",
            sc.nodes,
            sc.initial_guess.as_str(),
            sc.planner.formulation.as_str()
        ),
    )?;
    // a checked scenario's segments are in 1..=nodes/2
    let mut mesh = match planner::gpm::Mesh::for_nodes(sc.nodes, sc.planner.segments) {
        Ok(m) => m.describe(),
        Err(e) => e.to_string(),
    };
    if sc.planner.mesh == model::MeshKind::Adaptive {
        mesh += &format!(", refined to an ODE error of {:e}", sc.planner.mesh_tol);
    }
    row(out, "mesh", mesh)?;
    let p = &sc.planner;
    row(
        out,
        "solver",
        format_args!(
            "{} (max_iter {}, time limit {} s, tol {:e})",
            p.solver.as_str(),
            p.max_iter,
            p.time_limit_s,
            p.tol
        ),
    )?;
    let starts = match p.starts {
        0 => format!(
            "automatic ({}: own guess, spline, linear, routes of further homotopy classes)",
            planner::multistart::AUTO_STARTS
        ),
        1 => "1 (the single plan from initial_guess)".to_string(),
        k => format!("{k} (own guess, spline, linear, routes of further homotopy classes)"),
    };
    row(out, "starts", starts)?;
    row(
        out,
        "straight line",
        format_args!(
            "{:.2} m from ({}, {}) to ({}, {})",
            sc.straight_distance_m(),
            sc.start[0],
            sc.start[1],
            sc.goal[0],
            sc.goal[1]
        ),
    )?;
    let blocking = sc.blocking_obstacles();
    if blocking.is_empty() {
        row(out, "blocked", "no")?;
    } else {
        row(
            out,
            "blocked",
            format_args!("yes, by {}", obstacle_list(sc, &blocking)),
        )?;
    }
    let crossings = line_crossings(sc);
    if !crossings.is_empty() {
        row(out, "moving across", crossings.join(", "))?;
    }
    match sc.planner.formulation {
        Formulation::Safe => {
            let clear = sc.safe_clearance_m();
            row(
                out,
                "safe clearance",
                format_args!(
                    "{clear:.2} m (hull circumradius {:.2} m + planner.margin_m {:.2} m)",
                    sc.hull.circumradius_m(),
                    sc.planner.margin_m
                ),
            )?;
            let near = blocked_with_clearance(sc, clear);
            if near.is_empty() {
                row(out, "line too close", "no")?;
            } else {
                row(
                    out,
                    "line too close",
                    format_args!("yes, to {}", obstacle_list(sc, &near)),
                )?;
            }
        }
        Formulation::Paper => row(
            out,
            "safe clearance",
            "none (formulation paper: point vehicle, obstacles at the nodes only)",
        )?,
    }
    row(out, "sea", sea_line(sc))?;
    row(out, "replanning", replanning_line(sc))?;
    Ok(())
}

/// True for an obstacle that is a still, axis-aligned ellipse (or a circle).
fn is_plain(e: &model::Obstacle) -> bool {
    e.p == 2 && !e.is_moving() && (e.rotation_deg == 0.0 || e.is_circle())
}

/// The obstacles by kind: circles and ellipses, then the P-criterion, rotated and moving
/// ones when there are any.
fn obstacle_kinds(sc: &Scenario) -> String {
    let count = |f: &dyn Fn(&model::Obstacle) -> bool| sc.obstacles.iter().filter(|e| f(e)).count();
    let n_circles = count(&|e| e.is_circle());
    let n_super = count(&|e| e.p > 2);
    let mut kinds = format!(
        "{} circles, {} ellipses",
        n_circles,
        sc.obstacles.len() - n_circles - n_super
    );
    for (n, what) in [
        (n_super, "P-criterion p > 2"),
        (
            count(&|e| e.rotation_deg != 0.0 && !e.is_circle()),
            "rotated",
        ),
        (count(&|e| e.is_moving()), "moving"),
    ] {
        if n > 0 {
            kinds.push_str(&format!(", {n} {what}"));
        }
    }
    kinds
}

/// What the simulation adds to the planner's world: current, model mismatch, noise.
fn sea_line(sc: &Scenario) -> String {
    let s = &sc.sim;
    let mut parts = Vec::new();
    let c = &sc.current;
    let mut field = Vec::new();
    let [ue, un] = c.uniform_mps;
    if ue != 0.0 || un != 0.0 {
        field.push(format!("uniform ({ue}, {un}) m/s"));
    }
    if let Some(sh) = &c.shear {
        field.push(format!(
            "a shear layer of {} m width, ({}, {}) m/s on its left",
            sh.width_m, sh.speed_mps[0], sh.speed_mps[1]
        ));
    }
    if let Some(v) = &c.vortex {
        field.push(format!(
            "a vortex at ({}, {}) m, {} m/s peak at {} m",
            v.center_m[0], v.center_m[1], v.peak_speed_mps, v.core_radius_m
        ));
    }
    // the water the planner plans in, and what it does not know
    let mut water = None;
    if !field.is_empty() {
        let f = format!("[current] {}", field.join(" + "));
        if c.known_to_planner {
            let rest = match c.boundary_velocities {
                model::BoundaryVelocities::Ground => "over ground",
                model::BoundaryVelocities::Water => "relative to the water",
            };
            water = Some(format!(
                "{f}, known to the planner (start and goal velocities {rest})"
            ));
        } else {
            parts.push(f);
        }
    }
    let [e, n] = s.current_mps;
    if e != 0.0 || n != 0.0 {
        parts.push(format!("current ({e}, {n}) m/s"));
    }
    if (s.hydro_scale - 1.0).abs() > f64::EPSILON {
        parts.push(format!("drag x {}", s.hydro_scale));
    }
    if (s.mass_scale - 1.0).abs() > f64::EPSILON {
        parts.push(format!("mass x {}", s.mass_scale));
    }
    if s.noise_thrust_n > 0.0 {
        parts.push(format!("thrust noise {} N", s.noise_thrust_n));
    }
    if !s.noise_is_zero() {
        parts.push(format!("sensor noise (seed {})", s.noise_seed));
    }
    match (water, parts.is_empty()) {
        (None, true) => "still water, the planner's vehicle, exact thrust and state".into(),
        (Some(w), true) => w,
        (None, false) => format!("{} (the planner knows none of it)", parts.join(", ")),
        (Some(w), false) => format!("{w}; {} (the planner knows none of it)", parts.join(", ")),
    }
}

/// The replanning loop's settings (`auv run --tracker replan`).
fn replanning_line(sc: &Scenario) -> String {
    let g = &sc.guidance;
    let horizon = g
        .horizon_s
        .map_or("to the goal".to_string(), |h| format!("over {h} s windows"));
    format!(
        "every {} s {horizon}, {} LG points, {}, budget {} s, margin {} m (auv run --tracker \
         replan)",
        g.replan_period_s, g.nodes, g.solver, g.budget_s, g.margin_m
    )
}

/// Indices of the obstacles that the straight start-goal segment passes closer than
/// `clearance_m` to (the obstacle inflated by the clearance is entered).
fn blocked_with_clearance(sc: &Scenario, clearance_m: f64) -> Vec<usize> {
    let p0 = [sc.start[0], sc.start[1]];
    let p1 = [sc.goal[0], sc.goal[1]];
    sc.obstacles
        .iter()
        .enumerate()
        .filter(|(_, e)| e.shape().inflated(clearance_m).segment_enters(p0, p1))
        .map(|(i, _)| i)
        .collect()
}

/// The moving obstacles that lie across the straight start-goal segment at some time of the
/// horizon (0 to `planner.tf_bounds_s` upper, sampled every 0.25 s), with the first and last
/// such times.
fn line_crossings(sc: &Scenario) -> Vec<String> {
    let p0 = [sc.start[0], sc.start[1]];
    let p1 = [sc.goal[0], sc.goal[1]];
    let horizon = sc.planner.tf_bounds_s[1];
    let steps = (horizon / 0.25).ceil().min(1e6) as usize;
    sc.obstacles
        .iter()
        .enumerate()
        .filter(|(_, e)| e.is_moving())
        .filter_map(|(k, e)| {
            let on: Vec<f64> = (0..=steps)
                .map(|j| horizon * j as f64 / steps.max(1) as f64)
                .filter(|&t| e.at(t).segment_enters(p0, p1))
                .collect();
            let (first, last) = (on.first()?, on.last()?);
            Some(format!(
                "obstacles[{k}] across the line at t = {first:.1} .. {last:.1} s"
            ))
        })
        .collect()
}

fn obstacle_list(sc: &Scenario, idx: &[usize]) -> String {
    idx.iter()
        .map(|&i| {
            let e = &sc.obstacles[i];
            format!("obstacles[{i}] at ({}, {})", e.center[0], e.center[1])
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(sc: &Scenario) -> String {
        let mut buf = Vec::new();
        write_summary(&mut buf, Path::new("paper.toml"), sc).expect("invariant: Vec write");
        String::from_utf8(buf).expect("invariant: summary is UTF-8")
    }

    #[test]
    fn paper_summary() {
        let s = summary(&Scenario::paper());
        assert!(s.starts_with("paper.toml: ok\n"), "{s}");
        assert!(
            s.contains("area:            30 m x 30 m (x 0 .. 30 m, y 0 .. 30 m)"),
            "{s}"
        );
        assert!(
            s.contains("obstacles:       4 (4 circles, 0 ellipses)"),
            "{s}"
        );
        assert!(
            s.contains("min-time (w1 = 1, w2 = 0), joint (w1 = 1, w2 = 0.0026853)"),
            "{s}"
        );
        assert!(
            s.contains("nodes:           50 (initial guess spline, formulation safe)"),
            "{s}"
        );
        assert!(
            s.contains("straight line:   35.36 m from (0, 0) to (25, 25)"),
            "{s}"
        );
        // (10, 10) and (20, 20) lie on the diagonal
        assert!(
            s.contains(
                "blocked:         yes, by obstacles[0] at (10, 10), obstacles[3] at (20, 20)"
            ),
            "{s}"
        );
        assert!(s.contains("safe clearance:  0.55 m"), "{s}");
        assert!(s.contains("sea:             still water"), "{s}");
        assert!(
            s.contains("replanning:      every 2 s to the goal, 30 LG points, ipm"),
            "{s}"
        );
        assert!(s.contains("line too close:  yes, to obstacles[0]"), "{s}");
        assert!(
            s.contains("mesh:            5 segments of 10 LG points\n"),
            "{s}"
        );
        assert!(
            s.contains("solver:          ipm (max_iter 300, time limit 20 s, tol 1e-7)\n"),
            "{s}"
        );
        assert!(
            s.contains("starts:          automatic (8: own guess"),
            "{s}"
        );
        let mut sqp = Scenario::paper();
        sqp.planner.solver = model::SolverKind::Sqp;
        sqp.planner.starts = 1;
        let s = summary(&sqp);
        assert!(s.contains("solver:          sqp (max_iter 300"), "{s}");
        assert!(s.contains("starts:          1 (the single plan"), "{s}");
    }

    #[test]
    fn a_prime_node_count_gets_segments_of_unequal_size() {
        let mut sc = Scenario::paper();
        sc.nodes = 73;
        let s = summary(&sc);
        assert!(
            s.contains("mesh:            7 segments: 3 of 11 and 4 of 10 LG points\n"),
            "{s}"
        );
        sc.nodes = 20;
        assert!(summary(&sc).contains("mesh:            2 segments of 10 LG points\n"));
        // a small single segment is no warning
        sc.nodes = 15;
        assert!(summary(&sc).contains("mesh:            1 segment of 15 LG points\n"));
    }

    #[test]
    fn clear_line_and_paper_formulation() {
        let mut sc = Scenario::paper();
        sc.obstacles.clear();
        sc.planner.formulation = Formulation::Paper;
        let s = summary(&sc);
        assert!(
            s.contains("obstacles:       0 (0 circles, 0 ellipses)"),
            "{s}"
        );
        assert!(s.contains("blocked:         no"), "{s}");
        assert!(s.contains("safe clearance:  none"), "{s}");
    }

    #[test]
    fn shapes_and_motion_are_described() {
        let mut sc = Scenario::paper();
        sc.planner.tf_bounds_s = [1.0, 100.0];
        sc.obstacles = vec![
            model::Obstacle::superellipse([5.0, 20.0], [2.0, 1.0], 6, 30.0),
            // crosses the diagonal (y = x) at (12, 12) at t = 10 s, moving north at 0.5 m/s
            model::Obstacle::circle([12.0, 7.0], 1.0).moving([0.0, 0.5]),
        ];
        let s = summary(&sc);
        assert!(
            s.contains(
                "obstacles:       2 (1 circles, 0 ellipses, 1 P-criterion p > 2, 1 rotated, \
                 1 moving)"
            ),
            "{s}"
        );
        assert!(
            s.contains(
                "[0]:           superellipse p=6 at (5, 20) m, semi-axes 2 x 1 m, rotated 30 deg"
            ),
            "{s}"
        );
        assert!(s.contains("[1]:           circle at (12, 7) m"), "{s}");
        let mut known = sc.clone();
        known.current.uniform_mps = [0.0, 0.15];
        known.sim.current_mps = [0.1, 0.0];
        assert!(
            summary(&known).contains(
                "sea:             [current] uniform (0, 0.15) m/s, known to the planner (start \
                 and goal velocities over ground); current (0.1, 0) m/s (the planner knows none \
                 of it)"
            ),
            "{}",
            summary(&known)
        );
        // on the line while its centre is within 1 m of (12, 12): t = 8 .. 12 s (a sample
        // every 0.25 s; the line is oblique, so a little less)
        let line = s
            .lines()
            .find(|l| l.contains("moving across:"))
            .unwrap_or_else(|| panic!("{s}"));
        assert!(
            line.contains("obstacles[1] across the line at t = "),
            "{line}"
        );
        let times: Vec<f64> = line
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .filter_map(|w| w.parse().ok())
            .collect();
        let (t0, t1) = (times[times.len() - 2], times[times.len() - 1]);
        assert!(
            (7.0..=8.5).contains(&t0) && (11.5..=13.0).contains(&t1),
            "{line}"
        );
    }

    #[test]
    fn clearance_catches_a_near_miss() {
        let mut sc = Scenario::paper();
        // a circle that the diagonal misses by 0.3 m: not blocked, but inside the clearance
        let off = (1.0 + 0.3) / std::f64::consts::SQRT_2;
        sc.obstacles = vec![model::Obstacle::circle([12.0 + off, 12.0 - off], 1.0)];
        assert!(sc.blocking_obstacles().is_empty());
        assert_eq!(blocked_with_clearance(&sc, sc.safe_clearance_m()), vec![0]);
        let s = summary(&sc);
        assert!(s.contains("blocked:         no"), "{s}");
        assert!(
            s.contains("line too close:  yes, to obstacles[0] at"),
            "{s}"
        );
    }
}
