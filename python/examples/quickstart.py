"""Quick start: a Franka Panda through four configurations under its URDF velocity and torque
limits and Franka's acceleration limits; the plan, its check and its samples.

Run from the repository root: python python/examples/quickstart.py"""

import tandem

panda = tandem.Robot.from_urdf("robots/panda.urdf")
path = tandem.SplinePath(
    [
        [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8],
        [0.9, -0.2, 0.3, -1.6, -0.4, 1.9, 1.2],
        [1.4, 0.4, 0.2, -1.2, 0.3, 2.4, 0.4],
        [0.4, 0.1, -0.4, -2.0, 0.6, 1.8, -0.3],
    ]
)
result = tandem.plan(
    panda,
    path,
    velocity="model",
    acceleration=[15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
    torque="model",
)
samples = result.sample(dt=0.001)
print(f"{result.duration:.4f} s, {len(samples.t)} samples, certified: {result.certification['certified']}")
print(f"every limit holds, between the gridpoints too: {result.check['ok']}")
assert result.solved and result.check["ok"]
assert abs(result.duration - 1.501) < 5e-5
