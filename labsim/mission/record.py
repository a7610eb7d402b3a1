"""A recorded 3-D view of a mission: a rerun (``.rrd``) recording fed by the runner's observer calls.

The runner calls ``observer.on_cycle(view)`` after every robot cycle with a :class:`MissionView`
and ``observer.on_end(result)`` once at the end (``/work/notes/observer_api.md`` has the contract).
:class:`RerunRecorder` is such an observer. On the ``sim_time`` timeline (simulated seconds) it logs

* ``world/map/occupied`` — the team map's occupied voxels as boxes coloured by voxel entropy
  (magma) or E[C] (viridis), at most once per ``map_interval_s`` of simulated time and at the end
  (the map is most of the recording's bytes; the interval keeps the default mission near 10 MB);
* per robot ``i``: ``world/robots/i/base`` (platform position and heading), ``world/robots/i/path``,
  ``world/robots/i/camera`` (the sensor pose as a transform with the camera's frustum as a pinhole),
  ``world/robots/i/viewpoint`` and ``world/robots/i/gaze`` (the chosen viewpoint, and its gaze as
  an arrow r metres long) — every cycle;
* ``entropy/team`` and ``entropy/robot<i>`` — the map entropies in bits, as scalars, every cycle;
* ``summary`` — the mission summary as JSON text, at the end.

Needs the viz extra (``pip install 'entromap[viz]'``, rerun-sdk).
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from entromap.io.atomic import current_umask
from entromap.io.mesh import COLOR_BY, voxel_colors
from entromap.map import VoxelMap
from entromap.pose import Pose
from entromap.validate import non_negative, number, one_of
from entromap.body import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH

VIZ_HINT = "recording a mission needs the viz extra: pip install 'entromap[viz]'"
TIMELINE = "sim_time"
ROBOT_COLORS = np.array([[230, 25, 75], [60, 180, 75], [0, 130, 200], [245, 130, 48], [145, 30, 180],
                         [70, 240, 240], [240, 50, 230], [128, 128, 0]], dtype=np.uint8)


@dataclass(frozen=True)
class RobotView:
    """One robot as the observer sees it after a cycle."""

    base_pose: tuple[float, float, float]
    """Platform pose (x m, y m, yaw rad) in the world frame."""
    sensor_pose: Pose
    """The camera's pose (position and attitude), as the robot believes it."""
    path: list
    """The platform's path so far, ``(t s, x m, y m)`` entries."""
    viewpoint: tuple | None
    """The latest chosen viewpoint ``(t s, position (3,) m, gaze (3,) unit vector)``, or None."""
    r: float
    """The robot's visibility radius r, m (eq. 12)."""
    alpha: float
    """The robot's visibility cone half-angle α, rad."""


@dataclass(frozen=True)
class MissionView:
    """The mission after one robot cycle."""

    time_s: float
    """Simulated time of the cycle's batch, s."""
    team_map: VoxelMap
    """The team map (the host's collector map); the observer must not change it."""
    entropy_row: tuple
    """``(t s, team map bits, robot 0 map bits, robot 1 map bits, ...)``, as in entropy.csv."""
    robots: list
    """A :class:`RobotView` per robot, by robot id."""
    reachable_free: np.ndarray | None = None
    """(X, Y, Z) bool over the team map's bounds: the free voxels the team can reach or see, the
    volume the summary's ``reachable_free_share`` is a share of (:mod:`labsim.mission.reachable`)."""


class MissionObserver(Protocol):
    """What the runner calls; any object with these two methods will do."""

    def on_cycle(self, view: MissionView) -> None: ...

    def on_end(self, result) -> None: ...


def _rerun():
    try:
        import rerun
    except ImportError as exc:
        raise ValueError(f"{VIZ_HINT} ({exc})") from None
    return rerun


