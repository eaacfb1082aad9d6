//! Adaptive mesh refinement (`planner.mesh = "adaptive"`) on the paper scenario's joint
//! plan: it meets `mesh_tol = 1e-6` on fewer LG points than a uniform mesh of as many
//! points reaches (docs/NUMERICS.md, "Adaptive mesh refinement", has both measured), and a
//! fixed mesh is never refined.
//!
//! `cargo test --release -p planner --test mesh_refinement -- --nocapture` prints the
//! rounds.

use model::{MeshKind, Scenario};
use planner::{Plan, PlanOptions, RefinementEnd, WarmStart, plan};

fn joint(mesh: MeshKind, nodes: Option<usize>, segments: Option<usize>) -> Plan {
    let opts = PlanOptions {
        objective: Some("joint".into()),
        mesh_kind: Some(mesh),
        mesh_tol: Some(1e-6),
        nodes,
        segments,
        ..Default::default()
    };
    let p = plan(&Scenario::paper(), &opts).expect("plan");
    assert!(p.status.is_success(), "{}", p.status);
    p
}

#[test]
fn adaptive_refinement_meets_1e_6_on_fewer_points_than_a_uniform_mesh() {
    let fixed = joint(MeshKind::Fixed, None, None);
    assert!(fixed.refinement.is_none());
    let a = joint(MeshKind::Adaptive, None, None);
    let r = a.refinement.as_ref().expect("refined");
    for m in &r.rounds {
        println!(
            "{:>4} points {:>3} segments  {:>4} iterations  max_ode_error {:.2e}  {}",
            m.nodes, m.segments, m.iterations, m.max_ode_error, m.status
        );
    }
    assert_eq!(r.end, RefinementEnd::Met, "{r:?}");
    assert!(a.max_ode_error <= 1e-6, "{}", a.max_ode_error);
    assert!(r.resolves() >= 1);
    assert_eq!(a.nodes, r.rounds.last().expect("a round").nodes);
    assert!(matches!(a.warm_start, WarmStart::Refinement { .. }));
    // the first round is the fixed mesh's plan
    assert_eq!(r.rounds[0].nodes, fixed.nodes);
    assert_eq!(
        r.rounds[0].max_ode_error.to_bits(),
        fixed.max_ode_error.to_bits()
    );
    // the same J to the solver's tolerance
    assert!((a.cost - fixed.cost).abs() < 1e-3 * fixed.cost);
    // and a flatter Hamiltonian: the splits at the obstacle contacts shrink its jumps
    // (measured 1.7e-2 -> 6.3e-3)
    println!(
        "H spread: fixed {:.2e}, adaptive {:.2e}",
        fixed.hamiltonian_spread(),
        a.hamiltonian_spread()
    );
    assert!(a.hamiltonian_spread() < fixed.hamiltonian_spread() / 2.0);
    // uniform meshes of as many points, in segments of 10 and of about 20, stay above it
    for k in [a.nodes / 10, a.nodes / 20] {
        let u = joint(MeshKind::Fixed, Some(a.nodes), Some(k));
        println!(
            "uniform {} points in {k} segments: max_ode_error {:.2e}",
            u.nodes, u.max_ode_error
        );
        assert!(u.max_ode_error > 1e-6, "{k} segments: {}", u.max_ode_error);
    }
}
