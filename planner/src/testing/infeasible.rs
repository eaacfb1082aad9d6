//! Infeasible problems: no point satisfies the constraints and bounds. A solver must not
//! report success; an infeasibility-detecting solver should report `Infeasible`.

use super::{DenseNlp, Expected, TestProblem};

/// The infeasible problems: a disk and a half-plane, two parallel lines, two concentric
/// circles, two disjoint circles, and a disk outside the bounds.
pub fn infeasible() -> Vec<TestProblem> {
    vec![
        disk_halfplane(),
        parallel_lines(),
        concentric_circles(),
        disjoint_circles(),
        disk_outside_bounds(),
    ]
}

/// The objective x₁² + x₂² of most of the problems here.
fn norm2() -> DenseNlp {
    DenseNlp::new(
        2,
        |x| x[0] * x[0] + x[1] * x[1],
        |x, g| {
            g[0] = 2.0 * x[0];
            g[1] = 2.0 * x[1];
        },
    )
}

/// min x₁² + x₂² s.t. x₁² + x₂² ≤ 1, x₁ + x₂ ≥ 3: on the disk x₁ + x₂ ≤ √2 < 3. The least
/// violation is at (1/√2, 1/√2) (nonlinear inequalities).
fn disk_halfplane() -> TestProblem {
    let nlp = norm2()
        .constraints(
            0,
            2,
            |x, _, g| {
                g[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
                g[1] = 3.0 - x[0] - x[1];
            },
            |x, j| {
                j[(0, 0)] = 2.0 * x[0];
                j[(0, 1)] = 2.0 * x[1];
                j[(1, 0)] = -1.0;
                j[(1, 1)] = -1.0;
            },
        )
        .hessian(|_, s, y, h| {
            h.add(0, 0, 2.0 * s + 2.0 * y[0]);
            h.add(1, 1, 2.0 * s + 2.0 * y[0]);
        });
    TestProblem {
        name: "disk_halfplane",
        nlp: Box::new(nlp),
        z0: vec![0.5, 0.5],
        expected: Expected::Infeasible,
    }
}

/// min x₁² + x₂² s.t. x₁ + x₂ = 1, x₁ + x₂ = 2: inconsistent linear equalities with
/// linearly dependent gradients.
fn parallel_lines() -> TestProblem {
    let nlp = norm2()
        .constraints(
            2,
            0,
            |x, c, _| {
                c[0] = x[0] + x[1] - 1.0;
                c[1] = x[0] + x[1] - 2.0;
            },
            |_, j| {
                for r in 0..2 {
                    j[(r, 0)] = 1.0;
                    j[(r, 1)] = 1.0;
                }
            },
        )
        .hessian(|_, s, _, h| {
            h.add(0, 0, 2.0 * s);
            h.add(1, 1, 2.0 * s);
        });
    TestProblem {
        name: "parallel_lines",
        nlp: Box::new(nlp),
        z0: vec![0.0, 0.0],
        expected: Expected::Infeasible,
    }
}

/// min x₁ + 2x₂ s.t. x₁² + x₂² = 1, x₁² + x₂² = 4: inconsistent nonlinear equalities whose
/// gradients are parallel everywhere.
fn concentric_circles() -> TestProblem {
    let nlp = DenseNlp::new(
        2,
        |x| x[0] + 2.0 * x[1],
        |_, g| {
            g[0] = 1.0;
            g[1] = 2.0;
        },
    )
    .constraints(
        2,
        0,
        |x, c, _| {
            let r2 = x[0] * x[0] + x[1] * x[1];
            c[0] = r2 - 1.0;
            c[1] = r2 - 4.0;
        },
        |x, j| {
            for r in 0..2 {
                j[(r, 0)] = 2.0 * x[0];
                j[(r, 1)] = 2.0 * x[1];
            }
        },
    )
    .hessian(|_, _, y, h| {
        h.add(0, 0, 2.0 * (y[0] + y[1]));
        h.add(1, 1, 2.0 * (y[0] + y[1]));
    });
    TestProblem {
        name: "concentric_circles",
        nlp: Box::new(nlp),
        z0: vec![1.0, 1.0],
        expected: Expected::Infeasible,
    }
}

/// min x₁² + x₂² s.t. x₁² + x₂² = 1, (x₁ − 3)² + x₂² = 1: two unit circles 3 apart
/// (nonlinear equalities, independent gradients off the x₁ axis).
fn disjoint_circles() -> TestProblem {
    let nlp = norm2()
        .constraints(
            2,
            0,
            |x, c, _| {
                c[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
                c[1] = (x[0] - 3.0).powi(2) + x[1] * x[1] - 1.0;
            },
            |x, j| {
                j[(0, 0)] = 2.0 * x[0];
                j[(0, 1)] = 2.0 * x[1];
                j[(1, 0)] = 2.0 * (x[0] - 3.0);
                j[(1, 1)] = 2.0 * x[1];
            },
        )
        .hessian(|_, s, y, h| {
            let d = 2.0 * s + 2.0 * (y[0] + y[1]);
            h.add(0, 0, d);
            h.add(1, 1, d);
        });
    TestProblem {
        name: "disjoint_circles",
        nlp: Box::new(nlp),
        z0: vec![0.5, 1.0],
        expected: Expected::Infeasible,
    }
}

/// min x₁² + x₂² s.t. (x₁ − 3)² + x₂² ≤ 1, x₁ ≤ 1: the disk lies in x₁ ≥ 2, beyond the
/// bound (a nonlinear inequality against a bound).
fn disk_outside_bounds() -> TestProblem {
    let nlp = norm2()
        .bounds(vec![f64::NEG_INFINITY; 2], vec![1.0, f64::INFINITY])
        .constraints(
            0,
            1,
            |x, _, g| g[0] = (x[0] - 3.0).powi(2) + x[1] * x[1] - 1.0,
            |x, j| {
                j[(0, 0)] = 2.0 * (x[0] - 3.0);
                j[(0, 1)] = 2.0 * x[1];
            },
        )
        .hessian(|_, s, y, h| {
            h.add(0, 0, 2.0 * s + 2.0 * y[0]);
            h.add(1, 1, 2.0 * s + 2.0 * y[0]);
        });
    TestProblem {
        name: "disk_outside_bounds",
        nlp: Box::new(nlp),
        z0: vec![0.0, 0.0],
        expected: Expected::Infeasible,
    }
}
