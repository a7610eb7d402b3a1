"""Start-up time of the command line: what a user waits for before anything happens.

Times, as fresh processes (``python -c "from cli.main import main; main()" ...``, the console
script's own entry point, run from the checkout):

* ``entromap --help`` (target < 0.5 s) and ``entromap mission --help`` (its choices list the
  libraries' strategy and sensor names, so it loads them);
* ``entromap info MAP`` and ``entromap export MAP OUT.ply`` of the default mission's map
  (target < 1.5 s each).

Each command runs ``--repeat`` times after one warm-up (which fills the OS file cache and numba's
kernel cache); the median wall time is printed with the median CPU time (user + system) of the
child: on a machine shared with other jobs the wall time grows while the CPU time stays near what
an idle machine gives.

The map is ``--map`` or, by default, ``map.npz`` of the default mission (``entromap mission``,
no options: lab, 2 robots, stereo, seed 0), run once into a temporary folder (a minute or more).

Run: ``.venv/bin/python benchmarks/bench_cli.py [--map DIR/map.npz] [--repeat 5]``.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENTRY = "import sys; sys.argv[0] = 'entromap'; from cli.main import main; main()"


def entromap(*args, check: bool = True) -> tuple[float, float]:
    """Run ``entromap ARGS`` from the checkout; (wall s, child CPU s)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", ENTRY, *map(str, args)], cwd=ROOT, check=check,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env={**os.environ, "PYTHONPATH": str(ROOT)})
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", type=Path, help="A map.npz to time info and export on.  [default: the default mission's]")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-cli-") as tmp:
        tmp = Path(tmp)
        m = args.map
        if m is None:
            wall, _ = entromap("mission", "--quiet", "--out", tmp / "default")
            m = tmp / "default" / "map.npz"
            print(f"the default mission: {wall:.0f} s wall; its map {m.stat().st_size / 1e3:.0f} kB")
        cases = [("entromap --help", ["--help"], 0.5), ("entromap mission --help", ["mission", "--help"], None),
                 ("entromap info MAP", ["info", m], 1.5),
                 ("entromap export MAP OUT.ply", ["export", m, tmp / "o.ply"], 1.5)]
        print(f"{'command':<30} {'wall s (median)':>16} {'CPU s (median)':>15} {'target':>8}  (n = {args.repeat})")
        for name, argv, target in cases:
            entromap(*argv)                      # warm-up
            runs = [entromap(*argv) for _ in range(args.repeat)]
            wall = statistics.median(r[0] for r in runs)
            cpu = statistics.median(r[1] for r in runs)
            print(f"{name:<30} {wall:>16.2f} {cpu:>15.2f} {'< %g s' % target if target else '':>8}")
    print(f"load average during the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
