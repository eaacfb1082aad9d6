//! Problems of the Hock-Schittkowski collection: W. Hock and K. Schittkowski, *Test Examples
//! for Nonlinear Programming Codes*, Lecture Notes in Economics and Mathematical Systems 187,
//! Springer, 1981 ("the book"). The numbers are the book's problem numbers.
//!
//! Each problem has the book's start point and optimal objective f*. The book prints the
//! minimizer x* to about 7 digits, not enough for its constraints to hold to 1e-6; the
//! minimizers here are the book's refined to full precision by Newton's method on the KKT
//! conditions with the book's active set (they agree with the book's digits; where the
//! solution is a closed form, it is that). The tests (`tests/hock_schittkowski.rs`) check
//! that each x* is feasible, is a KKT point and has the book's f*.
//!
//! The book's inequalities g(x) ≥ 0 are written here negated, as g(x) ≤ 0.

use super::{DenseNlp, Expected, TestProblem};

const INF: f64 = f64::INFINITY;

/// The Hock-Schittkowski problems 6, 7, 13, 15, 21, 35, 39, 40, 41, 43, 71, 76, 100, 104.
pub fn hock_schittkowski() -> Vec<TestProblem> {
    vec![
        hs006(),
        hs007(),
        hs013(),
        hs015(),
        hs021(),
        hs035(),
        hs039(),
        hs040(),
        hs041(),
        hs043(),
        hs071(),
        hs076(),
        hs100(),
        hs104(),
    ]
}

/// HS006: min (1 − x₁)² s.t. 10(x₂ − x₁²) = 0. x* = (1, 1), f* = 0.
fn hs006() -> TestProblem {
    let nlp = DenseNlp::new(
        2,
        |x| (1.0 - x[0]).powi(2),
        |x, g| g[0] = -2.0 * (1.0 - x[0]),
    )
    .constraints(
        1,
        0,
        |x, c, _| c[0] = 10.0 * (x[1] - x[0] * x[0]),
        |x, j| {
            j[(0, 0)] = -20.0 * x[0];
            j[(0, 1)] = 10.0;
        },
    )
    .hessian(|_, s, y, h| h.add(0, 0, 2.0 * s - 20.0 * y[0]));
    TestProblem {
        name: "hs006",
        nlp: Box::new(nlp),
        z0: vec![-1.2, 1.0],
        expected: Expected::optimum(0.0, vec![1.0, 1.0]),
    }
}

/// HS007: min ln(1 + x₁²) − x₂ s.t. (1 + x₁²)² + x₂² − 4 = 0. x* = (0, √3), f* = −√3.
fn hs007() -> TestProblem {
    let nlp = DenseNlp::new(
        2,
        |x| (1.0 + x[0] * x[0]).ln() - x[1],
        |x, g| {
            g[0] = 2.0 * x[0] / (1.0 + x[0] * x[0]);
            g[1] = -1.0;
        },
    )
    .constraints(
        1,
        0,
        |x, c, _| c[0] = (1.0 + x[0] * x[0]).powi(2) + x[1] * x[1] - 4.0,
        |x, j| {
            j[(0, 0)] = 4.0 * x[0] * (1.0 + x[0] * x[0]);
            j[(0, 1)] = 2.0 * x[1];
        },
    )
    .hessian(|x, s, y, h| {
        let q = 1.0 + x[0] * x[0];
        h.add(0, 0, s * 2.0 * (1.0 - x[0] * x[0]) / (q * q));
        h.add(0, 0, y[0] * (4.0 + 12.0 * x[0] * x[0]));
        h.add(1, 1, y[0] * 2.0);
    });
    let r3 = 3.0_f64.sqrt();
    TestProblem {
        name: "hs007",
        nlp: Box::new(nlp),
        z0: vec![2.0, 2.0],
        expected: Expected::optimum(-r3, vec![0.0, r3]),
    }
}

