use super::*;
use approx::assert_relative_eq;
use proptest::prelude::*;

/// The bits of some numbers, for exact comparisons.
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The distance from (x, y) to the shape's boundary by dense sampling of the polar angle
/// (200 000 points), then a golden-section refinement of the best sample's neighbourhood.
fn dense_distance(s: &Shape, x: f64, y: f64) -> f64 {
    let n = 200_000;
    let step = std::f64::consts::TAU / n as f64;
    let dist = |phi: f64| {
        let b = s.boundary_point(phi);
        (b[0] - x).hypot(b[1] - y)
    };
    let (mut best, mut best_phi) = (f64::INFINITY, 0.0);
    for k in 0..n {
        let phi = step * k as f64;
        let d = dist(phi);
        if d < best {
            (best, best_phi) = (d, phi);
        }
    }
    let r = crate::golden::golden_section(
        best_phi - step,
        best_phi + step,
        crate::golden::GoldenStop::Steps(80),
        true,
        dist,
    );
    best.min(r.best().1)
}

fn shape(p: u32, a: f64, b: f64, rot_deg: f64) -> Shape {
    Shape {
        center: [1.5, -2.0],
        radii: [a, b],
        p,
        rotation_rad: rot_deg.to_radians(),
    }
}

#[test]
fn plain_ellipse_is_the_ellipse_bit_for_bit() {
    let o = Obstacle::ellipse([12.0, 15.0], [3.0, 1.5]);
    let e = Ellipse {
        center: [12.0, 15.0],
        radii: [3.0, 1.5],
    };
    let s = o.shape();
    for &(x, y) in &[(12.0, 15.0), (13.0, 15.2), (16.5, 17.0), (9.1, 14.0)] {
        assert_eq!(s.q(x, y).to_bits(), e.q(x, y).to_bits());
        assert_eq!(bits(&s.q_grad(x, y)), bits(&e.q_grad(x, y)));
        assert_eq!(bits(&s.q_hess(x, y)), bits(&e.q_hess(x, y)));
        let ((ds, qs), (de, qe)) = (s.signed_distance(x, y), e.signed_distance(x, y));
        assert_eq!(bits(&[ds, qs[0], qs[1]]), bits(&[de, qe[0], qe[1]]));
    }
    assert_eq!(bits(&s.inflated(0.7).radii), bits(&e.inflated(0.7).radii));
}

#[test]
fn rotated_ellipse_is_the_ellipse_turned() {
    // an ellipse rotated by 90° is the ellipse with its semi-axes swapped
    let s = shape(2, 3.0, 1.0, 90.0);
    let e = Ellipse {
        center: s.center,
        radii: [1.0, 3.0],
    };
    for &(x, y) in &[(1.5, 2.5), (4.0, -1.0), (1.6, -2.2), (-3.0, -6.0)] {
        assert_relative_eq!(s.q(x, y), e.q(x, y), epsilon = 1e-12);
        assert_relative_eq!(s.h(x, y), e.h(x, y), epsilon = 1e-12);
        let (ds, _) = s.signed_distance(x, y);
        let (de, _) = e.signed_distance(x, y);
        assert_relative_eq!(ds, de, epsilon = 1e-12);
        let (gs, ge) = (s.q_grad(x, y), e.q_grad(x, y));
        assert_relative_eq!(gs[0], ge[0], epsilon = 1e-12);
        assert_relative_eq!(gs[1], ge[1], epsilon = 1e-12);
        let (hs, he) = (s.q_hess(x, y), e.q_hess(x, y));
        for i in 0..3 {
            assert_relative_eq!(hs[i], he[i], epsilon = 1e-12);
        }
    }
}

