"""The free volume a team can observe at all (``labsim.mission.reachable``), per world: how much of the
free volume it is, and what finding it costs at a mission's start.

    .venv/bin/python benchmarks/bench_reachable.py [--worlds box,lab,...,floor,floor50x30,PATH.toml]
        [--voxel 0.1] [--out benchmarks/results/reachable.csv]

A row per world: its voxels of bounds and free voxels, the reachable free voxels (those the body
sweeps or the camera sees on a clear line whose ray returns from a surface within range), their share
of the free volume, and the wall time of ``reachable_free`` after a first call has compiled its
kernels. ``floorWxD`` is a generated floor of W × D × 3 m (as ``bench_scale.py``'s); a path is any
world's TOML. A world is measured in its own process, so one does not warm another's caches.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"
COLUMNS = ("world", "bounds_voxels", "free_voxels", "reachable_voxels", "reachable_share_of_free", "seconds")
SHIPPED = "box,lab,storeroom,tworooms,offices,hall,floor"


def measure(world: str, voxel_m: float, starts_for: int = 2) -> dict:
    """One world's row (see the module's docstring)."""
    from bench_scale import world_path
    from entromap.body import RobotBody
    from labsim.mission.metrics import MapScorer
    from labsim.mission.reachable import reachable_free
    from labsim.world import load_world
    with tempfile.TemporaryDirectory() as folder:
        spec = load_world(world_path(world, starts_for, Path(folder)))
    truth, body = MapScorer(spec, voxel_m).truth, RobotBody()
    clearance = spec.clearance_map(body.height_m)
    starts = [s[:2] for s in spec.starts] or [spec.entrance[:2]]
    reachable_free(truth, clearance, body, starts, 4.0, spec.solids()[:1])     # compiles the kernels
    t0 = time.perf_counter()
    seen = reachable_free(truth, clearance, body, starts, 4.0, spec.solids())
    seconds = time.perf_counter() - t0
    free = int(truth.free.sum())
    return {"world": world, "bounds_voxels": truth.grid.n_voxels, "free_voxels": free,
            "reachable_voxels": int(seen.sum()), "reachable_share_of_free": round(seen.sum() / max(free, 1), 4),
            "seconds": round(seconds, 3)}


def table(rows: list[dict]) -> str:
    """The rows as the results page shows them."""
    lines = ["| world | voxels of bounds | free voxels | reachable free voxels | share of the free volume | s |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['world']} | {int(r['bounds_voxels']):,} | {int(r['free_voxels']):,} | "
                     f"{int(r['reachable_voxels']):,} | {100 * float(r['reachable_share_of_free']):.1f} % | "
                     f"{float(r['seconds']):.2f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", default=SHIPPED + ",floor50x30", help="comma-separated names or TOML paths")
    ap.add_argument("--voxel", type=float, default=0.1, help="voxel size, m")
    ap.add_argument("--out", type=Path, default=RESULTS / "reachable.csv")
    args = ap.parse_args()
    rows = []
    for world in args.worlds.split(","):
        with ProcessPoolExecutor(max_workers=1) as pool:
            rows.append(pool.submit(measure, world, args.voxel).result())
        print(table([rows[-1]]).splitlines()[-1], flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w", newline="") as fh:
        writer = csv.DictWriter(fh, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    print(f"{len(rows)} rows in {args.out}")


if __name__ == "__main__":
    main()
