"""Reference solutions of scipy.integrate.solve_bvp for Tandem's BVP solver tests.

Run from this folder: python3 generate.py  (writes one JSON file per problem).
"""
import json
import math

import numpy as np
import scipy
from scipy.integrate import solve_bvp

SAMPLES = 41


def run(name, fun, bc, x, y, p=None, S=None, tol=1e-3, max_nodes=1000, params=None, exact=None,
        layer=None):
    """Solves one problem and writes NAME.json with the inputs, scipy's outcome and samples."""
    res = solve_bvp(fun, bc, x, y, p=p, S=S, tol=tol, max_nodes=max_nodes)
    t = np.linspace(x[0], x[-1], SAMPLES)
    if layer is not None:
        # more samples inside a thin layer (lo, hi)
        t = np.union1d(t, np.linspace(layer[0], layer[1], 21))
    ys = res.sol(t)
    out = {
        "name": name,
        "scipy_version": scipy.__version__,
        "params": params or {},
        "tol": tol,
        "max_nodes": max_nodes,
        "initial_x": list(map(float, x)),
        # node-major: initial_y[i] is y at node i
        "initial_y": y.T.tolist(),
        "initial_p": [] if p is None else list(map(float, p)),
        "status": int(res.status),
        "nodes": int(res.x.shape[0]),
        "niter": int(res.niter),
        "max_rms_residual": float(np.max(res.rms_residuals)),
        "p": [] if res.p is None else list(map(float, res.p)),
        "t": t.tolist(),
        "y": ys.T.tolist(),
    }
    if exact is not None:
        err = np.max(np.abs(ys[0] - exact(t)))
        out["scipy_max_error_y0"] = float(err)
    with open(f"{name}.json", "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"{name}: status {res.status}, nodes {res.x.shape[0]}, niter {res.niter}, "
          f"p {out['p']}, max rms {out['max_rms_residual']:.2e}"
          + (f", max error {out['scipy_max_error_y0']:.2e}" if exact else ""))


def boundary_layer():
    # eps y'' + y' = 0, y(0) = 0, y(1) = 1: a layer of width eps at t = 0.
    eps = 0.01

    def fun(t, y):
        return np.vstack((y[1], -y[1] / eps))

    def bc(ya, yb):
        return np.array([ya[0], yb[0] - 1.0])

    def exact(t):
        return (1.0 - np.exp(-t / eps)) / (1.0 - math.exp(-1.0 / eps))

    x = np.linspace(0.0, 1.0, 11)
    y = np.vstack((x, np.ones_like(x)))
    run("boundary_layer", fun, bc, x, y, params={"eps": eps}, exact=exact, layer=(0.0, 0.05))


def bratu():
    # y'' + lambda e^y = 0, y(0) = y(1) = 0; two solutions for lambda = 1 (scipy's docs example).
    lam = 1.0

    def fun(t, y):
        return np.vstack((y[1], -lam * np.exp(y[0])))

    def bc(ya, yb):
        return np.array([ya[0], yb[0]])

    x = np.linspace(0.0, 1.0, 5)
    for name, guess in (("bratu_lower", 0.0), ("bratu_upper", 3.0)):
        y = np.zeros((2, x.size))
        y[0] = guess
        run(name, fun, bc, x, y, params={"lambda": lam})


def eigenvalue():
    # y'' + k^2 y = 0, y(0) = y(1) = 0, y'(0) = k: k = 2 pi with y = sin(2 pi t) from this guess
    # (scipy's docs example).
    def fun(t, y, p):
        return np.vstack((y[1], -p[0] ** 2 * y[0]))

    def bc(ya, yb, p):
        return np.array([ya[0], yb[0], ya[1] - p[0]])

    x = np.linspace(0.0, 1.0, 5)
    y = np.zeros((2, x.size))
    y[0, 1] = 1.0
    y[0, 3] = -1.0
    run("eigenvalue", fun, bc, x, y, p=np.array([6.0]),
        exact=lambda t: np.sin(2.0 * math.pi * t))


def emden():
    # Emden's equation y'' + (2/t) y' + y^5 = 0, y'(0) = 0, y(1) = sqrt(3/4), by the singular
    # term S = [[0, 0], [0, -2]]; y = (1 + t^2/3)^(-1/2).
    def fun(t, y):
        return np.vstack((y[1], -y[0] ** 5))

    def bc(ya, yb):
        return np.array([ya[1], yb[0] - (3.0 / 4.0) ** 0.5])

    x = np.linspace(0.0, 1.0, 10)
    y = np.vstack((np.ones_like(x), np.zeros_like(x)))
    S = np.array([[0.0, 0.0], [0.0, -2.0]])
    run("emden", fun, bc, x, y, S=S, exact=lambda t: (1.0 + t ** 2 / 3.0) ** -0.5)


def turning_point():
    # eps y'' + t y' = 0 on [-1, 1], y(-1) = -1, y(1) = 1: an interior layer of width
    # sqrt(eps) at t = 0; y = erf(t / sqrt(2 eps)) / erf(1 / sqrt(2 eps)).
    eps = 1e-4

    def fun(t, y):
        return np.vstack((y[1], -t * y[1] / eps))

    def bc(ya, yb):
        return np.array([ya[0] + 1.0, yb[0] - 1.0])

    from scipy.special import erf

    def exact(t):
        return erf(t / math.sqrt(2.0 * eps)) / erf(1.0 / math.sqrt(2.0 * eps))

    x = np.linspace(-1.0, 1.0, 11)
    y = np.vstack((x, np.ones_like(x)))
    run("turning_point", fun, bc, x, y, params={"eps": eps}, max_nodes=5000, exact=exact,
        layer=(-0.05, 0.05))


if __name__ == "__main__":
    boundary_layer()
    bratu()
    eigenvalue()
    emden()
    turning_point()
