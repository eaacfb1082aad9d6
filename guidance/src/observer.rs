//! The current observer: an estimate of the water the planner does not know, from the
//! navigation fixes and the thrust applied between them.
//!
//! Between two fixes the planner's model (the scenario's vehicle in its known water plus a
//! uniform current c, world frame) integrated from the earlier fix under the thrust the
//! tracker applied predicts the later one. The estimate ĉ is the c that minimises the
//! weighted squared prediction errors of position and body velocity over the last
//! [`WINDOW`] intervals: a two-parameter nonlinear least-squares problem, solved by a few
//! Gauss–Newton steps with a forward-difference Jacobian, warm-started from the estimate
//! before. Model mismatch (drag or mass off) lumps into ĉ: it is the uniform current that
//! best explains the motion, which is what a replan needs to plan thrust that holds.
//!
//! Written here rather than taken from a library: the problem is two unknowns and a few
//! hundred RK4 steps of the model the planner already has; a filter library would add a
//! state model and tuning without a better answer.

use model::{AuvModel, Control, CurrentField, ModelInCurrent, Scenario, State, relative_to_water};

/// Intervals between fixes the fit spans (the last ones; 10 s at the default 2 s period).
pub const WINDOW: usize = 5;

/// Weight of a position error, 1/m: a prediction error of this many metres counts one.
const POSITION_SCALE_M: f64 = 0.05;

/// Weight of a body-velocity error, 1/(m/s).
const VELOCITY_SCALE_MPS: f64 = 0.02;

/// Largest speed of an estimate, m/s: a fit beyond it is not believed (no estimate).
const MAX_ESTIMATE_MPS: f64 = 2.0;

/// Gauss–Newton steps per fit.
const STEPS: usize = 4;

/// One interval between two fixes: the earlier fix, the thrust held over each plant step,
/// and the later fix.
#[derive(Debug, Clone)]
struct Interval {
    from: State,
    thrusts: Vec<Control>,
    to: State,
}

/// Fits a uniform current to the motion between navigation fixes (see the module docs).
#[derive(Debug, Clone)]
pub struct CurrentObserver {
    model: AuvModel,
    known: Option<CurrentField>,
    dt_s: f64,
    last_fix: Option<State>,
    intervals: Vec<Interval>,
    estimate: [f64; 2],
}

impl CurrentObserver {
    /// An observer with the vehicle and the known water of `scenario`, for a plant
    /// stepping `dt_s`.
    pub fn new(scenario: &Scenario, dt_s: f64) -> Self {
        Self {
            model: AuvModel::new(scenario.vehicle),
            known: scenario.current.planner_field(),
            dt_s,
            last_fix: None,
            intervals: Vec::new(),
            estimate: [0.0, 0.0],
        }
    }

    /// Adds a fix (in the plant's terms: (u, v) relative to the known water) and the
    /// thrust applied over each plant step since the fix before; refits.
    pub fn add_fix(&mut self, fix: &State, thrusts: &[Control]) {
        if !fix.iter().all(|v| v.is_finite()) {
            return;
        }
        if let Some(from) = self.last_fix.replace(*fix)
            && !thrusts.is_empty()
        {
            self.intervals.push(Interval {
                from,
                thrusts: thrusts.to_vec(),
                to: *fix,
            });
            if self.intervals.len() > WINDOW {
                self.intervals.remove(0);
            }
            self.fit();
        }
    }

    /// The estimate, world frame `[east, north]`, m/s: `None` before the first interval or
    /// when the fit is not believed.
    pub fn estimate(&self) -> Option<[f64; 2]> {
        let c = self.estimate;
        (!self.intervals.is_empty()
            && c.iter().all(|v| v.is_finite())
            && c[0].hypot(c[1]) <= MAX_ESTIMATE_MPS)
            .then_some(c)
    }

    /// Gauss–Newton on the weighted prediction errors, from the estimate before.
    fn fit(&mut self) {
        let mut c = if self.estimate().is_some() {
            self.estimate
        } else {
            [0.0, 0.0]
        };
        const H: f64 = 1e-6;
        for _ in 0..STEPS {
            let r = self.residuals(c);
            let rx = self.residuals([c[0] + H, c[1]]);
            let ry = self.residuals([c[0], c[1] + H]);
            // normal equations of the 2-column Jacobian
            let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for k in 0..r.len() {
                let (j1, j2) = ((rx[k] - r[k]) / H, (ry[k] - r[k]) / H);
                a11 += j1 * j1;
                a12 += j1 * j2;
                a22 += j2 * j2;
                b1 -= j1 * r[k];
                b2 -= j2 * r[k];
            }
            // a touch of damping keeps a degenerate interval (no motion) solvable
            let damping = 1e-9 * (a11 + a22) + 1e-12;
            let (a11, a22) = (a11 + damping, a22 + damping);
            let det = a11 * a22 - a12 * a12;
            if !(det.is_finite() && det > 0.0) {
                break;
            }
            let step = [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det];
            c = [c[0] + step[0], c[1] + step[1]];
            if step[0].hypot(step[1]) < 1e-7 {
                break;
            }
        }
        self.estimate = c;
    }