/// HS013: min (x₁ − 2)² + x₂² s.t. (1 − x₁)³ − x₂ ≥ 0, x ≥ 0. x* = (1, 0), f* = 1.
///
/// Degenerate: at x* the active constraint's gradient (0, −1) and the active bound's (0, 1)
/// are dependent, no constraint qualification holds and no KKT multipliers exist (the
/// feasible set has a cusp there). A solver can only approach x*, and f is sensitive to the
/// violation v: x = (1 + v^(1/3), 0) violates the constraint by v and has
/// f = 1 − 2v^(1/3) + v^(2/3), so f is only defined to 2e-3 at v = 1e-9 and to 2e-2 at
/// v = 1e-6. The expectation is f within 1e-2 (not [`super::F_TOL`]).
fn hs013() -> TestProblem {
    let nlp = DenseNlp::new(
        2,
        |x| (x[0] - 2.0).powi(2) + x[1] * x[1],
        |x, g| {
            g[0] = 2.0 * (x[0] - 2.0);
            g[1] = 2.0 * x[1];
        },
    )
    .bounds(vec![0.0, 0.0], vec![INF, INF])
    .constraints(
        0,
        1,
        |x, _, g| g[0] = x[1] - (1.0 - x[0]).powi(3),
        |x, j| {
            j[(0, 0)] = 3.0 * (1.0 - x[0]).powi(2);
            j[(0, 1)] = 1.0;
        },
    )
    .hessian(|x, s, y, h| {
        h.add(0, 0, 2.0 * s - 6.0 * y[0] * (1.0 - x[0]));
        h.add(1, 1, 2.0 * s);
    });
    TestProblem {
        name: "hs013",
        nlp: Box::new(nlp),
        z0: vec![-2.0, -2.0],
        expected: Expected::Optimum {
            f: 1.0,
            z: Some(vec![1.0, 0.0]),
            f_tol: 1e-2,
            kkt: false,
        },
    }
}

/// HS015: min 100(x₂ − x₁²)² + (1 − x₁)² s.t. x₁x₂ − 1 ≥ 0, x₁ + x₂² ≥ 0, x₁ ≤ 0.5.
/// x* = (0.5, 2), f* = 306.5.
fn hs015() -> TestProblem {
    let nlp = DenseNlp::new(2, rosenbrock, rosenbrock_gradient)
        .bounds(vec![-INF, -INF], vec![0.5, INF])
        .constraints(
            0,
            2,
            |x, _, g| {
                g[0] = 1.0 - x[0] * x[1];
                g[1] = -x[0] - x[1] * x[1];
            },
            |x, j| {
                j[(0, 0)] = -x[1];
                j[(0, 1)] = -x[0];
                j[(1, 0)] = -1.0;
                j[(1, 1)] = -2.0 * x[1];
            },
        )
        .hessian(|x, s, y, h| {
            rosenbrock_hessian(x, s, h);
            h.add(0, 1, -y[0]);
            h.add(1, 1, -2.0 * y[1]);
        });
    TestProblem {
        name: "hs015",
        nlp: Box::new(nlp),
        z0: vec![-2.0, 1.0],
        expected: Expected::optimum(306.5, vec![0.5, 2.0]),
    }
}

/// Rosenbrock's function 100(x₂ − x₁²)² + (1 − x₁)².
pub(super) fn rosenbrock(x: &[f64]) -> f64 {
    100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2)
}

/// The gradient of [`rosenbrock`].
pub(super) fn rosenbrock_gradient(x: &[f64], g: &mut [f64]) {
    let v = x[1] - x[0] * x[0];
    g[0] = -400.0 * x[0] * v - 2.0 * (1.0 - x[0]);
    g[1] = 200.0 * v;
}

/// σ times the Hessian of [`rosenbrock`], added into `h`.
pub(super) fn rosenbrock_hessian(x: &[f64], s: f64, h: &mut super::Hessian<'_>) {
    h.add(0, 0, s * (1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0));
    h.add(0, 1, s * (-400.0 * x[0]));
    h.add(1, 1, s * 200.0);
}

/// HS021: min 0.01x₁² + x₂² − 100 s.t. 10x₁ − x₂ − 10 ≥ 0, 2 ≤ x₁ ≤ 50, −50 ≤ x₂ ≤ 50.
/// x* = (2, 0), f* = −99.96.
fn hs021() -> TestProblem {
    let nlp = DenseNlp::new(
        2,
        |x| 0.01 * x[0] * x[0] + x[1] * x[1] - 100.0,
        |x, g| {
            g[0] = 0.02 * x[0];
            g[1] = 2.0 * x[1];
        },
    )
    .bounds(vec![2.0, -50.0], vec![50.0, 50.0])
    .constraints(
        0,
        1,
        |x, _, g| g[0] = 10.0 - 10.0 * x[0] + x[1],
        |_, j| {
            j[(0, 0)] = -10.0;
            j[(0, 1)] = 1.0;
        },
    )
    .hessian(|_, s, _, h| {
        h.add(0, 0, 0.02 * s);
        h.add(1, 1, 2.0 * s);
    });
    TestProblem {
        name: "hs021",
        nlp: Box::new(nlp),
        z0: vec![-1.0, -1.0],
        expected: Expected::optimum(-99.96, vec![2.0, 0.0]),
    }
}

