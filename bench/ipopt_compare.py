#!/usr/bin/env python3
"""Side-by-side comparison of the planner's solver with IPOPT on the same GPM NLP.

A development script (never needed by the tests or CI); see bench/README.md.

For every (objective, guess, N, K) it
  1. asks the release binary for the start point: `auv plan SCEN --guess G --nodes N
     --segments K --formulation F --coarse-nodes 0 --guess-out FILE` (the guess at the
     transcription's nodes, nothing solved),
  2. builds the planner's transcription of the scenario (planner/src/gpm/transcription.rs)
     in CasADi: the same variables, the same scaling, the same constraints, the same cost,
     and solves it with IPOPT (exact Hessian, MUMPS, tol 1e-8) from that point,
  3. runs `auv plan SCEN --guess FILE ...` from the very same point (first: with K = 0 its
     summary.csv gives the planner's automatic segment count, which step 2 uses), with the
     planner's NLP solver `--solver sqp|ipm` (default: the scenario's `planner.solver`),
repeats both R times and writes a markdown table of medians; and where the planner's default
path from the named guess runs an earlier stage (summary.csv's warm_start), that path too.

The NLP (K segments of n = N/K LG points, α = 1/K, state scale s_x = max|bound|):
  z = per segment [X_i/s_x, U_i/s_u]_{i=1..n}, then E_k/s_x (k < K-1), then tf/tf_ref
  collocation  (Σ_j D_ij X_j − α tf/2 · f(X_i, U_i)) / s_x = 0,  X_0 = S_k
  quadrature   (E_k − S_k − α tf/2 · Σ_i w_i f(X_i, U_i)) / s_x = 0
               S_0 = start, E_{K−1} = goal, S_{k+1} = E_k
  obstacles    q(x_i, y_i) = √(dx² + dy² + ε_q²) − √(1 + ε_q²) ≥ 0, ε_q = 1e-3
               (or with --obstacle-form h: dx² + dy² − 1 ≥ 0, the same feasible set)
  cost         (w1 tf + w2 α tf/2 Σ_k Σ_i w_i |U_i|²) / cost_ref
  with tf_ref = the guess's tf and cost_ref = max(w1 tf_g + w2 E_g, 1e-3), E_g the
  trapezoid energy of the guess rows, exactly as planner/src/plan.rs scales them.
"""

from __future__ import annotations

import os

# one BLAS thread (MUMPS), set before numpy/casadi load a BLAS
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import csv  # noqa: E402
import datetime  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import shlex  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402

try:
    import tomllib  # Python 3.11+
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib  # type: ignore[no-redef]

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
Q_EPS = 1e-3  # model::obstacle::Q_EPS
COLUMNS = ["t_s", "x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps", "tu_n", "tv_n", "tr_nm"]

# --------------------------------------------------------------------------------------
# scenario (model/src/scenario.rs, params.rs: the defaults of the optional tables)

VEHICLE_DEFAULTS = dict(
    m=185.0, Iz=50.0, Xudot=-30.0, Yvdot=-80.0, Nrdot=-30.0, Xu=-70.0, Yv=-100.0,
    Nr=-50.0, Xuu=-100.0, Yvv=-200.0, Nrr=-100.0,
)
PLANNER_DEFAULTS = dict(
    formulation="safe", solver="sqp", margin_m=0.05, max_iter=300,
    time_limit_s=20.0, tol=1e-7, tf_bounds_s=[1.0, 10000.0], drag_eps=0.0,
    guess_speed_mps=0.5,
)
HULL_DEFAULTS = dict(length_m=1.0, width_m=0.4)


@dataclass
class Scenario:
    name: str
    nodes: int
    start: list
    goal: list
    x_lb: list
    x_ub: list
    u_lb: list
    u_ub: list
    veh: dict
    planner: dict
    hull: dict
    objectives: dict
    obstacles: list  # (cx, cy, a, b)


def load_scenario(path: Path) -> Scenario:
    with open(path, "rb") as fh:
        d = tomllib.load(fh)
    b = d["bounds"]
    order = ["x", "y", "psi", "u", "v", "r"]
    veh = dict(VEHICLE_DEFAULTS, **d.get("vehicle", {}))
    planner = dict(PLANNER_DEFAULTS, **d.get("planner", {}))
    hull = dict(HULL_DEFAULTS, **d.get("hull", {}))
    return Scenario(
        name=d["name"],
        nodes=d["nodes"],
        start=list(map(float, d["start"])),
        goal=list(map(float, d["goal"])),
        x_lb=[float(b[k][0]) for k in order],
        x_ub=[float(b[k][1]) for k in order],
        u_lb=list(map(float, b["thrust_lb"])),
        u_ub=list(map(float, b["thrust_ub"])),
        veh=veh,
        planner=planner,
        hull=hull,
        objectives={o["name"]: (float(o["w1"]), float(o["w2"])) for o in d["objectives"]},
        obstacles=[
            (float(o["center"][0]), float(o["center"][1]), float(o["radii"][0]), float(o["radii"][1]))
            for o in d.get("obstacles", [])
        ],
    )


