//! `costates.csv`: the plan's costates, Hamiltonian, switching functions and minimum-principle
//! gap at its LG points ([`planner::gpm::Costates`], mapped from the last solve's
//! multipliers; docs/NUMERICS.md, "Costates and the Hamiltonian").
//!
//! With J in its own units ("cost": seconds for minimum time), λ_s is cost per unit of state
//! s, H cost per second, σ_j cost per second per unit of thrust j. A plan without costates
//! (a non-finite number on the way) has the header only.

use std::io;

use planner::Plan;

use crate::table::{self, Column};

/// One row: an LG point of the plan.
#[derive(Debug, Clone, Copy)]
pub struct CostateRow<'a> {
    /// Time of the LG point, s.
    pub t_s: f64,
    /// λ for x, y, ψ, u, v, r.
    pub lambda: &'a [f64],
    /// H there.
    pub hamiltonian: f64,
    /// σ for Tu, Tv, Tr.
    pub switching: &'a [f64],
    /// H(u) − min over the thrust box of H.
    pub gap: f64,
}

fn num(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

/// The columns of `costates.csv`.
pub fn columns<'a>() -> [Column<CostateRow<'a>>; 12] {
    [
        Column {
            name: "t_s",
            unit: "s",
            doc: "time of the LG point on the plan's clock",
            cell: |r| num(r.t_s),
        },
        Column {
            name: "lambda_x",
            unit: "cost/m",
            doc: "costate of x (∂J*/∂x along the optimum)",
            cell: |r| num(r.lambda[0]),
        },
        Column {
            name: "lambda_y",
            unit: "cost/m",
            doc: "costate of y",
            cell: |r| num(r.lambda[1]),
        },
        Column {
            name: "lambda_psi",
            unit: "cost/rad",
            doc: "costate of the heading ψ",
            cell: |r| num(r.lambda[2]),
        },
        Column {
            name: "lambda_u",
            unit: "cost·s/m",
            doc: "costate of the surge speed u",
            cell: |r| num(r.lambda[3]),
        },
        Column {
            name: "lambda_v",
            unit: "cost·s/m",
            doc: "costate of the sway speed v",
            cell: |r| num(r.lambda[4]),
        },
        Column {
            name: "lambda_r",
            unit: "cost·s/rad",
            doc: "costate of the yaw rate r",
            cell: |r| num(r.lambda[5]),
        },
        Column {
            name: "hamiltonian",
            unit: "cost/s",
            doc: "H = w2 T·T + λᵀ f(x, T); at the optimum constant, −w1 (jumps where an \
              obstacle constraint is active at the node)",
            cell: |r| num(r.hamiltonian),
        },
        Column {
            name: "sigma_tu",
            unit: "cost/(s·N)",
            doc: "switching function of Tu, ∂H/∂Tu without the energy term: minimum time \
              thrusts at the lower bound where it is > 0, at the upper where < 0",
            cell: |r| num(r.switching[0]),
        },
        Column {
            name: "sigma_tv",
            unit: "cost/(s·N)",
            doc: "switching function of Tv",
            cell: |r| num(r.switching[1]),
        },
        Column {
            name: "sigma_tr",
            unit: "cost/(s·N·m)",
            doc: "switching function of Tr",
            cell: |r| num(r.switching[2]),
        },
        Column {
            name: "min_principle_gap",
            unit: "cost/s",
            doc: "H(T) − min over the thrust box of H: 0 where the plan's thrust minimizes the \
              Hamiltonian",
            cell: |r| num(r.gap),
        },
    ]
}

/// `costates.csv` of a plan.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn csv(plan: &Plan) -> io::Result<Vec<u8>> {
    let rows: Vec<CostateRow<'_>> = match &plan.costates {
        Some(c) => plan
            .solution
            .node_t_s
            .iter()
            .enumerate()
            .map(|(i, &t_s)| CostateRow {
                t_s,
                lambda: &c.node_lambda[i],
                hamiltonian: c.hamiltonian[i],
                switching: &c.switching[i],
                gap: c.min_principle_gap[i],
            })
            .collect(),
        None => Vec::new(),
    };
    table::csv(&columns(), rows)
}