/// HS035 (a convex QP): min 9 − 8x₁ − 6x₂ − 4x₃ + 2x₁² + 2x₂² + x₃² + 2x₁x₂ + 2x₁x₃
/// s.t. 3 − x₁ − x₂ − 2x₃ ≥ 0, x ≥ 0. x* = (4/3, 7/9, 4/9), f* = 1/9.
fn hs035() -> TestProblem {
    let nlp = DenseNlp::new(
        3,
        |x| {
            9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                + 2.0 * x[0] * x[0]
                + 2.0 * x[1] * x[1]
                + x[2] * x[2]
                + 2.0 * x[0] * x[1]
                + 2.0 * x[0] * x[2]
        },
        |x, g| {
            g[0] = -8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2];
            g[1] = -6.0 + 4.0 * x[1] + 2.0 * x[0];
            g[2] = -4.0 + 2.0 * x[2] + 2.0 * x[0];
        },
    )
    .bounds(vec![0.0; 3], vec![INF; 3])
    .constraints(
        0,
        1,
        |x, _, g| g[0] = x[0] + x[1] + 2.0 * x[2] - 3.0,
        |_, j| {
            j[(0, 0)] = 1.0;
            j[(0, 1)] = 1.0;
            j[(0, 2)] = 2.0;
        },
    )
    .hessian(|_, s, _, h| {
        for (i, k, v) in [
            (0, 0, 4.0),
            (1, 1, 4.0),
            (2, 2, 2.0),
            (0, 1, 2.0),
            (0, 2, 2.0),
        ] {
            h.add(i, k, s * v);
        }
    });
    TestProblem {
        name: "hs035",
        nlp: Box::new(nlp),
        z0: vec![0.5; 3],
        expected: Expected::optimum(1.0 / 9.0, vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]),
    }
}

/// HS039: min −x₁ s.t. x₂ − x₁³ − x₃² = 0, x₁² − x₂ − x₄² = 0. x* = (1, 1, 0, 0), f* = −1.
fn hs039() -> TestProblem {
    let nlp = DenseNlp::new(4, |x| -x[0], |_, g| g[0] = -1.0)
        .constraints(
            2,
            0,
            |x, c, _| {
                c[0] = x[1] - x[0].powi(3) - x[2] * x[2];
                c[1] = x[0] * x[0] - x[1] - x[3] * x[3];
            },
            |x, j| {
                j[(0, 0)] = -3.0 * x[0] * x[0];
                j[(0, 1)] = 1.0;
                j[(0, 2)] = -2.0 * x[2];
                j[(1, 0)] = 2.0 * x[0];
                j[(1, 1)] = -1.0;
                j[(1, 3)] = -2.0 * x[3];
            },
        )
        .hessian(|x, _, y, h| {
            h.add(0, 0, -6.0 * x[0] * y[0] + 2.0 * y[1]);
            h.add(2, 2, -2.0 * y[0]);
            h.add(3, 3, -2.0 * y[1]);
        });
    TestProblem {
        name: "hs039",
        nlp: Box::new(nlp),
        z0: vec![2.0; 4],
        expected: Expected::optimum(-1.0, vec![1.0, 1.0, 0.0, 0.0]),
    }
}

/// The product of the entries of `x` other than `skip`.
fn product_except(x: &[f64], skip: &[usize]) -> f64 {
    (0..x.len())
        .filter(|k| !skip.contains(k))
        .map(|k| x[k])
        .product()
}