#[test]
fn constraint_derivatives_match_finite_differences() {
    for (p, rot) in [(2, 30.0), (4, 0.0), (4, 25.0), (8, -70.0), (12, 10.0)] {
        let s = shape(p, 2.0, 0.8, rot);
        for &(x, y) in &[
            (1.5, -2.0),
            (2.0, -1.5),
            (3.4, -1.2),
            (0.2, -3.1),
            (5.0, 1.0),
        ] {
            assert_eq!(s.q(x, y) > 0.0, s.h(x, y) > 0.0, "sign p {p} at ({x}, {y})");
            let g = s.q_grad(x, y);
            let hh = s.q_hess(x, y);
            let d = 1e-6;
            let gx = (s.q(x + d, y) - s.q(x - d, y)) / (2.0 * d);
            let gy = (s.q(x, y + d) - s.q(x, y - d)) / (2.0 * d);
            assert_relative_eq!(g[0], gx, epsilon = 1e-6);
            assert_relative_eq!(g[1], gy, epsilon = 1e-6);
            let hxx = (s.q_grad(x + d, y)[0] - s.q_grad(x - d, y)[0]) / (2.0 * d);
            let hxy = (s.q_grad(x, y + d)[0] - s.q_grad(x, y - d)[0]) / (2.0 * d);
            let hyy = (s.q_grad(x, y + d)[1] - s.q_grad(x, y - d)[1]) / (2.0 * d);
            // at the centre q is flat to within ε: compare away from it only
            if (x, y) != (1.5, -2.0) {
                assert_relative_eq!(hh[0], hxx, epsilon = 1e-4, max_relative = 1e-4);
                assert_relative_eq!(hh[1], hxy, epsilon = 1e-4, max_relative = 1e-4);
                assert_relative_eq!(hh[2], hyy, epsilon = 1e-4, max_relative = 1e-4);
            }
        }
        // zero on the boundary, and the gradient does not vanish halfway in
        let b = s.boundary_point(0.7);
        assert!(s.q(b[0], b[1]).abs() < 1e-12, "p {p}: {}", s.q(b[0], b[1]));
        assert!(s.h(b[0], b[1]).abs() < 1e-12);
        let half = s.to_world(1.0, 0.0);
        let g = s.q_grad(half[0], half[1]);
        assert!(g[0].hypot(g[1]) > 0.9 / 2.0, "p {p}: {g:?}");
    }
}

#[test]
fn circumradius_and_extents_contain_the_boundary() {
    for (p, rot) in [(2, 0.0), (2, 40.0), (4, 15.0), (8, 60.0), (12, -30.0)] {
        let s = shape(p, 3.0, 1.2, rot);
        let r = s.circumradius_m();
        let [hx, hy] = s.half_extents_m();
        let mut far: f64 = 0.0;
        for q in s.outline(20_000) {
            let (dx, dy) = (q[0] - s.center[0], q[1] - s.center[1]);
            far = far.max(dx.hypot(dy));
            assert!(dx.abs() <= hx * (1.0 + 1e-12) && dy.abs() <= hy * (1.0 + 1e-12));
        }
        assert!(far <= r * (1.0 + 1e-12), "p {p}: {far} > {r}");
        // and the bound is not loose by more than the p-norm's corner allows
        assert!(r <= far * 1.2, "p {p}: {r} vs {far}");
    }
}

