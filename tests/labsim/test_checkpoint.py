"""Periodic checkpoints of a running mission, and missions resumed from them."""
import io
import json
import math
import zipfile

import numpy as np
import pytest

from entromap import VoxelMap
from labsim.mission.checkpoint import CHECKPOINT, load_checkpoint
from labsim.mission.config import MissionConfig
from labsim.mission.runner import WALL_CLOCK_FIELDS, MissionRunner
from labsim.trajectory import Trajectory

SHORT = MissionConfig(sensor="raycast", max_time_s=130.0, checkpoint_interval_s=60.0)


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """A short mission with checkpoints every simulated minute; its folder keeps the last one."""
    out = tmp_path_factory.mktemp("ck") / "run"
    return out, MissionRunner(SHORT, out_dir=out).run()


def _comparable(summary):
    return json.dumps({k: v for k, v in summary.items() if k not in (*WALL_CLOCK_FIELDS, "resumed_from_s")},
                      sort_keys=True)


@pytest.mark.slow
def test_the_last_checkpoint_is_a_loadable_team_map_with_the_mission_state(checkpointed):
    out, result = checkpointed
    assert [p.name for p in out.iterdir()] == [CHECKPOINT]
    state = load_checkpoint(out / CHECKPOINT)
    assert 120.0 <= state["time_s"] <= SHORT.max_time_s           # the last minute mark passed
    assert state["next_checkpoint_s"] == 180.0
    team = VoxelMap.load(out / CHECKPOINT)
    assert 0 < len(team) <= len(result.team_map)
    assert team.entropy() >= result.team_map.entropy()
    members = zipfile.ZipFile(out / CHECKPOINT).namelist()
    assert {"robot0_keys.npy", "robot1_keys.npy", "own1_counts.npy", "bus.npy", "state.npy"} <= set(members)
    assert len(state["robots"]) == 2 and all(len(r["keyframes"]) > 1 for r in state["robots"])


@pytest.mark.slow
def test_a_resumed_mission_ends_exactly_as_the_uninterrupted_one(checkpointed):
    out, result = checkpointed
    runner = MissionRunner.resume(out)
    assert runner.config == SHORT
    resumed = runner.run()
    assert resumed.summary["resumed_from_s"] == [load_checkpoint(out / CHECKPOINT)["time_s"]]
    assert _comparable(resumed.summary) == _comparable(result.summary)
    assert resumed.entropy_rows == result.entropy_rows
    for a, b in zip([resumed.team_map, *resumed.robot_maps], [result.team_map, *result.robot_maps]):
        assert all(np.array_equal(a.arrays()[name], b.arrays()[name]) for name in ("keys", "counts"))
    assert [l.path for l in resumed.logs] == [l.path for l in result.logs]
    assert len(resumed.snapshots) == len(result.snapshots)


@pytest.mark.slow     # a (3 s) mission
def test_no_folder_or_interval_zero_writes_no_checkpoint(tmp_path):
    cfg = MissionConfig(sensor="raycast", max_time_s=3.0, checkpoint_interval_s=0.0)
    MissionRunner(cfg, out_dir=tmp_path / "run").run()
    assert not (tmp_path / "run").exists()
    with pytest.raises(ValueError, match="checkpoint_interval_s"):
        MissionConfig(checkpoint_interval_s=-1.0)


@pytest.mark.slow
def test_damaged_checkpoints_are_value_errors(checkpointed, tmp_path):
    out, _ = checkpointed
    raw = (out / CHECKPOINT).read_bytes()
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / CHECKPOINT).write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ValueError, match="checkpoint.npz"):
        MissionRunner.resume(bad)
    # a checkpoint whose configuration has another team size than its stored robots
    state = load_checkpoint(out / CHECKPOINT)
    state["config"]["robots"] = 1
    _with_state(out / CHECKPOINT, bad / CHECKPOINT, state)
    with pytest.raises(ValueError, match="checkpoint.npz is corrupt: .*robot"):
        MissionRunner.resume(bad).run()


