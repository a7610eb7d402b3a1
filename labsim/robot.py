"""A Scout robot in the simulated lab: body, sensor geometry, sonar ring and platform control.

The robot's geometry is read from ``assets/robots/scout.urdf``: the footprint
from the base link's collision cylinder, the stereo rig, cameras, sonars and
markers from their link frames. Motion is kinematic and happens in simulated
time: the platform follows a path waypoint by waypoint — turn in place towards
the next waypoint, drive straight, and at the end turn to the gaze — and its
:class:`~labsim.trajectory.Trajectory` says where it is at every instant. Each
straight drive is checked with a swept circle against the world's floor
clearance map (static obstacles) and against the other robots where their
trajectories have them at that time, and stops ``sonar_stop_m`` short of the
first contact, where the forward sonars would have stopped the real platform;
where a drive stops, it keeps clear of the ways teammates are already driving.
A final PyBullet contact query at the end pose guards against obstacles
thinner than the clearance raster.
"""
from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass

import numpy as np
from labsim.bullet import p

from entromap.body import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH, RobotBody, half_fovs
from entromap.geometry import distance_to_segment
from entromap.pose import Pose
from entromap.validate import non_negative, positive
from labsim.assets import ASSETS_DIR
from labsim.urdf import urdf_solids
from labsim.sonar import MAX_RANGE_M, SonarRing
from labsim.trajectory import Trajectory

SCOUT_URDF = ASSETS_DIR / "robots" / "scout.urdf"
N_SONARS = 16
FRONT_HUES_DEG = (0, 120, 60, 30, 90, 330)
BACK_HUES_DEG = (240, 300, 180, 270, 210, 150)
"""Marker hues, 30° or more apart: a robot's front marker takes one of the first six, its back marker one
of the other six. The pair is the robot's two-colour code (:func:`marker_hues`)."""
MAX_ROBOTS = len(FRONT_HUES_DEG) * len(BACK_HUES_DEG)
"""Robots whose markers stay unique: one per (front, back) code."""
MIN_MOTION_M = 0.005
"""Shortest drive the platform makes; a shorter allowed motion is no motion."""


def marker_hues(robot_id: int) -> tuple[float, float]:
    """Hues (front, back) in degrees of robot ``robot_id``'s two-colour code, unique per robot.

    Robots 0..5 carry front hue i and back hue i; the next six shift the back hue by one, and so on,
    so every robot of a team up to :data:`MAX_ROBOTS` carries a (front, back) pair no other robot
    carries. Hues repeat between robots, but only as the same marker (front or back), which is what
    lets the ceiling camera pair them (:mod:`labsim.localization`).
    """
    if isinstance(robot_id, bool) or not isinstance(robot_id, (int, np.integer)) or not 0 <= robot_id < MAX_ROBOTS:
        raise ValueError(f"robot_id must be an integer in [0, {MAX_ROBOTS}): the markers' two-colour codes "
                         f"({len(FRONT_HUES_DEG)} front x {len(BACK_HUES_DEG)} back hues) are unique for at most "
                         f"{MAX_ROBOTS} robots, got {robot_id!r}")
    n = len(FRONT_HUES_DEG)
    front, shift = int(robot_id) % n, int(robot_id) // n
    return float(FRONT_HUES_DEG[front]), float(BACK_HUES_DEG[(front + shift) % len(BACK_HUES_DEG)])


def marker_colors(robot_id: int) -> tuple[tuple, tuple]:
    """RGBA colours (front, back) of robot ``robot_id``'s marker pair (:func:`marker_hues`)."""
    front, back = (colorsys.hsv_to_rgb(h / 360.0, 1.0, 1.0) for h in marker_hues(robot_id))
    return (*front, 1.0), (*back, 1.0)


