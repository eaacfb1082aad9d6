//! The best plan, not the nearest one: a portfolio of starts that pass the obstacles on
//! different sides, planned in parallel, the best accepted plan kept.
//!
//! One plan finds the local optimum next to its initial guess, and among obstacles there
//! are many (on the paper scenario an independent IPOPT multistart found 101 distinct local
//! minimum times from 136 starts). The starts ([`starts`]), in this order, duplicates
//! dropped:
//!
//! 1. the plan's own guess ([`PlanOptions::guess`] or the scenario's `initial_guess`), so
//!    one start is exactly today's single plan;
//! 2. the spline guess (the shortest route around the obstacles) and the linear guess;
//! 3. where the plan would start them from its coarse stage (`planner.coarse_nodes`: an
//!    energy term, or minimum time from the linear guess), the same guesses without it
//!    (`linear-direct`, `spline-direct`);
//! 4. the spline guess along the shortest route of each further homotopy class, shortest
//!    first ([`crate::guess::routes`]: the classes by their h-signature, with the margin the
//!    spline guess keeps, none longer than [`MAX_ROUTE_STRETCH`] times the shortest),
//!    without the coarse stage.
//!
//! [`plan_portfolio`] plans them in parallel (rayon, on `threads` threads) by
//! [`plan()`](crate::plan()). The first start is planned exactly as the single plan (so the
//! portfolio is never worse than it). The routes skip the coarse stage: its purpose,
//! choosing the basin, is the route's own, and its 10-point solve pulls different guesses
//! into one basin (paper scenario, joint objective, paper formulation: with it all 8 starts
//! of an earlier portfolio ended at J = 338.462, without it at 7 distinct optima, the best
//! 338.140). The coarse stage still pays from the linear guess for minimum time (shipped
//! scenarios, paper formulation: cluttered 74.56 s with it, 74.90 s without; crossing
//! 111.55 s against 111.90 s), hence both twins. Each start has its own
//! `planner.time_limit_s` and runs its own safe rounds; no start falls back from the linear
//! guess to the spline guess (the spline is a start of its own) unless the spline is not
//! among the starts.
//!
//! A plan is a candidate when it succeeded and the caller's `accept` check (the root
//! crate's: the sim crate's certifier in the safe formulation) passes it; the winner is the
//! candidate with the smallest J, ties to the earlier start. Every start is planned alone
//! and the winner is chosen from the results in start order, so the outcome is the same on
//! any number of threads; only a `budget` (starts not begun when it has passed are skipped,
//! and starts begun get at most the budget left as their time limit) makes it depend on the
//! machine's speed.

use std::time::{Duration, Instant};

use model::Scenario;

use crate::error::PlannerError;
use crate::guess::routes::{Rays, Route, distinct_routes};
use crate::guess::waypoints::shortest_path;
use crate::plan::{
    GuessChoice, Plan, PlanOptions, Refinement, RefinementEnd, coarse_applies, guess_choice,
    plan_single, refine_if_adaptive, spline_margin,
};

/// The number of starts when `starts = 0` (automatic): on the paper scenario at N = 50 the
/// portfolio's minimum-time plan reaches the best known optimum (its 4th route), and eight
/// plans of about 0.1 s each take well under a second on two cores (docs/BENCHMARKS.md).
pub const AUTO_STARTS: usize = 8;

/// Most starts a portfolio takes.
pub use model::MAX_STARTS;

/// No route of a start is longer than this times the shortest route.
pub const MAX_ROUTE_STRETCH: f64 = 3.0;

/// How a portfolio runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortfolioOptions {
    /// Starts (0: [`AUTO_STARTS`]; 1: the single plan, fallback included).
    pub starts: usize,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Wall time for the whole portfolio; `None`: every start runs to its own time limit.
    pub budget: Option<Duration>,
}

impl PortfolioOptions {
    /// The scenario's `planner.starts` on every core, without a budget.
    pub fn for_scenario(sc: &Scenario) -> Self {
        Self {
            starts: sc.planner.starts,
            threads: 0,
            budget: None,
        }
    }