    /// The weighted errors of every interval's prediction with an extra current `c`.
    fn residuals(&self, c: [f64; 2]) -> Vec<f64> {
        let mut field = self.known.unwrap_or(CurrentField {
            uniform_mps: [0.0, 0.0],
            shear: None,
            vortex: None,
        });
        field.uniform_mps = [field.uniform_mps[0] + c[0], field.uniform_mps[1] + c[1]];
        let m = ModelInCurrent {
            model: self.model,
            current: Some(field),
        };
        let mut out = Vec::with_capacity(4 * self.intervals.len());
        for iv in &self.intervals {
            let mut x = relative_to_water(&iv.from, c);
            for u in &iv.thrusts {
                x = rk4(&m, &x, u, self.dt_s);
            }
            let p = relative_to_water(&x, [-c[0], -c[1]]);
            out.push((p[0] - iv.to[0]) / POSITION_SCALE_M);
            out.push((p[1] - iv.to[1]) / POSITION_SCALE_M);
            out.push((p[3] - iv.to[3]) / VELOCITY_SCALE_MPS);
            out.push((p[4] - iv.to[4]) / VELOCITY_SCALE_MPS);
        }
        out
    }
}

/// One classical Runge–Kutta step of `m` with the thrust `u` held.
fn rk4(m: &ModelInCurrent, x: &State, u: &Control, h: f64) -> State {
    let add = |a: &State, k: &State, s: f64| std::array::from_fn(|i| a[i] + s * k[i]);
    let k1 = m.rhs(x, u);
    let k2 = m.rhs(&add(x, &k1, 0.5 * h), u);
    let k3 = m.rhs(&add(x, &k2, 0.5 * h), u);
    let k4 = m.rhs(&add(x, &k3, h), u);
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fixes of the planner's own model flown in a known current plus an extra uniform
    /// one: the observer recovers the extra one.
    #[test]
    fn the_fit_recovers_a_current_the_planner_does_not_know() {
        let mut sc = Scenario::paper();
        sc.current.uniform_mps = [0.0, 0.1];
        let truth = [0.15, -0.08];
        let dt = 0.05;
        let mut obs = CurrentObserver::new(&sc, dt);
        let mut field = sc.current.planner_field().expect("known");
        field.uniform_mps = [
            field.uniform_mps[0] + truth[0],
            field.uniform_mps[1] + truth[1],
        ];
        let m = ModelInCurrent {
            model: AuvModel::new(sc.vehicle),
            current: Some(field),
        };
        assert!(obs.estimate().is_none());
        // the plant's state is relative to the known water; the truth, relative to all of it
        let mut x_true = [5.0, 5.0, 0.3, 0.4, 0.0, 0.0];
        let mut applied: Vec<Control> = Vec::new();
        for k in 0..6 {
            obs.add_fix(
                &relative_to_water(&x_true, [-truth[0], -truth[1]]),
                &applied,
            );
            applied = (0..40)
                .map(|i| {
                    let t = (k * 40 + i) as f64 * dt;
                    [30.0 + 20.0 * (0.3 * t).sin(), 10.0 * (0.2 * t).cos(), 2.0]
                })
                .collect();
            for u in &applied {
                x_true = rk4(&m, &x_true, u, dt);
            }
        }
        let c = obs.estimate().expect("an estimate");
        assert!(
            (c[0] - truth[0]).abs() < 1e-4 && (c[1] - truth[1]).abs() < 1e-4,
            "{c:?} against {truth:?}"
        );
    }

    #[test]
    fn no_estimate_before_an_interval_or_from_a_broken_fix() {
        let sc = Scenario::paper();
        let mut obs = CurrentObserver::new(&sc, 0.05);
        obs.add_fix(&[1.0; 6], &[[0.0; 3]]);
        assert!(obs.estimate().is_none(), "one fix is no interval");
        obs.add_fix(&[f64::NAN; 6], &[[0.0; 3]]);
        assert!(obs.estimate().is_none());
    }
}