/// HS040: min −x₁x₂x₃x₄ s.t. x₁³ + x₂² − 1 = 0, x₁²x₄ − x₃ = 0, x₄² − x₂ = 0.
/// x* = (2^(−1/3), 2^(−1/2), 2^(−11/12), 2^(−1/4)), f* = −0.25.
fn hs040() -> TestProblem {
    let nlp = DenseNlp::new(
        4,
        |x| -x[0] * x[1] * x[2] * x[3],
        |x, g| {
            for i in 0..4 {
                g[i] = -product_except(x, &[i]);
            }
        },
    )
    .constraints(
        3,
        0,
        |x, c, _| {
            c[0] = x[0].powi(3) + x[1] * x[1] - 1.0;
            c[1] = x[0] * x[0] * x[3] - x[2];
            c[2] = x[3] * x[3] - x[1];
        },
        |x, j| {
            j[(0, 0)] = 3.0 * x[0] * x[0];
            j[(0, 1)] = 2.0 * x[1];
            j[(1, 0)] = 2.0 * x[0] * x[3];
            j[(1, 2)] = -1.0;
            j[(1, 3)] = x[0] * x[0];
            j[(2, 1)] = -1.0;
            j[(2, 3)] = 2.0 * x[3];
        },
    )
    .hessian(|x, s, y, h| {
        for i in 0..4 {
            for k in i + 1..4 {
                h.add(i, k, -s * product_except(x, &[i, k]));
            }
        }
        h.add(0, 0, 6.0 * x[0] * y[0] + 2.0 * x[3] * y[1]);
        h.add(1, 1, 2.0 * y[0]);
        h.add(0, 3, 2.0 * x[0] * y[1]);
        h.add(3, 3, 2.0 * y[2]);
    });
    let z = vec![
        2.0_f64.powf(-1.0 / 3.0),
        2.0_f64.powf(-0.5),
        2.0_f64.powf(-11.0 / 12.0),
        2.0_f64.powf(-0.25),
    ];
    TestProblem {
        name: "hs040",
        nlp: Box::new(nlp),
        z0: vec![0.8; 4],
        expected: Expected::optimum(-0.25, z),
    }
}

/// HS041: min 2 − x₁x₂x₃ s.t. x₁ + 2x₂ + 2x₃ − x₄ = 0, 0 ≤ x₁, x₂, x₃ ≤ 1, 0 ≤ x₄ ≤ 2.
/// x* = (2/3, 1/3, 1/3, 2), f* = 52/27.
fn hs041() -> TestProblem {
    let nlp = DenseNlp::new(
        4,
        |x| 2.0 - x[0] * x[1] * x[2],
        |x, g| {
            g[0] = -x[1] * x[2];
            g[1] = -x[0] * x[2];
            g[2] = -x[0] * x[1];
        },
    )
    .bounds(vec![0.0; 4], vec![1.0, 1.0, 1.0, 2.0])
    .constraints(
        1,
        0,
        |x, c, _| c[0] = x[0] + 2.0 * x[1] + 2.0 * x[2] - x[3],
        |_, j| {
            j[(0, 0)] = 1.0;
            j[(0, 1)] = 2.0;
            j[(0, 2)] = 2.0;
            j[(0, 3)] = -1.0;
        },
    )
    .hessian(|x, s, _, h| {
        h.add(0, 1, -s * x[2]);
        h.add(0, 2, -s * x[1]);
        h.add(1, 2, -s * x[0]);
    });
    TestProblem {
        name: "hs041",
        nlp: Box::new(nlp),
        z0: vec![2.0; 4],
        expected: Expected::optimum(52.0 / 27.0, vec![2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 2.0]),
    }
}

/// HS043 (Rosen-Suzuki): min x₁² + x₂² + 2x₃² + x₄² − 5x₁ − 5x₂ − 21x₃ + 7x₄ s.t.
///
/// ```text
/// 8 − x₁² − x₂² − x₃² − x₄² − x₁ + x₂ − x₃ + x₄ ≥ 0
/// 10 − x₁² − 2x₂² − x₃² − 2x₄² + x₁ + x₄ ≥ 0
/// 5 − 2x₁² − x₂² − x₃² − 2x₁ + x₂ + x₄ ≥ 0
/// ```
///
/// x* = (0, 1, 2, −1), f* = −44.
fn hs043() -> TestProblem {
    let nlp = DenseNlp::new(
        4,
        |x| {
            x[0] * x[0] + x[1] * x[1] + 2.0 * x[2] * x[2] + x[3] * x[3]
                - 5.0 * x[0]
                - 5.0 * x[1]
                - 21.0 * x[2]
                + 7.0 * x[3]
        },
        |x, g| {
            g[0] = 2.0 * x[0] - 5.0;
            g[1] = 2.0 * x[1] - 5.0;
            g[2] = 4.0 * x[2] - 21.0;
            g[3] = 2.0 * x[3] + 7.0;
        },
    )
    .constraints(
        0,
        3,
        |x, _, g| {
            let sq: Vec<f64> = x.iter().map(|v| v * v).collect();
            g[0] = sq[0] + sq[1] + sq[2] + sq[3] + x[0] - x[1] + x[2] - x[3] - 8.0;
            g[1] = sq[0] + 2.0 * sq[1] + sq[2] + 2.0 * sq[3] - x[0] - x[3] - 10.0;
            g[2] = 2.0 * sq[0] + sq[1] + sq[2] + 2.0 * x[0] - x[1] - x[3] - 5.0;
        },
        |x, j| {
            let rows = [
                [
                    2.0 * x[0] + 1.0,
                    2.0 * x[1] - 1.0,
                    2.0 * x[2] + 1.0,
                    2.0 * x[3] - 1.0,
                ],
                [2.0 * x[0] - 1.0, 4.0 * x[1], 2.0 * x[2], 4.0 * x[3] - 1.0],
                [4.0 * x[0] + 2.0, 2.0 * x[1] - 1.0, 2.0 * x[2], -1.0],
            ];
            for (r, row) in rows.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    j[(r, c)] = *v;
                }
            }
        },
    )
    .hessian(|_, s, y, h| {
        // the diagonals of ∇²f and of the three constraints
        let d = [
            [2.0, 2.0, 4.0, 2.0],
            [2.0, 2.0, 2.0, 2.0],
            [2.0, 4.0, 2.0, 4.0],
            [4.0, 2.0, 2.0, 0.0],
        ];
        for i in 0..4 {
            h.add(
                i,
                i,
                s * d[0][i] + y[0] * d[1][i] + y[1] * d[2][i] + y[2] * d[3][i],
            );
        }
    });
    TestProblem {
        name: "hs043",
        nlp: Box::new(nlp),
        z0: vec![0.0; 4],
        expected: Expected::optimum(-44.0, vec![0.0, 1.0, 2.0, -1.0]),
    }
}

