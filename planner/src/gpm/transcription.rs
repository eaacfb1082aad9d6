//! The GPM transcription of a free- or fixed-final-time optimal control problem into an
//! [`Nlp`], single- or multi-interval.
//!
//! ```text
//! t ∈ [0, tf] is cut into K segments of n_k LG points ([`Mesh`]); segment k maps
//! τ ∈ [−1, 1] to t = tf·α_k·(s_k + (τ + 1)/2), so dt/dτ = α_k·tf/2 with α_k = n_k/N its share
//! of the N points (1/K for equal segments).
//! Per segment: support values S_k (segment start state), X_1..X_n at the LG points,
//! controls U_1..U_n at the LG points.
//!   collocation   Σ_j D_ij X_j − (α_k tf/2) f(X_i, U_i) = 0        i = 1..n_k  (eq. 12)
//!   quadrature    E_k − S_k − (α_k tf/2) Σ_i w_i f(X_i, U_i) = 0             (eq. 13)
//! with S_0 = X_start, E_{K−1} = X_goal fixed, and E_k = S_{k+1} shared (continuity).
//!   cost          J = w_time tf + w_energy Σ_k (α_k tf/2) Σ_i w_i |U_i|²     (eq. 15)
//!   obstacles     q_m(x_i, y_i, t_i) ≥ 0 at every LG point                  (eq. 14)
//!                 (q = (X^p + Y^p + ε^p)^(1/p) − (1 + ε^p)^(1/p) in the obstacle's scaled
//!                 frame at t_i = tf·θ_i: the same boundary and feasible set as the paper's
//!                 P-criterion h = X^p + Y^p − 1, see `model::Shape::q`)
//!   path points   q_p(x(τ_p), y(τ_p)) ≥ 0 at extra points between the LG points, with
//!                 x(τ) = Σ_j L_j(τ) X_j the segment's state polynomial (optional, see
//!                 [`PathPoint`])
//! ```
//!
//! With K = 1 this is exactly the paper's transcription. Variables are scaled by their
//! bounds (x/x_scale), collocation and quadrature rows by the state scale, the cost by its
//! value at the initial guess, so every quantity the SQP sees is O(1).
//!
//! Decision vector layout, segment by segment: for each LG point `[X (nx), U (nu)]`, then
//! the segment's end state `E_k` unless it is the goal; `tf` last when free. The Lagrangian
//! Hessian is block diagonal by LG point plus the `tf` row and column (an arrow), which the
//! SQP convexifies block by block.
//!
//! # Moving obstacles
//!
//! A moving obstacle's row at a point of time fraction θ (t = tf·θ, fixed by the mesh) is
//! q(p − c(tf·θ)) with the centre c piecewise linear in time, so with a free tf it couples
//! the point's position with tf:
//!
//! ```text
//! ∂q/∂tf = −θ ∇q·ċ      ∂²q/∂p∂tf = −θ H ċ      ∂²q/∂tf² = θ² ċᵀ H ċ      (c̈ = 0)
//! ```
//!
//! (H = ∇²q). The tf column of the row and the (position, tf) and (tf, tf) Hessian entries
//! are in the fixed patterns for every moving obstacle; at a waypoint's time ċ jumps and
//! the right derivative is used.

use model::{Obstacle, Shape};

use super::diff_matrix::LgBasis;
use super::dynamics::Dynamics;
use super::mesh::Mesh;
use crate::error::PlannerError;
use crate::nlp::Nlp;

/// How the final time is treated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FinalTime {
    /// Free, within bounds (s).
    Free {
        /// Lower bound, s.
        lb_s: f64,
        /// Upper bound, s.
        ub_s: f64,
    },
    /// Fixed, s.
    Fixed(f64),
}

/// An optimal control problem for the transcription.
#[derive(Debug, Clone)]
pub struct OcpProblem<D> {
    /// Dynamics (affine in the control).
    pub dynamics: D,
    /// Initial state (fixed).
    pub x0: Vec<f64>,
    /// Final state (fixed).
    pub xf: Vec<f64>,
    /// State lower bounds.
    pub x_lb: Vec<f64>,
    /// State upper bounds.
    pub x_ub: Vec<f64>,
    /// Control lower bounds.
    pub u_lb: Vec<f64>,
    /// Control upper bounds.
    pub u_ub: Vec<f64>,
    /// Final time.
    pub final_time: FinalTime,
    /// Weight of tf.
    pub w_time: f64,
    /// Weight of ∫|u|² dt.
    pub w_energy: f64,
    /// Keep-out regions on the state components (0, 1) (P-criterion shapes, standing or
    /// moving), enforced at every LG point at its time.
    pub obstacles: Vec<Obstacle>,
}