def scout_footprint(urdf=SCOUT_URDF) -> tuple[float, float]:
    """(radius, height) in metres of the robot: base collision cylinder and top of its collision solids."""
    solids = urdf_solids(urdf)
    base = [s for s in solids if s.name.endswith("/base_link") and s.shape == "cylinder"]
    if not base:
        raise ValueError(f"{urdf}: base_link needs a collision cylinder (the robot's footprint)")
    return float(max(s.size[0] for s in base)), float(max(s.aabb()[1, 2] for s in solids))


def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi]; angles already in range are returned unchanged."""
    return math.remainder(float(a), 2 * math.pi)


@dataclass(frozen=True)
class RobotParams:
    """Platform and sonar parameters (SI units).

    Defaults are conservative for a Scout carrying a stereo head: it drives at
    0.3 m/s and turns at 0.8 rad/s (the Scout's maxima are about 1 m/s and
    3 rad/s), and its sonars stop it 0.15 m before an obstacle.
    """

    linear_speed_mps: float = 0.3
    angular_speed_radps: float = 0.8
    sonar_stop_m: float = 0.15
    """Motion stops when the obstacle ahead is this close to the body."""
    sonar_noise_std_m: float = 0.01
    sonar_max_range_m: float = MAX_RANGE_M
    step_m: float = 0.02
    """Spacing of the collision checks along a straight drive."""

    def __post_init__(self):
        for name in ("linear_speed_mps", "angular_speed_radps", "sonar_max_range_m", "step_m"):
            positive(f"RobotParams.{name}", getattr(self, name))
        for name in ("sonar_stop_m", "sonar_noise_std_m"):
            non_negative(f"RobotParams.{name}", getattr(self, name))


@dataclass(frozen=True)
class MoveResult:
    """Outcome of :meth:`Robot.move_to`.

    ``reason`` is ``"reached"``, ``"obstacle"`` (a static obstacle stopped the
    drive) or ``"robot"`` (a teammate did). The gaze turn is made either way.
    ``time_s`` runs from the start of the motion to the end of the gaze turn.
    ``blocked_at`` is where the body would have touched the static obstacle that
    stopped it (x, y), as the forward sonars place it; None otherwise.
    """

    reached: bool
    time_s: float
    distance_m: float
    turned_rad: float
    final_pose: tuple[float, float, float]
    reason: str
    blocked_at: tuple[float, float] | None = None


class Robot:
    """One Scout in a :class:`labsim.sim.Simulation` (create robots through the simulation).

    Attributes
    ----------
    id : int
        Team index, also the index of its start pose and marker colours.
    body_id : int
        PyBullet body.
    body_radius, height : float
        Footprint radius and top of the body (m).
    baseline_m : float
        Distance between the camera centres (m).
    params : RobotParams
        Defaults for :meth:`move_to` and :meth:`sonar`.
    """

    def __init__(self, sim, robot_id: int, body_id: int, base_pose: tuple[float, float, float], params: RobotParams):
        self.sim = sim
        self.id = int(robot_id)
        self.body_id = int(body_id)
        self.params = params
        self.body_radius, self.height = scout_footprint()
        client = sim.client
        links = {p.getJointInfo(body_id, j, physicsClientId=client)[12].decode(): j
                 for j in range(p.getNumJoints(body_id, physicsClientId=client))}
        # Link frames relative to the base, read with the base at the origin.
        p.resetBasePositionAndOrientation(body_id, [0, 0, 0], [0, 0, 0, 1], physicsClientId=client)
        frames = {name: _link_frame(client, body_id, j) for name, j in links.items()}
        left, right = frames["left_camera"][:3, 3], frames["right_camera"][:3, 3]
        self.baseline_m = float(np.linalg.norm(left - right))
        self._rig_offset = (left + right) / 2
        axis = frames["left_camera"][:3, 0]
        self.head_pitch_rad = float(math.atan2(-axis[2], math.hypot(axis[0], axis[1])))
        sonars = [frames[f"sonar_{k:02d}"] for k in range(N_SONARS)]
        self.sonar_ring = SonarRing(client, [f[:3, 3] for f in sonars], [f[:3, 0] for f in sonars],
                                    max_range_m=params.sonar_max_range_m)
        self.marker_offsets = np.stack([frames["marker_front"][:3, 3], frames["marker_back"][:3, 3]])
        """(2, 3) base-frame centres of the front and back markers' discs."""
        visual = {v[1]: v for v in p.getVisualShapeData(body_id, physicsClientId=client)}
        # A cylinder's visual dimensions are (length, radius, 0); the disc's top is what the ceiling sees.
        length, radius = visual[links["marker_front"]][3][:2]
        self.marker_top_z = float(round(self.marker_offsets[0, 2] + length / 2, 6))
        self.marker_radius_m = float(round(radius, 6))
        for link, rgba in zip(("marker_front", "marker_back"), marker_colors(self.id)):
            p.changeVisualShape(body_id, links[link], rgbaColor=list(rgba), physicsClientId=client)
        self._stereo = None
        self.set_base_pose(*base_pose)

    @property
    def body(self) -> RobotBody:
        """The platform as the robot software knows it: footprint, height, sensor mount."""
        return RobotBody(self.body_radius, self.height, float(self._rig_offset[0]), float(self._rig_offset[2]),
                         self.head_pitch_rad, *half_fovs())

    # --- pose -------------------------------------------------------------------------------
    def base_pose(self) -> tuple[float, float, float]:
        """Ground-truth base pose (x, y, yaw) in m, m, rad."""
        return self._base_pose

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        """Place the robot there from now on (no collision check; :meth:`follow` is the checked way to move)."""
        self._put(*_finite3(x, y, yaw, "set_base_pose"))
        t0 = getattr(self, "trajectory", Trajectory(0.0, self._base_pose)).end_time
        self.trajectory = Trajectory(t0, self._base_pose)

    def _put(self, x: float, y: float, yaw: float) -> None:
        """Put the body at a pose in PyBullet, leaving the trajectory alone."""
        self._base_pose = (x, y, wrap_angle(yaw))
        p.resetBasePositionAndOrientation(self.body_id, [x, y, 0.0], p.getQuaternionFromEuler([0, 0, yaw]),
                                          physicsClientId=self.sim.client)

    def base_matrix(self, x: float | None = None, y: float | None = None, yaw: float | None = None) -> np.ndarray:
        """4x4 world-from-base transform of the current pose, or of the given (x, y, yaw)."""
        if x is None:
            x, y, yaw = self._base_pose
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float64)

    def sensor_pose(self) -> Pose:
        """Pose of the stereo rig's centre (midway between the cameras) from the true base pose."""
        return self.sensor_pose_from_base(*self._base_pose)

    def sensor_pose_from_base(self, x: float, y: float, yaw: float) -> Pose:
        """Sensor pose for a base pose (x, y, yaw): yaw = base yaw, pitch = head pitch, roll 0."""
        x, y, yaw = _finite3(x, y, yaw, "sensor_pose_from_base")
        centre = self.base_matrix(x, y, yaw) @ np.append(self._rig_offset, 1.0)
        return Pose(centre[:3], yaw=yaw, pitch=self.head_pitch_rad, roll=0.0)

    def T_world_optical(self, sensor_pose: Pose | None = None) -> np.ndarray:
        """4x4 world-from-optical frame of the LEFT camera (OpenCV: x right, y down, z forward)."""
        pose = self.sensor_pose() if sensor_pose is None else sensor_pose
        heading, left = pose.heading(), pose.transverse()
        T = np.eye(4)
        T[:3, 0], T[:3, 1], T[:3, 2] = -left, -np.cross(heading, left), heading
        T[:3, 3] = pose.position + left * (self.baseline_m / 2)
        return T

    # --- sensors ----------------------------------------------------------------------------
    def sonar(self, rng: np.random.Generator) -> np.ndarray:
        """The 16 sonar readings (m), sonar k facing 22.5°·k counter-clockwise from the heading."""
        return self.sonar_ring.ranges(self.base_matrix(), rng, self.params.sonar_noise_std_m)

    @property
    def stereo_camera(self):
        """The head's :class:`labsim.camera.StereoCamera` (160x120, built on first use)."""
        if self._stereo is None:
            from labsim.camera import StereoCamera
            self._stereo = StereoCamera(self.sim.client, CAMERA_WIDTH, CAMERA_HEIGHT, CAMERA_HFOV_DEG,
                                        baseline_m=self.baseline_m)
        return self._stereo

    def capture(self) -> tuple[np.ndarray, np.ndarray]:
        """Left and right images from the current pose."""
        return self.stereo_camera.capture(self.T_world_optical())

    # --- platform ---------------------------------------------------------------------------
    def move_to(self, x: float, y: float, gaze_yaw: float, params: RobotParams | None = None) -> MoveResult:
        """Turn towards (x, y), drive straight until there or stopped, then turn to ``gaze_yaw``:
        :meth:`follow` on a one-leg path, from the end of the trajectory."""
        x, y, gaze_yaw = _finite3(x, y, gaze_yaw, "move_to")
        return self.follow([(x, y)], gaze_yaw, self.trajectory.end_time, params)

    def follow(self, waypoints, gaze_yaw: float, start_s: float, params: RobotParams | None = None) -> MoveResult:
        """Drive along ``waypoints`` (K, 2) from where the robot is at ``start_s``, then turn to ``gaze_yaw``.

        Each leg turns in place towards its waypoint and drives straight;
        time is ``distance / linear_speed + |turns| / angular_speed``. A drive
        stops ``sonar_stop_m`` short of the first contact with a static obstacle
        or with a teammate where it is at that instant, and where it stops it must
        be clear of the way a teammate's motion under way still takes it; the rest
        of the path is dropped and ``reached`` is False. The motion is appended to
        :attr:`trajectory`, which must not extend past ``start_s``.
        """
        params, pts, gaze_yaw = self._follow_arguments(waypoints, gaze_yaw, start_s, params)
        x0, y0, yaw = self.trajectory.end_pose
        t = float(start_s)
        self.trajectory.append(t, x0, y0, yaw)
        turned = travelled = 0.0
        reason, blocked_at = "reached", None
        last_leg = _last_leg(pts, (x0, y0))
        for k, (x, y) in enumerate(pts):
            dist = math.hypot(x - x0, y - y0)
            if dist <= 1e-9:
                continue
            heading = math.atan2(y - y0, x - x0)
            turn = abs(wrap_angle(heading - yaw))
            t += turn / params.angular_speed_radps
            turned, yaw = turned + turn, heading
            self.trajectory.append(t, x0, y0, yaw)
            travel, reason = self._free_travel(x0, y0, heading, dist, params, t)
            if reason != "reached" or k == last_leg:           # the platform stops at the end of this leg
                kept = self._yield_to_teammates(x0, y0, heading, travel, params, t)
                travel, reason = (kept, "robot") if kept < travel else (travel, reason)
            travel = self._settle(x0, y0, heading, travel, params)
            if travel < dist and reason == "reached":
                reason = "obstacle"
            if reason == "reached":
                x0, y0 = float(x), float(y)
            else:
                x0, y0 = x0 + travel * math.cos(yaw), y0 + travel * math.sin(yaw)
                if reason == "obstacle":
                    blocked_at = self._nearest_obstacle(x0 + params.sonar_stop_m * math.cos(yaw),
                                                        y0 + params.sonar_stop_m * math.sin(yaw))
            t += travel / params.linear_speed_mps
            travelled += travel
            self.trajectory.append(t, x0, y0, yaw)
            if reason != "reached":
                break
        final_yaw = wrap_angle(gaze_yaw)
        turn = abs(wrap_angle(final_yaw - yaw))
        t += turn / params.angular_speed_radps
        turned += turn
        self.trajectory.append(t, x0, y0, final_yaw)
        self._put(x0, y0, final_yaw)
        return MoveResult(reason == "reached", float(t - start_s), float(travelled), float(turned), self._base_pose,
                          reason, blocked_at)

    def _follow_arguments(self, waypoints, gaze_yaw, start_s, params):
        """:meth:`follow`'s arguments checked: the parameters (the robot's by default), the waypoints
        (K, 2) and the gaze; an error when the robot is still busy at ``start_s``."""
        params = self.params if params is None else params
        if not isinstance(params, RobotParams):
            raise ValueError(f"params must be a RobotParams, got {type(params).__name__}")
        pts = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2) if len(waypoints) else np.empty((0, 2))
        if not np.isfinite(pts).all():
            raise ValueError(f"follow: waypoints must be finite, got {pts.tolist()}")
        gaze_yaw = _finite3(0.0, 0.0, gaze_yaw, "follow")[2]
        if start_s < self.trajectory.end_time:
            raise ValueError(f"follow: the robot is busy until {self.trajectory.end_time} s, not free at {start_s} s")
        return params, pts, gaze_yaw

    def place_at(self, time_s: float) -> None:
        """Put the body where its trajectory has it at ``time_s``."""
        self._put(*self.trajectory.pose_at(time_s))

    def _free_travel(self, x0, y0, heading, dist, params, t0: float) -> tuple[float, str]:
        """How far the straight drive may go, and why it ends ("reached", "obstacle", "robot")."""
        u = np.array([math.cos(heading), math.sin(heading)])
        p0 = np.array([x0, y0])
        clearance = self.sim.clearance
        reach = self.body_radius + params.step_m / 2 + clearance.resolution_m
        # Look ahead by the stop distance: an obstacle just past the target still stops the drive.
        ahead = dist + params.sonar_stop_m
        s = np.append(np.arange(0.0, ahead, params.step_m), ahead)
        c = clearance.clearance(p0 + s[:, None] * u)
        # Contact: too close while closing in (a robot wedged at the start may still drive away).
        blocked = (c < reach) & (np.diff(c, prepend=c[0]) < 0)
        hit_static = math.inf
        if blocked.any():
            k = int(np.argmax(blocked))
            # Where the clearance crosses the contact distance, between samples k-1 and k.
            frac = np.clip((c[k - 1] - reach) / (c[k - 1] - c[k]), 0.0, 1.0)
            hit_static = float(s[k - 1] + frac * (s[k] - s[k - 1]))
        hit_robot = self._teammate_contact(p0, u, 2 * self.body_radius + params.step_m / 2, s,
                                           t0 + s / params.linear_speed_mps)
        contact = min(hit_static, hit_robot)
        if contact - params.sonar_stop_m >= dist:
            return dist, "reached"
        travel = contact - params.sonar_stop_m
        # The platform does not creep: stops within MIN_MOTION_M of the start are no motion.
        travel = travel if travel >= MIN_MOTION_M else 0.0
        return travel, ("robot" if hit_robot < hit_static else "obstacle")

    def _yield_to_teammates(self, x0, y0, heading, travel, params, t0: float) -> float:
        """The longest drive, up to ``travel``, that stops clear of where the teammates' motions under
        way take them after this robot gets there. Those were checked against this robot standing at
        its start, not against where it stops (a real platform's sonar would stop them; here their
        ways are fixed), so the stop backs off towards the start."""
        if travel < MIN_MOTION_M:
            return travel
        reach = 2 * self.body_radius + params.step_m / 2
        start, u = np.array([x0, y0]), np.array([math.cos(heading), math.sin(heading)])
        while travel >= MIN_MOTION_M:
            stop = start + travel * u
            ways = [other.trajectory.positions_after(t0 + travel / params.linear_speed_mps)
                    for other in self.sim.robots if other is not self]
            if all(_distance_to_way(stop, way) >= reach for way in ways):
                return travel
            travel -= params.step_m
        return 0.0

    def _nearest_obstacle(self, x: float, y: float) -> tuple[float, float]:
        """The obstacle point nearest the centre (x, y), m: down the clearance's gradient by the clearance,
        as the sonar facing it ranges it."""
        h = 2 * self.sim.clearance.resolution_m
        c = self.sim.clearance.clearance([(x, y), (x + h, y), (x - h, y), (x, y + h), (x, y - h)])
        g = np.array([c[1] - c[2], c[3] - c[4]])
        norm = float(np.linalg.norm(g))
        if norm == 0.0:
            return x, y
        return x - c[0] * g[0] / norm, y - c[0] * g[1] / norm

    def _teammate_contact(self, p0: np.ndarray, u: np.ndarray, reach: float, s: np.ndarray,
                          times: np.ndarray) -> float:
        """Distance along the drive p0 + s·u, at the samples ``s`` reached at ``times``, at which the robot's
        centre comes within ``reach`` of a teammate's where that one is then; closing in only (a robot
        wedged against another may still drive away)."""
        ours = p0 + s[:, None] * u
        first = math.inf
        for other in self.sim.robots:
            if other is self:
                continue
            d = np.linalg.norm(ours - other.trajectory.poses_at(times)[:, :2], axis=1)
            blocked = (d < reach) & (np.diff(d, prepend=d[0]) < 0)
            if blocked.any():
                first = min(first, float(s[int(np.argmax(blocked))]))
        return first

    def _settle(self, x0, y0, heading, travel, params) -> float:
        """Back off along the path until PyBullet reports no penetration at the end pose."""
        c, s = math.cos(heading), math.sin(heading)
        while True:
            self._put(x0 + travel * c, y0 + travel * s, heading)
            if not self.in_contact(static_only=True) or travel <= 0.0:
                return travel
            travel = max(0.0, travel - params.step_m)

    def in_contact(self, tolerance_m: float = 1e-3, static_only: bool = False) -> bool:
        """Whether PyBullet finds the body penetrating another (the world's only, with ``static_only``:
        teammates are where their trajectories have them, which the drive checks itself)."""
        client = self.sim.client
        lo, hi = p.getAABB(self.body_id, physicsClientId=client)     # the base link's box...
        hi = (hi[0], hi[1], self.height)                                  # ...raised to cover the head
        near = p.getOverlappingObjects(lo, hi, physicsClientId=client) or []
        bodies = {b for b, _ in near} - {self.body_id, self.sim.floor_body}
        if static_only:
            bodies -= {r.body_id for r in self.sim.robots}
        for body in bodies:
            pts = p.getClosestPoints(self.body_id, body, 0.0, physicsClientId=client)
            if any(pt[8] < -tolerance_m for pt in pts):
                return True
        return False


