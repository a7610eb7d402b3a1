"""The default strategy's selection time per world, on the selections a real mission makes.

    .venv/bin/python benchmarks/bench_selection.py capture [--worlds lab,hall,offices,floor,floor50x30]
        [--robots 2] [--time 120] [--folder /tmp/selections]
    .venv/bin/python benchmarks/bench_selection.py replay [--worlds ...] [--folder ...]
        [--out benchmarks/results/selection.csv]

``capture`` runs a short ray-cast mission per world (``floorWxD``: a generated floor, as
``bench_scale.py`` makes it) and pickles the arguments of every selection its robots make (the
counterfactual replays without teammates too). ``replay`` makes each of those selections again
with the code it runs from, once to warm up and once timed, wall clock and process CPU time (the
machine may be shared: CPU time is what the selection costs), and appends a row per world to the
CSV with the commit; ``--choices FILE`` also saves every choice, and ``--same-as FILE`` checks them
against another replay's, so two versions of the code are compared on the same selections.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import os
import pickle
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
COLUMNS = ("world", "robots", "sim_s", "commit", "selections", "wall_ms_median", "wall_ms_p95",
           "cpu_ms_median", "cpu_ms_p95", "same_choices")


def capture(world: str, robots: int, sim_s: float, path: Path) -> int:
    """Run the mission and pickle its selections' arguments to ``path``; how many."""
    import entromap.agent as agent
    from bench_scale import world_path
    from labsim.mission.config import MissionConfig
    from labsim.mission.runner import MissionRunner
    calls, real = [], agent.select_viewpoint

    def kept(m, pose, r, alpha, teammates=(), **kw):
        kw.pop("trace", None)
        calls.append(pickle.dumps((m, pose, r, alpha, list(teammates), kw)))
        return real(m, pose, r, alpha, teammates, **kw)
    agent.select_viewpoint = kept
    try:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = MissionConfig(world=world_path(world, robots, Path(tmp)), robots=robots, sensor="raycast",
                                seed=0, max_time_s=sim_s)
            MissionRunner(cfg).run()
    finally:
        agent.select_viewpoint = real
    tmp_path = path.with_name(path.name + ".tmp")
    tmp_path.write_bytes(pickle.dumps(calls))
    os.replace(tmp_path, path)
    return len(calls)


def replay(path: Path) -> tuple[np.ndarray, np.ndarray, list]:
    """Wall and CPU ms (n,) of each captured selection made again, and the choices (position, gaze,
    utility, terms without planning_ms; None when nothing was chosen)."""
    from entromap.explore import select_viewpoint
    wall, cpu, choices = [], [], []
    for blob in pickle.loads(path.read_bytes()):
        m, pose, r, alpha, mates, kw = pickle.loads(blob)
        select_viewpoint(m, pose, r, alpha, mates, **kw)                  # compiled, cached
        t0, c0 = time.perf_counter(), time.process_time()
        vp = select_viewpoint(m, pose, r, alpha, mates, **kw)
        wall.append(1000 * (time.perf_counter() - t0))
        cpu.append(1000 * (time.process_time() - c0))
        choices.append(None if vp is None else (vp.position.tolist(), vp.gaze.tolist(), vp.utility,
                                                {k: v for k, v in vp.terms.items() if k != "planning_ms"}))
    return np.array(wall), np.array(cpu), choices


def commit() -> str:
    from labsim.provenance import source_commit
    return source_commit() or "not recorded"


def append_row(path: Path, row: dict) -> None:
    rows = list(csv.DictReader(open(path, newline=""))) if path.exists() else []
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, COLUMNS)
        writer.writeheader()
        writer.writerows(rows + [row])
    os.replace(tmp, path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("capture", "replay"))
    ap.add_argument("--worlds", default="lab,hall,offices,floor,floor50x30")
    ap.add_argument("--robots", type=int, default=2)
    ap.add_argument("--time", type=float, default=120.0)
    ap.add_argument("--folder", type=Path, default=Path(tempfile.gettempdir()) / "selections")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "selection.csv")
    ap.add_argument("--choices", type=Path, help="save the choices here (replay)")
    ap.add_argument("--same-as", type=Path, help="a --choices file of another replay to check against")
    ap.add_argument("--commit", help="the code's commit, when it runs from outside its repository")
    args = ap.parse_args()
    args.folder.mkdir(parents=True, exist_ok=True)
    saved, other = {}, pickle.loads(args.same_as.read_bytes()) if args.same_as else None
    for world in args.worlds.split(","):
        path = args.folder / f"{world}_{args.robots}r_{args.time:g}s.pkl"
        if args.mode == "capture":
            print(f"{world}: {capture(world, args.robots, args.time, path)} selections captured", flush=True)
            continue
        wall, cpu, saved[world] = replay(path)
        same = "" if other is None else str(other.get(world) == saved[world])
        row = {"world": world, "robots": args.robots, "sim_s": args.time, "commit": args.commit or commit(),
               "selections": len(wall), "same_choices": same,
               **{f"{k}_ms_{q}": round(float(np.percentile(v, p)), 1)
                  for k, v in (("wall", wall), ("cpu", cpu)) for q, p in (("median", 50), ("p95", 95))}}
        print(" ".join(f"{k}={row[k]}" for k in COLUMNS), flush=True)
        append_row(args.out, row)
    if args.choices and saved:
        args.choices.write_bytes(pickle.dumps(saved))


if __name__ == "__main__":
    main()
