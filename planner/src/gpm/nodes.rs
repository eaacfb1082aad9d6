//! Legendre-Gauss (LG) points and weights.
//!
//! The N LG points are the roots of the Legendre polynomial P_N on (−1, 1); the weights
//! w_k = 2 / ((1 − τ_k²) P_N'(τ_k)²) make the N-point rule exact for polynomials of degree
//! ≤ 2N − 1 and sum to 2. Roots are found by Newton's method on the three-term recurrence,
//! started from Tricomi's asymptotic estimate cos(π(4k − 1)/(4N + 2)); this converges to
//! machine precision for every N tested (up to 400).

/// Legendre polynomial P_n(x) and its derivative P_n'(x) by the three-term recurrence.
pub fn legendre(n: usize, x: f64) -> (f64, f64) {
    if n == 0 {
        return (1.0, 0.0);
    }
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    // P_n' from P_n and P_{n−1}: (1 − x²) P_n' = n (P_{n−1} − x P_n)
    let nf = n as f64;
    let dp = nf * (p0 - x * p1) / (1.0 - x * x);
    (p1, dp)
}

/// The N Legendre-Gauss points (ascending) and weights.
///
/// # Panics
/// If `n == 0`.
pub fn lg_points(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n >= 1, "invariant: at least one LG point");
    let nf = n as f64;
    let mut tau = vec![0.0; n];
    let mut w = vec![0.0; n];
    for k in 1..=n {
        let mut x = (std::f64::consts::PI * (4.0 * k as f64 - 1.0) / (4.0 * nf + 2.0)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre(n, x);
        // k = 1 is the largest root: store ascending
        tau[n - k] = x;
        w[n - k] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (tau, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_rules_match_closed_forms() {
        let (t, w) = lg_points(2);
        let r = 1.0 / 3.0_f64.sqrt();
        assert!((t[0] + r).abs() < 1e-15 && (t[1] - r).abs() < 1e-15);
        assert!((w[0] - 1.0).abs() < 1e-15 && (w[1] - 1.0).abs() < 1e-15);
        let (t, w) = lg_points(3);
        assert!(t[1].abs() < 1e-15 && (t[2] - 0.6_f64.sqrt()).abs() < 1e-15);
        assert!((w[1] - 8.0 / 9.0).abs() < 1e-15 && (w[0] - 5.0 / 9.0).abs() < 1e-15);
    }

    /// ∫_{-1}^{1} τ^k dτ is integrated exactly for k ≤ 2N − 1 (and not for k = 2N).
    #[test]
    fn quadrature_is_exact_to_degree_2n_minus_1() {
        for &n in &[5usize, 20, 50, 150, 200] {
            let (t, w) = lg_points(n);
            let sum: f64 = w.iter().sum();
            assert!((sum - 2.0).abs() < 1e-13, "N={n} weights sum {sum}");
            assert!(t.windows(2).all(|p| p[0] < p[1]));
            for k in 0..=(2 * n - 1) {
                let exact = if k % 2 == 1 {
                    0.0
                } else {
                    2.0 / (k as f64 + 1.0)
                };
                let q: f64 = t.iter().zip(&w).map(|(x, wi)| wi * x.powi(k as i32)).sum();
                assert!(
                    (q - exact).abs() <= 1e-10 * exact.abs().max(1e-3),
                    "N={n} k={k}: {q} vs {exact}"
                );
            }
            // degree 2N is not exact (the error, ~π/4^N, is measurable only for small N)
            if n > 20 {
                continue;
            }
            let k = 2 * n;
            let exact = 2.0 / (k as f64 + 1.0);
            let q: f64 = t.iter().zip(&w).map(|(x, wi)| wi * x.powi(k as i32)).sum();
            assert!(
                (q - exact).abs() > 1e-14 * exact,
                "N={n}: degree 2N unexpectedly exact"
            );
        }
    }
}
