"""Speed of labsim's world loading, ground truth, platform motion, sonar and localization.

Run: ``python benchmarks/bench_platform.py [world]`` (default ``lab``); prints one line per figure.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from labsim.localization import LocalizationServer  # noqa: E402
from labsim.sim import Simulation  # noqa: E402
from labsim.world import load_world  # noqa: E402


def timed(fn, repeat: int = 1) -> float:
    """Mean wall time of ``fn()`` in milliseconds."""
    start = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - start) / repeat * 1e3


def main(world: str = "lab") -> None:
    print(f"world {world}")
    print(f"load_world              {timed(lambda: load_world(world), 5):8.1f} ms")
    spec = load_world(world)
    for eps in (0.1, 0.05):
        print(f"ground_truth({eps:<4})      {timed(lambda: spec.ground_truth(eps), 3):8.1f} ms")
    print(f"Simulation(2 robots)    {timed(lambda: Simulation(spec, n_robots=2).close(), 3):8.1f} ms")
    rng = np.random.default_rng(0)
    with Simulation(spec, n_robots=2) as sim:
        robot = sim.robots[0]
        print(f"sonar (16 beams)        {timed(lambda: robot.sonar(rng), 500):8.3f} ms")
        targets = rng.uniform(spec.bounds[0, :2], spec.bounds[1, :2], (300, 2))
        gazes = rng.uniform(-math.pi, math.pi, 300)
        results = []
        start = time.perf_counter()
        for (x, y), g in zip(targets, gazes):
            results.append(robot.move_to(x, y, g))
        ms = (time.perf_counter() - start) / len(targets) * 1e3
        reached = np.mean([r.reached for r in results])
        sim_time = sum(r.time_s for r in results)
        print(f"move_to                 {ms:8.3f} ms  ({reached:.0%} reached, {sim_time:.0f} s simulated)")
        loc = LocalizationServer(sim, mode="ceiling")
        print(f"ceiling image           {loc.camera.width} x {loc.camera.height} px")

        def fresh_fix():
            x, y, yaw = robot.base_pose()
            robot.set_base_pose(x, y, yaw + 1e-3)          # invalidate the image cache
            loc.detect()

        print(f"ceiling detect (render) {timed(fresh_fix, 10):8.1f} ms")


if __name__ == "__main__":
    main(*sys.argv[1:])