    /// The number of starts asked for: `starts`, or [`AUTO_STARTS`] for 0.
    pub fn starts_wanted(&self) -> usize {
        if self.starts == 0 {
            AUTO_STARTS
        } else {
            self.starts
        }
    }
}

/// One start of a portfolio.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The guess it plans from.
    pub choice: GuessChoice,
    /// Whether it runs the coarse stage where the plan would (`planner.coarse_nodes`): the
    /// first start and the `linear` and `spline` starts do; their `-direct` twins and the
    /// routes do not.
    pub coarse: bool,
    /// Its label in reports: the guess's (`linear`, `spline`, a file name) or `route-K`.
    pub label: String,
    /// The class of its guess's path ([`Rays::signature`], one digit per obstacle: 0 on the
    /// start–goal line's side, 1 round the far side); `None` for the linear guess and a
    /// guess file (their paths may run through obstacles).
    pub class: Option<String>,
}

/// A class signature as a string, one digit per obstacle.
pub fn class_string(signature: &[i8]) -> String {
    signature
        .iter()
        .map(|s| match s {
            0 => '0',
            1 => '1',
            _ => 'x',
        })
        .collect()
}

/// The starts of a portfolio of `count` starts for `opts` on `sc` (see the module doc);
/// fewer when the scenario has fewer classes.
///
/// # Errors
/// [`PlannerError::InvalidInput`] for `count` 0 or above [`MAX_STARTS`].
pub fn starts(sc: &Scenario, opts: &PlanOptions, count: usize) -> Result<Vec<Start>, PlannerError> {
    if count == 0 || count > MAX_STARTS {
        return Err(PlannerError::invalid(
            "starts",
            format!("must be in 1..={MAX_STARTS}, got {count}"),
        ));
    }
    let formulation = opts.formulation.unwrap_or(sc.planner.formulation);
    let (start, goal) = ([sc.start[0], sc.start[1]], [sc.goal[0], sc.goal[1]]);
    let b = &sc.bounds;
    let (lo, hi) = ([b.x[0], b.y[0]], [b.x[1], b.y[1]]);
    let margin = spline_margin(sc, formulation);
    let shapes = sc.static_shapes();
    let rays = Rays::new(start, goal, &shapes);
    // the spline guess's class: its path is a shortest route
    let spline_path = shortest_path(start, goal, &shapes, margin, lo, hi);
    let spline_class = rays.signature(&spline_path);
    // one route more than starts: one is in the spline's class
    let routes: Vec<Route> = if count > 2 {
        let all = distinct_routes(
            start,
            goal,
            &shapes,
            margin,
            (lo, hi),
            count + 1,
            MAX_ROUTE_STRETCH,
        );
        all.into_iter()
            .filter(|r| r.signature != spline_class)
            .collect()
    } else {
        Vec::new()
    };
    // whether the coarse stage runs for a guess (as the plan decides it)
    let w2 = match &opts.objective {
        Some(name) => sc.objective(name).map_or(0.0, |o| o.w2),
        None => sc.objectives[0].w2,
    };
    let coarse_nodes = opts.coarse_nodes.unwrap_or(sc.planner.coarse_nodes);
    let nodes = opts.nodes.unwrap_or(sc.nodes);
    let staged = |c: &GuessChoice| coarse_applies(w2, c, coarse_nodes, nodes);
    let own = guess_choice(sc, opts);
    let mut candidates = vec![
        (own, true),
        (GuessChoice::Spline, true),
        (GuessChoice::Linear, true),
        (GuessChoice::Linear, false),
        (GuessChoice::Spline, false),
    ];
    candidates.extend(routes.iter().enumerate().map(|(k, r)| {
        let route = GuessChoice::Route {
            waypoints: r.waypoints.clone(),
            label: format!("route-{}", k + 1),
        };
        (route, false)
    }));
    let mut out: Vec<Start> = Vec::new();
    for (choice, coarse) in candidates {
        if out.len() == count {
            break;
        }
        // without a coarse stage to skip, the twin is the same start
        let coarse = coarse && staged(&choice);
        if out.iter().any(|s| s.choice == choice && s.coarse == coarse) {
            continue;
        }
        let (label, class) = match &choice {
            GuessChoice::Linear => ("linear".to_string(), None),
            GuessChoice::Spline => ("spline".to_string(), Some(class_string(&spline_class))),
            GuessChoice::File(p) => (p.display().to_string(), None),
            GuessChoice::Trajectory(g) => (g.label.clone(), None),
            GuessChoice::Route { waypoints, label } => (
                label.clone(),
                Some(class_string(&rays.signature(waypoints))),
            ),
        };
        let twin = matches!(choice, GuessChoice::Linear | GuessChoice::Spline);
        let label = if twin && staged(&choice) && !coarse {
            format!("{label}-direct")
        } else {
            label
        };
        out.push(Start {
            choice,
            coarse,
            label,
            class,
        });
    }
    Ok(out)
}

