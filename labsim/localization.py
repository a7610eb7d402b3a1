"""The host's localization server: each robot's base pose, true or from a ceiling camera.

The paper's host PC localized the robots with a camera looking down from the
ceiling, segmenting the coloured markers on top of each platform. The
``ceiling`` mode does the same: it renders a top-down TinyRenderer image of
the whole mapped volume, segments the marker hues in HSV, back-projects the
centroid of every blob onto the plane of the marker tops (a flat disc parallel
to the image plane projects its centre onto its image centroid), and finds
each robot as the one front-hue blob and back-hue blob of its two-colour code
(:func:`labsim.robot.marker_hues`) standing as far apart as its two markers.
A hue is carried by several robots, but always on the same marker, and the
markers' layout keeps a front and a back marker of two different robots
farther apart than the two of one robot (:func:`pairing_tolerance`), so the
pair is unambiguous. The heading comes from the pair, the position from the
pair's known offset on the robot. The ``truth`` mode returns the simulator's
pose. Both add optional Gaussian noise.
"""
from __future__ import annotations

import math
from typing import Sequence

import cv2
import numpy as np
from labsim.bullet import p

from entromap.validate import integer, non_negative, number, one_of
from labsim.camera import projection_matrix, tiny_renderer_intrinsics, view_matrix
from labsim.robot import marker_hues, wrap_angle

MODES = ("truth", "ceiling")
HUE_TOLERANCE_DEG = 12.0
MIN_SATURATION = 0.6
MIN_VALUE = 0.2
MIN_MARKER_SHARE = 0.75
"""A blob smaller than this share of a marker's image is taken as hidden: a partly
occluded disc's centroid is biased, so it is better not to report it."""


class LocalizationError(RuntimeError):
    """The ceiling camera cannot see a robot's markers (say, the robot is under a table)."""


class CeilingCamera:
    """A pinhole camera above the mapped volume looking straight down.

    Parameters
    ----------
    client : int
        PyBullet client id.
    bounds : (2, 3) array
        The volume it must see, floor to top, with a 0.2 m margin.
    height_m : float
        Height of the camera's centre above the floor.
    pixel_size_m : float
        Footprint of one pixel on the volume's top plane (sets the image size).
    """

    def __init__(self, client: int, bounds, height_m: float = 3.0, pixel_size_m: float = 0.007):
        bounds = np.asarray(bounds, dtype=np.float64)
        if not (math.isfinite(height_m) and height_m > bounds[1, 2] + 0.5):
            raise ValueError(f"height_m must be at least 0.5 m above the volume's top, got {height_m!r}")
        number("pixel_size_m", pixel_size_m, 0.001, 0.1)
        self.client = int(client)
        self.height_m = float(height_m)
        # Size the image for the volume's top plane, where it covers the least floor area.
        extent = bounds[1, :2] - bounds[0, :2] + 0.4
        self.width, self.height = (int(math.ceil(e / pixel_size_m)) for e in extent)
        fx = (height_m - bounds[1, 2]) / pixel_size_m
        hfov_deg = math.degrees(2 * math.atan(0.5 * self.width / fx))
        self._projection = projection_matrix(self.width, self.height, hfov_deg, 0.1, height_m + 1.0)
        self.intrinsics = tiny_renderer_intrinsics(self.width, self.height, self._projection)
        centre = (bounds[0, :2] + bounds[1, :2]) / 2
        # Optical frame: x along world x, y along world -y, z (viewing direction) down.
        self.T_world_optical = np.array([[1.0, 0, 0, centre[0]], [0, -1.0, 0, centre[1]],
                                         [0, 0, -1.0, height_m], [0, 0, 0, 1]])
        self._view = view_matrix(self.T_world_optical)

    def render(self) -> np.ndarray:
        """The current top-down RGB image, ``(height, width, 3)`` uint8."""
        out = p.getCameraImage(self.width, self.height, self._view, self._projection,
                               renderer=p.ER_TINY_RENDERER, flags=p.ER_NO_SEGMENTATION_MASK,
                               lightDirection=[0.0, 0.0, 1.0], lightAmbientCoeff=0.6, lightDiffuseCoeff=0.4,
                               lightSpecularCoeff=0.0, shadow=0, physicsClientId=self.client)
        return np.ascontiguousarray(np.asarray(out[2], dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3])

    def pixels_to_world(self, uv, z: float) -> np.ndarray:
        """World (x, y) ``(N, 2)`` of pixel coordinates ``(N, 2)`` (column, row) seen on the plane at height z."""
        uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
        k = self.intrinsics
        depth = self.height_m - z
        local = np.column_stack([(uv[:, 0] - k.cx) / k.fx * depth, (uv[:, 1] - k.cy) / k.fy * depth,
                                 np.full(len(uv), depth), np.ones(len(uv))])
        return (local @ self.T_world_optical.T)[:, :2]


