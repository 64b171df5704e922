#!/usr/bin/env python3
"""Regenerates Tandem's reference fixtures (this folder) with the tools that made them.

    python generate.py                 # write every file into this folder
    python generate.py --out DIR       # write them into DIR instead (same layout)
    python generate.py --check         # regenerate into a temporary folder and compare with
                                       # the files in this folder (or in --out DIR); exit 1
                                       # on any difference

Steps, each reading only what the steps before it wrote into the output folder:

1. robots/: the dynamics-only URDFs, cleaned up from example-robot-data 6.0.0 (the PyPI wheel,
   its files under the cmeel prefix share/example-robot-data/robots/), and limits.json with the
   checks made on them (Pinocchio loads them, joint order, masses, inertias, mass matrix).
2. dynamics/<robot>.json: Pinocchio's rnea, crba, nonLinearEffects, gravity, the last link's
   placement and its world-aligned Jacobian at seeded random states.
3. topp/problems/<name>.json: seeded waypoints inside the position limits, scipy's not-a-knot
   cubic spline through them, the limits of each problem (the table PROBLEMS below).
4. topp/toppra/<name>_<N>.json: toppra's solution of every problem on a uniform grid of N
   stages (seidel solver wrapper), with the controllable sets and the largest use of every limit
   recomputed with Pinocchio along the solution.

The versions are pinned in requirements.txt beside this script; the script refuses to run with
other versions of the tools whose numbers it stores. --check compares texts, integers and
booleans exactly and numbers to a tolerance (TOLERANCE below), and prints the largest
difference of every file.
"""

import argparse
import hashlib
import importlib.metadata
import json
import logging
import math
import os
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))

# The versions the committed files were made with. Another version may change numbers in the
# last digits (or more), so the script stops rather than write files that claim these versions.
VERSIONS = {
    "pin": "4.1.0",
    "toppra": "0.6.10",
    "numpy": "2.4.6",
    "scipy": "1.17.1",
    "example-robot-data": "6.0.0",
}

GRAVITY = (0.0, 0.0, -9.81)

# ------------------------------------------------------------------------------------ robots

EXAMPLE_ROBOT_DATA = "example-robot-data"
ERD_ROBOTS = "cmeel.prefix/share/example-robot-data/robots"
ERD_PACKAGE_TEXT = (
    "example-robot-data 6.0.0 (PyPI wheel, cmeel prefix share/example-robot-data/robots/)"
)

# Elements dropped everywhere in the tree (top-level <material> is handled separately: a
# <material> inside a <visual> goes with its <visual>).
REMOVED_ELEMENTS = [
    "collision",
    "dynamics",
    "gazebo",
    "ros2_control",
    "safety_controller",
    "transmission",
    "visual",
]
REMOVED_ELEMENTS_TEXT = sorted(REMOVED_ELEMENTS + ["material (top level)"])

