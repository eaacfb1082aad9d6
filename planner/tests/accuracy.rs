//! The ODE error estimate of plans on the paper scenario (`planner::gpm::mesh_error`,
//! `Plan::max_ode_error`): small for a converged plan, falling as the segments grow, and
//! orders of magnitude larger for a plan with one node moved off its trajectory.
//!
//! The table of docs/NUMERICS.md ("Error of the continuous solution"):
//! `cargo test --release -p planner --test accuracy -- --nocapture`.

use model::{Formulation, Scenario};
use planner::gpm::{ContinuousSolution, mesh_error};
use planner::{Plan, PlanOptions, plan, plan_dynamics};

/// The paper formulation on 5 segments of `per_segment` LG points.
fn plan_on(sc: &Scenario, objective: &str, per_segment: usize) -> Plan {
    let opts = PlanOptions {
        objective: Some(objective.into()),
        nodes: Some(5 * per_segment),
        segments: Some(5),
        formulation: Some(Formulation::Paper),
        ..Default::default()
    };
    let p = plan(sc, &opts).expect("plan");
    assert!(
        p.status.is_success(),
        "{objective} n {per_segment}: {}",
        p.status
    );
    p
}

/// 5 segments of 6, 8, 10, 12 points: the estimate of the joint plan falls by at least 10x
/// from 6 to 12 (and every plan's estimate is the one `mesh_error` gives with the
/// scenario's dynamics); the min-time plan's is printed, not asserted (a bang-bang thrust:
/// the estimate sees the switches, which no polynomial resolves).
#[test]
fn the_estimate_falls_as_the_segments_grow() {
    let sc = Scenario::paper();
    let dynamics = plan_dynamics(&sc);
    println!("| points per segment | N | joint max_ode_error | min-time max_ode_error |");
    println!("|---|---|---|---|");
    let mut joint = Vec::new();
    for n in [6, 8, 10, 12] {
        let j = plan_on(&sc, "joint", n);
        let t = plan_on(&sc, "min-time", n);
        for p in [&j, &t] {
            let e = mesh_error(&p.solution, &dynamics).expect("finite");
            assert_eq!(e.max.to_bits(), p.max_ode_error.to_bits());
            assert_eq!(e.per_segment, p.segment_ode_errors);
            assert_eq!(e.per_segment.len(), 5);
        }
        println!(
            "| {n} | {} | {:.3e} | {:.3e} |",
            5 * n,
            j.max_ode_error,
            t.max_ode_error
        );
        joint.push(j.max_ode_error);
    }
    let (first, last) = (joint[0], joint[joint.len() - 1]);
    assert!(last < first / 10.0, "joint: {joint:?}");
    assert!(first < 1e-2, "joint at 6 points: {first}");
}

/// Moving one interior LG state of a converged joint plan by 0.1 m in x (the middle one of
/// a segment, each segment in turn) raises that segment's estimate at least 5x, and by
/// orders of magnitude (at least 1000x) where the plan is smooth (the segment with the
/// smallest estimate); the other segments keep theirs.
#[test]
fn a_moved_node_raises_the_estimate_by_orders_of_magnitude() {
    let sc = Scenario::paper();
    let p = plan_on(&sc, "joint", 10);
    let dynamics = plan_dynamics(&sc);
    let mesh = p.solution.mesh().clone();
    let values = planner::gpm::NodeValues {
        tf_s: p.solution.tf_s,
        seg_states: p.solution.seg_states.clone(),
        seg_controls: (0..mesh.segments())
            .map(|s| p.solution.node_u[mesh.first(s)..mesh.first(s) + mesh.points()[s]].to_vec())
            .collect(),
        x_final: p.solution.x_final.clone(),
    };
    let same = mesh_error(&ContinuousSolution::new(&values), &dynamics).expect("finite");
    assert_eq!(same.per_segment, p.segment_ode_errors);
    let smoothest = (0..mesh.segments())
        .min_by(|&a, &b| same.per_segment[a].total_cmp(&same.per_segment[b]))
        .expect("segments");
    for k in 0..mesh.segments() {
        let mut v = values.clone();
        v.seg_states[k][mesh.points()[k] / 2][0] += 0.1;
        let moved = mesh_error(&ContinuousSolution::new(&v), &dynamics).expect("finite");
        let ratio = moved.per_segment[k] / same.per_segment[k];
        println!(
            "segment {k}: {:.3e} -> {:.3e} ({ratio:.1e}x)",
            same.per_segment[k], moved.per_segment[k]
        );
        assert!(ratio > 5.0, "segment {k}: {same:?} -> {moved:?}");
        if k == smoothest {
            assert!(ratio > 1000.0, "segment {k}: {same:?} -> {moved:?}");
        }
        for s in (0..mesh.segments()).filter(|&s| s != k) {
            assert_eq!(
                moved.per_segment[s].to_bits(),
                same.per_segment[s].to_bits()
            );
        }
    }
}
