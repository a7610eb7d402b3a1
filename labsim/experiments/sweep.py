"""A sweep runs every (strategy, team size, seed) mission; runs are independent, so it distributes them.

Each finished run is stored as ``DIR/runs/<strategy>-<n>r-s<seed>.json`` the
moment it ends, with the hash of its whole resolved configuration, so an
interrupted sweep resumes from the runs already there; a stored run is reused
only when its hash matches, and a folder holding results of other settings is
refused (``force`` reruns them instead). A run that raises is recorded with its
error and the sweep goes on; it is retried on the next sweep. A run stopped by
Ctrl-C is no result: it is not stored, and the interrupt stops the sweep. The
engine (a local process pool, or Ray when given an address) only changes where
runs execute: each run depends on its configuration alone.
"""
from __future__ import annotations

import hashlib
import json
import math
import multiprocessing
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from entromap.cores import shared_among
from entromap.determinism import numpy_kernel_env
from entromap.explore.selection import STRATEGIES
from entromap.io.atomic import atomic_path
from entromap.io.files import read_text
from labsim.experiments.grid import FULL_SEEDS, FULL_TEAMS, SEEDS, TEAMS, Grid
from labsim.mission.config import DEFAULT_STRATEGY, MissionConfig, config_from_dict
from labsim.mission.preflight import check_mission

PER_RUN = ("strategy", "robots", "seed")
"""The settings a sweep varies; every other one is the folder's."""
RUN_WALL_S = {"raycast": 5.0, "stereo": 15.0}
"""A lab run's typical wall time by sensor, s, for the estimate before a sweep whose folder holds no
finished runs yet: 100 lab ray-cast runs to 0.5 H0 took 3.8-6.2 s each, two at a time on two cores
(benchmarks/results/sweep_lab_100.csv); the default stereo mission about 13 s alone. A larger world
takes longer in proportion to its floor (:func:`_floor_scale`); the bar's ETA then follows the actual pace."""
LAB_FLOOR_M2 = 4.1 * 4.4
"""The lab's floor, the world of :data:`RUN_WALL_S`."""


def default_grid(full: bool = False) -> Grid:
    """The sweep of ``entromap compare`` given no grid: the mission's default strategy, its
    uncoordinated twin and the paper's pair over :data:`~labsim.experiments.grid.TEAMS` and
    ``SEEDS`` (minutes); or with ``full`` every registered strategy (the default first) over
    ``FULL_TEAMS`` and ``FULL_SEEDS`` (hours)."""
    if full:
        return Grid((DEFAULT_STRATEGY, *(s for s in STRATEGIES if s != DEFAULT_STRATEGY)), FULL_TEAMS, FULL_SEEDS)
    quick = (DEFAULT_STRATEGY, f"{DEFAULT_STRATEGY}-uncoordinated", "coordinated", "uncoordinated")
    return Grid(tuple(s for s in dict.fromkeys(quick) if s in STRATEGIES), TEAMS, SEEDS)


@dataclass(frozen=True)
class RunKey:
    strategy: str
    robots: int
    seed: int

    @property
    def name(self) -> str:
        return f"{self.strategy}-{self.robots}r-s{self.seed}"