ROBOTS = {
    "panda": {
        "source": "panda_description/urdf/panda.urdf",
        "joints_made_fixed": ["panda_finger_joint1", "panda_finger_joint2"],
        "note": "",
        # Franka's joint-space limits table (ddq_max).
        "acceleration": [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
        "acceleration_source": (
            "Franka Control Interface docs, Panda joint-space limits table (ddq_max), rad/s^2"
        ),
    },
    "ur5": {
        "source": "ur_description/urdf/ur5_robot.urdf",
        "joints_made_fixed": [],
        "note": "",
        "acceleration": [10.0] * 6,
        "acceleration_source": (
            "not published by UR for UR5 (CB3); chosen value 10 rad/s^2 for all joints"
        ),
    },
}

LIMITS_UNITS = "rad, rad/s, N m, rad/s^2 (all joints revolute)"
MASS_MATRIX_SEED = 0
MASS_MATRIX_SAMPLES = 200

# ---------------------------------------------------------------------------------- dynamics

DYNAMICS_SEED = 0
DYNAMICS_STATES = 12
DYNAMICS_SCRIPT_TEXT = "make_dynamics.py (see README: How the files were generated)"
DYNAMICS_RULE = (
    "rng = numpy.random.default_rng(seed); per state in order: q = rng.uniform(lo, hi), "
    "v = rng.uniform(-2, 2, dof), a = rng.uniform(-2, 2, dof); lo = max(lower, -pi), "
    "hi = min(upper, pi) (limits from robots/limits.json)"
)


def dynamics_conventions(frame_name):
    return {
        "units": "SI: rad, rad/s, rad/s^2, N m, kg m^2, m",
        "base": "fixed base: the URDF's root link is the world frame (Pinocchio 'universe'); "
        "no floating joint",
        "gravity": "gravity vector (0, 0, -9.81) m/s^2 expressed in the world (root link) frame",
        "joint_order": "q, v, a, tau and the rows/columns of M and the columns of J follow "
        "'joint_names' (= robots/limits.json order = Pinocchio's joint order = the URDF's "
        "movable-joint order)",
        "dynamics": "tau = M(q) a + C(q, v) v + g(q); no friction, damping, armature or rotor "
        "inertia; fixed joints are merged (their links' inertia is added to the parent body)",
        "tau": "pinocchio.rnea(model, data, q, v, a)",
        "M": "pinocchio.crba(model, data, q) with the upper triangle mirrored: full symmetric "
        "dof x dof, M[i][j] = row i, col j",
        "nle": "pinocchio.nonLinearEffects(model, data, q, v) = C(q, v) v + g(q)",
        "g": "pinocchio.computeGeneralizedGravity(model, data, q) = generalized gravity torque "
        "(the tau needed to hold q static), i.e. rnea(q, 0, 0)",
        "frame": "'frame_name' is the child link of the last movable joint (Pinocchio BODY "
        "frame of that link). A URDF link frame coincides with the frame of the joint whose "
        "child it is (joint origin applied, then the joint rotation about its axis). "
        "Here: '%s'" % frame_name,
        "frame_position": "origin of that frame in world coordinates, [x, y, z] m",
        "frame_rotation": "3x3 rotation R (row-major, R[i][j] = row i, col j) mapping frame "
        "coordinates to world coordinates: p_world = R p_frame + frame_position",
        "jacobian": "6 x dof, pinocchio.computeFrameJacobian(..., LOCAL_WORLD_ALIGNED): rows "
        "0-2 = linear velocity of the frame origin, rows 3-5 = angular velocity, both expressed "
        "in world axes; [vx, vy, vz, wx, wy, wz] = J v; J[r][c] = row r, col c",
    }


# ---------------------------------------------------------------------------------- problems

# One row per benchmark problem. waypoints: `count` rows drawn by WAYPOINT_RULE_TEXT with
# `seed` and amplitude `amplitude`; torque_scale: torque limits = URDF effort x scale (None:
# no torque limit); acceleration: whether the robot's acceleration limits apply.
PROBLEMS = [
    {
        "name": "a_panda_va",
        "description": "7-DOF Panda, joint velocity + acceleration limits",
        "robot": "panda",
        "seed": 1,
        "count": 7,
        "amplitude": 0.3,
        "acceleration": True,
        "torque_scale": None,
    },
    {
        "name": "b2_panda_vat_tight",
        "description": "as b, but torque limits = 0.7 x URDF effort so that torque binds "
        "(at 1.0 x it never does)",
        "robot": "panda",
        "seed": 1,
        "count": 7,
        "amplitude": 0.3,
        "acceleration": True,
        "torque_scale": 0.7,
    },
    {
        "name": "c_ur5_vt",
        "description": "6-DOF UR5, joint velocity + torque limits (RNEA); no acceleration "
        "limit, so torque must bind",
        "robot": "ur5",
        "seed": 2,
        "count": 7,
        "amplitude": 0.3,
        "acceleration": False,
        "torque_scale": 1.0,
    },
]

WAYPOINT_RULE_TEXT = (
    "numpy.random.default_rng(seed).uniform(-1,1,(m,dof)); q = mid + u*{amp}*(hi-lo), "
    "lo/hi = URDF limits clipped to [-pi, pi]"
)
MARGIN_SAMPLES = 10001
N_VALUES = [100, 1000]
TORQUE_DYNAMICS_TEXT = (
    "RNEA tau = M(q)qdd + C(q,qd)qd + g(q); gravity (0,0,-9.81) in the base frame; "
    "no friction, damping or armature"
)
PATH_IMPLEMENTATION_TEXT = "toppra.SplineInterpolator -> scipy.interpolate.CubicSpline"
COEFFICIENTS_LAYOUT_TEXT = "c[k][i][j]: power (3-k) of (s - breakpoints[i]) on segment i, joint j"
GRID_DEFINITION_TEXT = "N stages, N+1 gridpoints s_i = i/N on the domain"
DURATION_FORMULA_TEXT = (
    "T = sum_i 2*(s_{i+1}-s_i)/(sd_i+sd_{i+1}) (as toppra ParametrizeSpline and Drake)"
)

# ------------------------------------------------------------------------------------ toppra

TOPPRA_CALL_TEXT = (
    "toppra.algorithm.TOPPRA(constraints, path, gridpoints, solver_wrapper='seidel', "
    "parametrizer='ParametrizeSpline').compute_parameterization(sd_start, sd_end, "
    "return_data=True)"
)

# ------------------------------------------------------------------------------------- check

# Numbers compare as |got - want| <= TOLERANCE[kind] * max(|got|, |want|, 1): relative for
# magnitudes above 1, absolute below. Same versions on the same kind of machine reproduce the
# files exactly; the tolerance allows for BLAS/LAPACK kernels that differ between processors
# (eigenvalues, matrix products) and nothing more.
TOLERANCE = {
    "robots": 1e-12,
    "dynamics": 1e-12,
    "problems": 1e-12,
    "toppra": 1e-12,
}


# ----------------------------------------------------------------------------------- helpers


def fail(msg):
    sys.exit("generate.py: " + msg)


def check_versions(need_erd):
    bad = []
    for pkg, want in VERSIONS.items():
        if pkg == EXAMPLE_ROBOT_DATA and not need_erd:
            continue
        try:
            got = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            got = None
        if got != want:
            bad.append("%s %s (need %s)" % (pkg, got or "not installed", want))
    if bad:
        fail(
            "wrong tool versions: %s. Install them with `pip install -r requirements.txt` "
            "(beside this script) in a fresh virtual environment." % "; ".join(bad)
        )


def sha256_file(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def plain(x):
    """numpy scalars and arrays -> Python floats, ints and nested lists (NaN -> None)."""
    import numpy as np

    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return None if math.isnan(x) or math.isinf(x) else x
    return x


def write_json(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(json.dumps(plain(obj), indent=1, allow_nan=False))
        f.write("\n")


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def clipped_limits(lower, upper):
    import numpy as np

    return np.maximum(np.asarray(lower, float), -np.pi), np.minimum(np.asarray(upper, float), np.pi)


def full_mass_matrix(model, data, q):
    """crba's upper triangle mirrored into a full symmetric matrix."""
    import numpy as np
    import pinocchio

    m = pinocchio.crba(model, data, q).copy()
    return np.triu(m) + np.triu(m, 1).T


# ------------------------------------------------------------------------------ step: robots


def example_robot_data_dir():
    """The robots folder of the installed example-robot-data wheel."""
    try:
        dist = importlib.metadata.distribution(EXAMPLE_ROBOT_DATA)
    except importlib.metadata.PackageNotFoundError:
        fail(
            "example-robot-data is not installed: `pip install -r requirements.txt` "
            "installs it (example-robot-data==6.0.0)"
        )
    path = str(dist.locate_file(ERD_ROBOTS))
    if not os.path.isdir(path):
        fail("example-robot-data is installed but has no folder %s" % ERD_ROBOTS)
    return path


def clean_urdf(src, dst, joints_made_fixed):
    """Writes the dynamics-only URDF; returns the continuous joints it made revolute."""
    tree = ET.parse(src)  # drops XML comments and unused namespace declarations
    root = tree.getroot()

    def strip(el):
        for child in list(el):
            if child.tag in REMOVED_ELEMENTS:
                el.remove(child)
            else:
                strip(child)

    strip(root)
    for child in [c for c in root if c.tag == "material"]:
        root.remove(child)
    names = [j.get("name") for j in root.findall("joint")]
    for name in joints_made_fixed:
        if name not in names:
            fail("%s: no joint %r to make fixed (joints: %s)" % (src, name, ", ".join(names)))
    made_revolute = []
    for joint in root.findall("joint"):
        if joint.get("name") in joints_made_fixed:
            joint.set("type", "fixed")
            for tag in ("mimic", "limit", "axis"):
                for child in joint.findall(tag):
                    joint.remove(child)
        if joint.get("type") == "fixed":
            for child in joint.findall("mimic"):
                joint.remove(child)
        if joint.get("type") == "continuous":
            limit = joint.find("limit")
            if limit is None or limit.get("lower") is None or limit.get("upper") is None:
                fail("%s: continuous joint %r has no <limit lower/upper>" % (src, joint.get("name")))
            joint.set("type", "revolute")
            made_revolute.append(joint.get("name"))
    ET.indent(tree, space="  ")
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    tree.write(dst, encoding="utf-8", xml_declaration=True)
    return made_revolute


def urdf_joint_limits(path):
    """Movable joints in file order with their <limit> values."""
    root = ET.parse(path).getroot()
    out = []
    for joint in root.findall("joint"):
        if joint.get("type") == "fixed":
            continue
        if joint.get("type") != "revolute":
            fail("%s: joint %r is %s; only revolute joints are supported" % (path, joint.get("name"), joint.get("type")))
        limit = joint.find("limit")
        values = {}
        for key in ("lower", "upper", "velocity", "effort"):
            text = None if limit is None else limit.get(key)
            if text is None:
                fail("%s: joint %r has no <limit %s>" % (path, joint.get("name"), key))
            values[key] = float(text)
        out.append((joint.get("name"), values))
    return out


def robot_checks(urdf, joint_names, lower, upper, velocity, effort):
    import numpy as np
    import pinocchio

    model = pinocchio.buildModelFromUrdf(urdf)
    data = model.createData()
    bodies = range(1, model.njoints)
    min_eig = math.inf
    for i in bodies:
        inertia = np.asarray(model.inertias[i].inertia)
        eig = np.linalg.eigvalsh(inertia)  # principal moments, ascending
        if not (eig[0] > 0 and eig[0] + eig[1] >= eig[2] * (1 - 1e-12)):
            fail("%s: principal moments %s of body %d are not physical" % (urdf, list(eig), i))
        min_eig = min(min_eig, float(eig[0]))
    lo, hi = clipped_limits(lower, upper)
    rng = np.random.default_rng(MASS_MATRIX_SEED)
    eig_lo, eig_hi = math.inf, -math.inf
    for _ in range(MASS_MATRIX_SAMPLES):
        q = rng.uniform(lo, hi)
        eig = np.linalg.eigvalsh(full_mass_matrix(model, data, q))
        eig_lo, eig_hi = min(eig_lo, float(eig.min())), max(eig_hi, float(eig.max()))
    if not eig_lo > 0:
        fail("%s: mass matrix not positive definite (smallest eigenvalue %g)" % (urdf, eig_lo))
    limits_positive = all(x > 0 for x in velocity) and all(x > 0 for x in effort)
    if not limits_positive:
        fail("%s: an effort or velocity limit is not positive" % urdf)
    return {
        "pinocchio_loads": True,
        "nq": model.nq,
        "nv": model.nv,
        "joint_order_matches_pinocchio": list(model.names)[1:] == list(joint_names),
        "moving_mass_kg": sum(model.inertias[i].mass for i in bodies),
        "link_inertia_min_eigenvalue_kg_m2": min_eig,
        "mass_matrix_eigenvalue_range_%d_random_q" % MASS_MATRIX_SAMPLES: [eig_lo, eig_hi],
        "effort_and_velocity_limits_positive": limits_positive,
    }


def make_robots(out):
    src_dir = example_robot_data_dir()
    limits = {}
    for robot, spec in ROBOTS.items():
        src = os.path.join(src_dir, spec["source"])
        dst = os.path.join(out, "robots", robot + ".urdf")
        made_revolute = clean_urdf(src, dst, spec["joints_made_fixed"])
        joints = urdf_joint_limits(dst)
        names = [n for n, _ in joints]
        col = {k: [v[k] for _, v in joints] for k in ("lower", "upper", "velocity", "effort")}
        if len(spec["acceleration"]) != len(names):
            fail("ROBOTS[%r]: %d acceleration limits for %d joints" % (robot, len(spec["acceleration"]), len(names)))
        limits[robot] = {
            "urdf": robot + ".urdf",
            "urdf_note": "path relative to this limits.json",
            "source": spec["source"],
            "source_package": ERD_PACKAGE_TEXT,
            "source_sha256": sha256_file(src),
            "urdf_sha256": sha256_file(dst),
            "modifications": {
                "removed_elements": REMOVED_ELEMENTS_TEXT,
                "joints_made_fixed": spec["joints_made_fixed"],
                "mimic_removed_from_fixed_joints": True,
                "continuous_joints_made_revolute": made_revolute,
            },
            "note": spec["note"],
            "dof": len(names),
            "joint_names": names,
            "lower": col["lower"],
            "upper": col["upper"],
            "velocity": col["velocity"],
            "effort": col["effort"],
            "acceleration": spec["acceleration"],
            "acceleration_source": spec["acceleration_source"],
            "units": LIMITS_UNITS,
            "checks": robot_checks(dst, names, col["lower"], col["upper"], col["velocity"], col["effort"]),
        }
    write_json(os.path.join(out, "robots", "limits.json"), limits)


# ---------------------------------------------------------------------------- step: dynamics


def last_link(urdf, joint_names):
    """(child link, name) of the last movable joint."""
    root = ET.parse(urdf).getroot()
    for joint in root.findall("joint"):
        if joint.get("name") == joint_names[-1]:
            return joint.find("child").get("link"), joint_names[-1]
    fail("%s: no joint %r" % (urdf, joint_names[-1]))


def make_dynamics(out):
    import numpy as np
    import pinocchio

    limits = read_json(os.path.join(out, "robots", "limits.json"))
    for robot, lim in limits.items():
        urdf = os.path.join(out, "robots", lim["urdf"])
        model = pinocchio.buildModelFromUrdf(urdf)
        data = model.createData()
        model.gravity.linear = np.array(GRAVITY)
        dof = model.nv
        if list(model.names)[1:] != lim["joint_names"]:
            fail("%s: Pinocchio's joint order %s differs from limits.json" % (urdf, list(model.names)[1:]))
        frame_name, joint_name = last_link(urdf, lim["joint_names"])
        frame = model.getFrameId(frame_name, pinocchio.BODY)
        lo, hi = clipped_limits(lim["lower"], lim["upper"])
        rng = np.random.default_rng(DYNAMICS_SEED)
        states = []
        for _ in range(DYNAMICS_STATES):
            q = rng.uniform(lo, hi)
            v = rng.uniform(-2, 2, dof)
            a = rng.uniform(-2, 2, dof)
            tau = pinocchio.rnea(model, data, q, v, a).copy()
            m = full_mass_matrix(model, data, q)
            nle = pinocchio.nonLinearEffects(model, data, q, v).copy()
            g = pinocchio.computeGeneralizedGravity(model, data, q).copy()
            pinocchio.forwardKinematics(model, data, q)
            pinocchio.updateFramePlacements(model, data)
            placement = data.oMf[frame]
            position = placement.translation.copy()
            rotation = placement.rotation.copy()
            jac = pinocchio.computeFrameJacobian(
                model, data, q, frame, pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED
            ).copy()
            self_check_dynamics(model, data, frame, q, v, a, tau, m, nle, g, position, rotation, jac, robot)
            states.append(
                {
                    "q": q,
                    "v": v,
                    "a": a,
                    "tau": tau,
                    "M": m,
                    "nle": nle,
                    "g": g,
                    "frame_position": position,
                    "frame_rotation": rotation,
                    "jacobian": jac,
                }
            )
        write_json(
            os.path.join(out, "dynamics", robot + ".json"),
            {
                "robot": robot,
                "urdf": "../robots/" + lim["urdf"],
                "urdf_note": "relative to this file's directory",
                "urdf_sha256": sha256_file(urdf),
                "dof": dof,
                "joint_names": lim["joint_names"],
                "frame_name": frame_name,
                "frame_type": "BODY frame of the child link of the last movable joint '%s'" % joint_name,
                "conventions": dynamics_conventions(frame_name),
                "sampling": {
                    "seed": DYNAMICS_SEED,
                    "n_states": DYNAMICS_STATES,
                    "rule": DYNAMICS_RULE,
                    "lo": lo,
                    "hi": hi,
                },
                "generator": {
                    "script": DYNAMICS_SCRIPT_TEXT,
                    "pinocchio_version": pinocchio.__version__,
                    "pin_package_version": importlib.metadata.version("pin"),
                    "numpy_version": np.__version__,
                },
                "states": states,
            },
        )


def self_check_dynamics(model, data, frame, q, v, a, tau, m, nle, g, position, rotation, jac, robot):
    """The identities the stored fields must satisfy; stops on a violation."""
    import numpy as np
    import pinocchio

    def close(x, y, what, tol=1e-9):
        err = float(np.max(np.abs(np.asarray(x) - np.asarray(y))))
        if not err <= tol * max(1.0, float(np.max(np.abs(y)))):
            fail("%s: %s off by %g at q = %s" % (robot, what, err, list(q)))

    close(tau, m @ a + nle, "tau = M a + nle")
    close(g, pinocchio.rnea(model, data, q, np.zeros_like(v), np.zeros_like(a)), "g = rnea(q, 0, 0)")
    close(m, m.T, "M symmetric")
    # J v against a central difference of the frame placement along v.
    h = 1e-6

    def placement(qq):
        pinocchio.forwardKinematics(model, data, qq)
        pinocchio.updateFramePlacements(model, data)
        p = data.oMf[frame]
        return p.translation.copy(), p.rotation.copy()

    p_plus, r_plus = placement(pinocchio.integrate(model, q, v * h))
    p_minus, r_minus = placement(pinocchio.integrate(model, q, -v * h))
    twist = jac @ v
    close(twist[:3], (p_plus - p_minus) / (2 * h), "J v (linear) vs finite difference", 1e-6)
    omega = pinocchio.log3(r_plus @ r_minus.T) / (2 * h)
    close(twist[3:], omega, "J v (angular) vs finite difference", 1e-6)
    close(placement(q)[0], position, "frame position")
    close(rotation @ rotation.T, np.eye(3), "frame rotation orthonormal")


# ---------------------------------------------------------------------------- step: problems


def make_problems(out):
    import numpy as np
    import scipy.interpolate

    limits = read_json(os.path.join(out, "robots", "limits.json"))
    for p in PROBLEMS:
        lim = limits[p["robot"]]
        dof = lim["dof"]
        lower, upper = np.asarray(lim["lower"]), np.asarray(lim["upper"])
        lo, hi = clipped_limits(lower, upper)
        mid = (lo + hi) / 2
        u = np.random.default_rng(p["seed"]).uniform(-1, 1, (p["count"], dof))
        waypoints = mid + u * (p["amplitude"] * (hi - lo))
        ss = np.linspace(0, 1, p["count"])
        spline = scipy.interpolate.CubicSpline(ss, waypoints, bc_type="not-a-knot")
        samples = spline(np.linspace(0, 1, MARGIN_SAMPLES))
        margin = float(min(np.min(samples - lower), np.min(upper - samples)))
        if not margin > 0:
            fail("problem %s: the path leaves the position limits (margin %g rad)" % (p["name"], margin))
        velocity = np.asarray(lim["velocity"])
        constraints = {"joint_velocity": {"lower": -velocity, "upper": velocity}}
        if p["acceleration"]:
            acc = np.asarray(lim["acceleration"])
            constraints["joint_acceleration"] = {
                "lower": -acc,
                "upper": acc,
                "discretization": "interpolation",
                "source": lim["acceleration_source"],
            }
        if p["torque_scale"] is not None:
            scale = p["torque_scale"]
            torque = np.asarray(lim["effort"]) * scale
            constraints["joint_torque"] = {
                "lower": -torque,
                "upper": torque,
                "discretization": "collocation",
                "source": "URDF <limit effort>" + ("" if scale == 1.0 else " x %g" % scale),
                "dynamics": TORQUE_DYNAMICS_TEXT,
                "dry_friction_coef": np.zeros(dof),
            }
        write_json(
            os.path.join(out, "topp", "problems", p["name"] + ".json"),
            {
                "name": p["name"],
                "description": p["description"],
                "robot": p["robot"],
                "urdf": "../../robots/" + lim["urdf"],
                "dof": dof,
                "joint_names": lim["joint_names"],
                "waypoint_seed": p["seed"],
                "waypoint_sampling": WAYPOINT_RULE_TEXT.format(amp="%g" % p["amplitude"]),
                "waypoints": waypoints,
                "path": {
                    "type": "cubic_spline",
                    "implementation": PATH_IMPLEMENTATION_TEXT,
                    "bc_type": "not-a-knot",
                    "ss_waypoints": ss,
                    "domain": [0.0, 1.0],
                    "breakpoints": spline.x,
                    "coefficients": spline.c,
                    "coefficients_layout": COEFFICIENTS_LAYOUT_TEXT,
                },
                "path_min_margin_to_position_limits_rad": margin,
                "constraints": constraints,
                "grid": {
                    "N_values": N_VALUES,
                    "spacing": "uniform",
                    "definition": GRID_DEFINITION_TEXT,
                },
                "boundary": {"sd_start": 0.0, "sd_end": 0.0},
                "duration_formula": DURATION_FORMULA_TEXT,
            },
        )


# ------------------------------------------------------------------------------ step: toppra


class LogRecorder(logging.Handler):
    """Keeps every WARNING-or-higher record of the toppra loggers."""

    def __init__(self):
        super().__init__(level=logging.WARNING)
        self.records = []

    def emit(self, record):
        self.records.append({"logger": record.name, "message": record.getMessage()})


def toppra_model(problem, problem_dir):
    """toppra path and constraint objects, and the Pinocchio model when there are torque limits."""
    import numpy as np
    import pinocchio
    import toppra
    import toppra.constraint as tc

    path = toppra.SplineInterpolator(
        np.asarray(problem["path"]["ss_waypoints"], float), np.asarray(problem["waypoints"], float)
    )
    schemes = {
        "collocation": tc.DiscretizationType.Collocation,
        "interpolation": tc.DiscretizationType.Interpolation,
    }
    c = problem["constraints"]
    constraints = []
    v = c["joint_velocity"]
    constraints.append(tc.JointVelocityConstraint(np.array([v["lower"], v["upper"]], float).T))
    if "joint_acceleration" in c:
        a = c["joint_acceleration"]
        constraints.append(
            tc.JointAccelerationConstraint(
                np.array([a["lower"], a["upper"]], float).T,
                discretization_scheme=schemes[a["discretization"]],
            )
        )
    model = data = None
    if "joint_torque" in c:
        model = pinocchio.buildModelFromUrdf(os.path.join(problem_dir, problem["urdf"]))
        data = model.createData()
        model.gravity.linear = np.array(GRAVITY)
        t = c["joint_torque"]

        def inv_dyn(q, qd, qdd):
            return pinocchio.rnea(model, data, q, qd, qdd)

        constraints.append(
            tc.JointTorqueConstraint(
                inv_dyn,
                np.array([t["lower"], t["upper"]], float).T,
                np.asarray(t["dry_friction_coef"], float),
                discretization_scheme=schemes[t["discretization"]],
            )
        )
    return path, constraints, model, data


def duration(grid, sd):
    import numpy as np

    return float(np.sum(2.0 * np.diff(grid) / (sd[1:] + sd[:-1])))


def utilization(problem, path, model, data, grid, x, sd, sdd):
    """Largest use of every limit along toppra's solution, recomputed with Pinocchio."""
    import numpy as np
    import pinocchio

    c = problem["constraints"]
    n = len(grid) - 1
    qs, dqs, ddqs = path(grid), path(grid, 1), path(grid, 2)
    out = {}
    vel = np.asarray(c["joint_velocity"]["upper"], float)
    joint_speed = np.abs(dqs * sd[:, None]) / vel
    out["velocity"] = float(np.max(joint_speed[:n]))
    out["velocity_all_gridpoints"] = float(np.max(joint_speed))
    if "joint_acceleration" in c:
        acc = np.asarray(c["joint_acceleration"]["upper"], float)
        here = dqs[:n] * sdd[:, None] + ddqs[:n] * x[:n, None]
        ahead = dqs[1:] * sdd[:, None] + ddqs[1:] * x[1:, None]
        out["acceleration"] = float(np.max(np.abs(here) / acc))
        out["acceleration_at_next_gridpoint"] = float(np.max(np.abs(ahead) / acc))
    if "joint_torque" in c:
        tau_lim = np.asarray(c["joint_torque"]["upper"], float)
        worst = 0.0
        for i in range(n):
            qdd = dqs[i] * sdd[i] + ddqs[i] * x[i]
            tau = pinocchio.rnea(model, data, qs[i], dqs[i] * sd[i], qdd)
            worst = max(worst, float(np.max(np.abs(tau) / tau_lim)))
        out["torque"] = worst
    return out


def solve_toppra(problem, problem_dir, n):
    import numpy as np
    import toppra
    import toppra.algorithm as ta
    import toppra.parametrizer

    path, constraints, model, data = toppra_model(problem, problem_dir)
    a, b = problem["path"]["domain"]
    grid = np.linspace(a, b, n + 1)
    sd_start = float(problem["boundary"]["sd_start"])
    sd_end = float(problem["boundary"]["sd_end"])
    recorder = LogRecorder()
    toppra_logger = logging.getLogger("toppra")
    toppra_logger.addHandler(recorder)
    exception = None
    instance = None
    try:
        instance = ta.TOPPRA(
            constraints, path, grid, solver_wrapper="seidel", parametrizer="ParametrizeSpline"
        )
        sdd, sd, _, K = instance.compute_parameterization(sd_start, sd_end, return_data=True)
    except Exception as e:  # recorded in the file, never hidden
        exception = "%s: %s" % (type(e).__name__, e)
        sdd = sd = K = None
    finally:
        toppra_logger.removeHandler(recorder)
    if K is not None:
        K = np.array(K, float)
        bad = [i for i in range(len(K)) if np.isnan(K[i]).any()]
        if bad:
            K[: bad[-1] + 1] = np.nan  # rows below a failed stage were never computed
    code = instance.problem_data.return_code if instance is not None else None
    ok = exception is None and code == ta.ParameterizationReturnCode.Ok and sd is not None
    rec = {
        "problem": problem["name"],
        "problem_file": "../problems/%s.json" % problem["name"],
        "N": n,
        "tool": "toppra",
        "solver_wrapper": "seidel",
        "toppra_version": importlib.metadata.version("toppra"),
        "versions": {pkg: importlib.metadata.version(pkg) for pkg in ("toppra", "pin", "numpy", "scipy")},
        "call": TOPPRA_CALL_TEXT,
        "boundary": {"sd_start": sd_start, "sd_end": sd_end},
        "status": "ok" if ok else "failed",
        "return_code": code.name if code is not None else None,
        "return_code_text": code.value if code is not None else None,
        "exception": exception,
        "toppra_log": recorder.records,
    }
    if ok:
        sd = np.asarray(sd, float)
        x = sd**2
        sdd = np.asarray(sdd, float)
        traj = toppra.parametrizer.ParametrizeSpline(path, instance.problem_data.gridpoints, sd)
        rec["duration"] = duration(grid, sd)
        rec["duration_toppra_traj"] = float(traj.duration)
        rec["utilization_max"] = utilization(problem, path, model, data, grid, x, sd, sdd)
    else:
        rec["duration"] = None
        rec["duration_toppra_traj"] = None
        rec["utilization_max"] = None
    rec["gridpoints"] = grid
    rec["sd_sq"] = x if ok else None
    rec["sd"] = sd if ok else None
    rec["sdd"] = sdd if ok else None
    rec["K"] = K
    if not ok:
        rec.update(failure_fields(instance, grid, K, sd_start))
    return rec


def failure_fields(instance, grid, K, sd_start):
    import numpy as np

    out = {}
    failed_at = None
    if K is not None:
        K = np.asarray(K, float)
        for i in range(len(K) - 1, -1, -1):
            if np.isnan(K[i]).any():
                failed_at = i
                break
    out["K_failed_at_stage"] = failed_at
    X = None
    if instance is not None:
        try:
            X = np.asarray(instance.compute_feasible_sets(), float)
        except Exception:  # the failure fields stay as far as they could be computed
            X = None
    if X is not None:
        empty = [i for i in range(len(X)) if np.isnan(X[i]).any() or X[i, 0] > X[i, 1]]
        rows = [None if i in empty else X[i] for i in range(len(X))]
    else:
        empty, rows = [], None
    out["feasible_sets_X"] = rows
    out["feasible_set_empty_at_gridpoints"] = empty
    out["feasible_set_empty_at_s"] = [grid[i] for i in empty]
    if empty:
        reason = "no feasible path speed at s = %s: some limit cannot hold there at any speed" % (
            ", ".join("%.6g" % grid[i] for i in empty[:5]) + (" ..." if len(empty) > 5 else "")
        )
    elif failed_at is not None:
        reason = (
            "every gridpoint is feasible but the controllable set of stage %d is empty: the path "
            "cannot brake in time to reach the end speed" % failed_at
        )
    elif K is not None and not (K[0, 0] - 1e-5 <= sd_start**2 <= K[0, 1] + 1e-5):
        reason = "the start speed squared %g is outside the controllable set [%g, %g] at s = %g" % (
            sd_start**2, K[0, 0], K[0, 1], grid[0])
    else:
        reason = "toppra failed without an empty feasible or controllable set (see exception and toppra_log)"
    out["failure_reason"] = reason
    return out


def make_toppra(out):
    problem_dir = os.path.join(out, "topp", "problems")
    for p in PROBLEMS:
        problem = read_json(os.path.join(problem_dir, p["name"] + ".json"))
        for n in problem["grid"]["N_values"]:
            rec = solve_toppra(problem, problem_dir, n)
            write_json(os.path.join(out, "topp", "toppra", "%s_%d.json" % (p["name"], n)), rec)


# ------------------------------------------------------------------------------------- check

STEPS = [("robots", make_robots), ("dynamics", make_dynamics), ("problems", make_problems), ("toppra", make_toppra)]


def file_kind(rel):
    if rel.startswith("robots/"):
        return "robots"
    if rel.startswith("dynamics/"):
        return "dynamics"
    if rel.startswith("topp/problems/"):
        return "problems"
    return "toppra"


class Diff:
    """Differences between a regenerated file and the committed one."""

    def __init__(self, tol):
        self.tol = tol
        self.errors = []
        self.max_abs = 0.0
        self.max_rel = 0.0
        self.max_at = None
        self.numbers = 0
        self.bit_equal = 0

    def number(self, where, got, want):
        self.numbers += 1
        if got == want:
            self.bit_equal += 1
            return
        err = abs(got - want)
        scale = max(abs(got), abs(want), 1.0)
        rel = err / max(abs(got), abs(want))
        if err > self.max_abs:
            self.max_abs, self.max_at = err, where
        self.max_rel = max(self.max_rel, rel)
        if err > self.tol * scale:
            self.errors.append("%s: %r, committed %r (|diff| %.3g)" % (where, got, want, err))

    def walk(self, where, got, want):
        num = (int, float)
        if isinstance(got, bool) or isinstance(want, bool):
            if got is not want:
                self.errors.append("%s: %r, committed %r" % (where, got, want))
        elif isinstance(got, num) and isinstance(want, num):
            if type(got) is not type(want):  # 87 and 87.0 are different JSON texts
                self.errors.append("%s: %r, committed %r" % (where, got, want))
            elif isinstance(got, int):
                if got != want:
                    self.errors.append("%s: %r, committed %r" % (where, got, want))
            else:
                self.number(where, got, want)
        elif isinstance(got, dict) and isinstance(want, dict):
            if list(got) != list(want):
                missing = [k for k in want if k not in got]
                extra = [k for k in got if k not in want]
                if missing or extra:
                    self.errors.append("%s: keys missing %s, extra %s" % (where or "/", missing, extra))
                else:
                    self.errors.append("%s: keys in another order: %s" % (where or "/", list(got)))
            for k in want:
                if k in got:
                    self.walk("%s/%s" % (where, k), got[k], want[k])
        elif isinstance(got, list) and isinstance(want, list):
            if len(got) != len(want):
                self.errors.append("%s: %d entries, committed %d" % (where, len(got), len(want)))
            for i, (g, w) in enumerate(zip(got, want)):
                self.walk("%s[%d]" % (where, i), g, w)
        elif got != want or type(got) is not type(want):
            self.errors.append("%s: %r, committed %r" % (where, got, want))


def compare(generated, committed):
    """Prints one line per file and every difference; returns the number of failing files."""
    rels = set()
    for base in (generated, committed):
        for d, _, files in os.walk(base):
            for f in files:
                if f.endswith((".json", ".urdf")):
                    rels.add(os.path.relpath(os.path.join(d, f), base).replace(os.sep, "/"))
    failing = 0
    for rel in sorted(rels):
        g, c = os.path.join(generated, rel), os.path.join(committed, rel)
        if not os.path.exists(c):
            print("FAIL %s: regenerated but not committed" % rel)
            failing += 1
            continue
        if not os.path.exists(g):
            print("FAIL %s: committed but not regenerated" % rel)
            failing += 1
            continue
        with open(g, "rb") as f:
            gb = f.read()
        with open(c, "rb") as f:
            cb = f.read()
        same_bytes = gb == cb
        if rel.endswith(".urdf"):
            print("%s %s: %s" % ("ok  " if same_bytes else "FAIL", rel, "byte-identical" if same_bytes else "bytes differ"))
            failing += 0 if same_bytes else 1
            continue
        kind = file_kind(rel)
        diff = Diff(TOLERANCE[kind])
        diff.walk("", json.loads(gb), json.loads(cb))
        summary = "%d numbers, %d bit-identical, largest |diff| %.3g%s (rel %.3g), tolerance %g; %s" % (
            diff.numbers,
            diff.bit_equal,
            diff.max_abs,
            " at %s" % diff.max_at if diff.max_at else "",
            diff.max_rel,
            diff.tol,
            "byte-identical" if same_bytes else "bytes differ",
        )
        print("%s %s: %s" % ("FAIL" if diff.errors else "ok  ", rel, summary))
        for e in diff.errors:
            print("    " + e)
        failing += 1 if diff.errors else 0
    return failing


# -------------------------------------------------------------------------------------- main


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--out",
        default=HERE,
        help="output folder (default: this script's folder); with --check, the folder to compare with",
    )
    ap.add_argument(
        "--check",
        action="store_true",
        help="regenerate into a temporary folder and compare with --out; write nothing there",
    )
    args = ap.parse_args()
    check_versions(need_erd=True)
    logging.basicConfig(level=logging.ERROR)
    if args.check:
        tmp = tempfile.mkdtemp(prefix="tandem-fixtures-")
        try:
            for name, step in STEPS:
                print("regenerating %s ..." % name, flush=True)
                step(tmp)
            failing = compare(tmp, os.path.abspath(args.out))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        if failing:
            print("%d file(s) differ from the committed fixtures" % failing)
            sys.exit(1)
        print("every file reproduces the committed fixtures")
        return
    out = os.path.abspath(args.out)
    for name, step in STEPS:
        print("writing %s into %s ..." % (name, out), flush=True)
        step(out)


if __name__ == "__main__":
    main()