impl<D: Dynamics> OcpProblem<D> {
    /// Checks dimensions and finiteness.
    ///
    /// # Errors
    /// [`PlannerError`] naming the field.
    pub fn validate(&self) -> Result<(), PlannerError> {
        let (nx, nu) = (self.dynamics.nx(), self.dynamics.nu());
        for (what, v, n) in [
            ("x0", &self.x0, nx),
            ("xf", &self.xf, nx),
            ("x_lb", &self.x_lb, nx),
            ("x_ub", &self.x_ub, nx),
            ("u_lb", &self.u_lb, nu),
            ("u_ub", &self.u_ub, nu),
        ] {
            if v.len() != n {
                return Err(PlannerError::Dimension {
                    what,
                    expected: n,
                    got: v.len(),
                });
            }
        }
        if !self.obstacles.is_empty() && nx < 2 {
            return Err(PlannerError::invalid(
                "obstacles",
                "need states 0 and 1 to be the position (nx >= 2)",
            ));
        }
        for (what, v) in [("x0", &self.x0), ("xf", &self.xf)] {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(PlannerError::NonFinite { what, iter: 0 });
            }
        }
        for i in 0..nx {
            if self.x_lb[i].is_nan() || self.x_ub[i].is_nan() || self.x_lb[i] >= self.x_ub[i] {
                return Err(PlannerError::invalid(
                    format!("x bounds [{i}]"),
                    "need lb < ub",
                ));
            }
        }
        for i in 0..nu {
            if !(self.u_lb[i].is_finite() && self.u_ub[i].is_finite())
                || self.u_lb[i] >= self.u_ub[i]
            {
                return Err(PlannerError::invalid(
                    format!("u bounds [{i}]"),
                    "need finite lb < ub",
                ));
            }
        }
        if !(self.w_time.is_finite()
            && self.w_energy.is_finite()
            && self.w_time >= 0.0
            && self.w_energy >= 0.0)
        {
            return Err(PlannerError::invalid("weights", "must be finite and >= 0"));
        }
        match self.final_time {
            FinalTime::Free { lb_s, ub_s } => {
                if !(lb_s.is_finite() && ub_s.is_finite() && lb_s > 0.0 && lb_s < ub_s) {
                    return Err(PlannerError::invalid(
                        "final_time",
                        "need 0 < lb < ub, finite",
                    ));
                }
            }
            FinalTime::Fixed(t) => {
                if !(t.is_finite() && t > 0.0) {
                    return Err(PlannerError::invalid(
                        "final_time",
                        "fixed tf must be finite and > 0",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// An obstacle constraint at a point of a segment's state polynomial between its LG points:
/// q(x(τ), y(τ), t(τ)) ≥ 0 for `obstacle`, where x(τ) = Σ_j L_j(τ) X_j interpolates the segment's
/// start state and its LG states (the continuous path of [`super::ContinuousSolution`]).
/// The safe formulation adds one where the path between the nodes comes too close to an
/// obstacle (an exchange method for the semi-infinite constraint "clear at every t").
///
/// Its Hessian couples the positions of every support point of the segment.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    /// Segment index k.
    pub segment: usize,
    /// Position in the segment, τ ∈ [−1, 1].
    pub tau: f64,
    /// The (inflated) obstacle kept out at that point.
    pub obstacle: Obstacle,
}

/// An obstacle placed at a point's time t = tf·θ, with what a row needs of its motion.
struct ObstacleAt {
    /// The shape at t.
    shape: Shape,
    /// True when the obstacle moves (its rows have a tf column).
    moving: bool,
    /// θ·ċ(t), m/s (the centre's rate of change per unit tf).
    theta_vel: [f64; 2],
}

impl ObstacleAt {
    fn new(o: &Obstacle, tf_s: f64, theta: f64) -> Self {
        let t = tf_s * theta;
        let moving = o.is_moving();
        let v = if moving { o.velocity_at(t) } else { [0.0; 2] };
        Self {
            shape: o.at(t),
            moving,
            theta_vel: [theta * v[0], theta * v[1]],
        }
    }

    /// ∂(−q)/∂tf = θ ∇q·ċ from the position gradient `g` = ∇q.
    fn dtf(&self, g: [f64; 2]) -> f64 {
        g[0] * self.theta_vel[0] + g[1] * self.theta_vel[1]
    }

    /// The second derivatives of −q with tf from the position Hessian `hq` = ∇²q:
    /// (∂²(−q)/∂x∂tf, ∂²(−q)/∂y∂tf, ∂²(−q)/∂tf²) = (θ H ċ, −θ² ċᵀ H ċ).
    fn dtf2(&self, hq: [f64; 3]) -> (f64, f64, f64) {
        let [vx, vy] = self.theta_vel;
        let hv = [hq[0] * vx + hq[1] * vy, hq[1] * vx + hq[2] * vy];
        (hv[0], hv[1], -(vx * hv[0] + vy * hv[1]))
    }
}

/// Node values of a (possibly non-converged) transcription point, unscaled.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeValues {
    /// Final time, s.
    pub tf_s: f64,
    /// Per segment: start state S_k then the LG states (n_k + 1 vectors of nx).
    pub seg_states: Vec<Vec<Vec<f64>>>,
    /// Per segment: the LG controls (n_k vectors of nu).
    pub seg_controls: Vec<Vec<Vec<f64>>>,
    /// Final state E_{K−1} (the goal).
    pub x_final: Vec<f64>,
}

/// The transcription: an [`Nlp`] over the scaled decision vector.
#[derive(Debug, Clone)]
pub struct GpmTranscription<D> {
    problem: OcpProblem<D>,
    mesh: Mesh,
    /// Per segment, the LG basis of its n_k points.
    bases: Vec<LgBasis>,
    /// Per state, the scale of its variable and of its collocation and quadrature rows.
    pub(super) x_scale: Vec<f64>,
    u_scale: Vec<f64>,
    tf_scale: f64,
    /// The objective's scale, 1/cost_ref (the NLP objective is J·obj_scale).
    pub(super) obj_scale: f64,
    jx_rows: Vec<Vec<usize>>,
    ju_rows: Vec<Vec<usize>>,
    path_points: Vec<PathPoint>,
    /// Per path point, the Lagrange weights L_j(τ_p) of its segment's n_k + 1 support points.
    path_weights: Vec<Vec<f64>>,
}

fn bound_scale(lb: f64, ub: f64) -> f64 {
    let m = match (lb.is_finite(), ub.is_finite()) {
        (true, true) => lb.abs().max(ub.abs()),
        (true, false) => lb.abs(),
        (false, true) => ub.abs(),
        (false, false) => 1.0,
    };
    if m > 0.0 { m } else { 1.0 }
}

impl<D: Dynamics> GpmTranscription<D> {
    /// Transcribes `problem` on `mesh`; `tf_ref_s` and `cost_ref` (positive) set the scaling
    /// of tf and of the cost.
    ///
    /// # Errors
    /// [`PlannerError`] for invalid problems or scalings.
    pub fn new(
        problem: OcpProblem<D>,
        mesh: Mesh,
        tf_ref_s: f64,
        cost_ref: f64,
    ) -> Result<Self, PlannerError> {
        problem.validate()?;
        if !(tf_ref_s.is_finite() && tf_ref_s > 0.0 && cost_ref.is_finite() && cost_ref > 0.0) {
            return Err(PlannerError::invalid(
                "scaling",
                "tf_ref_s and cost_ref must be finite and > 0",
            ));
        }
        let (nx, nu) = (problem.dynamics.nx(), problem.dynamics.nu());
        let x_scale = (0..nx)
            .map(|i| bound_scale(problem.x_lb[i], problem.x_ub[i]))
            .collect();
        let u_scale = (0..nu)
            .map(|i| bound_scale(problem.u_lb[i], problem.u_ub[i]))
            .collect();
        let mut jx_rows = vec![Vec::new(); nx];
        for (i, j) in problem.dynamics.jx_pattern() {
            jx_rows[i].push(j);
        }
        let mut ju_rows = vec![Vec::new(); nx];
        for (i, j) in problem.dynamics.ju_pattern() {
            ju_rows[i].push(j);
        }
        let tf_scale = match problem.final_time {
            FinalTime::Free { .. } => tf_ref_s,
            FinalTime::Fixed(t) => t,
        };
        let mut bases: Vec<LgBasis> = Vec::with_capacity(mesh.segments());
        for &n in mesh.points() {
            let b = match bases.iter().find(|b| b.n() == n) {
                Some(b) => b.clone(),
                None => LgBasis::new(n),
            };
            bases.push(b);
        }
        Ok(Self {
            bases,
            problem,
            mesh,
            x_scale,
            u_scale,
            tf_scale,
            obj_scale: 1.0 / cost_ref,
            jx_rows,
            ju_rows,
            path_points: Vec::new(),
            path_weights: Vec::new(),
        })
    }

    /// The same transcription with obstacle constraints at `points` too (after the LG-point
    /// obstacle rows, in this order).
    ///
    /// # Errors
    /// [`PlannerError`] for a segment out of range, a τ outside [−1, 1], a
    /// degenerate ellipse, or a problem without a position (nx < 2).
    pub fn with_path_points(mut self, points: Vec<PathPoint>) -> Result<Self, PlannerError> {
        if !points.is_empty() && self.nx() < 2 {
            return Err(PlannerError::invalid(
                "path_points",
                "need states 0 and 1 to be the position (nx >= 2)",
            ));
        }
        for (i, p) in points.iter().enumerate() {
            let ok = p.segment < self.segments()
                && p.tau.is_finite()
                && (-1.0..=1.0).contains(&p.tau)
                && p.obstacle.radii.iter().all(|r| r.is_finite() && *r > 0.0)
                && p.obstacle.center.iter().all(|c| c.is_finite());
            if !ok {
                return Err(PlannerError::invalid(
                    format!("path_points[{i}]"),
                    format!(
                        "need a segment < {}, tau in [-1, 1] and a finite obstacle, got {p:?}",
                        self.segments()
                    ),
                ));
            }
        }
        self.path_weights = points
            .iter()
            .map(|p| {
                let basis = &self.bases[p.segment];
                let mut l = vec![0.0; basis.n() + 1];
                basis.lagrange_at(p.tau, &mut l);
                l
            })
            .collect();
        self.path_points = points;
        Ok(self)
    }

    /// The path points of this transcription.
    pub fn path_points(&self) -> &[PathPoint] {
        &self.path_points
    }

    /// Number of obstacle rows at the LG points (the path points' rows follow).
    fn node_obstacle_rows(&self) -> usize {
        self.mesh.total() * self.problem.obstacles.len()
    }

    /// Scaled column of the position (x, its y follows) of support point j of segment k
    /// (j = 0 the segment's start state, j ≥ 1 LG point j), if it is a variable.
    fn support_col(&self, k: usize, j: usize) -> Option<usize> {
        if j == 0 {
            self.start_var(k)
        } else {
            Some(self.node(k, j - 1))
        }
    }

    /// Visits every obstacle row at the LG points: (its index among the inequality rows, the
    /// LG point's base column, its position (x, y) in m, the obstacle there).
    fn for_each_node_obstacle(
        &self,
        z: &[f64],
        mut f: impl FnMut(usize, usize, (f64, f64), &ObstacleAt),
    ) {
        if self.problem.obstacles.is_empty() {
            return;
        }
        let tf = self.tf(z);
        for k in 0..self.segments() {
            for i in 0..self.points(k) {
                let b = self.node(k, i);
                let xy = (z[b] * self.x_scale[0], z[b + 1] * self.x_scale[1]);
                let theta = self.node_theta(k, i);
                for (o, e) in self.problem.obstacles.iter().enumerate() {
                    f(self.row_obs(k, i, o), b, xy, &ObstacleAt::new(e, tf, theta));
                }
            }
        }
    }

    /// Time fraction θ = t/tf of LG point i of segment k.
    fn node_theta(&self, k: usize, i: usize) -> f64 {
        self.mesh.time_s(1.0, k, self.bases[k].support[i + 1])
    }

    /// Time fraction θ = t/tf of path point p.
    fn path_theta(&self, p: usize) -> f64 {
        let pt = &self.path_points[p];
        self.mesh.time_s(1.0, pt.segment, pt.tau)
    }

    /// Position (x, y) of path point `p` on its segment's state polynomial, m.
    fn path_xy(&self, z: &[f64], p: usize) -> (f64, f64) {
        let k = self.path_points[p].segment;
        let (mut x, mut y) = (0.0, 0.0);
        for (j, &l) in self.path_weights[p].iter().enumerate() {
            let (xj, yj) = match self.support_col(k, j) {
                Some(c) => (z[c] * self.x_scale[0], z[c + 1] * self.x_scale[1]),
                None => (self.problem.x0[0], self.problem.x0[1]),
            };
            x += l * xj;
            y += l * yj;
        }
        (x, y)
    }

    /// The problem.
    pub fn problem(&self) -> &OcpProblem<D> {
        &self.problem
    }

    /// The LG basis of segment k.
    pub fn basis(&self, k: usize) -> &LgBasis {
        &self.bases[k]
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Number of segments K.
    pub fn segments(&self) -> usize {
        self.mesh.segments()
    }

    /// LG points n_k of segment k.
    fn points(&self, k: usize) -> usize {
        self.mesh.points()[k]
    }

    fn nx(&self) -> usize {
        self.problem.dynamics.nx()
    }
    fn nu(&self) -> usize {
        self.problem.dynamics.nu()
    }
    fn nxu(&self) -> usize {
        self.nx() + self.nu()
    }
    fn tf_free(&self) -> bool {
        matches!(self.problem.final_time, FinalTime::Free { .. })
    }
    /// Index of the tf variable, if tf is free.
    pub fn tf_index(&self) -> Option<usize> {
        if self.tf_free() {
            Some(self.mesh.total() * self.nxu() + (self.segments() - 1) * self.nx())
        } else {
            None
        }
    }
    /// Base index of LG point i (0-based; i = n_k is the end state) of segment k: the
    /// segments before it hold c_k LG points and k end states.
    pub(super) fn node(&self, k: usize, i: usize) -> usize {
        (self.mesh.first(k) + i) * self.nxu() + k * self.nx()
    }
    /// Base index of the start state of segment k, if it is a variable.
    fn start_var(&self, k: usize) -> Option<usize> {
        if k == 0 {
            None
        } else {
            Some(self.node(k, 0) - self.nx())
        }
    }
    /// Base index of the end state of segment k, if it is a variable.
    fn end_var(&self, k: usize) -> Option<usize> {
        if k + 1 == self.segments() {
            None
        } else {
            Some(self.node(k, self.points(k)))
        }
    }
    pub(super) fn alpha(&self, k: usize) -> f64 {
        self.mesh.alpha(k)
    }
    fn tf(&self, z: &[f64]) -> f64 {
        match self.tf_index() {
            Some(i) => z[i] * self.tf_scale,
            None => self.tf_scale,
        }
    }
    pub(super) fn state_at(&self, z: &[f64], base: usize, out: &mut [f64]) {
        for s in 0..self.nx() {
            out[s] = z[base + s] * self.x_scale[s];
        }
    }
    pub(super) fn control_at(&self, z: &[f64], base: usize, out: &mut [f64]) {
        let nx = self.nx();
        for c in 0..self.nu() {
            out[c] = z[base + nx + c] * self.u_scale[c];
        }
    }
    fn seg_start(&self, z: &[f64], k: usize, out: &mut [f64]) {
        match self.start_var(k) {
            Some(b) => self.state_at(z, b, out),
            None => out.copy_from_slice(&self.problem.x0),
        }
    }

    /// Packs unscaled node values into a decision vector.
    ///
    /// # Errors
    /// [`PlannerError::Dimension`] if the shapes do not match this transcription.
    pub fn pack(&self, v: &NodeValues) -> Result<Vec<f64>, PlannerError> {
        let (nx, nu) = (self.nx(), self.nu());
        if v.seg_states.len() != self.segments() || v.seg_controls.len() != self.segments() {
            return Err(PlannerError::Dimension {
                what: "segments in node values",
                expected: self.segments(),
                got: v.seg_states.len(),
            });
        }
        let mut z = vec![0.0; self.n()];
        for k in 0..self.segments() {
            let n = self.points(k);
            if v.seg_states[k].len() != n + 1 || v.seg_controls[k].len() != n {
                return Err(PlannerError::Dimension {
                    what: "LG points in node values",
                    expected: n,
                    got: v.seg_controls[k].len(),
                });
            }
            for i in 0..n {
                let b = self.node(k, i);
                let (x, u) = (&v.seg_states[k][i + 1], &v.seg_controls[k][i]);
                if x.len() != nx || u.len() != nu {
                    return Err(PlannerError::Dimension {
                        what: "state/control length in node values",
                        expected: nx,
                        got: x.len(),
                    });
                }
                for s in 0..nx {
                    z[b + s] = x[s] / self.x_scale[s];
                }
                for c in 0..nu {
                    z[b + nx + c] = u[c] / self.u_scale[c];
                }
            }
            if let Some(b) = self.end_var(k) {
                let e = &v.seg_states[k + 1][0];
                for s in 0..nx {
                    z[b + s] = e[s] / self.x_scale[s];
                }
            }
        }
        if let Some(i) = self.tf_index() {
            z[i] = v.tf_s / self.tf_scale;
        }
        Ok(z)
    }

    /// Unpacks a decision vector into unscaled node values.
    pub fn unpack(&self, z: &[f64]) -> NodeValues {
        let (nx, nu) = (self.nx(), self.nu());
        let mut seg_states = Vec::with_capacity(self.segments());
        let mut seg_controls = Vec::with_capacity(self.segments());
        for k in 0..self.segments() {
            let n = self.points(k);
            let mut xs = Vec::with_capacity(n + 1);
            let mut s0 = vec![0.0; nx];
            self.seg_start(z, k, &mut s0);
            xs.push(s0);
            let mut us = Vec::with_capacity(n);
            for i in 0..n {
                let mut x = vec![0.0; nx];
                let mut u = vec![0.0; nu];
                self.state_at(z, self.node(k, i), &mut x);
                self.control_at(z, self.node(k, i), &mut u);
                xs.push(x);
                us.push(u);
            }
            seg_states.push(xs);
            seg_controls.push(us);
        }
        NodeValues {
            tf_s: self.tf(z),
            seg_states,
            seg_controls,
            x_final: self.problem.xf.clone(),
        }
    }

    /// Times of the LG points of segment k for final time tf, s.
    pub fn node_times(&self, tf_s: f64, k: usize) -> Vec<f64> {
        self.bases[k].support[1..]
            .iter()
            .map(|&tau| self.mesh.time_s(tf_s, k, tau))
            .collect()
    }

    /// Objective in physical units (J = w_time tf + w_energy ∫|u|²) and the energy term.
    pub fn physical_cost(&self, z: &[f64]) -> (f64, f64) {
        let e = self.energy(z);
        (
            self.problem.w_time * self.tf(z) + self.problem.w_energy * e,
            e,
        )
    }

    fn energy(&self, z: &[f64]) -> f64 {
        let nx = self.nx();
        let tf = self.tf(z);
        // equal segments: one factor α tf/2 over the whole sum, as it always was computed
        let uniform = self.mesh.is_uniform();
        let (mut total, mut e) = (0.0, 0.0);
        for k in 0..self.segments() {
            for i in 0..self.points(k) {
                let b = self.node(k, i) + nx;
                let u2: f64 = (0..self.nu())
                    .map(|c| (z[b + c] * self.u_scale[c]).powi(2))
                    .sum();
                e += self.bases[k].weights[i] * u2;
            }
            if !uniform {
                total += 0.5 * self.alpha(k) * tf * e;
                e = 0.0;
            }
        }
        if uniform {
            0.5 * self.alpha(0) * tf * e
        } else {
            total
        }
    }

    /// Per-node f, ∂f/∂x, ∂f/∂u (segment-major).
    fn node_derivs(&self, z: &[f64], with_jac: bool) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (nx, nu) = (self.nx(), self.nu());
        let nn = self.mesh.total();
        let mut f = vec![0.0; nn * nx];
        let mut jx = if with_jac {
            vec![0.0; nn * nx * nx]
        } else {
            Vec::new()
        };
        let mut ju = if with_jac {
            vec![0.0; nn * nx * nu]
        } else {
            Vec::new()
        };
        let mut x = vec![0.0; nx];
        let mut u = vec![0.0; nu];
        for k in 0..self.segments() {
            for i in 0..self.points(k) {
                let p = self.mesh.first(k) + i;
                let b = self.node(k, i);
                self.state_at(z, b, &mut x);
                self.control_at(z, b, &mut u);
                self.problem
                    .dynamics
                    .f(&x, &u, &mut f[p * nx..(p + 1) * nx]);
                if with_jac {
                    self.problem.dynamics.jacobians(
                        &x,
                        &u,
                        &mut jx[p * nx * nx..(p + 1) * nx * nx],
                        &mut ju[p * nx * nu..(p + 1) * nx * nu],
                    );
                }
            }
        }
        (f, jx, ju)
    }

    /// Collocation row of state s at LG point i of segment k (the segments before it have
    /// c_k collocation and k quadrature row blocks).
    pub(super) fn row_col(&self, k: usize, i: usize, s: usize) -> usize {
        (self.mesh.first(k) + k + i) * self.nx() + s
    }
    /// Quadrature row of state s of segment k.
    pub(super) fn row_quad(&self, k: usize, s: usize) -> usize {
        self.row_col(k, self.points(k), s)
    }
    fn row_obs(&self, k: usize, i: usize, o: usize) -> usize {
        (self.mesh.first(k) + i) * self.problem.obstacles.len() + o
    }

    /// Visits the Jacobian entries (row, col, value) in a fixed order.
    fn for_each_jac(&self, z: &[f64], with_values: bool, mut emit: impl FnMut(usize, usize, f64)) {
        let (nx, nu, nn) = (self.nx(), self.nu(), self.mesh.total());
        let (f, jx, ju) = if with_values {
            self.node_derivs(z, true)
        } else {
            (
                vec![0.0; nn * nx],
                vec![0.0; nn * nx * nx],
                vec![0.0; nn * nx * nu],
            )
        };
        let tf = if with_values { self.tf(z) } else { 1.0 };
        let tfi = self.tf_index();
        let m_eq = self.m_eq();
        for k in 0..self.segments() {
            let (n, a, basis) = (self.points(k), self.alpha(k), &self.bases[k]);
            let sv = self.start_var(k);
            for i in 0..n {
                let p = self.mesh.first(k) + i;
                let b = self.node(k, i);
                for s in 0..nx {
                    let row = self.row_col(k, i, s);
                    let c = 0.5 * a * tf / self.x_scale[s];
                    if let Some(sb) = sv {
                        emit(row, sb + s, basis.d_at(i + 1, 0));
                    }
                    for j in 1..=n {
                        emit(row, self.node(k, j - 1) + s, basis.d_at(i + 1, j));
                    }
                    for &s2 in &self.jx_rows[s] {
                        emit(
                            row,
                            b + s2,
                            -c * jx[p * nx * nx + s * nx + s2] * self.x_scale[s2],
                        );
                    }
                    for &cc in &self.ju_rows[s] {
                        emit(
                            row,
                            b + nx + cc,
                            -c * ju[p * nx * nu + s * nu + cc] * self.u_scale[cc],
                        );
                    }
                    if let Some(t) = tfi {
                        emit(
                            row,
                            t,
                            -0.5 * a * self.tf_scale / self.x_scale[s] * f[p * nx + s],
                        );
                    }
                }
            }
            for s in 0..nx {
                let row = self.row_quad(k, s);
                if let Some(eb) = self.end_var(k) {
                    emit(row, eb + s, 1.0);
                }
                if let Some(sb) = sv {
                    emit(row, sb + s, -1.0);
                }
                let mut fsum = 0.0;
                for i in 0..n {
                    let p = self.mesh.first(k) + i;
                    let b = self.node(k, i);
                    let w = basis.weights[i];
                    let c = 0.5 * a * tf * w / self.x_scale[s];
                    for &s2 in &self.jx_rows[s] {
                        emit(
                            row,
                            b + s2,
                            -c * jx[p * nx * nx + s * nx + s2] * self.x_scale[s2],
                        );
                    }
                    for &cc in &self.ju_rows[s] {
                        emit(
                            row,
                            b + nx + cc,
                            -c * ju[p * nx * nu + s * nu + cc] * self.u_scale[cc],
                        );
                    }
                    fsum += w * f[p * nx + s];
                }
                if let Some(t) = tfi {
                    emit(row, t, -0.5 * a * self.tf_scale / self.x_scale[s] * fsum);
                }
            }
        }
        self.for_each_node_obstacle(z, |row, b, (x, y), e| {
            let g = e.shape.q_grad(x, y);
            emit(m_eq + row, b, -g[0] * self.x_scale[0]);
            emit(m_eq + row, b + 1, -g[1] * self.x_scale[1]);
            if let (Some(t), true) = (tfi, e.moving) {
                emit(m_eq + row, t, e.dtf(g) * self.tf_scale);
            }
        });
        let first = m_eq + self.node_obstacle_rows();
        let tf_z = self.tf(z);
        for (p, pt) in self.path_points.iter().enumerate() {
            let e = ObstacleAt::new(&pt.obstacle, tf_z, self.path_theta(p));
            let g = if with_values {
                let (x, y) = self.path_xy(z, p);
                e.shape.q_grad(x, y)
            } else {
                [0.0; 2]
            };
            for (j, &l) in self.path_weights[p].iter().enumerate() {
                if let Some(c) = self.support_col(pt.segment, j) {
                    emit(first + p, c, -g[0] * l * self.x_scale[0]);
                    emit(first + p, c + 1, -g[1] * l * self.x_scale[1]);
                }
            }
            if let (Some(t), true) = (tfi, e.moving) {
                emit(first + p, t, e.dtf(g) * self.tf_scale);
            }
        }
    }

    /// Visits the upper-triangle Hessian entries in a fixed order.
    fn for_each_hess(
        &self,
        z: &[f64],
        sigma: f64,
        y: &[f64],
        with_values: bool,
        mut emit: impl FnMut(usize, usize, f64),
    ) {
        let (nx, nu) = (self.nx(), self.nu());
        let nxu = nx + nu;
        let tfi = self.tf_index();
        let tf = if with_values { self.tf(z) } else { 1.0 };
        let m_eq = self.m_eq();
        let mut blk = vec![0.0; nxu * nxu];
        let mut col = vec![0.0; nxu];
        // the (tf, tf) entry: moving obstacles' second derivatives in tf
        let mut h_tf_tf = 0.0;
        let mut mu = vec![0.0; nx];
        let mut hx = vec![0.0; nx * nx];
        let mut x = vec![0.0; nx];
        let mut u = vec![0.0; nu];
        let mut jx = vec![0.0; nx * nx];
        let mut ju = vec![0.0; nx * nu];
        let so = sigma * self.obj_scale;
        for k in 0..self.segments() {
            let a = self.alpha(k);
            for i in 0..self.points(k) {
                let b = self.node(k, i);
                let w = self.bases[k].weights[i];
                if with_values {
                    blk.iter_mut().for_each(|v| *v = 0.0);
                    col.iter_mut().for_each(|v| *v = 0.0);
                    for s in 0..nx {
                        mu[s] = (y[self.row_col(k, i, s)] + w * y[self.row_quad(k, s)])
                            / self.x_scale[s];
                    }
                    self.state_at(z, b, &mut x);
                    self.control_at(z, b, &mut u);
                    self.problem.dynamics.hessian_xx(&x, &u, &mu, &mut hx);
                    self.problem.dynamics.jacobians(&x, &u, &mut jx, &mut ju);
                    let c = -0.5 * a * tf;
                    for p in 0..nx {
                        for q in 0..nx {
                            blk[p * nxu + q] =
                                c * hx[p * nx + q] * self.x_scale[p] * self.x_scale[q];
                        }
                    }
                    // obstacles: y_o · ∇²(−q)
                    let theta = self.node_theta(k, i);
                    for (o, e) in self.problem.obstacles.iter().enumerate() {
                        let yo = y[m_eq + self.row_obs(k, i, o)];
                        let e = ObstacleAt::new(e, tf, theta);
                        let hq = e.shape.q_hess(x[0], x[1]);
                        let (sx, sy) = (self.x_scale[0], self.x_scale[1]);
                        blk[0] -= yo * hq[0] * sx * sx;
                        blk[1] -= yo * hq[1] * sx * sy;
                        blk[nxu] -= yo * hq[1] * sx * sy;
                        blk[nxu + 1] -= yo * hq[2] * sy * sy;
                        if e.moving && tfi.is_some() {
                            let (hx_t, hy_t, h_tt) = e.dtf2(hq);
                            col[0] += yo * hx_t * sx * self.tf_scale;
                            col[1] += yo * hy_t * sy * self.tf_scale;
                            h_tf_tf += yo * h_tt * self.tf_scale * self.tf_scale;
                        }
                    }
                    // energy
                    for cc in 0..nu {
                        blk[(nx + cc) * nxu + nx + cc] +=
                            so * self.problem.w_energy * a * tf * w * self.u_scale[cc].powi(2);
                    }
                    if tfi.is_some() {
                        let ct = -0.5 * a * self.tf_scale;
                        for p in 0..nx {
                            col[p] += ct
                                * (0..nx).map(|s| mu[s] * jx[s * nx + p]).sum::<f64>()
                                * self.x_scale[p];
                        }
                        for cc in 0..nu {
                            col[nx + cc] = ct
                                * (0..nx).map(|s| mu[s] * ju[s * nu + cc]).sum::<f64>()
                                * self.u_scale[cc]
                                + so * self.problem.w_energy
                                    * a
                                    * self.tf_scale
                                    * w
                                    * u[cc]
                                    * self.u_scale[cc];
                        }
                    }
                }
                for p in 0..nxu {
                    for q in p..nxu {
                        emit(b + p, b + q, blk[p * nxu + q]);
                    }
                }
                if let Some(t) = tfi {
                    for p in 0..nxu {
                        emit(b + p, t, col[p]);
                    }
                }
            }
        }
        // path points: y_p · ∇²(−q) at x(τ_p), spread over the support points' positions
        // by L_a L_b (upper triangle: column a's entry before column b's when a < b)
        for (p, pt) in self.path_points.iter().enumerate() {
            let sxy = [self.x_scale[0], self.x_scale[1]];
            let e = ObstacleAt::new(&pt.obstacle, tf, self.path_theta(p));
            let (hq, ht) = if with_values {
                let yp = y[m_eq + self.node_obstacle_rows() + p];
                let (px, py) = self.path_xy(z, p);
                let hq = e.shape.q_hess(px, py);
                let (hx_t, hy_t, h_tt) = e.dtf2(hq);
                (hq.map(|h| -yp * h), [yp * hx_t, yp * hy_t, yp * h_tt])
            } else {
                ([0.0; 3], [0.0; 3])
            };
            let h = |r: usize, c: usize| if r == c { hq[2 * r] } else { hq[1] };
            let w = &self.path_weights[p];
            for (a, &la) in w.iter().enumerate() {
                let Some(ca) = self.support_col(pt.segment, a) else {
                    continue;
                };
                for (b, &lb) in w.iter().enumerate() {
                    let Some(cb) = self.support_col(pt.segment, b) else {
                        continue;
                    };
                    for r in 0..2 {
                        for c in 0..2 {
                            if ca + r <= cb + c && (a != b || r <= c) {
                                emit(ca + r, cb + c, h(r, c) * la * lb * sxy[r] * sxy[c]);
                            }
                        }
                    }
                }
                if let (Some(t), true) = (tfi, e.moving) {
                    for r in 0..2 {
                        emit(ca + r, t, ht[r] * la * sxy[r] * self.tf_scale);
                    }
                }
            }
            if e.moving && tfi.is_some() {
                h_tf_tf += ht[2] * self.tf_scale * self.tf_scale;
            }
        }
        if let Some(t) = tfi {
            emit(t, t, h_tf_tf);
        }
    }
}

impl<D: Dynamics> Nlp for GpmTranscription<D> {
    fn n(&self) -> usize {
        self.mesh.total() * self.nxu()
            + (self.segments() - 1) * self.nx()
            + usize::from(self.tf_free())
    }
    fn m_eq(&self) -> usize {
        (self.mesh.total() + self.segments()) * self.nx()
    }
    fn m_ineq(&self) -> usize {
        self.node_obstacle_rows() + self.path_points.len()
    }
    fn bounds(&self, lb: &mut [f64], ub: &mut [f64]) {
        let (nx, nu) = (self.nx(), self.nu());
        let p = &self.problem;
        for k in 0..self.segments() {
            for i in 0..self.points(k) {
                let b = self.node(k, i);
                for s in 0..nx {
                    lb[b + s] = p.x_lb[s] / self.x_scale[s];
                    ub[b + s] = p.x_ub[s] / self.x_scale[s];
                }
                for c in 0..nu {
                    lb[b + nx + c] = p.u_lb[c] / self.u_scale[c];
                    ub[b + nx + c] = p.u_ub[c] / self.u_scale[c];
                }
            }
            if let Some(b) = self.end_var(k) {
                for s in 0..nx {
                    lb[b + s] = p.x_lb[s] / self.x_scale[s];
                    ub[b + s] = p.x_ub[s] / self.x_scale[s];
                }
            }
        }
        if let (Some(i), FinalTime::Free { lb_s, ub_s }) = (self.tf_index(), p.final_time) {
            lb[i] = lb_s / self.tf_scale;
            ub[i] = ub_s / self.tf_scale;
        }
    }
    fn objective(&self, z: &[f64]) -> f64 {
        self.physical_cost(z).0 * self.obj_scale
    }
    fn gradient(&self, z: &[f64], g: &mut [f64]) {
        g.iter_mut().for_each(|v| *v = 0.0);
        let nx = self.nx();
        let tf = self.tf(z);
        let we = self.problem.w_energy * self.obj_scale;
        if we != 0.0 {
            for k in 0..self.segments() {
                let a = self.alpha(k);
                for i in 0..self.points(k) {
                    let b = self.node(k, i) + nx;
                    let w = self.bases[k].weights[i];
                    for c in 0..self.nu() {
                        g[b + c] = we * a * tf * w * z[b + c] * self.u_scale[c] * self.u_scale[c];
                    }
                }
            }
        }
        if let Some(t) = self.tf_index() {
            let e_over_tf = if tf > 0.0 { self.energy(z) / tf } else { 0.0 };
            g[t] = (self.problem.w_time * self.obj_scale + we * e_over_tf) * self.tf_scale;
        }
    }
    fn constraints(&self, z: &[f64], c_eq: &mut [f64], g_ineq: &mut [f64]) {
        let nx = self.nx();
        let (f, _, _) = self.node_derivs(z, false);
        let tf = self.tf(z);
        let mut s0 = vec![0.0; nx];
        for k in 0..self.segments() {
            let (n, a, basis, c) = (
                self.points(k),
                self.alpha(k),
                &self.bases[k],
                self.mesh.first(k),
            );
            self.seg_start(z, k, &mut s0);
            for i in 0..n {
                let p = c + i;
                for s in 0..nx {
                    let mut v = basis.d_at(i + 1, 0) * s0[s] / self.x_scale[s];
                    for j in 1..=n {
                        v += basis.d_at(i + 1, j) * z[self.node(k, j - 1) + s];
                    }
                    c_eq[self.row_col(k, i, s)] =
                        v - 0.5 * a * tf * f[p * nx + s] / self.x_scale[s];
                }
            }
            for s in 0..nx {
                let e = match self.end_var(k) {
                    Some(b) => z[b + s] * self.x_scale[s],
                    None => self.problem.xf[s],
                };
                let mut q = 0.0;
                for i in 0..n {
                    q += basis.weights[i] * f[(c + i) * nx + s];
                }
                c_eq[self.row_quad(k, s)] = (e - s0[s] - 0.5 * a * tf * q) / self.x_scale[s];
            }
        }
        self.for_each_node_obstacle(z, |row, _, (x, y), e| g_ineq[row] = -e.shape.q(x, y));
        let first = self.node_obstacle_rows();
        for (p, pt) in self.path_points.iter().enumerate() {
            let (x, y) = self.path_xy(z, p);
            let e = ObstacleAt::new(&pt.obstacle, tf, self.path_theta(p));
            g_ineq[first + p] = -e.shape.q(x, y);
        }
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        let z = vec![0.0; self.n()];
        self.for_each_jac(&z, false, |r, c, _| v.push((r, c)));
        v
    }
    fn jacobian_values(&self, z: &[f64], vals: &mut [f64]) {
        let mut k = 0;
        self.for_each_jac(z, true, |_, _, v| {
            vals[k] = v;
            k += 1;
        });
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        let z = vec![0.0; self.n()];
        self.for_each_hess(&z, 0.0, &[], false, |r, c, _| v.push((r, c)));
        v
    }
    fn hessian_values(&self, z: &[f64], sigma: f64, y: &[f64], vals: &mut [f64]) {
        let mut k = 0;
        self.for_each_hess(z, sigma, y, true, |_, _, v| {
            vals[k] = v;
            k += 1;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpm::dynamics::AuvDynamics;
    use crate::linalg::CscPattern;

    fn auv_problem(final_time: FinalTime, w_energy: f64) -> OcpProblem<AuvDynamics> {
        let pi = std::f64::consts::PI;
        OcpProblem {
            dynamics: AuvDynamics(model::AuvModel {
                params: model::VehicleParams::default(),
                drag: model::DragForm::Smooth { eps: 0.05 },
            }),
            x0: vec![0.0, 0.0, pi / 3.0, 0.0, 0.0, 0.0],
            xf: vec![25.0, 25.0, pi / 6.0, 0.0, 0.0, 0.0],
            x_lb: vec![0.0, 0.0, -pi, -1.0, -1.0, -pi / 6.0],
            x_ub: vec![30.0, 30.0, pi, 1.0, 1.0, pi / 6.0],
            u_lb: vec![-53.0; 3],
            u_ub: vec![74.0; 3],
            final_time,
            w_time: 1.0,
            w_energy,
            // a circle, an ellipse, a rotated superellipse, and moving ones (a constant
            // velocity, and waypoints whose only break is beyond every node's time)
            obstacles: vec![
                Obstacle::circle([10.0, 10.0], 2.0),
                Obstacle::ellipse([12.0, 15.0], [1.0, 2.5]),
                Obstacle::superellipse([11.0, 12.0], [2.0, 1.0], 4, 30.0),
                Obstacle::superellipse([9.0, 14.0], [1.5, 1.0], 2, 20.0).moving([0.2, -0.1]),
                Obstacle::superellipse([14.0, 9.0], [1.0, 1.3], 6, -40.0)
                    .through(vec![[1000.0, 40.0, 2.0]]),
            ],
        }
    }

    fn test_point(t: &GpmTranscription<AuvDynamics>) -> Vec<f64> {
        (0..t.n())
            .map(|i| 0.3 + 0.4 * ((i as f64) * 0.7).sin())
            .collect()
    }

    /// Path points of the derivative test: in the first segment (its start is the fixed
    /// X_start) and, with several segments, in the last (its start is a variable); and on
    /// the moving obstacles, whose rows couple the support points with tf.
    fn test_path_points(problem: &OcpProblem<AuvDynamics>, segs: usize) -> Vec<PathPoint> {
        let mut points = vec![PathPoint {
            segment: 0,
            tau: 0.3,
            obstacle: problem.obstacles[0].clone(),
        }];
        if segs > 1 {
            points.push(PathPoint {
                segment: segs - 1,
                tau: -0.7,
                obstacle: problem.obstacles[1].clone(),
            });
        }
        // moving obstacles at path points: their rows couple the support points with tf
        points.push(PathPoint {
            segment: 0,
            tau: -0.2,
            obstacle: problem.obstacles[3].clone(),
        });
        points.push(PathPoint {
            segment: segs - 1,
            tau: 0.6,
            obstacle: problem.obstacles[4].clone(),
        });
        points
    }

    /// Gradient, Jacobian and Lagrangian Hessian against central differences, single- and
    /// multi-interval, free and fixed tf.
    #[test]
    fn derivatives_match_finite_differences() {
        let free = FinalTime::Free {
            lb_s: 1.0,
            ub_s: 500.0,
        };
        for (mesh, ft) in [
            (vec![5], free),
            (vec![5, 5, 5], free),
            (vec![5, 4, 6], free),
            (vec![5, 5], FinalTime::Fixed(60.0)),
            (vec![4, 5], FinalTime::Fixed(60.0)),
        ] {
            let segs = mesh.len();
            let problem = auv_problem(ft, 2.7e-3);
            let points = test_path_points(&problem, segs);
            let n_points = points.len();
            let t = GpmTranscription::new(problem, Mesh::new(mesh).unwrap(), 60.0, 200.0)
                .unwrap()
                .with_path_points(points)
                .unwrap();
            let z = test_point(&t);
            let (n, me, mi) = (t.n(), t.m_eq(), t.m_ineq());
            assert_eq!(mi, t.node_obstacle_rows() + n_points);
            let m = me + mi;
            let h = 1e-6;
            let mut g = vec![0.0; n];
            t.gradient(&z, &mut g);
            let jp = t.jacobian_pattern();
            let mut jv = vec![0.0; jp.len()];
            t.jacobian_values(&z, &mut jv);
            let jpat = CscPattern::new(m, n, &jp);
            let mut jnz = vec![0.0; jpat.nnz()];
            jpat.scatter(&jv, &mut jnz);
            let mut dense_j = vec![0.0; m * n];
            for j in 0..n {
                for p in jpat.colptr[j]..jpat.colptr[j + 1] {
                    dense_j[jpat.rowval[p] * n + j] = jnz[p];
                }
            }
            let cons = |zz: &[f64]| {
                let mut c = vec![0.0; me];
                let mut gi = vec![0.0; mi];
                t.constraints(zz, &mut c, &mut gi);
                c.extend(gi);
                c
            };
            let y: Vec<f64> = (0..m).map(|i| ((i as f64) * 1.3).cos()).collect();
            let grad_l = |zz: &[f64]| {
                // ∇f + Jᵀy by finite differences of the Lagrangian value
                let lag = |w: &[f64]| {
                    t.objective(w) + cons(w).iter().zip(&y).map(|(a, b)| a * b).sum::<f64>()
                };
                let mut out = vec![0.0; n];
                for j in 0..n {
                    let (mut zp, mut zm) = (zz.to_vec(), zz.to_vec());
                    zp[j] += h;
                    zm[j] -= h;
                    out[j] = (lag(&zp) - lag(&zm)) / (2.0 * h);
                }
                out
            };
            for j in 0..n {
                let (mut zp, mut zm) = (z.clone(), z.clone());
                zp[j] += h;
                zm[j] -= h;
                let fd = (t.objective(&zp) - t.objective(&zm)) / (2.0 * h);
                assert!(
                    (fd - g[j]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "segs {segs} grad[{j}] {} vs {fd}",
                    g[j]
                );
                let (cp, cm) = (cons(&zp), cons(&zm));
                for i in 0..m {
                    let fd = (cp[i] - cm[i]) / (2.0 * h);
                    let an = dense_j[i * n + j];
                    assert!(
                        (fd - an).abs() < 1e-5 * (1.0 + fd.abs()),
                        "segs {segs} J[{i},{j}] {an} vs {fd}"
                    );
                }
            }
            // Hessian: FD of the analytic Lagrangian gradient ∇f + Jᵀy
            let hp = t.hessian_pattern();
            let mut hv = vec![0.0; hp.len()];
            t.hessian_values(&z, 1.0, &y, &mut hv);
            let mut dense_h = vec![0.0; n * n];
            for (k, &(r, c)) in hp.iter().enumerate() {
                dense_h[r * n + c] += hv[k];
                if r != c {
                    dense_h[c * n + r] += hv[k];
                }
            }
            let analytic_grad_l = |zz: &[f64]| {
                let mut gg = vec![0.0; n];
                t.gradient(zz, &mut gg);
                let mut jv = vec![0.0; jp.len()];
                t.jacobian_values(zz, &mut jv);
                for (k, &(r, c)) in jp.iter().enumerate() {
                    gg[c] += jv[k] * y[r];
                }
                gg
            };
            // the two Lagrangian gradients agree (a check of the FD helper itself)
            let gl_fd = grad_l(&z);
            let gl_an = analytic_grad_l(&z);
            for j in 0..n {
                assert!((gl_fd[j] - gl_an[j]).abs() < 1e-5 * (1.0 + gl_an[j].abs()));
            }
            // the p = 6 shape's third derivatives make a step of 1e-5 leave a truncation
            // error of 2e-5 (relative) in one column; 3e-6 is still far above rounding
            let h2 = 3e-6;
            for j in 0..n {
                let (mut zp, mut zm) = (z.clone(), z.clone());
                zp[j] += h2;
                zm[j] -= h2;
                let (gp, gm) = (analytic_grad_l(&zp), analytic_grad_l(&zm));
                for i in 0..n {
                    let fd = (gp[i] - gm[i]) / (2.0 * h2);
                    let an = dense_h[i * n + j];
                    assert!(
                        (fd - an).abs() < 1e-5 * (1.0 + fd.abs()),
                        "segs {segs} H[{i},{j}] {an} vs {fd}"
                    );
                }
            }
        }
    }
}