class RerunRecorder:
    """Records a mission to ``path`` (``.rrd``), written under a temporary name until :meth:`on_end`.

    Parameters
    ----------
    path : path-like
        The recording file; its folder must exist.
    map_interval_s : float
        Least simulated time between two logs of the team map, s.
    color_by : one of :data:`entromap.io.mesh.COLOR_BY`
        What colours the occupied voxels.
    threshold : float, optional
        Voxels with E[C] above this are logged as occupied (default: the map's own occupied voxels,
        :meth:`entromap.VoxelMap.occupied`).
    hfov_deg, width, height
        The camera's horizontal field of view and image size, for the frustum.
    recording_id : str, optional
        The recording's id in rerun (default: random).
    """

    def __init__(self, path, map_interval_s: float = 20.0, color_by: str = "entropy", threshold: float | None = None,
                 hfov_deg: float = CAMERA_HFOV_DEG, width: int = CAMERA_WIDTH, height: int = CAMERA_HEIGHT,
                 recording_id: str | None = None):
        rr = _rerun()
        self.path = Path(path)
        if self.path.suffix != ".rrd":
            raise ValueError(f"recording {self.path}: the file name must end in .rrd")
        if not self.path.parent.is_dir():
            raise ValueError(f"cannot write {self.path}: folder {self.path.parent} does not exist")
        one_of("color_by", color_by, COLOR_BY)
        self.map_interval_s = non_negative("map_interval_s", map_interval_s)
        if threshold is not None:
            number("threshold", threshold, 0.0, 1.0)
        self.color_by = color_by
        self.threshold = threshold
        self._rr = rr
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".part", dir=self.path.parent)
        os.close(fd)
        self._tmp = Path(tmp)
        self._rec = rr.RecordingStream("entromap", recording_id=recording_id)
        self._rec.save(str(self._tmp))
        self._rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        fov_y = 2 * np.arctan(np.tan(np.radians(hfov_deg) / 2) * height / width)
        self._pinhole = rr.Pinhole(fov_y=float(fov_y), aspect_ratio=width / height, camera_xyz=rr.ViewCoordinates.FLU,
                                   image_plane_distance=0.3)
        self._last_map_s = -np.inf
        self._frustums = set()
        self.map_logs = 0
        self.cycles = 0

    # -- observer interface ---------------------------------------------------------------
    def on_cycle(self, view: MissionView) -> None:
        rr, rec = self._rr, self._rec
        rec.set_time(TIMELINE, duration=float(view.time_s))
        if view.time_s - self._last_map_s >= self.map_interval_s:
            self._log_map(view.team_map)
            self._last_map_s = view.time_s
        rec.log("entropy/team", rr.Scalars([float(view.entropy_row[1])]))
        for i, bits in enumerate(view.entropy_row[2:]):
            rec.log(f"entropy/robot{i}", rr.Scalars([float(bits)]))
        for i, robot in enumerate(view.robots):
            self._log_robot(i, robot)
        self.cycles += 1

    def on_end(self, result) -> None:
        """Log the final team map and the summary at the mission's end, and close the file into place."""
        self.finish(float(result.summary["mission_time_s"]), result.team_map, result.summary)

    def finish(self, time_s: float, team_map: VoxelMap, summary: dict | None = None) -> Path:
        rr, rec = self._rr, self._rec
        rec.set_time(TIMELINE, duration=float(time_s))
        self._log_map(team_map)
        if summary is not None:
            rec.log("summary", rr.TextDocument(json.dumps(summary, indent=2, default=str)))
        rec.flush()
        rec.disconnect()
        os.chmod(self._tmp, 0o666 & ~current_umask())    # mkstemp made it private
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Drop the recording (the mission failed): nothing is left behind."""
        with contextlib.suppress(Exception):
            self._rec.disconnect()
        with contextlib.suppress(FileNotFoundError):
            self._tmp.unlink()

    # -- what is logged -----------------------------------------------------------------------
    def _log_map(self, m: VoxelMap) -> None:
        rr = self._rr
        keep = m.occupied(self.threshold)
        centres = m.grid.centre(m.observed_indices()[keep]).astype(np.float32)
        colors = (voxel_colors(m, self.color_by)[keep] * 255).round().astype(np.uint8)
        self._rec.log("world/map/occupied", rr.Boxes3D(centers=centres, half_sizes=[[m.voxel_size / 2] * 3],
                                                        colors=colors, fill_mode="solid"))
        self.map_logs += 1

    def _log_robot(self, i: int, robot: RobotView) -> None:
        rr, rec = self._rr, self._rec
        color = ROBOT_COLORS[i % len(ROBOT_COLORS)]
        base = f"world/robots/{i}"
        x, y, yaw = robot.base_pose
        rec.log(f"{base}/base", rr.Arrows3D(origins=[[x, y, 0.05]], vectors=[[0.3 * np.cos(yaw), 0.3 * np.sin(yaw), 0]],
                                            colors=[color], labels=[f"robot {i}"]))
        if len(robot.path) > 1:
            strip = np.array([[px, py, 0.02] for _, px, py in robot.path], dtype=np.float32)
            rec.log(f"{base}/path", rr.LineStrips3D([strip], colors=[color]))
        pose = robot.sensor_pose
        rec.log(f"{base}/camera", rr.Transform3D(translation=pose.position, mat3x3=pose.matrix()[:3, :3]))
        if i not in self._frustums:     # the camera's intrinsics never change: log them once
            rec.log(f"{base}/camera", self._pinhole, static=True)
            self._frustums.add(i)
        if robot.viewpoint is not None:
            _, position, gaze = robot.viewpoint
            position = np.asarray(position, dtype=np.float64)
            gaze = np.asarray(gaze, dtype=np.float64)
            rec.log(f"{base}/viewpoint", rr.Points3D([position], colors=[color], radii=[0.05]))
            rec.log(f"{base}/gaze", rr.Arrows3D(origins=[position], vectors=[gaze * robot.r], colors=[color]))


# -- opening a recording ---------------------------------------------------------------------
def find_recording(target) -> Path:
    """The ``.rrd`` file ``target`` names, or the one in the folder ``target`` (``mission.rrd`` if several)."""
    target = Path(target)
    if target.is_dir():
        found = sorted(target.glob("*.rrd"))
        if not found:
            raise ValueError(f"no .rrd recording in {target} (make one with: entromap mission --record mission.rrd)")
        if len(found) > 1:
            named = [p for p in found if p.name == "mission.rrd"]
            if not named:
                raise ValueError(f"{target} holds several recordings ({', '.join(p.name for p in found)}): name one")
            found = named
        target = found[0]
    elif not target.is_file():
        raise ValueError(f"{target} does not exist")
    with open(target, "rb") as fh:
        if fh.read(3) != b"RRF":
            raise ValueError(f"{target} is not a rerun recording (no RRF magic)")
    return target


def viewer_command(rrd: Path, web: bool = False, env=None) -> list[str]:
    """The command that opens ``rrd`` in rerun's viewer: a window, or a web viewer served from here."""
    import shutil
    import sys

    env = os.environ if env is None else env
    exe = Path(sys.executable).parent / "rerun"
    exe = str(exe) if exe.exists() else shutil.which("rerun")
    if exe is None:
        raise ValueError(f"no rerun viewer found: {VIZ_HINT}")
    if web:
        return [exe, "--web-viewer", str(rrd)]
    if not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY")):
        raise ValueError(f"no display to open the viewer on (DISPLAY and WAYLAND_DISPLAY are unset): use "
                         f"'entromap view {rrd.parent} --web' and open the address it prints, or copy {rrd.name} "
                         f"to a machine with a display and run 'rerun {rrd.name}'")
    return [exe, str(rrd)]
