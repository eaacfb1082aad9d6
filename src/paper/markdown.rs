//! `paper.md`: our plans beside the paper's numbers and the IPOPT reference, the certifier's
//! findings, the tracking results and the figures. Every number in it comes from the run or
//! from [`super::published`] and [`super::cases`]; a section per function.

use std::fmt::Write as _;

use model::{Formulation, Scenario};
use planner::Plan;
use tracker::Mode;

use super::published::{
    BEST_KNOWN_MIN_TIME, IPOPT_JOINT_FROM_LINEAR, IPOPT_SETUP, PAPER, PAPER_CLAIMS,
};
use super::{PaperRun, PortfolioRun, cases, node_means};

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

/// A count in words where it is small (`four`), else in digits.
fn count_words(n: usize) -> String {
    const WORDS: [&str; 11] = [
        "no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
    ];
    WORDS
        .get(n)
        .map_or_else(|| n.to_string(), |w| w.to_string())
}

/// `30 m × 30 m, four circles, start (0, 0, 60°) and goal (25, 25, 30°) at rest, N = 50`.
fn scenario_line(sc: &Scenario) -> String {
    let circles = sc.obstacles.iter().all(|o| o.is_circle());
    let pose = |s: &[f64; 6]| format!("({}, {}, {:.0}°)", s[0], s[1], s[2].to_degrees());
    let at_rest = [&sc.start, &sc.goal]
        .iter()
        .all(|s| s[3..].iter().all(|v| v.abs() <= 0.0));
    format!(
        "{} m × {} m, {} {}{}, start {} and goal {}{}, N = {}",
        sc.bounds.x[1] - sc.bounds.x[0],
        sc.bounds.y[1] - sc.bounds.y[0],
        count_words(sc.obstacles.len()),
        if circles { "circle" } else { "obstacle" },
        if sc.obstacles.len() == 1 { "" } else { "s" },
        pose(&sc.start),
        pose(&sc.goal),
        if at_rest { " at rest" } else { "" },
        sc.nodes
    )
}

/// The title and what was run.
fn intro(command: &str) -> String {
    let mut w = String::new();
    let _ = writeln!(w, "# The paper's scenarios, reproduced\n");
    let _ = writeln!(
        w,
        "Written by `{command}` (auv {}) on the built-in paper scenario (`scenarios/paper.toml`: \
         {} Legendre-Gauss points). Every case is planned twice: in the paper's formulation \
         (point vehicle, obstacle constraints at the nodes only) and in our default safe \
         formulation (hull circumradius + margin kept clear on the whole continuous path). \
         Solve times are wall-clock times of this run on this machine. Means are over the LG \
         points; with more than one segment these lie more evenly in time than the \
         single-interval points of the paper and the reference, so a thrust that is largest \
         near the ends has a larger mean.\n",
        env!("CARGO_PKG_VERSION"),
        scenario_line(&Scenario::paper())
    );
    w
}

/// Where the paper's and IPOPT's numbers come from.
fn sources() -> String {
    let cs = cases();
    let mut w = String::new();
    let _ = writeln!(w, "Sources of the comparison numbers:\n");
    // the paper's text gives the mean Tu of one scenario only (scenario 3)
    let (number, mean_tu) = cs
        .iter()
        .find_map(|c| c.published.mean_tu_n.map(|tu| (c.number, tu)))
        .expect("invariant: the paper gives one scenario's mean Tu");
    let _ = writeln!(
        w,
        "- **paper**: *{}* ({}), {}: tf and the \"whole simulation calculation\" time; mean Tu \
         only for scenario {number} ({mean_tu} N; for scenarios 1 and 2 the text says only \
         that scenario 2's mean Tu is {} N higher than scenario 1's).",
        PAPER.title, PAPER.published_in, PAPER.part, PAPER_CLAIMS.mean_tu_s2_minus_s1_n
    );
    let j = &IPOPT_JOINT_FROM_LINEAR;
    let _ = writeln!(
        w,
        "- **IPOPT**: `{}`: an independent GPM transcription of the same problem (paper \
         formulation, N = {}) solved with {} on {}, medians of {} runs. Best known minimum-time \
         optimum: tf = {} s (best of {} starts). Scenario 3 from the {}: tf = {} s, J = {}, \
         mean Tu over the nodes {} N, {} iterations, {} s.\n",
        IPOPT_SETUP.source,
        IPOPT_SETUP.nodes,
        IPOPT_SETUP.solver,
        IPOPT_SETUP.machine,
        IPOPT_SETUP.runs,
        BEST_KNOWN_MIN_TIME.tf_s,
        BEST_KNOWN_MIN_TIME.starts,
        j.start,
        j.tf_s,
        opt(j.cost, 3),
        opt(j.mean_tu_n, 2),
        j.iterations,
        j.solve_time_s
    );
    w
}