def find_markers(hsv: np.ndarray, hue_deg: float, min_pixels: float) -> np.ndarray:
    """Centroids ``(K, 2)`` (column, row) of every blob of ``hue_deg`` in an OpenCV HSV image with at
    least ``min_pixels`` pixels."""
    target = hue_deg / 2.0                                       # OpenCV hue runs 0..180
    diff = np.abs(hsv[:, :, 0].astype(np.float64) - target)
    near = np.minimum(diff, 180.0 - diff) <= HUE_TOLERANCE_DEG / 2
    mask = near & (hsv[:, :, 1] >= MIN_SATURATION * 255) & (hsv[:, :, 2] >= MIN_VALUE * 255)
    _, _, stats, centroids = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    return centroids[1:][stats[1:, cv2.CC_STAT_AREA] >= min_pixels].reshape(-1, 2)


def pairing_tolerance(marker_offsets, body_radius_m: float) -> float:
    """How far (m) a front and a back blob may be from the robot's own marker spacing and still be
    taken as one robot's pair.

    On one robot the markers are ``d`` apart; a front marker and a back marker of two robots, whose
    bodies cannot overlap, are at least ``c = 2 r - |front| - |back|`` apart (offsets from the body's
    axis). The tolerance is half the gap between the two, so no pair of two robots ever passes.
    ValueError when the layout leaves no gap (the markers would sit too far out on the body).
    """
    offsets = np.asarray(marker_offsets, dtype=np.float64)[:, :2]
    same = float(np.linalg.norm(offsets[0] - offsets[1]))
    cross = 2 * body_radius_m - float(np.linalg.norm(offsets, axis=1).sum())
    if not cross > same:
        raise ValueError(f"the markers ({same:.3f} m apart, {np.linalg.norm(offsets, axis=1).round(3).tolist()} m "
                         f"off the axis of a body of radius {body_radius_m:g} m) cannot be paired: two robots' "
                         f"markers may stand as close as one robot's")
    return (cross - same) / 2


