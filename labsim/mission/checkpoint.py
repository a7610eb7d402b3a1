"""A running mission's state in one file, ``checkpoint.npz``, to continue it after a crash or ``kill -9``.

The file is a native map file of the team map (``entromap info`` and ``export`` read it as it is),
with more members beside it: each robot's own map (``robot<i>_``) and the map collector's per-robot
maps (``own<i>_``), the team maps of mission.png's snapshots (``snapshot<k>_``), the messages in
flight on the bus and those held for a link that is down (``bus``), when each voxel scanned so far
was last scanned, by whom and by anyone else (``redundancy_*``), and everything else as JSON
(``state``): the configuration, the event queue, simulated time, each robot's trajectory keyframes, its agent's state (r, α, announced
teammates, sonar obstacles and stops, unseeable voxels, fallback tries, done), logs, entropy rows,
the bus counters, queue and held messages, the odometry fallback, the fractions reached, the
coordination counts and redundant entropy, the state of every random stream and, in a traced
mission, the selections so far. What the mission recomputes from the configuration (the PyBullet
world, ground truth, scorer, range cameras) is not stored. It is written atomically, so a kill
leaves the previous one.
"""
from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np

from entromap.explore import Teammate
from entromap.explore.trace import SELECTION_COLUMNS
from entromap.io.atomic import atomic_path
from entromap.io.files import regular_file
from entromap.io.native import load_map, map_arrays, read_bytes
from entromap.navigation import Obstacle
from entromap.pose import Pose
from entromap.validate import integer, is_real, non_negative, number
from labsim.mission.config import config_from_dict
from labsim.mission.redundancy import FIELDS as REDUNDANCY_FIELDS
from labsim.trajectory import Trajectory

CHECKPOINT = "checkpoint.npz"
FORMAT = "entromap-mission-checkpoint"
VERSION = 3
MAX_STATE_BYTES = 1 << 30
"""Largest JSON state or bus queue a checkpoint may declare (a damaged file is refused unread)."""
STREAMS = ("simulation", "sensor", "localization", "bus")
"""The random streams a mission draws from, spawned in this order from its seed."""


def seed_streams(seed: int) -> list[np.random.Generator]:
    """The mission's random streams (:data:`STREAMS`) for ``seed``."""
    return np.random.default_rng(seed).spawn(len(STREAMS))


def save_checkpoint(path, run, config, events, next_checkpoint_s: float, wall_s: float, resumed_from: list) -> None:
    """Write the state of ``run`` (a runner's ``_Run``) between two cycles, atomically."""
    bus = run.bus.state_dict()      # its messages go into one blob, the state keeps their sizes
    blob = b"".join(d for *_, d in bus["queue"]) + b"".join(d for _, _, messages in bus["held"] for d in messages)
    bus["queue"] = [[a, q, r, len(d)] for a, q, r, d in bus["queue"]]
    bus["held"] = [[sender, r, [len(d) for d in messages]] for sender, r, messages in bus["held"]]
    state = {
        "format": FORMAT, "version": VERSION, "config": config.to_dict(),
        "time_s": float(events[0][0]) if events else None,
        "events": [[float(t), int(i)] for t, i in events],
        "next_checkpoint_s": next_checkpoint_s, "wall_s": wall_s, "resumed_from_s": list(resumed_from),
        "rng": {"sensor": run.rng.bit_generator.state, "bus": run.bus.rng.bit_generator.state,
                "localization": None if run.loc.rng is None else run.loc.rng.bit_generator.state},
        "robots": [{"keyframes": r.trajectory.keyframes().tolist(), "pose": list(r.base_pose())}
                   for r in run.sim.robots],
        "agents": [a.state_dict() for a in run.agents],
        "logs": [log.state_dict() for log in run.logs],
        "rows": [list(map(float, row)) for row in run.rows],
        "reached": [[f, t] for f, t in run.reached.items()],
        "levels": [float(v) for v in run.levels],
        "odometry": [[i, *map(list, v)] for i, v in run.odometry.items()],
        "free_seen_at": run.free_seen.reached_at, "reachable_at": run.reachable.reached_at,
        "reachable_part_at": run.reachable_part.reached_at,
        "selections": run.selections,
        "coordination": list(run.coordination), "redundant_bits": run.team.redundancy.bits,
        "bus": bus,
        "snapshots": [{"time_s": s.time_s, "entropy_bits": s.entropy_bits, "paths": s.paths,
                       "viewpoints": [[viewpoint_state(v) for v in vps] for vps in s.viewpoints],
                       "gradient_robot": s.gradient_robot} for s in run.snapshots],
    }
    arrays = {**map_arrays(run.team.map),
              "state": np.frombuffer(json.dumps(state).encode(), dtype=np.uint8),
              "bus": np.frombuffer(blob, dtype=np.uint8),
              **{f"redundancy_{k}": v for k, v in run.team.redundancy.arrays().items()}}
    for i, (agent, own) in enumerate(zip(run.agents, run.own)):
        arrays.update(map_arrays(agent.map, f"robot{i}_"))
        arrays.update(map_arrays(own.map, f"own{i}_"))
    for k, s in enumerate(run.snapshots):
        arrays.update(map_arrays(s.team_map, f"snapshot{k}_"))
        arrays[f"snapshot{k}_field_xy"], arrays[f"snapshot{k}_field_values"] = s.gradient_field
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    with atomic_path(path, suffix=".npz") as tmp:
        Path(tmp).write_bytes(buf.getvalue())


