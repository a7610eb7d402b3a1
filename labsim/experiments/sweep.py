"""A sweep runs every (strategy, team size, seed) mission; runs are independent, so it distributes them.

Each finished run is stored as ``DIR/runs/<strategy>-<n>r-s<seed>.json`` the
moment it ends, so an interrupted sweep resumes from the runs already there.
A run that raises is recorded with its error and the sweep goes on. The
engine (a local process pool, or Ray when given an address) only changes
where runs execute: each run depends on its configuration alone.
"""
from __future__ import annotations

import json
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from entromap.io.atomic import atomic_path
from labsim.mission.config import MissionConfig, config_from_dict


@dataclass(frozen=True)
class RunKey:
    strategy: str
    robots: int
    seed: int

    @property
    def name(self) -> str:
        return f"{self.strategy}-{self.robots}r-s{self.seed}"


def plan(base: MissionConfig, strategies, robots, seeds: int) -> list[tuple[RunKey, dict]]:
    """Every combination, each with its full configuration as a plain dict (validated here)."""
    runs = []
    for n in robots:
        for strategy in strategies:
            for seed in range(seeds):
                cfg = base.with_options(strategy=strategy, robots=n, seed=seed)
                runs.append((RunKey(strategy, n, seed), cfg.to_dict()))
    return runs


def run_one(key: RunKey, config: dict) -> dict:
    """Run one mission and return its record; exceptions become a failed record."""
    from labsim.mission.runner import MissionRunner

    record = {"strategy": key.strategy, "robots": key.robots, "seed": key.seed}
    try:
        result = MissionRunner(config_from_dict(config, key.name)).run()
    except Exception as exc:   # a failed run is data, not a reason to stop the sweep
        return {**record, "status": "failed", "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc()}
    entropy = [[row[0], row[1]] for row in result.entropy_rows]
    return {**record, "status": "ok", "summary": result.summary, "entropy": entropy}


def run_sweep(runs, out_dir: Path, workers: int = 1, ray_address: str | None = None, on_record=None) -> list[dict]:
    """Run what is not already in ``out_dir/runs``; returns every record in plan order."""
    store = out_dir / "runs"
    store.mkdir(parents=True, exist_ok=True)
    done = {}
    for key, _ in runs:
        path = store / f"{key.name}.json"
        if path.exists():
            done[key] = json.loads(path.read_text())
    todo = [(k, c) for k, c in runs if k not in done]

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
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(run_one, key, cfg): key for key, cfg in todo}
            for fut in as_completed(futures):
                keep(futures[fut], fut.result())
    return [done[key] for key, _ in runs]


def _run_ray(todo, address: str, keep) -> None:
    try:
        import ray
    except ImportError:
        raise ValueError("--ray-address needs Ray: pip install 'entromap[ray]'") from None
    ray.init(address=None if address == "local" else address, ignore_reinit_error=True,
             include_dashboard=False, log_to_driver=False)
    remote = ray.remote(run_one)
    pending = {remote.remote(key, cfg): key for key, cfg in todo}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            keep(pending.pop(ref), ray.get(ref))


def _write_json(path: Path, record: dict) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(record))
