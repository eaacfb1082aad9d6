//! The exact capsule–ellipse clearance against parry2d (circles) and dense sampling.

use model::{Ellipse, Shape};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Capsule};
use sim::HullShape;
use sim::obstacles::segment_signed_distance_m;

/// A small deterministic generator (no dependency): xorshift64*.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        lo + (hi - lo) * ((v >> 11) as f64 / (1u64 << 53) as f64)
    }
}

#[test]
fn circle_clearance_equals_parry_distance() {
    let mut rng = Rng(7);
    let hull = HullShape {
        half_segment_m: 0.3,
        radius_m: 0.2,
    };
    let capsule = Capsule::new_x(0.3, 0.2);
    for _ in 0..20_000 {
        let r = rng.uniform(0.1, 3.0);
        let e = Ellipse::circle([rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)], r);
        let (x, y, psi) = (
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
            rng.uniform(-4.0, 4.0),
        );
        let c = hull.clearance_m(x, y, psi, &Shape::ellipse(e.center, e.radii));
        let d = query::distance(
            &Pose::new(Vector::new(x, y), psi),
            &capsule,
            &Pose::translation(e.center[0], e.center[1]),
            &Ball::new(r),
        )
        .unwrap()
        .distance;
        if c > 0.0 {
            assert!((c - d).abs() < 1e-12, "clearance {c} parry {d}");
        } else {
            assert!(d.abs() < 1e-12, "clearance {c} parry {d}");
        }
    }
}

/// Dense minimum of the exact point distance along the segment.
fn dense(p: [f64; 2], u: [f64; 2], h: f64, e: &Ellipse) -> f64 {
    let n = 4000;
    (0..=n)
        .map(|i| {
            let s = -h + 2.0 * h * i as f64 / n as f64;
            e.signed_distance(p[0] + s * u[0], p[1] + s * u[1]).0
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn segment_ellipse_distance_matches_dense_sampling() {
    let mut rng = Rng(11);
    for case in 0..1000 {
        let e = Ellipse {
            center: [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
            radii: [rng.uniform(0.1, 3.0), rng.uniform(0.1, 3.0)],
        };
        let p = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
        let th = rng.uniform(-4.0, 4.0);
        let u = [th.cos(), th.sin()];
        let h = rng.uniform(0.0, 1.5);
        let exact = segment_signed_distance_m(p, u, h, &e);
        let d = dense(p, u, h, &e);
        // the dense minimum is attained on the segment: never below the exact one, and
        // within the grid's sagitta above it
        assert!(exact <= d + 1e-12, "case {case}: exact {exact} dense {d}");
        // inside, d_E has kinks (the medial axis), where the grid is coarser
        let tol = if exact < 0.0 { 1e-3 } else { 1e-6 };
        assert!(
            d - exact < tol,
            "case {case}: exact {exact} dense {d} ({e:?} p {p:?} θ {th} h {h})"
        );
    }
}

#[test]
fn clearance_of_a_grazing_capsule_is_exact() {
    let e = Shape::ellipse([2.0, 1.0], [3.0, 0.5]);
    let hull = HullShape {
        half_segment_m: 0.3,
        radius_m: 0.2,
    };
    // horizontal capsule resting 1 cm above the top of the ellipse
    let c = hull.clearance_m(2.2, 1.0 + 0.5 + 0.2 + 0.01, 0.0, &e);
    assert!((c - 0.01).abs() < 1e-12, "{c}");
    // vertical capsule 1 cm right of the east point
    let c = hull.clearance_m(2.0 + 3.0 + 0.2 + 0.01, 1.1, std::f64::consts::FRAC_PI_2, &e);
    assert!((c - 0.01).abs() < 1e-12, "{c}");
}

/// Distance from point `q` to the segment `p + s·u`, `|s| ≤ h`.
fn point_segment_distance(q: [f64; 2], p: [f64; 2], u: [f64; 2], h: f64) -> f64 {
    let s = ((q[0] - p[0]) * u[0] + (q[1] - p[1]) * u[1]).clamp(-h, h);
    (q[0] - p[0] - s * u[0]).hypot(q[1] - p[1] - s * u[1])
}

/// Dense distance from the boundary of `shape` to the segment: the nearest of `m` boundary
/// points (polar angles of the scaled frame), then `m` more across the two grid intervals
/// beside it. Never below the true distance.
fn dense_boundary_to_segment(shape: &Shape, p: [f64; 2], u: [f64; 2], h: f64, m: usize) -> f64 {
    crate::common::dense_boundary_min(shape, m, |b| point_segment_distance(b, p, u, h))
}

/// The capsule's clearance to a rotated superellipse equals the distance from the shape's
/// boundary to the core segment minus the radius (densely sampled) when the segment stays
/// outside, and is ≤ 0 when a point of the segment is inside.
#[test]
fn capsule_clearance_to_rotated_superellipses_matches_dense_boundary_sampling() {
    let mut rng = Rng(23);
    let hull = HullShape {
        half_segment_m: 0.3,
        radius_m: 0.2,
    };
    let (mut n_out, mut n_in) = (0, 0);
    for p in [2, 4, 8] {
        for rot_deg in [0.0, 30.0, 45.0, 90.0, 117.0, -75.0] {
            for case in 0..40 {
                let o = model::Obstacle::superellipse(
                    [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
                    [rng.uniform(0.2, 2.5), rng.uniform(0.2, 2.5)],
                    p,
                    rot_deg,
                );
                let s = o.shape();
                let (x, y, psi) = (
                    rng.uniform(-4.0, 4.0),
                    rng.uniform(-4.0, 4.0),
                    rng.uniform(-4.0, 4.0),
                );
                let u = [psi.cos(), psi.sin()];
                let c = hull.clearance_m(x, y, psi, &s);
                let what = format!("p {p} rot {rot_deg} case {case}: {o:?} at ({x}, {y}, {psi})");
                let enters = (0..=2000).any(|i| {
                    let t = -0.3 + 0.6 * i as f64 / 2000.0;
                    s.h(x + t * u[0], y + t * u[1]) < 0.0
                });
                if enters {
                    n_in += 1;
                    assert!(c <= -hull.radius_m + 1e-12, "{what}: {c}");
                    continue;
                }
                n_out += 1;
                let dense = dense_boundary_to_segment(&s, [x, y], u, 0.3, 3000) - hull.radius_m;
                assert!(c <= dense + 1e-9, "{what}: clearance {c} dense {dense}");
                assert!(dense - c < 1e-7, "{what}: clearance {c} dense {dense}");
            }
        }
    }
    assert!(n_out > 400 && n_in > 20, "{n_out} outside, {n_in} inside");
}
