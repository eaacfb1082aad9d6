//! The mesh of a multi-interval transcription: K segments of n_k LG points each.
//!
//! ```text
//! N = Σ n_k,   c_k = Σ_{j<k} n_j,   segment k spans [tf c_k / N, tf c_{k+1} / N]
//!   t(τ) = tf α_k (s_k + (τ + 1)/2),   α_k = n_k / N,   s_k = c_k / n_k
//! ```
//!
//! so every segment's share of [0, tf] is its share of the LG points and the point density
//! is the same in every segment. With equal segments (n_k = N/K) α_k = 1/K and s_k = k
//! exactly, and every time below is computed as the equal-segment formulas always were;
//! unequal segments (sizes differing by one) let any N be cut into segments of about ten
//! points instead of one dense polynomial when N is prime.
//!
//! A mesh of adaptive refinement ([`Mesh::with_breaks`]) gives every segment its own width
//! instead: segment k spans [tf b_k, tf b_{k+1}] for breaks 0 = b_0 < … < b_K = 1, whatever
//! its point count, so α_k = b_{k+1} − b_k and s_k = b_k / α_k.

use crate::error::PlannerError;

/// LG points per segment: [`model::MIN_NODES`]..=[`model::MAX_NODES`].
pub const SEGMENT_POINTS: std::ops::RangeInclusive<usize> = model::MIN_NODES..=model::MAX_NODES;

/// Node count from which the automatic mesh uses segments of 5 LG points instead of 10.
///
/// A segment of n points is a dense KKT block of about 15 n rows, so a factorization costs
/// about K (15 n)³ / 3 = 1125 N n² flops and halving n quarters it; below 80 nodes segments
/// of 5 found worse minimum-time optima (docs/BENCHMARKS.md, "Segment size").
pub const FINE_MESH_NODES: usize = 80;

/// LG points per segment of the automatic mesh for `nodes` points: 10 below
/// [`FINE_MESH_NODES`], 5 from there on.
pub fn auto_segment_points(nodes: usize) -> usize {
    if nodes >= FINE_MESH_NODES { 5 } else { 10 }
}

/// The automatic mesh's segment count for `nodes` LG points: the most segments of at least
/// [`auto_segment_points`] points, K = ⌊nodes / p⌋ (at least 1): 5 × 10 for 50, 16 × 5 for
/// 80, 40 × 5 for 200; [`Mesh::split`] makes their sizes differ by at most one (73 nodes:
/// 3 × 11 + 4 × 10), so no node count is left as one dense polynomial (docs/BENCHMARKS.md,
/// "Unequal segments").
pub fn auto_segments(nodes: usize) -> usize {
    (nodes / auto_segment_points(nodes)).max(1)
}

/// A mesh: the LG-point count of every segment, and its width.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    points: Vec<usize>,
    /// c_k for k = 0..=K (c_K = N).
    first: Vec<usize>,
    /// Every segment has the same number of points and the same width.
    uniform: bool,
    /// Breaks b_0 = 0 < … < b_K = 1 (fractions of [0, tf]) when the widths are not the
    /// point shares ([`Mesh::with_breaks`]).
    breaks: Option<Vec<f64>>,
}

impl Mesh {
    /// The mesh with these per-segment point counts.
    ///
    /// # Errors
    /// [`PlannerError::InvalidInput`] without segments or with a segment outside
    /// [`SEGMENT_POINTS`].
    pub fn new(points: Vec<usize>) -> Result<Self, PlannerError> {
        if points.is_empty() || points.iter().any(|n| !SEGMENT_POINTS.contains(n)) {
            return Err(PlannerError::invalid(
                "mesh",
                format!(
                    "need >= 1 segment of {}..={} LG points, got {points:?}",
                    model::MIN_NODES,
                    model::MAX_NODES
                ),
            ));
        }
        let mut first = Vec::with_capacity(points.len() + 1);
        first.push(0);
        for n in &points {
            first.push(first.last().copied().unwrap_or(0) + n);
        }
        let uniform = points.iter().all(|&n| n == points[0]);
        Ok(Self {
            points,
            first,
            uniform,
            breaks: None,
        })
    }

    /// The mesh with these per-segment point counts and segment k spanning the fraction
    /// [b_k, b_{k+1}] of [0, tf] (`breaks` has K + 1 entries from 0 to 1, increasing).
    ///
    /// # Errors
    /// [`PlannerError::InvalidInput`] as [`Self::new`], or for breaks that are not K + 1
    /// finite increasing numbers from exactly 0 to exactly 1.
    pub fn with_breaks(points: Vec<usize>, breaks: Vec<f64>) -> Result<Self, PlannerError> {
        let mut m = Self::new(points)?;
        // exactly 0 and 1: the first segment starts at t = 0 and the last ends at tf
        #[allow(clippy::float_cmp)]
        let ends =
            breaks.len() == m.segments() + 1 && breaks[0] == 0.0 && breaks[m.segments()] == 1.0;
        let ok = ends && breaks.windows(2).all(|w| w[0] < w[1] && w[1].is_finite());
        if !ok {
            return Err(PlannerError::invalid(
                "mesh breaks",
                format!(
                    "need {} increasing fractions from 0 to 1, got {breaks:?}",
                    m.segments() + 1
                ),
            ));
        }
        m.uniform = false;
        m.breaks = Some(breaks);
        Ok(m)
    }

