"""A headless PyBullet simulation of one world and its team of Scout robots."""
from __future__ import annotations

import math

import numpy as np
from labsim.bullet import p

from entromap.validate import non_negative
from labsim.robot import MAX_ROBOTS, SCOUT_URDF, Robot, RobotParams, scout_footprint
from labsim.world import WorldSpec

MAX_JITTER_DRAWS = 1000


class Simulation:
    """A ``p.DIRECT`` PyBullet client holding a world's static objects and ``n_robots`` robots.

    Parameters
    ----------
    spec : WorldSpec
        The world, from :func:`labsim.world.load_world`.
    n_robots : int
        Team size; robot i starts at ``starts[i]``.
    starts : list of (x, y, yaw), optional
        The robots' start poses (m, m, rad); default the world's ``[[starts]]``.
    rng : numpy.random.Generator, optional
        Draws the start jitter; required when ``start_jitter_m > 0``.
    start_jitter_m : float
        Each start position moves by a uniform draw from a disc of this radius
        (m), re-drawn until the robot touches no obstacle and no teammate.
    params : RobotParams, optional
        The robots' platform and sonar parameters.

    Raises
    ------
    ValueError
        For bad arguments, or when a start pose collides (naming the world
        file), before the PyBullet client is left open.
    """

    def __init__(self, spec: WorldSpec, n_robots: int = 2, rng: np.random.Generator | None = None,
                 start_jitter_m: float = 0.0, params: RobotParams | None = None, starts=None):
        if not isinstance(spec, WorldSpec):
            raise ValueError(f"spec must be a WorldSpec from labsim.world.load_world, got {type(spec).__name__}")
        given = spec.starts if starts is None else [tuple(float(v) for v in s) for s in starts]
        limit = min(len(given), MAX_ROBOTS)
        if isinstance(n_robots, bool) or not isinstance(n_robots, (int, np.integer)) or not 1 <= n_robots <= limit:
            source = f"{spec.path} lists {len(spec.starts)}" if starts is None else f"{len(given)} were given"
            raise ValueError(f"n_robots must be an integer in [1, {limit}] ({source} start poses; the markers' "
                             f"two-colour codes are unique for at most {MAX_ROBOTS} robots), got {n_robots!r}")
        non_negative("start_jitter_m", start_jitter_m)
        if start_jitter_m > 0 and not isinstance(rng, np.random.Generator):
            raise ValueError("rng must be a numpy.random.Generator when start_jitter_m > 0")
        params = RobotParams() if params is None else params
        if not isinstance(params, RobotParams):
            raise ValueError(f"params must be a RobotParams, got {type(params).__name__}")
        self.spec = spec
        self.params = params
        radius, height = scout_footprint()
        starts = _start_poses(spec, given, int(n_robots), radius, height, float(start_jitter_m), rng)
        self.clearance = spec.clearance_map(height)
        self.robots: list[Robot] = []
        self.client = p.connect(p.DIRECT)
        try:
            self.static_bodies = spec.spawn(self.client)
            self.floor_body = self.static_bodies.get("floor", -1)
            for i, start in enumerate(starts):
                body = p.loadURDF(str(SCOUT_URDF), flags=p.URDF_ENABLE_CACHED_GRAPHICS_SHAPES,
                                  physicsClientId=self.client)
                self.robots.append(Robot(self, i, body, start, params))
            for robot in self.robots:
                if robot.in_contact():
                    raise ValueError(f"{spec.path}: starts[{robot.id}]: robot {robot.id} at "
                                     f"{robot.base_pose()} touches another body in PyBullet")
        except BaseException:
            self.close()
            raise

    def place_at(self, time_s: float) -> None:
        """Put every robot's body where its trajectory has it at simulated ``time_s``."""
        for robot in self.robots:
            robot.place_at(time_s)

    def close(self) -> None:
        """Disconnect the PyBullet client (idempotent)."""
        if getattr(self, "client", None) is not None:
            if p.isConnected(self.client):
                p.disconnect(self.client)
            self.client = None

    def __enter__(self) -> "Simulation":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _start_poses(spec: WorldSpec, given, n: int, radius: float, height: float, jitter: float,
                 rng: np.random.Generator | None) -> list[tuple[float, float, float]]:
    """Start pose of each robot: its given start, moved by a collision-free jitter draw."""
    starts: list[tuple[float, float, float]] = []
    draws = MAX_JITTER_DRAWS if jitter > 0 else 1
    for i in range(n):
        x0, y0, yaw = given[i]
        for _ in range(draws):
            x, y = x0, y0
            if jitter > 0:
                r, a = jitter * math.sqrt(rng.uniform()), rng.uniform(0.0, 2 * math.pi)
                x, y = x0 + r * math.cos(a), y0 + r * math.sin(a)
            problem = spec.start_problem(x, y, radius, height)
            if problem is None:
                problem = next((f"it overlaps robot {j}" for j, q in enumerate(starts)
                                if math.hypot(x - q[0], y - q[1]) < 2 * radius), None)
            if problem is None:
                break
        if problem is not None:
            if jitter > 0:
                problem = f"no collision-free pose within {jitter} m after {draws} draws (last: {problem})"
            raise ValueError(f"{spec.path}: starts[{i}]: {problem}")
        starts.append((x, y, yaw))
    return starts
