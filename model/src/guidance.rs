//! Replanning settings of the guidance loop (`[guidance]` in a scenario file).
//!
//! The `guidance` crate flies a plan with the PD tracker and, every `replan_period_s`,
//! plans the rest of the way again from the measured state. These are its settings; every
//! one has a documented default, so a scenario without the table flies the loop as below.

use serde::{Deserialize, Serialize};

use crate::scenario::SolverKind;

/// Longest `guidance.replan_period_s`, s.
pub const MAX_REPLAN_PERIOD_S: f64 = 3600.0;

/// Largest `guidance.budget_s`, s (a replan that needs longer is no online replan).
pub const MAX_BUDGET_S: f64 = 600.0;

/// Largest `guidance.nodes`: a replan is a short, fast solve.
pub const MAX_GUIDANCE_NODES: usize = 200;

/// Largest `guidance.margin_m`, m.
pub const MAX_GUIDANCE_MARGIN_M: f64 = 10.0;

/// The replanning loop's settings (`[guidance]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuidanceSpec {
    /// Time between replans on the plan's clock, s (default 2; at least `sim.dt_s`, at most
    /// [`MAX_REPLAN_PERIOD_S`]).
    pub replan_period_s: f64,
    /// Wall-time budget of one replan, s (default 2; > 0, at most [`MAX_BUDGET_S`]): a
    /// replan that needs longer fails, and the vehicle keeps the plan it has.
    pub budget_s: f64,
    /// Length of the planning window, s; absent: every replan goes to the goal (a shrinking
    /// horizon). With a window shorter than the rest of the plan, the replan ends on the
    /// plan in force at the window's end and the rest of that plan follows (its tail is the
    /// cost-to-go).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon_s: Option<f64>,
    /// LG points of each replan (default 30; 3 ..= [`MAX_GUIDANCE_NODES`]).
    pub nodes: usize,
    /// NLP solver of the replans (default `ipm`: on warm replans the faster, see
    /// docs/GUIDANCE.md).
    pub solver: SolverKind,
    /// No replan once less than this remains of the plan in force, s (default 3; ≥ 0): the
    /// last seconds are left to the PD corrector.
    pub min_remaining_s: f64,
    /// Integral gains of the loop's tracker (surge N/(m·s), sway N/(m·s), yaw
    /// N·m/(rad·s)) on the pose error's integral, added to the `[tracker]` PD: the loop's
    /// answer to a steady disturbance (a current) the planner does not know (default
    /// [40, 50, 30], about a fifth of each axis's Routh bound kp·(d + kd)/m with the default
    /// gains; each ≥ 0, the bound itself is not checked: see docs/GUIDANCE.md).
    #[serde(deserialize_with = "crate::de::gains")]
    pub ki: [f64; 3],
    /// Safe formulation: the margin the replans keep beyond the hull's circumradius, m, in
    /// place of `planner.margin_m` (default 0.5; ≥ 0 and at most [`MAX_GUIDANCE_MARGIN_M`]):
    /// room for the tracking error between two replans. A fix closer to an obstacle is
    /// replanned with the margin it leaves.
    pub margin_m: f64,
    /// Whether the replans plan in the water the loop estimates (default true): the
    /// scenario's known `[current]` plus a uniform current fitted to the navigation fixes
    /// and the thrust applied between them (docs/GUIDANCE.md, "The current observer").
    pub estimate_current: bool,
    /// The computation's latency on the vehicle's clock, s (default 0: a replan is flown
    /// from its fix's time): a replan's trajectory replaces the reference this long after
    /// its fix (rounded to whole plant steps), the vehicle flying the plan in force
    /// meanwhile. At least 0 and less than `replan_period_s`. A fixed time, not the wall
    /// time of the solve, so that runs stay deterministic.
    pub latency_s: f64,
}

impl crate::de::Table for GuidanceSpec {
    const KEYS: &'static str = "replan_period_s, budget_s, horizon_s, nodes, solver, \
        min_remaining_s, ki, margin_m, estimate_current, latency_s";
}

impl Default for GuidanceSpec {
    fn default() -> Self {
        Self {
            replan_period_s: 2.0,
            budget_s: 2.0,
            horizon_s: None,
            nodes: 30,
            solver: SolverKind::Ipm,
            min_remaining_s: 3.0,
            ki: [40.0, 50.0, 30.0],
            margin_m: 0.5,
            estimate_current: true,
            latency_s: 0.0,
        }
    }
}