def inflated(ob, margin: float):
    """model::Ellipse::inflated: the ellipse that contains every point within `margin`."""
    cx, cy, a, b = ob
    a1, b1 = a + margin, b + margin
    is_circle = abs(a - b) <= 1e-12 * max(abs(a), abs(b))
    if margin <= 0.0 or is_circle:
        return (cx, cy, a1, b1)
    n = 4096
    rho2 = 1.0
    for k in range(n):
        th = 0.5 * math.pi * k / (n - 1)
        s, c = math.sin(th), math.cos(th)
        nx, ny = c / a, s / b
        nn = math.hypot(nx, ny)
        qx = a * c + margin * nx / nn
        qy = b * s + margin * ny / nn
        rho2 = max(rho2, (qx / a1) ** 2 + (qy / b1) ** 2)
    rho = math.sqrt(rho2) * (1.0 + 1e-6)
    return (cx, cy, rho * a1, rho * b1)


def formulation_obstacles(sc: Scenario, formulation: str):
    """Obstacles of the first solve: paper as given; safe inflated by circumradius + margin."""
    if formulation == "paper":
        return list(sc.obstacles), 0.0
    clearance = 0.5 * max(sc.hull["length_m"], sc.hull["width_m"]) + sc.planner["margin_m"]
    return [inflated(o, clearance) for o in sc.obstacles], clearance


# --------------------------------------------------------------------------------------
# LG points and the differentiation matrix (planner/src/gpm/nodes.rs, diff_matrix.rs)


def legendre(n: int, x: float):
    if n == 0:
        return 1.0, 0.0
    p0, p1 = 1.0, x
    for k in range(2, n + 1):
        p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k
        p0, p1 = p1, p2
    return p1, n * (p0 - x * p1) / (1.0 - x * x)


def lg_points(n: int):
    tau = [0.0] * n
    w = [0.0] * n
    for k in range(1, n + 1):
        x = math.cos(math.pi * (4.0 * k - 1.0) / (4.0 * n + 2.0))
        for _ in range(100):
            p, dp = legendre(n, x)
            dx = p / dp
            x -= dx
            if abs(dx) < 1e-16:
                break
        _, dp = legendre(n, x)
        tau[n - k] = x
        w[n - k] = 2.0 / ((1.0 - x * x) * dp * dp)
    return tau, w


def lg_basis(n: int):
    """Support points (−1, τ_1..τ_n), LG weights, D (n × (n+1)) in barycentric form."""
    tau, w = lg_points(n)
    support = [-1.0] + tau
    m = n + 1
    logb = [0.0] * m
    sign = [1.0] * m
    for j in range(m):
        for k in range(m):
            if k != j:
                d = support[j] - support[k]
                logb[j] -= math.log(abs(d))
                if d < 0.0:
                    sign[j] = -sign[j]
    lmax = max(logb)
    bary = [sign[j] * math.exp(logb[j] - lmax) for j in range(m)]
    D = np.zeros((n, m))
    for k in range(1, m):
        diag = 0.0
        for j in range(m):
            if j != k:
                v = (bary[j] / bary[k]) / (support[k] - support[j])
                D[k - 1, j] = v
                diag -= v
        D[k - 1, k] = diag
    return np.array(support), np.array(w), D


# --------------------------------------------------------------------------------------
# guess files (planner/src/guess/csv.rs) and Trajectory::sample (model/src/trajectory.rs)


@dataclass
class GuessRows:
    t: np.ndarray  # (m,)
    x: np.ndarray  # (m, 6)
    u: np.ndarray  # (m, 3)
    tf: float


def read_guess(path: Path) -> GuessRows:
    with open(path) as fh:
        lines = [l for l in fh.read().splitlines() if l.strip() and not l.lstrip().startswith("#")]
    names = [c.strip() for c in lines[0].split(",")]
    idx = [names.index(c) for c in COLUMNS]
    tau_col = names.index("tau") if "tau" in names else None
    rows, last_tau = [], None
    for line in lines[1:]:
        cells = [c.strip() for c in line.split(",")]
        row = []
        for k in range(10):
            cell = cells[idx[k]] if idx[k] < len(cells) else ""
            row.append(float(cell) if cell else None)
        if tau_col is not None:
            try:
                last_tau = float(cells[tau_col])
            except (IndexError, ValueError):
                last_tau = None
        rows.append(row)
    n = len(rows)
    t = np.array([r[0] for r in rows])
    x = np.array([r[1:7] for r in rows], dtype=float)
    u = np.zeros((n, 3))
    for k in range(n):
        for i in range(3):
            v = None
            for d in range(n):  # nearest row with a value, later rows first on ties
                if k + d < n and rows[k + d][7 + i] is not None:
                    v = rows[k + d][7 + i]
                    break
                if d <= k and rows[k - d][7 + i] is not None:
                    v = rows[k - d][7 + i]
                    break
            u[k, i] = v
    tf = 2.0 * t[-1] / (last_tau + 1.0) if last_tau is not None and last_tau > -1.0 else t[-1]
    return GuessRows(t, x, u, float(tf))


def sample(g: GuessRows, ts: float):
    """Linear interpolation, held constant outside [t_0, t_end]."""
    n = len(g.t)
    if n < 2 or ts <= g.t[0]:
        return g.x[0].copy(), g.u[0].copy()
    if ts >= g.t[-1]:
        k, w = n - 2, 1.0
    else:
        k = min(int(np.searchsorted(g.t, ts, side="right")) - 1, n - 2)
        w = (ts - g.t[k]) / (g.t[k + 1] - g.t[k])
    return (1.0 - w) * g.x[k] + w * g.x[k + 1], (1.0 - w) * g.u[k] + w * g.u[k + 1]