/// Our plans beside the paper's numbers and IPOPT's.
fn plans(runs: &[PaperRun]) -> String {
    let mut w = String::new();
    let _ = writeln!(w, "## Plans\n");
    let _ = writeln!(
        w,
        "| case | formulation | solver | segments | status | iterations | solve time (s) | tf (s) | J \
         | mean Tu (N) | paper tf (s) | paper time (s) | paper mean Tu (N) | IPOPT tf (s) | IPOPT iterations \
         | IPOPT time (s) | IPOPT start |"
    );
    let _ = writeln!(
        w,
        "|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for r in runs {
        let p = &r.result.plan;
        let (c, pb, ip) = (&r.case, &r.case.published, &r.case.ipopt);
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.3} | {:.2} | {} | {} | {} | {} | {} | {} | {} |",
            c.label,
            r.formulation.as_str(),
            p.solver.as_str(),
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
    w
}

/// Pontryagin's conditions for every case: the Hamiltonian from the costates the multipliers
/// map to, its mean against −w1, its spread, the minimum-principle gap, and the ODE error of
/// the continuous solution.
fn optimality(runs: &[PaperRun]) -> String {
    let mut w = String::new();
    let _ = writeln!(w, "\n### Optimality and accuracy of each plan\n");
    let _ = writeln!(
        w,
        "| case | formulation | mean H + w1 | H spread | minimum-principle gap | max ODE error |"
    );
    let _ = writeln!(w, "|---|---|---:|---:|---:|---:|");
    for r in runs {
        let p = &r.result.plan;
        let mean = p
            .costates
            .as_ref()
            .map_or(f64::NAN, |c| c.mean_hamiltonian + p.weights.0);
        let _ = writeln!(
            w,
            "| {} | {} | {:.1e} | {:.2e} | {:.1e} | {:.1e} |",
            r.case.label,
            r.formulation.as_str(),
            mean,
            p.hamiltonian_spread(),
            p.min_principle_gap(),
            p.max_ode_error
        );
    }
    let _ = writeln!(
        w,
        "\nThe costates come from the NLP's multipliers (the Gauss pseudospectral costate \
         mapping). At an optimum of the continuous problem H is constant and equals −w1, and \
         the thrust minimizes H within its bounds at every node (gap 0, relative to the scale \
         of H). The mean is −w1 to the solver's tolerance whatever the mesh; H jumps where an \
         obstacle constraint is active at a node, by the constraint's multiplier times the \
         rate the path approaches the obstacle there, which is most of the spread \
         (docs/NUMERICS.md, \"Costates and the Hamiltonian\"). The ODE error is the largest \
         relative residual of the continuous solution per segment; `--mesh adaptive` refines \
         it down to a tolerance."
    );
    w
}

