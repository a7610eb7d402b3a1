"""The mission runner: a team of robots exploring a world, as a discrete-event simulation.

Each robot runs its own :class:`entromap.agent.SurveyController` with its own
map; they talk only through the bus. Events are robot cycles ordered by
simulated time (ties by robot id), so the same configuration and seed give
the same mission, event for event. A cycle costs the acquisition time, then
the platform's motion time (path length over speed plus turns over angular
speed).
"""
from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field

import numpy as np

from entromap.agent import SurveyController
from entromap.bus import SimulatedWireless
from entromap.explore import gradient_field
from entromap.map import VoxelMap
from entromap.messages import encode
from labsim.localization import LocalizationError, LocalizationServer
from labsim.rangecam import RangeCamera, RangeNoise
from labsim.robot import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH
from labsim.mission.config import MissionConfig
from labsim.mission.host import MapCollector, MasterController
from labsim.mission.metrics import FreeVolumeTracker, MapScorer, team_metrics
from labsim.sim import Simulation
from labsim.world import load_world


@dataclass
class RobotLog:
    """What one robot did: its path (t, x, y), viewpoints (t, position, gaze) and distance."""

    path: list = field(default_factory=list)
    viewpoints: list = field(default_factory=list)
    distance_m: float = 0.0
    acquisitions: int = 0
    failed_at_s: float | None = None
    done_at_s: float | None = None


@dataclass
class Snapshot:
    """The mission at one instant, for mission.png (after the paper's Fig. 6)."""

    time_s: float
    entropy_bits: float
    team_map: VoxelMap
    paths: list
    viewpoints: list
    gradient_robot: int
    gradient_field: tuple


@dataclass
class MissionResult:
    config: MissionConfig
    summary: dict
    entropy_rows: list
    team_map: VoxelMap
    robot_maps: list
    logs: list
    snapshots: list
    footprint: np.ndarray
    """Ground-truth obstacle footprint over the bounds' x-y cells (for pictures)."""


