#!/usr/bin/env python3
"""The scipy peer of Tandem's optimal-control solver on Korayem et al.'s example.

Korayem et al.'s flexible two-link arm on a wheeled base: two uniform links of 0.5 m and 3 kg,
E I = 4 N m^2, one simply supported assumed mode per link when flexible (none when rigid), a
1 kg tip payload, a horizontal plane. The base's point F (where joint 1 sits) runs on the line
(1, 1) -> (2, 1.5) m with a quintic rest-to-rest law over 2 s; its heading follows the rolling
constraint `xdot sin th0 - ydot cos th0 + L0 th0dot = 0`, L0 = 0.4 m, th0(0) = 0. th1 goes from
90 to 30 degrees (from the base heading), th2 from 120 to 60 (from link 1's chord), at rest at
both ends, modes zero at both ends. Cost `J = int 1/2 (w (th1dot^2 + th2dot^2) + 0.1 (u1^2 +
u2^2)) dt` for w = 0.1, 1, 10, 100; motor lines `U+- = +-10 - (10 / 3.5) qdot` N m.

The problem is the one Tandem solves (crates/tandem-ocp, tests/ocp_korayem.rs), written again
from its definitions, with `scipy.integrate.solve_bvp` as the collocation solver:

* Model. sympy derives `M(q)` from the kinetic energy of the links' distributed mass and the
  payload, exactly: a point at abscissa x of link k is `O_k + e^(i psi_k) (x + i e_k phi(x))`
  (complex notation), so `M` is a sum of the moments `int rho {1, x, phi}^2` times products of
  the Jacobians of `O_k`, `e^(i psi_k)`, `i e_k e^(i psi_k)`; writing the dot products as
  `Re(conj(a) b)` keeps the angles combined (cos(th2), sin(th0 + th1)) without trigsimp. `h`
  is the Christoffel form of `dM/dq` (symbolic derivatives), `K` the modal stiffness
  `E I (pi / L)^4 L / 2`. The base is prescribed (closed-form heading along a line).
* TPBVP. `y = [x; lambda]`, `x = [q_a; qd_a]` (q_a = th1, th2 and, flexible, e1, e2);
  `mu = M_aa^-1 lambda_v`; the unconstrained control is `-R^-1 G' lambda = -mu[:2] / 0.1`,
  clipped to the motor lines (exactly, or by Tandem's smooth clip of width epsilon); the
  costate `lambda' = -(W x + f_x' lambda + sum_i a_i (dH/du_i) dU_i/dx)` with `a_i` 1 on a
  bound (the smooth clip's `d/dlo + d/dhi` when smooth). `f_x' lambda` is exact: with
  `E(x, qdd) = M_a qdd + h_a + K q_a - B u = 0`, `f_x' lambda = [-dS/dq_a; lambda_q - dS/dqd_a]`
  with the scalar `S = mu . E` differentiated symbolically at fixed `mu`, `qdd` and `u`.
* Everything is vectorized over the mesh nodes (lambdified numpy, batched `numpy.linalg.solve`).
  The collocation Jacobian is solve_bvp's own finite-difference estimate (`fun_jac=None`), as
  Tandem's solver also takes it by finite differences; the boundary-condition Jacobian is given
  (it is constant).
* Continuation, as Tandem's `ocp::sweep`: the default guess is the quintic rest-to-rest law in
  the joint angles on 21 uniform nodes (modes, rates' other parts and costates zero); the
  weights are solved in order, each warm-started from the last converged solution (its mesh and
  y); each weight through smooth clips of widths 1.0 and 0.1 N m and then the exact clip; when
  a warm start fails, up to 6 intermediate weights (geometric means) are inserted. tol = 1e-3,
  max_nodes = 5000 (bc_tol = tol, scipy's default).
* Reported per case as in Tandem's test: the cost by Simpson's rule on each mesh interval (the
  midpoint from the solution's interpolant, the control from the exact clip) and the peak joint
  speed over 201 uniform samples of the interpolant.

Usage: `python3 korayem_scipy.py [--rigid | --flexible] [--weights 0.1,1] [--repeat K] [--json]`,
`python3 korayem_scipy.py --check` (the model against the independent symbolic fixture).
Timing: only the sweep (the solve_bvp calls and the continuation) is timed, by
`time.perf_counter()`; the symbolic derivation and lambdify are timed separately.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy
import sympy as sp
from scipy.integrate import solve_bvp

FIXTURE = (
    Path(__file__).resolve().parents[2]
    / "crates"
    / "tandem-fixtures"
    / "data"
    / "ocp"
    / "korayem_model.json"
)

# Korayem et al.'s example.
LINK_LENGTH = 0.5  # m
LINK_MASS = 3.0  # kg
EI = 4.0  # N m^2
PAYLOAD = 1.0  # kg, point mass at the tip of link 2
L0 = 0.4  # m, rolling constraint
BASE_FROM = (1.0, 1.0)  # m
BASE_TO = (2.0, 1.5)  # m
HEADING0 = 0.0  # rad
TF = 2.0  # s
STALL = 10.0  # N m
NO_LOAD = 3.5  # rad/s
R_WEIGHT = 0.1  # R = diag(0.1, 0.1)
WEIGHTS = (0.1, 1.0, 10.0, 100.0)
DEG = math.pi / 180.0
TH_START = (90.0 * DEG, 120.0 * DEG)
TH_END = (30.0 * DEG, 60.0 * DEG)

# Tandem's continuation settings (ocp::sweep::ContinuationSettings::default()).
TOL = 1e-3
MAX_NODES = 5000
WIDTHS = (1.0, 0.1)  # N m
MAX_INSERTED = 6
GUESS_NODES = 21
PEAK_SAMPLES = 201

K2 = STALL / NO_LOAD  # N m s / rad


def base_state(t):
    """Position, velocity, acceleration of the base `[xf, yf, th0]` at times t: three (3, N)."""
    t = np.asarray(t, dtype=float)
    tau = np.clip(t / TF, 0.0, 1.0)
    inside = (t > 0.0) & (t < TF)
    f = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    df = np.where(inside, 30.0 * tau**2 * (1.0 - tau) ** 2 / TF, 0.0)
    ddf = np.where(inside, 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / TF**2, 0.0)
    dx, dy = BASE_TO[0] - BASE_FROM[0], BASE_TO[1] - BASE_FROM[1]
    total = math.hypot(dx, dy)
    ux, uy = dx / total, dy / total
    s, ds, dds = f * total, df * total, ddf * total
    # Along a line of direction g, phi = g - th0 obeys dphi/ds = -sin(phi) / L0: tan(phi / 2)
    # decays as exp(-s / L0).
    g = math.atan2(dy, dx)
    phi0 = (g - HEADING0 + math.pi) % (2.0 * math.pi) - math.pi
    phi = 2.0 * np.arctan2(math.sin(0.5 * phi0) * np.exp(-s / L0), math.cos(0.5 * phi0))
    th = HEADING0 + phi0 - phi
    vx, vy, ax, ay = ds * ux, ds * uy, dds * ux, dds * uy
    sn, cs = np.sin(th), np.cos(th)
    thd = (vy * cs - vx * sn) / L0
    thdd = (ay * cs - ax * sn - thd * (vy * sn + vx * cs)) / L0
    pos = np.array([BASE_FROM[0] + s * ux, BASE_FROM[1] + s * uy, th])
    return pos, np.array([vx, vy, thd]), np.array([ax, ay, thdd])


def _vectorized(args, exprs):
    """lambdify a list of expressions; the result is an array (len(exprs), *shape)."""
    f = sp.lambdify(args, exprs, modules="numpy", cse=True)

    def call(shape, *values):
        out = np.empty((len(exprs),) + tuple(shape))
        for i, v in enumerate(f(*values)):
            out[i] = v  # constants broadcast
        return out

    return call


class Model:
    """The arm on its base, derived symbolically and lambdified."""

    def __init__(self, flexible: bool):
        started = time.perf_counter()
        self.flexible = flexible
        self.na = 4 if flexible else 2  # arm coordinates
        self.n = 2  # joints (controls)
        na = self.na
        i_ = sp.I
        qb = sp.symbols("xf yf th0", real=True)
        qa = sp.symbols("th1 th2 e1 e2" if flexible else "th1 th2", real=True)
        qdb = sp.symbols("xfd yfd th0d", real=True)
        qda = sp.symbols("th1d th2d e1d e2d" if flexible else "th1d th2d", real=True)
        ab = sp.symbols("xfdd yfdd th0dd", real=True)
        qdda = sp.symbols(f"qdd0:{na}", real=True)
        mu = sp.symbols(f"mu0:{na}", real=True)
        q = list(qb) + list(qa)
        qd = list(qdb) + list(qda)
        nq = len(q)
        m, length, mp = sp.Integer(3), sp.Rational(1, 2), sp.Integer(1)
        assert float(m) == LINK_MASS and float(length) == LINK_LENGTH and float(mp) == PAYLOAD
        # int rho b_p b_r dx over one link, b = (1, x, phi), phi = sin(pi x / L), rho = m / L.
        moments = {
            (0, 0): m,
            (0, 1): m * length / 2,
            (1, 1): m * length**2 / 3,
            (0, 2): 2 * m / sp.pi,
            (1, 2): m * length / sp.pi,
            (2, 2): m / 2,
        }
        modes = list(qa[2:]) if flexible else [0, 0]

        def dot(a, b):
            # Re(conj(a) b) with the exponentials of the angles combined before taking Re.
            z = sp.expand(sp.conjugate(a) * b, power_exp=False)
            return sp.re(sp.expand(sp.powsimp(z), power_exp=False))

        terms = []  # (moment, column a, column b) of sum m_pr Re(conj(J_p) J_r)
        origin = qb[0] + i_ * qb[1]
        psi = qb[2]
        for k in range(2):
            psi = psi + qa[k]
            rot = sp.exp(i_ * psi)
            basis = [origin, rot, i_ * modes[k] * rot]
            jac = [[sp.diff(b, v) for v in q] for b in basis]
            nb = 3 if flexible else 2
            for p in range(nb):
                for r in range(nb):
                    terms.append((moments[(min(p, r), max(p, r))], jac[p], jac[r]))
            origin = origin + length * rot  # phi(L) = 0: the chord ends at the next joint
        tip = origin
        jt = [sp.diff(tip, v) for v in q]
        terms.append((mp, jt, jt))
        mass = sp.zeros(nq, nq)
        for i in range(nq):
            for j in range(i, nq):
                mass[i, j] = mass[j, i] = sp.expand(sum(w * dot(a[i], b[j]) for w, a, b in terms))
        # Christoffel form: h = d(M qd)/dq qd - 1/2 d(qd' M qd)/dq.
        qdv = sp.Matrix(qd)
        mqd = mass * qdv
        quad = (qdv.T * mass * qdv)[0, 0]
        h = mqd.jacobian(q) * qdv - sp.Matrix([sp.diff(quad, v) for v in q]) / 2
        kmodal = EI * (math.pi / LINK_LENGTH) ** 4 * LINK_LENGTH / 2
        self.k_arm = np.array([0.0, 0.0] + ([kmodal, kmodal] if flexible else []))
        stiff = [sp.Float(v) for v in self.k_arm]
        # Arm rows: E = M_ab qdd_b + M_aa qdd_a + h_a + K q_a (- B u).
        maa = mass[3:, 3:]
        mab = mass[3:, :3]
        r0 = [
            -(sum(mab[i, k] * ab[k] for k in range(3)) + h[3 + i] + stiff[i] * qa[i])
            for i in range(na)
        ]
        upper = [maa[i, j] for i in range(na) for j in range(i, na)]
        energy = sum(
            mu[i] * (sum(maa[i, j] * qdda[j] for j in range(na)) - r0[i]) for i in range(na)
        )
        grad = [sp.diff(energy, v) for v in list(qa) + list(qda)]
        args = list(qb) + list(qa) + list(qdb) + list(qda) + list(ab)
        self._arm = _vectorized(args, upper + r0)
        self._grad = _vectorized(args + list(qdda) + list(mu), grad)
        entries = [mass[i, j] for i in range(nq) for j in range(nq)]
        self._full = _vectorized(q + qd, entries + list(h))
        self._tip = _vectorized(q, [sp.re(tip), sp.im(tip)])
        self._upper_index = [(i, j) for i in range(na) for j in range(i, na)]
        self.derivation_s = time.perf_counter() - started

    # --- evaluation, vectorized over N points ---

    def arm_terms(self, qb, qa, qdb, qda, ab):
        """`M_aa` (N, na, na) and `r0 = -(M_ab a_b + h_a + K q_a)` (N, na)."""
        na = self.na
        shape = qa.shape[1:]
        out = self._arm(shape, *qb, *qa, *qdb, *qda, *ab)
        nu = len(self._upper_index)
        maa = np.empty(shape + (na, na))
        for k, (i, j) in enumerate(self._upper_index):
            maa[..., i, j] = out[k]
            maa[..., j, i] = out[k]
        return maa, np.moveaxis(out[nu:], 0, -1)

    def full(self, q, qd):
        """Full `M` (nq, nq) and `h` (nq) at one state (for the check)."""
        nq = 3 + self.na
        out = self._full((), *q, *qd)
        return out[: nq * nq].reshape(nq, nq), out[nq * nq :]

    def end_effector(self, q):
        """End-effector `[x, y]` (m) at full coordinates q."""
        return self._tip((), *q)

    def accelerations(self, t, qa, qda, u):
        """Arm accelerations (na, N) for torques u (2, N)."""
        qb, qdb, ab = base_state(t)
        maa, r0 = self.arm_terms(qb, qa, qdb, qda, ab)
        r0[:, : self.n] += u.T
        return np.linalg.solve(maa, r0[..., None])[..., 0].T


class Tpbvp:
    """The minimum principle's TPBVP for one weight and one saturation (eps None: exact)."""

    def __init__(self, model: Model, weight: float, eps: float | None):
        self.model, self.weight, self.eps = model, weight, eps
        na = model.na
        self.nx = 2 * na
        self.start = np.zeros(self.nx)
        self.end = np.zeros(self.nx)
        self.start[:2], self.end[:2] = TH_START, TH_END
        n = 2 * self.nx
        ja, jb = np.zeros((n, n)), np.zeros((n, n))
        for i in range(self.nx):
            ja[i, i] = 1.0
            jb[self.nx + i, i] = 1.0
        self.bc_jac_value = (ja, jb)
        self._base = []  # (t, base_state(t)): solve_bvp reuses the nodes and the midpoints

    def base(self, t):
        for key, value in self._base:
            if key.shape == t.shape and np.array_equal(key, t):
                return value
        value = base_state(t)
        self._base = [(t.copy(), value)] + self._base[:1]
        return value

    def point(self, t, y):
        """Everything at the points: u (N, 2), c = G' lambda (N, 2), active (N, 2), qdd (na, N),
        mu (N, na), base."""
        m = self.model
        na, n = m.na, m.n
        qa, qda = y[:na], y[na : 2 * na]
        lv = y[3 * na : 4 * na]
        qb, qdb, ab = self.base(t)
        maa, r0 = m.arm_terms(qb, qa, qdb, qda, ab)
        cols = np.empty(maa.shape[:-1] + (2 + n,))
        cols[..., 0] = lv.T
        cols[..., 1] = r0
        cols[..., 2:] = 0.0
        for i in range(n):
            cols[..., i, 2 + i] = 1.0
        solved = np.linalg.solve(maa, cols)
        mu = solved[..., 0]
        c = mu[..., :n]  # G' lambda = B' M_aa^-1 lambda_v
        v = -c / R_WEIGHT
        speed = qda[:n].T
        lo, hi = -STALL - K2 * speed, STALL - K2 * speed
        if self.eps is None:
            u = np.clip(v, lo, hi)
            active = ((u <= lo) | (u >= hi)).astype(float)
        else:
            u, active = smooth_clip(v, lo, hi, self.eps)
        qdd = solved[..., 1] + np.einsum("...ij,...j->...i", solved[..., 2:], u)
        return u, c, active, qdd.T, mu, (qb, qdb, ab)

    def fun(self, t, y):
        m = self.model
        na, n = m.na, m.n
        u, c, active, qdd, mu, (qb, qdb, ab) = self.point(t, y)
        qa, qda = y[:na], y[na : 2 * na]
        lq = y[2 * na : 3 * na]
        g = m._grad(qa.shape[1:], *qb, *qa, *qdb, *qda, *ab, *qdd, *mu.T)
        out = np.empty_like(y)
        out[:na] = qda
        out[na : 2 * na] = qdd
        # lambda' = -(W x + f_x' lambda + multiplier), f_x' lambda = [-g_q; lambda_q - g_qd].
        out[2 * na : 3 * na] = g[:na]
        rate = -(lq - g[na:])
        rate[:n] -= self.weight * qda[:n]
        hu = c + R_WEIGHT * u
        rate[:n] += (active * hu).T * K2  # dU_i/dqd_i = -K2
        out[3 * na :] = rate
        return out

    def bc(self, ya, yb):
        nx = self.nx
        return np.concatenate([ya[:nx] - self.start, yb[:nx] - self.end])

    def bc_jac(self, ya, yb):
        return self.bc_jac_value

    def running_cost(self, t, y):
        """The integrand 1/2 (x' W x + u' R u) at the points."""
        u = self.point(t, y)[0]
        na = self.model.na
        speeds = np.sum(y[na : na + 2] ** 2, axis=0)
        return 0.5 * (self.weight * speeds + R_WEIGHT * np.sum(u**2, axis=1))


