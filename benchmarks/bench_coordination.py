"""Coordination: does a team get there sooner than one robot, and does a coordinated method beat uncoordinated?

Runs ray-cast missions with the default configuration for every (world, team size, strategy, seed),
each until the team map's entropy falls to ``--fraction`` of its start (or the time limit), and one
robot per (world, seed) (with one robot the paper's methods, and ``partitioned``, choose alike). Then,
paired by seed (a seed gives every configuration the same start poses and noise), per world and team:

- team time to ``--fraction`` H0, and to 90 % of the reachable free volume, as a share of one
  robot's, mean ± the half-width of its 95 % t-interval;
- each method's time to ``--fraction`` H0 against ``uncoordinated``'s, as "% sooner" (1 − t / t_unc);
- the scans the team took (all robots), against one robot's: a team that needs more of them than one
  robot does repeats itself;
- bytes each robot sent per simulated minute.

Usage: ``.venv/bin/python benchmarks/bench_coordination.py [--worlds lab,storeroom,tworooms] [--robots 2,4]
[--strategies information-rate,coordinated,uncoordinated,coordinated-drop,coordinated-occlusion-aware,partitioned]
[--seeds 20]
[--fraction 0.7] [--workers 2] [--out coordination.csv]`` (one line a run, then the tables; rows already
in ``--out`` are not run again, so an interrupted sweep resumes). The stored sweeps are
``benchmarks/results/coordination*.csv``, rendered into ``docs/results/`` by ``render_results.py``.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import itertools
import multiprocessing as mp
import os
import time

import numpy as np

from entromap.cores import shared_among

STRATEGIES = "information-rate,coordinated,uncoordinated,coordinated-drop,coordinated-occlusion-aware,partitioned"
SINGLE = "uncoordinated"
REACHABLE = "time_to_0.9_reachable_free_observed_s"
FIELDS = ["world", "robots", "strategy", "seed", "stop_reason", "mission_time_s", "time_to_fraction_s", REACHABLE,
          "scans", "path_m", "idle_s", "bytes_per_robot_per_min", "wall_s"]


def one(args):
    world, robots, strategy, seed, fraction = args
    from labsim.mission.config import MissionConfig
    from labsim.mission.runner import MissionRunner
    t0 = time.perf_counter()
    s = MissionRunner(MissionConfig(world=world, robots=robots, strategy=strategy, sensor="raycast", seed=seed,
                                    stop_entropy_fraction=fraction)).run().summary
    return {"world": world, "robots": robots, "strategy": strategy, "seed": seed, "stop_reason": s["stop_reason"],
            "mission_time_s": s["mission_time_s"],
            "time_to_fraction_s": s["time_to_entropy_fraction_s"].get(f"{fraction:g}"), REACHABLE: s[REACHABLE],
            "scans": sum(s["acquisitions"].values()), "path_m": sum(s["distance_m"].values()),
            "idle_s": sum(s["idle_s"].values()),
            "bytes_per_robot_per_min": s["message_rate"]["bytes_per_robot_per_min"],
            "wall_s": time.perf_counter() - t0}


def mean_ci(values) -> str:
    from labsim.experiments.report import mean_ci as ci
    mean, half, n = ci(values)
    if mean is None:
        return "—"
    return f"{mean:.1f} ± {half:.1f}" if half is not None else f"{mean:.1f}"


def _number(v):
    return None if v in ("", None) else float(v)


def tables(rows, fraction: float) -> str:
    """The paired tables, one line per (world, team size, strategy)."""
    key = {(r["world"], int(r["robots"]), r["strategy"], int(r["seed"])): r for r in rows}
    lines = [f"| world | robots | strategy | seeds | time to {fraction:g} H0, % of one robot's | "
             f"time to 90 % reachable free, % | sooner than uncoordinated to {fraction:g} H0, % | "
             "scans, % of one robot's | kB/robot/min |",
             "|---|---|---|---|---|---|---|---|---|"]
    configs = sorted({(w, n, s) for w, n, s, _ in key if n > 1}, key=lambda c: (c[0], c[1], c[2]))
    for world, n, strategy in configs:
        seeds = sorted(sd for w, m, s, sd in key if (w, m, s) == (world, n, strategy))
        share, reach, sooner, scans, rate = [], [], [], [], []
        for sd in seeds:
            r, one_r, unc = key[(world, n, strategy, sd)], key.get((world, 1, SINGLE, sd)), \
                key.get((world, n, SINGLE, sd))
            t = _number(r["time_to_fraction_s"])
            if one_r and t and _number(one_r["time_to_fraction_s"]):
                share.append(100 * t / _number(one_r["time_to_fraction_s"]))
            if one_r and _number(r[REACHABLE]) and _number(one_r[REACHABLE]):
                reach.append(100 * _number(r[REACHABLE]) / _number(one_r[REACHABLE]))
            if one_r:
                scans.append(100 * _number(r["scans"]) / _number(one_r["scans"]))
            if unc and t and _number(unc["time_to_fraction_s"]):
                sooner.append(100 * (1 - t / _number(unc["time_to_fraction_s"])))
            rate.append(_number(r["bytes_per_robot_per_min"]) / 1000)
        lines.append(f"| {world} | {n} | {strategy} | {len(seeds)} | {mean_ci(share)} | {mean_ci(reach)} | "
                     f"{'—' if strategy == SINGLE else mean_ci(sooner)} | {mean_ci(scans)} | {np.mean(rate):.1f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", default="lab,storeroom,tworooms")
    ap.add_argument("--robots", default="2,4")
    ap.add_argument("--strategies", default=STRATEGIES)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--fraction", type=float, default=0.7)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="coordination.csv")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.out))) if os.path.exists(a.out) else []
    done = {(r["world"], int(r["robots"]), r["strategy"], int(r["seed"])) for r in rows}
    worlds, seeds = a.worlds.split(","), range(a.seeds)
    teams = [(n, s) for n in (int(r) for r in a.robots.split(",")) for s in a.strategies.split(",")]
    runs = [(w, n, s, sd, a.fraction) for w, sd in itertools.product(worlds, seeds)
            for n, s in [(1, SINGLE), *teams] if (w, n, s, sd) not in done]
    new = not os.path.exists(a.out)
    with open(a.out, "a", newline="") as fh, mp.get_context("spawn").Pool(a.workers, **shared_among(a.workers)) as pool:
        writer = csv.DictWriter(fh, fieldnames=FIELDS)
        if new:
            writer.writeheader()
        for k, row in enumerate(pool.imap_unordered(one, runs), 1):
            writer.writerow(row)
            fh.flush()
            rows.append(row)
            print(f"[{k}/{len(runs)}] {row['world']} {row['robots']}r {row['strategy']} s{row['seed']}: "
                  f"{row['time_to_fraction_s'] and round(row['time_to_fraction_s'])} s to {a.fraction:g} H0, "
                  f"{row[REACHABLE] and round(row[REACHABLE])} s to 90 % reachable, wall {row['wall_s']:.0f} s",
                  flush=True)
    print()
    print(tables([r for r in rows if r["world"] in worlds], a.fraction))


if __name__ == "__main__":
    main()
