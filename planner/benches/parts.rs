//! Benchmarks of the planner's parts (`cargo bench -p planner --bench parts`):
//!
//! - `basis/lg_points/N`, `basis/lg_basis/N`: the N Legendre-Gauss points and weights, and
//!   the whole basis (points, barycentric weights, differentiation matrix), N = 50, 200.
//! - `transcription/{constraints,jacobian,hessian}/KxN`: one evaluation of the constraint
//!   values, the Jacobian values and the Lagrangian Hessian values of the paper scenario's
//!   min-time transcription at 50 LG points (5 segments × 10, the default mesh, and the
//!   paper's 1 × 50), at the spline guess, paper formulation; the Hessian with every
//!   multiplier 1 so each term is evaluated.
//! - `qp/first_sqp_qp/5x10`: one Clarabel solve of the first SQP QP of that problem
//!   (5 × 10) at the spline guess ([`planner::sqp::first_qp`]), the solver updated in place
//!   as in the SQP iterations (the active-set shortcut off).
//! - `qp/first_sqp_qp_active_set/5x10`: the same QP solved by the active-set shortcut with
//!   its own active set as the guess (the best case: one KKT factorization and the check).
//! - `pd_test/{supernodal,qdldl}/{pass,fail}/KxN`: one positive-definiteness test of the
//!   first SQP QP's P of the min-time problem at 50 (5 × 10) and 200 (40 × 5) LG points:
//!   the planner's test ([`planner::linalg::PdTest`], a supernodal Cholesky factorization) and
//!   QDLDL's unregularized LDLᵀ refactorization that it replaced (all pivots positive); `pass`
//!   with the shift the search found (P positive definite), `fail` with that shift taken off
//!   the diagonal again (not positive definite: the planner's test stops at the first
//!   non-positive pivot, QDLDL's factorization runs to the end).
//! - `ldlt/{supernodal,qdldl}/{amd,block}/Kx10`: one numeric LDLᵀ factorization (with the
//!   inertia) of a transcription-shaped KKT matrix [H + δI, Jᵀ; J, −εI] of K = 5 and 20
//!   segments of 10 nodes, 9 variables and 6 constraint rows per node and the final time
//!   last (H a dense block per node plus the final time's row and column; each row on its
//!   node's variables, on one state at every node of its segment and at the previous
//!   segment's last node, and on the final time; random values, ε = 10⁻⁸): the planner's
//!   [`planner::linalg::SupernodalLdlt`] and QDLDL's refactorization
//!   ([`planner::linalg::QdldlLdlt`]), each in AMD order and in the block order (segment by
//!   segment its variables then its rows, the final time last).
//! - `sqp/joint_spline/N20`: one whole SQP solve of the paper's joint objective at 20 LG
//!   points (2 × 10) from the spline guess ([`planner::plan_setup`]: no coarse warm start).
//!
//! Sample sizes are small (10) so the whole run takes a few minutes.

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use model::{Formulation, Scenario};
use planner::gpm::{LgBasis, lg_points};
use planner::nlp::Nlp;
use planner::{GuessChoice, PlanOptions, PlanSetup, plan_setup, sqp};

/// The paper scenario's setup for `objective` at `nodes` LG points in `segments` segments,
/// spline guess, paper formulation.
fn paper_setup(objective: &str, nodes: usize, segments: usize) -> PlanSetup {
    let opts = PlanOptions {
        objective: Some(objective.into()),
        guess: Some(GuessChoice::Spline),
        nodes: Some(nodes),
        segments: Some(segments),
        formulation: Some(Formulation::Paper),
        ..Default::default()
    };
    plan_setup(&Scenario::paper(), &opts).expect("the paper scenario sets up")
}