class LocalizationServer:
    """Base poses (x, y, yaw) of a simulation's robots, as the host PC reported them.

    Parameters
    ----------
    sim : labsim.sim.Simulation
    mode : {"truth", "ceiling"}
    noise_xy_m, noise_yaw_rad : float
        Standard deviations of the Gaussian noise added to x and y (each) and to yaw.
    rng : numpy.random.Generator, optional
        Source of the noise; required once any noise is non-zero.
    camera_height_m, pixel_size_m : float
        The ceiling camera (``ceiling`` mode).
    """

    def __init__(self, sim, mode: str = "truth", noise_xy_m: float = 0.0, noise_yaw_rad: float = 0.0,
                 rng: np.random.Generator | None = None, camera_height_m: float = 3.0,
                 pixel_size_m: float = 0.007):
        one_of("mode", mode, MODES)
        if rng is not None and not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.sim = sim
        self.mode = mode
        self.rng = rng
        self._default = _check_noise(noise_xy_m, noise_yaw_rad, rng)
        self._noise: dict[int, tuple[float, float]] = {}
        self.camera = None
        if mode == "ceiling":
            for robot in sim.robots:
                pairing_tolerance(robot.marker_offsets, robot.body_radius)
            self.camera = CeilingCamera(sim.client, sim.spec.bounds, camera_height_m, pixel_size_m)
        self._cache_key = None
        self._cache: dict[int, tuple[float, float, float] | None] = {}

    def set_noise(self, robot_id: int, xy: float, yaw: float) -> None:
        """Override the noise of one robot (std of x and y each, m; of yaw, rad)."""
        self._robot(robot_id)
        self._noise[robot_id] = _check_noise(xy, yaw, self.rng)

    def locate(self, robot_id: int) -> tuple[float, float, float]:
        """The reported base pose of robot ``robot_id``: (x, y, yaw) in m, m, rad.

        Raises LocalizationError in ``ceiling`` mode when its markers are not seen.
        """
        robot = self._robot(robot_id)
        if self.mode == "truth":
            x, y, yaw = robot.base_pose()
        else:
            found = self.detect().get(robot_id)
            if found is None:
                raise LocalizationError(f"the ceiling camera does not see robot {robot_id}'s markers "
                                        f"(true pose {robot.base_pose()})")
            x, y, yaw = found
        sxy, syaw = self._noise.get(robot_id, self._default)
        if sxy > 0 or syaw > 0:
            dx, dy, dyaw = self.rng.standard_normal(3) * (sxy, sxy, syaw)
            x, y, yaw = x + dx, y + dy, yaw + dyaw
        return float(x), float(y), float(wrap_angle(yaw))

    def detect(self) -> dict[int, tuple[float, float, float] | None]:
        """Noise-free ceiling-camera poses of every robot (None where unseen), from one image.

        The image is rendered again only when some robot has moved since the last call.
        """
        if self.camera is None:
            raise ValueError("detect() needs mode='ceiling'")
        key = tuple(r.base_pose() for r in self.sim.robots)
        if key != self._cache_key:
            hsv = cv2.cvtColor(self.camera.render(), cv2.COLOR_RGB2HSV)
            blobs: dict[tuple, np.ndarray] = {}
            self._cache = {r.id: self._pose_from_markers(hsv, r, blobs) for r in self.sim.robots}
            self._cache_key = key
        return dict(self._cache)

    def _pose_from_markers(self, hsv: np.ndarray, robot, blobs: dict) -> tuple[float, float, float] | None:
        """The robot's pose from the one front and back blob of its code that stand as far apart as
        its markers; ``blobs`` caches each hue's blob centres (world x, y) for the image."""
        k = self.camera.intrinsics
        metres_per_px = (self.camera.height_m - robot.marker_top_z) / k.fx
        min_pixels = MIN_MARKER_SHARE * math.pi * (robot.marker_radius_m / metres_per_px) ** 2
        front, back = (self._blobs(hsv, hue, robot.marker_top_z, min_pixels, blobs) for hue in marker_hues(robot.id))
        offsets = robot.marker_offsets[:, :2]
        axis = offsets[0] - offsets[1]
        gap = np.linalg.norm(front[:, None] - back[None], axis=2)
        pairs = np.argwhere(np.abs(gap - np.linalg.norm(axis)) <= pairing_tolerance(offsets, robot.body_radius))
        if len(pairs) != 1:
            return None
        f, b = front[pairs[0, 0]], back[pairs[0, 1]]
        yaw = math.atan2(*(f - b)[::-1]) - math.atan2(axis[1], axis[0])
        c, s = math.cos(yaw), math.sin(yaw)
        mid = offsets.mean(axis=0)
        centre = (f + b) / 2 - np.array([c * mid[0] - s * mid[1], s * mid[0] + c * mid[1]])
        return float(centre[0]), float(centre[1]), float(wrap_angle(yaw))

    def _blobs(self, hsv, hue: float, z: float, min_pixels: float, cache: dict) -> np.ndarray:
        key = (hue, z, min_pixels)
        if key not in cache:
            cache[key] = self.camera.pixels_to_world(find_markers(hsv, hue, min_pixels), z)
        return cache[key]

    def _robot(self, robot_id):
        robots = self.sim.robots
        return robots[integer("robot_id", robot_id, 0, len(robots) - 1)]


def dead_reckon(last_fix: Sequence[float], move_start: Sequence[float],
                move_end: Sequence[float]) -> tuple[float, float, float]:
    """Where a robot the server cannot see believes it is: its last fix advanced by its odometry.

    ``last_fix`` is the pose it believed as the move began; ``move_start`` and ``move_end`` are
    the platform's odometry poses at the move's ends (all (x, y, yaw) in m, m, rad). The move's
    displacement is taken in the robot's own frame at ``move_start`` and applied in the frame of
    ``last_fix``, so an error in the fix's heading turns the displacement with it, as on a real
    platform. Returns (x, y, yaw), the yaw wrapped to [-π, π].
    """
    bx, by, byaw = (float(v) for v in last_fix)
    sx, sy, syaw = (float(v) for v in move_start)
    ex, ey, eyaw = (float(v) for v in move_end)
    c, s = math.cos(syaw), math.sin(syaw)
    fwd, side = c * (ex - sx) + s * (ey - sy), -s * (ex - sx) + c * (ey - sy)
    cb, sb = math.cos(byaw), math.sin(byaw)
    return bx + cb * fwd - sb * side, by + sb * fwd + cb * side, float(wrap_angle(byaw + eyaw - syaw))


def _check_noise(xy, yaw, rng) -> tuple[float, float]:
    non_negative("noise_xy_m", xy)
    non_negative("noise_yaw_rad", yaw)
    if (xy > 0 or yaw > 0) and rng is None:
        raise ValueError("rng (a numpy.random.Generator) is required for non-zero localization noise")
    return float(xy), float(yaw)
