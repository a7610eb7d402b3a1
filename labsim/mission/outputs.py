"""Everything a mission leaves in its output folder, written all-or-nothing."""
from __future__ import annotations

import contextlib
import csv
import json
import os
import shutil
import tempfile
from pathlib import Path

import tomli_w

import entromap.io
from entromap.explore.trace import SELECTION_COLUMNS
from entromap.io.atomic import clean_stale, current_umask, staging_prefix
from entromap.io.lock import LOCK, folder_lock
from entromap.validate import shorten
from labsim.mission.checkpoint import CHECKPOINT
from labsim.mission.html_report import write_report

OUTPUT_FILES = ("summary.json", "entropy.csv", "config.toml", "map.npz", "map.ply", "map.wrl",
                "entropy.png", "mission.png", "report.html")
"""The files every mission leaves (besides ``robot<i>_map.npz``): what tools reading a run may rely on."""
SELECTIONS = "selections.csv"
"""Written too when the mission was traced (``MissionRunner(trace=True)``, ``entromap mission --trace``)."""


def check_output_dir(out_dir, checkpoint_ok: bool = False) -> Path:
    """The output folder must be new or empty (or hold only the mission's checkpoint, with
    ``checkpoint_ok``), and its parent must exist and take a new folder (ValueError otherwise):
    checked before a mission, so a mission is never run for nothing."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"output folder {out} exists and is not a folder")
    if out.exists():
        clean_stale(out)          # a checkpoint's staging file left by a killed mission
        names = {p.name for p in out.iterdir()} - {LOCK}
        if names == {CHECKPOINT} and not checkpoint_ok:
            raise ValueError(f"output folder {out} holds the checkpoint of an unfinished mission: continue it "
                             f"with `entromap mission --resume {out}`, or give another --out")
        if names - {CHECKPOINT}:
            raise ValueError(f"output folder {out} exists and is not empty (it holds {_listed(names)})")
    if not out.parent.is_dir():
        raise ValueError(f"cannot create {out}: folder {out.parent} does not exist")
    try:   # the staging folder write_outputs makes, with a file in it: read-only, full or /proc fail here
        probe = Path(tempfile.mkdtemp(prefix=staging_prefix(out), dir=out.parent))
        try:
            (probe / "probe").write_bytes(b"\0" * 4096)
        finally:
            shutil.rmtree(probe, ignore_errors=True)
    except OSError as exc:
        raise ValueError(f"cannot write into {out.parent}: {exc.strerror or exc}") from None
    return out


@contextlib.contextmanager
def claimed_output_dir(out_dir, checkpoint_ok: bool = False):
    """The output folder, checked (:func:`check_output_dir`) and locked for the ``with`` block
    (:func:`entromap.io.lock.folder_lock`: a second run on it fails at once), checked again under the lock."""
    check_output_dir(out_dir, checkpoint_ok)
    with folder_lock(out_dir) as out:
        yield check_output_dir(out, checkpoint_ok)


def write_outputs(result, out_dir, world_bounds) -> Path:
    """Write every output into a staging folder beside ``out_dir``, then rename it into place (replacing
    the mission's checkpoint, which is kept until the outputs are there). A folder that meanwhile received
    files of someone else's is left as it is (ValueError naming them and the checkpoint that survives)."""
    out = Path(out_dir)
    stray = {p.name for p in out.iterdir()} - {CHECKPOINT, LOCK} if out.is_dir() else set()
    if stray:
        survives = (f"its checkpoint {out / CHECKPOINT} survives: move those out of the folder and continue "
                    f"with `entromap mission --resume {out}`") if (out / CHECKPOINT).is_file() else \
            "it holds no checkpoint to resume from: move those out and run the mission again"
        raise ValueError(f"the mission's outputs are not written: output folder {shorten(out)} received "
                         f"{_listed(stray)} while it ran; {survives}")
    out = check_output_dir(out_dir, checkpoint_ok=True)
    clean_stale(out.parent)
    stage = Path(tempfile.mkdtemp(prefix=staging_prefix(out), dir=out.parent))
    aside = None
    try:
        _write_all(result, stage, world_bounds, out.name)
        os.chmod(stage, 0o777 & ~current_umask())
        if out.exists() and any(out.iterdir()):
            aside = out.parent / f"{staging_prefix(out)}checkpoint"
            os.rename(out, aside)
        elif out.exists():
            out.rmdir()
        os.replace(stage, out)
    except BaseException as exc:
        if aside is not None and not out.exists():
            os.rename(aside, out)
        shutil.rmtree(stage, ignore_errors=True)
        if isinstance(exc, OSError) and not (exc.filename and Path(exc.filename).parent != stage):
            named = out / Path(exc.filename).name if exc.filename else out     # the output, not its staging name
            raise OSError(exc.errno, exc.strerror, str(named)) from exc
        raise
    if aside is not None:
        shutil.rmtree(aside, ignore_errors=True)
    return out


def _listed(names) -> str:
    """A few of the file names ``names``, shortened, for a message."""
    shown = sorted(names)[:3]
    return ", ".join(shorten(n, 60) for n in shown) + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def _write_all(result, d: Path, world_bounds, name: str) -> None:
    cfg = result.config
    try:
        summary = json.dumps(result.summary, indent=2, allow_nan=False)
    except ValueError:
        raise ValueError("the mission's summary holds a figure that is not finite; summary.json is not written") \
            from None
    (d / "summary.json").write_text(summary + "\n")
    with open(d / "entropy.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "team_entropy_bits", *[f"robot{i}_entropy_bits" for i in range(cfg.robots)]])
        w.writerows(result.entropy_rows)
    if result.selections is not None:
        with open(d / SELECTIONS, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(SELECTION_COLUMNS)
            w.writerows(result.selections)
    (d / "config.toml").write_text(tomli_w.dumps(cfg.to_dict()))
    result.team_map.save(d / "map.npz")
    entromap.io.export(result.team_map, d / "map.ply")
    entromap.io.export(result.team_map, d / "map.wrl")
    for i, m in enumerate(result.robot_maps):
        m.save(d / f"robot{i}_map.npz")
    from labsim.mission.plots import entropy_plot, mission_plot    # matplotlib only once figures are drawn
    entropy_plot(result.entropy_rows, cfg.robots, d / "entropy.png",
                 title=f"{cfg.robots} robot(s), {cfg.strategy}, {cfg.sensor}, seed {cfg.seed}",
                 stop_fraction=cfg.stop_entropy_fraction)
    mission_plot(result.snapshots, world_bounds, d / "mission.png", result.footprint,
                 title=f"{name}: {cfg.robots} robot(s), {cfg.strategy}, {cfg.sensor} sensor, seed {cfg.seed}")
    write_report(d, name=name)
