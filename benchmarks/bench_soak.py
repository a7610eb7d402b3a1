"""Soak: a 4-robot ray-cast mission held for 3 simulated hours; memory and per-cycle time over simulated time.

    .venv/bin/python benchmarks/bench_soak.py [--world lab] [--hours 3] [--robots 4] [--seed 0]

The mission would end at its entropy fraction or when every robot is done; here it runs to the time
limit (``stop_entropy_fraction = 0.01``, and robots that are done keep cycling: they read the bus and
search for work every ``acquisition_time_s``, as they do in a mission whose teammates are still busy).
Prints the resident set size every 10 simulated minutes, the mean wall and CPU time of a cycle in the
first and last 10 % of cycles (CPU time is the process's own, less sensitive to a shared machine), and
whether RSS stayed flat (within 5 %, or 50 MiB) after the first 10 minutes.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import os
import time

import numpy as np

from labsim.mission.config import MissionConfig
from labsim.mission.runner import MissionRunner

SETTLE_S = 600.0
"""Simulated time after which memory must stay flat."""
REPORT_EVERY_S = 600.0


def rss_mib() -> float:
    """Resident set size of this process, from /proc/self/statm."""
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="lab")
    ap.add_argument("--robots", type=int, default=4)
    ap.add_argument("--hours", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cfg = MissionConfig(world=args.world, robots=args.robots, sensor="raycast", seed=args.seed,
                        stop_entropy_fraction=0.01, max_time_s=3600.0 * args.hours, stop_when_done=False)
    samples = []          # (simulated s, wall s of the cycle, RSS MiB, H/H0, CPU s of the cycle)
    last = [time.perf_counter(), time.process_time()]

    def progress(t, frac):
        now, cpu = time.perf_counter(), time.process_time()
        samples.append((t, now - last[0], rss_mib(), frac, cpu - last[1]))
        last[:] = now, cpu

    rss0 = rss_mib()
    t0 = time.perf_counter()
    s = MissionRunner(cfg, progress=progress).run().summary
    wall = time.perf_counter() - t0
    a = np.array(samples)
    print(f"{args.robots} robots, {args.world}, ray cast, seed {args.seed}: {s['stop_reason']} at "
          f"t = {s['mission_time_s']:.0f} s simulated, {len(a)} cycles, wall {wall:.0f} s, "
          f"H/H0 {s['final_entropy_fraction']:.3f}; RSS before the mission {rss0:.0f} MiB")
    print(f"{'sim min':>8} {'RSS MiB':>8} {'H/H0':>6} {'cycles':>6} {'wall ms/cycle':>13} {'CPU ms/cycle':>12}"
          "  (cycles since the last row)")
    prev = 0
    for mark in [*np.arange(REPORT_EVERY_S, a[-1, 0], REPORT_EVERY_S), a[-1, 0]]:
        k = int(np.searchsorted(a[:, 0], mark, side="right"))
        if k > prev:
            w = a[prev:k]
            print(f"{a[k - 1, 0] / 60:8.1f} {a[k - 1, 2]:8.1f} {a[k - 1, 3]:6.3f} {len(w):6d} "
                  f"{1000 * w[:, 1].mean():13.1f} {1000 * w[:, 4].mean():12.1f}")
            prev = k
    tenth = max(len(a) // 10, 1)
    for name, col in (("wall", 1), ("CPU", 4)):
        first, final = 1000 * a[:tenth, col].mean(), 1000 * a[-tenth:, col].mean()
        print(f"per-cycle {name} time: first 10 % of cycles {first:.1f} ms, last 10 % {final:.1f} ms "
              f"(ratio {final / first:.2f})")
    settled = a[a[:, 0] >= SETTLE_S, 2]
    if len(settled):
        growth = settled.max() - settled[0]
        flat = growth <= max(0.05 * settled[0], 50.0)
        print(f"RSS after {SETTLE_S / 60:.0f} simulated minutes: {settled[0]:.1f} MiB, max {settled.max():.1f}, "
              f"end {settled[-1]:.1f} (growth {growth:.1f} MiB): {'flat' if flat else 'GROWING'}")


if __name__ == "__main__":
    main()
