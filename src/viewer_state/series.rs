//! Time series the viewer draws: a trajectory with the hull clearance at every sample, and
//! the hull outline at a pose.

use model::{Control, Hull, Obstacle, Scenario, Shape, State, Trajectory};
use sim::HullShape;
use tracker::TrackResult;

/// Most samples kept of a series for drawing (the first and the last are always kept).
pub const MAX_DRAWN_SAMPLES: usize = 4000;

/// A trajectory (state and thrust) with the smallest hull clearance over the obstacles at
/// each sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Samples: times strictly increasing, states and thrust.
    pub traj: Trajectory,
    /// Smallest hull clearance over all obstacles at each sample, m; `None` without
    /// obstacles (one entry per sample).
    pub clearance_m: Vec<Option<f64>>,
}

impl Series {
    /// A trajectory with the clearance of the scenario's hull computed at every sample.
    pub fn with_hull_clearance(sc: &Scenario, traj: Trajectory) -> Self {
        let clearance_m = traj
            .states
            .iter()
            .zip(&traj.t_s)
            .map(|(x, &t)| min_clearance_m(&sc.hull, &sc.obstacles, t, x))
            .collect();
        Self { traj, clearance_m }
    }

    /// A tracked run: the simulated state, the applied thrust and the sim's clearance.
    pub fn from_track(run: &TrackResult) -> Self {
        let mut s = Self::default();
        for sample in &run.samples {
            s.traj.t_s.push(sample.t_s);
            s.traj.states.push(sample.state);
            s.traj.controls.push(sample.thrust);
            s.clearance_m.push(sample.min_clearance_m());
        }
        s
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.traj.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.traj.is_empty()
    }

    /// Last sample time, s (0 without samples).
    pub fn t_end_s(&self) -> f64 {
        self.traj.t_end_s()
    }

    /// State and thrust at `t_s`, interpolated and held outside the sampled interval;
    /// `None` without samples.
    pub fn at(&self, t_s: f64) -> Option<(State, Control)> {
        if self.traj.is_empty() {
            None
        } else {
            Some(self.traj.sample(t_s))
        }
    }

    /// The clearance at `t_s`, linearly interpolated; `None` without samples or obstacles.
    pub fn clearance_at(&self, t_s: f64) -> Option<f64> {
        let t = &self.traj.t_s;
        if t.is_empty() || self.clearance_m.len() != t.len() {
            return None;
        }
        let k = t.partition_point(|&ti| ti <= t_s);
        if k == 0 {
            return self.clearance_m[0];
        }
        if k >= t.len() {
            return self.clearance_m[t.len() - 1];
        }
        let (c0, c1) = (self.clearance_m[k - 1]?, self.clearance_m[k]?);
        let w = (t_s - t[k - 1]) / (t[k] - t[k - 1]);
        Some((1.0 - w) * c0 + w * c1)
    }

    /// At most `max_samples` evenly spaced samples (at least 2), always keeping the last.
    pub fn decimated(self, max_samples: usize) -> Self {
        let n = self.len();
        let every = n.div_ceil(max_samples.max(2)).max(1);
        if every == 1 {
            return self;
        }
        let keep = |k: usize| k.is_multiple_of(every) || k + 1 == n;
        let mut out = Self::default();
        for k in (0..n).filter(|&k| keep(k)) {
            out.traj.t_s.push(self.traj.t_s[k]);
            out.traj.states.push(self.traj.states[k]);
            out.traj.controls.push(self.traj.controls[k]);
            out.clearance_m
                .push(self.clearance_m.get(k).copied().flatten());
        }
        out
    }
}

/// The smallest clearance of `hull` at the pose of `x` at time `t_s` over `obstacles`
/// (moving ones where they are then), m; `None` without obstacles.
pub fn min_clearance_m(hull: &Hull, obstacles: &[Obstacle], t_s: f64, x: &State) -> Option<f64> {
    let shape = HullShape::from_hull(hull);
    obstacles
        .iter()
        .map(|e| shape.clearance_m(x[0], x[1], x[2], &e.at(t_s)))
        .reduce(f64::min)
}

