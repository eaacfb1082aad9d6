//! The clearance of a plan's continuous path, proved: for each obstacle a lower bound of the
//! signed distance from the state polynomial's position to the obstacle (at the same time,
//! when it moves) over the whole of [0, tf], and the places where the path comes closer
//! than a threshold.
//!
//! # The bound
//!
//! On segment k the position p(τ) = Σ_j L_j(τ) X_j is a polynomial of degree N in
//! τ ∈ [−1, 1]. Its Chebyshev coefficients follow exactly from its values at N + 1
//! Chebyshev points, those of p′ from the standard recurrence, and |p′(τ)| ≤ Σ |c′_j| on
//! [−1, 1] because |T_j| ≤ 1: so V_k = (2 / (t_{k+1} − t_k)) · √(Bx² + By²) bounds the
//! speed of the path on the whole segment (m/s). The signed distance to a shape is
//! 1-Lipschitz in the position and in the shape's translation, so with the obstacle's
//! largest speed v_o, d(t) is (V_k + v_o)-Lipschitz, and on a sub-interval of width w with
//! end values d_a, d_b (V_k standing for V_k + v_o)
//!
//! ```text
//! min d ≥ (d_a + d_b − V_k w) / 2        (min(d_a, d_b) when |d_a − d_b| ≥ V_k w)
//! ```
//!
//! Each segment is cut at its LG points and every gap into [`SAMPLES_PER_GAP`] pieces;
//! per obstacle the pieces whose bound cannot fall below the best distance found minus the
//! tolerance are dropped (first with the cheap bound |p − c(t)| − R ≤ d, R the shape's
//! circumradius bound, without the exact distance), the rest bisected (branch and bound) until every piece's bound is
//! within the tolerance of the best value. The result is a value attained on the path and
//! a proved lower bound at most the tolerance below it. A bisection deeper than
//! [`MAX_DEPTH`] keeps its (valid, looser) bound.
//!
//! The path is each segment's polynomial on its own interval, τ = 1 included (the
//! segment's end, which the quadrature constraint ties to the next segment's start state to
//! the solver's tolerance).

use model::Obstacle;

use crate::gpm::ContinuousSolution;

/// Pieces each gap between neighbouring support times of a segment is first cut into.
pub const SAMPLES_PER_GAP: usize = 20;

/// Bisections of one piece at most.
pub const MAX_DEPTH: usize = 48;

/// What is proved about one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathClearance {
    /// The smallest signed distance found on the path (attained at `t_s`), m.
    pub attained_m: f64,
    /// A proved lower bound of the signed distance over the whole path, m (≤ `attained_m`).
    pub lower_m: f64,
    /// Where `attained_m` is attained, s.
    pub t_s: f64,
    /// The segment of that point.
    pub segment: usize,
    /// Its position in the segment, τ ∈ [−1, 1].
    pub tau: f64,
}

/// A local minimum of the distance to one obstacle below a threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dip {
    /// Obstacle index.
    pub obstacle: usize,
    /// Segment of the minimum.
    pub segment: usize,
    /// Its position in the segment, τ ∈ [−1, 1].
    pub tau: f64,
    /// Its time, s.
    pub t_s: f64,
    /// The signed distance there, m.
    pub distance_m: f64,
}

/// The proof over every obstacle, and the dips below the thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct PathScan {
    /// Per obstacle, in order.
    pub per_obstacle: Vec<PathClearance>,
    /// Per obstacle, the smallest distance at the LG points, m.
    pub nodes_m: Vec<f64>,
    /// Local minima of the distance below each obstacle's threshold, by obstacle then time.
    pub dips: Vec<Dip>,
}