def guess_energy(g: GuessRows) -> float:
    """plan.rs guess_energy: trapezoid of |T|² over the rows."""
    e2 = np.sum(g.u**2, axis=1)
    return float(np.sum(0.5 * np.diff(g.t) * (e2[1:] + e2[:-1])))


# --------------------------------------------------------------------------------------
# the NLP


def drag(z, eps: float):
    """g(z) = z|z| (eps = 0, the paper's) or z·√(z² + eps²) (model::DragForm)."""
    if eps > 0.0:
        return z * ca.sqrt(z * z + eps * eps)
    return z * ca.fabs(z)


def rhs(sc: Scenario, X, U):
    p = sc.veh
    mu, mv, mr = p["m"] - p["Xudot"], p["m"] - p["Yvdot"], p["Iz"] - p["Nrdot"]
    muv = mu - mv
    eps = sc.planner["drag_eps"]
    psi, u, v, r = X[2], X[3], X[4], X[5]
    c, s = ca.cos(psi), ca.sin(psi)
    return ca.vertcat(
        u * c - v * s,
        u * s + v * c,
        r,
        (mv * v * r + p["Xu"] * u + p["Xuu"] * drag(u, eps) + U[0]) / mu,
        (-mu * u * r + p["Yv"] * v + p["Yvv"] * drag(v, eps) + U[1]) / mv,
        (muv * u * v + p["Nr"] * r + p["Nrr"] * drag(r, eps) + U[2]) / mr,
    )


def bound_scale(lb: float, ub: float) -> float:
    fl, fu = math.isfinite(lb), math.isfinite(ub)
    m = max(abs(lb), abs(ub)) if fl and fu else abs(lb) if fl else abs(ub) if fu else 1.0
    return m if m > 0.0 else 1.0


@dataclass
class Gpm:
    sc: Scenario
    w: tuple
    K: int
    n: int
    obstacles: list
    obstacle_form: str
    tf_ref: float
    cost_ref: float
    scaled: bool = True
    support: np.ndarray = field(init=False)
    weights: np.ndarray = field(init=False)
    D: np.ndarray = field(init=False)

    def __post_init__(self):
        self.support, self.weights, self.D = lg_basis(self.n)
        self.xs = np.array([bound_scale(a, b) for a, b in zip(self.sc.x_lb, self.sc.x_ub)])
        self.us = np.array([bound_scale(a, b) for a, b in zip(self.sc.u_lb, self.sc.u_ub)])
        if not self.scaled:  # --scaling none: physical variables, rows and cost
            self.xs, self.us = np.ones(6), np.ones(3)
            self.tf_ref, self.cost_ref = 1.0, 1.0
        self.stride = self.n * 9 + 6
        self.nz = self.K * self.stride - 6 + 1
        self.itf = self.nz - 1

    def node(self, k, i):
        return k * self.stride + i * 9

    def end_var(self, k):
        return None if k + 1 == self.K else k * self.stride + self.n * 9

    def start_var(self, k):
        return None if k == 0 else (k - 1) * self.stride + self.n * 9

    def node_times(self, tf, k):
        a = 1.0 / self.K
        return [tf * a * (k + 0.5 * (tau + 1.0)) for tau in self.support[1:]]

    def pack(self, g: GuessRows) -> np.ndarray:
        """node_values_from_guess + GpmTranscription::pack."""
        z = np.zeros(self.nz)
        tf = g.tf
        for k in range(self.K):
            for i, ti in enumerate(self.node_times(tf, k)):
                x, u = sample(g, ti)
                b = self.node(k, i)
                z[b : b + 6] = x / self.xs
                z[b + 6 : b + 9] = u / self.us
            e = self.end_var(k)
            if e is not None:
                z[e : e + 6] = sample(g, tf * (k + 1) / self.K)[0] / self.xs
        z[self.itf] = tf / self.tf_ref
        return z

    def bounds(self):
        lb, ub = np.zeros(self.nz), np.zeros(self.nz)
        xl, xu = np.array(self.sc.x_lb) / self.xs, np.array(self.sc.x_ub) / self.xs
        ul, uu = np.array(self.sc.u_lb) / self.us, np.array(self.sc.u_ub) / self.us
        for k in range(self.K):
            for i in range(self.n):
                b = self.node(k, i)
                lb[b : b + 6], ub[b : b + 6] = xl, xu
                lb[b + 6 : b + 9], ub[b + 6 : b + 9] = ul, uu
            e = self.end_var(k)
            if e is not None:
                lb[e : e + 6], ub[e : e + 6] = xl, xu
        t0, t1 = self.sc.planner["tf_bounds_s"]
        lb[self.itf], ub[self.itf] = t0 / self.tf_ref, t1 / self.tf_ref
        return lb, ub

    def build(self):
        """Symbolic objective and constraints; returns (z, f, g, lbg, ubg, energy, tf)."""
        z = ca.SX.sym("z", self.nz)
        tf = z[self.itf] * self.tf_ref
        a = 1.0 / self.K
        xs = ca.DM(self.xs)
        us = ca.DM(self.us)
        eq, ineq = [], []
        energy = 0
        for k in range(self.K):
            sv = self.start_var(k)
            S = ca.DM(self.sc.start) if sv is None else z[sv : sv + 6] * xs
            ev = self.end_var(k)
            E = ca.DM(self.sc.goal) if ev is None else z[ev : ev + 6] * xs
            Xs, Us = [], []
            for i in range(self.n):
                b = self.node(k, i)
                Xs.append(z[b : b + 6] * xs)
                Us.append(z[b + 6 : b + 9] * us)
            F = ca.horzcat(*[rhs(self.sc, Xs[i], Us[i]) for i in range(self.n)])  # 6 × n
            Xm = ca.horzcat(S, *Xs)  # 6 × (n+1)
            col = ca.mtimes(Xm, ca.DM(self.D.T)) - 0.5 * a * tf * F  # 6 × n
            for i in range(self.n):
                eq.append(col[:, i] / xs)
            quad = E - S - 0.5 * a * tf * ca.mtimes(F, ca.DM(self.weights))
            eq.append(quad / xs)
            for i in range(self.n):
                energy += self.weights[i] * ca.sumsqr(Us[i])
                for cx, cy, ra, rb in self.obstacles:
                    dx = (Xs[i][0] - cx) / ra
                    dy = (Xs[i][1] - cy) / rb
                    if self.obstacle_form == "q":
                        ineq.append(ca.sqrt(dx * dx + dy * dy + Q_EPS**2) - math.sqrt(1.0 + Q_EPS**2))
                    else:
                        ineq.append(dx * dx + dy * dy - 1.0)
        energy = 0.5 * a * tf * energy
        w1, w2 = self.w
        f = (w1 * tf + w2 * energy) / self.cost_ref
        g = ca.vertcat(*eq, *ineq)
        m_eq = sum(e.numel() for e in eq)
        lbg = np.concatenate([np.zeros(m_eq), np.zeros(len(ineq))])
        ubg = np.concatenate([np.zeros(m_eq), np.full(len(ineq), np.inf)])
        return z, f, g, lbg, ubg, energy, tf, m_eq


