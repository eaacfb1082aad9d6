//! Natural cubic splines (S'' = 0 at both ends) through waypoints (paper eq. 19).

/// A natural cubic spline y(t) through (t_i, y_i), t strictly increasing.
#[derive(Debug, Clone)]
pub struct NaturalSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>, // second derivatives at the knots
}

impl NaturalSpline {
    /// Builds the spline (tridiagonal solve for the knot second derivatives).
    ///
    /// # Panics
    /// If fewer than 2 knots are given or the lengths differ (internal invariants).
    pub fn new(t: &[f64], y: &[f64]) -> Self {
        assert!(
            t.len() >= 2 && t.len() == y.len(),
            "invariant: spline knots"
        );
        let n = t.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // rows i = 1..n-2: h_{i-1} m_{i-1} + 2(h_{i-1}+h_i) m_i + h_i m_{i+1} = 6(Δ_i − Δ_{i−1})
            let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for r in 0..k {
                let i = r + 1;
                diag[r] = 2.0 * (h[i - 1] + h[i]);
                rhs[r] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
            }
            // Thomas algorithm; sub- and super-diagonal of row r are h[r] and h[r+1]
            for r in 1..k {
                let w = h[r] / diag[r - 1];
                diag[r] -= w * h[r];
                rhs[r] -= w * rhs[r - 1];
            }
            let mut sol = vec![0.0; k];
            sol[k - 1] = rhs[k - 1] / diag[k - 1];
            for r in (0..k - 1).rev() {
                sol[r] = (rhs[r] - h[r + 1] * sol[r + 1]) / diag[r];
            }
            m[1..n - 1].copy_from_slice(&sol);
        }
        Self {
            t: t.to_vec(),
            y: y.to_vec(),
            m,
        }
    }

    /// Value, first and second derivative at `t` (cubic extrapolation outside the knots).
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n - 1) - 1;
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - t) / h;
        let b = (t - self.t[i]) / h;
        let (mi, mj) = (self.m[i], self.m[i + 1]);
        let y = a * self.y[i]
            + b * self.y[i + 1]
            + ((a * a * a - a) * mi + (b * b * b - b) * mj) * h * h / 6.0;
        let dy = (self.y[i + 1] - self.y[i]) / h
            + (-(3.0 * a * a - 1.0) * mi + (3.0 * b * b - 1.0) * mj) * h / 6.0;
        let ddy = a * mi + b * mj;
        (y, dy, ddy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_is_natural() {
        let t = [0.0, 1.0, 2.5, 4.0];
        let y = [0.0, 2.0, -1.0, 3.0];
        let s = NaturalSpline::new(&t, &y);
        for i in 0..4 {
            assert!((s.eval(t[i]).0 - y[i]).abs() < 1e-12);
        }
        assert!(s.eval(0.0).2.abs() < 1e-12 && s.eval(4.0).2.abs() < 1e-12);
        // C² at interior knots
        for &tk in &[1.0, 2.5] {
            let (l, r) = (s.eval(tk - 1e-9), s.eval(tk + 1e-9));
            assert!((l.1 - r.1).abs() < 1e-6 && (l.2 - r.2).abs() < 1e-6);
        }
        // a straight line is reproduced exactly
        let s = NaturalSpline::new(&[0.0, 1.0, 3.0], &[1.0, 3.0, 7.0]);
        let (y, dy, ddy) = s.eval(2.0);
        assert!((y - 5.0).abs() < 1e-12 && (dy - 2.0).abs() < 1e-12 && ddy.abs() < 1e-12);
    }
}
