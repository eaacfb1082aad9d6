//! Costate estimates (`GpmTranscription::costates`) against analytic costates, with both
//! NLP solvers, and the Hamiltonian checks on the paper scenario.
//!
//! The tables of docs/NUMERICS.md ("Costates and the Hamiltonian"):
//! `cargo test --release -p planner --test costates -- --nocapture --test-threads 1`.

use std::time::Duration;

use model::{Formulation, Scenario, SolverKind};
use planner::gpm::samples::ScalarTransfer;
use planner::gpm::{
    AuvDynamics, Costates, Dynamics, FinalTime, GpmTranscription, Mesh, NodeValues, OcpProblem,
};
use planner::ipm::IpmSettings;
use planner::nlp::Nlp;
use planner::sqp::{SqpResult, SqpSettings, SqpStatus};
use planner::{PlanOptions, plan_setup};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Solver {
    Sqp,
    Ipm,
}

const SOLVERS: [Solver; 2] = [Solver::Sqp, Solver::Ipm];

/// Solves `t` from `z0` to `tol` with `solver`; asserts convergence.
fn solve<D: Dynamics>(t: &GpmTranscription<D>, z0: &[f64], solver: Solver, tol: f64) -> SqpResult {
    let r = match solver {
        Solver::Sqp => {
            let mut s = SqpSettings::default();
            s.termination.tol = tol;
            planner::sqp::solve(t, z0, &s)
        }
        Solver::Ipm => {
            let s = IpmSettings {
                tol,
                ..IpmSettings::default()
            };
            planner::ipm::solve_warm(t, z0, None, &s)
        }
    }
    .expect("solve");
    assert_eq!(r.status, SqpStatus::Converged, "{solver:?}");
    r
}

fn costates<D: Dynamics>(t: &GpmTranscription<D>, r: &SqpResult) -> Costates {
    t.costates(&r.z, &r.y_eq).expect("finite costates")
}

/// The LG-point times of every segment (segment-major).
fn node_times<D: Dynamics>(t: &GpmTranscription<D>, tf: f64) -> Vec<f64> {
    (0..t.segments())
        .flat_map(|k| t.node_times(tf, k))
        .collect()
}

// ---------------------------------------------------------------------------------------
// ScalarTransfer: ẋ = a x + u, x(0) = 1, x(1) = 0, min ∫u²; λ = −2u* = 2c e^{−at},
// H = u² + λ(a x + u) = 2ac − c² (its value at t = 0).

const A: f64 = 2.0;

/// The scalar transfer with the state bounded by ±5 (x_scale 5) and the cost scaled by
/// 1/3, so the mapping's scale factors are not 1.
fn scalar(mesh: Mesh) -> GpmTranscription<ScalarTransfer> {
    let mut p = ScalarTransfer { a: A }.problem();
    p.x_lb = vec![-5.0];
    p.x_ub = vec![5.0];
    GpmTranscription::new(p, mesh, 1.0, 3.0).expect("transcription")
}

fn scalar_c() -> f64 {
    2.0 * A / (1.0 - (-2.0 * A).exp())
}

fn scalar_lambda(t: f64) -> f64 {
    -2.0 * ScalarTransfer { a: A }.u_star(t)
}

fn scalar_h() -> f64 {
    let c = scalar_c();
    2.0 * A * c - c * c
}

/// Errors of a scalar-transfer solve on `mesh`: (max node |λ − λ*|, max segment-end
/// |λ − λ*|, |mean H − H*|, H spread, max min-principle gap).
fn scalar_errors(mesh: Mesh, solver: Solver) -> (f64, f64, f64, f64, f64) {
    let t = scalar(mesh);
    let r = solve(&t, &vec![0.0; t.n()], solver, 1e-11);
    let c = costates(&t, &r);
    let times = node_times(&t, 1.0);
    let node = c
        .node_lambda
        .iter()
        .zip(&times)
        .map(|(l, &ti)| (l[0] - scalar_lambda(ti)).abs())
        .fold(0.0, f64::max);
    let ends = t.mesh().bounds_s(1.0);
    let end = c
        .seg_end_lambda
        .iter()
        .zip(&ends[1..])
        .map(|(l, &te)| (l[0] - scalar_lambda(te)).abs())
        .fold(0.0, f64::max);
    (
        node,
        end,
        (c.mean_hamiltonian - scalar_h()).abs(),
        c.hamiltonian_spread(),
        c.max_min_principle_gap(),
    )
}

