"""Path planning over a robot's own map: one plan from scratch, as the survey controller makes it.

A plan is the traversability grid from the map (:class:`entromap.navigation.Traversability`),
the geodesic costs from the robot to every cell, as a selection needs them (scipy's Dijkstra,
:class:`entromap.navigation.PathField`), and the path to the goal traced back and shortened. The
planner merges voxel columns into cells of at most half the body's radius
(``entromap.navigation.traversability.cells_per_side``): 2 x 2 at 0.05 m, none at 0.1 m.
Two maps:

- a 20 x 20 m hall at ε = 0.05 m (400 x 400 cells): walls with doors and scattered boxes, observed
  by rays along x up to the first obstacle of each row (the rest unobserved, traversable);
- the lab after a 600 s ray-cast mission of two robots (41 x 44 cells at ε = 0.1 m).

Usage: ``.venv/bin/python benchmarks/bench_planning.py [--runs 15]``
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import time

import numpy as np

from entromap import VoxelMap
from entromap.body import RobotBody
from entromap.navigation import PathField, Traversability


def hall_map(eps: float = 0.05) -> VoxelMap:
    """20 x 20 x 0.7 m: two walls with doors and forty boxes, observed row by row up to the first solid."""
    m = VoxelMap(eps, 128, ((0, 0, 0), (20.0, 20.0, 0.7)))
    rng = np.random.default_rng(0)
    xs = np.arange(eps / 2, 20.0, eps)
    solid = np.zeros((len(xs), len(xs)), dtype=bool)
    for wall in (6.0, 13.0):                           # walls along y with 1 m doors every 5 m
        i = int(wall / eps)
        solid[i:i + 2, :] = True
        for door in (2.5, 7.5, 12.5, 17.5):
            solid[i:i + 2, int(door / eps):int((door + 1.0) / eps)] = False
    for _ in range(40):
        x, y = rng.uniform(1.0, 19.0, 2)
        w, d = rng.uniform(0.3, 1.0, 2)
        solid[int((x - w / 2) / eps):int((x + w / 2) / eps), int((y - d / 2) / eps):int((y + d / 2) / eps)] = True
    # Each row y, at three heights of the body's band: a ray along +x from the west wall that
    # ends on the first solid (or the east wall), observing the free cells before it.
    for j, y in enumerate(xs):
        hit = np.flatnonzero(solid[:, j])
        x_end = xs[hit[0]] if len(hit) else xs[-1]
        for z in (0.15, 0.3, 0.45):
            for _ in range(2):
                m.integrate(np.array([[x_end, y, z]]), [eps / 2, y, z])
    return m


def lab_map() -> VoxelMap:
    from labsim.mission.config import MissionConfig
    from labsim.mission.runner import MissionRunner
    cfg = MissionConfig(sensor="raycast", max_time_s=600.0, stop_entropy_fraction=0.05)
    return MissionRunner(cfg).run().robot_maps[0]


def plan_once(m: VoxelMap, start, goal) -> tuple[float, bool]:
    t0 = time.perf_counter()
    grid = Traversability(m, RobotBody(), 0.1, 0.1, position=start)
    path = PathField(grid, start).path_to(goal)
    return time.perf_counter() - t0, path is not None


def bench(name: str, m: VoxelMap, pairs, runs: int) -> None:
    grid = Traversability(m, RobotBody(), 0.1, 0.1)
    columns = int(np.prod(m.grid.shape[:2]))
    cells = f"{columns} voxel columns, planned on {int(np.prod(grid.shape))} cells of {grid.cell_m:g} m"
    plan_once(m, *pairs[0])                      # warm up
    times, found = [], 0
    for k in range(runs):
        dt, ok = plan_once(m, *pairs[k % len(pairs)])
        times.append(dt)
        found += ok
    print(f"{name} ({cells}), one plan: median {1000 * np.median(times):.1f} ms "
          f"(min {1000 * min(times):.1f}, max {1000 * max(times):.1f}) over {runs}, {found} found a path")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=15)
    args = ap.parse_args()
    hall = hall_map()
    pairs = [((1.0, 1.0), (19.0, 19.0)), ((3.0, 10.0), (17.0, 4.0)), ((10.0, 1.5), (9.5, 18.5))]
    bench("hall 20 x 20 m at 0.05 m", hall, pairs, args.runs)
    lab = lab_map()
    bench("lab 4.1 x 4.4 m at 0.1 m", lab, [((0.6, 0.6), (3.5, 3.8)), ((3.5, 0.5), (0.8, 3.2))], args.runs)


if __name__ == "__main__":
    main()
