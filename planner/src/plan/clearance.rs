//! The clearance glue of the safe rounds: the proof of [`crate::clearance`] run over a
//! round's path against the formulation's clearance, whether that counts as clear, the
//! clearance numbers a plan reports, and the path points the next round adds where the path
//! is not clear.

use model::Obstacle;

use super::resolve::Resolved;
use crate::clearance::{self, PathScan};
use crate::gpm::{ContinuousSolution, PathPoint};

/// Proved accuracy of the path clearance the planner reports (m): the branch and bound of
/// [`crate::clearance::scan`] stops when every piece's bound is within this of the best value.
pub const PROOF_TOL_M: f64 = 2e-6;

/// What the proof may fall short of the safe clearance by and still count as clear (m): the
/// solver's feasibility tolerance at an active obstacle constraint (a violation of 1e-6 in
/// q is up to a few micrometres for obstacles of a few metres) plus [`PROOF_TOL_M`].
pub const SAFE_TOL_M: f64 = 1e-5;

/// Extra inflation of the obstacle at a path point over the clearance (m): the point sits at
/// the dip's old minimum, and the new minimum moves a little; with this the next round's
/// minimum is clear as well (measured on the safety campaign's fields).
pub const PATH_POINT_EXTRA_M: f64 = 2e-3;

/// The proof over `sol` against every obstacle, each with the threshold `clearance` (its
/// dips are where the path comes closer).
pub(super) fn scan_path(
    sol: &ContinuousSolution,
    obstacles: &[Obstacle],
    clearance: f64,
) -> PathScan {
    let thresholds = vec![clearance; obstacles.len()];
    clearance::scan(sol, obstacles, &thresholds, PROOF_TOL_M)
}

/// True when the proof shows every obstacle's clearance to [`SAFE_TOL_M`].
pub(super) fn proved_clear(scan: &PathScan, clearance: f64) -> bool {
    scan.per_obstacle
        .iter()
        .all(|c| c.lower_m >= clearance - SAFE_TOL_M)
}

/// The smallest of `v`, +∞ for none.
fn min_or_inf(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(f64::INFINITY, f64::min)
}

/// The clearance numbers of a plan: distances minus the radius `r` reserved for the vehicle.
pub(super) struct Clearances {
    /// The minimum at the LG points, m.
    pub(super) nodes_m: f64,
    /// The minimum attained over the continuous path, m.
    pub(super) path_m: f64,
    /// The proved lower bound over the continuous path, m.
    pub(super) path_lower_m: f64,
    /// Per obstacle, the minimum attained over the continuous path, m.
    pub(super) per_obstacle_m: Vec<f64>,
}

impl Clearances {
    /// The numbers of `scan` for a vehicle of radius `r`.
    pub(super) fn of(scan: &PathScan, r: f64) -> Self {
        Self {
            nodes_m: min_or_inf(scan.nodes_m.iter().map(|d| d - r)),
            path_m: min_path_clearance(scan, r),
            path_lower_m: min_or_inf(scan.per_obstacle.iter().map(|c| c.lower_m - r)),
            per_obstacle_m: scan.per_obstacle.iter().map(|c| c.attained_m - r).collect(),
        }
    }
}

/// The minimum clearance attained over the continuous path for a vehicle of radius `r`, m.
pub(super) fn min_path_clearance(scan: &PathScan, r: f64) -> f64 {
    min_or_inf(scan.per_obstacle.iter().map(|c| c.attained_m - r))
}

