//! One case of a campaign: its scenario, drawn from (master seed, case index) alone.
//!
//! Case K of a spec with master seed S is the field of seed S + K (wrapping) drawn by the
//! spec's [`crate::fields::FieldSpec`] on the spec's base scenario, named `<name>-K`; its
//! disturbances (current speed and direction, hydrodynamic scale) come from a second stream
//! of the same seed, so switching disturbances on or off leaves the fields as they were; the
//! tracker's measurement noise has the spec's standard deviations and the case's seed.
//! Two campaigns whose master seeds are fewer than `cases` apart share cases: give
//! independent campaigns seeds far apart (0, 1 000 000, ...).

use model::Scenario;

use super::spec::Spec;
use crate::bench::obstacles::SplitMix64;

/// A case's scenario and what was drawn for it.
#[derive(Debug, Clone)]
pub struct Case {
    /// Index in the campaign, 0-based.
    pub index: usize,
    /// The seed it was drawn from: master seed + index.
    pub seed: u64,
    /// The scenario, valid by [`Scenario::check`].
    pub scenario: Scenario,
    /// Direction the current flows towards, rad from east (0 without a current).
    pub current_dir_rad: f64,
}

impl Case {
    /// Speed of the case's current, m/s.
    pub fn current_mps(&self) -> f64 {
        let c = self.scenario.sim.current_mps;
        c[0].hypot(c[1])
    }
}

/// The seed of case `index`.
pub fn case_seed(spec: &Spec, index: usize) -> u64 {
    spec.file.seed.wrapping_add(index as u64)
}

/// Draws case `index` of `spec`.
///
/// # Errors
/// When the field cannot be placed (a spec too crowded for its area), with the case named.
pub fn draw(spec: &Spec, index: usize) -> anyhow::Result<Case> {
    let seed = case_seed(spec, index);
    let name = format!("{}-{index}", spec.file.name);
    let mut scenario = spec
        .file
        .field
        .draw(&spec.base, seed, &name)
        .map_err(|e| crate::error::invalid_input(format!("case {index}: {e}")))?;
    scenario.description = Some(format!(
        "case {index} of campaign {} (seed {}): {}",
        spec.file.name,
        spec.file.seed,
        scenario.description.as_deref().unwrap_or_default()
    ));
    // the disturbances' own stream: the field does not depend on them
    let mut rng = SplitMix64::new(seed ^ 0xD157_0B5E_D157_0B5E);
    let d = &spec.file.disturbances;
    let speed = rng.uniform(d.current_mps[0], d.current_mps[1]);
    let dir = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
    let current_dir_rad = if speed > 0.0 { dir } else { 0.0 };
    scenario.sim.current_mps = if speed > 0.0 {
        [speed * dir.cos(), speed * dir.sin()]
    } else {
        [0.0, 0.0]
    };
    scenario.sim.hydro_scale = rng.uniform(d.hydro_scale[0], d.hydro_scale[1]);
    scenario.sim.noise_position_m = d.noise_position_m;
    scenario.sim.noise_heading_rad = d.noise_heading_rad;
    scenario.sim.noise_velocity_mps = d.noise_velocity_mps;
    scenario.sim.noise_yaw_rate_radps = d.noise_yaw_rate_radps;
    // scenario files hold integers up to 2^63 - 1
    scenario.sim.noise_seed = seed & (i64::MAX as u64);
    scenario
        .check(std::path::Path::new("<campaign case>"))
        .map_err(|e| crate::error::invalid_input(format!("case {index}: {e}")))?;
    Ok(Case {
        index,
        seed,
        scenario,
        current_dir_rad,
    })
}

/// The case's scenario as a scenario file: every key written out, so `auv run` on it plans
/// and flies exactly the case (see [`crate::fields::scenario_toml`]).
///
/// # Errors
/// The TOML writer's (an internal error).
pub fn export(spec: &Spec, case: &Case) -> anyhow::Result<String> {
    let mut text = format!(
        "# Case {} of campaign {:?} (master seed {}, case seed {}).\n\
         # Rerun: auv run THIS_FILE --objective NAME --guess linear|spline\n",
        case.index, spec.file.name, spec.file.seed, case.seed
    );
    text.push_str(&crate::fields::scenario_toml(&case.scenario)?);
    Ok(text)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn spec(extra: &str) -> Spec {
        Spec::from_toml_str(
            &format!("name = \"t\"\nseed = 40\ncases = 10\n{extra}"),
            Path::new("t.toml"),
        )
        .expect("valid spec")
    }

    #[test]
    fn case_k_is_the_field_of_seed_plus_k_whatever_the_disturbances() {
        let plain = spec("");
        let disturbed =
            spec("[disturbances]\ncurrent_mps = [0.1, 0.3]\nhydro_scale = [0.8, 1.2]\n");
        for k in [0, 3, 9] {
            let a = draw(&plain, k).expect("case");
            let field = crate::fields::random_field(40 + k as u64);
            assert_eq!(a.seed, 40 + k as u64);
            assert_eq!(a.scenario.obstacles, field.obstacles);
            assert_eq!(
                a.scenario.start.map(f64::to_bits),
                field.start.map(f64::to_bits)
            );
            assert_eq!(a.scenario.nodes, field.nodes);
            assert_eq!(a.scenario.name, format!("t-{k}"));
            assert_eq!(a.current_mps().to_bits(), 0.0f64.to_bits());
            let b = draw(&disturbed, k).expect("case");
            assert_eq!(b.scenario.obstacles, a.scenario.obstacles);
            assert!((0.1..0.3).contains(&b.current_mps()), "{}", b.current_mps());
            assert!((0.8..1.2).contains(&b.scenario.sim.hydro_scale));
            let again = draw(&disturbed, k).expect("case");
            assert_eq!(format!("{again:?}"), format!("{b:?}"));
        }
        let (c1, c2) = (
            draw(&disturbed, 1).expect("1"),
            draw(&disturbed, 2).expect("2"),
        );
        assert_ne!(c1.current_dir_rad.to_bits(), c2.current_dir_rad.to_bits());
    }

    #[test]
    fn an_exported_case_reads_back_as_the_same_scenario() {
        let s = spec(
            "[plan]\nsolver = \"sqp\"\nstarts = 3\n[disturbances]\ncurrent_mps = [0.2, 0.2]\n\
             hydro_scale = [1.1, 1.3]\nnoise_position_m = 0.02\n",
        );
        let case = draw(&s, 4).expect("case");
        let text = export(&s, &case).expect("toml");
        let back = Scenario::from_toml_str(&text, Path::new("<export>")).expect("valid");
        assert_eq!(format!("{back:?}"), format!("{:?}", case.scenario));
        assert_eq!(back.planner.solver, model::SolverKind::Sqp);
        assert_eq!(back.planner.starts, 3);
        assert!((back.sim.noise_position_m - 0.02).abs() < 1e-15);
        assert_eq!(back.sim.noise_seed, case.seed);
        assert!(case.seed < i64::MAX as u64);
    }
}
