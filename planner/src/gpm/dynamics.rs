//! The dynamics interface of the transcription.

/// Continuous dynamics ẋ = f(x, u), **affine in u** (the transcription's Hessian omits the
/// u–u and x–u second derivatives of f, which are then zero). Outputs go into caller
/// buffers; nothing allocates.
pub trait Dynamics {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// f(x, u) into `out` (length nx).
    fn f(&self, x: &[f64], u: &[f64], out: &mut [f64]);
    /// ∂f/∂x (row-major nx × nx) and ∂f/∂u (row-major nx × nu).
    fn jacobians(&self, x: &[f64], u: &[f64], jx: &mut [f64], ju: &mut [f64]);
    /// Σ_i λ_i ∇²_xx f_i (row-major nx × nx, symmetric).
    fn hessian_xx(&self, x: &[f64], u: &[f64], lambda: &[f64], h: &mut [f64]);
    /// Structurally nonzero entries (i, j) of ∂f/∂x.
    fn jx_pattern(&self) -> Vec<(usize, usize)> {
        let n = self.nx();
        (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect()
    }
    /// Structurally nonzero entries (i, j) of ∂f/∂u.
    fn ju_pattern(&self) -> Vec<(usize, usize)> {
        let (n, m) = (self.nx(), self.nu());
        (0..n).flat_map(|i| (0..m).map(move |j| (i, j))).collect()
    }
}

/// The AUV model of the `model` crate as transcription dynamics, in still water or in a
/// water current known to the planner ([`model::ModelInCurrent`]: (u, v) relative to the
/// water, ẋ and ẏ gain V_c(x, y), and the Jacobian and Hessian its derivatives).
///
/// Build it in still water with the function of the same name, `AuvDynamics(model)`, or
/// with [`AuvDynamics::in_current`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvDynamics {
    /// The vehicle model.
    pub model: model::AuvModel,
    /// The water current the planner knows, `None` for still water.
    pub current: Option<model::CurrentField>,
}

/// The dynamics of `model` in still water (the constructor of the former tuple struct, kept
/// so that `AuvDynamics(model)` reads as before).
#[allow(non_snake_case)]
pub fn AuvDynamics(model: model::AuvModel) -> AuvDynamics {
    AuvDynamics {
        model,
        current: None,
    }
}

impl AuvDynamics {
    /// The dynamics of `model` in the water current `current` (`None`: still water).
    pub fn in_current(model: model::AuvModel, current: Option<model::CurrentField>) -> Self {
        Self { model, current }
    }

    fn full(&self) -> model::ModelInCurrent {
        model::ModelInCurrent {
            model: self.model,
            current: self.current,
        }
    }
}

impl Dynamics for AuvDynamics {
    fn nx(&self) -> usize {
        model::NX
    }
    fn nu(&self) -> usize {
        model::NU
    }
    fn f(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let xs: model::State = [x[0], x[1], x[2], x[3], x[4], x[5]];
        let us: model::Control = [u[0], u[1], u[2]];
        let mut o = [0.0; model::NX];
        self.full().f(&xs, &us, &mut o);
        out[..model::NX].copy_from_slice(&o);
    }
    fn jacobians(&self, x: &[f64], u: &[f64], jx: &mut [f64], ju: &mut [f64]) {
        let xs: model::State = [x[0], x[1], x[2], x[3], x[4], x[5]];
        let us: model::Control = [u[0], u[1], u[2]];
        let mut a = [[0.0; model::NX]; model::NX];
        let mut b = [[0.0; model::NU]; model::NX];
        self.full().jacobians(&xs, &us, &mut a, &mut b);
        for i in 0..model::NX {
            jx[i * model::NX..(i + 1) * model::NX].copy_from_slice(&a[i]);
            ju[i * model::NU..(i + 1) * model::NU].copy_from_slice(&b[i]);
        }
    }
    fn hessian_xx(&self, x: &[f64], u: &[f64], lambda: &[f64], h: &mut [f64]) {
        let xs: model::State = [x[0], x[1], x[2], x[3], x[4], x[5]];
        let us: model::Control = [u[0], u[1], u[2]];
        let ls: model::State = [
            lambda[0], lambda[1], lambda[2], lambda[3], lambda[4], lambda[5],
        ];
        let mut hh = [[0.0; model::NX]; model::NX];
        self.full().hessian_xx(&xs, &us, &ls, &mut hh);
        for i in 0..model::NX {
            h[i * model::NX..(i + 1) * model::NX].copy_from_slice(&hh[i]);
        }
    }
    fn jx_pattern(&self) -> Vec<(usize, usize)> {
        // a field that varies in space makes ẋ, ẏ depend on x, y
        let varying = self.current.is_some_and(|c| !c.is_uniform());
        let position: &[(usize, usize)] = if varying {
            &[(0, 0), (0, 1), (1, 0), (1, 1)]
        } else {
            &[]
        };
        let mut p = position.to_vec();
        p.extend([
            (0, 2),
            (0, 3),
            (0, 4),
            (1, 2),
            (1, 3),
            (1, 4),
            (2, 5),
            (3, 3),
            (3, 4),
            (3, 5),
            (4, 3),
            (4, 4),
            (4, 5),
            (5, 3),
            (5, 4),
            (5, 5),
        ]);
        p.sort_unstable();
        p
    }
    fn ju_pattern(&self) -> Vec<(usize, usize)> {
        vec![(3, 0), (4, 1), (5, 2)]
    }
}