/// The portfolio's plans beside the single starts of the same objective and formulation,
/// and the price of safety (the best J in the safe formulation against the paper's).
fn portfolio(runs: &[PaperRun], portfolios: &[PortfolioRun]) -> String {
    let mut w = String::new();
    if portfolios.is_empty() {
        return w;
    }
    let _ = writeln!(w, "\n## The best plan: a multistart portfolio\n");
    let _ = writeln!(
        w,
        "One plan finds the local optimum next to its guess. The portfolio plans from its own \
         guess, the spline and linear guesses (with and without the coarse stage where it \
         applies) and the shortest routes of further homotopy classes (the obstacles passed \
         on other sides), in parallel, and keeps the best successful plan (in the safe \
         formulation: one the certifier finds clear). `starts.csv` and `starts.png` in each \
         directory show every start.\n"
    );
    let _ = writeln!(
        w,
        "| objective | formulation | single starts: J (guess) | portfolio J | tf (s) | winner \
         | starts | wall time (s) | files |"
    );
    let _ = writeln!(w, "|---|---|---|---:|---:|---|---:|---:|---|");
    for pr in portfolios {
        let singles: Vec<String> = runs
            .iter()
            .filter(|r| r.formulation == pr.formulation && r.case.objective == pr.objective)
            .map(|r| {
                let p = &r.result.plan;
                if p.status.is_success() {
                    format!("{:.3} ({})", p.cost, p.guess)
                } else {
                    format!("{} ({})", p.status.as_str(), p.guess)
                }
            })
            .collect();
        let p = &pr.planned.plan;
        let j = if p.status.is_success() {
            format!("{:.3}", p.cost)
        } else {
            p.status.as_str().to_string()
        };
        let _ = writeln!(
            w,
            "| {} | {} | {} | {j} | {:.3} | {} | {} | {:.2} | `{}/` |",
            pr.objective,
            pr.formulation.as_str(),
            singles.join(", "),
            p.tf_s,
            pr.planned.portfolio.winner_label().unwrap_or("none"),
            pr.planned.portfolio.runs.len(),
            pr.planned.portfolio.wall_time_s,
            pr.dir
        );
    }
    let _ = writeln!(
        w,
        "\nThe best known minimum time in the paper's formulation is {} s (IPOPT, best of {} \
         starts, `docs/reference/README.md`).",
        BEST_KNOWN_MIN_TIME.tf_s, BEST_KNOWN_MIN_TIME.starts
    );
    let _ = writeln!(w, "\n### The price of safety\n");
    let _ = writeln!(
        w,
        "The best J the portfolio finds in the safe formulation (hull circumradius and margin \
         kept clear on the whole path, thrust bounds less the reserve) against the paper's \
         (point vehicle, obstacles at the nodes only).\n"
    );
    let _ = writeln!(w, "| objective | paper J | safe J | price |");
    let _ = writeln!(w, "|---|---:|---:|---:|");
    for objective in ["min-time", "joint"] {
        let best = |f: Formulation| {
            portfolios
                .iter()
                .find(|p| p.objective == objective && p.formulation == f)
                .map(|p| &p.planned.plan)
                .filter(|p| p.status.is_success())
                .map(|p| p.cost)
        };
        if let (Some(a), Some(b)) = (best(Formulation::Paper), best(Formulation::Safe)) {
            let _ = writeln!(
                w,
                "| {objective} | {a:.3} | {b:.3} | {:+.1} % |",
                100.0 * (b - a) / a
            );
        }
    }
    w
}

/// Scenario 1 against scenario 2 (spline against linear guess) per formulation, as the
/// paper compares them.
fn guess_comparison(runs: &[PaperRun]) -> String {
    let cs = cases();
    let published = |id: &str| cs.iter().find(|c| c.id == id).map(|c| c.published);
    let (Some(paper1), Some(paper2)) = (published("s1"), published("s2")) else {
        return String::new();
    };
    let mut w = String::new();
    for f in [Formulation::Paper, Formulation::Safe] {
        let get = |id: &str| {
            runs.iter()
                .find(|r| r.formulation == f && r.case.id == id)
                .map(|r| &r.result.plan)
        };
        let (Some(p1), Some(p2)) = (get("s1"), get("s2")) else {
            continue;
        };
        let _ = writeln!(
            w,
            "\n{}",
            guess_sentence(f, p1, p2, (paper1.solve_time_s, paper2.solve_time_s))
        );
    }
    w
}

