//! [`DenseNlp`]: an [`Nlp`] built from closures with dense, hand-written derivatives, so
//! that a small test problem is a few lines.
//!
//! The patterns are dense: the Jacobian holds every (row, col) pair in row-major order, the
//! Hessian every upper-triangle pair (row ≤ col) in row-major order. The closures write into
//! [`Jacobian`] and [`Hessian`] views of the value arrays, which are zeroed before each call.

use crate::nlp::Nlp;

/// Objective value f(z).
type ObjectiveFn = Box<dyn Fn(&[f64]) -> f64 + Send + Sync>;
/// Objective gradient ∇f(z) into the slice.
type GradientFn = Box<dyn Fn(&[f64], &mut [f64]) + Send + Sync>;
/// Constraint values (equalities, inequalities).
type ConstraintFn = Box<dyn Fn(&[f64], &mut [f64], &mut [f64]) + Send + Sync>;
/// Dense Jacobian, equality rows then inequality rows.
type JacobianFn = Box<dyn Fn(&[f64], &mut Jacobian<'_>) + Send + Sync>;
/// Hessian of the Lagrangian σ∇²f + Σ yᵢ∇²(c, g)ᵢ.
type HessianFn = Box<dyn Fn(&[f64], f64, &[f64], &mut Hessian<'_>) + Send + Sync>;

/// A dense m × n Jacobian (row-major), written as `jac[(row, col)] = value`. Rows
/// `0..m_eq` are the equalities, then the inequalities.
#[derive(Debug)]
pub struct Jacobian<'a> {
    n: usize,
    vals: &'a mut [f64],
}

impl std::ops::Index<(usize, usize)> for Jacobian<'_> {
    type Output = f64;
    fn index(&self, (row, col): (usize, usize)) -> &f64 {
        &self.vals[row * self.n + col]
    }
}

impl std::ops::IndexMut<(usize, usize)> for Jacobian<'_> {
    fn index_mut(&mut self, (row, col): (usize, usize)) -> &mut f64 {
        &mut self.vals[row * self.n + col]
    }
}

/// The upper triangle of a symmetric n × n Hessian. Each distinct entry is written once:
/// [`Hessian::add`]`(i, j, v)` adds v to H_ij = H_ji, whichever of i ≤ j or i > j is given.
#[derive(Debug)]
pub struct Hessian<'a> {
    n: usize,
    vals: &'a mut [f64],
}

impl Hessian<'_> {
    /// Adds `v` to the symmetric entry H_ij = H_ji.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        self.vals[upper_row_start(self.n, r) + (c - r)] += v;
    }
}

/// Offset of row `r` in the row-major upper triangle of an n × n matrix: Σ_{k<r} (n − k).
fn upper_row_start(n: usize, r: usize) -> usize {
    r * n - r * r.saturating_sub(1) / 2
}

/// A small NLP from closures: f and ∇f, then optionally bounds, constraints and the
/// Lagrangian Hessian (zero when not given, right for linear problems only).
///
/// ```
/// use planner::nlp::Nlp;
/// use planner::testing::DenseNlp;
///
/// // min x0² + x1²  s.t.  1 − x0 − x1 ≤ 0
/// let nlp = DenseNlp::new(
///     2,
///     |z| z[0] * z[0] + z[1] * z[1],
///     |z, g| {
///         g[0] = 2.0 * z[0];
///         g[1] = 2.0 * z[1];
///     },
/// )
/// .constraints(
///     0,
///     1,
///     |z, _c, g| g[0] = 1.0 - z[0] - z[1],
///     |_z, j| {
///         j[(0, 0)] = -1.0;
///         j[(0, 1)] = -1.0;
///     },
/// )
/// .hessian(|_z, sigma, _y, h| {
///     h.add(0, 0, 2.0 * sigma);
///     h.add(1, 1, 2.0 * sigma);
/// });
/// assert_eq!(nlp.jacobian_pattern(), vec![(0, 0), (0, 1)]);
/// assert_eq!(nlp.hessian_pattern(), vec![(0, 0), (0, 1), (1, 1)]);
/// ```
pub struct DenseNlp {
    n: usize,
    m_eq: usize,
    m_ineq: usize,
    lb: Vec<f64>,
    ub: Vec<f64>,
    f: ObjectiveFn,
    grad: GradientFn,
    cons: ConstraintFn,
    jac: JacobianFn,
    hess: HessianFn,
}

impl std::fmt::Debug for DenseNlp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseNlp")
            .field("n", &self.n)
            .field("m_eq", &self.m_eq)
            .field("m_ineq", &self.m_ineq)
            .field("lb", &self.lb)
            .field("ub", &self.ub)
            .finish_non_exhaustive()
    }
}

impl DenseNlp {
    /// An unconstrained, unbounded problem in `n` variables with objective `f` and gradient
    /// `grad`.
    pub fn new(
        n: usize,
        f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static,
        grad: impl Fn(&[f64], &mut [f64]) + Send + Sync + 'static,
    ) -> Self {
        Self {
            n,
            m_eq: 0,
            m_ineq: 0,
            lb: vec![f64::NEG_INFINITY; n],
            ub: vec![f64::INFINITY; n],
            f: Box::new(f),
            grad: Box::new(grad),
            cons: Box::new(|_, _, _| {}),
            jac: Box::new(|_, _| {}),
            hess: Box::new(|_, _, _, _| {}),
        }
    }