/// HS071 (the IPOPT tutorial problem): min x₁x₄(x₁ + x₂ + x₃) + x₃ s.t. x₁x₂x₃x₄ ≥ 25,
/// x₁² + x₂² + x₃² + x₄² = 40, 1 ≤ x ≤ 5. f* = 17.0140173; the book's
/// x* = (1, 4.7429994, 3.8211503, 1.3794082), refined to (1, 4.74299964, 3.82114998,
/// 1.37940829) (the bound x₁ ≥ 1 and both constraints are active; the book's last digits
/// are off by up to 3e-7).
fn hs071() -> TestProblem {
    let nlp = DenseNlp::new(
        4,
        |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        |x, g| {
            g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
            g[1] = x[0] * x[3];
            g[2] = x[0] * x[3] + 1.0;
            g[3] = x[0] * (x[0] + x[1] + x[2]);
        },
    )
    .bounds(vec![1.0; 4], vec![5.0; 4])
    .constraints(
        1,
        1,
        |x, c, g| {
            c[0] = x.iter().map(|v| v * v).sum::<f64>() - 40.0;
            g[0] = 25.0 - x[0] * x[1] * x[2] * x[3];
        },
        |x, j| {
            for i in 0..4 {
                j[(0, i)] = 2.0 * x[i];
                j[(1, i)] = -product_except(x, &[i]);
            }
        },
    )
    .hessian(|x, s, y, h| {
        h.add(0, 0, s * 2.0 * x[3]);
        h.add(0, 1, s * x[3]);
        h.add(0, 2, s * x[3]);
        h.add(0, 3, s * (2.0 * x[0] + x[1] + x[2]));
        h.add(1, 3, s * x[0]);
        h.add(2, 3, s * x[0]);
        for i in 0..4 {
            h.add(i, i, 2.0 * y[0]);
            for k in i + 1..4 {
                h.add(i, k, -y[1] * product_except(x, &[i, k]));
            }
        }
    });
    TestProblem {
        name: "hs071",
        nlp: Box::new(nlp),
        z0: vec![1.0, 5.0, 5.0, 1.0],
        expected: Expected::optimum(
            17.0140173,
            vec![
                1.0,
                4.742999637264417,
                3.8211499841848737,
                1.3794082931726723,
            ],
        ),
    }
}