def smooth_clip(v, lo, hi, eps):
    """Tandem's smooth clip (ocp/control.rs): `v - p(v - hi) + p(lo - v)`, `p(z) = (z +
    sqrt(z^2 + eps^2)) / 2`; returns the value and `d/dlo + d/dhi`."""
    z_hi, z_lo = v - hi, lo - v
    r_hi, r_lo = np.sqrt(z_hi**2 + eps**2), np.sqrt(z_lo**2 + eps**2)
    u = v - 0.5 * (z_hi + r_hi) + 0.5 * (z_lo + r_lo)
    return u, 0.5 * (1.0 + z_hi / r_hi) + 0.5 * (1.0 + z_lo / r_lo)


def quintic_guess(model: Model):
    """Tandem's default guess: the quintic rest-to-rest law in the joint angles, its rate, the
    rest (modes, costates) zero; 21 uniform nodes."""
    na = model.na
    t = np.linspace(0.0, TF, GUESS_NODES)
    s = t / TF
    p = s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
    dp = 30.0 * s * s * (1.0 - s) ** 2 / TF
    y = np.zeros((4 * na, t.size))
    for i in range(2):
        a, b = TH_START[i], TH_END[i]
        y[i] = a + (b - a) * p
        y[na + i] = (b - a) * dp
    return t, y