    /// Variable bounds (±∞ for none).
    ///
    /// # Panics
    /// If `lb` or `ub` does not have n entries.
    #[must_use]
    pub fn bounds(mut self, lb: Vec<f64>, ub: Vec<f64>) -> Self {
        assert!(
            lb.len() == self.n && ub.len() == self.n,
            "bounds of {} and {} entries for {} variables",
            lb.len(),
            ub.len(),
            self.n
        );
        self.lb = lb;
        self.ub = ub;
        self
    }

    /// `m_eq` equalities c(z) = 0 and `m_ineq` inequalities g(z) ≤ 0: `cons(z, c, g)` writes
    /// both, `jac(z, j)` the dense Jacobian, equality rows first.
    #[must_use]
    pub fn constraints(
        mut self,
        m_eq: usize,
        m_ineq: usize,
        cons: impl Fn(&[f64], &mut [f64], &mut [f64]) + Send + Sync + 'static,
        jac: impl Fn(&[f64], &mut Jacobian<'_>) + Send + Sync + 'static,
    ) -> Self {
        self.m_eq = m_eq;
        self.m_ineq = m_ineq;
        self.cons = Box::new(cons);
        self.jac = Box::new(jac);
        self
    }

    /// The Hessian of the Lagrangian: `hess(z, σ, y, h)` adds σ∇²f(z) + Σ yᵢ∇²(c, g)ᵢ(z)
    /// into `h`; `y` has m_eq + m_ineq entries, equalities first.
    #[must_use]
    pub fn hessian(
        mut self,
        hess: impl Fn(&[f64], f64, &[f64], &mut Hessian<'_>) + Send + Sync + 'static,
    ) -> Self {
        self.hess = Box::new(hess);
        self
    }
}

impl Nlp for DenseNlp {
    fn n(&self) -> usize {
        self.n
    }

    fn m_eq(&self) -> usize {
        self.m_eq
    }

    fn m_ineq(&self) -> usize {
        self.m_ineq
    }

    fn bounds(&self, lb: &mut [f64], ub: &mut [f64]) {
        lb.copy_from_slice(&self.lb);
        ub.copy_from_slice(&self.ub);
    }

    fn objective(&self, z: &[f64]) -> f64 {
        (self.f)(z)
    }

    fn gradient(&self, z: &[f64], grad: &mut [f64]) {
        grad.fill(0.0);
        (self.grad)(z, grad);
    }

    fn constraints(&self, z: &[f64], c_eq: &mut [f64], g_ineq: &mut [f64]) {
        c_eq.fill(0.0);
        g_ineq.fill(0.0);
        (self.cons)(z, c_eq, g_ineq);
    }

    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let m = self.m_eq + self.m_ineq;
        (0..m)
            .flat_map(|r| (0..self.n).map(move |c| (r, c)))
            .collect()
    }

    fn jacobian_values(&self, z: &[f64], vals: &mut [f64]) {
        vals.fill(0.0);
        (self.jac)(z, &mut Jacobian { n: self.n, vals });
    }

    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        (0..self.n)
            .flat_map(|r| (r..self.n).map(move |c| (r, c)))
            .collect()
    }

    fn hessian_values(&self, z: &[f64], sigma: f64, y: &[f64], vals: &mut [f64]) {
        vals.fill(0.0);
        (self.hess)(z, sigma, y, &mut Hessian { n: self.n, vals });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hessian_add_follows_the_pattern_order() {
        for n in 1..6 {
            let nlp = DenseNlp::new(n, |_| 0.0, |_, _| {});
            let pattern = nlp.hessian_pattern();
            for (k, &(r, c)) in pattern.iter().enumerate() {
                let mut vals = vec![0.0; pattern.len()];
                // the lower-triangle spelling lands on the same entry
                Hessian { n, vals: &mut vals }.add(c, r, 1.0);
                let hit: Vec<usize> = (0..vals.len()).filter(|&i| vals[i].abs() > 0.0).collect();
                assert_eq!(hit, vec![k], "n {n} entry ({r}, {c})");
                assert_eq!(upper_row_start(n, r) + (c - r), k);
            }
        }
    }

    #[test]
    fn jacobian_index_follows_the_pattern_order() {
        let n = 3;
        let nlp = DenseNlp::new(n, |_| 0.0, |_, _| {}).constraints(
            1,
            1,
            |_, _, _| {},
            |_, j| j[(1, 2)] = 7.0,
        );
        let pattern = nlp.jacobian_pattern();
        let mut vals = vec![0.0; pattern.len()];
        nlp.jacobian_values(&[0.0; 3], &mut vals);
        let k = pattern
            .iter()
            .position(|&p| p == (1, 2))
            .expect("entry (1, 2) in the pattern");
        assert!((vals[k] - 7.0).abs() < 1e-15);
        assert!((vals.iter().sum::<f64>() - 7.0).abs() < 1e-15);
    }
}
