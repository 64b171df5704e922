"""A robot with a positioning table (Jouaneh, Dornfeld & Tomizuka): the best split of a line
between the robot and the table, searched by dynamic programming, and the time of each split.

Run from the repository root: python python/examples/robot_and_table.py"""

import tandem

scenario = tandem.load_scenario("scenarios/jouaneh_line_constant.toml")
result = scenario.plan()
best = result.extra["best"]
print(f"{scenario.name}: best split a = {best['a']}, b = {best['b']}: {result.duration:.4f} s")
alone = result.extra["robot_alone"]
if alone:
    print(f"the robot alone: {alone['duration']:.4f} s")
print(f"{len(result.extra['splits'])} splits searched; certified: {result.certification['certified']}")
assert result.solved and result.check["ok"]
