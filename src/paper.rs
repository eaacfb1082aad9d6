//! The paper's three scenarios, the numbers it publishes, and the IPOPT reference solutions.
//!
//! Sources, quoted in `paper.md`:
//!
//! - **paper**: *Trajectory Planning of Autonomous Underwater Vehicles Based on Gauss
//!   Pseudospectral Method*, §4 (text of scenarios 1-3; `shared/seed/` of the project):
//!   tf 73.002 s / 70.713 s / 199.305 s, computation 16.581 s / 24.763 s / 16.427 s (MATLAB
//!   SQP), mean Tu 14.291 N in scenario 3. For scenarios 1 and 2 the paper gives no mean Tu
//!   in its text (its Figure 3a shows it; the text says scenario 2's is 21.769 N higher than
//!   scenario 1's).
//! - **IPOPT**: `shared/reference/README.md`: an independent GPM transcription (N = 50,
//!   obstacles at the LG points only) solved with CasADi 3.8.2 + IPOPT 3.14.19 on a 2-core
//!   x86-64 machine, medians of 5 runs.

use std::fmt::Write as _;

use model::Formulation;
use planner::{GuessChoice, Plan};
use tracker::Mode;

use crate::pipeline::CaseResult;

/// What the paper publishes for one scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Published {
    /// Final (sailing) time, s.
    pub tf_s: f64,
    /// Whole computation time (MATLAB SQP), s.
    pub solve_time_s: f64,
    /// Mean surge thrust, N, where the text gives it.
    pub mean_tu_n: Option<f64>,
}

/// An IPOPT reference solution of the same problem (paper formulation, N = 50).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IpoptReference {
    /// Final time, s.
    pub tf_s: f64,
    /// IPOPT iterations.
    pub iterations: usize,
    /// Solve time, s (without CasADi's build time).
    pub solve_time_s: f64,
    /// Mean Tu over the nodes, N, where the reference gives it.
    pub mean_tu_n: Option<f64>,
    /// From which start.
    pub start: &'static str,
}

/// One of the paper's scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCase {
    /// Short id used in file names: `s1`, `s2`, `s3`.
    pub id: &'static str,
    /// Directory name: `s1-min-time-spline`, ...
    pub dir: &'static str,
    /// What it is, for people.
    pub label: &'static str,
    /// Objective name in the paper scenario.
    pub objective: &'static str,
    /// Initial guess.
    pub guess: GuessChoice,
    /// The paper's numbers.
    pub published: Published,
    /// IPOPT from a comparable start.
    pub ipopt: IpoptReference,
}

/// Best known optimum of the minimum-time problem (best of 136 IPOPT starts), s.
pub const BEST_KNOWN_MIN_TIME_TF_S: f64 = 53.039;

/// IPOPT on scenario 3 from the linear guess: tf, J, iterations, time, mean Tu over the
/// nodes (the solution the objective's weight was fitted to).
pub const IPOPT_JOINT_FROM_LINEAR: IpoptReference = IpoptReference {
    tf_s: 199.305,
    iterations: 22,
    solve_time_s: 0.28,
    mean_tu_n: Some(14.40),
    start: "linear guess (J = 337.903)",
};

/// The paper's three scenarios, in its order.
pub fn cases() -> Vec<PaperCase> {
    vec![
        PaperCase {
            id: "s1",
            dir: "s1-min-time-spline",
            label: "scenario 1: minimum time, cubic-spline guess",
            objective: "min-time",
            guess: GuessChoice::Spline,
            published: Published {
                tf_s: 73.002,
                solve_time_s: 16.581,
                mean_tu_n: None,
            },
            ipopt: IpoptReference {
                tf_s: 54.517,
                iterations: 79,
                solve_time_s: 1.13,
                mean_tu_n: None,
                start: "spline around obstacles inflated 0.6 m",
            },
        },
        PaperCase {
            id: "s2",
            dir: "s2-min-time-linear",
            label: "scenario 2: minimum time, linear guess",
            objective: "min-time",
            guess: GuessChoice::Linear,
            published: Published {
                tf_s: 70.713,
                solve_time_s: 24.763,
                mean_tu_n: None,
            },
            ipopt: IpoptReference {
                tf_s: 54.281,
                iterations: 91,
                solve_time_s: 1.25,
                mean_tu_n: None,
                start: "linear guess, tf0 = 70.71 s",
            },
        },
        PaperCase {
            id: "s3",
            dir: "s3-joint-spline",
            label: "scenario 3: joint time + energy, cubic-spline guess",
            objective: "joint",
            guess: GuessChoice::Spline,
            published: Published {
                tf_s: 199.305,
                solve_time_s: 16.427,
                mean_tu_n: Some(14.291),
            },
            ipopt: IpoptReference {
                tf_s: 199.83,
                iterations: 16,
                solve_time_s: 0.14,
                mean_tu_n: None,
                start: "spline guess (another local optimum)",
            },
        },
    ]
}