def _with_state(src_path, dst_path, state) -> None:
    """Copy the checkpoint ``src_path`` to ``dst_path`` with another JSON state."""
    state = {k: v for k, v in state.items() if k != "path"}
    with zipfile.ZipFile(src_path) as src, zipfile.ZipFile(dst_path, "w") as dst:
        for name in src.namelist():
            if name != "state.npy":
                dst.writestr(name, src.read(name))
        buf = io.BytesIO()
        np.save(buf, np.frombuffer(json.dumps(state).encode(), dtype=np.uint8))
        dst.writestr("state.npy", buf.getvalue())


TAMPERED = {   # an edit of the state, and what the refusal says
    "time_s NaN": (lambda s: s.update(time_s=math.nan), "time_s must be the first event's time"),
    "seed edited": (lambda s: s["config"].update(seed=s["config"]["seed"] + 1), "random stream is not one of seed"),
    "events emptied": (lambda s: s.update(events=[]), "events is empty"),
    "event time infinite": (lambda s: s["events"][0].__setitem__(0, math.inf), "events[0] time must be a finite"),
    "robot scheduled twice": (lambda s: s["events"].append(list(s["events"][0])), "schedules a robot twice"),
    "wall time negative": (lambda s: s.update(wall_s=-1.0), "wall_s must be"),
    "entropy row cut": (lambda s: s["rows"][0].pop(), "rows[0] must be"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(TAMPERED))
def test_a_tampered_checkpoint_is_refused_before_the_resume(checkpointed, tmp_path, case):
    """Validated like a configuration: else NaN reached summary.json, an edited seed resumed under the
    wrong label, and emptied events ended the mission as all_done."""
    out, _ = checkpointed
    edit, problem = TAMPERED[case]
    state = load_checkpoint(out / CHECKPOINT)
    edit(state)
    _with_state(out / CHECKPOINT, tmp_path / CHECKPOINT, state)
    with pytest.raises(ValueError, match=f"{CHECKPOINT} is corrupt: ") as caught:
        MissionRunner.resume(tmp_path)
    assert problem in str(caught.value)


def test_trajectory_keyframes_round_trip():
    traj = Trajectory(0.0, (0.0, 0.0, 3.0))
    traj.append(1.0, 0.5, 0.0, -3.0)            # a short turn across ±π
    traj.append(2.0, 1.0, 0.2, 1.0)
    back = Trajectory.from_keyframes(traj.keyframes())
    times = np.linspace(-1, 3, 41)
    assert np.array_equal(back.poses_at(times), traj.poses_at(times))
    assert back.waypoints() == traj.waypoints()
    with pytest.raises(ValueError, match="time order"):
        Trajectory.from_keyframes([[1.0, 0, 0, 0], [0.5, 0, 0, 0]])


def test_the_checkpoint_knows_every_piece_of_mission_state():
    """A guard for whoever adds state: every attribute of an agent, a robot log and the running mission is
    stored by the checkpoint or rebuilt from the configuration; a new one must be added to either list."""
    import dataclasses

    from entromap.agent import SurveyController
    from entromap.body import RobotBody
    from labsim.mission.runner import RobotLog, _Run

    agent = SurveyController(0, VoxelMap(0.1, 8, ((0, 0, 0), (1, 1, 1))), RobotBody())
    stored = {"r", "alpha", "done", "teammates", "echoes", "unseeable", "_tries", "_aimed_at", "_route", "ways",
              "map"}
    rebuilt = {"id", "body", "strategy", "explore", "params", "coordination"}   # the last: per selection
    assert set(vars(agent)) == stored | rebuilt
    assert {f.name for f in dataclasses.fields(RobotLog)} == {
        "path", "viewpoints", "distance_m", "acquisitions", "failed_at_s", "done_at_s", "idle_s", "planning_ms"}
    assert {f.name for f in dataclasses.fields(_Run)} == {
        "sim", "loc", "bus", "team", "own", "agents", "logs", "rng", "scorer", "free_seen", "reachable",
        "reachable_part", "fail_at", "rows", "reached", "snapshots", "levels", "odometry", "range_cameras", "selections",
        "coordination", "host", "hosting"}       # the host's thread, idle between cycles (when checkpoints are written)
