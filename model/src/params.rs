//! Vehicle parameters (paper Table 1) and the derived rigid-body + added-mass and damping
//! coefficients.

use serde::{Deserialize, Serialize};

/// Hydrodynamic and rigid-body parameters of the horizontal-plane AUV model.
///
/// Field names follow the usual SNAME notation and the scenario file (`[vehicle]`).
/// Defaults are the paper's Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleParams {
    /// Rigid-body mass m, kg (default 185).
    pub m: f64,
    /// Yaw moment of inertia I_z, kg·m² (default 50).
    #[serde(rename = "Iz")]
    pub iz: f64,
    /// Surge added mass X_u̇, kg (default −30).
    #[serde(rename = "Xudot")]
    pub x_udot: f64,
    /// Sway added mass Y_v̇, kg (default −80).
    #[serde(rename = "Yvdot")]
    pub y_vdot: f64,
    /// Yaw added inertia N_ṙ, kg·m² (default −30).
    #[serde(rename = "Nrdot")]
    pub n_rdot: f64,
    /// Linear surge damping X_u, N·s/m (default −70).
    #[serde(rename = "Xu")]
    pub x_u: f64,
    /// Linear sway damping Y_v, N·s/m (default −100).
    #[serde(rename = "Yv")]
    pub y_v: f64,
    /// Linear yaw damping N_r, N·m·s/rad (default −50).
    #[serde(rename = "Nr")]
    pub n_r: f64,
    /// Quadratic surge damping X_|u|u, N·s²/m² (default −100).
    #[serde(rename = "Xuu")]
    pub x_uu: f64,
    /// Quadratic sway damping Y_|v|v, N·s²/m² (default −200).
    #[serde(rename = "Yvv")]
    pub y_vv: f64,
    /// Quadratic yaw damping N_|r|r, N·m·s²/rad² (default −100).
    #[serde(rename = "Nrr")]
    pub n_rr: f64,
}

impl crate::de::Table for VehicleParams {
    const KEYS: &'static str = "m, Iz, Xudot, Yvdot, Nrdot, Xu, Yv, Nr, Xuu, Yvv, Nrr";
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            m: 185.0,
            iz: 50.0,
            x_udot: -30.0,
            y_vdot: -80.0,
            n_rdot: -30.0,
            x_u: -70.0,
            y_v: -100.0,
            n_r: -50.0,
            x_uu: -100.0,
            y_vv: -200.0,
            n_rr: -100.0,
        }
    }
}

impl VehicleParams {
    /// Surge inertia m_u = m − X_u̇, kg.
    pub fn m_u(&self) -> f64 {
        self.m - self.x_udot
    }
    /// Sway inertia m_v = m − Y_v̇, kg.
    pub fn m_v(&self) -> f64 {
        self.m - self.y_vdot
    }
    /// Yaw inertia m_r = I_z − N_ṙ, kg·m².
    pub fn m_r(&self) -> f64 {
        self.iz - self.n_rdot
    }
    /// Munk coupling m_uv = m_u − m_v, kg.
    pub fn m_uv(&self) -> f64 {
        self.m_u() - self.m_v()
    }

    /// All parameters with their scenario names, for validation and reports.
    pub fn named(&self) -> [(&'static str, f64); 11] {
        [
            ("m", self.m),
            ("Iz", self.iz),
            ("Xudot", self.x_udot),
            ("Yvdot", self.y_vdot),
            ("Nrdot", self.n_rdot),
            ("Xu", self.x_u),
            ("Yv", self.y_v),
            ("Nr", self.n_r),
            ("Xuu", self.x_uu),
            ("Yvv", self.y_vv),
            ("Nrr", self.n_rr),
        ]
    }

    /// Returns a copy with every hydrodynamic coefficient (added mass and damping) scaled by
    /// `factor`; the rigid-body mass and inertia are kept. Used for model-mismatch studies.
    pub fn with_hydro_scaled(&self, factor: f64) -> Self {
        Self {
            x_udot: self.x_udot * factor,
            y_vdot: self.y_vdot * factor,
            n_rdot: self.n_rdot * factor,
            x_u: self.x_u * factor,
            y_v: self.y_v * factor,
            n_r: self.n_r * factor,
            x_uu: self.x_uu * factor,
            y_vv: self.y_vv * factor,
            n_rr: self.n_rr * factor,
            ..*self
        }
    }

    /// Returns a copy with the rigid-body mass `m` and inertia `Iz` scaled by `factor`; the
    /// hydrodynamic coefficients are kept. Used for model-mismatch studies (`sim.mass_scale`).
    pub fn with_mass_scaled(&self, factor: f64) -> Self {
        Self {
            m: self.m * factor,
            iz: self.iz * factor,
            ..*self
        }
    }

    /// Checks the physical sanity of the parameters: every value finite, inertias m_u, m_v,
    /// m_r positive and damping coefficients non-positive (damping must dissipate).
    ///
    /// # Errors
    /// `(field, reason)` of the first offending parameter.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        for (name, v) in self.named() {
            if !v.is_finite() {
                return Err((name, format!("must be finite, got {v}")));
            }
        }
        if self.m <= 0.0 {
            return Err(("m", format!("mass must be > 0 kg, got {}", self.m)));
        }
        if self.iz <= 0.0 {
            return Err(("Iz", format!("inertia must be > 0 kg*m^2, got {}", self.iz)));
        }
        if self.m_u() <= 0.0 {
            return Err((
                "Xudot",
                format!("m - Xudot must be > 0, got {}", self.m_u()),
            ));
        }
        if self.m_v() <= 0.0 {
            return Err((
                "Yvdot",
                format!("m - Yvdot must be > 0, got {}", self.m_v()),
            ));
        }
        if self.m_r() <= 0.0 {
            return Err((
                "Nrdot",
                format!("Iz - Nrdot must be > 0, got {}", self.m_r()),
            ));
        }
        for (name, v) in [
            ("Xu", self.x_u),
            ("Yv", self.y_v),
            ("Nr", self.n_r),
            ("Xuu", self.x_uu),
            ("Yvv", self.y_vv),
            ("Nrr", self.n_rr),
        ] {
            if v > 0.0 {
                return Err((name, format!("damping must be <= 0 (dissipative), got {v}")));
            }
        }
        Ok(())
    }
}