@dataclass
class IpoptRun:
    build_s: float
    wall_s: float
    call_s: float
    iters: int
    tf: float
    J: float
    status: str
    success: bool
    max_eq: float
    min_ineq: float
    z: np.ndarray


def solve_ipopt(gpm: Gpm, z0: np.ndarray, tol: float, max_iter: int) -> IpoptRun:
    t0 = time.perf_counter()
    z, f, g, lbg, ubg, energy, tf, m_eq = gpm.build()
    opts = {
        "print_time": False,
        "record_time": True,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.tol": tol,
        "ipopt.linear_solver": "mumps",
        "ipopt.hessian_approximation": "exact",
        "ipopt.max_iter": max_iter,
    }
    solver = ca.nlpsol("gpm", "ipopt", {"x": z, "f": f, "g": g}, opts)
    evalf = ca.Function("eval", [z], [gpm.w[0] * tf + gpm.w[1] * energy, tf, g])
    build = time.perf_counter() - t0
    lbz, ubz = gpm.bounds()
    t1 = time.perf_counter()
    res = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg)
    call = time.perf_counter() - t1
    st = solver.stats()
    zs = np.array(res["x"]).ravel()
    J, tfv, gv = (np.array(v).ravel() for v in evalf(zs))
    return IpoptRun(
        build_s=build,
        wall_s=float(st.get("t_wall_total", float("nan"))),
        call_s=call,
        iters=int(st.get("iter_count", -1)),
        tf=float(tfv[0]),
        J=float(J[0]),
        status=str(st.get("return_status", "?")),
        success=bool(st.get("success", False)),
        max_eq=float(np.max(np.abs(gv[:m_eq]))) if m_eq else 0.0,
        min_ineq=float(np.min(gv[m_eq:])) if len(gv) > m_eq else float("inf"),
        z=zs,
    )


def evaluate(gpm: Gpm, zv: np.ndarray):
    """Objective (physical J), tf, max |scaled equality defect|, min obstacle value at zv."""
    z, f, g, lbg, ubg, energy, tf, m_eq = gpm.build()
    fn = ca.Function("eval", [z], [gpm.w[0] * tf + gpm.w[1] * energy, tf, g])
    J, tfv, gv = (np.array(v).ravel() for v in fn(zv))
    return float(J[0]), float(tfv[0]), float(np.max(np.abs(gv[:m_eq]))), (
        float(np.min(gv[m_eq:])) if len(gv) > m_eq else float("inf")
    )


def pack_solution(gpm: Gpm, g: GuessRows) -> np.ndarray:
    """Node rows of a *solution* (plan.csv) into z: the LG values exactly, the inner segment
    boundaries E_k by the quadrature constraint (E_k = S_k + α tf/2 Σ w_i f_i), which a
    converged plan satisfies; tf from the last row."""
    X = ca.SX.sym("X", 6)
    U = ca.SX.sym("U", 3)
    fnum = ca.Function("f", [X, U], [rhs(gpm.sc, X, U)])
    z = np.zeros(gpm.nz)
    rows = list(range(1, len(g.t) - 1))  # LG rows
    assert len(rows) == gpm.K * gpm.n, "plan.csv rows do not match N"
    S = np.array(gpm.sc.start)
    for k in range(gpm.K):
        fs = np.zeros(6)
        for i in range(gpm.n):
            r = rows[k * gpm.n + i]
            b = gpm.node(k, i)
            z[b : b + 6] = g.x[r] / gpm.xs
            z[b + 6 : b + 9] = g.u[r] / gpm.us
            fs += gpm.weights[i] * np.array(fnum(g.x[r], g.u[r])).ravel()
        e = gpm.end_var(k)
        if e is not None:
            S = S + 0.5 / gpm.K * g.tf * fs
            z[e : e + 6] = S / gpm.xs
    z[gpm.itf] = g.tf / gpm.tf_ref
    return z


