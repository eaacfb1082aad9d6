//! The multistart portfolio on seeded random fields ([`auv::fields`]), minimum time and
//! joint, in the default (safe) formulation: the portfolio of the default starts is never
//! worse than the single plan, comes within 0.5 % of a larger portfolio's best on at least
//! 95 % of the cases, and every winner certifies clear and arrives under PD tracking with
//! no collision.
//!
//! `cargo test --release --test portfolio` runs the CI set (8 fields against a 24-start
//! portfolio); `cargo test --release --test portfolio -- --ignored` the set (50
//! fields, both objectives, against 64 starts: about 15 minutes on 2 cores).

use std::sync::Mutex;

use auv::fields::random_field;
use auv::pipeline;
use model::Scenario;
use planner::PlanOptions;
use planner::multistart::{AUTO_STARTS, PortfolioOptions};
use tracker::Mode;

/// One case at a time: plans are bounded by wall-clock limits, so the two workers of a
/// campaign get the machine's two cores to themselves.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Distance to the goal a PD-tracked run must end within, m (as `tests/run.rs`).
const ARRIVAL_TOL_M: f64 = 0.1;

/// What the cases found.
#[derive(Debug, Default)]
struct Found {
    cases: usize,
    /// Cases where the default portfolio is within 0.5 % of the large one's best.
    within: usize,
    /// Cases where the default portfolio is worse than the single plan.
    worse_than_single: Vec<String>,
    /// Winners that the certifier or the PD-tracked run contradicts, or that miss the goal.
    bad_winners: Vec<String>,
    /// Cases where no start succeeded.
    no_winner: Vec<String>,
    /// (gap of the single plan to the large best, gap of the default portfolio), %.
    gaps: Vec<(String, f64, f64)>,
}

/// One field and objective: the single plan, the default portfolio, a portfolio of
/// `large` starts.
fn case(seed: u64, objective: &str, large: usize, f: &mut Found) {
    let sc: Scenario = random_field(seed);
    let label = format!("{} {objective}", sc.name);
    let opts = PlanOptions {
        objective: Some(objective.into()),
        ..Default::default()
    };
    let po = |starts| PortfolioOptions {
        starts,
        threads: 1,
        budget: None,
    };
    let single = pipeline::plan_portfolio(&sc, &opts, &po(1)).expect("single");
    let auto = pipeline::plan_portfolio(&sc, &opts, &po(0)).expect("portfolio");
    let big = pipeline::plan_portfolio(&sc, &opts, &po(large)).expect("large portfolio");
    f.cases += 1;
    let (Some(best), Some(p)) = (big.portfolio.best(), auto.portfolio.best()) else {
        f.no_winner.push(label);
        return;
    };
    let gap = |j: f64| 100.0 * (j - best.cost) / best.cost;
    if single.plan.status.is_success() && p.cost > single.plan.cost {
        f.worse_than_single.push(format!(
            "{label}: portfolio J {} > single J {}",
            p.cost, single.plan.cost
        ));
    }
    if p.cost <= best.cost * 1.005 {
        f.within += 1;
    }
    let single_gap = if single.plan.status.is_success() {
        gap(single.plan.cost)
    } else {
        f64::NAN
    };
    f.gaps.push((label.clone(), single_gap, gap(p.cost)));
    // the winner: proved clear by the certifier (the portfolio's acceptance), and flown
    let reference = pipeline::reference(p);
    let cert = pipeline::certify(&sc, &reference).expect("certify");
    if !cert.hull_clear() {
        f.bad_winners
            .push(format!("{label}: the certifier finds contact"));
    }
    let pd = pipeline::track(&sc, &reference, Mode::Pd).expect("track");
    if pd.metrics.n_collisions() > 0 {
        f.bad_winners.push(format!(
            "{label}: {} collisions under PD tracking",
            pd.metrics.n_collisions()
        ));
    }
    let err = pd.metrics.terminal().pos_err_m;
    if err.is_nan() || err > ARRIVAL_TOL_M {
        f.bad_winners
            .push(format!("{label}: PD ends {err:.3} m from the goal"));
    }
}

/// The cases of `seeds` × `objectives`, over two worker threads, and the verdict.
fn campaign(seeds: std::ops::Range<u64>, objectives: &[&str], large: usize) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let workers: u64 = 2;
    let parts: Vec<Found> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let seeds = seeds.clone();
                s.spawn(move || {
                    let mut f = Found::default();
                    for seed in seeds.filter(|k| k % workers == w) {
                        for objective in objectives {
                            case(seed, objective, large, &mut f);
                        }
                    }
                    f
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a worker"))
            .collect()
    });
    let mut f = Found::default();
    for p in parts {
        f.cases += p.cases;
        f.within += p.within;
        f.worse_than_single.extend(p.worse_than_single);
        f.bad_winners.extend(p.bad_winners);
        f.no_winner.extend(p.no_winner);
        f.gaps.extend(p.gaps);
    }
    f.gaps.sort_by(|a, b| a.0.cmp(&b.0));
    for (label, single, auto) in &f.gaps {
        eprintln!(
            "{label}: single {single:+.3} %, {AUTO_STARTS} starts {auto:+.3} % above the {large}-start best"
        );
    }
    eprintln!(
        "portfolio: {} cases, {} within 0.5 % of the {large}-start best, no winner in {:?}",
        f.cases, f.within, f.no_winner
    );
    assert!(f.bad_winners.is_empty(), "{:#?}", f.bad_winners);
    assert!(f.worse_than_single.is_empty(), "{:#?}", f.worse_than_single);
    assert!(f.no_winner.is_empty(), "{:#?}", f.no_winner);
    assert!(
        f.within * 100 >= 95 * f.cases,
        "only {} of {} cases within 0.5 %",
        f.within,
        f.cases
    );
}

#[test]
fn eight_fields_the_default_portfolio_is_near_the_best_of_24() {
    campaign(300..308, &["min-time"], 24);
}

#[test]
#[ignore = "50 fields x 2 objectives, 64-start portfolios: about 15 minutes on 2 cores"]
fn fifty_fields_the_default_portfolio_is_near_the_best_of_64() {
    campaign(300..350, &["min-time", "joint"], 64);
}
