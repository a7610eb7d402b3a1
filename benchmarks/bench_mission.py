"""Wall time of the default missions (targets: stereo <= 60 s, ray-cast <= 15 s).

    .venv/bin/python benchmarks/bench_mission.py [--robots 2] [--world lab] [--seed 0]
"""
from __future__ import annotations

import argparse
import time

from labsim.mission.config import MissionConfig
from labsim.mission.runner import MissionRunner

TARGETS = {"stereo": 60.0, "raycast": 15.0}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", type=int, default=2)
    ap.add_argument("--world", default="lab")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"{'sensor':8} {'wall s':>7} {'target':>7} {'sim s':>7} {'cycles':>6} {'ms/cycle':>8} {'H/H0':>6}  stop")
    for sensor, target in TARGETS.items():
        cfg = MissionConfig(world=args.world, robots=args.robots, sensor=sensor, seed=args.seed)
        t0 = time.perf_counter()
        s = MissionRunner(cfg).run().summary
        wall = time.perf_counter() - t0
        cycles = sum(s["viewpoints"].values())
        print(f"{sensor:8} {wall:7.1f} {target:7.0f} {s['mission_time_s']:7.0f} {cycles:6d} "
              f"{1000 * wall / max(cycles, 1):8.1f} {s['final_entropy_fraction']:6.3f}  {s['stop_reason']}"
              f"  {'met' if wall <= target else 'MISSED'}")


if __name__ == "__main__":
    main()
