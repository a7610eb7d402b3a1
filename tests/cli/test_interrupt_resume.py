"""Ctrl-C, kill -9 and --resume of `entromap mission`, against the real command in a subprocess."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cli.main import main
from entromap import VoxelMap
from labsim.mission.checkpoint import CHECKPOINT
from labsim.mission.interrupt import ARMED_LINE
from labsim.mission.outputs import OUTPUT_FILES
from labsim.mission.runner import WALL_CLOCK_FIELDS

ENTROMAP = Path(sys.executable).with_name("entromap")
TIMEOUT_S = 240


def _launch(out: Path, *args, config: str = "", max_time: int = 300):
    cfg = out.parent / f"{out.name}.toml"
    cfg.write_text(config)
    return subprocess.Popen([str(ENTROMAP), "mission", "--sensor", "raycast", "--world", "lab", "--out", str(out),
                             "--max-time", str(max_time), "--config", str(cfg), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "ENTROMAP_SAY_CTRL_C": "1"})


def _wait_for(proc, condition, what):
    t0 = time.monotonic()
    while not condition():
        assert proc.poll() is None, f"the mission ended before {what}: {proc.communicate()}"
        assert time.monotonic() - t0 < TIMEOUT_S, f"no {what} after {TIMEOUT_S} s"
        time.sleep(0.01)


def _assert_complete(out: Path, robots: int = 2) -> dict:
    names = {p.name for p in out.iterdir()}
    assert set(OUTPUT_FILES) | {f"robot{i}_map.npz" for i in range(robots)} == names
    VoxelMap.load(out / "map.npz")
    return json.loads((out / "summary.json").read_text())


def _staging(out: Path):
    return [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.partial-") and p.is_dir()]


@pytest.mark.slow
@pytest.mark.parametrize("moment", ["imports", "first-cycle", "after-a-checkpoint", "writing"])
def test_ctrl_c_always_leaves_complete_outputs(tmp_path, moment):
    """SIGINT (twice while the outputs are written) at a moment of the mission: the outputs are complete,
    the summary says the mission was interrupted (unless it had already ended), the exit code is 130."""
    out = tmp_path / "run"
    proc = _launch(out, config="checkpoint_interval_s = 30.0\n", max_time=120 if moment == "writing" else 600)
    if moment == "imports":      # Ctrl-C is a request from here on; the options' choices are importing the libraries
        line = proc.stderr.readline()
        assert line.strip() == ARMED_LINE, line + proc.stderr.read()
    elif moment == "first-cycle":
        _wait_for(proc, lambda: out.is_dir(), "output folder")     # made once the first cycle is due
    elif moment == "after-a-checkpoint":
        _wait_for(proc, lambda: (out / CHECKPOINT).exists(), "checkpoint")
    else:
        _wait_for(proc, lambda: any((d / "summary.json").exists() for d in _staging(out)), "outputs being written")
    proc.send_signal(signal.SIGINT)
    if moment == "writing":
        time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "Aborted" not in stderr
    summary = _assert_complete(out)
    if moment == "writing":       # the mission had ended when the signal came: its summary says how
        assert summary["stop_reason"] == "time_limit"
    else:
        assert summary["stop_reason"] == "interrupted"
        assert summary["mission_time_s"] < 600
    assert not _staging(out)
    assert f"outputs in {out}" in stdout


@pytest.mark.slow
def test_kill_9_leaves_a_checkpoint_and_resume_finishes_the_same_mission(tmp_path):
    config = "checkpoint_interval_s = 60.0\n"
    out = tmp_path / "killed"
    proc = _launch(out, config=config)
    _wait_for(proc, lambda: (out / CHECKPOINT).exists(), "checkpoint")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    team = VoxelMap.load(out / CHECKPOINT)              # the checkpoint is a map file of the team map
    assert len(team) > 0
    info = CliRunner().invoke(main, ["info", str(out / CHECKPOINT)])
    assert info.exit_code == 0 and "observed" in info.output

    resumed = subprocess.run([str(ENTROMAP), "mission", "--resume", str(out), "--quiet"], capture_output=True,
                             text=True, timeout=TIMEOUT_S)
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed from t = " in resumed.stdout
    summary = _assert_complete(out)
    assert len(summary["resumed_from_s"]) == 1 and 60 <= summary["resumed_from_s"][0] < 300

    whole = tmp_path / "whole"
    proc = _launch(whole, "--quiet", config=config)
    assert proc.wait(timeout=TIMEOUT_S) == 0, proc.communicate()
    reference = _assert_complete(whole)
    skip = (*WALL_CLOCK_FIELDS, "resumed_from_s")
    assert {k: v for k, v in summary.items() if k not in skip} == {k: v for k, v in reference.items() if k not in skip}
    assert (out / "entropy.csv").read_bytes() == (whole / "entropy.csv").read_bytes()
    a, b = VoxelMap.load(out / "map.npz"), VoxelMap.load(whole / "map.npz")
    assert np.array_equal(a.occupied_centres(), b.occupied_centres()) and a.entropy() == b.entropy()


def _finished(d: Path):
    d.mkdir()
    (d / "summary.json").write_text("{}")
    (d / CHECKPOINT).write_bytes(b"")


def _garbage(d: Path):
    d.mkdir()
    (d / CHECKPOINT).write_bytes(b"PK\x03\x04 not really a zip")


def _plain_map(d: Path):
    d.mkdir()
    VoxelMap(0.1, 8, ((0, 0, 0), (1, 1, 1))).save(d / CHECKPOINT)


@pytest.mark.parametrize("make, args, message", [
    (lambda d: None, [], "no such folder"),
    (lambda d: d.mkdir(), [], "holds no checkpoint.npz"),
    (_finished, [], "has finished"),
    (_garbage, [], "is not a readable archive"),
    (_plain_map, [], "'state'"),
    (_garbage, ["--robots", "3"], "--resume takes every setting from the checkpoint"),
    (_garbage, ["--deploy", "entrance"], "drop --deploy"),
])
def test_bad_resume_folders_are_one_line_errors(tmp_path, make, args, message):
    d = tmp_path / "run"
    make(d)
    before = sorted(p.name for p in d.iterdir()) if d.exists() else None
    result = CliRunner().invoke(main, ["mission", "--resume", str(d), *args])
    errors = [line for line in result.output.splitlines() if line.startswith("Error: ")]
    assert result.exit_code != 0 and "Traceback" not in result.output
    assert len(errors) == 1 and message in errors[0]          # one line (a usage error adds the usage above it)
    assert (sorted(p.name for p in d.iterdir()) if d.exists() else None) == before


def test_a_new_mission_refuses_a_folder_holding_a_checkpoint(tmp_path):
    _plain_map(tmp_path / "run")
    result = CliRunner().invoke(main, ["mission", "--sensor", "raycast", "--out", str(tmp_path / "run")])
    assert result.exit_code == 1 and "--resume" in result.output