/// Chebyshev bound of the speed (m/s) of segment k's position polynomial.
fn speed_bound(sol: &ContinuousSolution, k: usize) -> f64 {
    let m = sol.seg_states[k].len(); // N + 1 support points: degree N
    let mut x = vec![0.0; sol.seg_states[k][0].len()];
    let mut vals = [vec![0.0; m], vec![0.0; m]];
    let theta = |i: usize| std::f64::consts::PI * (i as f64 + 0.5) / m as f64;
    for i in 0..m {
        sol.segment_state_at(k, theta(i).cos(), &mut x);
        vals[0][i] = x[0];
        vals[1][i] = x[1];
    }
    let mut b = [0.0; 2];
    for (axis, v) in vals.iter().enumerate() {
        // c_j = (2/m) Σ_i v_i cos(j θ_i), c_0 halved: exact for degree ≤ m − 1
        let c: Vec<f64> = (0..m)
            .map(|j| {
                let s: f64 = (0..m).map(|i| v[i] * (j as f64 * theta(i)).cos()).sum();
                let s = 2.0 * s / m as f64;
                if j == 0 { 0.5 * s } else { s }
            })
            .collect();
        // derivative: d_{j−1} = d_{j+1} + 2 j c_j (j = m − 1 … 1), d_0 halved
        let mut d = vec![0.0; m + 1];
        for j in (1..m).rev() {
            d[j - 1] = d[j + 1] + 2.0 * j as f64 * c[j];
        }
        d[0] *= 0.5;
        let sum: f64 = d.iter().map(|v| v.abs()).sum();
        // rounding of the sums: a relative slack far above it
        b[axis] = sum * (1.0 + 1e-9) + 1e-12;
    }
    let (t0, t1) = (sol.seg_bounds_s[k], sol.seg_bounds_s[k + 1]);
    2.0 / (t1 - t0) * b[0].hypot(b[1])
}

/// One piece of a segment: τ and the position at both ends.
#[derive(Debug, Clone, Copy)]
struct Piece {
    tau: [f64; 2],
    pos: [[f64; 2]; 2],
    depth: usize,
}