# --------------------------------------------------------------------------------------
# our planner


def run_auv(auv: Path, args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([str(auv), *args], capture_output=True, text=True, cwd=REPO)


def guess_out(auv, scen, objective, guess, nodes, segments, formulation, path: Path):
    cmd = [
        "plan", str(scen), "--objective", objective, "--guess", guess, "--nodes", str(nodes),
        "--segments", str(segments), "--formulation", formulation, "--coarse-nodes", "0",
        "--guess-out", str(path),
    ]
    p = run_auv(auv, cmd)
    if p.returncode != 0:
        sys.exit(f"auv {' '.join(cmd)} failed ({p.returncode}):\n{p.stdout}{p.stderr}")


@dataclass
class OurRun:
    wall_s: float
    iters: int
    tf: float
    J: float
    status: str
    plan_csv: Path
    # the mesh and the earlier stage as the planner chose them (summary.csv)
    segments: int
    warm_start: str
    warm_start_nodes: str
    # the NLP solver that planned (summary.csv's `solver`; "?" from a binary without it)
    solver: str


def run_ours(auv, scen, objective, guess, nodes, segments, formulation, solver, out: Path):
    """`auv plan` from `guess`; `solver` is passed as `--solver` unless None (then the
    scenario's `planner.solver` plans)."""
    cmd = [
        "plan", str(scen), "--objective", objective, "--guess", str(guess), "--nodes",
        str(nodes), "--segments", str(segments), "--formulation", formulation, "--out", str(out),
    ]
    if solver is not None:
        cmd += ["--solver", solver]
    p = run_auv(auv, cmd)
    if p.returncode not in (0, 3):
        sys.exit(f"auv {' '.join(cmd)} failed ({p.returncode}):\n{p.stdout}{p.stderr}")
    with open(out / "summary.csv") as fh:
        row = next(csv.DictReader(fh))
    return OurRun(
        wall_s=float(row["solve_time_s"]),
        iters=int(row["iterations"]),
        tf=float(row["tf_s"]),
        J=float(row["cost"]),
        status=row["status"],
        plan_csv=out / "plan.csv",
        segments=int(row["segments"]),
        warm_start=row["warm_start"],
        warm_start_nodes=row["warm_start_nodes"],
        solver=row.get("solver", "?"),
    )


# --------------------------------------------------------------------------------------


def git_commit() -> str:
    try:
        c = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO, capture_output=True, text=True).stdout.strip()
        return c + ("-dirty" if dirty else "")
    except OSError:
        return "?"


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}"


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def default_auv() -> Path:
    td = os.environ.get("CARGO_TARGET_DIR")
    return Path(td) / "release" / "auv" if td else REPO / "target" / "release" / "auv"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="scenarios/paper.toml", help="scenario TOML (default %(default)s)")
    ap.add_argument("--objectives", default="min-time,joint", help="comma-separated names")
    ap.add_argument("--guesses", default="spline,linear", help="linear, spline or CSV files, comma-separated")
    ap.add_argument("--nodes", default="50", help="comma-separated N")
    ap.add_argument("--segments", default="1,5", help="comma-separated K (0 = the scenario's automatic)")
    ap.add_argument("--formulation", default="paper", choices=["paper", "safe"],
                    help="paper: obstacles as given; safe: inflated by hull circumradius + margin, "
                    "one IPOPT solve (ours may re-inflate and re-solve) (default %(default)s)")
    ap.add_argument("--solver", choices=["sqp", "ipm"], default=None,
                    help="the planner's NLP solver, passed to every `auv plan` of ours as --solver "
                    "(default: the scenario's planner.solver, sqp unless it sets one)")
    ap.add_argument("--repeats", type=int, default=5, help="solves per case, both solvers (default %(default)s)")
    ap.add_argument("--auv", type=Path, default=default_auv(), help="release binary (default $CARGO_TARGET_DIR/release/auv or target/release/auv)")
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results.md", help="markdown report (default bench/results.md)")
    ap.add_argument("--tol", type=float, default=1e-8, help="IPOPT tol")
    ap.add_argument("--max-iter", type=int, default=3000, help="IPOPT max_iter")
    ap.add_argument("--obstacle-form", choices=["q", "h"], default="q",
                    help="q: the planner's normalized sqrt form (default); h: the paper's quadratic form")
    ap.add_argument("--scaling", choices=["planner", "none"], default="planner",
                    help="planner: variables, rows and cost scaled as the planner does (default); "
                    "none: physical units (IPOPT's own gradient scaling only)")
    ap.add_argument("--append", action="store_true", help="append the report to --out instead of replacing it")
    ap.add_argument("--keep-tmp", action="store_true", help="keep the guess files and our plans")
    ap.add_argument("--no-ours", action="store_true", help="IPOPT only")
    ap.add_argument("--no-coarse-rows", action="store_true",
                    help="skip the rows of our default path from the named guess where the planner "
                         "runs an earlier stage (a coarse solve or the mesh sequence's plan)")
    ap.add_argument("--check", action="store_true",
                    help="also evaluate our final plan in this NLP and restart IPOPT from it")
    a = ap.parse_args(argv)

    scen = Path(a.scenario)
    sc = load_scenario(scen if scen.is_absolute() else REPO / scen)
    if not a.auv.exists():
        sys.exit(f"{a.auv}: no such binary; build it with `cargo build --release`")
    objectives = [s for s in a.objectives.split(",") if s]
    guesses = [s for s in a.guesses.split(",") if s]
    nodes_list = [int(s) for s in a.nodes.split(",") if s]
    seg_list = [int(s) for s in a.segments.split(",") if s]
    obstacles, clearance = formulation_obstacles(sc, a.formulation)
    # the solver ours runs: the flag, else the scenario's (checked against summary.csv)
    solver = a.solver or sc.planner["solver"]
    load_start = load_average()
    tmp = Path(tempfile.mkdtemp(prefix="ipopt-compare-"))
    rows, coarse_rows, checks = [], [], []
    for objective in objectives:
        w = sc.objectives[objective]
        for guess in guesses:
            glabel = Path(guess).name if guess not in ("linear", "spline") else guess
            gpath = guess if guess in ("linear", "spline") else str(Path(guess).resolve())
            for N in nodes_list:
                for K0 in seg_list:
                    if K0 == 0 and a.no_ours:
                        # K = 0 is the planner's automatic mesh, which the script reads from our
                        # run's summary.csv rather than restating the rule
                        sys.exit("--no-ours needs explicit segment counts (--segments K, K > 0)")
                    ktag = f"K{K0}" if K0 > 0 else "Kauto"
                    tag = f"{objective}-{glabel}-N{N}-{ktag}"
                    gfile = tmp / f"guess-{tag}.csv"
                    guess_out(a.auv, scen, objective, gpath, N, K0, a.formulation, gfile)
                    ours = []
                    if not a.no_ours:
                        ours = [
                            run_ours(a.auv, scen, objective, gfile, N, K0, a.formulation, a.solver,
                                     tmp / f"ours-{tag}-{r}")
                            for r in range(a.repeats)
                        ]
                    wrong = sorted({r.solver for r in ours} - {solver, "?"})
                    if wrong:
                        sys.exit(f"{tag}: our runs used the solver {', '.join(wrong)}, not {solver}")
                    K = ours[0].segments if ours else K0
                    if any(r.segments != K for r in ours):
                        sys.exit(f"{tag}: our runs used different segment counts")
                    if N % K or N // K < 2:
                        sys.exit(f"{N} nodes cannot be split into {K} segments")
                    g = read_guess(gfile)
                    cost_ref = max(w[0] * g.tf + w[1] * guess_energy(g), 1e-3)
                    gpm = Gpm(sc, w, K, N // K, obstacles, a.obstacle_form, g.tf, cost_ref,
                              scaled=a.scaling == "planner")
                    z0 = gpm.pack(g)
                    ip = [solve_ipopt(gpm, z0, a.tol, a.max_iter) for _ in range(a.repeats)]
                    row = dict(objective=objective, guess=glabel, N=N, K=K, ipopt=ip, ours=ours,
                               tf0=g.tf)
                    rows.append(row)
                    print(summary_line(sc.name, row), flush=True)
                    if a.check and ours:
                        checks.append(check_row(gpm, ours[-1], a, tag))
                        print("  check:", checks[-1], flush=True)
                    # our default path from the named guess: a row when the planner ran an
                    # earlier stage there (summary.csv's warm_start: the coarse solve or the
                    # mesh sequence's plan), which the exported guess's run above skips
                    if a.no_ours or a.no_coarse_rows or guess not in ("linear", "spline"):
                        continue
                    first = run_ours(a.auv, scen, objective, guess, N, K, a.formulation, a.solver,
                                     tmp / f"default-{tag}-0")
                    if first.warm_start == "none":
                        continue
                    oc = [first] + [
                        run_ours(a.auv, scen, objective, guess, N, K, a.formulation, a.solver,
                                 tmp / f"default-{tag}-{r}")
                        for r in range(1, a.repeats)
                    ]
                    stage = first.warm_start_nodes
                    if first.warm_start == "mesh_sequence":
                        stage = f"{stage} (mesh sequence)"
                    coarse_rows.append(dict(objective=objective, guess=glabel, N=N, K=K,
                                            coarse=stage, ours=oc, ipopt=ip))
                    print(f"  ours with the earlier stage ({stage} nodes): "
                          f"{median([r.wall_s for r in oc]):.3f} s {oc[0].iters} it tf {oc[0].tf:.4f} "
                          f"J {oc[0].J:.4f} {oc[0].status}", flush=True)
    if a.keep_tmp:
        print(f"kept {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    cmd = "OPENBLAS_NUM_THREADS=1 python3 " + " ".join(shlex.quote(x) for x in [sys.argv[0], *(argv if argv is not None else sys.argv[1:])])
    text = report(sc.name, a, solver, rows, coarse_rows, checks, cmd, clearance, load_start)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    if a.append and a.out.exists():
        text = a.out.read_text() + "\n---\n\n" + text
    a.out.write_text(text)
    print(text)
    print(f"wrote {a.out}")
    return 0


def kkt_at(gpm: Gpm, zs: np.ndarray, act_tol: float = 1e-6):
    """First- and second-order test of a point in this NLP: least-squares multipliers of
    the equalities and of the active obstacle constraints and bounds, the stationarity
    residual, the most wrongly signed inequality multiplier (> 0 is wrong), the smallest
    eigenvalue of the Lagrangian Hessian on the null space of the active constraints, and the
    multipliers for a warm start."""
    z, f, g, lbg, ubg, energy, tf, m_eq = gpm.build()
    fn = ca.Function("kkt", [z], [ca.gradient(f, z), g, ca.jacobian(g, z)])
    gf, gv, jac = (np.array(ca.DM(v)) for v in fn(zs))
    gf, gv = gf.ravel(), gv.ravel()
    lb, ub = gpm.bounds()
    at_lb = np.where(np.abs(zs - lb) < act_tol)[0]
    at_ub = np.where(np.abs(zs - ub) < act_tol)[0]
    act_g = [m_eq + i for i in range(len(gv) - m_eq) if gv[m_eq + i] < act_tol]
    rows = list(range(m_eq)) + act_g
    eye = np.eye(len(zs))
    A = np.vstack([jac[rows, :], eye[at_lb, :], eye[at_ub, :]])
    lam = np.linalg.lstsq(A.T, -gf, rcond=None)[0]
    resid = float(np.max(np.abs(gf + A.T @ lam)))
    # g >= 0 and z >= lb need multipliers <= 0 in ∇f + Aᵀλ = 0; z <= ub needs >= 0
    n_g, n_l = len(act_g), len(at_lb)
    wrong = np.concatenate([lam[m_eq : m_eq + n_g + n_l], -lam[m_eq + n_g + n_l :], [-np.inf]])
    lam_g = np.zeros(len(gv))
    lam_g[rows] = lam[: len(rows)]
    hl = ca.Function("hl", [z], [ca.hessian(f + ca.dot(ca.DM(lam_g), g), z)[0]])
    H = np.array(hl(zs))
    q, _ = np.linalg.qr(A.T, mode="complete")
    null = q[:, np.linalg.matrix_rank(A) :]
    min_eig = float(np.linalg.eigvalsh(null.T @ H @ null)[0]) if null.shape[1] else float("nan")
    return resid, float(np.max(wrong)), min_eig, lam_g


def warm_ipopt(gpm: Gpm, zs: np.ndarray, lam_g: np.ndarray, tol: float):
    """IPOPT restarted at zs with multipliers and a tiny barrier: stays if zs is a local min."""
    z, f, g, lbg, ubg, energy, tf, m_eq = gpm.build()
    o = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": tol,
         "ipopt.mu_init": 1e-9, "ipopt.warm_start_init_point": "yes"}
    for k in ["bound_push", "bound_frac", "warm_start_bound_push", "warm_start_bound_frac",
              "warm_start_mult_bound_push", "warm_start_slack_bound_push", "warm_start_slack_bound_frac"]:
        o["ipopt." + k] = 1e-10
    solver = ca.nlpsol("warm", "ipopt", {"x": z, "f": f, "g": g}, o)
    lbz, ubz = gpm.bounds()
    r = solver(x0=zs, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg, lam_g0=lam_g)
    st = solver.stats()
    zz = np.array(r["x"]).ravel()
    J, tfv, _, _ = evaluate(gpm, zz)
    return st["return_status"], st["iter_count"], J, tfv, float(np.max(np.abs(zz - zs)))


