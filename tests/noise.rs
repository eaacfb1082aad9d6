//! Sensor noise end to end: the paper scenario's joint plan flown in the rapier simulation
//! (`auv::pipeline::track`) with `sim.noise_*` set in the scenario.

use auv::pipeline;
use model::{Scenario, Trajectory};
use planner::PlanOptions;
use tracker::{Mode, TrackResult};

/// Largest PD terminal position error, m (as `tests/run.rs`).
const ARRIVAL_TOL_M: f64 = 0.1;

fn bits(r: &TrackResult) -> Vec<[u64; 9]> {
    r.samples
        .iter()
        .map(|s| {
            let mut b = [0; 9];
            for i in 0..6 {
                b[i] = s.state[i].to_bits();
            }
            for i in 0..3 {
                b[6 + i] = s.thrust[i].to_bits();
            }
            b
        })
        .collect()
}

fn joint_reference(sc: &Scenario) -> Trajectory {
    let opts = PlanOptions {
        objective: Some("joint".into()),
        ..Default::default()
    };
    let plan = pipeline::plan(sc, &opts).expect("plans");
    assert!(plan.status.is_success(), "{}", plan.status);
    pipeline::reference(&plan)
}

fn noisy(seed: u64) -> Scenario {
    let mut sc = Scenario::paper();
    sc.sim.noise_position_m = 0.05;
    sc.sim.noise_seed = seed;
    sc.check(std::path::Path::new("noisy paper"))
        .expect("a valid scenario");
    sc
}

#[test]
fn pd_on_noisy_positions_arrives_and_repeats_its_seed() {
    let exact = Scenario::paper();
    let reference = joint_reference(&exact);
    let track = |sc: &Scenario, mode| pipeline::track(sc, &reference, mode).expect("tracks");
    let base = track(&exact, Mode::Pd);
    let mut runs = Vec::new();
    for seed in [1, 2, 3] {
        let sc = noisy(seed);
        let pd = track(&sc, Mode::Pd);
        let m = &pd.metrics;
        eprintln!(
            "seed {seed}: PD ends {:.4} m from the goal, max cross-track {:.4} m, collisions {} \
             (exact: {:.4} m, {:.4} m)",
            m.terminal().pos_err_m,
            m.max_cross_track_m,
            m.n_collisions(),
            base.metrics.terminal().pos_err_m,
            base.metrics.max_cross_track_m
        );
        // measured: 0.001-0.008 m from the goal, at most 0.008 m cross-track (exact
        // measurements: 0.0004 m, 0.001 m); the suite's arrival tolerance, and a bound of
        // about four times what the noise costs
        assert!(m.terminal().pos_err_m < ARRIVAL_TOL_M, "seed {seed}: {m}");
        assert!(m.terminal().pos_err_m < 0.03, "seed {seed}: {m}");
        assert!(m.max_cross_track_m < 0.03, "seed {seed}: {m}");
        assert_eq!(m.n_collisions(), 0, "seed {seed}: {m}");
        assert_ne!(
            bits(&pd),
            bits(&base),
            "seed {seed}: the noise changes the run"
        );
        runs.push(bits(&pd));
        if seed == 1 {
            assert_eq!(
                bits(&track(&sc, Mode::Pd)),
                bits(&pd),
                "same seed, same run"
            );
            assert_eq!(
                bits(&track(&sc, Mode::OpenLoop)),
                bits(&track(&exact, Mode::OpenLoop)),
                "open loop reads no measurement"
            );
        }
    }
    assert_ne!(runs[0], runs[1], "another seed, another run");
}
