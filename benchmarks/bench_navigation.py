"""Navigation across worlds: does the team see what it can reach, and are its robots ever idle?

Runs ray-cast missions with the default configuration for every (world, team size, strategy,
seed), each until the team map has observed 99 % of the reachable free volume
(``stop_at_reachable_free``: what a robot's body can reach or its camera see, from the ground
truth), the default entropy fraction, every robot is done, or 3 600 s simulated; and reports, per
configuration, the share of that volume the team map observed when the mission stopped, when it
first reached 99 % of it, how the missions ended, and the robots' idle time (done, or stopped
where they stood) as a share of the mission: of the time the team still had work.

Usage: ``.venv/bin/python benchmarks/bench_navigation.py [--worlds box,lab,storeroom,tworooms]
[--robots 1,2,4] [--strategies ...] [--seeds 5] [--workers 2] [--out nav.csv]`` (one line a run, then
a table a configuration; ``benchmarks/render_results.py`` renders the stored CSVs into ``docs/results/``)
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import itertools
import multiprocessing as mp
import time

import numpy as np

from entromap.cores import shared_among

STRATEGIES = "information-rate,coordinated,uncoordinated,nearest-frontier,utility-reduction,coverage,information-gain"


def one(args):
    world, robots, strategy, seed = args
    from labsim.mission.config import MissionConfig
    from labsim.mission.runner import MissionRunner
    t0 = time.perf_counter()
    s = MissionRunner(MissionConfig(world=world, robots=robots, strategy=strategy, sensor="raycast",
                                    seed=seed, stop_at_reachable_free=True)).run().summary
    return {"world": world, "robots": robots, "strategy": strategy, "seed": seed,
            "stop_reason": s["stop_reason"], "mission_time_s": s["mission_time_s"],
            "reachable_free_share": s["reachable_free_share"],
            "time_to_0.99_reachable_s": s["time_to_0.99_reachable_free_observed_s"],
            "idle_share": float(np.mean(list(s["idle_s"].values()))) / s["mission_time_s"],
            "planning_ms": float(np.nanmedian([v for v in s["path_planning_ms"].values() if v is not None] or [np.nan])),
            "wall_s": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", default="box,lab,storeroom,tworooms")
    ap.add_argument("--robots", default="1,2,4")
    ap.add_argument("--strategies", default=STRATEGIES)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="nav.csv")
    a = ap.parse_args()
    runs = list(itertools.product(a.worlds.split(","), [int(r) for r in a.robots.split(",")],
                                  a.strategies.split(","), range(a.seeds)))
    rows = []
    with mp.get_context("spawn").Pool(a.workers, **shared_among(a.workers)) as pool, open(a.out, "w", newline="") as f:
        for k, row in enumerate(pool.imap_unordered(one, runs), 1):
            rows.append(row)
            if k == 1:
                w = csv.DictWriter(f, fieldnames=list(row))
                w.writeheader()
            w.writerow(row)           # row by row as they finish: an interrupted sweep keeps its rows
            f.flush()
            print(f"[{k}/{len(runs)}] {row['world']} {row['robots']}r {row['strategy']} s{row['seed']}: "
                  f"{100 * row['reachable_free_share']:.1f}% reachable, {row['stop_reason']} at "
                  f"{row['mission_time_s']:.0f} s, idle {100 * row['idle_share']:.1f}%, wall {row['wall_s']:.0f} s",
                  flush=True)
    with open(a.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(sorted(rows, key=lambda r: (r["world"], r["robots"], r["strategy"], r["seed"])))
    print()
    print(table(rows))


def table(rows) -> str:
    """One line per (world, team size, strategy): the reachable free volume seen, the time to 99 % of it, idle."""
    rows = [{**r, "robots": int(r["robots"]), "reachable_free_share": float(r["reachable_free_share"]),
             "idle_share": float(r["idle_share"]),
             "time_to_0.99_reachable_s": None if r["time_to_0.99_reachable_s"] in ("", None)
             else float(r["time_to_0.99_reachable_s"])} for r in rows]
    lines = ["| world | robots | strategy | runs | min reachable seen | runs ≥ 99 % | mean t(99 %) s | mean idle |",
             "|---|---|---|---|---|---|---|---|"]
    for (world, robots, strategy), group in itertools.groupby(
            sorted(rows, key=lambda r: (r["world"], r["robots"], r["strategy"])),
            key=lambda r: (r["world"], r["robots"], r["strategy"])):
        g = list(group)
        share = [r["reachable_free_share"] for r in g]
        t99 = [r["time_to_0.99_reachable_s"] for r in g if r["time_to_0.99_reachable_s"] is not None]
        lines.append(f"| {world} | {robots} | {strategy} | {len(g)} | {100 * min(share):.1f} % | "
                     f"{sum(s >= 0.99 for s in share) if t99 else 0} | {f'{np.mean(t99):.0f}' if t99 else '—'} | "
                     f"{100 * np.mean([r['idle_share'] for r in g]):.1f} % |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
