//! The continuous solution of a transcription: the state polynomial of each segment
//! (barycentric Lagrange interpolation through the segment's start state and its LG states)
//! and the control interpolant (piecewise linear through the LG controls, held constant
//! before the first and after the last LG point).

use super::diff_matrix::LgBasis;
use super::transcription::NodeValues;

/// A continuous trajectory from node values.
#[derive(Debug, Clone)]
pub struct ContinuousSolution {
    basis: LgBasis,
    /// Final time, s.
    pub tf_s: f64,
    /// Segment boundaries t_0 = 0 < … < t_K = tf, s.
    pub seg_bounds_s: Vec<f64>,
    /// Per segment: the N + 1 support states (start, then LG).
    pub seg_states: Vec<Vec<Vec<f64>>>,
    /// Times of all LG points, s (segment-major, increasing).
    pub node_t_s: Vec<f64>,
    /// States at all LG points.
    pub node_x: Vec<Vec<f64>>,
    /// Controls at all LG points.
    pub node_u: Vec<Vec<f64>>,
    /// Final state (the goal enforced by the quadrature constraint).
    pub x_final: Vec<f64>,
}

impl ContinuousSolution {
    /// Builds the continuous solution from node values and the segment basis.
    pub fn new(basis: &LgBasis, v: &NodeValues) -> Self {
        let k = v.seg_states.len();
        let seg_bounds_s: Vec<f64> = (0..=k).map(|i| v.tf_s * i as f64 / k as f64).collect();
        let mut node_t_s = Vec::new();
        let mut node_x = Vec::new();
        let mut node_u = Vec::new();
        for s in 0..k {
            let (t0, t1) = (seg_bounds_s[s], seg_bounds_s[s + 1]);
            for i in 0..basis.n() {
                let tau = basis.support[i + 1];
                node_t_s.push(t0 + 0.5 * (tau + 1.0) * (t1 - t0));
                node_x.push(v.seg_states[s][i + 1].clone());
                node_u.push(v.seg_controls[s][i].clone());
            }
        }
        Self {
            basis: basis.clone(),
            tf_s: v.tf_s,
            seg_bounds_s,
            seg_states: v.seg_states.clone(),
            node_t_s,
            node_x,
            node_u,
            x_final: v.x_final.clone(),
        }
    }

    /// State at time `t_s` (clamped to [0, tf]) from the segment's polynomial.
    pub fn state_at(&self, t_s: f64, out: &mut [f64]) {
        let t = t_s.clamp(0.0, self.tf_s);
        let k = self.seg_states.len();
        let mut s = ((t / self.tf_s) * k as f64).floor() as usize;
        if s >= k {
            s = k - 1;
        }
        let (t0, t1) = (self.seg_bounds_s[s], self.seg_bounds_s[s + 1]);
        let tau = 2.0 * (t - t0) / (t1 - t0) - 1.0;
        let m = self.basis.n() + 1;
        let mut l = vec![0.0; m];
        self.basis.lagrange_at(tau, &mut l);
        let nx = out.len();
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..m {
            for (i, o) in out.iter_mut().enumerate().take(nx) {
                *o += l[j] * self.seg_states[s][j][i];
            }
        }
    }

    /// Control at time `t_s`: linear between LG points, constant outside them.
    pub fn control_at(&self, t_s: f64, out: &mut [f64]) {
        let n = self.node_t_s.len();
        if t_s <= self.node_t_s[0] {
            out.copy_from_slice(&self.node_u[0]);
            return;
        }
        if t_s >= self.node_t_s[n - 1] {
            out.copy_from_slice(&self.node_u[n - 1]);
            return;
        }
        let k = self.node_t_s.partition_point(|&t| t <= t_s) - 1;
        let w = (t_s - self.node_t_s[k]) / (self.node_t_s[k + 1] - self.node_t_s[k]);
        for (i, o) in out.iter_mut().enumerate() {
            *o = (1.0 - w) * self.node_u[k][i] + w * self.node_u[k + 1][i];
        }
    }

    /// Difference between the last segment's polynomial at tf and the enforced final
    /// state, max over components (a measure of the interpolation's consistency).
    pub fn endpoint_defect(&self) -> f64 {
        let mut x = vec![0.0; self.x_final.len()];
        self.state_at(self.tf_s, &mut x);
        x.iter()
            .zip(&self.x_final)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }
}