#[test]
fn waypoint_motion_is_piecewise_linear_and_holds_at_the_end() {
    let o = Obstacle::circle([0.0, 0.0], 1.0).through(vec![[10.0, 10.0, 0.0], [20.0, 10.0, 5.0]]);
    assert!(o.is_moving());
    assert_eq!(bits(&o.center_at(-1.0)), bits(&[0.0, 0.0]));
    assert_eq!(bits(&o.center_at(5.0)), bits(&[5.0, 0.0]));
    assert_eq!(bits(&o.center_at(15.0)), bits(&[10.0, 2.5]));
    assert_eq!(bits(&o.center_at(30.0)), bits(&[10.0, 5.0]));
    assert_eq!(bits(&o.velocity_at(5.0)), bits(&[1.0, 0.0]));
    assert_eq!(bits(&o.velocity_at(10.0)), bits(&[0.0, 0.5]));
    assert_eq!(bits(&o.velocity_at(25.0)), bits(&[0.0, 0.0]));
    assert_relative_eq!(o.max_speed_mps(), 1.0);
    assert_eq!(bits(&o.motion_breaks_s()), bits(&[0.0, 10.0, 20.0]));
    // the same motion on a clock started later
    for t0 in [0.0, 3.0, 10.0, 17.5, 25.0] {
        let later = o.from_time(t0);
        for t in [0.0, 1.0, 4.5, 9.0, 30.0] {
            let (a, b) = (later.center_at(t), o.center_at(t0 + t));
            assert!(
                (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12,
                "{t0} {t}"
            );
        }
    }
    let v = Obstacle::circle([1.0, 2.0], 1.0).moving([0.5, -0.25]);
    assert_eq!(bits(&v.center_at(4.0)), bits(&[3.0, 1.0]));
    assert_eq!(bits(&v.at(4.0).center), bits(&[3.0, 1.0]));
    assert!(
        !Obstacle::circle([1.0, 2.0], 1.0)
            .moving([0.0, 0.0])
            .is_moving()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    /// The point distance to a rotated superellipse, inside and outside, against dense
    /// boundary sampling.
    #[test]
    fn distance_matches_dense_sampling(pi in 0usize..5, a in 0.3f64..4.0, b in 0.3f64..4.0,
            rot in -180.0f64..180.0, x in -6.0f64..9.0, y in -9.0f64..5.0) {
        let p = [2, 4, 6, 8, 12][pi];
        let s = shape(p, a, b, rot);
        let (d, q) = s.signed_distance(x, y);
        let dd = dense_distance(&s, x, y);
        prop_assert!((d.abs() - dd).abs() < 1e-7, "p {} d {} dense {}", p, d, dd);
        prop_assert!(s.h(q[0], q[1]).abs() < 1e-9, "closest point off the boundary");
        prop_assert!(((q[0] - x).hypot(q[1] - y) - d.abs()).abs() < 1e-9);
        prop_assert_eq!(d < 0.0, s.h(x, y) < 0.0);
    }

    #[test]
    fn inflated_shape_keeps_the_margin(pi in 0usize..4, a in 0.2f64..4.0, b in 0.2f64..4.0,
            rot in -90.0f64..90.0, c in 0.0f64..1.5, phi in 0.0f64..6.3) {
        let p = [2, 4, 8, 12][pi];
        let s = shape(p, a, b, rot);
        let q = s.inflated(c).boundary_point(phi);
        prop_assert!(s.signed_distance(q[0], q[1]).0 >= c - 1e-9);
    }

    #[test]
    fn segment_enters_matches_dense_sampling(pi in 0usize..4, a in 0.2f64..4.0,
            b in 0.2f64..4.0, rot in -90.0f64..90.0, rho in 0.7f64..1.3, th in 0.0f64..6.3,
            dir in 0.0f64..6.3, l0 in 0.0f64..3.0, l1 in 0.0f64..3.0) {
        let p = [2, 4, 8, 12][pi];
        let s = shape(p, a, b, rot);
        let m0 = s.boundary_point(th);
        let m = [s.center[0] + rho * (m0[0] - s.center[0]), s.center[1] + rho * (m0[1] - s.center[1])];
        let (x0, y0) = (m[0] - l0 * dir.cos(), m[1] - l0 * dir.sin());
        let (x1, y1) = (m[0] + l1 * dir.cos(), m[1] + l1 * dir.sin());
        let dmin = (0..=4000)
            .map(|k| {
                let t = k as f64 / 4000.0;
                s.signed_distance(x0 + t * (x1 - x0), y0 + t * (y1 - y0)).0
            })
            .fold(f64::INFINITY, f64::min);
        let enters = s.segment_enters([x0, y0], [x1, y1]);
        if dmin < -1e-3 {
            prop_assert!(enters, "d {} but no entry", dmin);
        }
        if enters {
            prop_assert!(dmin < 1e-3, "entry but d >= {}", dmin);
        }
    }
}
