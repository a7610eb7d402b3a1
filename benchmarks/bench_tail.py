"""Where a mission's last percent goes: how long a team takes to each share of the reachable free
volume, and how much of what is left at the end lies in the top of the mapped volume.

    .venv/bin/python benchmarks/bench_tail.py [--cells lab-2,hall-8] [--pairs information-rate]
        [--seeds 6] [--workers 2] [--out benchmarks/results/tail.csv]

The missions of ``bench_cooperation.py``'s cells: ray cast, 0.1 m voxels, deployed from the world's
entrance, ideal radio, stopped once the team map has observed 99 % of the reachable free volume (or
at 1 800 s). A row per run: the simulated times to 90, 97 and 99 % of that volume; the time to 99 %
of the part below the top two voxel layers of the bounds (``low``); the share of the volume those two
layers hold, and their share of what is still unobserved at the stop. Each pair ``S`` runs ``S`` and
``S-uncoordinated`` (``S:T`` names the twin). Rows already in the CSV are kept and not run again.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"
COLUMNS = ("world", "robots", "strategy", "seed", "t90_s", "t97_s", "t99_s", "low_t99_s", "top_share",
           "top_share_of_unobserved")
SHARES = (0.9, 0.97, 0.99)
TOP_LAYERS = 2
"""Voxel layers under the bounds' top that make "the top" of the mapped volume."""


class ShareObserver:
    """A mission observer noting, after every cycle, which of the reachable free voxels the team map
    holds: the shares reached over all of them and below the top layers, and the top's share of the rest."""

    def __init__(self):
        self.times, self.all, self.low = [], [], []
        self.keys = self.top = None
        self.top_of_unobserved = math.nan

    def on_cycle(self, view) -> None:
        from entromap.geometry import pack_keys
        if self.keys is None:
            mask = view.reachable_free
            index = np.argwhere(mask) + view.team_map.grid.lo_index
            self.keys, self.top = pack_keys(index), index[:, 2] >= view.team_map.grid.hi_index[2] - TOP_LAYERS
        seen = view.team_map.holds(self.keys)
        self.times.append(view.time_s)
        self.all.append(seen.mean())
        self.low.append(seen[~self.top].mean())
        self.top_of_unobserved = float((~seen & self.top).sum() / max(int((~seen).sum()), 1))

    def on_end(self, result) -> None:
        pass

    def first(self, shares: list, share: float) -> float | None:
        """When ``shares`` first reached ``share`` (None: never)."""
        hit = np.flatnonzero(np.asarray(shares) >= share)
        return float(self.times[hit[0]]) if len(hit) else None


def run(task) -> dict:
    """One mission of ``task`` = (world, robots, strategy, seed); its row."""
    from labsim.mission.config import MissionConfig
    from labsim.mission.runner import MissionRunner

    world, robots, strategy, seed = task
    cfg = MissionConfig(world=world, robots=robots, strategy=strategy, sensor="raycast", seed=seed,
                        max_time_s=1800.0, stop_at_reachable_free=True, stop_entropy_fraction=0.05)
    observer = ShareObserver()
    MissionRunner(cfg.with_deploy("entrance"), observer=observer).run()
    times = {f"t{round(100 * s)}_s": observer.first(observer.all, s) for s in SHARES}
    return {"world": world, "robots": robots, "strategy": strategy, "seed": seed, **times,
            "low_t99_s": observer.first(observer.low, 0.99), "top_share": round(float(observer.top.mean()), 4),
            "top_share_of_unobserved": round(observer.top_of_unobserved, 4)}


def pairs_of(spec: str) -> list[tuple[str, str]]:
    """``S`` or ``S:T``, comma-separated: (coordinated, twin) pairs."""
    out = []
    for item in spec.split(","):
        a, _, b = item.partition(":")
        out.append((a, b or f"{a}-uncoordinated"))
    return out


def paired(rows, a, b, column) -> list[tuple[float, float]]:
    """(``a``'s, ``b``'s) ``column`` on each seed both reached it on."""
    by_seed = {(r["strategy"], int(r["seed"])): r[column] for r in rows if r[column] not in ("", None)}
    return [(float(v), float(by_seed[b, s])) for (st, s), v in sorted(by_seed.items()) if st == a and (b, s) in by_seed]


def table(rows: list[dict]) -> str:
    """A line per world, team and pair: mean times (coordinated / twin, over the seeds both reached) and
    the geometric mean of their per-seed ratios."""
    head = ("| world | robots | pair | seeds | to 90 %, s | to 97 %, s | to 99 %, s | below the top to 99 %, s "
            "| the top's share of the volume / of what is left at the stop |\n|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for world, robots in sorted({(r["world"], int(r["robots"])) for r in rows}, key=lambda c: (c[1], c[0])):
        here = [r for r in rows if r["world"] == world and int(r["robots"]) == robots]
        strategies = {r["strategy"] for r in here}
        for a in sorted(s for s in strategies if not s.endswith("uncoordinated")):
            b = "uncoordinated" if a == "coordinated" else f"{a}-uncoordinated"
            if b not in strategies:
                continue
            cols = []
            for column in ("t90_s", "t97_s", "t99_s", "low_t99_s"):
                both = np.array(paired(here, a, b, column)).reshape(-1, 2)
                ratio = float(np.exp(np.mean(np.log(both[:, 0] / both[:, 1])))) if len(both) else None
                cols.append(f"{both[:, 0].mean():.0f} / {both[:, 1].mean():.0f}: {ratio:.3f}" if ratio else "—")
            top = np.mean([float(r["top_share"]) for r in here])
            left = np.mean([float(r["top_share_of_unobserved"]) for r in here])
            lines.append(f"| {world} | {robots} | {a} / {b} | {len(paired(here, a, b, 't99_s'))} | "
                         + " | ".join(cols) + f" | {top:.2f} / {left:.2f} |")
    return head + "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", default="lab-2,hall-8", help="world-robots, comma-separated [default: lab-2,hall-8]")
    ap.add_argument("--pairs", default="information-rate", help="S or S:T, comma-separated [default: information-rate]")
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=RESULTS / "tail.csv")
    args = ap.parse_args(argv)
    kept = list(csv.DictReader(open(args.out, newline=""))) if args.out.exists() else []
    done = {(r["world"], int(r["robots"]), r["strategy"], int(r["seed"])) for r in kept}
    cells = [(w, int(n)) for w, _, n in (c.rpartition("-") for c in args.cells.split(","))]
    tasks = [(w, n, s, seed) for w, n in cells for pair in pairs_of(args.pairs) for s in pair
             for seed in range(args.seeds) if (w, n, s, seed) not in done]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(args.workers) as pool, open(args.out, "a", newline="") as fh:
        writer = csv.DictWriter(fh, COLUMNS)
        if not kept:
            writer.writeheader()
        for row in pool.map(run, tasks):
            writer.writerow(row)
            fh.flush()
            print(row, flush=True)
    print(table(list(csv.DictReader(open(args.out, newline="")))))


if __name__ == "__main__":
    main()