class MissionRunner:
    """Runs one mission; ``progress(time_s, entropy_fraction)`` is called after every cycle."""

    def __init__(self, config: MissionConfig, progress=None):
        self.config = config
        self.progress = progress
        self.spec = load_world(config.world)
        self.master = MasterController()

    def run(self) -> MissionResult:
        cfg = self.config
        wall0 = time.perf_counter()
        rng = np.random.default_rng(cfg.seed)
        sim_rng, sensor_rng, loc_rng, bus_rng = rng.spawn(4)
        with Simulation(self.spec, n_robots=cfg.robots, rng=sim_rng, start_jitter_m=cfg.start_jitter_m,
                        params=cfg.robot) as sim:
            loc = LocalizationServer(sim, mode=cfg.localization.mode, noise_xy_m=cfg.localization.noise_xy_m,
                                     noise_yaw_rad=cfg.localization.noise_yaw_rad, rng=loc_rng)
            for fault in cfg.faults:
                if fault.noise_xy_m is not None or fault.noise_yaw_rad is not None:
                    xy, yaw = fault.noise_xy_m, fault.noise_yaw_rad
                    loc.set_noise(fault.robot, cfg.localization.noise_xy_m if xy is None else xy,
                                  cfg.localization.noise_yaw_rad if yaw is None else yaw)
            bus = SimulatedWireless(range(cfg.robots), cfg.channel, bus_rng)
            self._range_cameras = [self._range_camera(sim, r) for r in sim.robots] if cfg.sensor == "raycast" else []
            self._odometry = {}
            team = MapCollector(self._new_map(), cfg.agent.max_range_m)
            own = [MapCollector(self._new_map(), cfg.agent.max_range_m) for _ in sim.robots]
            scorer = MapScorer(self.spec, cfg.voxel_size_m)
            free_seen = FreeVolumeTracker(scorer, cfg.free_volume_fraction)
            agents = [SurveyController(i, self._new_map(), r.body_radius, cfg.strategy, cfg.explore, cfg.agent)
                      for i, r in enumerate(sim.robots)]
            logs = [RobotLog() for _ in sim.robots]
            fail_at = {f.robot: f.fail_at_s for f in cfg.faults if f.fail_at_s is not None}
            rows = [self._entropy_row(0.0, team, agents)]
            reached = {}
            snapshots = []
            levels = list(np.linspace(1.0, cfg.stop_entropy_fraction, cfg.snapshots + 1)[1:-1])
            for i, r in enumerate(sim.robots):
                x, y, _ = r.base_pose()
                logs[i].path.append((0.0, x, y))
            events = [(0.0, i) for i in range(cfg.robots)]
            heapq.heapify(events)
            self.master.start()
            try:
                while events and self.master.active:
                    self.master.wait_while_paused()
                    if not self.master.running:
                        break
                    now, i = heapq.heappop(events)
                    if now > cfg.max_time_s:
                        self.master.stop("time_limit")
                        break
                    if i in fail_at and now + cfg.acquisition_time_s > fail_at[i]:
                        logs[i].failed_at_s = fail_at[i]      # it fails before this cycle's batch
                        continue
                    duration = self._cycle(i, now, sim, loc, bus, team, own[i], agents, logs, sensor_rng)
                    t_batch = now + cfg.acquisition_time_s
                    free_seen.update(team.map, t_batch)
                    rows.append(self._entropy_row(t_batch, team, agents))
                    frac = rows[-1][1] / team.initial_entropy
                    for f in cfg.report_fractions:
                        if f not in reached and frac <= f:
                            reached[f] = t_batch
                    while levels and frac <= levels[0]:
                        levels.pop(0)
                        snapshots.append(self._snapshot(t_batch, team, agents, logs, sim))
                    if self.progress:
                        self.progress(t_batch, frac)
                    if frac <= cfg.stop_entropy_fraction:
                        self.master.stop("entropy_fraction")
                    elif agents[i].done:
                        logs[i].done_at_s = t_batch
                    else:
                        heapq.heappush(events, (now + duration, i))
                if self.master.running:
                    self.master.stop("all_done")
            except KeyboardInterrupt:
                self.master.stop("interrupted")
            end_time = min(max(r[0] for r in rows), cfg.max_time_s)
            snapshots.append(self._snapshot(end_time, team, agents, logs, sim))
            summary = self._summary(team, own, agents, logs, bus, reached, end_time, scorer, free_seen,
                                    time.perf_counter() - wall0)
            return MissionResult(cfg, summary, rows, team.map, [a.map for a in agents], logs, snapshots,
                                 scorer.truth.occupied.any(axis=2))

    # -- one robot cycle ----------------------------------------------------------------
    def _cycle(self, i, now, sim, loc, bus, team, own, agents, logs, rng) -> float:
        """Acquire, share, receive, select, announce, move. Returns the cycle's duration (s)."""
        cfg = self.config
        robot, agent, log = sim.robots[i], agents[i], logs[i]
        base = self._locate(loc, i, robot)
        believed = robot.sensor_pose_from_base(*base)
        t_batch = now + cfg.acquisition_time_s
        sonar = robot.sonar(rng)
        if sonar.min() >= cfg.acquire_clearance_m:
            points = self._acquire(robot, believed, rng)
            team.integrate(points, believed.position, self._bodies(sim), also=[own])
            batch = agent.integrate_batch(points, believed)
            log.acquisitions += 1
            if len(batch.points):
                bus.broadcast(i, encode(i, t_batch, batch), t_batch)
        for message in bus.receive(i, t_batch):
            agent.receive(message)
        vp, announcement = agent.select_next(believed)
        if vp is None:
            return cfg.acquisition_time_s
        bus.broadcast(i, encode(i, t_batch, announcement), t_batch)
        if sonar.min() < cfg.acquire_clearance_m:
            # too close to acquire: back away from the nearest echo before heading on
            away = base[2] + math.pi + 2 * math.pi * int(np.argmin(sonar)) / len(sonar)
            bx, by = base[0] + cfg.acquire_clearance_m * math.cos(away), base[1] + cfg.acquire_clearance_m * math.sin(away)
        else:
            bx, by = self._base_target(robot, vp.position, vp.yaw)
        start = robot.base_pose()
        move = robot.move_to(bx, by, vp.yaw)
        self._odometry[i] = (base, start, move.final_pose)
        x, y, _ = robot.base_pose()
        log.distance_m += move.distance_m
        log.path.append((t_batch + move.time_s, x, y))
        log.viewpoints.append((t_batch, vp.position.copy(), vp.gaze.copy()))
        return cfg.acquisition_time_s + move.time_s

    def _acquire(self, robot, believed, rng) -> np.ndarray:
        """One batch V_k in the world frame as the robot believes it (through its localized pose)."""
        T_true = robot.T_world_optical()
        T_believed = robot.T_world_optical(believed)
        if self.config.sensor == "stereo":
            left, right = robot.capture()
            rig = robot.stereo_camera.rig
            return rig.points(rig.disparity(left, right), T_believed)
        pts = self._range_cameras[robot.id].scan(T_true, rng)
        correction = T_believed @ np.linalg.inv(T_true)
        return pts @ correction[:3, :3].T + correction[:3, 3]

    def _locate(self, loc, i, robot) -> tuple[float, float, float]:
        """The localization server's fix; where the ceiling camera cannot see the robot,
        its last fix advanced by the platform's odometry of the last move."""
        try:
            return loc.locate(i)
        except LocalizationError:
            if i not in self._odometry:
                raise
            believed, start, end = self._odometry[i]
            # the last move's displacement in the robot's own frame, applied to the last belief
            c, s = math.cos(start[2]), math.sin(start[2])
            dx, dy = end[0] - start[0], end[1] - start[1]
            fwd, side = c * dx + s * dy, -s * dx + c * dy
            cb, sb = math.cos(believed[2]), math.sin(believed[2])
            return (believed[0] + cb * fwd - sb * side, believed[1] + sb * fwd + cb * side,
                    believed[2] + end[2] - start[2])

    def _range_camera(self, sim, robot) -> RangeCamera:
        """The ray-cast sensor: the stereo head's pixel grid, every ``raycast_stride``-th pixel, stereo-like noise."""
        fx = (CAMERA_WIDTH / 2) / math.tan(math.radians(CAMERA_HFOV_DEG) / 2)
        noise = RangeNoise.stereo_like(fx, robot.baseline_m, self.config.raycast_disparity_noise_px)
        return RangeCamera(sim.client, CAMERA_WIDTH, CAMERA_HEIGHT, CAMERA_HFOV_DEG,
                           max_range=self.config.agent.max_range_m, noise=noise, stride=self.config.raycast_stride)

    @staticmethod
    def _base_target(robot, sensor_position, yaw) -> tuple[float, float]:
        """Base position that puts the sensor at ``sensor_position`` with heading ``yaw``."""
        offset = robot.sensor_pose_from_base(0.0, 0.0, yaw).position
        return float(sensor_position[0] - offset[0]), float(sensor_position[1] - offset[1])

    @staticmethod
    def _bodies(sim):
        return [(np.array(r.base_pose()[:2]), r.body_radius + 0.03, r.height + 0.03) for r in sim.robots]

    def _new_map(self) -> VoxelMap:
        cfg = self.config
        return VoxelMap(cfg.voxel_size_m, cfg.bins, self.spec.bounds, cfg.sensor_model)

    @staticmethod
    def _entropy_row(t, team, agents):
        return (t, team.map.entropy(), *[a.map.entropy() for a in agents])

    def _snapshot(self, t, team, agents, logs, sim) -> Snapshot:
        k = 0
        pose = sim.robots[k].sensor_pose()
        return Snapshot(t, team.map.entropy(), team.map.copy(), [list(l.path) for l in logs],
                        [list(l.viewpoints) for l in logs], k, gradient_field(agents[k].map, pose))

    def _summary(self, team, own, agents, logs, bus, reached, end_time, scorer, free_seen, wall) -> dict:
        cfg = self.config
        stats = bus.stats()
        messages = {}
        for i in range(cfg.robots):
            per = stats.get(i, {})
            messages[str(i)] = {kind: per.get(kind, {"count": 0, "bytes": 0}) for kind in ("viewpoint", "measurements")}
        return {
            "robots": cfg.robots,
            "strategy": cfg.strategy,
            "sensor": cfg.sensor,
            "seed": cfg.seed,
            "world": self.spec.name,
            "voxel_size_m": cfg.voxel_size_m,
            "bins": cfg.bins,
            "initial_entropy_bits": team.initial_entropy,
            "final_entropy_bits": team.map.entropy(),
            "final_entropy_fraction": team.entropy_fraction(),
            "mission_time_s": end_time,
            "time_to_entropy_fraction_s": {f"{f:g}": reached.get(f) for f in cfg.report_fractions},
            "viewpoints": {str(i): len(l.viewpoints) for i, l in enumerate(logs)},
            "acquisitions": {str(i): l.acquisitions for i, l in enumerate(logs)},
            "distance_m": {str(i): l.distance_m for i, l in enumerate(logs)},
            "robot_final_entropy_bits": {str(i): a.map.entropy() for i, a in enumerate(agents)},
            "failed_at_s": {str(i): l.failed_at_s for i, l in enumerate(logs) if l.failed_at_s is not None},
            "messages": messages,
            "messages_dropped": bus.dropped,
            "accuracy": scorer.score(team.map),
            f"time_to_{cfg.free_volume_fraction:g}_free_observed_s": free_seen.reached_at,
            **team_metrics([len(o.map) for o in own], len(team.map)),
            "stop_reason": self.master.stop_reason,
            "wall_time_s": wall,
        }