def check_row(gpm: Gpm, our: OurRun, a, tag: str) -> str:
    """Our plan in this NLP: defects, KKT test, and where IPOPT goes from it (cold and warm)."""
    g = read_guess(our.plan_csv)
    zs = pack_solution(gpm, g)
    J, tf, eq, ineq = evaluate(gpm, zs)
    s = (f"{tag} (ours {our.status}): in this NLP J {J:.6f}, tf {tf:.6f}, max |defect| {eq:.1e}, "
         f"min obstacle {ineq:.1e}")
    if eq > 1e-5 or ineq < -1e-6:
        return s + " (not feasible: no KKT test)"
    resid, wrong, min_eig, lam_g = kkt_at(gpm, zs)
    cold = solve_ipopt(gpm, zs, a.tol, a.max_iter)
    st, it, Jw, tfw, dist = warm_ipopt(gpm, zs, lam_g, a.tol)
    return s + (f"; KKT residual {resid:.1e}, worst multiplier sign {wrong:.1e} (<= 0 ok), "
                f"min reduced-Hessian eigenvalue {min_eig:.2e}; IPOPT from it cold: {cold.status}, "
                f"{cold.iters} it, J {cold.J:.4f}; warm (mu 1e-9, multipliers): {st}, {it} it, "
                f"J {Jw:.4f}, moved {dist:.1e}")


