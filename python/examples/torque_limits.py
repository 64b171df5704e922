"""Torque limits: the UR5 benchmark problem (joint velocity and torque limits, no acceleration
limit) planned by the three planners, and how the torque limits bind.

Run from the repository root: python python/examples/torque_limits.py"""

import json

import numpy as np

import tandem

spec = json.load(open("bench/problems/c_ur5_vt.json"))
ur5 = tandem.Robot.from_urdf("robots/ur5.urdf")
path = tandem.SplinePath(spec["waypoints"], spec["path"]["ss_waypoints"])
limits = spec["constraints"]
velocity = (limits["joint_velocity"]["lower"], limits["joint_velocity"]["upper"])
torque = (limits["joint_torque"]["lower"], limits["joint_torque"]["upper"])
durations = {}
for method in ("ra", "ni", "dp"):
    r = tandem.plan(ur5, path, velocity=velocity, torque=torque, method=method, gridpoints=500)
    durations[method] = r.duration
    tau = r.sample(dt=0.002).tau
    use = np.max(np.abs(tau) / np.asarray(limits["joint_torque"]["upper"]), axis=0)
    print(f"{method}: {r.duration:.4f} s; largest torque per joint / limit: {np.round(use, 3)}")
spread = (max(durations.values()) - min(durations.values())) / min(durations.values())
print(f"the planners agree within {spread:.2%}")
assert spread < 5e-3