def solve(model, weight, eps, mesh, guess):
    p = Tpbvp(model, weight, eps)
    return solve_bvp(p.fun, p.bc, mesh, guess, tol=TOL, max_nodes=MAX_NODES, bc_jac=p.bc_jac)


def solve_tightening(model, weight, mesh, guess):
    """Smooth clips of widths WIDTHS, then the exact clip, each from the previous solution; a
    step that fails ends the path (Tandem's tpbvp::solve_tightening)."""
    path, last = [], None
    for eps in list(WIDTHS) + [None]:
        sol = solve(model, weight, eps, mesh, guess)
        path.append({"epsilon": eps, "status": int(sol.status), "nodes": int(sol.x.size)})
        last = sol
        if sol.status != 0:
            break
        mesh, guess = sol.x, sol.y
    return last, path


def sweep(model, weights):
    """Tandem's ocp::sweep::sweep: the weights in order, warm starts, intermediate weights
    (geometric means) inserted where a warm start fails. Returns the cases with timings."""
    mesh, guess = quintic_guess(model)
    last_weight = None
    cases = []
    for weight in weights:
        started = time.perf_counter()
        targets, path, inserted = [weight], [], 0
        while True:
            target = targets[-1]
            sol, steps = solve_tightening(model, target, mesh, guess)
            ok = sol.status == 0
            path.append({"weight": target, "converged": ok, "saturation": steps})
            if ok:
                mesh, guess = sol.x, sol.y
                last_weight = target
                targets.pop()
                if not targets:
                    break
                continue
            if inserted == MAX_INSERTED:
                break
            inserted += 1
            if last_weight is None:
                targets.append(0.1 * target)
            elif last_weight > 0.0 and target > 0.0:
                targets.append(math.sqrt(last_weight * target))
            else:
                targets.append(0.5 * (last_weight + target))
        cases.append(
            {
                "weight": weight,
                "converged": ok,
                "solution": sol,
                "path": path,
                "solve_s": time.perf_counter() - started,
            }
        )
    return cases