/// HS076 (a convex QP): min x₁² + 0.5x₂² + x₃² + 0.5x₄² − x₁x₃ + x₃x₄ − x₁ − 3x₂ + x₃ − x₄
/// s.t. 5 − x₁ − 2x₂ − x₃ − x₄ ≥ 0, 4 − 3x₁ − x₂ − 2x₃ + x₄ ≥ 0, x₂ + 4x₃ − 1.5 ≥ 0, x ≥ 0.
/// f* = −4.681818181 (= −103/22); the book's x* = (0.2727273, 2.090909, 0, 0.5454545)
/// is (3/11, 23/11, 0, 6/11).
fn hs076() -> TestProblem {
    let nlp = DenseNlp::new(
        4,
        |x| {
            x[0] * x[0] + 0.5 * x[1] * x[1] + x[2] * x[2] + 0.5 * x[3] * x[3] - x[0] * x[2]
                + x[2] * x[3]
                - x[0]
                - 3.0 * x[1]
                + x[2]
                - x[3]
        },
        |x, g| {
            g[0] = 2.0 * x[0] - x[2] - 1.0;
            g[1] = x[1] - 3.0;
            g[2] = 2.0 * x[2] - x[0] + x[3] + 1.0;
            g[3] = x[3] + x[2] - 1.0;
        },
    )
    .bounds(vec![0.0; 4], vec![INF; 4])
    .constraints(
        0,
        3,
        |x, _, g| {
            g[0] = x[0] + 2.0 * x[1] + x[2] + x[3] - 5.0;
            g[1] = 3.0 * x[0] + x[1] + 2.0 * x[2] - x[3] - 4.0;
            g[2] = 1.5 - x[1] - 4.0 * x[2];
        },
        |_, j| {
            let rows = [
                [1.0, 2.0, 1.0, 1.0],
                [3.0, 1.0, 2.0, -1.0],
                [0.0, -1.0, -4.0, 0.0],
            ];
            for (r, row) in rows.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    j[(r, c)] = *v;
                }
            }
        },
    )
    .hessian(|_, s, _, h| {
        for (i, k, v) in [
            (0, 0, 2.0),
            (1, 1, 1.0),
            (2, 2, 2.0),
            (3, 3, 1.0),
            (0, 2, -1.0),
            (2, 3, 1.0),
        ] {
            h.add(i, k, s * v);
        }
    });
    TestProblem {
        name: "hs076",
        nlp: Box::new(nlp),
        z0: vec![0.5; 4],
        expected: Expected::optimum(-4.681818181, vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0]),
    }
}

/// HS100: min (x₁ − 10)² + 5(x₂ − 12)² + x₃⁴ + 3(x₄ − 11)² + 10x₅⁶ + 7x₆² + x₇⁴ − 4x₆x₇
/// − 10x₆ − 8x₇ s.t.
///
/// ```text
/// 127 − 2x₁² − 3x₂⁴ − x₃ − 4x₄² − 5x₅ ≥ 0
/// 282 − 7x₁ − 3x₂ − 10x₃² − x₄ + x₅ ≥ 0
/// 196 − 23x₁ − x₂² − 6x₆² + 8x₇ ≥ 0
/// −4x₁² − x₂² + 3x₁x₂ − 2x₃² − 5x₆ + 11x₇ ≥ 0
/// ```
///
/// f* = 680.6300573; the book's x* = (2.330499, 1.951372, −0.4775414, 4.365726,
/// −0.6244870, 1.038131, 1.594227), refined (the first and last constraints are active).
fn hs100() -> TestProblem {
    let nlp = DenseNlp::new(7, hs100_f, hs100_grad)
        .constraints(0, 4, hs100_cons, hs100_jac)
        .hessian(hs100_hess);
    TestProblem {
        name: "hs100",
        nlp: Box::new(nlp),
        z0: vec![1.0, 2.0, 0.0, 4.0, 0.0, 1.0, 1.0],
        expected: Expected::optimum(
            680.6300573,
            vec![
                2.33049937287957,
                1.951372372896889,
                -0.47754139238887156,
                4.36572623365581,
                -0.6244869705268175,
                1.0381310186079584,
                1.5942267116118685,
            ],
        ),
    }
}

fn hs100_f(x: &[f64]) -> f64 {
    (x[0] - 10.0).powi(2)
        + 5.0 * (x[1] - 12.0).powi(2)
        + x[2].powi(4)
        + 3.0 * (x[3] - 11.0).powi(2)
        + 10.0 * x[4].powi(6)
        + 7.0 * x[5] * x[5]
        + x[6].powi(4)
        - 4.0 * x[5] * x[6]
        - 10.0 * x[5]
        - 8.0 * x[6]
}

fn hs100_grad(x: &[f64], g: &mut [f64]) {
    g[0] = 2.0 * (x[0] - 10.0);
    g[1] = 10.0 * (x[1] - 12.0);
    g[2] = 4.0 * x[2].powi(3);
    g[3] = 6.0 * (x[3] - 11.0);
    g[4] = 60.0 * x[4].powi(5);
    g[5] = 14.0 * x[5] - 4.0 * x[6] - 10.0;
    g[6] = 4.0 * x[6].powi(3) - 4.0 * x[5] - 8.0;
}

