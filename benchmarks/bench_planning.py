"""Path planning over a robot's own map: one plan from scratch, as the survey controller makes it.

A plan is the traversability grid from the map (:class:`entromap.navigation.Traversability`),
the geodesic costs from the robot (Dijkstra's search, :class:`entromap.navigation.PathField`, settled
only as far as the goals asked for), and the path to the goal traced back and shortened. The
planner merges voxel columns into cells of at most half the body's radius
(``entromap.navigation.traversability.cells_per_side``): 2 x 2 at 0.05 m, none at 0.1 m.
Two maps:

- a 20 x 20 m hall at ε = 0.05 m (400 x 400 voxel columns, planned on 200 x 200 cells): walls with doors and scattered boxes, observed
  by rays along x up to the first obstacle of each row (the rest unobserved, traversable);
- the lab after a 600 s ray-cast mission of two robots (41 x 44 cells at ε = 0.1 m).

Each map is asked three things: the plan to a far goal from scratch; the way to a goal 1 m along
from scratch (the field settles only the cells around the robot); and, on that field, the plan to
the far goal (the search goes on where it stopped). Rows go to ``benchmarks/results/planning.csv``.

Usage: ``.venv/bin/python benchmarks/bench_planning.py [--runs 15] [--out CSV]``
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import os
import time
from pathlib import Path

import numpy as np

from entromap import VoxelMap
from entromap.body import RobotBody
from entromap.navigation import PathField, Traversability

RESULTS = Path(__file__).resolve().parent / "results"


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


NEAR_M = 1.0
"""How far the nearby goal lies along the way, m."""


def bench(name: str, m: VoxelMap, start, far, runs: int) -> list[dict]:
    """Three queries from ``start``, each timed ``runs`` times after one to warm up: the plan to the
    ``far`` goal from scratch (grid, field, path); the length of the way to a goal :data:`NEAR_M`
    along the way from scratch (grid, and a field settled that far); then, on that field, the plan
    to the far goal (the search resumed where the nearby goal left it)."""
    def fresh() -> PathField:
        return PathField(Traversability(m, RobotBody(), 0.1, 0.1, position=start), start)

    whole = fresh()
    goals = np.where(whole.grid.cost == 1.0, np.abs(whole.distance - NEAR_M), np.inf)
    near = (np.array(np.unravel_index(np.argmin(goals), goals.shape)) + whole.grid.lo + 0.5) * whole.grid.cell_m

    def settled_near() -> PathField:
        field = fresh()
        field.distance_to([near])
        return field

    def plan_far(field: PathField) -> tuple[PathField, bool]:
        return field, field.path_to(far) is not None

    def way_near(_) -> tuple[PathField, bool]:
        field = settled_near()
        return field, bool(np.isfinite(field.distance_to([near])[0]))

    queries = (("plan to a far goal, from scratch", lambda: None, lambda _: plan_far(fresh())),
               ("way to a nearby goal, from scratch", lambda: None, way_near),
               ("plan to the far goal, on that field", settled_near, plan_far))
    rows = []
    for query, setup, timed in queries:
        times = []
        for _ in range(runs + 1):
            given = setup()                           # untimed: the field the query goes on with
            t0 = time.perf_counter()
            field, found = timed(given)
            times.append(1000 * (time.perf_counter() - t0))
        times = times[1:]
        cells = int(np.prod(field.grid.shape))
        rows.append({"map": name, "cells": cells, "cell_m": field.grid.cell_m, "query": query, "runs": runs,
                     "ms_median": round(float(np.median(times)), 3), "ms_min": round(min(times), 3),
                     "ms_max": round(max(times), 3), "settled_share": round(field.settled_cells / cells, 4),
                     "found": found})
        print(f"{name} ({cells} cells of {field.grid.cell_m:g} m), {query}: median {rows[-1]['ms_median']:.2f} ms "
              f"(min {rows[-1]['ms_min']:.2f}, max {rows[-1]['ms_max']:.2f}) over {runs}, "
              f"{100 * rows[-1]['settled_share']:.1f} % of the cells settled")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--out", type=Path, default=RESULTS / "planning.csv", help="CSV to write (default %(default)s)")
    args = ap.parse_args()
    rows = bench("hall 20 x 20 m at 0.05 m", hall_map(), (1.0, 1.0), (19.0, 19.0), args.runs)
    rows += bench("lab 4.1 x 4.4 m at 0.1 m", lab_map(), (0.6, 0.6), (3.5, 3.8), args.runs)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
