//! The filter line search of Wächter and Biegler (2006, §2.3, with IPOPT's constants): a
//! trial point is accepted when the filter does not dominate it and it sufficiently reduces
//! the constraint violation θ or the barrier objective φ; when the step is a descent
//! direction of φ that dominates θ (the switching condition) and θ is small, φ must fall by
//! the Armijo rule instead.

/// IPOPT's constants: γθ, γφ, δ, sθ, sφ, η_φ, γα.
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const DELTA: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const ETA_PHI: f64 = 1e-8;
const GAMMA_ALPHA: f64 = 0.05;

/// The filter: (θ, φ) pairs that trial points must not be dominated by, and the limits
/// θ_max and θ_min, relative to the violation of the start.
#[derive(Debug, Clone)]
pub(super) struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
}

/// What the line search knows of the current point and its step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Current {
    /// θ (ℓ1) and φ_μ at the iterate.
    pub theta: f64,
    pub phi: f64,
    /// The directional derivative ∇φ_μᵀd.
    pub dphi: f64,
}

/// The verdict on a trial point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Trial {
    /// Accepted by the Armijo rule on φ (an f-type step: the filter is not augmented).
    FType,
    /// Accepted by sufficient decrease of θ or φ (the filter is augmented).
    HType,
    Rejected,
}

impl Filter {
    /// An empty filter for a solve whose start has the violation `theta0`.
    pub fn new(theta0: f64) -> Self {
        Self {
            entries: Vec::new(),
            theta_max: 1e4 * theta0.max(1.0),
            theta_min: 1e-4 * theta0.max(1.0),
        }
    }

    /// Empties the filter (after a change of μ).
    pub fn reset(&mut self) {
        self.entries.clear();
    }

    /// Adds the corner of the current point's margin.
    pub fn augment(&mut self, c: &Current) {
        let (t, p) = ((1.0 - GAMMA_THETA) * c.theta, c.phi - GAMMA_PHI * c.theta);
        self.entries.retain(|&(tj, pj)| tj < t || pj < p);
        self.entries.push((t, p));
    }

    /// True when no filter entry dominates (θ, φ).
    pub fn admits(&self, theta: f64, phi: f64) -> bool {
        theta <= self.theta_max && self.entries.iter().all(|&(tj, pj)| theta < tj || phi < pj)
    }

    /// The switching condition at step length α.
    fn switching(c: &Current, alpha: f64) -> bool {
        c.dphi < 0.0 && alpha * (-c.dphi).powf(S_PHI) > DELTA * c.theta.powf(S_THETA)
    }

    /// The test of the trial point (θ_t, φ_t) at step length α (`alpha_test`: the α of the
    /// switching and Armijo tests, which for a second-order correction is the first trial's).
    pub fn test(&self, c: &Current, theta_t: f64, phi_t: f64, alpha_test: f64) -> Trial {
        if !(theta_t.is_finite() && phi_t.is_finite() && self.admits(theta_t, phi_t)) {
            return Trial::Rejected;
        }
        // round-off relaxation of the comparisons of φ (as IPOPT)
        let eps = 10.0 * f64::EPSILON * c.phi.abs().max(1.0);
        if Self::switching(c, alpha_test) && c.theta <= self.theta_min {
            return if phi_t <= c.phi + ETA_PHI * alpha_test * c.dphi + eps {
                Trial::FType
            } else {
                Trial::Rejected
            };
        }
        if theta_t <= (1.0 - GAMMA_THETA) * c.theta || phi_t <= c.phi - GAMMA_PHI * c.theta + eps {
            Trial::HType
        } else {
            Trial::Rejected
        }
    }

    /// The smallest step length before the feasibility restoration takes over.
    pub fn alpha_min(&self, c: &Current) -> f64 {
        let bound = if c.dphi < 0.0 {
            let a = GAMMA_THETA.min(GAMMA_PHI * c.theta / -c.dphi);
            if c.theta <= self.theta_min {
                a.min(DELTA * c.theta.powf(S_THETA) / (-c.dphi).powf(S_PHI))
            } else {
                a
            }
        } else {
            GAMMA_THETA
        };
        GAMMA_ALPHA * bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn current(theta: f64, phi: f64, dphi: f64) -> Current {
        Current { theta, phi, dphi }
    }

    #[test]
    fn dominated_points_are_rejected_and_others_admitted() {
        let mut f = Filter::new(1.0);
        f.augment(&current(1.0, 10.0, -1.0));
        // worse in both: rejected; better in either: admitted
        assert!(!f.admits(2.0, 11.0));
        assert!(f.admits(0.5, 11.0));
        assert!(f.admits(2.0, 9.0));
        // beyond θ_max: rejected whatever φ
        assert!(!f.admits(2e4, -1e9));
        f.reset();
        assert!(f.admits(2.0, 11.0));
    }

    #[test]
    fn armijo_rules_when_switching_at_small_violation() {
        let f = Filter::new(1.0);
        // θ = 0 (below θ_min), a descent step: φ must fall by the Armijo rule
        let c = current(0.0, 5.0, -2.0);
        assert_eq!(f.test(&c, 0.0, 5.0 - 1e-3, 1.0), Trial::FType);
        assert_eq!(f.test(&c, 0.0, 5.0 + 1e-3, 1.0), Trial::Rejected);
        // large violation: a cut of θ is enough even when φ rises
        let c = current(10.0, 5.0, -2.0);
        assert_eq!(f.test(&c, 5.0, 6.0, 1.0), Trial::HType);
        assert_eq!(f.test(&c, 10.0, 6.0, 1.0), Trial::Rejected);
    }

    #[test]
    fn alpha_min_is_positive_and_small() {
        let f = Filter::new(1.0);
        for c in [
            current(1.0, 0.0, -1.0),
            current(0.0, 0.0, 1.0),
            current(1e-6, 0.0, -1e-3),
        ] {
            let a = f.alpha_min(&c);
            assert!((0.0..=GAMMA_ALPHA * GAMMA_THETA).contains(&a), "{a}");
        }
    }
}
