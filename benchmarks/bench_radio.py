"""The radio's cost and what it does to a mission: wall counts by ray test, and one mission per radio.

    .venv/bin/python benchmarks/bench_radio.py [--world tworooms] [--robots 2] [--max-time 120]
        [--threshold-dbm -40]

Prints the time of a wall count (lines between random points of the world, one ``rayTestBatch`` a
round), of :meth:`labsim.radio.Radio.link` with a cold and a warm cell cache, and one ray-cast
mission with each radio: ``ideal``, ``indoor``, and ``indoor`` with the given receiver threshold
(a shorter reach, to see links cut): wall time, H/H0, delivery ratio and bytes per robot per minute
in range / out of range / forwarded.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from labsim.mission.config import MissionConfig  # noqa: E402
from labsim.mission.runner import MissionRunner  # noqa: E402
from labsim.radio import PRESETS, ChannelConfig, Radio, WallCounter  # noqa: E402
from labsim.sim import Simulation  # noqa: E402
from labsim.world import load_world  # noqa: E402


def ray_costs(world: str) -> None:
    spec = load_world(world)
    rng = np.random.default_rng(0)
    with Simulation(spec, n_robots=2) as sim:
        z = sim.robots[0].height
        ends = np.column_stack([rng.uniform(spec.bounds[0, :2], spec.bounds[1, :2], (400, 2)), np.full(400, z)])
        counter = WallCounter(sim.client, ignore=[r.body_id for r in sim.robots])
        t0 = time.perf_counter()
        walls = counter.count(ends[:200], ends[200:])
        per_line = (time.perf_counter() - t0) / 200 * 1e6
        print(f"wall count: {per_line:.0f} us a line (200 lines, {walls.mean():.2f} walls on average, "
              f"at most {walls.max()})")
        radio = Radio(sim, PRESETS["indoor"])
        a, b = sim.robots
        times = []
        for k in range(200):
            a.set_base_pose(*ends[k, :2], 0.0)
            b.set_base_pose(*ends[200 + k, :2], 0.0)
            t0 = time.perf_counter()
            radio.link(0, [1], a.trajectory.end_time)
            times.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            radio.link(1, [0], a.trajectory.end_time)                # the same pair of cells: cached
            times.append(time.perf_counter() - t0)
        cold, warm = np.median(times[0::2]) * 1e6, np.median(times[1::2]) * 1e6
        print(f"Radio.link: {cold:.0f} us with a new pair of cells, {warm:.0f} us from the cache (medians)")


def missions(world: str, robots: int, max_time: float, threshold: float) -> None:
    print(f"{'radio':>22} {'wall s':>7} {'H/H0':>6} {'delivery':>8} {'in range':>9} {'out':>8} {'fwd':>8}"
          f" {'overflow':>8}  (bytes per robot per minute)")
    for name, channel in (("ideal", ChannelConfig()), ("indoor", ChannelConfig(preset="indoor")),
                          (f"indoor {threshold:g} dBm", ChannelConfig(preset="indoor", threshold_dbm=threshold))):
        cfg = MissionConfig(world=world, robots=robots, sensor="raycast", max_time_s=max_time, channel=channel)
        t0 = time.perf_counter()
        s = MissionRunner(cfg).run().summary
        wall, radio = time.perf_counter() - t0, s["radio"]
        rate = radio["bytes_per_robot_per_min"]
        print(f"{name:>22} {wall:7.1f} {s['final_entropy_fraction']:6.3f} {radio['delivery_ratio']:8.3f} "
              f"{rate['in_range']:9.0f} {rate['out_of_range']:8.0f} {rate['forwarded']:8.0f} {radio['overflow']:8d}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="tworooms")
    ap.add_argument("--robots", type=int, default=2)
    ap.add_argument("--max-time", type=float, default=120.0)
    ap.add_argument("--threshold-dbm", type=float, default=-40.0)
    args = ap.parse_args()
    ray_costs(args.world)
    missions(args.world, args.robots, args.max_time, args.threshold_dbm)


if __name__ == "__main__":
    main()