impl GuidanceSpec {
    /// Checks every field; `dt_s` is the simulation step (`sim.dt_s`).
    ///
    /// # Errors
    /// The field (`guidance.…`) and the reason.
    pub fn validate(&self, dt_s: f64) -> Result<(), (String, String)> {
        let bad = |f: &str, r: String| Err((format!("guidance.{f}"), r));
        let p = self.replan_period_s;
        if !(p.is_finite() && p >= dt_s && p <= MAX_REPLAN_PERIOD_S) {
            return bad(
                "replan_period_s",
                format!(
                    "must be a finite number from sim.dt_s = {dt_s} s to {MAX_REPLAN_PERIOD_S} \
                     s, got {p}"
                ),
            );
        }
        let b = self.budget_s;
        if !(b.is_finite() && b > 0.0 && b <= MAX_BUDGET_S) {
            return bad(
                "budget_s",
                format!("must be a finite number > 0 and <= {MAX_BUDGET_S} s, got {b}"),
            );
        }
        if let Some(h) = self.horizon_s
            && !(h.is_finite() && h >= p)
        {
            return bad(
                "horizon_s",
                format!(
                    "must be a finite number at least replan_period_s = {p} s (or absent: \
                     to the goal), got {h}"
                ),
            );
        }
        if !(3..=MAX_GUIDANCE_NODES).contains(&self.nodes) {
            return bad(
                "nodes",
                format!(
                    "must be from 3 to {MAX_GUIDANCE_NODES} LG points, got {}",
                    self.nodes
                ),
            );
        }
        let l = self.latency_s;
        if !(l.is_finite() && l >= 0.0 && l < p) {
            return bad(
                "latency_s",
                format!(
                    "must be a finite number >= 0 s and less than replan_period_s = {p} s, \
                     got {l}"
                ),
            );
        }
        let m = self.min_remaining_s;
        if !(m.is_finite() && m >= 0.0) {
            return bad(
                "min_remaining_s",
                format!("must be a finite number >= 0 s, got {m}"),
            );
        }
        let mm = self.margin_m;
        if !(mm.is_finite() && (0.0..=MAX_GUIDANCE_MARGIN_M).contains(&mm)) {
            return bad(
                "margin_m",
                format!("must be a finite number from 0 to {MAX_GUIDANCE_MARGIN_M} m, got {mm}"),
            );
        }
        if let Some((i, k)) = self
            .ki
            .iter()
            .enumerate()
            .find(|(_, k)| !(k.is_finite() && **k >= 0.0))
        {
            return bad(
                &format!("ki[{i}]"),
                format!("must be a finite number >= 0, got {k}"),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_each_bad_field_is_named() {
        assert_eq!(GuidanceSpec::default().validate(0.01), Ok(()));
        type Edit = fn(&mut GuidanceSpec);
        let cases: [(Edit, &str); 13] = [
            (|g| g.replan_period_s = 0.001, "replan_period_s"),
            (|g| g.replan_period_s = f64::NAN, "replan_period_s"),
            (|g| g.budget_s = 0.0, "budget_s"),
            (|g| g.budget_s = f64::INFINITY, "budget_s"),
            (|g| g.horizon_s = Some(1.0), "horizon_s"),
            (|g| g.nodes = 2, "nodes"),
            (|g| g.nodes = 201, "nodes"),
            (|g| g.min_remaining_s = -1.0, "min_remaining_s"),
            (|g| g.ki[1] = -1.0, "ki[1]"),
            (|g| g.margin_m = f64::NAN, "margin_m"),
            (|g| g.latency_s = -0.1, "latency_s"),
            (|g| g.latency_s = 2.0, "latency_s"),
            (|g| g.latency_s = f64::NAN, "latency_s"),
        ];
        for (edit, field) in cases {
            let mut g = GuidanceSpec::default();
            edit(&mut g);
            let (f, reason) = g.validate(0.01).expect_err(field);
            assert_eq!(f, format!("guidance.{field}"), "{reason}");
        }
        let window = GuidanceSpec {
            horizon_s: Some(5.0),
            ..GuidanceSpec::default()
        };
        assert_eq!(window.validate(0.01), Ok(()), "a window of one period");
    }
}