/// Path points for the next round: at every dip of `scan` below the clearance and on both
/// sides of it (an eighth of a mean LG gap away: the minimum moves when the dip is pushed
/// out), and at the attained minimum of every obstacle whose proof failed without a sampled
/// dip.
pub(super) fn new_path_points(
    scan: &PathScan,
    obstacles: &[Obstacle],
    r: &Resolved<'_>,
) -> Vec<PathPoint> {
    let clearance = r.clearance;
    let side = |segment: usize| 0.25 / (r.mesh.points()[segment] as f64 + 1.0);
    let extra = PATH_POINT_EXTRA_M.min(r.margin.max(PROOF_TOL_M));
    let inflated: Vec<Obstacle> = obstacles
        .iter()
        .map(|e| e.inflated(clearance + extra))
        .collect();
    let mut points: Vec<PathPoint> = scan
        .dips
        .iter()
        .flat_map(|d| {
            let side = side(d.segment);
            [d.tau - side, d.tau, d.tau + side].map(|tau| PathPoint {
                segment: d.segment,
                tau: tau.clamp(-1.0, 1.0),
                obstacle: inflated[d.obstacle].clone(),
            })
        })
        .collect();
    for (o, c) in scan.per_obstacle.iter().enumerate() {
        if c.lower_m < clearance - SAFE_TOL_M && !scan.dips.iter().any(|d| d.obstacle == o) {
            points.push(PathPoint {
                segment: c.segment,
                tau: c.tau,
                obstacle: inflated[o].clone(),
            });
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{min_time_10, plan};

    /// The minimum over `n` equally spaced samples of every segment's polynomial (τ = ±1
    /// included), and its largest step between samples relative to the obstacle (m).
    fn brute_minimum(sol: &ContinuousSolution, e: &Obstacle, n: usize) -> (f64, f64) {
        let mut x = vec![0.0; 6];
        let (mut best, mut step) = (f64::INFINITY, 0.0_f64);
        for k in 0..sol.seg_states.len() {
            let mut last: Option<[f64; 2]> = None;
            for i in 0..=n {
                sol.segment_state_at(k, -1.0 + 2.0 * i as f64 / n as f64, &mut x);
                let (t0, t1) = (sol.seg_bounds_s[k], sol.seg_bounds_s[k + 1]);
                let t = t0 + (t1 - t0) * i as f64 / n as f64;
                best = best.min(e.signed_distance_at(x[0], x[1], t));
                // the position relative to the obstacle's centre
                let c = e.center_at(t);
                let rel = [x[0] - c[0], x[1] - c[1]];
                if let Some(p) = last {
                    step = step.max((rel[0] - p[0]).hypot(rel[1] - p[1]));
                }
                last = Some(rel);
            }
        }
        (best, step)
    }

    #[test]
    fn the_proved_clearance_bounds_a_dense_sampling_from_below() {
        let (sc, opts) = min_time_10();
        let p = plan(&sc, &opts).expect("plan");
        let sol = &p.solution;
        // the scenario's obstacles and ellipses placed next to the path at 0.05-3 m, both
        // orientations: the path of 10 LG points cuts into some, passes others
        let mut obstacles = sc.obstacles.clone();
        let mut x = vec![0.0; 6];
        for (i, frac) in [0.15, 0.4, 0.6, 0.85].iter().enumerate() {
            sol.state_at(frac * sol.tf_s, &mut x);
            for (j, off) in [0.05, 0.5, 3.0].iter().enumerate() {
                let radii: [f64; 2] = if (i + j) % 2 == 0 {
                    [3.0, 0.4]
                } else {
                    [0.4, 3.0]
                };
                let r = radii[0].max(radii[1]);
                obstacles.push(Obstacle::ellipse([x[0] + off + r, x[1] - off - r], radii));
            }
            // a rotated superellipse beside the path, and circles that move across it at
            // 0.6 m/s: at the time of `frac` one's edge is 0.1 m from the path point, the
            // other's 0.7 m past it
            obstacles.push(Obstacle::superellipse(
                [x[0] + 1.2, x[1] - 1.2],
                [1.4, 0.5],
                4 + 2 * (i as u32 % 2),
                35.0 - 20.0 * i as f64,
            ));
            let t = frac * sol.tf_s;
            let (s, c) = x[2].sin_cos();
            let across = [-s * 0.6, c * 0.6];
            for gap in [0.1, -0.7] {
                let at_t = [x[0] + (1.0 + gap) * s, x[1] - (1.0 + gap) * c];
                obstacles.push(
                    Obstacle::circle([at_t[0] - across[0] * t, at_t[1] - across[1] * t], 1.0)
                        .moving(across),
                );
            }
        }
        let thresholds = vec![0.55; obstacles.len()];
        let scan = clearance::scan(sol, &obstacles, &thresholds, PROOF_TOL_M);
        for (o, e) in obstacles.iter().enumerate() {
            let c = scan.per_obstacle[o];
            // (the p > 2 distance is a search: fewer samples, the step accounts for them)
            let samples = if e.p == 2 { 200_000 } else { 20_000 };
            let (brute, step) = brute_minimum(sol, e, samples);
            // a proved bound is below every sample; the value found is attained (so at
            // least the true minimum, within the samples' spacing of the brute force)
            assert!(c.lower_m <= brute + 1e-12, "{o}: {c:?} above {brute}");
            assert!(
                c.attained_m - c.lower_m <= PROOF_TOL_M + 1e-12,
                "{o}: {c:?}"
            );
            assert!(c.attained_m <= brute + 1e-9, "{o}: {c:?} vs {brute}");
            assert!(
                c.attained_m >= brute - step,
                "{o}: {c:?} vs {brute} (step {step})"
            );
            // a dip below the threshold is reported exactly where the minimum is below it
            let dipped = scan.dips.iter().any(|d| d.obstacle == o);
            if brute < 0.55 - 1e-6 {
                assert!(dipped, "{o}: minimum {brute} below the threshold, no dip");
            }
            if brute > 0.55 + 1e-6 {
                assert!(!dipped, "{o}: minimum {brute} above the threshold, a dip");
            }
        }
        assert!(
            scan.dips.len() >= 2,
            "the test places obstacles across the path"
        );
    }
}
