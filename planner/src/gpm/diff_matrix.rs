//! The GPM differentiation matrix and barycentric interpolation.
//!
//! Support points are τ_0 = −1 and the N LG points τ_1..τ_N. The state is the Lagrange
//! polynomial of degree N through these N + 1 points; `D` (N × (N+1)) maps the values at the
//! support points to the polynomial's derivative at the LG points:
//!
//! ```text
//! D_kj = L_j'(τ_k),   k = 1..N, j = 0..N
//! L_j'(τ_k) = (b_j / b_k) / (τ_k − τ_j)   (j ≠ k),   D_kk = −Σ_{j≠k} D_kj
//! ```
//!
//! with barycentric weights b_j = 1 / Π_{m≠j} (τ_j − τ_m), computed in log form so that large
//! N neither overflows nor underflows.

/// Support points τ_0 = −1, τ_1..τ_N, their barycentric weights (normalised, max |b| = 1), and
/// the differentiation matrix (row-major, N rows of N + 1).
#[derive(Debug, Clone)]
pub struct LgBasis {
    /// Support points, length N + 1 (first is −1).
    pub support: Vec<f64>,
    /// LG weights, length N.
    pub weights: Vec<f64>,
    /// Barycentric weights of the support points, length N + 1.
    pub bary: Vec<f64>,
    /// Differentiation matrix, row-major N × (N + 1).
    pub d: Vec<f64>,
}

impl LgBasis {
    /// Builds the basis for N LG points.
    ///
    /// # Panics
    /// If `n == 0`.
    pub fn new(n: usize) -> Self {
        let (tau, weights) = super::nodes::lg_points(n);
        let mut support = Vec::with_capacity(n + 1);
        support.push(-1.0);
        support.extend_from_slice(&tau);
        let m = n + 1;
        let mut logb = vec![0.0; m];
        let mut sign = vec![1.0; m];
        for j in 0..m {
            for k in 0..m {
                if k != j {
                    let d = support[j] - support[k];
                    logb[j] -= d.abs().ln();
                    if d < 0.0 {
                        sign[j] = -sign[j];
                    }
                }
            }
        }
        let lmax = logb.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let bary: Vec<f64> = (0..m).map(|j| sign[j] * (logb[j] - lmax).exp()).collect();
        let mut d = vec![0.0; n * m];
        for k in 1..m {
            let row = &mut d[(k - 1) * m..k * m];
            let mut diag = 0.0;
            for j in 0..m {
                if j != k {
                    let v = (bary[j] / bary[k]) / (support[k] - support[j]);
                    row[j] = v;
                    diag -= v;
                }
            }
            row[k] = diag;
        }
        Self {
            support,
            weights,
            bary,
            d,
        }
    }

    /// Number of LG points N.
    pub fn n(&self) -> usize {
        self.weights.len()
    }

    /// Entry D_kj for LG point k ∈ 1..=N and support point j ∈ 0..=N.
    #[inline]
    pub fn d_at(&self, k: usize, j: usize) -> f64 {
        self.d[(k - 1) * (self.n() + 1) + j]
    }

    /// Lagrange basis values L_j(τ) at an arbitrary τ (barycentric formula), written into
    /// `out` (length N + 1). Exact at the support points.
    pub fn lagrange_at(&self, tau: f64, out: &mut [f64]) {
        let m = self.support.len();
        // exact equality is intended: the barycentric formula divides by (τ − τ_j)
        #[allow(clippy::float_cmp)]
        if let Some(j) = self.support.iter().position(|&s| s == tau) {
            out[..m].iter_mut().for_each(|v| *v = 0.0);
            out[j] = 1.0;
            return;
        }
        let mut den = 0.0;
        for j in 0..m {
            let v = self.bary[j] / (tau - self.support[j]);
            out[j] = v;
            den += v;
        }
        for v in out[..m].iter_mut() {
            *v /= den;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// D differentiates every polynomial of degree ≤ N exactly (monomials of the shifted
    /// variable (τ + 1)/2, whose values stay O(1) on the interval).
    #[test]
    fn d_is_exact_for_degree_n() {
        for &n in &[5usize, 20, 50, 150] {
            let b = LgBasis::new(n);
            let m = n + 1;
            for deg in 0..=n {
                let p = |t: f64| ((t + 1.0) / 2.0).powi(deg as i32);
                let dp = |t: f64| {
                    if deg == 0 {
                        0.0
                    } else {
                        deg as f64 / 2.0 * ((t + 1.0) / 2.0).powi(deg as i32 - 1)
                    }
                };
                let vals: Vec<f64> = b.support.iter().map(|&t| p(t)).collect();
                let scale = (deg as f64).max(1.0);
                for k in 1..m {
                    let got: f64 = (0..m).map(|j| b.d_at(k, j) * vals[j]).sum();
                    let exact = dp(b.support[k]);
                    assert!(
                        (got - exact).abs() <= 1e-10 * scale.max(exact.abs()),
                        "N={n} deg={deg} k={k}: {got} vs {exact}"
                    );
                }
            }
        }
    }

    /// Rows of D sum to zero (constants have zero derivative) and interpolation reproduces
    /// a degree-N polynomial away from the support points.
    #[test]
    fn interpolation_is_exact_for_degree_n() {
        let n = 30;
        let b = LgBasis::new(n);
        let p = |t: f64| {
            (0..=n)
                .map(|k| (0.3 * t).powi(k as i32) * (1.0 - 0.1 * k as f64))
                .sum::<f64>()
        };
        let vals: Vec<f64> = b.support.iter().map(|&t| p(t)).collect();
        let mut l = vec![0.0; n + 1];
        for &t in &[-0.999, -0.5, 0.0, 0.37, 0.9991, 1.0] {
            b.lagrange_at(t, &mut l);
            let got: f64 = l.iter().zip(&vals).map(|(a, v)| a * v).sum();
            assert!((got - p(t)).abs() < 1e-11, "t={t}: {got} vs {}", p(t));
        }
    }
}