/// What became of one start.
#[derive(Debug, Clone)]
pub struct StartRun {
    /// The start.
    pub start: Start,
    /// Its plan (`None`: skipped, the budget had passed before it began).
    pub plan: Option<Plan>,
    /// The class of the plan's path through its nodes ([`class_string`]), when it planned.
    pub plan_class: Option<String>,
    /// Why the `accept` check refused a successful plan.
    pub rejected: Option<String>,
}

impl StartRun {
    /// True when the start's plan succeeded and was accepted.
    pub fn is_candidate(&self) -> bool {
        self.rejected.is_none() && self.plan.as_ref().is_some_and(|p| p.status.is_success())
    }
}

/// The result of a portfolio.
#[derive(Debug, Clone)]
pub struct Portfolio {
    /// Every start, in start order.
    pub runs: Vec<StartRun>,
    /// The index in `runs` of the winner: the accepted plan with the smallest J.
    pub winner: Option<usize>,
    /// Wall time of the whole portfolio, s.
    pub wall_time_s: f64,
    /// Threads it ran on.
    pub threads: usize,
}

impl Portfolio {
    /// The winner's plan, if any start won.
    pub fn best(&self) -> Option<&Plan> {
        self.winner.and_then(|k| self.runs[k].plan.as_ref())
    }

    /// The plan to report: the winner's, else the first start's (the single plan, with its
    /// failure status), else none (every start skipped).
    pub fn reported(&self) -> Option<&Plan> {
        self.best()
            .or_else(|| self.runs.first().and_then(|r| r.plan.as_ref()))
    }

    /// The label of the winner, if any.
    pub fn winner_label(&self) -> Option<&str> {
        self.winner.map(|k| self.runs[k].start.label.as_str())
    }
}

