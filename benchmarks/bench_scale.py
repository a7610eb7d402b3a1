"""How a mission's cost grows with the world's area and the team's size (ray cast, short missions).

    .venv/bin/python benchmarks/bench_scale.py [--worlds lab,hall,floor,floor50x30] [--teams 1,2,4,8,16]
        [--time 120] [--voxel 0.1] [--repeat 1] [--out benchmarks/results/scale.csv] [--plot-only]

Each (world, team) runs in a process of its own, so its peak resident memory is its own. A row of
``scale.csv`` per run: the world's voxels of bounds, the voxels the team observed, peak RSS and the
RSS before the mission (the base: interpreter, PyBullet and the compiled kernels, loaded by a 20 s
lab mission run first in the same process; ``cold_base_rss_mb`` is the RSS before that), the RSS at
the end of its first cycle and of its last (what the mission holds beyond its world's ground truth,
clearance and scorer grows from one to the other with what the robots observe), the wall
time to its first cycle
(world, simulation, ground truth) and the wall time per simulated second after it,
the median and 95th percentile of one viewpoint selection and of one plan, and the bytes on the
bus. A selection's time holds the mission's replay of some choices without teammates (for the
summary's ``coordination_changed_share``); ``choice_ms`` is the selection without it, what the robot
itself spends choosing. Rows already in the CSV are kept and not run again, so the sweep can be run in parts.
With ``--repeat K`` the sweep runs every cell K times, round after round (``round`` 0 .. K − 1), so a
change in the machine's speed during the sweep falls on every team size alike; the plot and the fits
take each cell's median.
``floorWxD`` is a generated building floor of W × D × 3 m (:mod:`labsim.floorplan`, seed 0).
Teams larger than a world's start poses are deployed from its entrance (``deploy``). ``scale.png`` plots cost against voxels of
bounds and against team size on log-log axes, with the exponents of straight-line fits.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import argparse
import csv
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"
COLUMNS = ("world", "robots", "deploy", "sim_s", "voxel_size_m", "bounds_voxels", "observed_voxels",
           "own_observed_voxels",
           "cold_base_rss_mb", "base_rss_mb", "peak_rss_mb", "start_rss_mb", "end_rss_mb", "start_s", "wall_s",
           "wall_per_sim_s", "selection_ms_median", "selection_ms_p95", "selections", "choice_ms_median",
           "choice_ms_p95", "planning_ms_median", "planning_ms_p95", "bus_bytes", "stop_reason", "round")
MEASURES = COLUMNS[COLUMNS.index("bounds_voxels"):COLUMNS.index("stop_reason")]
"""The numeric columns: a cell's rounds are pooled by their medians."""
_FLOOR = re.compile(r"floor(\d+)x(\d+)")
WARM_UP_S = 20.0
"""Simulated seconds of the lab mission that loads the kernels before the base is read."""


def world_path(name: str, robots: int, folder: Path) -> str:
    """A shipped world's name, or the file of a generated ``floorWxD`` with start poses for ``robots``."""
    match = _FLOOR.fullmatch(name)
    if match is None:
        return name
    from labsim.floorplan import write_floor_plan
    path = folder / f"{name}_{robots}.toml"
    if not path.exists():
        write_floor_plan(path, seed=0, width_m=float(match[1]), depth_m=float(match[2]), height_m=3.0,
                         robots=robots, name=name)
    return str(path)


def rss_mb() -> float:
    """The process's resident memory now, MB."""
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def deployment(spec, robots: int) -> str:
    """From the world's start poses while it has one for each robot, else from its entrance."""
    return "starts" if robots <= len(spec.starts) else "entrance"