/// The clearance scan of `sol` against `obstacles`: proved per-obstacle minima to within
/// `tol_m`, and the local minima below `threshold_m[o]` (refined by golden-section search).
///
/// # Panics
/// Never on a solution from a transcription; `threshold_m` must have one entry per obstacle
/// (a caller's invariant, checked).
pub fn scan(
    sol: &ContinuousSolution,
    obstacles: &[Obstacle],
    threshold_m: &[f64],
    tol_m: f64,
) -> PathScan {
    assert_eq!(
        threshold_m.len(),
        obstacles.len(),
        "one threshold per obstacle"
    );
    let nodes_m = obstacles
        .iter()
        .map(|e| {
            sol.node_x
                .iter()
                .zip(&sol.node_t_s)
                .map(|(p, &t)| e.signed_distance_at(p[0], p[1], t))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let sampled = Sampled::new(sol);
    let mut per_obstacle = Vec::with_capacity(obstacles.len());
    let mut dips = Vec::new();
    for (o, e) in obstacles.iter().enumerate() {
        per_obstacle.push(sampled.prove(sol, e, tol_m));
        sampled.dips(sol, o, e, threshold_m[o], &mut dips);
    }
    PathScan {
        per_obstacle,
        nodes_m,
        dips,
    }
}

/// The path sampled for the scan: per segment the sample τ ([-1, LG points, 1], every gap in
/// `SAMPLES_PER_GAP` pieces), the positions there and the speed bound.
struct Sampled {
    seg_taus: Vec<Vec<f64>>,
    samples: Vec<Vec<[f64; 2]>>,
    speed: Vec<f64>,
}

impl Sampled {
    fn new(sol: &ContinuousSolution) -> Self {
        let segs = sol.seg_states.len();
        let seg_taus: Vec<Vec<f64>> = (0..segs)
            .map(|k| {
                let mut knots = vec![-1.0];
                knots.extend_from_slice(sol.lg_tau(k));
                knots.push(1.0);
                let mut taus = Vec::with_capacity((knots.len() - 1) * SAMPLES_PER_GAP + 1);
                for w in knots.windows(2) {
                    for j in 0..SAMPLES_PER_GAP {
                        taus.push(w[0] + (w[1] - w[0]) * j as f64 / SAMPLES_PER_GAP as f64);
                    }
                }
                taus.push(1.0);
                taus
            })
            .collect();
        let mut pos_at = position_at(sol);
        let samples = (0..segs)
            .map(|k| seg_taus[k].iter().map(|&t| pos_at(k, t)).collect())
            .collect();
        Self {
            speed: (0..segs).map(|k| speed_bound(sol, k)).collect(),
            seg_taus,
            samples,
        }
    }

    /// The proved minimum of the signed distance to `e` over the path, to within `tol_m`: a
    /// Lipschitz branch and bound on the sample's pieces, the cheap bound (distance to the
    /// circumscribed circle) pruning first.
    fn prove(&self, sol: &ContinuousSolution, e: &Obstacle, tol_m: f64) -> PathClearance {
        let mut pos_at = position_at(sol);
        let rmax = e.shape().circumradius_m();
        let v_o = e.max_speed_mps();
        let cheap = |p: [f64; 2], k: usize, tau: f64| {
            let c = e.center_at(seg_time(sol, k, tau));
            (p[0] - c[0]).hypot(p[1] - c[1]) - rmax
        };
        let exact = |p: [f64; 2], k: usize, tau: f64| {
            e.signed_distance_at(p[0], p[1], seg_time(sol, k, tau))
        };
        // the best value so far, from the sample of the smallest cheap bound
        let (mut best, mut best_at) = (f64::INFINITY, (0, -1.0));
        let mut best_cheap = f64::INFINITY;
        for (k, row) in self.samples.iter().enumerate() {
            for (i, &p) in row.iter().enumerate() {
                let tau = self.seg_taus[k][i];
                let c = cheap(p, k, tau);
                if c < best_cheap {
                    best_cheap = c;
                    best_at = (k, tau);
                    best = exact(p, k, tau);
                }
            }
        }
        let mut lower = best;
        let mut stack: Vec<(usize, Piece)> = Vec::new();
        for (k, row) in self.samples.iter().enumerate() {
            let w_s = sol.seg_bounds_s[k + 1] - sol.seg_bounds_s[k];
            let taus = &self.seg_taus[k];
            let speed = self.speed[k] + v_o;
            for i in 0..row.len() - 1 {
                let (ca, cb) = (cheap(row[i], k, taus[i]), cheap(row[i + 1], k, taus[i + 1]));
                let width = 0.5 * (taus[i + 1] - taus[i]) * w_s;
                if piece_bound(ca, cb, speed * width) >= best - tol_m {
                    lower = lower.min(piece_bound(ca, cb, speed * width));
                    continue;
                }
                stack.push((
                    k,
                    Piece {
                        tau: [taus[i], taus[i + 1]],
                        pos: [row[i], row[i + 1]],
                        depth: 0,
                    },
                ));
            }
        }
        while let Some((k, pc)) = stack.pop() {
            let w_s = sol.seg_bounds_s[k + 1] - sol.seg_bounds_s[k];
            let (da, db) = (
                exact(pc.pos[0], k, pc.tau[0]),
                exact(pc.pos[1], k, pc.tau[1]),
            );
            for (d, tau) in [(da, pc.tau[0]), (db, pc.tau[1])] {
                if d < best {
                    best = d;
                    best_at = (k, tau);
                }
            }
            let width = 0.5 * (pc.tau[1] - pc.tau[0]) * w_s;
            let lb = piece_bound(da, db, (self.speed[k] + v_o) * width);
            if lb >= best - tol_m || pc.depth >= MAX_DEPTH {
                lower = lower.min(lb);
                continue;
            }
            let mid = 0.5 * (pc.tau[0] + pc.tau[1]);
            let pm = pos_at(k, mid);
            for (tau, pos) in [
                ([pc.tau[0], mid], [pc.pos[0], pm]),
                ([mid, pc.tau[1]], [pm, pc.pos[1]]),
            ] {
                stack.push((
                    k,
                    Piece {
                        tau,
                        pos,
                        depth: pc.depth + 1,
                    },
                ));
            }
        }
        PathClearance {
            attained_m: best,
            lower_m: lower.min(best),
            t_s: seg_time(sol, best_at.0, best_at.1),
            segment: best_at.0,
            tau: best_at.1,
        }
    }

    /// The dips of obstacle `o` (`e`): local minima of the sampled distance below `below`,
    /// refined by golden-section search.
    fn dips(
        &self,
        sol: &ContinuousSolution,
        o: usize,
        e: &Obstacle,
        below: f64,
        dips: &mut Vec<Dip>,
    ) {
        let mut pos_at = position_at(sol);
        let rmax = e.shape().circumradius_m();
        let cheap = |p: [f64; 2], t: f64| {
            let c = e.center_at(t);
            (p[0] - c[0]).hypot(p[1] - c[1]) - rmax
        };
        let exact = |p: [f64; 2], t: f64| e.signed_distance_at(p[0], p[1], t);
        for (k, row) in self.samples.iter().enumerate() {
            let taus = &self.seg_taus[k];
            let d: Vec<f64> = row
                .iter()
                .zip(taus)
                .map(|(&p, &tau)| {
                    let t = seg_time(sol, k, tau);
                    if cheap(p, t) < below + 1.0 {
                        exact(p, t)
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            for i in 0..d.len() {
                let left = if i > 0 { d[i - 1] } else { f64::INFINITY };
                let right = d.get(i + 1).copied().unwrap_or(f64::INFINITY);
                if !(d[i] <= left && d[i] <= right && d[i] < below + 0.5) {
                    continue;
                }
                let (a, b) = (taus[i.saturating_sub(1)], taus[(i + 1).min(taus.len() - 1)]);
                let mut f = |tau: f64| exact(pos_at(k, tau), seg_time(sol, k, tau));
                let r = model::golden_section(a, b, model::GoldenStop::Steps(40), false, &mut f);
                let (tau, dist) = r.best();
                let (tau, dist) = if d[i] < dist {
                    (taus[i], d[i])
                } else {
                    (tau, dist)
                };
                if dist < below {
                    dips.push(Dip {
                        obstacle: o,
                        segment: k,
                        tau,
                        t_s: seg_time(sol, k, tau),
                        distance_m: dist,
                    });
                }
            }
        }
    }
}

/// The position on segment k at τ, evaluated into one state buffer.
fn position_at(sol: &ContinuousSolution) -> impl FnMut(usize, f64) -> [f64; 2] + '_ {
    let mut x = vec![0.0; sol.seg_states[0][0].len()];
    move |k, tau| {
        sol.segment_state_at(k, tau, &mut x);
        [x[0], x[1]]
    }
}

/// The time of τ on segment k, s.
fn seg_time(sol: &ContinuousSolution, k: usize, tau: f64) -> f64 {
    let (t0, t1) = (sol.seg_bounds_s[k], sol.seg_bounds_s[k + 1]);
    t0 + 0.5 * (tau + 1.0) * (t1 - t0)
}

/// The Lipschitz bound of the minimum on a piece with end values `a`, `b` and `lw` = the
/// speed bound times the piece's duration.
fn piece_bound(a: f64, b: f64, lw: f64) -> f64 {
    if (a - b).abs() >= lw {
        a.min(b)
    } else {
        0.5 * (a + b - lw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpm::{LgBasis, NodeValues};

    /// A two-segment solution whose positions wiggle, on an unequal mesh (n + 1 and n LG
    /// points).
    fn wiggle(n: usize) -> ContinuousSolution {
        let mesh = crate::gpm::Mesh::new(vec![n + 1, n]).unwrap();
        let tf = 40.0;
        let bounds = mesh.bounds_s(tf);
        let pos = |t: f64| {
            [
                t + 3.0 * (0.4 * t).sin(),
                2.0 * (0.25 * t).cos() - 0.01 * t * t,
            ]
        };
        let mut seg_states = Vec::new();
        let mut seg_controls = Vec::new();
        for (k, &m) in mesh.points().iter().enumerate() {
            let basis = LgBasis::new(m);
            let (t0, t1) = (bounds[k], bounds[k + 1]);
            let at = |tau: f64| {
                let p = pos(t0 + 0.5 * (tau + 1.0) * (t1 - t0));
                vec![p[0], p[1], 0.0, 0.0, 0.0, 0.0]
            };
            seg_states.push(basis.support.iter().map(|&tau| at(tau)).collect());
            seg_controls.push(vec![vec![0.0; 3]; m]);
        }
        let v = NodeValues {
            tf_s: tf,
            seg_states,
            seg_controls,
            x_final: vec![0.0; 6],
        };
        ContinuousSolution::new(&v)
    }

    #[test]
    fn the_speed_bound_is_above_every_finite_difference_speed() {
        for n in [4, 10, 30] {
            let sol = wiggle(n);
            let mut x = vec![0.0; 6];
            for k in 0..2 {
                let bound = speed_bound(&sol, k);
                let dt = (sol.seg_bounds_s[k + 1] - sol.seg_bounds_s[k]) / 2.0;
                let m = 20_000;
                let mut last = [0.0; 2];
                let mut fastest = 0.0_f64;
                for i in 0..=m {
                    sol.segment_state_at(k, -1.0 + 2.0 * i as f64 / m as f64, &mut x);
                    if i > 0 {
                        let h = 2.0 * dt / m as f64;
                        fastest = fastest.max((x[0] - last[0]).hypot(x[1] - last[1]) / h);
                    }
                    last = [x[0], x[1]];
                }
                assert!(bound >= fastest, "n {n} segment {k}: {bound} < {fastest}");
                // and not absurdly loose
                assert!(
                    bound <= 4.0 * fastest,
                    "n {n} segment {k}: {bound} vs {fastest}"
                );
            }
        }
    }
}