/// Plans the portfolio of `po.starts` starts for `opts` on `sc` (see the module doc);
/// `accept` says why it refuses a successful plan (`Err(reason)`), or `Ok(())`.
///
/// # Errors
/// [`PlannerError::InvalidInput`] for a bad start count or a thread pool that cannot be
/// built; otherwise the first start's planning error (options the planner refuses are
/// refused for every start). Not converging is not an error.
pub fn plan_portfolio(
    sc: &Scenario,
    opts: &PlanOptions,
    po: &PortfolioOptions,
    accept: &(dyn Fn(&Plan) -> Result<(), String> + Sync),
) -> Result<Portfolio, PlannerError> {
    let t0 = Instant::now();
    let starts = starts(sc, opts, po.starts_wanted())?;
    let fallback = !starts.iter().any(|s| s.choice == GuessChoice::Spline);
    // one thread: no pool, so a caller that runs portfolios on its own rayon pool keeps
    // its thread count (a worker blocked in another pool's `install` would take on more of
    // its own pool's jobs meanwhile)
    let pool = if po.threads == 1 {
        None
    } else {
        Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(po.threads)
                .build()
                .map_err(|e| PlannerError::invalid("threads", e.to_string()))?,
        )
    };
    let threads = pool
        .as_ref()
        .map_or(1, rayon::ThreadPool::current_num_threads);
    let rays = Rays::new(
        [sc.start[0], sc.start[1]],
        [sc.goal[0], sc.goal[1]],
        &sc.static_shapes(),
    );
    let run_one = |start: Start| -> Result<StartRun, PlannerError> {
        let Some(sc_start) = budgeted(sc, po.budget, t0) else {
            return Ok(StartRun {
                start,
                plan: None,
                plan_class: None,
                rejected: None,
            });
        };
        let plan = plan_single(&sc_start, &start_options(opts, &start), fallback)?;
        let path: Vec<[f64; 2]> = plan
            .node_trajectory()
            .states
            .iter()
            .map(|x| [x[0], x[1]])
            .collect();
        let rejected = if plan.status.is_success() {
            accept(&plan).err()
        } else {
            None
        };
        Ok(StartRun {
            start,
            plan_class: Some(class_string(&rays.signature(&path))),
            plan: Some(plan),
            rejected,
        })
    };
    let results: Vec<Result<StartRun, PlannerError>> = match &pool {
        None => starts.into_iter().map(run_one).collect(),
        Some(pool) => pool.install(|| {
            use rayon::prelude::*;
            starts.into_par_iter().map(run_one).collect()
        }),
    };
    let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut winner: Option<usize> = None;
    for (k, r) in runs.iter().enumerate() {
        let Some(p) = r
            .plan
            .as_ref()
            .filter(|p| r.is_candidate() && p.cost.is_finite())
        else {
            continue;
        };
        let better = winner
            .and_then(|w| runs[w].plan.as_ref())
            .is_none_or(|b| p.cost < b.cost);
        if better {
            winner = Some(k);
        }
    }
    let mut runs = runs;
    if let Some(w) = winner {
        refine_winner(sc, opts, po, t0, &mut runs[w], accept)?;
    }
    Ok(Portfolio {
        runs,
        winner,
        wall_time_s: t0.elapsed().as_secs_f64(),
        threads,
    })
}

/// The options of the plan of `start`.
fn start_options(opts: &PlanOptions, start: &Start) -> PlanOptions {
    PlanOptions {
        guess: Some(start.choice.clone()),
        coarse_nodes: if start.coarse {
            opts.coarse_nodes
        } else {
            Some(0)
        },
        ..opts.clone()
    }
}

/// The winner's plan refined when the mesh is adaptive (`planner.mesh`; the starts compete
/// on the fixed mesh, only the winner is refined), in the budget left. A refined plan that
/// `accept` refuses is dropped for the plan before, whose refinement then ends
/// [`RefinementEnd::Rejected`].
fn refine_winner(
    sc: &Scenario,
    opts: &PlanOptions,
    po: &PortfolioOptions,
    t0: Instant,
    run: &mut StartRun,
    accept: &(dyn Fn(&Plan) -> Result<(), String> + Sync),
) -> Result<(), PlannerError> {
    let Some(sc_w) = budgeted(sc, po.budget, t0) else {
        return Ok(());
    };
    let Some(p) = run.plan.take() else {
        return Ok(());
    };
    let refined = refine_if_adaptive(&sc_w, &start_options(opts, &run.start), p.clone())?;
    run.plan = Some(match (&refined.refinement, accept(&refined)) {
        (Some(_), Ok(())) | (None, _) => refined,
        (Some(r), Err(_)) => Plan {
            refinement: Some(Refinement {
                end: RefinementEnd::Rejected,
                ..r.clone()
            }),
            ..p
        },
    });
    Ok(())
}