def report(model, case):
    """Cost (Simpson on each mesh interval, midpoint from the interpolant, exact clip) and peak
    joint speed (201 uniform samples), as Tandem's test reports them."""
    sol, w = case["solution"], case["weight"]
    p = Tpbvp(model, w, None)
    a, b = sol.x[:-1], sol.x[1:]
    mid = 0.5 * (a + b)
    la, lm, lb = (p.running_cost(t, sol.sol(t)) for t in (a, mid, b))
    cost = float(np.sum((b - a) / 6.0 * (la + 4.0 * lm + lb)))
    ts = np.linspace(0.0, TF, PEAK_SAMPLES)
    ys = sol.sol(ts)
    na = model.na
    peak = float(np.max(np.abs(ys[na : na + 2])))
    end_error = float(np.max(np.abs(sol.y[: 2 * na, -1] - p.end)))
    return {
        "weight": w,
        "converged": bool(case["converged"]),
        "status": int(sol.status),
        "message": sol.message,
        "cost": cost,
        "peak_joint_speed": peak,
        "nodes": int(sol.x.size),
        "max_rms_residual": float(np.max(sol.rms_residuals)),
        "end_boundary_residual": end_error,
        "weights_solved": [s["weight"] for s in case["path"]],
        "path": case["path"],
        "solve_s": case["solve_s"],
    }