/// The outline of the capsule hull at the pose of `x` (world x, y), as a closed polygon
/// with `n_arc + 1` points on each end cap; empty for a point vehicle.
pub fn hull_outline(hull: &Hull, x: &State, n_arc: usize) -> Vec<[f64; 2]> {
    let r = hull.capsule_radius_m();
    let a = hull.capsule_half_segment_m();
    if r <= 0.0 && a <= 0.0 {
        return Vec::new();
    }
    let n_arc = n_arc.max(2);
    let (s, c) = x[2].sin_cos();
    let to_world = |bx: f64, by: f64| [x[0] + c * bx - s * by, x[1] + s * bx + c * by];
    let mut pts = Vec::with_capacity(2 * n_arc + 3);
    // the bow cap from -90° to +90° about (+a, 0), then the stern cap about (-a, 0)
    for (centre, start) in [(a, -0.5), (-a, 0.5)] {
        for k in 0..=n_arc {
            let phi = std::f64::consts::PI * (start + k as f64 / n_arc as f64);
            pts.push(to_world(centre + r * phi.cos(), r * phi.sin()));
        }
    }
    if let Some(&first) = pts.first() {
        pts.push(first);
    }
    pts
}

/// `n` points on the true boundary of an obstacle's shape (rotated, any p), closed (the
/// first point repeated last).
pub fn shape_outline(e: &Shape, n: usize) -> Vec<[f64; 2]> {
    let n = n.max(8);
    let mut pts = e.outline(n);
    if let Some(&p0) = pts.first() {
        pts.push(p0);
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn line(n: usize) -> Series {
        let traj = Trajectory {
            t_s: (0..n).map(|k| k as f64).collect(),
            states: (0..n)
                .map(|k| [k as f64, 0.0, 0.0, 1.0, 0.0, 0.0])
                .collect(),
            controls: vec![[1.0, 0.0, 0.0]; n],
        };
        let clearance_m = (0..n).map(|k| Some(10.0 - k as f64)).collect();
        Series { traj, clearance_m }
    }

    #[test]
    fn clearance_interpolates_and_holds_at_the_ends() {
        let s = line(5);
        assert_relative_eq!(s.clearance_at(1.5).expect("some"), 8.5, epsilon = 1e-12);
        assert_relative_eq!(s.clearance_at(-3.0).expect("some"), 10.0, epsilon = 1e-12);
        assert_relative_eq!(s.clearance_at(99.0).expect("some"), 6.0, epsilon = 1e-12);
        assert_eq!(Series::default().clearance_at(1.0), None);
        assert!(Series::default().at(0.0).is_none());
    }

    #[test]
    fn decimation_keeps_ends_and_bounds_the_count() {
        let s = line(1001).decimated(100);
        assert!(s.len() <= 101, "{}", s.len());
        assert_eq!(s.traj.t_s.first().copied(), Some(0.0));
        assert_eq!(s.traj.t_s.last().copied(), Some(1000.0));
        assert_eq!(s.clearance_m.len(), s.len());
        s.traj.check().expect("still a valid trajectory");
        assert_eq!(line(10).decimated(100).len(), 10);
    }

    #[test]
    fn hull_outline_is_the_rotated_capsule() {
        let hull = Hull {
            length_m: 1.0,
            width_m: 0.4,
        };
        let x = [3.0, 4.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
        let pts = hull_outline(&hull, &x, 8);
        assert_eq!(pts.first(), pts.last());
        // heading +90°: the bow is at (3, 4 + 0.5), the beam spans x = 3 ± 0.2
        let max_y = pts.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let min_x = pts.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
        assert_relative_eq!(max_y, 4.5, epsilon = 1e-12);
        assert_relative_eq!(min_x, 2.8, epsilon = 1e-9);
        assert!(hull_outline(&Hull::POINT, &x, 8).is_empty());
    }

    #[test]
    fn clearance_of_the_hull_at_a_pose() {
        let hull = Hull {
            length_m: 1.0,
            width_m: 0.4,
        };
        let obstacles = [Obstacle::circle([5.0, 0.0], 1.0)];
        // bow at x = 0.5, circle from x = 4: 3.5 m
        let c = min_clearance_m(&hull, &obstacles, 0.0, &[0.0; 6]).expect("one obstacle");
        assert_relative_eq!(c, 3.5, epsilon = 1e-9);
        assert_eq!(min_clearance_m(&hull, &[], 0.0, &[0.0; 6]), None);
        // moving at 1 m/s towards the vehicle: 2 s later 2 m closer
        let moving = [obstacles[0].clone().moving([-1.0, 0.0])];
        let c = min_clearance_m(&hull, &moving, 2.0, &[0.0; 6]).expect("one obstacle");
        assert_relative_eq!(c, 1.5, epsilon = 1e-9);
        let ring = shape_outline(&obstacles[0].shape(), 32);
        assert!(
            ring.iter()
                .all(|p| ((p[0] - 5.0).hypot(p[1]) - 1.0).abs() < 1e-12)
        );
    }
}