/// The scenario a start plans on: `sc` itself without a budget; with one, `sc` with its
/// time limit cut to the budget left, or `None` when none is left.
fn budgeted(sc: &Scenario, budget: Option<Duration>, t0: Instant) -> Option<Scenario> {
    let Some(budget) = budget else {
        return Some(sc.clone());
    };
    let left = budget.saturating_sub(t0.elapsed()).as_secs_f64();
    if left <= 0.0 {
        return None;
    }
    let mut s = sc.clone();
    s.planner.time_limit_s = s.planner.time_limit_s.min(left);
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{Formulation, SolverKind};

    fn paper_opts() -> PlanOptions {
        PlanOptions {
            objective: Some("min-time".into()),
            formulation: Some(Formulation::Paper),
            nodes: Some(20),
            solver: Some(SolverKind::Ipm),
            ..Default::default()
        }
    }

    #[test]
    fn starts_begin_with_the_own_guess_and_hold_no_duplicates() {
        let sc = Scenario::paper();
        let mut opts = paper_opts();
        opts.guess = Some(GuessChoice::Linear);
        let s = starts(&sc, &opts, 8).expect("starts");
        assert_eq!(s.len(), 8);
        // own guess first, with its coarse stage (minimum time from the linear guess on 20
        // points), then the spline (no coarse stage for it), then the linear guess's twin
        // without the coarse stage
        assert_eq!((&s[0].choice, s[0].coarse), (&GuessChoice::Linear, true));
        assert_eq!((&s[1].choice, s[1].coarse), (&GuessChoice::Spline, false));
        assert_eq!((&s[2].choice, s[2].coarse), (&GuessChoice::Linear, false));
        assert_eq!(s[2].label, "linear-direct");
        for (k, a) in s.iter().enumerate() {
            assert!(
                s[..k].iter().all(|b| {
                    (&b.choice, b.coarse) != (&a.choice, a.coarse) && b.label != a.label
                })
            );
        }
        assert!(
            s[3..]
                .iter()
                .all(|x| !x.coarse && x.label.starts_with("route-"))
        );
        // the routes' classes differ from each other and from the spline's
        let classes: Vec<&String> = s.iter().filter_map(|x| x.class.as_ref()).collect();
        assert_eq!(classes.len(), 6);
        for (k, c) in classes.iter().enumerate() {
            assert!(!classes[..k].contains(c), "{classes:?}");
        }
        assert_eq!(
            starts(&sc, &opts, 1).expect("one")[0].choice,
            GuessChoice::Linear
        );
        assert!(starts(&sc, &opts, 0).is_err());
        assert!(starts(&sc, &opts, MAX_STARTS + 1).is_err());
    }

    #[test]
    fn the_winner_is_the_best_accepted_plan_on_any_thread_count() {
        let sc = Scenario::paper();
        let opts = paper_opts();
        let po = |threads| PortfolioOptions {
            starts: 5,
            threads,
            budget: None,
        };
        let all = plan_portfolio(&sc, &opts, &po(1), &|_| Ok(())).expect("portfolio");
        let two = plan_portfolio(&sc, &opts, &po(2), &|_| Ok(())).expect("portfolio");
        assert_eq!(all.runs.len(), 5);
        let w = all.winner.expect("a winner");
        assert_eq!(two.winner, Some(w));
        let best = all.best().expect("best").cost;
        for (a, b) in all.runs.iter().zip(&two.runs) {
            let (pa, pb) = (a.plan.as_ref().expect("ran"), b.plan.as_ref().expect("ran"));
            assert_eq!(pa.cost.to_bits(), pb.cost.to_bits(), "{}", a.start.label);
            if pa.status.is_success() {
                assert!(best <= pa.cost);
            }
        }
        // refusing the winner elects the next best
        let refused = plan_portfolio(&sc, &opts, &po(2), &|p| {
            if p.cost.to_bits() == best.to_bits() {
                Err("refused".into())
            } else {
                Ok(())
            }
        })
        .expect("portfolio");
        let w2 = refused.winner.expect("another winner");
        assert_ne!(w2, w);
        assert_eq!(refused.runs[w].rejected.as_deref(), Some("refused"));
        assert!(refused.best().expect("best").cost > best);
    }

    #[test]
    fn a_spent_budget_skips_every_start() {
        let sc = Scenario::paper();
        let po = PortfolioOptions {
            starts: 3,
            threads: 1,
            budget: Some(Duration::ZERO),
        };
        let p = plan_portfolio(&sc, &paper_opts(), &po, &|_| Ok(())).expect("portfolio");
        assert!(p.runs.iter().all(|r| r.plan.is_none()));
        assert!(p.winner.is_none() && p.reported().is_none());
    }
}
