//! Tracking metrics: cross-track distance to the planned path, terminal errors, energy,
//! clearance, collisions and saturation.
//!
//! ```text
//! cross-track(t)  = min over the planned path polyline of |p(t) − q|      (whole path, not time-aligned)
//! pos error(t)    = |p_ref(t) − p(t)|                                     (time-aligned)
//! along-track(t)  = (p_ref(t) − p(t)) · ṗ_ref/|ṗ_ref|   (> 0: behind the reference; 0 where it is at rest)
//! energy          = ∫ (Tu² + Tv² + Tr²) dt, N²·s        (applied: exact for piecewise-constant thrust;
//!                                                        planned: exact for the linearly interpolated plan)
//! ```

use model::{ContactEvent, State, Trajectory, wrap_angle};

use crate::pd::at_limit;
use crate::settings::Mode;
use crate::track::TrackSample;

/// Segments per bounding box in [`PathPolyline`].
const CHUNK: usize = 32;

/// Reference speeds below this count as at rest for the along-track error, m/s.
const REST_SPEED_MPS: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Chunk {
    /// First segment index.
    first: usize,
    /// One past the last segment index.
    end: usize,
    lo: [f64; 2],
    hi: [f64; 2],
}

/// A planar polyline with an exact nearest-distance query.
///
/// Segments are grouped in runs of 32 with a bounding box each; a query evaluates the run
/// whose box is nearest first and then skips every run whose box is farther than the best
/// distance so far, so it stays exact while touching only a few runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPolyline {
    points: Vec<[f64; 2]>,
    chunks: Vec<Chunk>,
}

impl PathPolyline {
    /// A polyline through `points` (one point is a degenerate path; none gives distance +∞).
    pub fn new(points: Vec<[f64; 2]>) -> Self {
        let n_seg = if points.len() > 1 {
            points.len() - 1
        } else {
            points.len()
        };
        let mut chunks = Vec::with_capacity(n_seg.div_ceil(CHUNK));
        let mut first = 0;
        while first < n_seg {
            let end = (first + CHUNK).min(n_seg);
            let mut lo = [f64::INFINITY; 2];
            let mut hi = [f64::NEG_INFINITY; 2];
            for p in &points[first..(end + 1).min(points.len())] {
                for d in 0..2 {
                    lo[d] = lo[d].min(p[d]);
                    hi[d] = hi[d].max(p[d]);
                }
            }
            chunks.push(Chunk { first, end, lo, hi });
            first = end;
        }
        Self { points, chunks }
    }

    /// The polyline through a trajectory's (x, y) samples.
    pub fn from_trajectory(plan: &Trajectory) -> Self {
        Self::new(plan.states.iter().map(|s| [s[0], s[1]]).collect())
    }

    /// The vertices.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    fn segment_dist2(&self, k: usize, p: [f64; 2]) -> f64 {
        let a = self.points[k];
        let b = self.points[(k + 1).min(self.points.len() - 1)];
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let dd = dx * dx + dy * dy;
        let s = if dd > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (ex, ey) = (a[0] + s * dx - p[0], a[1] + s * dy - p[1]);
        ex * ex + ey * ey
    }

    fn chunk_dist2(&self, c: &Chunk, p: [f64; 2], best: f64) -> f64 {
        (c.first..c.end).fold(best, |b, k| b.min(self.segment_dist2(k, p)))
    }

    /// Distance from `p` to the nearest point of the polyline, m.
    pub fn distance_m(&self, p: [f64; 2]) -> f64 {
        let box_dist2 = |c: &Chunk| {
            let dx = (c.lo[0] - p[0]).max(p[0] - c.hi[0]).max(0.0);
            let dy = (c.lo[1] - p[1]).max(p[1] - c.hi[1]).max(0.0);
            dx * dx + dy * dy
        };
        let Some((i0, _)) = self
            .chunks
            .iter()
            .map(box_dist2)
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return f64::INFINITY;
        };
        let mut best = self.chunk_dist2(&self.chunks[i0], p, f64::INFINITY);
        for (i, c) in self.chunks.iter().enumerate() {
            if i != i0 && box_dist2(c) < best {
                best = self.chunk_dist2(c, p, best);
            }
        }
        best.sqrt()
    }
}

/// Thrust energy ∫ (Tu² + Tv² + Tr²) dt of a trajectory's controls under linear
/// interpolation (exact for that interpolant), N²·s.
pub fn planned_energy(plan: &Trajectory) -> f64 {
    let mut e = 0.0;
    for k in 1..plan.len().min(plan.controls.len()) {
        let h = plan.t_s[k] - plan.t_s[k - 1];
        let (a, b) = (plan.controls[k - 1], plan.controls[k]);
        e += h
            * (0..3)
                .map(|i| a[i] * a[i] + a[i] * b[i] + b[i] * b[i])
                .sum::<f64>()
            / 3.0;
    }
    e
}