/// One paper case planned in one formulation.
#[derive(Debug, Clone)]
pub struct PaperRun {
    /// The case.
    pub case: PaperCase,
    /// The formulation it was planned in.
    pub formulation: Formulation,
    /// Its directory relative to the output directory (`paper/s1-min-time-spline`).
    pub dir: String,
    /// What came out.
    pub result: CaseResult,
}

/// Means over the LG points of Tu, Tv (N), Tr (N·m), u, v (m/s): the quantities of the
/// paper's Figure 3.
pub fn node_means(plan: &Plan) -> [f64; 5] {
    let s = &plan.solution;
    let n = s.node_u.len().max(1) as f64;
    let mut m = [0.0; 5];
    for (u, x) in s.node_u.iter().zip(&s.node_x) {
        m[0] += u[0];
        m[1] += u[1];
        m[2] += u[2];
        m[3] += x[3];
        m[4] += x[4];
    }
    m.map(|v| v / n)
}

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map(|v| format!("{v:.decimals$}"))
        .unwrap_or_else(|| "—".into())
}

/// Four decimals, without a `-0.0000` for a value that rounds to zero.
fn fmt_m(v: Option<f64>) -> String {
    v.map(|v| if v.abs() < 5e-5 { 0.0 } else { v })
        .map(|v| format!("{v:.4}"))
        .unwrap_or_else(|| "—".into())
}