    /// The breaks b_0 = 0 < … < b_K = 1 of the segments, as fractions of [0, tf].
    pub fn breaks(&self) -> Vec<f64> {
        match &self.breaks {
            Some(b) => b.clone(),
            None => {
                let n = self.total() as f64;
                let mut b: Vec<f64> = self.first.iter().map(|&c| c as f64 / n).collect();
                if let Some(last) = b.last_mut() {
                    *last = 1.0;
                }
                b
            }
        }
    }

    /// Whether the segment widths are set apart from the point counts
    /// ([`Self::with_breaks`]).
    pub fn has_breaks(&self) -> bool {
        self.breaks.is_some()
    }

    /// `nodes` LG points cut into `segments` segments whose sizes differ by at most one (the
    /// larger ones first).
    ///
    /// # Errors
    /// [`PlannerError::InvalidInput`] when a segment would have a size outside
    /// [`SEGMENT_POINTS`].
    pub fn split(nodes: usize, segments: usize) -> Result<Self, PlannerError> {
        if segments == 0 || nodes / segments < 2 {
            return Err(PlannerError::invalid(
                "segments",
                format!("{nodes} nodes cannot be split into {segments} segments of >= 2 LG points"),
            ));
        }
        let (q, r) = (nodes / segments, nodes % segments);
        Self::new((0..segments).map(|k| q + usize::from(k < r)).collect())
    }

    /// The mesh of `nodes` LG points in `segments` segments, 0 meaning [`auto_segments`]
    /// (a scenario's `planner.segments`, `--segments`).
    ///
    /// # Errors
    /// As [`Self::split`].
    pub fn for_nodes(nodes: usize, segments: usize) -> Result<Self, PlannerError> {
        let k = if segments == 0 {
            auto_segments(nodes)
        } else {
            segments
        };
        Self::split(nodes, k)
    }

    /// Number of segments K.
    pub fn segments(&self) -> usize {
        self.points.len()
    }

    /// LG points of every segment.
    pub fn points(&self) -> &[usize] {
        &self.points
    }

    /// Total LG points N.
    pub fn total(&self) -> usize {
        self.first[self.points.len()]
    }

    /// Index of segment k's first LG point among all N (c_k).
    pub fn first(&self, k: usize) -> usize {
        self.first[k]
    }

    /// Whether every segment has the same number of points.
    pub fn is_uniform(&self) -> bool {
        self.uniform
    }

    /// The mesh in words: "5 segments of 10 LG points", "7 segments: 3 of 11 and 4 of 10 LG
    /// points" (sizes in decreasing order; ", widths refined" after it for a mesh with
    /// breaks).
    pub fn describe(&self) -> String {
        let k = self.segments();
        if self.is_uniform() {
            return format!(
                "{k} segment{} of {} LG points",
                if k == 1 { "" } else { "s" },
                self.points[0]
            );
        }
        let mut sizes: Vec<usize> = self.points.clone();
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        sizes.dedup();
        let parts: Vec<String> = sizes
            .iter()
            .map(|&n| format!("{} of {n}", self.points.iter().filter(|&&m| m == n).count()))
            .collect();
        let widths = if self.has_breaks() {
            ", widths refined"
        } else {
            ""
        };
        format!("{k} segments: {} LG points{widths}", parts.join(" and "))
    }

    /// Segment k's share of [0, tf], α_k = n_k / N (b_{k+1} − b_k with breaks).
    pub fn alpha(&self, k: usize) -> f64 {
        if let Some(b) = &self.breaks {
            b[k + 1] - b[k]
        } else if self.is_uniform() {
            1.0 / self.segments() as f64
        } else {
            self.points[k] as f64 / self.total() as f64
        }
    }

    /// Start of segment k in units of its own length, s_k = c_k / n_k.
    fn start_units(&self, k: usize) -> f64 {
        if let Some(b) = &self.breaks {
            b[k] / (b[k + 1] - b[k])
        } else if self.is_uniform() {
            k as f64
        } else {
            self.first[k] as f64 / self.points[k] as f64
        }
    }

    /// Time at τ ∈ [−1, 1] of segment k for final time `tf_s`, s.
    pub fn time_s(&self, tf_s: f64, k: usize, tau: f64) -> f64 {
        if let Some(b) = &self.breaks {
            return tf_s * (b[k] + (b[k + 1] - b[k]) * 0.5 * (tau + 1.0));
        }
        tf_s * self.alpha(k) * (self.start_units(k) + 0.5 * (tau + 1.0))
    }