def run_one(world: str, robots: int, sim_s: float, voxel: float) -> dict:
    """One mission, measured (in this process)."""
    import entromap.agent as agent_module
    from entromap.agent import SurveyController
    from entromap.geometry import VoxelGrid
    from labsim.mission.config import MissionConfig
    from labsim.mission.runner import MissionRunner
    from labsim.world import load_world

    selection_ms, choice_ms, replay_s = [], [], [0.0]
    select, replay = SurveyController.select_next, agent_module.compare_alone

    def timed_select(self, *args, **kwargs):
        replay_s[0], t0 = 0.0, time.perf_counter()
        try:
            return select(self, *args, **kwargs)
        finally:
            selection_ms.append(1000 * (time.perf_counter() - t0))
            choice_ms.append(selection_ms[-1] - 1000 * replay_s[0])

    def timed_replay(*args, **kwargs):          # the mission's replay without teammates: not the robot's
        t0 = time.perf_counter()
        try:
            return replay(*args, **kwargs)
        finally:
            replay_s[0] += time.perf_counter() - t0
    SurveyController.select_next, agent_module.compare_alone = timed_select, timed_replay
    with tempfile.TemporaryDirectory() as tmp:
        path = world_path(world, robots, Path(tmp))
        spec = load_world(path)
        cfg = MissionConfig(world=path, robots=robots, sensor="raycast", seed=0, max_time_s=sim_s,
                            voxel_size_m=voxel).with_deploy(deployment(spec, robots))
        cold = rss_mb()
        MissionRunner(MissionConfig(world="lab", robots=1, sensor="raycast", seed=0, max_time_s=WARM_UP_S,
                                    voxel_size_m=voxel)).run()
        selection_ms.clear()
        choice_ms.clear()
        base = rss_mb()
        first = _FirstCycle()
        t0 = time.perf_counter()
        result = MissionRunner(cfg, observer=first).run()
        wall = time.perf_counter() - t0
    s = result.summary
    planning = [v for log in result.logs for v in log.planning_ms if np.isfinite(v)]
    return {"world": world, "robots": robots, "deploy": cfg.deploy.mode, "sim_s": sim_s, "voxel_size_m": voxel,
            "bounds_voxels": VoxelGrid(voxel, spec.bounds).n_voxels, "observed_voxels": len(result.team_map),
            "own_observed_voxels": sum(len(m) for m in result.robot_maps),
            "cold_base_rss_mb": round(cold, 1), "base_rss_mb": round(base, 1),
            "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e6, 1),
            "start_rss_mb": round(first.rss, 1), "end_rss_mb": round(first.last_rss, 1),
            "start_s": round(first.wall - t0, 2), "wall_s": round(wall, 2),
            "wall_per_sim_s": round((t0 + wall - first.wall) / max(s["mission_time_s"] - first.sim, 1e-9), 4),
            "selection_ms_median": _pct(selection_ms, 50), "selection_ms_p95": _pct(selection_ms, 95),
            "selections": len(selection_ms), "choice_ms_median": _pct(choice_ms, 50),
            "choice_ms_p95": _pct(choice_ms, 95), "planning_ms_median": _pct(planning, 50),
            "planning_ms_p95": _pct(planning, 95),
            "bus_bytes": sum(k["bytes"] for per in s["messages"].values() for k in per.values()),
            "stop_reason": s["stop_reason"]}


class _FirstCycle:
    """A mission observer noting the wall clock, simulated time and resident memory at the first cycle's
    end, and the resident memory at the last."""

    wall, sim, rss, last_rss = None, 0.0, None, None

    def on_cycle(self, view):
        if self.wall is None:
            self.wall, self.sim, self.rss = time.perf_counter(), view.time_s, rss_mb()
        self.last_rss = rss_mb()

    def on_end(self, result):
        pass


def _pct(values, q) -> float | None:
    return round(float(np.percentile(values, q)), 2) if values else None