/// Along-track error: the time-aligned position error's component along the reference's
/// direction of motion, m (positive when the vehicle lags; zero when the reference is at rest).
pub fn along_track_error_m(state: &State, reference: &State) -> f64 {
    let (s, c) = reference[2].sin_cos();
    let vx = reference[3] * c - reference[4] * s;
    let vy = reference[3] * s + reference[4] * c;
    let speed = vx.hypot(vy);
    if speed < REST_SPEED_MPS {
        return 0.0;
    }
    ((reference[0] - state[0]) * vx + (reference[1] - state[1]) * vy) / speed
}

/// Position and heading error of the vehicle against a target pose at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalError {
    /// Time of the comparison, s (plan clock).
    pub t_s: f64,
    /// Distance between the actual and the target position, m.
    pub pos_err_m: f64,
    /// |wrap(ψ_target − ψ)|, rad.
    pub heading_err_rad: f64,
}

/// Summary of one tracking run. Times are on the plan's clock.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackMetrics {
    /// Tracking mode.
    pub mode: Mode,
    /// Plant step, s.
    pub dt_s: f64,
    /// Number of plant steps taken.
    pub n_steps: usize,
    /// Plan start time, s.
    pub t_start_s: f64,
    /// Plan final time t_f, s.
    pub t_final_s: f64,
    /// Time of the last recorded state (t_f + settle, rounded up to whole steps), s.
    pub t_end_s: f64,
    /// Error against the plan's final state at t_f (state linearly interpolated between the
    /// two steps around t_f).
    pub at_final: TerminalError,
    /// Error against the plan's final pose at the end of settling; `None` without settling.
    pub at_end: Option<TerminalError>,
    /// Arrival: the time of the first sample from which the vehicle stays within
    /// [`ARRIVAL_POS_M`] and [`ARRIVAL_HEADING_RAD`] of the plan's final pose to the end of
    /// the run, s; `None` when the last sample is outside.
    pub arrival_t_s: Option<f64>,
    /// RMS cross-track error over [t_start, t_f], m.
    pub rms_cross_track_m: f64,
    /// Max cross-track error over [t_start, t_f], m.
    pub max_cross_track_m: f64,
    /// RMS time-aligned position error over [t_start, t_f], m.
    pub rms_pos_err_m: f64,
    /// Max time-aligned position error over [t_start, t_f], m.
    pub max_pos_err_m: f64,
    /// RMS along-track error over [t_start, t_f], m.
    pub rms_along_track_m: f64,
    /// Max |along-track error| over [t_start, t_f], m.
    pub max_along_track_m: f64,
    /// Min hull clearance per obstacle over the whole run, m (empty without obstacles).
    pub min_clearance_m: Vec<f64>,
    /// Time of each obstacle's min clearance, s.
    pub min_clearance_t_s: Vec<f64>,
    /// Contacts the plant recorded during this run, in time order.
    pub contacts: Vec<ContactEvent>,
    /// Thrust energy applied over the whole run, N²·s.
    pub energy_used: f64,
    /// Thrust energy applied over [t_start, t_f], N²·s.
    pub energy_used_to_final: f64,
    /// Thrust energy of the plan over [t_start, t_f], N²·s.
    pub energy_planned: f64,
    /// Fraction of the run's steps in which any thrust channel was clipped at its bound.
    pub saturation_fraction: f64,
    /// Fraction of the run's steps in which each channel (Tu, Tv, Tr) was clipped.
    pub saturation_fraction_per_channel: [f64; 3],
    /// Fraction of the run's steps in which any applied thrust channel sat at a bound
    /// (within [`crate::pd::SATURATION_TOL`]), whether or not the demand exceeded it: a
    /// bang-bang plan is at its limits most of the time even in open loop.
    pub at_limit_fraction: f64,
}

impl TrackMetrics {
    /// The terminal error of the run: at the end of settling if there was settling, else at
    /// the plan's final time.
    pub fn terminal(&self) -> &TerminalError {
        self.at_end.as_ref().unwrap_or(&self.at_final)
    }

    /// Number of contacts recorded during the run.
    pub fn n_collisions(&self) -> usize {
        self.contacts.len()
    }

    /// The first contact, if any.
    pub fn first_collision(&self) -> Option<&ContactEvent> {
        self.contacts.first()
    }

    /// Smallest clearance over all obstacles, m (`None` without obstacles).
    pub fn min_clearance_overall_m(&self) -> Option<f64> {
        self.min_clearance_m.iter().copied().reduce(f64::min)
    }

