"""Start-up time of the command line: what a user waits for before anything happens.

Times, as fresh processes (``python -c "from cli.main import main; main()" ...``, the console
script's own entry point, run from the checkout):

* ``entromap --help``, ``entromap mission --help`` and ``entromap compare --help`` (their choices
  list the libraries' strategy and sensor names, read from modules that load no kernels;
  target ≤ 0.5 s each);
* ``entromap info MAP`` and ``entromap export MAP OUT.ply`` of the default mission's map
  (target ≤ 1.5 s each).

Each command runs ``--repeat`` times after one warm-up (which fills the OS file cache, Python's
bytecode cache, numba's kernel cache and entromap's table cache, :mod:`entromap.cache`); the median wall time is printed with the median CPU time (user + system) of the
child: on a machine shared with other jobs the wall time grows while the CPU time stays near what
an idle machine gives.

The map is ``--map`` or, by default, ``map.npz`` of the default mission (``entromap mission``,
no options: lab, 2 robots, stereo, seed 0), run once into a temporary folder (a minute or more).

Writes ``benchmarks/results/cli.csv`` (one row per command) and its ``cli.meta.json`` sidecar
(command, commit, versions, the load average).

Run: ``.venv/bin/python benchmarks/bench_cli.py [--map DIR/map.npz] [--repeat 5]``.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
ENTRY = "import sys; sys.argv[0] = 'entromap'; from cli.main import main; main()"


def entromap(*args, check: bool = True) -> tuple[float, float]:
    """Run ``entromap ARGS`` from the checkout; (wall s, child CPU s)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    # as a user's shell runs it: Python keeps its bytecode (a CI shell's PYTHONDONTWRITEBYTECODE would have
    # every run compile some 500 modules again, 0.8 s of `entromap export`)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run([sys.executable, "-c", ENTRY, *map(str, args)], cwd=ROOT, check=check,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**env, "PYTHONPATH": str(ROOT)})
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
        cases = [("entromap --help", ["--help"], 0.5), ("entromap mission --help", ["mission", "--help"], 0.5),
                 ("entromap compare --help", ["compare", "--help"], 0.5),
                 ("entromap info MAP", ["info", m], 1.5),
                 ("entromap export MAP OUT.ply", ["export", m, tmp / "o.ply"], 1.5)]
        print(f"{'command':<30} {'wall s (median)':>16} {'CPU s (median)':>15} {'target':>8}  (n = {args.repeat})")
        rows = []
        for name, argv, target in cases:
            entromap(*argv)                      # warm-up
            runs = [entromap(*argv) for _ in range(args.repeat)]
            wall = statistics.median(r[0] for r in runs)
            cpu = statistics.median(r[1] for r in runs)
            print(f"{name:<30} {wall:>16.2f} {cpu:>15.2f} {'≤ %g s' % target:>8}")
            rows.append({"command": name, "wall_s_median": round(wall, 3), "cpu_s_median": round(cpu, 3),
                         "target_s": target, "runs": args.repeat})
    load = os.getloadavg()[0]
    print(f"load average during the run: {load:.1f} on {os.cpu_count()} CPUs")
    write_results(rows, args, load)


def write_results(rows: list[dict], args, load: float) -> None:
    """``cli.csv`` and its sidecar, for the results pages."""
    sys.path.insert(0, str(ROOT))
    from labsim.provenance import package_versions, source_commit

    with open(RESULTS / "cli.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    commit = source_commit()
    map_note = "the default mission's map (lab, 2 robots, stereo, seed 0)"
    meta = {"title": "Command-line start-up times",
            "command": ".venv/bin/python benchmarks/bench_cli.py"
                       + (f" --map {args.map}" if args.map else "") + f" --repeat {args.repeat}",
            "commit": commit, "versions": package_versions(),
            "notes": (f"Fresh processes from the checkout, each command once to warm up and then {args.repeat} "
                      f"times; MAP is {map_note}. The machine is shared with other jobs (load average "
                      f"{load:.1f} on {os.cpu_count()} CPUs at the end): the wall time grows with the load, "
                      "the CPU time (user + system of the child) much less.")}
    (RESULTS / "cli.meta.json").write_text(json.dumps(meta, indent=2) + "\n")


if __name__ == "__main__":
    main()