def read_rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def write_rows(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def fit_exponent(x, y) -> float | None:
    """The slope of log y against log x (None with fewer than two distinct x)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = (x > 0) & (y > 0)
    if len(np.unique(x[ok])) < 2:
        return None
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


def cell(row: dict) -> tuple:
    """The (world, robots, simulated s, voxel size) a row ran."""
    return row["world"], int(row["robots"]), float(row["sim_s"]), float(row["voxel_size_m"])


def cell_medians(rows: list[dict]) -> list[dict]:
    """One row per cell: its rounds' median of every numeric column (a round's other columns as they are)."""
    cells: dict[tuple, list[dict]] = {}
    for r in rows:
        cells.setdefault(cell(r), []).append(r)
    out = []
    for runs in cells.values():
        row = dict(runs[0])
        for key in MEASURES:
            values = [float(r[key]) for r in runs if r.get(key) not in ("", None)]
            row[key] = float(np.median(values)) if values else ""
        out.append(row)
    return out


def plot(rows: list[dict], path: Path) -> list[str]:
    """scale.png: costs against bounds voxels (one line per team) and team size (one per world), each
    cell's median over its rounds; the fits."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    costs = (("wall_per_sim_s", "wall s per simulated s"), ("extra_rss_mb", "peak RSS beyond base, MB"),
             ("selection_ms_median", "selection ms (median)"))
    rows = cell_medians(rows)
    for r in rows:
        r["extra_rss_mb"] = float(r["peak_rss_mb"]) - float(r["base_rss_mb"])
    fig, axes = plt.subplots(2, len(costs), figsize=(5 * len(costs), 8))
    notes = []
    for col, (key, label) in enumerate(costs):
        for row_ax, (x_key, group_key, x_label) in enumerate((("bounds_voxels", "robots", "voxels of bounds"),
                                                              ("robots", "world", "robots"))):
            ax = axes[row_ax, col]
            for g in sorted({r[group_key] for r in rows}, key=str):
                sel = sorted((r for r in rows if r[group_key] == g and r[key] not in ("", None)),
                             key=lambda r: float(r[x_key]))
                x = [float(r[x_key]) for r in sel]
                y = [float(r[key]) for r in sel]
                if not x:
                    continue
                k = fit_exponent(x, y)
                name = f"{group_key} {g}" + ("" if k is None else f": exponent {k:.2f}")
                ax.loglog(x, y, "o-", label=name)
                if k is not None:
                    notes.append(f"{key} vs {x_key} at {name}")
            ax.set_xlabel(x_label)
            ax.set_ylabel(label)
            ax.legend(fontsize=7)
            ax.grid(True, which="both", alpha=0.3)
    grown = [(float(r["own_observed_voxels"]), float(r["end_rss_mb"]) - float(r["start_rss_mb"]))
             for r in rows if r.get("end_rss_mb") not in ("", None)]
    k = fit_exponent(*zip(*grown)) if grown else None
    if k is not None:
        notes.append(f"RSS grown from first to last cycle vs own_observed_voxels, every run: exponent {k:.2f}")
    fig.tight_layout()
    tmp = path.with_name(path.stem + ".tmp.png")
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, path)
    return notes


def sweep(rows: list[dict], args) -> None:
    """Run the cells of ``args`` not yet in ``rows``, round after round, appending and writing each row."""
    from labsim.sim import MAX_ROBOTS
    done = {(*cell(r), int(r.get("round") or 0)) for r in rows}
    for round_ in range(args.repeat):
        for world in args.worlds.split(","):
            for robots in (int(t) for t in args.teams.split(",")):
                if (world, robots, args.time, args.voxel, round_) in done:
                    continue
                if robots > MAX_ROBOTS:
                    print(f"{world} {robots} robots: skipped (at most {MAX_ROBOTS})", flush=True)
                    continue
                out = subprocess.run([sys.executable, __file__, "--one", world, str(robots), str(args.time),
                                      str(args.voxel)], capture_output=True, text=True)
                if out.returncode:
                    print(f"{world} {robots} robots: failed\n{out.stderr[-2000:]}", flush=True)
                    continue
                row = {**json.loads(out.stdout.strip().splitlines()[-1]), "round": round_}
                print(" ".join(f"{k}={row[k]}" for k in COLUMNS), flush=True)
                rows.append(row)
                write_rows(args.out, rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--worlds", default="lab,hall,floor,floor50x30")
    ap.add_argument("--teams", default="1,2,4,8,16")
    ap.add_argument("--time", type=float, default=120.0, help="simulated seconds a mission runs at most")
    ap.add_argument("--voxel", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=1, help="rounds of the sweep: each cell runs this many times")
    ap.add_argument("--out", type=Path, default=RESULTS / "scale.csv")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--one", nargs=4, metavar=("WORLD", "ROBOTS", "TIME", "VOXEL"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat must be at least 1, got {args.repeat}")
    if args.one:
        print(json.dumps(run_one(args.one[0], int(args.one[1]), float(args.one[2]), float(args.one[3]))))
        return
    rows = read_rows(args.out)
    if not args.plot_only:
        sweep(rows, args)
    if rows:
        for note in plot(rows, args.out.with_suffix(".png")):
            print(note)


if __name__ == "__main__":
    main()