fn basis(c: &mut Criterion) {
    let mut g = c.benchmark_group("basis");
    for n in [50, 200] {
        g.bench_function(format!("lg_points/{n}"), |b| {
            b.iter(|| lg_points(black_box(n)));
        });
        g.bench_function(format!("lg_basis/{n}"), |b| {
            b.iter(|| LgBasis::new(black_box(n)));
        });
    }
    g.finish();
}

fn transcription(c: &mut Criterion) {
    let mut g = c.benchmark_group("transcription");
    for (segments, per) in [(5, 10), (1, 50)] {
        let s = paper_setup("min-time", segments * per, segments);
        let tr = &s.transcription;
        let z = &s.z0;
        let (m_eq, m_in) = (tr.m_eq(), tr.m_ineq());
        let mut c_eq = vec![0.0; m_eq];
        let mut g_in = vec![0.0; m_in];
        let mut jac = vec![0.0; tr.jacobian_pattern().len()];
        let mut hess = vec![0.0; tr.hessian_pattern().len()];
        let y = vec![1.0; m_eq + m_in];
        eprintln!(
            "transcription {segments}x{per}: {} variables, {m_eq} equalities, {m_in} \
             inequalities, {} Jacobian and {} Hessian entries",
            tr.n(),
            jac.len(),
            hess.len()
        );
        let mesh = format!("{segments}x{per}");
        g.bench_function(format!("constraints/{mesh}"), |b| {
            b.iter(|| tr.constraints(black_box(z), &mut c_eq, &mut g_in));
        });
        g.bench_function(format!("jacobian/{mesh}"), |b| {
            b.iter(|| tr.jacobian_values(black_box(z), &mut jac));
        });
        g.bench_function(format!("hessian/{mesh}"), |b| {
            b.iter(|| tr.hessian_values(black_box(z), 1.0, &y, &mut hess));
        });
    }
    g.finish();
}

fn qp(c: &mut Criterion) {
    let mut g = c.benchmark_group("qp");
    g.measurement_time(Duration::from_secs(5));
    // Clarabel alone (shortcut off) on the first SQP QP of the min-time problem; the shortcut
    // on the first QP at the joint objective's SQP solution, whose active set is the settled
    // one of the late iterations (on the first QP from the guess the shortcut fails and hands
    // over to Clarabel; at the min-time solution Clarabel fails on that QP numerically)
    let mut min_time = paper_setup("min-time", 50, 5);
    min_time.settings.qp.active_set_max_factorizations = 0;
    let mut joint = paper_setup("joint", 50, 5);
    let res = sqp::solve(&joint.transcription, &joint.z0, &joint.settings).expect("solve");
    assert!(res.status.is_success(), "joint N = 50: {}", res.status);
    joint.z0.clone_from(&res.z);
    for (name, s) in [
        ("first_sqp_qp", &min_time),
        ("qp_at_solution_active_set", &joint),
    ] {
        let by_shortcut = s.settings.qp.active_set_max_factorizations > 0;
        let mut qp = sqp::first_qp(&s.transcription, &s.z0, &s.settings).expect("QP");
        let first = qp.solve();
        assert!(first.status.is_usable(), "{name}: {:?}", first.status);
        let again = qp.solve();
        assert!(again.status.is_usable(), "{name}: {:?}", again.status);
        assert_eq!(again.by_active_set, by_shortcut, "{name}");
        eprintln!(
            "{name} (5x10): {} variables, {} rows, {:?} in {} interior-point iterations and {} \
             KKT factorizations, P shifted by {:e}; again: {} interior-point iterations, {} \
             KKT factorizations",
            qp.n(),
            qp.m(),
            first.status,
            first.iterations,
            first.kkt_factorizations,
            qp.shift,
            again.iterations,
            again.kkt_factorizations
        );
        g.bench_function(format!("{name}/5x10"), |b| b.iter(|| black_box(qp.solve())));
    }
    g.finish();
}

