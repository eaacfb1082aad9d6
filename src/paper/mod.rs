//! The paper's three scenarios, the numbers it publishes, and the IPOPT reference solutions.
//!
//! - [`cases`]: the scenarios, each with the paper's numbers and an IPOPT reference from a
//!   comparable start ([`published`] has the other numbers and the sources: the paper,
//!   [`PAPER`], and `docs/reference/README.md`, [`IPOPT_SETUP`]);
//! - [`markdown`](mod@markdown): `paper.md`, our plans beside those numbers.

pub mod markdown;
pub mod published;

pub use markdown::markdown;
pub use published::{
    BEST_KNOWN_MIN_TIME, BestKnown, Citation, IPOPT_JOINT_FROM_LINEAR, IPOPT_SETUP, IpoptReference,
    PAPER, PAPER_CLAIMS, PaperClaims, Published, ReferenceSetup,
};

use model::Formulation;
use planner::{GuessChoice, Plan};

use crate::pipeline::CaseResult;

/// One of the paper's scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCase {
    /// The paper's number of the scenario: 1, 2, 3.
    pub number: usize,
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

/// The paper's three scenarios, in its order.
pub fn cases() -> Vec<PaperCase> {
    vec![
        PaperCase {
            number: 1,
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
                cost: None,
                start: "spline around obstacles inflated 0.6 m",
            },
        },
        PaperCase {
            number: 2,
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
                cost: None,
                start: "linear guess, tf0 = 70.71 s",
            },
        },
        PaperCase {
            number: 3,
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
                cost: None,
                start: "spline guess (another local optimum)",
            },
        },
    ]
}

/// The water current of the disturbed cases, m/s: across the straight line from the paper's
/// start to its goal, to its left.
pub const DISTURBED_CURRENT_MPS: f64 = 0.2;

/// The factor on every hydrodynamic coefficient of the simulated vehicle in the disturbed
/// cases (drag 20 % low).
pub const DISTURBED_HYDRO_SCALE: f64 = 0.8;

/// The paper scenario in a sea its plans do not know (`paper-disturbed`): a
/// [`DISTURBED_CURRENT_MPS`] cross current and the simulated vehicle's hydrodynamic
/// coefficients scaled by [`DISTURBED_HYDRO_SCALE`]. The planner reads neither (they are
/// `[sim]` settings): its plans are those of the still paper scenario.
pub fn disturbed(sc: &model::Scenario) -> model::Scenario {
    let mut d = sc.clone();
    d.name = "paper-disturbed".into();
    let (dx, dy) = (sc.goal[0] - sc.start[0], sc.goal[1] - sc.start[1]);
    let n = dx.hypot(dy);
    if n > 0.0 {
        d.sim.current_mps = [
            -DISTURBED_CURRENT_MPS * dy / n,
            DISTURBED_CURRENT_MPS * dx / n,
        ];
    }
    d.sim.hydro_scale = DISTURBED_HYDRO_SCALE;
    d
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

/// One objective of the paper scenario in one formulation, planned by the multistart
/// portfolio (beside the paper's single starts).
#[derive(Debug, Clone)]
pub struct PortfolioRun {
    /// The objective's name (`min-time`, `joint`).
    pub objective: &'static str,
    /// The formulation.
    pub formulation: Formulation,
    /// Its directory relative to the output directory (`paper/portfolio-min-time`).
    pub dir: String,
    /// The reported plan and every start.
    pub planned: crate::pipeline::Planned,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_disturbed_sea_is_a_cross_current_and_low_drag_the_planner_does_not_see() {
        let sc = model::Scenario::paper();
        let d = disturbed(&sc);
        let [e, n] = d.sim.current_mps;
        assert!((e.hypot(n) - 0.2).abs() < 1e-12);
        // across the line (25, 25) from the start
        assert!((e * 25.0 + n * 25.0).abs() < 1e-9 && n > 0.0);
        assert!((d.sim.hydro_scale - 0.8).abs() < 1e-12);
        assert!(d.check(std::path::Path::new("<disturbed>")).is_ok());
        // nothing the planner reads differs
        let mut same = d.clone();
        same.name = sc.name.clone();
        same.sim = sc.sim;
        assert_eq!(same, sc);
    }

    #[test]
    fn cases_exist_in_the_built_in_scenario() {
        let sc = model::Scenario::paper();
        let cs = cases();
        assert_eq!(cs.len(), 3);
        for c in &cs {
            assert!(sc.objective(c.objective).is_some(), "{}", c.objective);
            assert!(c.dir.starts_with(c.id));
            assert_eq!(c.id, format!("s{}", c.number));
            assert!(c.label.starts_with(&format!("scenario {}:", c.number)));
        }
        // the paper's claim, spline 49.35 % faster than linear, is its published times'
        let speedup = 100.0 * (cs[1].published.solve_time_s - cs[0].published.solve_time_s)
            / cs[0].published.solve_time_s;
        assert!(
            (speedup - PAPER_CLAIMS.spline_speedup_pct).abs() < 5e-3,
            "{speedup}"
        );
        // scenario 3's tf is the one the reference's joint weight was fitted to
        assert!((cs[2].published.tf_s - IPOPT_JOINT_FROM_LINEAR.tf_s).abs() < 1e-9);
    }
}
