"""Wall time of the comparison sweep: 1 and 2 robots x 2 strategies x 10 seeds, ray-cast (target <= 300 s).

    .venv/bin/python benchmarks/bench_sweep.py [--workers 2] [--out runs/bench-sweep]

The folder is emptied first so that every run is timed (a sweep otherwise resumes).
"""
from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

from labsim.experiments.report import flatten, summary_table
from labsim.experiments.sweep import plan, run_sweep
from labsim.mission.config import MissionConfig


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--out", type=Path, default=Path("runs/bench-sweep"))
    args = ap.parse_args()
    shutil.rmtree(args.out, ignore_errors=True)
    base = MissionConfig(sensor="raycast")
    runs = plan(base, ["coordinated", "uncoordinated"], [1, 2], args.seeds)
    t0 = time.perf_counter()
    records = run_sweep(runs, args.out, workers=args.workers)
    wall = time.perf_counter() - t0
    rows = [flatten(r, base.report_fractions) for r in records]
    print(summary_table(rows, 0.7, base.report_fractions))
    print(f"\n{len(runs)} runs with {args.workers} workers in {wall:.1f} s (target 300 s): "
          f"{'met' if wall <= 300 else 'MISSED'}")


if __name__ == "__main__":
    main()
