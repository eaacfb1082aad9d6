//! Pieces of trajectories on the plan's clock: the part of a plan between two times, and
//! a trajectory moved in time.

use model::Trajectory;

/// The part of `traj` over [t0_s, t1_s] (clipped to its span): its samples strictly
/// inside, and samples interpolated at both ends ([`Trajectory::sample`]). `None` when
/// the clipped span is shorter than 1e-9 s.
pub fn between(traj: &Trajectory, t0_s: f64, t1_s: f64) -> Option<Trajectory> {
    let t0 = t0_s.max(traj.t_start_s());
    let t1 = t1_s.min(traj.t_end_s());
    if (t1 - t0).is_nan() || t1 - t0 <= 1e-9 {
        return None;
    }
    let mut out = Trajectory::default();
    let mut push = |t: f64, x, u| {
        out.t_s.push(t);
        out.states.push(x);
        out.controls.push(u);
    };
    let (x0, u0) = traj.sample(t0);
    push(t0, x0, u0);
    for i in 0..traj.len() {
        let t = traj.t_s[i];
        if t > t0 + 1e-9 && t < t1 - 1e-9 {
            push(t, traj.states[i], traj.controls[i]);
        }
    }
    let (x1, u1) = traj.sample(t1);
    push(t1, x1, u1);
    Some(out)
}

/// `traj` with every time moved by `dt_s`.
pub fn shifted(mut traj: Trajectory, dt_s: f64) -> Trajectory {
    for t in &mut traj.t_s {
        *t += dt_s;
    }
    traj
}

/// `head` followed by `tail`, whose first sample (at `head`'s final time, to within
/// 1e-9 s) is dropped.
pub fn joined(mut head: Trajectory, tail: &Trajectory) -> Trajectory {
    let t_end = head.t_end_s();
    let skip = tail.t_s.partition_point(|&t| t <= t_end + 1e-9);
    head.t_s.extend_from_slice(&tail.t_s[skip..]);
    head.states.extend_from_slice(&tail.states[skip..]);
    head.controls.extend_from_slice(&tail.controls[skip..]);
    head
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Trajectory {
        let mut t = Trajectory::default();
        for i in 0..=10 {
            let s = i as f64;
            t.t_s.push(s);
            t.states.push([s, 2.0 * s, 0.0, 1.0, 0.0, 0.0]);
            t.controls.push([s, 0.0, 0.0]);
        }
        t
    }

    #[test]
    fn a_piece_interpolates_its_ends_and_keeps_the_samples_inside() {
        let p = between(&ramp(), 2.5, 5.0).expect("a piece");
        assert_eq!(p.t_s, vec![2.5, 3.0, 4.0, 5.0]);
        assert!((p.states[0][1] - 5.0).abs() < 1e-12);
        assert!((p.controls[0][0] - 2.5).abs() < 1e-12);
        assert!(p.check().is_ok());
        let clipped = between(&ramp(), 8.0, 99.0).expect("clipped");
        assert_eq!(clipped.t_s, vec![8.0, 9.0, 10.0]);
        assert!(between(&ramp(), 10.0, 12.0).is_none());
    }

    #[test]
    fn a_shifted_piece_joins_without_a_duplicate_sample() {
        let head = between(&ramp(), 0.0, 3.0).expect("head");
        let tail = shifted(between(&ramp(), 5.0, 7.0).expect("tail"), -2.0);
        let j = joined(head, &tail);
        assert_eq!(j.t_s, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!((j.states[4][0] - 6.0).abs() < 1e-12);
        assert!(j.check().is_ok());
    }
}
