//! The continuous solution of a transcription: the state polynomial of each segment
//! (barycentric Lagrange interpolation through the segment's start state and its LG states)
//! and the control interpolant (per segment the Lagrange polynomial through its LG controls,
//! optionally clamped to the control bounds).

use model::Trajectory;

use super::diff_matrix::LgBasis;
use super::mesh::Mesh;
use super::transcription::NodeValues;

/// A continuous trajectory from node values.
#[derive(Debug, Clone)]
pub struct ContinuousSolution {
    mesh: Mesh,
    /// Per segment, the LG basis of its points.
    bases: Vec<LgBasis>,
    /// Final time, s.
    pub tf_s: f64,
    /// Segment boundaries t_0 = 0 < … < t_K = tf, s.
    pub seg_bounds_s: Vec<f64>,
    /// Per segment: the n_k + 1 support states (start, then LG).
    pub seg_states: Vec<Vec<Vec<f64>>>,
    /// Times of all LG points, s (segment-major, increasing).
    pub node_t_s: Vec<f64>,
    /// States at all LG points.
    pub node_x: Vec<Vec<f64>>,
    /// Controls at all LG points.
    pub node_u: Vec<Vec<f64>>,
    /// Final state (the goal enforced by the quadrature constraint).
    pub x_final: Vec<f64>,
    /// Per segment, the barycentric weights of its LG points (control interpolation).
    lg_bary: Vec<Vec<f64>>,
    /// Optional control bounds the interpolant is clamped to.
    u_bounds: Option<(Vec<f64>, Vec<f64>)>,
}

impl ContinuousSolution {
    /// Builds the continuous solution from node values; the mesh is theirs (segment k has
    /// as many LG points as `v.seg_controls[k]` holds).
    ///
    /// # Panics
    /// If a segment's size is outside [`super::mesh::SEGMENT_POINTS`] (values that come from
    /// a transcription never are).
    pub fn new(v: &NodeValues) -> Self {
        let mesh = Mesh::new(v.seg_controls.iter().map(Vec::len).collect())
            .expect("node values of a transcription mesh");
        Self::on_mesh(v, mesh)
    }