    /// Computes the metrics of a recorded run.
    pub(crate) fn compute(run: RunRecord<'_>) -> Self {
        let RunRecord {
            mode,
            samples,
            plan,
            dt_s,
            contacts,
            settle,
            thrust_lb,
            thrust_ub,
        } = run;
        let t_start_s = plan.t_start_s();
        let t_final_s = plan.t_end_s();
        let plan_final = plan.states[plan.len() - 1];
        let n_steps = samples.len().saturating_sub(1);
        let t_end_s = samples.last().map_or(t_start_s, |s| s.t_s);
        let at_final = terminal_at(samples, t_final_s, &plan_final);
        let at_end = samples
            .last()
            .filter(|_| settle)
            .map(|s| terminal_error(s.t_s, &s.state, &plan_final));

        // errors over the tracking window [t_start, t_f]
        let eps_t = 1e-9 * dt_s;
        let window: Vec<&TrackSample> = samples
            .iter()
            .filter(|s| s.t_s <= t_final_s + eps_t)
            .collect();
        let rms = |f: &dyn Fn(&TrackSample) -> f64| {
            if window.is_empty() {
                0.0
            } else {
                (window.iter().map(|s| f(s).powi(2)).sum::<f64>() / window.len() as f64).sqrt()
            }
        };
        let max =
            |f: &dyn Fn(&TrackSample) -> f64| window.iter().map(|s| f(s).abs()).fold(0.0, f64::max);
        let cross = |s: &TrackSample| s.cross_track_m;
        let along = |s: &TrackSample| s.along_track_m;
        let pos = |s: &TrackSample| s.pos_err_m();

        // clearance minima
        let n_obs = samples.first().map_or(0, |s| s.clearance_m.len());
        let mut min_clearance_m = vec![f64::INFINITY; n_obs];
        let mut min_clearance_t_s = vec![t_start_s; n_obs];
        for s in samples {
            for (j, &c) in s.clearance_m.iter().enumerate().take(n_obs) {
                if c < min_clearance_m[j] {
                    min_clearance_m[j] = c;
                    min_clearance_t_s[j] = s.t_s;
                }
            }
        }

        // energy and saturation over the applied steps
        let mut energy_used = 0.0;
        let mut energy_used_to_final = 0.0;
        let mut n_sat = 0usize;
        let mut n_sat_ch = [0usize; 3];
        let mut n_limit = 0usize;
        for w in samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let p = a.thrust.iter().map(|t| t * t).sum::<f64>();
            energy_used += p * (b.t_s - a.t_s);
            let in_window = (b.t_s.min(t_final_s) - a.t_s).max(0.0);
            energy_used_to_final += p * in_window;
            if a.saturated.iter().any(|&f| f) {
                n_sat += 1;
            }
            for (n, &f) in n_sat_ch.iter_mut().zip(&a.saturated) {
                *n += usize::from(f);
            }
            if (0..3).any(|i| at_limit(a.thrust[i], thrust_lb[i], thrust_ub[i])) {
                n_limit += 1;
            }
        }
        let frac = |n: usize| {
            if n_steps == 0 {
                0.0
            } else {
                n as f64 / n_steps as f64
            }
        };

        Self {
            mode,
            dt_s,
            n_steps,
            t_start_s,
            t_final_s,
            t_end_s,
            at_final,
            at_end,
            arrival_t_s: arrival_t_s(samples, &plan_final),
            rms_cross_track_m: rms(&cross),
            max_cross_track_m: max(&cross),
            rms_pos_err_m: rms(&pos),
            max_pos_err_m: max(&pos),
            rms_along_track_m: rms(&along),
            max_along_track_m: max(&along),
            min_clearance_m,
            min_clearance_t_s,
            contacts: contacts.to_vec(),
            energy_used,
            energy_used_to_final,
            energy_planned: planned_energy(plan),
            saturation_fraction: frac(n_sat),
            saturation_fraction_per_channel: [
                frac(n_sat_ch[0]),
                frac(n_sat_ch[1]),
                frac(n_sat_ch[2]),
            ],
            at_limit_fraction: frac(n_limit),
        }
    }
}

/// Position tolerance of arrival ([`TrackMetrics::arrival_t_s`]), m.
pub const ARRIVAL_POS_M: f64 = 0.1;

/// Heading tolerance of arrival, rad.
pub const ARRIVAL_HEADING_RAD: f64 = 0.05;