def load_checkpoint(path) -> dict:
    """The JSON state of a checkpoint file, checked for its format; ValueError naming the file otherwise."""
    path = regular_file(path, "checkpoint")
    raw = read_bytes(path, "state", MAX_STATE_BYTES)
    try:
        state = json.loads(raw.decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is corrupt: its state is not JSON ({exc})") from None
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        raise ValueError(f"{path} is not a mission checkpoint")
    if state.get("version") != VERSION:
        raise ValueError(f"{path} has checkpoint version {state.get('version')!r}, this entromap reads {VERSION}")
    try:
        _check_state(state, config_from_dict(state.get("config"), f"{path}: config"))
    except (KeyError, IndexError, TypeError) as exc:
        raise ValueError(f"{path} is corrupt: a field is missing or of the wrong type ({type(exc).__name__}: "
                         f"{exc})") from None
    except ValueError as exc:
        raise ValueError(f"{path} is corrupt: {exc}") from None
    state["path"] = str(path)
    return state


def _check_state(state: dict, cfg) -> None:
    """The scalar fields of a checkpoint, checked like a configuration's (ValueError naming the field): times
    finite and in order, a schedule of the configuration's robots, the random streams of its seed."""
    events = state["events"]
    if not isinstance(events, list) or not events:
        raise ValueError("events is empty: a checkpoint is written while some robot still has a cycle to run")
    robots = [integer(f"events[{k}] robot", e[1], 0, cfg.robots - 1) for k, e in enumerate(events)]
    times = [non_negative(f"events[{k}] time", e[0]) for k, e in enumerate(events)]
    if len(set(robots)) != len(robots):
        raise ValueError(f"events schedules a robot twice ({robots})")
    if state["time_s"] != min(times):
        raise ValueError(f"time_s must be the first event's time {min(times)}, got {state['time_s']!r}")
    number("next_checkpoint_s", state["next_checkpoint_s"], lo=min(times), lo_open=True)
    non_negative("wall_s", state["wall_s"])
    for k, t in enumerate(state["resumed_from_s"]):
        number(f"resumed_from_s[{k}]", t, 0, min(times))
    for k, row in enumerate(state["rows"]):
        if not (isinstance(row, list) and len(row) == cfg.robots + 2 and all(map(is_real, row))):
            raise ValueError(f"rows[{k}] must be {cfg.robots + 2} finite numbers (time, team and robot entropies)")
    streams = dict(zip(STREAMS, seed_streams(cfg.seed)))
    for name in ("sensor", "bus", "localization"):
        stored, want = state["rng"][name], streams[name].bit_generator.state
        if stored is not None and (stored["bit_generator"] != want["bit_generator"]
                                   or stored["state"]["inc"] != want["state"]["inc"]):
            raise ValueError(f"its {name} random stream is not one of seed {cfg.seed} (was the seed edited?)")


def restore(run, state: dict, new_map, snapshot_type) -> list:
    """Put a freshly started ``run`` in the checkpoint's state; returns the event queue.

    ``new_map()`` makes an empty map of the mission's grid (each stored map must match it);
    ``snapshot_type`` is the runner's Snapshot. Any inconsistency is a ValueError naming the file.
    """
    path = Path(state["path"])
    try:
        return _restore(run, state, path, new_map, snapshot_type)
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        raise ValueError(f"{path} is corrupt: cannot restore the mission ({type(exc).__name__}: {exc})") from None


def _restore(run, state, path, new_map, snapshot_type) -> list:
    def stored_map(prefix=""):
        m, want = load_map(path, prefix), new_map()
        if (m.voxel_size, m.bins, m.model) != (want.voxel_size, want.bins, want.model) \
                or not np.array_equal(m.bounds, want.bounds):
            raise ValueError(f"map {prefix or 'team'} has another grid or sensor model than the configuration")
        return m

    n = len(run.agents)
    if not (len(state["robots"]) == len(state["agents"]) == len(state["logs"]) == n):
        raise ValueError(f"the checkpoint holds {len(state['robots'])} robots, the configuration {n}")
    run.team.map = stored_map()
    for i, (robot, agent, own) in enumerate(zip(run.sim.robots, run.agents, run.own)):
        saved = state["robots"][i]
        robot.set_base_pose(*saved["pose"])
        robot.trajectory = Trajectory.from_keyframes(saved["keyframes"])
        agent.map = stored_map(f"robot{i}_")
        own.map = stored_map(f"own{i}_")
        agent.load_state_dict(state["agents"][i])
        run.logs[i].load_state_dict(state["logs"][i])
    run.rng.bit_generator.state = state["rng"]["sensor"]
    run.bus.rng.bit_generator.state = state["rng"]["bus"]
    if run.loc.rng is not None:
        run.loc.rng.bit_generator.state = state["rng"]["localization"]
    run.rows = [tuple(row) for row in state["rows"]]
    run.reached = {float(f): float(t) for f, t in state["reached"]}
    run.levels = [float(v) for v in state["levels"]]
    run.odometry = {int(i): tuple(tuple(map(float, v)) for v in rest) for i, *rest in state["odometry"]}
    run.free_seen.reached_at, run.reachable.reached_at = state["free_seen_at"], state["reachable_at"]
    run.reachable_part.reached_at = state.get("reachable_part_at")
    run.selections = state.get("selections")
    run.coordination = [int(n) for n in state["coordination"]]
    run.team.redundancy.restore({k: np.load(io.BytesIO(_member(path, f"redundancy_{k}")), allow_pickle=False)
                                 for k in REDUNDANCY_FIELDS}, state["redundant_bits"])
    if run.selections is not None and not all(isinstance(r, list) and len(r) == len(SELECTION_COLUMNS)
                                              for r in run.selections):
        raise ValueError(f"its selections are not rows of {len(SELECTION_COLUMNS)} columns")
    _restore_bus(run.bus, state["bus"], read_bytes(path, "bus", MAX_STATE_BYTES))
    run.snapshots = []
    for k, s in enumerate(state["snapshots"]):
        field = tuple(np.load(io.BytesIO(_member(path, f"snapshot{k}_field_{c}")), allow_pickle=False)
                      for c in ("xy", "values"))
        run.snapshots.append(snapshot_type(float(s["time_s"]), float(s["entropy_bits"]), stored_map(f"snapshot{k}_"),
                                           [[tuple(w) for w in p] for p in s["paths"]],
                                           [[viewpoint_from_state(v) for v in vps] for vps in s["viewpoints"]],
                                           int(s["gradient_robot"]), field))
    return [(float(t), int(i)) for t, i in state["events"]]


def _member(path: Path, name: str) -> bytes:
    import zipfile

    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo(f"{name}.npy")
        if info.file_size > MAX_STATE_BYTES:
            raise ValueError(f"member {name} declares {info.file_size} bytes")
        return archive.read(info)


def viewpoint_state(v) -> list:
    """A logged viewpoint (t, position, gaze) as JSON-able values."""
    t, position, gaze = v
    return [float(t), np.asarray(position).tolist(), np.asarray(gaze).tolist()]


def viewpoint_from_state(v) -> tuple:
    """A logged viewpoint back from :func:`viewpoint_state`."""
    return float(v[0]), np.array(v[1], dtype=np.float64), np.array(v[2], dtype=np.float64)


def _restore_bus(bus, s: dict, blob: bytes) -> None:
    """The bus's :meth:`~entromap.bus.SimulatedWireless.load_state_dict` from the state, its messages cut
    from ``blob`` by their sizes."""
    offset = 0

    def take(size: int) -> bytes:
        nonlocal offset
        offset += size
        return blob[offset - size:offset]
    queue = [[a, q, r, take(size)] for a, q, r, size in s["queue"]]
    held = [[sender, r, [take(size) for size in sizes]] for sender, r, sizes in s["held"]]
    if offset != len(blob):
        raise ValueError(f"the bus queue declares {offset} bytes of messages, the file holds {len(blob)}")
    bus.load_state_dict({**s, "queue": queue, "held": held})