def config_hash(config: dict) -> str:
    """SHA-256 of the resolved configuration (as dumped to config.toml), in canonical JSON."""
    return hashlib.sha256(json.dumps(config, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def plan(base: MissionConfig, strategies, robots, seeds: int) -> list[tuple[RunKey, dict]]:
    """Every combination, each with its full configuration as a plain dict (validated here, with
    its world: a team size the world has no start poses for is an error before any run)."""
    runs = []
    for n in robots:
        check_mission(base.with_options(robots=n))
        for strategy in strategies:
            for seed in range(seeds):
                cfg = base.with_options(strategy=strategy, robots=n, seed=seed)
                runs.append((RunKey(strategy, n, seed), cfg.to_dict()))
    return runs


def run_one(key: RunKey, config: dict) -> dict:
    """Run one mission and return its record; exceptions become a failed record, Ctrl-C stops."""
    from labsim.mission.runner import MissionRunner

    record = {"strategy": key.strategy, "robots": key.robots, "seed": key.seed,
              "config_hash": config_hash(config), "config": config}
    try:
        result = MissionRunner(config_from_dict(config, key.name)).run()
    except Exception as exc:   # a failed run is data, not a reason to stop the sweep
        if isinstance(exc.__context__, KeyboardInterrupt):    # Ctrl-C surfacing through a compiled kernel
            raise KeyboardInterrupt from exc
        return {**record, "status": "failed", "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc()}
    if result.summary["stop_reason"] == "interrupted":
        raise KeyboardInterrupt(f"run {key.name} was interrupted")
    entropy = [[row[0], row[1]] for row in result.entropy_rows]
    return {**record, "status": "ok", "summary": result.summary, "entropy": entropy}


def run_sweep(runs, out_dir: Path, workers: int = 1, ray_address: str | None = None, on_record=None,
              force: bool = False) -> list[dict]:
    """Run what ``out_dir/runs`` does not already hold; returns every record in plan order.

    Raises ValueError when a stored run file is damaged, or (unless ``force``) when the folder
    holds results made with other settings; KeyboardInterrupt when interrupted, and OSError when a
    record cannot be stored, after stopping every worker (the runs finished until then are stored).
    """
    store = out_dir / "runs"
    stored = stored_records(store)
    if not force:
        _check_settings(out_dir, runs, stored)
    done = _reusable(runs, stored)
    todo = [(k, c) for k, c in runs if k not in done]
    store.mkdir(parents=True, exist_ok=True)

    def keep(key, record):
        _write_json(store / f"{key.name}.json", record)
        done[key] = record
        if on_record:
            on_record(key, record)

    if ray_address:
        _run_ray(todo, ray_address, keep)
    elif workers <= 1:
        for key, cfg in todo:
            keep(key, run_one(key, cfg))
    else:
        pool = ProcessPoolExecutor(max_workers=workers, **shared_among(workers))
        try:
            futures = {pool.submit(run_one, key, cfg): key for key, cfg in todo}
            for fut in as_completed(futures):
                keep(futures[fut], fut.result())
        except BaseException:         # Ctrl-C, or a record that could not be stored (a full disk)
            for child in multiprocessing.active_children():   # the pool's workers: their runs are lost anyway
                child.terminate()
            # then wait for the pool's manager thread, which sees its workers gone and ends at once: left
            # running, it races Python's exit hook for its wake-up pipe (an OSError printed at exit)
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown()
    return [done[key] for key, _ in runs]


def estimate(runs, out_dir: Path, workers: int) -> tuple[int, float, str]:
    """Before a sweep: how many of ``runs`` are still to run, roughly how long they take (wall s, on
    ``workers`` side by side), and where that pace comes from: the finished runs of ``out_dir`` (same
    team size first), or :data:`RUN_WALL_S`. Raises ValueError as :func:`run_sweep` does for a
    damaged run file."""
    stored = stored_records(out_dir / "runs")
    done = _reusable(runs, stored)
    todo = [(k, c) for k, c in runs if k not in done]
    walls = {}
    for rec in stored.values():
        wall = rec.get("summary", {}).get("wall_time_s") if rec["status"] == "ok" else None
        if _is_number(wall):
            walls.setdefault(rec["robots"], []).append(wall)
    every = [w for ws in walls.values() for w in ws]
    total, scales = 0.0, {}
    for key, cfg in todo:
        seen = walls.get(key.robots) or every
        total += sum(seen) / len(seen) if seen else \
            RUN_WALL_S.get(cfg["sensor"], max(RUN_WALL_S.values())) * _floor_scale(cfg["world"], scales)
    source = f"the pace of the {len(every)} finished runs in {out_dir}" if every else \
        "a typical run's pace for the world's floor (the bar's ETA then follows the actual one)"
    return len(todo), total / max(1, min(workers, len(todo))), source


def _floor_scale(world: str, scales: dict) -> float:
    """How many labs' floors ``world`` holds (at least one), remembered in ``scales``: the views a team
    takes, and so a mission's cycles whatever the team's size, grow with the floor it explores."""
    if world not in scales:
        from labsim.world import load_world

        (x0, y0, _), (x1, y1, _) = load_world(world).bounds
        scales[world] = max(1.0, float((x1 - x0) * (y1 - y0)) / LAB_FLOOR_M2)
    return scales[world]


def _reusable(runs, stored: dict) -> dict:
    """The runs ``stored`` already holds a result of, made with the same configuration."""
    done = {}
    for key, cfg in runs:
        rec = stored.get(f"{key.name}.json")
        if rec is not None and rec["status"] == "ok" and rec["config_hash"] == config_hash(cfg):
            done[key] = rec
    return done


def stored_records(store: Path) -> dict[str, dict]:
    """Every run file in ``store`` by file name, each checked (ValueError naming a damaged one)."""
    if not store.exists():
        return {}
    records = {}
    for path in sorted(store.glob("*.json")):
        try:
            record = json.loads(read_text(path, "run file"))
            problem = _record_problem(record) or _identity_problem(record, path.name)
        except (ValueError, OSError) as exc:     # json's errors are ValueErrors
            problem = f"{type(exc).__name__}: {exc}"
        if problem:
            raise ValueError(f"run file {path} is damaged ({problem}); delete it to run that mission again")
        records[path.name] = record
    return records


def _record_problem(rec) -> str | None:
    """What makes ``rec`` not a run record as :func:`run_one` writes it, or None."""
    if not isinstance(rec, dict):
        return f"expected a JSON object, got {type(rec).__name__}"
    want = {"strategy": str, "robots": int, "seed": int, "status": str, "config_hash": str, "config": dict}
    for name, tp in want.items():
        if not isinstance(rec.get(name), tp) or isinstance(rec.get(name), bool):
            return f"{name!r} is missing or not a {tp.__name__}"
    if rec["status"] == "failed":
        return None if isinstance(rec.get("error"), str) else "a failed run without its 'error' text"
    if rec["status"] != "ok":
        return f"unknown status {rec['status']!r}"
    s = rec.get("summary")
    if not isinstance(s, dict):
        return "'summary' is missing"
    nums = [s.get(k) for k in ("mission_time_s", "final_entropy_fraction")]
    maybe = [s.get(k) for k in ("overlap_rate", "workload_cv", "wall_time_s")]
    acc, times, dist, msgs = (s.get(k) for k in ("accuracy", "time_to_entropy_fraction_s", "distance_m", "messages"))
    if not (isinstance(acc, dict) and isinstance(times, dict) and isinstance(dist, dict) and isinstance(msgs, dict)):
        return "summary lacks accuracy, time_to_entropy_fraction_s, distance_m or messages"
    free = [v for k, v in s.items() if k.startswith("time_to_") and k.endswith("_free_observed_s")]
    maybe += [acc.get(k) for k in ("observed_free_share", "occupied_precision", "occupied_recall")]
    maybe += [*times.values(), *free]
    nums += list(dist.values())
    counts = [c.get(k) if isinstance(c, dict) else None for robot in msgs.values()
              for c in (robot.values() if isinstance(robot, dict) else [None]) for k in ("count", "bytes")]
    if not free or not isinstance(s.get("stop_reason"), str):
        return "summary lacks stop_reason or the free-volume time"
    if not all(_is_number(v) for v in nums) or not all(v is None or _is_number(v) for v in maybe):
        return "a summary figure is not a number"
    if not all(isinstance(c, int) for c in counts):
        return "message counts are not integers"
    entropy = rec.get("entropy")
    if not isinstance(entropy, list) or not all(isinstance(r, list) and len(r) == 2 and all(map(_is_number, r))
                                                for r in entropy):
        return "'entropy' is not a list of [time, bits] pairs"
    return None


def _identity_problem(rec: dict, file_name: str) -> str | None:
    """What makes a well-formed record not the run its file name and its configuration say, or None."""
    key = RunKey(rec["strategy"], rec["robots"], rec["seed"])
    if f"{key.name}.json" != file_name:
        return f"it records run {key.name}"
    if rec["config_hash"] != config_hash(rec["config"]):
        return "its configuration does not match its config_hash"
    stored = {k: rec["config"].get(k) for k in PER_RUN}
    if stored != {k: getattr(key, k) for k in PER_RUN}:
        return f"its configuration is that of {stored}"
    if rec["status"] != "ok":
        return None
    s, limit = rec["summary"], rec["config"].get("max_time_s")
    figures = [("mission_time_s", s["mission_time_s"], 0, limit if _is_number(limit) else None),
               ("final_entropy_fraction", s["final_entropy_fraction"], 0, 1),
               ("wall_time_s", s.get("wall_time_s"), 0, None), ("overlap_rate", s.get("overlap_rate"), 0, None),
               ("workload_cv", s.get("workload_cv"), 0, None),
               *((f"accuracy.{k}", v, 0, 1) for k, v in s["accuracy"].items() if k.endswith(("share", "precision",
                                                                                             "recall"))),
               *((f"distance_m.{k}", v, 0, None) for k, v in s["distance_m"].items()),
               *((f"time_to_entropy_fraction_s.{k}", v, 0, None) for k, v in s["time_to_entropy_fraction_s"].items()),
               *((k, v, 0, None) for k, v in s.items() if k.startswith("time_to_") and k.endswith("_free_observed_s")),
               *(("entropy", v, 0, None) for row in rec["entropy"] for v in row)]
    for name, v, lo, hi in figures:
        if v is not None and (not _is_number(v) or v < lo or (hi is not None and v > hi)):
            return f"{name} is {v!r}, outside [{lo}, {'inf' if hi is None else hi}]"
    counts = [c[k] for robot in s["messages"].values() for c in robot.values() for k in ("count", "bytes")]
    if min(counts, default=0) < 0:
        return "a message count is negative"
    return None


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_settings(out_dir: Path, runs, stored: dict) -> None:
    """Refuse a folder whose results were made with settings other than this sweep's."""
    if not runs:
        return
    ours = _shared(runs[0][1])
    for name, rec in stored.items():
        if rec["status"] != "ok":
            continue      # not a result: it is rerun and replaced
        theirs = _shared(rec["config"])
        if theirs != ours:
            diff = sorted(k for k in ours.keys() | theirs.keys() if ours.get(k) != theirs.get(k))
            shown = ", ".join(f"{k} {theirs.get(k)!r} -> {ours.get(k)!r}" for k in diff[:4])
            raise ValueError(f"{out_dir} holds runs made with other settings ({name}: {shown}"
                             f"{', ...' if len(diff) > 4 else ''}); use another --out, or --force to rerun them")


def _shared(config: dict) -> dict:
    """The configuration's settings other than the per-run ones, flattened to dotted names."""
    flat = {}

    def walk(d, prefix):
        for k, v in d.items():
            if isinstance(v, dict):
                walk(v, f"{prefix}{k}.")
            elif prefix or k not in PER_RUN:
                flat[f"{prefix}{k}"] = v
    walk(config, "")
    return flat


def _run_ray(todo, address: str, keep) -> None:
    try:
        import ray
    except ImportError:
        raise ValueError("--ray-address needs Ray: pip install 'entromap[ray]'") from None
    ray.init(address=None if address == "local" else address, ignore_reinit_error=True,
             include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": numpy_kernel_env()})
    remote = ray.remote(run_one)
    pending = {remote.remote(key, cfg): key for key, cfg in todo}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                keep(pending.pop(ref), ray.get(ref))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise


def _write_json(path: Path, record: dict) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(record, allow_nan=False))