fn pd_test(c: &mut Criterion) {
    use clarabel::algebra::CscMatrix;
    use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};
    let mut g = c.benchmark_group("pd_test");
    for (nodes, segments) in [(50, 5), (200, 40)] {
        let s = paper_setup("min-time", nodes, segments);
        let qp = sqp::first_qp(&s.transcription, &s.z0, &s.settings).expect("QP");
        assert!(qp.shift > 0.0, "a shifted P");
        let (pattern, pass) = qp.p();
        let n = pattern.n;
        // the diagonal is the last stored entry of each column of the upper triangle
        let mut fail = pass.to_vec();
        for j in 0..n {
            fail[pattern.colptr[j + 1] - 1] -= qp.shift;
        }
        let mut test = planner::linalg::PdTest::new(pattern.clone());
        assert!(test.is_positive_definite(pass));
        assert!(
            !test.is_positive_definite(&fail),
            "N = {nodes}: P without its shift"
        );
        let mut ldl = QDLDLFactorisation::new(
            &CscMatrix::new(
                n,
                n,
                pattern.colptr.clone(),
                pattern.rowval.clone(),
                pass.to_vec(),
            ),
            Some(QDLDLSettings {
                regularize_enable: false,
                ..QDLDLSettings::default()
            }),
        )
        .expect("QDLDL");
        let all: Vec<usize> = (0..pattern.nnz()).collect();
        let mut qdldl_pd = |nz: &[f64]| {
            ldl.update_values(&all, nz);
            ldl.refactor().is_ok()
                && ldl.positive_inertia() == n
                && ldl.D.iter().all(|d| d.is_finite() && *d > 0.0)
        };
        assert!(qdldl_pd(pass) && !qdldl_pd(&fail));
        eprintln!(
            "pd_test {segments}x{}: P {n} x {n}, {} stored entries, shift {:e}",
            nodes / segments,
            pattern.nnz(),
            qp.shift
        );
        let mesh = format!("{segments}x{}", nodes / segments);
        for (case, nz) in [("pass", pass), ("fail", &fail[..])] {
            g.bench_function(format!("supernodal/{case}/{mesh}"), |b| {
                b.iter(|| black_box(test.is_positive_definite(black_box(nz))));
            });
            g.bench_function(format!("qdldl/{case}/{mesh}"), |b| {
                b.iter(|| black_box(qdldl_pd(black_box(nz))));
            });
        }
    }
    g.finish();
}

/// The transcription-shaped KKT matrix of `segments` × `nodes` nodes (see the module
/// documentation): its upper-triangle pattern, the stored values, the block order and the
/// dimensions (n_H, m).
fn transcription_kkt(
    segments: usize,
    nodes: usize,
) -> (
    planner::linalg::CscPattern,
    Vec<f64>,
    Vec<usize>,
    usize,
    usize,
) {
    let (nvar, ncon, nstate) = (9, 6, 6);
    let nh = segments * nodes * nvar + 1;
    let m = segments * nodes * ncon;
    let (tf, n) = (nh - 1, nh + m);
    let var = |k: usize, i: usize, v: usize| (k * nodes + i) * nvar + v;
    let row = |k: usize, i: usize, c: usize| nh + (k * nodes + i) * ncon + c;
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut rand = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    // (upper row, column, value), and each variable's off-diagonal sum for its diagonal
    let mut entries = Vec::new();
    let mut off = vec![0.0; nh];
    let push = |i: usize, j: usize, v: f64, entries: &mut Vec<(usize, usize, f64)>| {
        entries.push((i.min(j), i.max(j), v));
    };
    for k in 0..segments {
        for i in 0..nodes {
            for v in 0..nvar {
                for w in 0..v {
                    let x = rand();
                    off[var(k, i, v)] += x.abs();
                    off[var(k, i, w)] += x.abs();
                    push(var(k, i, w), var(k, i, v), x, &mut entries);
                }
                let x = 0.1 * rand();
                off[var(k, i, v)] += x.abs();
                off[tf] += x.abs();
                push(var(k, i, v), tf, x, &mut entries);
            }
            for c in 0..ncon {
                let r = row(k, i, c);
                for v in 0..nvar {
                    push(var(k, i, v), r, rand(), &mut entries);
                }
                let s = c % nstate;
                for i2 in (0..nodes).filter(|&i2| i2 != i) {
                    push(var(k, i2, s), r, rand(), &mut entries);
                }
                if k > 0 {
                    push(var(k - 1, nodes - 1, s), r, rand(), &mut entries);
                }
                push(tf, r, rand(), &mut entries);
                push(r, r, -1e-8, &mut entries);
            }
        }
    }
    for (j, o) in off.iter().enumerate() {
        push(j, j, o + 0.5, &mut entries);
    }
    let coords: Vec<(usize, usize)> = entries.iter().map(|&(i, j, _)| (i, j)).collect();
    let pattern = planner::linalg::CscPattern::new(n, n, &coords);
    let vals: Vec<f64> = entries.iter().map(|e| e.2).collect();
    let mut nz = vec![0.0; pattern.nnz()];
    pattern.scatter(&vals, &mut nz);
    let mut order = Vec::with_capacity(n);
    for k in 0..segments {
        for i in 0..nodes {
            order.extend((0..nvar).map(|v| var(k, i, v)));
        }
        for i in 0..nodes {
            order.extend((0..ncon).map(|c| row(k, i, c)));
        }
    }
    order.push(tf);
    (pattern, nz, order, nh, m)
}