/// The costate of the scalar transfer converges spectrally with N on one segment (by at
/// least 1e8 from N = 3 to N = 12, to below 1e-8 at N = 15; the costate is about 8 at
/// t = 0), on multi-segment meshes too; H is constant and the minimum principle holds to the
/// solver's tolerance. Both solvers give the same costates (the sign of their multipliers is
/// the same).
#[test]
fn scalar_transfer_costates_converge_spectrally() {
    println!(
        "| N | mesh | solver | max node λ error | max end λ error | mean H error | H spread | max gap |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut single = Vec::new();
    for n in 3..=15 {
        let e = scalar_errors(Mesh::split(n, 1).expect("mesh"), Solver::Sqp);
        println!(
            "| {n} | 1 × {n} | Sqp | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            e.0, e.1, e.2, e.3, e.4
        );
        single.push(e);
    }
    let (e3, e12, e15) = (single[0], single[9], single[12]);
    assert!(e12.0 * 1e8 < e3.0, "N = 3: {e3:?}, N = 12: {e12:?}");
    assert!(e15.0 < 1e-8 && e15.1 < 1e-8 && e15.2 < 1e-8, "{e15:?}");
    for w in single.windows(2).take(7) {
        // about a decade per node before round-off
        assert!(w[1].0 < w[0].0 / 3.0, "{w:?}");
    }
    for (mesh, name) in [
        (Mesh::split(12, 3).expect("mesh"), "3 × 4"),
        (Mesh::new(vec![5, 4]).expect("mesh"), "5 + 4"),
        (Mesh::split(24, 3).expect("mesh"), "3 × 8"),
    ] {
        for solver in SOLVERS {
            let e = scalar_errors(mesh.clone(), solver);
            println!(
                "| {} | {name} | {solver:?} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
                mesh.total(),
                e.0,
                e.1,
                e.2,
                e.3,
                e.4
            );
            // 4 points per segment are about as accurate as 5 to 6 on one segment
            assert!(
                e.0 < 1e-3 && e.1 < 1e-3 && e.2 < 1e-3,
                "{name} {solver:?}: {e:?}"
            );
            assert!(e.4 < 1e-9, "{name} {solver:?}: {e:?}");
            if mesh.points()[0] == 8 {
                assert!(e.0 < 1e-8 && e.3 < 1e-8, "{name} {solver:?}: {e:?}");
            }
        }
    }
    // both solvers on one segment: the same costates to their tolerance
    for solver in SOLVERS {
        let e = scalar_errors(Mesh::split(12, 1).expect("mesh"), solver);
        assert!(e.0 < 1e-7 && e.1 < 1e-7 && e.3 < 1e-7, "{solver:?}: {e:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Double integrator, minimum time: ẋ1 = x2, ẋ2 = u, |u| ≤ 1, (0, 0) → (1, 0).
// tf = 2, u = +1 on [0, 1), −1 on (1, 2]; H = λ1 x2 + λ2 u ≡ −1 with λ̇1 = 0, λ̇2 = −λ1,
// λ2(1) = 0 (the switch) and H(0) = λ2(0) = −1: λ1 = −1, λ2 = t − 1, σ = λ2.

#[derive(Debug, Clone, Copy)]
struct DoubleIntegrator;

impl Dynamics for DoubleIntegrator {
    fn nx(&self) -> usize {
        2
    }
    fn nu(&self) -> usize {
        1
    }
    fn f(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = u[0];
    }
    fn jacobians(&self, _x: &[f64], _u: &[f64], jx: &mut [f64], ju: &mut [f64]) {
        jx.copy_from_slice(&[0.0, 1.0, 0.0, 0.0]);
        ju.copy_from_slice(&[0.0, 1.0]);
    }
    fn hessian_xx(&self, _x: &[f64], _u: &[f64], _l: &[f64], h: &mut [f64]) {
        h.iter_mut().for_each(|v| *v = 0.0);
    }
    fn jx_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 1)]
    }
    fn ju_pattern(&self) -> Vec<(usize, usize)> {
        vec![(1, 0)]
    }
}

/// The minimum-time transfer on two equal segments of `n` points, from a linear guess
/// over 3 s with u = 0 (tf scaled by 3 and the cost by 1/3). The state bounds (inactive)
/// are symmetric under time reversal (x1 → 1 − x1, x2 → x2, u → −u): x1 in [−1.5, 2.5],
/// x2 in [−3, 3], so the problem and the interior-point method's central path are too
/// (with x1 in [−2, 2] its costates are those of c = 3.9e-4 in the family below).
fn double_integrator(n: usize) -> (GpmTranscription<DoubleIntegrator>, Vec<f64>) {
    let p = OcpProblem {
        dynamics: DoubleIntegrator,
        x0: vec![0.0, 0.0],
        xf: vec![1.0, 0.0],
        x_lb: vec![-1.5, -3.0],
        x_ub: vec![2.5, 3.0],
        u_lb: vec![-1.0],
        u_ub: vec![1.0],
        final_time: FinalTime::Free {
            lb_s: 0.5,
            ub_s: 10.0,
        },
        w_time: 1.0,
        w_energy: 0.0,
        obstacles: Vec::new(),
    };
    let t = GpmTranscription::new(p, Mesh::split(2 * n, 2).expect("mesh"), 3.0, 3.0)
        .expect("transcription");
    let tf = 3.0;
    let bounds = t.mesh().bounds_s(tf);
    let seg_states = (0..2)
        .map(|k| {
            let mut v = vec![vec![bounds[k] / tf, 0.0]];
            v.extend(t.node_times(tf, k).iter().map(|&s| vec![s / tf, 0.0]));
            v
        })
        .collect();
    let values = NodeValues {
        tf_s: tf,
        seg_states,
        seg_controls: vec![vec![vec![0.0]; n]; 2],
        x_final: vec![1.0, 0.0],
    };
    let z0 = t.pack(&values).expect("pack");
    (t, z0)
}

/// The double integrator on two equal segments: tf = 2 and the bang-bang control exactly
/// (the states are polynomials on each segment), with both solvers. The multipliers of this
/// NLP are not unique: its 2n control bounds and 4n + 4 equality rows are all active on
/// 6n + 3 variables, so LICQ fails and the costates form a one-parameter family
/// λ1 = −1, λ2 = t − 1 + c, with |c| ≤ 1 − t_n (the last LG time of the first segment: σ = λ2
/// must keep its sign on each segment). Only c = 0 makes H continuous at the switch, which
/// the NLP does not impose (its switch is fixed at the segment boundary, so the stationarity
/// in the switching time that gives H continuity in the continuous problem is missing):
/// H = −1 + c on the first segment and −1 − c on the second, mean H = −1 exactly. The
/// interior-point method lands on the centre c = 0 (the problem is symmetric under time
/// reversal and so is its central path, [`double_integrator`]), the SQP on a vertex
/// |c| = 1 − t_n. Either way the
/// switching function has the sign that makes the control minimize H (σ < 0 where u = +1,
/// σ > 0 where u = −1) and the minimum-principle gap is 0.
#[test]
fn double_integrator_costates_are_the_analytic_family() {
    for n in [4, 6] {
        for solver in SOLVERS {
            let (t, z0) = double_integrator(n);
            let r = solve(&t, &z0, solver, 1e-10);
            let v = t.unpack(&r.z);
            assert!((v.tf_s - 2.0).abs() < 1e-7, "{solver:?} tf {}", v.tf_s);
            let c = costates(&t, &r);
            let times = node_times(&t, v.tf_s);
            let shift = c.node_lambda[0][1] - (times[0] - 1.0);
            let room = 1.0 - times[n - 1];
            let mut err: f64 = 0.0;
            let mut h_err: f64 = 0.0;
            for (i, &ti) in times.iter().enumerate() {
                let l = &c.node_lambda[i];
                err = err
                    .max((l[0] + 1.0).abs())
                    .max((l[1] - (ti - 1.0 + shift)).abs());
                let (sigma, u) = (c.switching[i][0], v.seg_controls[i / n][i % n][0]);
                assert!((sigma - l[1]).abs() < 1e-12);
                // the nodes next to the switch may have σ = 0 (the vertex of the family)
                let next_to_switch = i == n - 1 || i == n;
                let strict = if next_to_switch { -1e-7 } else { 0.05 };
                if i < n {
                    assert!(
                        sigma < -strict && u > 1.0 - 1e-6,
                        "{solver:?} {i}: {sigma} {u}"
                    );
                    h_err = h_err.max((c.hamiltonian[i] - (-1.0 + shift)).abs());
                } else {
                    assert!(
                        sigma > strict && u < -1.0 + 1e-6,
                        "{solver:?} {i}: {sigma} {u}"
                    );
                    h_err = h_err.max((c.hamiltonian[i] - (-1.0 - shift)).abs());
                }
            }
            for (l, te) in c.seg_end_lambda.iter().zip([1.0, 2.0]) {
                err = err
                    .max((l[0] + 1.0).abs())
                    .max((l[1] - (te - 1.0 + shift)).abs());
            }
            println!(
                "double integrator 2 × {n} {solver:?}: tf − 2 {:.1e}, c {shift:+.4e} (|c| ≤ {room:.4e}), λ error {err:.1e}, H error {h_err:.1e}, mean H + 1 {:.1e}, spread {:.3e}, max gap {:.1e}",
                v.tf_s - 2.0,
                c.mean_hamiltonian + 1.0,
                c.hamiltonian_spread(),
                c.max_min_principle_gap()
            );
            assert!(err < 1e-7 && h_err < 1e-7, "{solver:?}: {err} {h_err}");
            assert!(shift.abs() <= room + 1e-7, "{solver:?}: c {shift}");
            assert!((c.mean_hamiltonian + 1.0).abs() < 1e-8);
            assert!(c.max_min_principle_gap() < 1e-7, "{solver:?}");
            match solver {
                // the analytic costates λ1 = −1, λ2 = t − 1, H ≡ −1
                Solver::Ipm => assert!(shift.abs() < 1e-7 && c.hamiltonian_spread() < 1e-7),
                // a vertex of the family
                Solver::Sqp => assert!((shift.abs() - room).abs() < 1e-6, "{shift} {room}"),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Perturbation: a control moved off its value shows in the gap and in H at its node.

/// Moving one node's control (inside the bounds) with the same multipliers raises that
/// node's minimum-principle gap and the H spread by orders of magnitude: on the smooth
/// scalar transfer (gap w_e δ²) and on the bang-bang double integrator (gap |σ| δ).
#[test]
fn a_moved_control_breaks_the_minimum_principle() {
    for solver in SOLVERS {
        // scalar transfer, 2 × 8 points, the third node of the second segment moved by 0.1
        let t = scalar(Mesh::split(16, 2).expect("mesh"));
        let r = solve(&t, &vec![0.0; t.n()], solver, 1e-11);
        let base = costates(&t, &r);
        let node = 8 + 2;
        let mut v = t.unpack(&r.z);
        v.seg_controls[1][2][0] += 0.1;
        let moved = t
            .costates(&t.pack(&v).expect("pack"), &r.y_eq)
            .expect("finite");
        assert_eq!(moved.node_lambda, base.node_lambda);
        let (g0, g1) = (base.min_principle_gap[node], moved.min_principle_gap[node]);
        println!(
            "scalar {solver:?}: gap {g0:.1e} -> {g1:.1e}, spread {:.1e} -> {:.1e}",
            base.hamiltonian_spread(),
            moved.hamiltonian_spread()
        );
        // the gap is exactly w_e δ² = 1e-2 for an interior minimizer
        assert!((g1 - 1e-2).abs() < 1e-6, "{solver:?}: {g1}");
        assert!(g1 > 1e6 * g0.max(base.max_min_principle_gap() * base.hamiltonian_scale));
        assert!(moved.hamiltonian_spread() > 1e4 * base.hamiltonian_spread());
        for (i, (a, b)) in base
            .min_principle_gap
            .iter()
            .zip(&moved.min_principle_gap)
            .enumerate()
        {
            if i != node {
                assert_eq!(a.to_bits(), b.to_bits());
            }
        }
        // double integrator, 2 × 5 points: the second node's control of either segment
        // halved (1 -> 0.5 where σ < 0, −1 -> −0.5 where σ > 0)
        let n = 5;
        let (t, z0) = double_integrator(n);
        let r = solve(&t, &z0, solver, 1e-10);
        let base = costates(&t, &r);
        for k in 0..2 {
            let node = k * n + 1;
            let mut v = t.unpack(&r.z);
            let u0 = v.seg_controls[k][1][0];
            let u1 = if k == 0 { 0.5 } else { -0.5 };
            v.seg_controls[k][1][0] = u1;
            let moved = t
                .costates(&t.pack(&v).expect("pack"), &r.y_eq)
                .expect("finite");
            let sigma = base.switching[node][0];
            println!(
                "double integrator {solver:?} segment {k}: max gap {:.1e} -> {:.1e}, spread {:.1e} -> {:.1e}",
                base.max_min_principle_gap(),
                moved.max_min_principle_gap(),
                base.hamiltonian_spread(),
                moved.hamiltonian_spread()
            );
            // the gap is |σ| |Δu| from the bound
            let want = sigma.abs() * 0.5;
            let got = moved.min_principle_gap[node];
            assert!(
                (got - want).abs() < 1e-6 * want,
                "{solver:?} {k}: {got} vs {want}"
            );
            assert!(moved.max_min_principle_gap() > 1e-2);
            assert!(moved.max_min_principle_gap() > 1e4 * base.max_min_principle_gap());
            // H moves by σ Δu at that node (the SQP's H spread is not small to begin with:
            // its costates are a vertex of the family, see above)
            let dh = moved.hamiltonian[node] - base.hamiltonian[node];
            assert!((dh - sigma * (u1 - u0)).abs() < 1e-9, "{dh}");
        }
    }
}

/// Wrong lengths and non-finite inputs give `None`.
#[test]
fn bad_inputs_give_none() {
    let t = scalar(Mesh::split(6, 2).expect("mesh"));
    let z = vec![0.1; t.n()];
    let y = vec![0.2; t.m_eq()];
    assert!(t.costates(&z, &y).is_some());
    assert!(t.costates(&z[1..], &y).is_none());
    assert!(t.costates(&z, &y[1..]).is_none());
    let mut bad = y.clone();
    bad[3] = f64::NAN;
    assert!(t.costates(&z, &bad).is_none());
    let mut bad = z.clone();
    bad[0] = f64::INFINITY;
    assert!(t.costates(&bad, &y).is_none());
}

// ---------------------------------------------------------------------------------------
// The paper scenario.

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

/// The predicted jump of H at each LG point from its obstacle rows, Σ_o ν_o q̇_o
/// ([`paper_scenario_hamiltonian`]): ν_o the physical multiplier of the row q_o ≥ 0
/// (y / obj_scale, obj_scale = objective / J) and q̇_o = ∇q_o · (ẋ, ẏ) the rate of q_o along
/// the path at the point (negative while approaching the obstacle).
fn contact_jumps(t: &GpmTranscription<AuvDynamics>, r: &SqpResult) -> Vec<f64> {
    let cost_ref = t.physical_cost(&r.z).0 / t.objective(&r.z);
    let v = t.unpack(&r.z);
    let obstacles = &t.problem().obstacles;
    let mut f = vec![0.0; 6];
    let mut out = Vec::new();
    for k in 0..t.segments() {
        for (x, u) in v.seg_states[k][1..].iter().zip(&v.seg_controls[k]) {
            t.problem().dynamics.f(x, u, &mut f);
            let p = out.len();
            let jump: f64 = obstacles
                .iter()
                .enumerate()
                .map(|(o, e)| {
                    let g = e.shape().q_grad(x[0], x[1]);
                    r.y_ineq[p * obstacles.len() + o] * cost_ref * (g[0] * f[0] + g[1] * f[1])
                })
                .sum();
            out.push(jump);
        }
    }
    out
}

/// The paper scenario (paper formulation, 5 × 10 LG points, from the plan's initial point),
/// both objectives, both solvers. What holds (asserted): mean H = −w1 to the solver's
/// tolerance (the tf stationarity), the minimum principle at every node to the solver's
/// tolerance, H constant to 1e-3 on every segment that is neither the first nor the last
/// and has no obstacle contact, and the step of H across the contacts equal to the jumps
/// predicted below to 5 %. What does not: H over the whole path (spread 0.08 to 0.5,
/// printed). It is piecewise constant and jumps at the LG points where an obstacle row is
/// active, by the contact impulse ν times the node's approach rate q̇ (printed with the jumps
/// seen): the obstacles are enforced at the LG points only, so the path meets an obstacle at
/// a node with q̇ ≠ 0, where the continuous problem touches it tangentially (q̇ = 0, no
/// jump). Between the jumps H is off −w1 (tf stationarity fixes only the mean), after a jump
/// inside a segment it oscillates from node to node (a polynomial costate per segment
/// cannot jump), and in the first and the last segment it is off by the start and end
/// transients (the minimum-time plan switches its thrust bang-bang inside the last segment).
#[test]
fn paper_scenario_hamiltonian() {
    let sc = Scenario::paper();
    println!(
        "| objective | solver | tf (s) | mean H + w1 | H spread | quiet-segment spread | max gap | contact jumps (predicted) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for objective in ["min-time", "joint"] {
        let opts = PlanOptions {
            objective: Some(objective.into()),
            nodes: Some(50),
            segments: Some(5),
            formulation: Some(Formulation::Paper),
            ..Default::default()
        };
        let s = plan_setup(&sc, &opts).expect("setup");
        let t = &s.transcription;
        let w1 = sc.objective(objective).expect("objective").w1;
        for solver in [SolverKind::Sqp, SolverKind::Ipm] {
            let r = planner::plan::solve_nlp(
                solver,
                t,
                &s.z0,
                None,
                &s.settings,
                &s.ipm_settings,
                Duration::from_secs(60),
            )
            .expect("solve");
            assert_eq!(r.status, SqpStatus::Converged, "{objective} {solver:?}");
            let tf = t.unpack(&r.z).tf_s;
            let c = costates(t, &r);
            let jumps = contact_jumps(t, &r);
            // a contact: a node whose obstacle rows make H jump by more than 1e-3 w1
            let contact = |i: usize| jumps[i].abs() > 1e-3 * w1;
            let mesh = t.mesh();
            let mut quiet_spread: f64 = 0.0;
            let mut quiet = 0;
            let mut ranges = Vec::new();
            for k in 0..t.segments() {
                let nodes = mesh.first(k)..mesh.first(k) + mesh.points()[k];
                let h = &c.hamiltonian[nodes.clone()];
                let lo = h.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                ranges.push(format!("[{lo:.4}, {hi:.4}]"));
                if k > 0 && k + 1 < t.segments() && !nodes.clone().any(contact) {
                    quiet += 1;
                    quiet_spread = quiet_spread.max((hi - lo) / w1);
                }
            }
            let times = node_times(t, tf);
            let seen: Vec<String> = (0..jumps.len())
                .filter(|&i| contact(i))
                .map(|i| format!("{:+.4} at {:.1} s", jumps[i], times[i]))
                .collect();
            println!(
                "| {objective} | {solver:?} | {tf:.3} | {:.1e} | {:.3e} | {quiet_spread:.1e} ({quiet} segments) | {:.1e} | {} |",
                c.mean_hamiltonian + w1,
                c.hamiltonian_spread(),
                c.max_min_principle_gap(),
                seen.join(", ")
            );
            println!("   H per segment: {}", ranges.join(" "));
            // H before the first contact (from the second segment on: the first has the
            // start transient) and after the last one, medians (robust to the oscillation
            // after a jump and to the end transient), against the jumps predicted between
            let contacts: Vec<usize> = (0..jumps.len()).filter(|&i| contact(i)).collect();
            let (Some(&first), Some(&last)) = (contacts.first(), contacts.last()) else {
                panic!("{objective} {solver:?}: the paper plans touch obstacles");
            };
            let before = median(&c.hamiltonian[mesh.first(1)..first]);
            let after = median(&c.hamiltonian[last + 1..]);
            let predicted: f64 = jumps[first..=last].iter().sum();
            let miss = after - before - predicted;
            println!(
                "   H before contact {before:.5}, after {after:.5}: step {:+.5}, predicted {predicted:+.5}, miss {miss:+.1e}",
                after - before
            );
            assert!(
                (c.mean_hamiltonian + w1).abs() < 1e-6 * w1,
                "{objective} {solver:?}"
            );
            let gap_tol = if objective == "joint" { 1e-9 } else { 1e-4 };
            assert!(
                c.max_min_principle_gap() < gap_tol,
                "{objective} {solver:?}"
            );
            assert!(quiet >= 1 && quiet_spread < 1e-3, "{objective} {solver:?}");
            // measured at most 0.7 % of the step
            assert!(
                miss.abs() < 0.05 * predicted.abs(),
                "{objective} {solver:?}"
            );
        }
    }
}