def summary_line(name, row) -> str:
    ip, ours = row["ipopt"], row["ours"]
    s = (f"{name} {row['objective']} {row['guess']} N={row['N']} K={row['K']}: IPOPT "
         f"{median([r.wall_s for r in ip]):.3f} s {ip[0].iters} it tf {ip[0].tf:.4f} J {ip[0].J:.4f} {ip[0].status}")
    if ours:
        s += (f" | ours ({ours[0].solver}) {median([r.wall_s for r in ours]):.3f} s {ours[0].iters} it tf {ours[0].tf:.4f} "
              f"J {ours[0].J:.4f} {ours[0].status}")
    return s


def fmt_status(xs):
    u = sorted(set(xs))
    return "/".join(u)


def fmt_set(xs, f):
    u = sorted(set(xs))
    return " / ".join(f(x) for x in u)


def load_average() -> str:
    """The 1, 5 and 15 minute load averages, or '?' where the OS has none."""
    try:
        return " / ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"


SOLVER_NAMES = {"sqp": "SQP", "ipm": "interior-point method"}


def report(name, a, solver, rows, coarse_rows, checks, cmd, clearance, load_start) -> str:
    now = datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    where = "--solver" if a.solver else "the scenario's planner.solver"
    out = [
        f"# IPOPT vs the planner's {SOLVER_NAMES.get(solver, solver)} on the same GPM NLP ({name})",
        "",
        f"- date: {now}",
        f"- machine: {machine()}; load average (1 / 5 / 15 min) {load_start} at the start, "
        f"{load_average()} at the end (the run itself keeps one core busy)",
        f"- commit: {git_commit()}; CasADi {ca.__version__}, IPOPT via CasADi (MUMPS, exact Hessian), "
        f"tol {a.tol:g}, obstacle form `{a.obstacle_form}`, scaling `{a.scaling}`, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}",
        f"- ours: `auv plan` with solver `{solver}` ({where}; the `solver` column of its "
        "summary.csv agrees)" + (" (not run: --no-ours)" if a.no_ours else ""),
        f"- formulation: {a.formulation}" + (f" (obstacles inflated by {clearance:.4f} m, one solve; "
                                            "ours may re-inflate and re-solve)" if a.formulation == "safe" else ""),
        f"- repeats: {a.repeats} (medians of the times; iterations, tf, J and status of all repeats "
        "are identical unless several values are shown)",
        f"- command: `{cmd}`",
        "",
        "Both start from the same point: the guess at the transcription's nodes written by "
        "`auv plan --coarse-nodes 0 --guess-out`, read by ours with `--guess FILE`. "
        "IPOPT time = `t_wall_total` of `solver.stats()` (the CasADi build is the separate "
        "`build` column); ours = `solve_time_s` of summary.csv (whole plan: guess, solve, "
        "clearance check). ratio = IPOPT time / our time, whatever the statuses (ours stops at the "
        "scenario's `planner.time_limit_s`, 20 s by default: `max_time`).",
        "",
        "| scenario | objective | guess | N | K | tf0 (s) | IPOPT time (s) | build (s) | IPOPT it | IPOPT tf (s) | IPOPT J | IPOPT status "
        "| our time (s) | our it | our tf (s) | our J | our status | ratio |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ip, ours = r["ipopt"], r["ours"]
        ti = median([x.wall_s for x in ip])
        cells = [
            name, r["objective"], r["guess"], str(r["N"]), str(r["K"]), f"{r['tf0']:.2f}",
            f"{ti:.3f}", f"{median([x.build_s for x in ip]):.3f}",
            fmt_set([x.iters for x in ip], str), fmt_set([x.tf for x in ip], lambda v: f"{v:.4f}"),
            fmt_set([x.J for x in ip], lambda v: f"{v:.4f}"), fmt_status([x.status for x in ip]),
        ]
        if ours:
            to = median([x.wall_s for x in ours])
            cells += [
                f"{to:.3f}", fmt_set([x.iters for x in ours], str),
                fmt_set([x.tf for x in ours], lambda v: f"{v:.4f}"),
                fmt_set([x.J for x in ours], lambda v: f"{v:.4f}"),
                fmt_status([x.status for x in ours]), f"{ti / to:.3f}",
            ]
        else:
            cells += ["-"] * 6
        out.append("| " + " | ".join(cells) + " |")
    if coarse_rows:
        out += [
            "",
            "Our default path from the named guess (`--guess linear|spline`) where the planner "
            "runs an earlier stage first (its summary.csv's `warm_start`): the coarse solve on "
            "the nodes shown, or the mesh sequence's plan on that many points; then the fine "
            "solve. Time and iterations include the earlier stage. IPOPT columns repeated from "
            "the row above (no earlier stage) for the ratio.",
            "",
            "| scenario | objective | guess | N | K | earlier stage (nodes) | our time (s) | our it | our tf (s) | our J | our status | IPOPT time (s) | ratio |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in coarse_rows:
            ours, ip = r["ours"], r["ipopt"]
            to, ti = median([x.wall_s for x in ours]), median([x.wall_s for x in ip])
            out.append("| " + " | ".join([
                name, r["objective"], r["guess"], str(r["N"]), str(r["K"]), str(r["coarse"]),
                f"{to:.3f}", fmt_set([x.iters for x in ours], str),
                fmt_set([x.tf for x in ours], lambda v: f"{v:.4f}"),
                fmt_set([x.J for x in ours], lambda v: f"{v:.4f}"),
                fmt_status([x.status for x in ours]), f"{ti:.3f}", f"{ti / to:.3f}",
            ]) + " |")
    if checks:
        out += ["", "Checks (our last plan evaluated in this NLP, IPOPT restarted from it):", ""]
        out += [f"- {c}" for c in checks]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    sys.exit(main())