fn ldlt(c: &mut Criterion) {
    use planner::linalg::{Inertia, Ordering, QdldlLdlt, SupernodalLdlt};
    let mut g = c.benchmark_group("ldlt");
    for segments in [5, 20] {
        let (pattern, nz, order, nh, m) = transcription_kkt(segments, 10);
        let expected = Inertia {
            positive: nh,
            negative: m,
            zero: 0,
        };
        let mesh = format!("{segments}x10");
        for (name, ordering) in [("amd", Ordering::Amd), ("block", Ordering::Given(order))] {
            let mut ours = SupernodalLdlt::new(&pattern, ordering.clone()).unwrap();
            let mut qdldl = QdldlLdlt::new(&pattern, ordering).unwrap();
            assert_eq!(ours.factor(&nz), Some(expected), "{mesh} {name}");
            assert_eq!(qdldl.factor(&nz), Some(expected), "{mesh} {name}");
            eprintln!(
                "ldlt {mesh} {name}: {} x {}, {} stored entries, {} entries of L, {} \
                 supernodes",
                pattern.n,
                pattern.n,
                pattern.nnz(),
                ours.factor_nnz(),
                ours.supernodes()
            );
            g.bench_function(format!("supernodal/{name}/{mesh}"), |b| {
                b.iter(|| black_box(ours.factor(black_box(&nz))));
            });
            g.bench_function(format!("qdldl/{name}/{mesh}"), |b| {
                b.iter(|| black_box(qdldl.factor(black_box(&nz))));
            });
        }
    }
    g.finish();
}

fn sqp_solve(c: &mut Criterion) {
    let s = paper_setup("joint", 20, 2);
    let res = sqp::solve(&s.transcription, &s.z0, &s.settings).expect("solve");
    assert!(res.status.is_success(), "joint N = 20: {}", res.status);
    eprintln!(
        "SQP joint N = 20 (2x10, spline): {} in {} iterations, {} QPs, {:.3} s",
        res.status, res.stats.n_iter, res.stats.n_qp, res.stats.total_time_s
    );
    let mut g = c.benchmark_group("sqp");
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("joint_spline/N20", |b| {
        b.iter(|| sqp::solve(&s.transcription, black_box(&s.z0), &s.settings).expect("solve"));
    });
    g.finish();
}

criterion_group! {
    name = parts;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = basis, transcription, qp, pd_test, ldlt, sqp_solve
}
criterion_main!(parts);