fn hs100_cons(x: &[f64], _: &mut [f64], g: &mut [f64]) {
    g[0] = 2.0 * x[0] * x[0] + 3.0 * x[1].powi(4) + x[2] + 4.0 * x[3] * x[3] + 5.0 * x[4] - 127.0;
    g[1] = 7.0 * x[0] + 3.0 * x[1] + 10.0 * x[2] * x[2] + x[3] - x[4] - 282.0;
    g[2] = 23.0 * x[0] + x[1] * x[1] + 6.0 * x[5] * x[5] - 8.0 * x[6] - 196.0;
    g[3] = 4.0 * x[0] * x[0] + x[1] * x[1] - 3.0 * x[0] * x[1] + 2.0 * x[2] * x[2] + 5.0 * x[5]
        - 11.0 * x[6];
}

fn hs100_jac(x: &[f64], j: &mut super::Jacobian<'_>) {
    let rows = [
        [
            4.0 * x[0],
            12.0 * x[1].powi(3),
            1.0,
            8.0 * x[3],
            5.0,
            0.0,
            0.0,
        ],
        [7.0, 3.0, 20.0 * x[2], 1.0, -1.0, 0.0, 0.0],
        [23.0, 2.0 * x[1], 0.0, 0.0, 0.0, 12.0 * x[5], -8.0],
        [
            8.0 * x[0] - 3.0 * x[1],
            2.0 * x[1] - 3.0 * x[0],
            4.0 * x[2],
            0.0,
            0.0,
            5.0,
            -11.0,
        ],
    ];
    for (r, row) in rows.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            j[(r, c)] = *v;
        }
    }
}

fn hs100_hess(x: &[f64], s: f64, y: &[f64], h: &mut super::Hessian<'_>) {
    h.add(0, 0, 2.0 * s + 4.0 * y[0] + 8.0 * y[3]);
    h.add(
        1,
        1,
        10.0 * s + 36.0 * x[1] * x[1] * y[0] + 2.0 * y[2] + 2.0 * y[3],
    );
    h.add(0, 1, -3.0 * y[3]);
    h.add(2, 2, 12.0 * x[2] * x[2] * s + 20.0 * y[1] + 4.0 * y[3]);
    h.add(3, 3, 6.0 * s + 8.0 * y[0]);
    h.add(4, 4, 300.0 * x[4].powi(4) * s);
    h.add(5, 5, 14.0 * s + 12.0 * y[2]);
    h.add(5, 6, -4.0 * s);
    h.add(6, 6, 12.0 * x[6] * x[6] * s);
}

/// HS104: min 0.4x₁^0.67 x₇^−0.67 + 0.4x₂^0.67 x₈^−0.67 + 10 − x₁ − x₂ s.t.
///
/// ```text
/// 1 − 0.0588x₅x₇ − 0.1x₁ ≥ 0
/// 1 − 0.0588x₆x₈ − 0.1x₁ − 0.1x₂ ≥ 0
/// 1 − 4x₃/x₅ − 2x₃^−0.71/x₅ − 0.0588x₃^−1.3 x₇ ≥ 0
/// 1 − 4x₄/x₆ − 2x₄^−0.71/x₆ − 0.0588x₄^−1.3 x₈ ≥ 0
/// 0.1 ≤ f(x) ≤ 4.2,  0.1 ≤ x ≤ 10
/// ```
///
/// f* = 3.9511634396; the book's x* = (6.465114, 2.232709, 0.6673975, 0.5957564, 5.932676,
/// 5.527235, 1.013322, 0.4006682), refined (the first four constraints are active).
fn hs104() -> TestProblem {
    let nlp = DenseNlp::new(8, hs104_f, hs104_grad)
        .bounds(vec![0.1; 8], vec![10.0; 8])
        .constraints(0, 6, hs104_cons, hs104_jac)
        .hessian(hs104_hess);
    TestProblem {
        name: "hs104",
        nlp: Box::new(nlp),
        z0: vec![6.0, 3.0, 0.4, 0.2, 6.0, 6.0, 1.0, 0.5],
        expected: Expected::optimum(
            3.9511634396,
            vec![
                6.4651140283691,
                2.2327086479852287,
                0.6673974912866293,
                0.595756422900371,
                5.932675677909848,
                5.527234564976939,
                1.0133220089025614,
                0.40066822912570305,
            ],
        ),
    }
}

/// The exponent of HS104's objective.
const A104: f64 = 0.67;

/// The two power terms 0.4 x₁^a x₇^−a and 0.4 x₂^a x₈^−a of HS104's objective.
fn hs104_terms(x: &[f64]) -> [f64; 2] {
    [
        0.4 * x[0].powf(A104) * x[6].powf(-A104),
        0.4 * x[1].powf(A104) * x[7].powf(-A104),
    ]
}