/// See [`TrackMetrics::arrival_t_s`].
fn arrival_t_s(samples: &[TrackSample], target: &State) -> Option<f64> {
    let inside = |s: &TrackSample| {
        let e = terminal_error(s.t_s, &s.state, target);
        e.pos_err_m <= ARRIVAL_POS_M && e.heading_err_rad <= ARRIVAL_HEADING_RAD
    };
    let outside = samples.iter().rposition(|s| !inside(s));
    match outside {
        None => samples.first().map(|s| s.t_s),
        Some(k) => samples.get(k + 1).map(|s| s.t_s),
    }
}

/// What [`TrackMetrics::compute`] needs from a run.
pub(crate) struct RunRecord<'a> {
    pub mode: Mode,
    pub samples: &'a [TrackSample],
    pub plan: &'a Trajectory,
    pub dt_s: f64,
    pub contacts: &'a [ContactEvent],
    /// Whether the run had a settling phase.
    pub settle: bool,
    pub thrust_lb: [f64; 3],
    pub thrust_ub: [f64; 3],
}

fn terminal_error(t_s: f64, state: &State, target: &State) -> TerminalError {
    TerminalError {
        t_s,
        pos_err_m: (target[0] - state[0]).hypot(target[1] - state[1]),
        heading_err_rad: wrap_angle(target[2] - state[2]).abs(),
    }
}

/// Error at time `t_s`, the recorded state interpolated linearly (heading along the shorter
/// arc) between the samples around it.
fn terminal_at(samples: &[TrackSample], t_s: f64, target: &State) -> TerminalError {
    let Some(last) = samples.last() else {
        return TerminalError {
            t_s,
            pos_err_m: 0.0,
            heading_err_rad: 0.0,
        };
    };
    let k = samples.partition_point(|s| s.t_s <= t_s);
    if k == 0 {
        return terminal_error(t_s, &samples[0].state, target);
    }
    if k >= samples.len() {
        return terminal_error(t_s, &last.state, target);
    }
    let (a, b) = (&samples[k - 1], &samples[k]);
    let w = ((t_s - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
    let mut x = a.state;
    x[0] += w * (b.state[0] - a.state[0]);
    x[1] += w * (b.state[1] - a.state[1]);
    x[2] += w * wrap_angle(b.state[2] - a.state[2]);
    terminal_error(t_s, &x, target)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrival_is_the_start_of_the_last_stay_within_the_tolerances() {
        let at = |t_s: f64, x: f64, psi: f64| TrackSample {
            t_s,
            state: [x, 0.0, psi, 0.0, 0.0, 0.0],
            reference: [0.0; 6],
            thrust: [0.0; 3],
            saturated: [false; 3],
            cross_track_m: 0.0,
            along_track_m: 0.0,
            clearance_m: Vec::new(),
        };
        let goal = [0.0; 6];
        // in at 1 s, out again at 2 s (heading), in for good from 3 s
        let run = [
            at(0.0, 1.0, 0.0),
            at(1.0, 0.05, 0.0),
            at(2.0, 0.05, 0.06),
            at(3.0, 0.09, 0.04),
            at(4.0, 0.0, 0.0),
        ];
        assert_eq!(arrival_t_s(&run, &goal), Some(3.0));
        assert_eq!(arrival_t_s(&run[..3], &goal), None, "outside at the end");
        assert_eq!(arrival_t_s(&run[3..], &goal), Some(3.0), "inside all along");
        assert_eq!(arrival_t_s(&[], &goal), None);
    }

    #[test]
    fn polyline_distance_matches_brute_force() {
        // a wiggly path with many segments, queried on a grid
        let pts: Vec<[f64; 2]> = (0..500)
            .map(|k| {
                let s = k as f64 * 0.05;
                [s * 2.0, 3.0 * (s * 1.3).sin()]
            })
            .collect();
        let path = PathPolyline::new(pts.clone());
        let brute = |p: [f64; 2]| {
            (0..pts.len() - 1)
                .map(|k| path.segment_dist2(k, p))
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        };
        for i in 0..30 {
            for j in 0..20 {
                let p = [-5.0 + i as f64 * 2.0, -8.0 + j as f64 * 0.8];
                assert!((path.distance_m(p) - brute(p)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn degenerate_polylines() {
        assert!(
            PathPolyline::new(vec![])
                .distance_m([0.0, 0.0])
                .is_infinite()
        );
        let one = PathPolyline::new(vec![[3.0, 4.0]]);
        assert!((one.distance_m([0.0, 0.0]) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn planned_energy_of_a_ramp() {
        // T = (t, 0, 0) on [0, 2]: ∫ t² dt = 8/3
        let tr = Trajectory {
            t_s: vec![0.0, 1.0, 2.0],
            states: vec![[0.0; 6]; 3],
            controls: vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        };
        assert!((planned_energy(&tr) - 8.0 / 3.0).abs() < 1e-12);
    }
}