/// The text of `paper.md`: our numbers beside the paper's and IPOPT's, the certifier's
/// findings, the tracking results and the figures (`figures`: paths relative to the output
/// directory, with a caption each).
pub fn markdown(runs: &[PaperRun], figures: &[(String, String)], command: &str) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "# The paper's scenarios, reproduced\n");
    let _ = writeln!(
        w,
        "Written by `{command}` (auv {}) on the built-in paper scenario (`scenarios/paper.toml`: \
         30 m × 30 m, four circles, start (0, 0, 60°) and goal (25, 25, 30°) at rest, N = 50 \
         Legendre-Gauss points). Every case is planned twice: in the paper's formulation (point \
         vehicle, obstacle constraints at the nodes only) and in our default safe formulation \
         (hull circumradius + margin kept clear on the whole continuous path). Solve times are \
         wall-clock times of this run on this machine. Means are over the LG points; with more \
         than one segment these lie more evenly in time than the single-interval points of the \
         paper and the reference, so a thrust that is largest near the ends has a larger mean.\n",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(w, "Sources of the comparison numbers:\n");
    let _ = writeln!(
        w,
        "- **paper**: *Trajectory Planning of Autonomous Underwater Vehicles Based on Gauss \
         Pseudospectral Method*, §4, text of scenarios 1-3 (MATLAB SQP): tf and the \
         \"whole simulation calculation\" time; mean Tu only for scenario 3 (14.291 N; for \
         scenarios 1 and 2 the text says only that scenario 2's mean Tu is 21.769 N higher than \
         scenario 1's)."
    );
    let _ = writeln!(
        w,
        "- **IPOPT**: `shared/reference/README.md`: an independent GPM transcription of the same \
         problem (paper formulation, N = 50) solved with CasADi 3.8.2 + IPOPT 3.14.19 on a 2-core \
         x86-64 machine, medians of 5 runs. Best known minimum-time optimum: tf = {BEST_KNOWN_MIN_TIME_TF_S} s \
         (best of 136 starts). Scenario 3 from the linear guess: tf = {} s, J = 337.903, mean Tu \
         over the nodes {} N, {} iterations, {} s.\n",
        IPOPT_JOINT_FROM_LINEAR.tf_s,
        opt(IPOPT_JOINT_FROM_LINEAR.mean_tu_n, 2),
        IPOPT_JOINT_FROM_LINEAR.iterations,
        IPOPT_JOINT_FROM_LINEAR.solve_time_s
    );
    let _ = writeln!(w, "## Plans\n");
    let _ = writeln!(
        w,
        "| case | formulation | segments | status | iterations | solve time (s) | tf (s) | J \
         | mean Tu (N) | paper tf (s) | paper time (s) | paper mean Tu (N) | IPOPT tf (s) | IPOPT iterations \
         | IPOPT time (s) | IPOPT start |"
    );
    let _ = writeln!(
        w,
        "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for r in runs {
        let p = &r.result.plan;
        let (c, pb, ip) = (&r.case, &r.case.published, &r.case.ipopt);
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.3} | {:.2} | {} | {} | {} | {} | {} | {} | {} |",
            c.label,
            r.formulation.as_str(),
            p.segments,
            p.status.as_str(),
            p.iterations,
            p.solve_time_s,
            p.tf_s,
            p.cost,
            p.mean_tu_n,
            pb.tf_s,
            pb.solve_time_s,
            opt(pb.mean_tu_n, 3),
            ip.tf_s,
            ip.iterations,
            ip.solve_time_s,
            ip.start
        );
    }
    let _ = writeln!(
        w,
        "\nThe paper's formulation is the one the paper and IPOPT solve; the safe one keeps the \
         hull clear and so ends at a slightly longer tf. A status other than `converged` or \
         `acceptable` means the numbers of that row are not an optimum."
    );
    for f in [Formulation::Paper, Formulation::Safe] {
        let get = |id: &str| {
            runs.iter()
                .find(|r| r.formulation == f && r.case.id == id)
                .map(|r| &r.result.plan)
        };
        let (Some(p1), Some(p2)) = (get("s1"), get("s2")) else {
            continue;
        };
        let (s1, s2) = (p1.solve_time_s, p2.solve_time_s);
        if p1.status.is_success() && p2.status.is_success() {
            let _ = writeln!(
                w,
                "\nSpline vs linear guess, {} formulation: {s1:.2} s vs {s2:.2} s, the spline guess \
                 is {} (the paper: 16.581 s vs 24.763 s, \"49.35 %\" faster). Mean Tu, scenario 2 \
                 minus scenario 1: {:+.3} N (the paper: +21.769 N).",
                f.as_str(),
                if s1 < s2 {
                    format!("{:.1} % faster", 100.0 * (s2 - s1) / s1)
                } else {
                    format!("{:.1} % slower", 100.0 * (s1 - s2) / s2)
                },
                p2.mean_tu_n - p1.mean_tu_n
            );
        } else {
            let _ = writeln!(
                w,
                "\nSpline vs linear guess, {} formulation: not comparable, scenario 1 ended \
                 `{}` after {s1:.2} s and scenario 2 `{}` after {s2:.2} s.",
                f.as_str(),
                p1.status.as_str(),
                p2.status.as_str()
            );
        }
    }
    let _ = writeln!(w, "\n### Means over the nodes (the paper's Figure 3)\n");
    let _ = writeln!(
        w,
        "| case | formulation | Tu (N) | Tv (N) | Tr (N·m) | u (m/s) | v (m/s) |"
    );
    let _ = writeln!(w, "|---|---|---:|---:|---:|---:|---:|");
    for r in runs {
        let m = node_means(&r.result.plan);
        let _ = writeln!(
            w,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.4} | {:.4} |",
            r.case.label,
            r.formulation.as_str(),
            m[0],
            m[1],
            m[2],
            m[3],
            m[4]
        );
    }
    let _ = writeln!(w, "\n## Certification of the continuous path\n");
    let _ = writeln!(
        w,
        "Clearances from the planner (distance to the obstacles at the nodes and over the state \
         polynomial, minus the radius the formulation reserves: 0 for the paper's point vehicle), \
         and from the sim crate's certifier on the continuous planned path ({} samples or more): \
         with the scenario's hull (a {} m × {} m capsule) and for the path itself (a point). A \
         negative path clearance means the plan cuts into an obstacle between the nodes, where \
         the paper's formulation does not look.\n",
        crate::pipeline::REFERENCE_MIN_SAMPLES,
        model::Scenario::paper().hull.length_m,
        model::Scenario::paper().hull.width_m
    );
    let _ = writeln!(
        w,
        "| case | formulation | planner: nodes (m) | planner: path (m) | certifier: hull contact \
         | first contact | min hull clearance (m) | path cuts an obstacle | min path clearance (m) |"
    );
    let _ = writeln!(w, "|---|---|---:|---:|---|---|---:|---|---:|");
    for r in runs {
        let p = &r.result.plan;
        let c = &r.result.certification;
        let contact = c
            .hull
            .first_contact
            .map(|e| format!("obstacle {} at {:.2} s", e.obstacle, e.time_s))
            .unwrap_or_else(|| "—".into());
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.case.label,
            r.formulation.as_str(),
            fmt_m(Some(p.min_clearance_nodes_m).filter(|v| v.is_finite())),
            fmt_m(Some(p.min_clearance_path_m).filter(|v| v.is_finite())),
            if c.hull_clear() { "no" } else { "**yes**" },
            contact,
            fmt_m(c.hull_min_clearance_m()),
            if c.path_cuts_obstacle() {
                "**yes**"
            } else {
                "no"
            },
            fmt_m(c.point_min_clearance_m()),
        );
    }
    let _ = writeln!(w, "\n## Tracking in the simulation\n");
    let _ = writeln!(
        w,
        "Each converged plan is flown by the simulated AUV (rapier2d with the model's \
         hydrodynamics), open loop (planned thrust only) and with the PD corrector; errors at the \
         plan's final time. The open-loop error of a minimum-time plan (bang-bang thrust) is \
         reported, not expected to be small.\n"
    );
    let _ = writeln!(
        w,
        "| case | formulation | tracker | terminal position error (m) | terminal heading error (rad) \
         | rms cross-track (m) | max cross-track (m) | min hull clearance (m) | collisions \
         | energy used (N²·s) | energy planned (N²·s) |"
    );
    let _ = writeln!(w, "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in runs {
        for mode in Mode::ALL {
            match r.result.track(mode) {
                Some(t) => {
                    let m = &t.metrics;
                    let _ = writeln!(
                        w,
                        "| {} | {} | {mode} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {:.0} | {:.0} |",
                        r.case.label,
                        r.formulation.as_str(),
                        m.terminal().pos_err_m,
                        m.terminal().heading_err_rad,
                        m.rms_cross_track_m,
                        m.max_cross_track_m,
                        fmt_m(m.min_clearance_overall_m()),
                        m.n_collisions(),
                        m.energy_used,
                        m.energy_planned
                    );
                }
                None => {
                    let _ = writeln!(
                        w,
                        "| {} | {} | {mode} | not tracked: the plan did not converge | | | | | | | |",
                        r.case.label,
                        r.formulation.as_str()
                    );
                }
            }
        }
    }
    let _ = writeln!(w, "\n## Files\n");
    let _ = writeln!(
        w,
        "- `summary.csv`: one row per case × formulation × tracker mode (the columns of `auv run`)."
    );
    let _ = writeln!(
        w,
        "- `certificates.csv`: the certifier's findings per plan."
    );
    for r in runs {
        let _ = writeln!(
            w,
            "- `{}/`: {} ({} formulation): plan.csv, plan_dense.csv, track_open-loop.csv, \
             track_pd.csv, trajectory, thrust and velocity figures.",
            r.dir,
            r.case.label,
            r.formulation.as_str()
        );
    }
    if !figures.is_empty() {
        let _ = writeln!(w, "\n## Figures\n");
        for (path, caption) in figures {
            let _ = writeln!(w, "![{caption}]({path})\n");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_exist_in_the_built_in_scenario() {
        let sc = model::Scenario::paper();
        let cs = cases();
        assert_eq!(cs.len(), 3);
        for c in &cs {
            assert!(sc.objective(c.objective).is_some(), "{}", c.objective);
            assert!(c.dir.starts_with(c.id));
        }
        // the paper's claim: spline is 49.35 % faster than linear, (24.763 − 16.581)/16.581
        let speedup = (cs[1].published.solve_time_s - cs[0].published.solve_time_s)
            / cs[0].published.solve_time_s;
        assert!((speedup - 0.4935).abs() < 5e-4, "{speedup}");
    }
}

#[cfg(test)]
mod markdown_tests {
    use super::*;

    #[test]
    fn the_report_puts_our_numbers_beside_the_papers_and_flags_contact() {
        let case = crate::pipeline::tests::small_case();
        let runs: Vec<PaperRun> = cases()
            .into_iter()
            .map(|c| PaperRun {
                dir: format!("paper/{}", c.dir),
                case: c,
                formulation: Formulation::Paper,
                result: case.clone(),
            })
            .collect();
        let figs = vec![("figures/x.png".to_string(), "a caption".to_string())];
        let md = markdown(&runs, &figs, "auv paper");
        let p = &case.plan;
        for needle in [
            format!("{:.3}", p.tf_s),
            format!("{:.2}", p.mean_tu_n),
            format!("{:.2}", p.solve_time_s),
            "73.002".into(),
            "24.763".into(),
            "14.291".into(),
            "54.517".into(),
            "199.83".into(),
            "![a caption](figures/x.png)".into(),
            "paper/s2-min-time-linear/".into(),
            format!("{:.4}", case.tracks[1].metrics.terminal().pos_err_m),
        ] {
            assert!(md.contains(&needle), "paper.md lacks {needle:?}:\n{md}");
        }
        // every run's contact and cut are flagged: 3 runs × (hull contact, path cut)
        let cert = md
            .split("## Certification")
            .nth(1)
            .and_then(|s| s.split("## Tracking").next())
            .expect("certification section");
        assert_eq!(cert.matches("**yes**").count(), 6, "{cert}");
        // three identical runs: the speed comparison is 0 % either way
        assert!(
            md.contains("0.0 % slower") || md.contains("not comparable"),
            "{md}"
        );
    }
}