fn hs104_f(x: &[f64]) -> f64 {
    let [t1, t2] = hs104_terms(x);
    t1 + t2 + 10.0 - x[0] - x[1]
}

fn hs104_grad(x: &[f64], g: &mut [f64]) {
    let [t1, t2] = hs104_terms(x);
    g[0] = A104 * t1 / x[0] - 1.0;
    g[1] = A104 * t2 / x[1] - 1.0;
    g[6] = -A104 * t1 / x[6];
    g[7] = -A104 * t2 / x[7];
}

/// HS104's third and fourth constraints, h(p, q, r) = 4p/q + 2p^−0.71/q + 0.0588p^−1.3 r − 1,
/// their gradient (∂p, ∂q, ∂r) and their Hessian entries (pp, pq, pr, qq).
fn hs104_h(p: f64, q: f64, r: f64) -> (f64, [f64; 3], [f64; 4]) {
    let (b, d) = (-0.71, -1.3);
    let value = 4.0 * p / q + 2.0 * p.powf(b) / q + 0.0588 * p.powf(d) * r - 1.0;
    let grad = [
        4.0 / q + 2.0 * b * p.powf(b - 1.0) / q + 0.0588 * d * p.powf(d - 1.0) * r,
        -4.0 * p / (q * q) - 2.0 * p.powf(b) / (q * q),
        0.0588 * p.powf(d),
    ];
    let hess = [
        2.0 * b * (b - 1.0) * p.powf(b - 2.0) / q + 0.0588 * d * (d - 1.0) * p.powf(d - 2.0) * r,
        -4.0 / (q * q) - 2.0 * b * p.powf(b - 1.0) / (q * q),
        0.0588 * d * p.powf(d - 1.0),
        8.0 * p / q.powi(3) + 4.0 * p.powf(b) / q.powi(3),
    ];
    (value, grad, hess)
}

fn hs104_cons(x: &[f64], _: &mut [f64], g: &mut [f64]) {
    let f = hs104_f(x);
    g[0] = 0.0588 * x[4] * x[6] + 0.1 * x[0] - 1.0;
    g[1] = 0.0588 * x[5] * x[7] + 0.1 * x[0] + 0.1 * x[1] - 1.0;
    g[2] = hs104_h(x[2], x[4], x[6]).0;
    g[3] = hs104_h(x[3], x[5], x[7]).0;
    g[4] = 0.1 - f;
    g[5] = f - 4.2;
}

fn hs104_jac(x: &[f64], j: &mut super::Jacobian<'_>) {
    j[(0, 0)] = 0.1;
    j[(0, 4)] = 0.0588 * x[6];
    j[(0, 6)] = 0.0588 * x[4];
    j[(1, 0)] = 0.1;
    j[(1, 1)] = 0.1;
    j[(1, 5)] = 0.0588 * x[7];
    j[(1, 7)] = 0.0588 * x[5];
    for (row, [p, q, r]) in [(2, [2, 4, 6]), (3, [3, 5, 7])] {
        let (_, grad, _) = hs104_h(x[p], x[q], x[r]);
        j[(row, p)] = grad[0];
        j[(row, q)] = grad[1];
        j[(row, r)] = grad[2];
    }
    let mut g = [0.0; 8];
    hs104_grad(x, &mut g);
    for (c, v) in g.iter().enumerate() {
        j[(4, c)] = -v;
        j[(5, c)] = *v;
    }
}

fn hs104_hess(x: &[f64], s: f64, y: &[f64], h: &mut super::Hessian<'_>) {
    // f appears in the objective and in the last two rows (as −f and f)
    let sf = s - y[4] + y[5];
    let [t1, t2] = hs104_terms(x);
    let a = A104;
    for (t, u, v) in [(t1, 0, 6), (t2, 1, 7)] {
        h.add(u, u, sf * a * (a - 1.0) * t / (x[u] * x[u]));
        h.add(u, v, sf * -a * a * t / (x[u] * x[v]));
        h.add(v, v, sf * a * (a + 1.0) * t / (x[v] * x[v]));
    }
    h.add(4, 6, 0.0588 * y[0]);
    h.add(5, 7, 0.0588 * y[1]);
    for (row, [p, q, r]) in [(2, [2, 4, 6]), (3, [3, 5, 7])] {
        let (_, _, hh) = hs104_h(x[p], x[q], x[r]);
        h.add(p, p, y[row] * hh[0]);
        h.add(p, q, y[row] * hh[1]);
        h.add(p, r, y[row] * hh[2]);
        h.add(q, q, y[row] * hh[3]);
    }
}