    /// Builds the continuous solution from node values on `mesh` (the mesh of the
    /// transcription they come from, whose segment widths [`Self::new`] cannot know when it
    /// has breaks, [`Mesh::with_breaks`]).
    ///
    /// # Panics
    /// If `mesh` has other point counts than the values' segments (values that come from
    /// the transcription of `mesh` never do).
    pub fn on_mesh(v: &NodeValues, mesh: Mesh) -> Self {
        assert!(
            mesh.points().len() == v.seg_controls.len()
                && mesh
                    .points()
                    .iter()
                    .zip(&v.seg_controls)
                    .all(|(&n, u)| n == u.len()),
            "invariant: node values of this mesh"
        );
        let mut bases: Vec<LgBasis> = Vec::with_capacity(mesh.segments());
        let mut lg_bary: Vec<Vec<f64>> = Vec::with_capacity(mesh.segments());
        for &n in mesh.points() {
            match bases.iter().position(|b| b.n() == n) {
                Some(j) => {
                    bases.push(bases[j].clone());
                    lg_bary.push(lg_bary[j].clone());
                }
                None => {
                    let b = LgBasis::new(n);
                    lg_bary.push(lg_barycentric(&b.support[1..]));
                    bases.push(b);
                }
            }
        }
        let seg_bounds_s = mesh.bounds_s(v.tf_s);
        let mut node_t_s = Vec::new();
        let mut node_x = Vec::new();
        let mut node_u = Vec::new();
        for (s, basis) in bases.iter().enumerate() {
            let (t0, t1) = (seg_bounds_s[s], seg_bounds_s[s + 1]);
            for i in 0..basis.n() {
                let tau = basis.support[i + 1];
                node_t_s.push(t0 + 0.5 * (tau + 1.0) * (t1 - t0));
                node_x.push(v.seg_states[s][i + 1].clone());
                node_u.push(v.seg_controls[s][i].clone());
            }
        }
        Self {
            lg_bary,
            u_bounds: None,
            mesh,
            bases,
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
        let s = self.mesh.segment_at(t, self.tf_s, &self.seg_bounds_s);
        let (t0, t1) = (self.seg_bounds_s[s], self.seg_bounds_s[s + 1]);
        let tau = 2.0 * (t - t0) / (t1 - t0) - 1.0;
        let m = self.bases[s].n() + 1;
        let mut l = vec![0.0; m];
        self.bases[s].lagrange_at(tau, &mut l);
        let nx = out.len();
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..m {
            for (i, o) in out.iter_mut().enumerate().take(nx) {
                *o += l[j] * self.seg_states[s][j][i];
            }
        }
    }

    /// State on segment `k`'s polynomial at τ ∈ [−1, 1] (τ = 1 is the polynomial's own end,
    /// which the quadrature constraint ties to the next segment's start to the solver's
    /// tolerance; [`Self::state_at`] gives the next segment's start there).
    pub fn segment_state_at(&self, k: usize, tau: f64, out: &mut [f64]) {
        let m = self.bases[k].n() + 1;
        let mut l = vec![0.0; m];
        self.bases[k].lagrange_at(tau, &mut l);
        out.iter_mut().for_each(|v| *v = 0.0);
        for (j, lj) in l.iter().enumerate() {
            for (o, s) in out.iter_mut().zip(&self.seg_states[k][j]) {
                *o += lj * s;
            }
        }
    }

    /// The LG points of segment k in τ ∈ (−1, 1), increasing.
    pub fn lg_tau(&self, k: usize) -> &[f64] {
        &self.bases[k].support[1..]
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The same solution with its control interpolant clamped to `[lb, ub]` (the thrust
    /// bounds: a polynomial through bang-bang values overshoots between the nodes).
    pub fn with_control_bounds(mut self, lb: &[f64], ub: &[f64]) -> Self {
        self.u_bounds = Some((lb.to_vec(), ub.to_vec()));
        self
    }

    /// Control at time `t_s` (clamped to [0, tf]): in each segment the Lagrange polynomial
    /// through its N LG-point controls (degree N − 1, barycentric form), the control
    /// representation that goes with the state polynomial of degree N, clamped to the control
    /// bounds if they were given.
    pub fn control_at(&self, t_s: f64, out: &mut [f64]) {
        let t = t_s.clamp(0.0, self.tf_s);
        let s = self.mesh.segment_at(t, self.tf_s, &self.seg_bounds_s);
        let (t0, t1) = (self.seg_bounds_s[s], self.seg_bounds_s[s + 1]);
        self.segment_control_at(s, 2.0 * (t - t0) / (t1 - t0) - 1.0, out);
    }

    /// Control on segment `k`'s interpolant at τ ∈ [−1, 1] (the one [`Self::control_at`]
    /// uses inside the segment, clamped to the control bounds if they were given).
    pub fn segment_control_at(&self, k: usize, tau: f64, out: &mut [f64]) {
        let n = self.bases[k].n();
        let lg = &self.bases[k].support[1..];
        let c = self.mesh.first(k);
        let nodes = &self.node_u[c..c + n];
        #[allow(clippy::float_cmp)] // exact hit of a node: the barycentric formula divides by 0
        if let Some(j) = lg.iter().position(|&x| x == tau) {
            out.copy_from_slice(&nodes[j]);
        } else {
            out.iter_mut().for_each(|v| *v = 0.0);
            let mut den = 0.0;
            for j in 0..n {
                let c = self.lg_bary[k][j] / (tau - lg[j]);
                den += c;
                for (o, u) in out.iter_mut().zip(&nodes[j]) {
                    *o += c * u;
                }
            }
            out.iter_mut().for_each(|v| *v /= den);
        }
        if let Some((lb, ub)) = &self.u_bounds {
            for ((o, l), u) in out.iter_mut().zip(lb).zip(ub) {
                *o = o.clamp(*l, *u);
            }
        }
    }

    /// The solution sampled at `n ≥ 2` equally spaced times over [0, tf] as a 6-state,
    /// 3-control trajectory (state polynomial, control interpolant); the last sample is the
    /// enforced final state.
    pub fn sample(&self, n: usize) -> Trajectory {
        let n = n.max(2);
        let mut tr = Trajectory::default();
        let mut x = [0.0; 6];
        let mut u = [0.0; 3];
        for k in 0..n {
            let t = self.tf_s * k as f64 / (n - 1) as f64;
            self.state_at(t, &mut x);
            self.control_at(t, &mut u);
            if k == n - 1 {
                x.copy_from_slice(&self.x_final);
            }
            tr.t_s.push(t);
            tr.states.push(x);
            tr.controls.push(u);
        }
        tr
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

/// Barycentric weights of the LG points alone, w_j = 1 / Π_{k≠j} 2(τ_j − τ_k), scaled to
/// max |w| = 1.
fn lg_barycentric(lg: &[f64]) -> Vec<f64> {
    let mut w: Vec<f64> = (0..lg.len())
        .map(|j| {
            let p: f64 = (0..lg.len())
                .filter(|&k| k != j)
                .map(|k| 2.0 * (lg[j] - lg[k]))
                .product();
            1.0 / p
        })
        .collect();
    let wmax = w.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if wmax > 0.0 && wmax.is_finite() {
        w.iter_mut().for_each(|v| *v /= wmax);
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpm::LgBasis;

    /// The control interpolant reproduces a polynomial of degree N − 1 exactly (and the
    /// node values themselves), per segment, on equal and unequal meshes; clamping applies
    /// the bounds.
    #[test]
    fn control_interpolant_is_exact_for_degree_n_minus_1() {
        for points in [vec![6, 6], vec![7, 6, 6]] {
            control_interpolant_case(&points);
        }
    }

    fn control_interpolant_case(points: &[usize]) {
        let mesh = Mesh::new(points.to_vec()).unwrap();
        let tf = 10.0;
        let bounds = mesh.bounds_s(tf);
        let poly = |t: f64| 1.0 + 0.3 * t - 0.05 * t.powi(3) + 0.001 * t.powi(5);
        let mut seg_states = Vec::new();
        let mut seg_controls = Vec::new();
        for (s, &n) in points.iter().enumerate() {
            let basis = LgBasis::new(n);
            let (t0, t1) = (bounds[s], bounds[s + 1]);
            seg_states.push(vec![vec![0.0]; n + 1]);
            seg_controls.push(
                basis.support[1..]
                    .iter()
                    .map(|&tau| vec![poly(t0 + 0.5 * (tau + 1.0) * (t1 - t0))])
                    .collect(),
            );
        }
        let v = NodeValues {
            tf_s: tf,
            seg_states,
            seg_controls,
            x_final: vec![0.0],
        };
        let sol = ContinuousSolution::new(&v);
        assert_eq!(sol.node_t_s.len(), mesh.total());
        let mut u = [0.0];
        for i in 0..=100 {
            let t = tf * i as f64 / 100.0;
            sol.control_at(t, &mut u);
            assert!(
                (u[0] - poly(t)).abs() < 1e-9 * (1.0 + poly(t).abs()),
                "t {t}: {} vs {}",
                u[0],
                poly(t)
            );
        }
        for (t, un) in sol.node_t_s.iter().zip(&sol.node_u) {
            sol.control_at(*t, &mut u);
            assert!((u[0] - un[0]).abs() < 1e-12);
        }
        let clamped = sol.with_control_bounds(&[0.9], &[1.5]);
        for i in 0..=100 {
            let t = tf * i as f64 / 100.0;
            clamped.control_at(t, &mut u);
            assert!((0.9..=1.5).contains(&u[0]));
            assert!((u[0] - poly(t).clamp(0.9, 1.5)).abs() < 1e-9);
        }
    }
}