/// The comparison of one formulation's scenarios 1 and 2 (`paper_s`: the paper's times).
fn guess_sentence(f: Formulation, p1: &Plan, p2: &Plan, paper_s: (f64, f64)) -> String {
    let (s1, s2) = (p1.solve_time_s, p2.solve_time_s);
    if !(p1.status.is_success() && p2.status.is_success()) {
        return format!(
            "Spline vs linear guess, {} formulation: not comparable, scenario 1 ended `{}` after \
             {s1:.2} s and scenario 2 `{}` after {s2:.2} s.",
            f.as_str(),
            p1.status.as_str(),
            p2.status.as_str()
        );
    }
    let ours = if s1 < s2 {
        format!("{:.1} % faster", 100.0 * (s2 - s1) / s1)
    } else {
        format!("{:.1} % slower", 100.0 * (s1 - s2) / s2)
    };
    format!(
        "Spline vs linear guess, {} formulation: {s1:.2} s vs {s2:.2} s, the spline guess is \
         {ours} (the paper: {} s vs {} s, \"{} %\" faster). Mean Tu, scenario 2 minus scenario \
         1: {:+.3} N (the paper: {:+.3} N).",
        f.as_str(),
        paper_s.0,
        paper_s.1,
        PAPER_CLAIMS.spline_speedup_pct,
        p2.mean_tu_n - p1.mean_tu_n,
        PAPER_CLAIMS.mean_tu_s2_minus_s1_n
    )
}

/// The means over the nodes, the paper's Figure 3.
fn means(runs: &[PaperRun]) -> String {
    let mut w = String::new();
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
    w
}

/// The planner's clearances and the certifier's findings on the continuous path.
fn certification(runs: &[PaperRun]) -> String {
    let hull = Scenario::paper().hull;
    let mut w = String::new();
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
        hull.length_m,
        hull.width_m
    );
    let _ = writeln!(
        w,
        "| case | formulation | planner: nodes (m) | planner: path (m) | certifier: hull contact \
         | first contact | min hull clearance (m) | path cuts an obstacle | min path clearance (m) |"
    );
    let _ = writeln!(w, "|---|---|---:|---:|---|---|---:|---|---:|");
    let flag = |b: bool| if b { "**yes**" } else { "no" };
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
            flag(!c.hull_clear()),
            contact,
            fmt_m(c.hull_min_clearance_m()),
            flag(c.path_cuts_obstacle()),
            fmt_m(c.point_min_clearance_m()),
        );
    }
    w
}

