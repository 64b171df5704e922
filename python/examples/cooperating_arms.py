"""Cooperating arms: Moon & Ahmad's two planar arms carrying one object (section 5.1), planned
as `tandem solve` plans the scenario file, with the load each arm carries.

Run from the repository root: python python/examples/cooperating_arms.py"""

import tandem

scenario = tandem.load_scenario("scenarios/moon_ahmad_5_1.toml")
result = scenario.plan()
print(f"{scenario.name} ({scenario.kind}): {result.duration * 1e3:.2f} ms with {result.method}")
print(f"certified: {result.certification['certified']}, check ok: {result.check['ok']}")
samples = result.sample(dt=0.005)
print(f"{len(samples.t)} samples of {samples.q.shape[1]} joints (both arms)")
assert abs(result.duration - 0.339) < 1e-3  # Moon & Ahmad, section 5.1: 339 ms
