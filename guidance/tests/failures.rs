//! Replans that fail, and the loop's determinism.

use guidance::{GuidedRun, PlannerReplanner, Replan, ReplanFailure, Replanner};
use model::{Scenario, State, Trajectory};
use tracker::Mode;

use crate::common::{first_plan, guided, tracked};

/// Fails every replan, recording the times it was asked.
struct AlwaysFails(Vec<f64>);

impl Replanner for AlwaysFails {
    fn replan(&mut self, t_s: f64, _: &State, _: &Trajectory) -> Result<Replan, ReplanFailure> {
        self.0.push(t_s);
        Err(ReplanFailure {
            status: "forced".into(),
            reason: "a test".into(),
            solve_time_s: 0.0,
            iterations: 0,
        })
    }
}

/// The planner's replanner, made to fail on the replans whose index is in `fail`.
struct FailsOn {
    inner: PlannerReplanner,
    fail: Vec<usize>,
    calls: usize,
}

impl Replanner for FailsOn {
    fn replan(
        &mut self,
        t_s: f64,
        fix: &State,
        in_force: &Trajectory,
    ) -> Result<Replan, ReplanFailure> {
        let k = self.calls;
        self.calls += 1;
        if self.fail.contains(&k) {
            return AlwaysFails(Vec::new()).replan(t_s, fix, in_force);
        }
        self.inner.replan(t_s, fix, in_force)
    }
}

fn paper_joint() -> (Scenario, Trajectory) {
    let mut sc = Scenario::paper();
    sc.sim.current_mps = [0.0, 0.2];
    sc.sim.hydro_scale = 0.8;
    let plan = first_plan(&Scenario::paper(), Some("joint"));
    (sc, plan)
}

#[test]
fn a_loop_whose_replans_all_fail_flies_the_pd_run_bit_for_bit() {
    let (mut sc, plan) = paper_joint();
    sc.guidance.ki = [0.0; 3];
    let mut never = AlwaysFails(Vec::new());
    let run = crate::common::guided_settle(&sc, &plan, &mut never, 0.0);
    let pd = tracked(&sc, &plan, Mode::Pd);
    assert_eq!(
        run.track.samples, pd.samples,
        "the same run, sample for sample"
    );
    assert_eq!(run.track.metrics.mode, Mode::Replan);
    // asked every period while at least min_remaining_s of the plan was left
    let period = sc.guidance.replan_period_s;
    let expected = ((plan.t_end_s() - sc.guidance.min_remaining_s) / period).floor() as usize;
    assert_eq!(never.0.len(), expected, "{:?}", never.0);
    assert!((never.0[0] - period).abs() < 1e-9 && (never.0[1] - 2.0 * period).abs() < 1e-9);
    assert_eq!(run.replans.len(), expected);
    assert_eq!(run.failures(), expected);
    assert!(
        run.replans
            .iter()
            .all(|r| r.status == "forced" && r.tf_s.is_nan())
    );
    assert_eq!(run.trajectories, vec![plan]);
}

#[test]
fn a_failed_replan_leaves_the_vehicle_on_the_plan_before_and_is_reported() {
    let (sc, plan) = paper_joint();
    let mut replanner = FailsOn {
        inner: PlannerReplanner::new(&sc, "joint"),
        fail: vec![2, 3],
        calls: 0,
    };
    let run = guided(&sc, &plan, &mut replanner);
    let r = &run.replans;
    assert!(r.len() > 5, "{} replans", r.len());
    assert!(r[0].accepted() && r[1].accepted(), "{:?}", &r[..2]);
    for k in [2, 3] {
        assert_eq!(r[k].status, "forced");
        assert!(!r[k].accepted());
        // the reference in force is the one the last good replan gave
        assert_eq!(r[k].t_end_s.to_bits(), r[1].t_end_s.to_bits());
    }
    assert!(r[4].accepted(), "{:?}", r[4]);
    assert_eq!(run.failures(), 2);
    assert_eq!(run.trajectories.len(), 1 + r.len() - 2);
    // the run completes: to the final reference's end plus the settling
    let last = run.track.samples.last().expect("samples");
    let end = r.last().expect("a replan").t_end_s + crate::common::SETTLE_S;
    assert!((last.t_s - end).abs() <= 0.011, "{} vs {end}", last.t_s);
    assert_eq!(run.track.metrics.n_collisions(), 0);
}

fn strip_times(run: &GuidedRun) -> GuidedRun {
    let mut r = run.clone();
    for rec in &mut r.replans {
        rec.solve_time_s = 0.0;
    }
    r
}

#[test]
fn the_loop_is_deterministic() {
    let (mut sc, plan) = paper_joint();
    sc.sim.noise_position_m = 0.02;
    sc.sim.noise_velocity_mps = 0.01;
    sc.sim.noise_seed = 7;
    let run = |sc: &Scenario| guided(sc, &plan, &mut PlannerReplanner::new(sc, "joint"));
    let (a, b) = (run(&sc), run(&sc));
    assert!(a.replans.iter().filter(|r| r.accepted()).count() > 5);
    // bit for bit but the wall times
    assert_eq!(strip_times(&a), strip_times(&b));
    sc.sim.noise_seed = 8;
    let c = run(&sc);
    assert_ne!(
        a.track.samples, c.track.samples,
        "another seed, another run"
    );
}

/// With `latency_s`, a replan's trajectory replaces the reference that long after its fix,
/// planned from the fix carried to that time: the vehicle flies the plan in force
/// meanwhile, and the loop still arrives.
#[test]
fn a_replan_is_flown_its_latency_after_its_fix() {
    let (mut sc, plan) = paper_joint();
    sc.guidance.latency_s = 0.5;
    let run = guided(&sc, &plan, &mut PlannerReplanner::new(&sc, "joint"));
    let first = &run.replans[0];
    assert!(
        first.accepted() && (first.t_s - 2.0).abs() < 1e-9,
        "{first:?}"
    );
    let (old, new) = (&run.trajectories[0], &run.trajectories[1]);
    assert!(
        (new.t_start_s() - 2.5).abs() < 1e-9,
        "planned from when it is flown"
    );
    let at = |t: f64| {
        run.track
            .samples
            .iter()
            .find(|s| (s.t_s - t).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no sample at {t} s"))
    };
    let close = |a: &State, b: &State| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    for t in [2.0, 2.25, 2.49] {
        assert!(
            close(&at(t).reference, &old.sample(t).0),
            "t = {t} s: still the plan"
        );
        assert!(!close(&at(t).reference, &new.sample(t).0), "t = {t} s");
    }
    for t in [2.5, 3.0] {
        assert!(
            close(&at(t).reference, &new.sample(t).0),
            "t = {t} s: the replan"
        );
    }
    let end = run.track.metrics.terminal();
    assert!(end.pos_err_m < 0.1, "{} m", end.pos_err_m);
    assert_eq!(run.track.metrics.n_collisions(), 0);
}