def _last_leg(waypoints: np.ndarray, start) -> int:
    """Index of the last waypoint that moves the platform (the legs to where it already is are skipped)."""
    last, here = -1, start
    for k, (x, y) in enumerate(waypoints):
        if math.hypot(x - here[0], y - here[1]) > 1e-9:
            last, here = k, (x, y)
    return last


def _distance_to_way(point: np.ndarray, way: np.ndarray) -> float:
    """Distance (m) of a floor point to a polyline (K, 2) of one or more points."""
    if len(way) == 1:
        return float(np.hypot(*(point - way[0])))
    return min(float(distance_to_segment(point[None], a, b)[0]) for a, b in zip(way[:-1], way[1:]))


def _link_frame(client: int, body: int, link: int) -> np.ndarray:
    state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
    T = np.eye(4)
    T[:3, :3] = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    T[:3, 3] = state[4]
    # PyBullet stores frames in float32; round back to the URDF's micrometre-level numbers.
    return np.round(T, 6)


def _finite3(a, b, c, where: str) -> tuple[float, float, float]:
    try:
        vals = tuple(float(v) for v in (a, b, c))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: x, y and yaw must be numbers, got {(a, b, c)!r}") from exc
    if not all(math.isfinite(v) for v in vals):
        raise ValueError(f"{where}: x, y and yaw must be finite, got {vals}")
    return vals