    /// Segment boundaries t_0 = 0 < … < t_K = tf for final time `tf_s`, s.
    pub fn bounds_s(&self, tf_s: f64) -> Vec<f64> {
        let k = self.segments();
        if let Some(b) = &self.breaks {
            b.iter().map(|&f| tf_s * f).collect()
        } else if self.is_uniform() {
            (0..=k).map(|i| tf_s * i as f64 / k as f64).collect()
        } else {
            let n = self.total() as f64;
            self.first.iter().map(|&c| tf_s * c as f64 / n).collect()
        }
    }

    /// The segment holding time `t_s` of [0, tf] (as [`Self::segment_at`]) and the position
    /// τ ∈ [−1, 1] of `t_s` in it, for final time `tf_s`.
    pub fn locate(&self, t_s: f64, tf_s: f64) -> (usize, f64) {
        let b = self.bounds_s(tf_s);
        let k = self.segment_at(t_s, tf_s, &b);
        let tau = 2.0 * (t_s - b[k]) / (b[k + 1] - b[k]) - 1.0;
        (k, tau.clamp(-1.0, 1.0))
    }

    /// The segment holding time `t_s` of [0, tf] (the later one at a boundary; the last at
    /// and past tf), given the boundaries of [`Self::bounds_s`].
    pub fn segment_at(&self, t_s: f64, tf_s: f64, bounds_s: &[f64]) -> usize {
        let k = self.segments();
        let s = if self.is_uniform() {
            ((t_s / tf_s) * k as f64).floor() as usize
        } else {
            bounds_s[1..k].partition_point(|&b| b <= t_s)
        };
        s.min(k - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_covers_every_point_with_sizes_one_apart() {
        for (nodes, k) in [(73, 7), (50, 5), (43, 4), (97, 19), (2, 1)] {
            let m = Mesh::split(nodes, k).unwrap();
            assert_eq!(m.total(), nodes);
            assert_eq!(m.segments(), k);
            let (lo, hi) = (
                m.points().iter().min().unwrap(),
                m.points().iter().max().unwrap(),
            );
            assert!(hi - lo <= 1, "{nodes}/{k}: {:?}", m.points());
            assert_eq!(m.is_uniform(), nodes % k == 0);
        }
        assert_eq!(
            Mesh::split(73, 7).unwrap().describe(),
            "7 segments: 3 of 11 and 4 of 10 LG points"
        );
        assert_eq!(
            Mesh::split(50, 5).unwrap().describe(),
            "5 segments of 10 LG points"
        );
        assert_eq!(
            Mesh::split(15, 1).unwrap().describe(),
            "1 segment of 15 LG points"
        );
        assert!(Mesh::split(7, 4).is_err());
        assert!(Mesh::split(7, 0).is_err());
        assert!(Mesh::new(vec![10, 1]).is_err());
    }

    #[test]
    fn automatic_segments_use_10_points_below_80_nodes_and_5_from_there_on() {
        for (nodes, k) in [
            (2, 1),
            (10, 1),
            (19, 1),
            (20, 2),
            (43, 4),
            (50, 5),
            (73, 7),
            (79, 7),
            (80, 16),
            (97, 19),
            (120, 24),
            (200, 40),
            (400, 80),
        ] {
            assert_eq!(
                Mesh::for_nodes(nodes, 0).unwrap().segments(),
                k,
                "{nodes} nodes"
            );
        }
        assert_eq!(
            Mesh::for_nodes(200, 4).unwrap().segments(),
            4,
            "an explicit count is kept"
        );
    }

    #[test]
    fn times_run_continuously_across_unequal_segments() {
        let m = Mesh::new(vec![11, 10, 10]).unwrap();
        let tf = 62.0;
        let b = m.bounds_s(tf);
        assert_eq!(b.len(), 4);
        assert!((b[1] - tf * 11.0 / 31.0).abs() < 1e-12);
        assert!((b[3] - tf).abs() < 1e-12);
        for k in 0..3 {
            assert!((m.time_s(tf, k, -1.0) - b[k]).abs() < 1e-12, "start of {k}");
            assert!(
                (m.time_s(tf, k, 1.0) - b[k + 1]).abs() < 1e-12,
                "end of {k}"
            );
            let mid = 0.5 * (b[k] + b[k + 1]);
            assert_eq!(m.segment_at(mid, tf, &b), k);
            assert_eq!(
                m.segment_at(b[k], tf, &b),
                k,
                "a boundary belongs to the later"
            );
        }
        assert_eq!(m.segment_at(tf, tf, &b), 2);
        assert_eq!(m.segment_at(0.0, tf, &b), 0);
    }

    #[test]
    fn equal_segments_keep_the_equal_segment_arithmetic() {
        let m = Mesh::split(50, 5).unwrap();
        let tf = 53.04;
        for k in 0..5 {
            #[allow(clippy::float_cmp)]
            {
                assert_eq!(m.alpha(k), 1.0 / 5.0);
                let tau = 0.3;
                assert_eq!(
                    m.time_s(tf, k, tau),
                    tf * (1.0 / 5.0) * (k as f64 + 0.5 * (tau + 1.0))
                );
            }
        }
    }
}
