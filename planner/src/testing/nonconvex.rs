//! Non-convex problems: the Hessian of the Lagrangian is indefinite at the start, so a
//! solver has to convexify (the SQP's inertia shift, the IPM's inertia correction), and a
//! problem may have several local minima, of which the one documented is reached from the
//! given start by a descent method.
//!
//! The minimizers were computed by Newton's method on the KKT conditions and checked to be
//! strict local minima (positive curvature along the constraint); the tests check that they
//! are feasible KKT points with the stated f.

use super::hock_schittkowski::{rosenbrock, rosenbrock_gradient, rosenbrock_hessian};
use super::{DenseNlp, Expected, TestProblem};

/// The non-convex problems: Rosenbrock's function on the unit disk and on the unit circle
/// (a local, not global, minimum) and a bilinear objective on an ellipse.
pub fn nonconvex() -> Vec<TestProblem> {
    vec![rosenbrock_disk(), rosenbrock_circle(), bilinear_ellipse()]
}

/// x₁² + x₂² − 1, its gradient and (σ-free) Hessian 2I: the unit circle as a constraint.
fn unit_circle(m_eq: usize, m_ineq: usize) -> DenseNlp {
    DenseNlp::new(2, rosenbrock, rosenbrock_gradient)
        .constraints(
            m_eq,
            m_ineq,
            |x, c, g| {
                let v = x[0] * x[0] + x[1] * x[1] - 1.0;
                if let Some(c) = c.first_mut() {
                    *c = v;
                }
                if let Some(g) = g.first_mut() {
                    *g = v;
                }
            },
            |x, j| {
                j[(0, 0)] = 2.0 * x[0];
                j[(0, 1)] = 2.0 * x[1];
            },
        )
        .hessian(|x, s, y, h| {
            rosenbrock_hessian(x, s, h);
            h.add(0, 0, 2.0 * y[0]);
            h.add(1, 1, 2.0 * y[0]);
        })
}

/// Rosenbrock's function on the unit disk: min 100(x₂ − x₁²)² + (1 − x₁)² s.t.
/// x₁² + x₂² ≤ 1, from (−0.5, 0.8), where ∇²f is indefinite (it is wherever
/// x₂ > x₁² + 0.005). The only local minimum is on the circle, x* = (0.78641515,
/// 0.61769831), f* = 0.045674809 (multiplier 0.1215; MATLAB's `fmincon` tutorial problem).
fn rosenbrock_disk() -> TestProblem {
    TestProblem {
        name: "rosenbrock_disk",
        nlp: Box::new(unit_circle(0, 1)),
        z0: vec![-0.5, 0.8],
        expected: Expected::optimum(
            0.04567480871950022,
            vec![0.7864151541684279, 0.6176983125233935],
        ),
    }
}

/// Rosenbrock's function on the unit circle: min 100(x₂ − x₁²)² + (1 − x₁)² s.t.
/// x₁² + x₂² = 1, from (−0.6, 0.8) (∇²f indefinite there). Along the circle f has three
/// local minima: f = 0.045675 at (0.786, 0.618) (global), f = 100.99 near (0.0099, −1) and
/// the one in the basin of the start, x* = (−0.78393019, 0.62084899), f* = 3.1863790
/// (multiplier −1.015, curvature d²f/dθ² = 615 along the circle).
fn rosenbrock_circle() -> TestProblem {
    TestProblem {
        name: "rosenbrock_circle",
        nlp: Box::new(unit_circle(1, 0)),
        z0: vec![-0.6, 0.8],
        expected: Expected::optimum(
            3.1863789955259727,
            vec![-0.7839301861672505, 0.6208489858377639],
        ),
    }
}

/// A bilinear objective on a quarter ellipse: min −x₁x₂ s.t. x₁² + 4x₂² ≤ 8, x ≥ 0, from
/// (0.5, 0.5). ∇²f = [[0, −1], [−1, 0]] is indefinite everywhere and (0, 0) is a saddle
/// and a KKT point; the minimum is x* = (2, 1), f* = −2 (multiplier 1/4; the Lagrangian's
/// Hessian [[1/2, −1], [−1, 2]] is positive along the tangent (2, −1)).
fn bilinear_ellipse() -> TestProblem {
    let nlp = DenseNlp::new(
        2,
        |x| -x[0] * x[1],
        |x, g| {
            g[0] = -x[1];
            g[1] = -x[0];
        },
    )
    .bounds(vec![0.0, 0.0], vec![f64::INFINITY, f64::INFINITY])
    .constraints(
        0,
        1,
        |x, _, g| g[0] = x[0] * x[0] + 4.0 * x[1] * x[1] - 8.0,
        |x, j| {
            j[(0, 0)] = 2.0 * x[0];
            j[(0, 1)] = 8.0 * x[1];
        },
    )
    .hessian(|_, s, y, h| {
        h.add(0, 1, -s);
        h.add(0, 0, 2.0 * y[0]);
        h.add(1, 1, 8.0 * y[0]);
    });
    TestProblem {
        name: "bilinear_ellipse",
        nlp: Box::new(nlp),
        z0: vec![0.5, 0.5],
        expected: Expected::optimum(-2.0, vec![2.0, 1.0]),
    }
}