def check(tol=1e-10):
    """The model against the independent symbolic fixture, and f_x' lambda against central
    differences of the accelerations. Returns True when every value agrees."""
    data = json.loads(FIXTURE.read_text())
    ok = True

    def agree(name, got, want, scale=1.0):
        nonlocal ok
        err = float(np.max(np.abs(np.asarray(got, float) - np.asarray(want, float))))
        good = err <= tol * max(scale, 1.0)
        ok &= good
        print(f"  {name:<40} max abs diff {err:.2e} {'ok' if good else 'FAIL'}")

    b = data["base"]
    pos, vel, _ = base_state(np.array(b["t"]))
    print("base")
    agree("xf, yf, th0", pos, [b["xf"], b["yf"], b["th0"]])
    agree("th0dot", vel[2], b["th0dot"])
    for kind in ("rigid", "flexible"):
        model = Model(kind == "flexible")
        ref = data["models"][kind]
        print(f"{kind} (derived in {model.derivation_s:.2f} s)")
        agree("K_arm", model.k_arm, ref["K_arm"], 1558.0)
        na = model.na
        for st in ref["states"]:
            q, qd = np.array(st["q"]), np.array(st["qdot"])
            mass, h = model.full(q, qd)
            t = st["t"]
            agree(f"t = {t}: M", mass, st["M"], np.max(np.abs(st["M"])))
            agree(f"t = {t}: h", h, st["h"], np.max(np.abs(st["h"])))
            pos, vel, acc = base_state(np.array([t]))
            agree(
                f"t = {t}: base q, qdot, qddot",
                [pos[:, 0], vel[:, 0], acc[:, 0]],
                [q[:3], qd[:3], st["base_qddot"]],
            )
            qa, qda = q[3:, None], qd[3:, None]
            u = np.array(st["u"])[:, None]
            qdd = model.accelerations(np.array([t]), qa, qda, u)[:, 0]
            scale = np.max(np.abs(st["arm_qddot"]))
            agree(f"t = {t}: arm accelerations", qdd, st["arm_qddot"], scale)
            agree(f"t = {t}: end effector", model.end_effector(q), st["end_effector"])
        # f_x' lambda (and the whole right-hand side) against central differences.
        rng = np.random.default_rng(1)
        prob = Tpbvp(model, 1.0, None)
        for st in ref["states"]:
            t = np.array([st["t"]])
            x = np.concatenate([st["q"][3:], st["qdot"][3:]])
            lam = rng.normal(size=2 * na)
            u = np.array(st["u"])[:, None]

            def f(xv):
                acc = model.accelerations(t, xv[:na, None], xv[na:, None], u)[:, 0]
                return np.concatenate([xv[na:], acc])

            fx = np.empty((2 * na, 2 * na))
            for k in range(2 * na):
                d = np.zeros(2 * na)
                d[k] = 1e-6 * (1.0 + abs(x[k]))
                fx[:, k] = (f(x + d) - f(x - d)) / (2.0 * d[k])
            want = fx.T @ lam
            _, _, _, qdd, mu, (qb, qdb, ab) = prob.point(t, np.concatenate([x, lam])[:, None])
            # At the fixture's u (not the optimal one): rebuild qdd and mu there.
            qdd = model.accelerations(t, x[:na, None], x[na:, None], u)
            g = model._grad((1,), *qb, *x[:na, None], *qdb, *x[na:, None], *ab, *qdd, *mu.T)[:, 0]
            got = np.concatenate([-g[:na], lam[:na] - g[na:]])
            err = float(np.max(np.abs(got - want)))
            good = err <= 1e-6 * max(1.0, float(np.max(np.abs(want))))
            ok &= good
            verdict = "ok" if good else "FAIL"
            print(f"  t = {st['t']}: f_x' lambda vs central differences {err:.2e} {verdict}")
    print("check", "passed" if ok else "FAILED")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--rigid", action="store_true", help="the rigid arm (default)")
    g.add_argument("--flexible", action="store_true", help="one mode per link")
    ap.add_argument(
        "--weights", default=",".join(str(w) for w in WEIGHTS), help="comma-separated weights w"
    )
    ap.add_argument("--repeat", type=int, default=1, help="sweeps timed (median and min reported)")
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--check", action="store_true", help="check the model against the fixture")
    args = ap.parse_args()
    if args.check:
        sys.exit(0 if check() else 1)
    weights = [float(w) for w in args.weights.split(",")]
    model = Model(args.flexible)
    times, cpu, cases = [], [], None
    for _ in range(max(1, args.repeat)):
        started, started_cpu = time.perf_counter(), time.process_time()
        cases = sweep(model, weights)
        times.append(time.perf_counter() - started)
        cpu.append(time.process_time() - started_cpu)
    rows = [report(model, c) for c in cases]
    out = {
        "peer": "scipy.integrate.solve_bvp",
        "model": "flexible" if args.flexible else "rigid",
        "weights": weights,
        "tol": TOL,
        "max_nodes": MAX_NODES,
        "derivation_s": model.derivation_s,
        "sweep_s": times,
        "sweep_s_median": statistics.median(times),
        "sweep_s_min": min(times),
        "sweep_cpu_s": cpu,
        "sweep_cpu_s_median": statistics.median(cpu),
        "cases": rows,
        "all_converged": all(r["converged"] for r in rows),
        "versions": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "sympy": sp.__version__,
        },
    }
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(
        f"scipy solve_bvp, {out['model']} arm; "
        f"model derived and lambdified in {model.derivation_s:.2f} s"
    )
    for r in rows:
        print(
            f"w = {r['weight']:g}: cost {r['cost']:.4f}, "
            f"peak joint speed {r['peak_joint_speed']:.4f} rad/s, {r['nodes']} nodes, "
            f"status {r['status']} ({'converged' if r['converged'] else 'FAILED'}), "
            f"{len(r['weights_solved'])} weights solved, {r['solve_s']:.2f} s"
        )
    print(
        f"sweep wall time: median {out['sweep_s_median']:.3f} s, min {out['sweep_s_min']:.3f} s "
        f"over {len(times)} run(s); CPU time (process) median {out['sweep_cpu_s_median']:.3f} s"
    )


if __name__ == "__main__":
    main()