/// Each converged plan flown in the simulation, open loop and with PD.
fn tracking(runs: &[PaperRun]) -> String {
    let mut w = String::new();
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
        let (case, f) = (r.case.label, r.formulation.as_str());
        for &mode in &r.result.modes {
            let Some(t) = r.result.track(mode) else {
                let _ = writeln!(
                    w,
                    "| {case} | {f} | {mode} | not tracked: the plan did not converge | | | | | | | |"
                );
                continue;
            };
            let m = &t.metrics;
            let _ = writeln!(
                w,
                "| {case} | {f} | {mode} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {:.0} | {:.0} |",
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
    }
    w
}

/// The disturbed cases: each paper case's safe plan flown open loop, by PD and by the
/// replanning loop in a sea it was not planned for.
fn disturbed_section(disturbed: &[PaperRun]) -> String {
    let mut w = String::new();
    if disturbed.is_empty() {
        return w;
    }
    let _ = writeln!(w, "\n## In a sea the plan does not know\n");
    let _ = writeln!(
        w,
        "Each case's plan (safe formulation) flown in a {} m/s current across the line from \
         start to goal, with every hydrodynamic coefficient of the simulated vehicle at {} of \
         the model's: open loop, by PD, and by the replanning loop (`auv run --tracker \
         replan`, docs/GUIDANCE.md; its errors after 10 s at the goal, the others' at tf). \
         The plan was made for still water, so these runs make no safety claim: the PD \
         collisions are what the loop is for.\n",
        super::DISTURBED_CURRENT_MPS,
        super::DISTURBED_HYDRO_SCALE
    );
    let _ = writeln!(
        w,
        "| case | tracker | terminal position error (m) | terminal heading error (rad) | min \
         hull clearance (m) | collisions | arrival (s) | replans / failed | replan time, \
         median / max (s) |"
    );
    let _ = writeln!(w, "|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for r in disturbed {
        let case = r.case.label;
        for &mode in &r.result.modes {
            let Some(t) = r.result.track(mode) else {
                let _ = writeln!(
                    w,
                    "| {case} | {mode} | not tracked: the plan did not converge | | | | | | |"
                );
                continue;
            };
            let m = &t.metrics;
            let g = r.result.guided.as_ref().filter(|_| mode == Mode::Replan);
            let replans = g.map_or(String::new(), |g| {
                format!("{} / {}", g.replans.len(), g.failures())
            });
            let times = g
                .and_then(|g| g.solve_time_median_max_s())
                .map_or(String::new(), |(a, b)| format!("{a:.3} / {b:.3}"));
            let _ = writeln!(
                w,
                "| {case} | {mode} | {:.4} | {:.4} | {} | {} | {} | {replans} | {times} |",
                m.terminal().pos_err_m,
                m.terminal().heading_err_rad,
                fmt_m(m.min_clearance_overall_m()),
                m.n_collisions(),
                m.arrival_t_s
                    .map_or("not arrived".to_string(), |t| format!("{t:.1}")),
            );
        }
    }
    w
}

/// The files next to `paper.md`.
fn files(runs: &[PaperRun]) -> String {
    let mut w = String::new();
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
    w
}

/// The figures (`figures`: paths relative to the output directory, with a caption each).
fn figures_section(figures: &[(String, String)]) -> String {
    if figures.is_empty() {
        return String::new();
    }
    let mut w = String::from("\n## Figures\n\n");
    for (path, caption) in figures {
        let _ = writeln!(w, "![{caption}]({path})\n");
    }
    w
}

/// The text of `paper.md`: our numbers beside the paper's and IPOPT's, the certifier's
/// findings, the tracking results and the figures (`figures`: paths relative to the output
/// directory, with a caption each).
pub fn markdown(
    runs: &[PaperRun],
    disturbed: &[PaperRun],
    portfolios: &[PortfolioRun],
    figures: &[(String, String)],
    command: &str,
) -> String {
    [
        intro(command),
        sources(),
        plans(runs),
        optimality(runs),
        portfolio(runs, portfolios),
        guess_comparison(runs),
        means(runs),
        certification(runs),
        tracking(runs),
        disturbed_section(disturbed),
        files(runs),
        figures_section(figures),
    ]
    .concat()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::PaperCase;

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
        let md = markdown(&runs, &[], &[], &figs, "auv paper");
        let p = &case.plan;
        for needle in [
            format!("{:.3}", p.tf_s),
            format!("{:.2}", p.mean_tu_n),
            format!("{:.2}", p.solve_time_s),
            PAPER.title.into(),
            PAPER.published_in.into(),
            IPOPT_SETUP.source.into(),
            "![a caption](figures/x.png)".into(),
            "paper/s2-min-time-linear/".into(),
            format!("{:.4}", case.tracks[1].metrics.terminal().pos_err_m),
            // the optimality check of every case
            format!(
                "| {:.2e} | {:.1e} | {:.1e} |",
                p.hamiltonian_spread(),
                p.min_principle_gap(),
                p.max_ode_error
            ),
        ] {
            assert!(md.contains(&needle), "paper.md lacks {needle:?}:\n{md}");
        }
        // the paper's and IPOPT's numbers of every case, in its rows
        for c in cases() {
            let PaperCase {
                published: pb,
                ipopt: ip,
                ..
            } = c;
            let needle = format!(
                "| {} | {} | {} | {} | {} | {} | {} |",
                pb.tf_s,
                pb.solve_time_s,
                opt(pb.mean_tu_n, 3),
                ip.tf_s,
                ip.iterations,
                ip.solve_time_s,
                ip.start
            );
            assert!(md.contains(&needle), "paper.md lacks {needle:?}:\n{md}");
        }
        assert!(!md.contains("shared/"), "{md}");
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

    #[test]
    fn the_scenario_is_described_from_its_data() {
        // as the comment at the top of scenarios/paper.toml describes it
        assert_eq!(
            scenario_line(&Scenario::paper()),
            "30 m × 30 m, four circles, start (0, 0, 60°) and goal (25, 25, 30°) at rest, N = 50"
        );
        let mut sc = Scenario::paper();
        sc.obstacles.truncate(1);
        sc.obstacles[0].radii[1] *= 2.0;
        sc.start[3] = 0.5;
        assert_eq!(
            scenario_line(&sc),
            "30 m × 30 m, one obstacle, start (0, 0, 60°) and goal (25, 25, 30°), N = 50"
        );
    }
}
