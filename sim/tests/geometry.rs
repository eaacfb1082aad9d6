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
