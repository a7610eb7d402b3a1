"""The mission runner: a team of robots exploring a world, as a discrete-event simulation.

Each robot runs its own :class:`entromap.agent.SurveyController` with its own
map; they talk only through the bus, whose links the radio of ``[channel]``
decides (:mod:`labsim.radio`: range and walls, at the time of sending).
Events are robot cycles ordered by simulated time (ties by robot id), so the
same configuration and seed give the same mission, event for event. A cycle
follows the paper's Fig. 5: read the bus, acquire and share a batch (the
acquisition time), select a viewpoint and the path there, announce it, and
drive the path (the platform's motion time). Deployed from the world's
entrance, robot k's first cycle comes k ``deploy.interval_s`` after the start,
so the team leaves the door one robot after another.
Motion happens in simulated time: at every event each robot's body stands
where its trajectory has it then, for the sensors, the ceiling camera, the
teammates' drives and the pictures.

A robot with no reachable frontier left is done: it does not acquire, but it
keeps reading the bus every ``acquisition_time_s`` and wakes when its map
(filled by its teammates' batches) offers work again. The mission ends at the
entropy fraction, when every robot is done, at the time limit, or on Ctrl-C
(checked between cycles, so the outputs are still written).

Besides what it measures of the map, the summary tells whether coordination did anything:
``coordination_changed_share``, the share of (sampled, :func:`compare_every`) selections whose choice
differs from the one the same strategy makes without teammates, and ``redundant_entropy_bits``
(:mod:`labsim.mission.redundancy`), the work a robot duplicated within a minute of a teammate.
"""
from __future__ import annotations

import heapq
import math
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from entromap.agent import SurveyController
from entromap.bus import SimulatedWireless, message_rate
from entromap.determinism import numpy_kernels
from entromap.explore import gradient_field
from entromap.explore.trace import SelectionTrace
from entromap.map import VoxelMap
from entromap.messages import KIND_NAMES, encode
from labsim.localization import LocalizationError, LocalizationServer, dead_reckon
from labsim.rangecam import RangeCamera, RangeNoise
from entromap.body import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH
from labsim.entrance import EntranceCluster
from labsim.robot import MIN_MOTION_M, scout_footprint
from labsim.mission.checkpoint import (CHECKPOINT, load_checkpoint, restore, save_checkpoint, seed_streams,
                                       viewpoint_from_state, viewpoint_state)
from labsim.mission.config import MissionConfig, config_from_dict
from labsim.mission.host import MapCollector, MasterController
from labsim.mission.interrupt import ctrl_c
from labsim.mission.metrics import FreeVolumeTracker, MapScorer, team_metrics
from labsim.mission.preflight import check_mission
from labsim.mission.record import MissionObserver, MissionView, RobotView
from labsim.mission.reachable import REACHABLE_FRACTION, reachable_free
from labsim.mission.redundancy import RedundancyTracker
from labsim.mission.summary_schema import PROVENANCE_FIELDS, WALL_CLOCK_FIELDS, ordered  # noqa: F401 (the first
# two are the runner's interface too: what a comparison of two runs' summaries leaves out)
from labsim.radio import Radio, radio_summary
from labsim.provenance import package_versions
from labsim.sim import Simulation


COMPARE_EVERY = 4
"""``coordination_changed_share`` replays one selection in this many without teammates in a team of
two (each robot's first, fifth, ... viewpoint), one in ``COMPARE_EVERY · n/2`` in a team of n
(:func:`compare_every`): replaying every one made the short lab mission of the behaviour pin some
70 % slower, one in four some 15 % (the replay is a whole selection). A traced mission replays every
selection for its rows, but its summary counts the same sample, so tracing changes no summary field."""


def compare_every(robots: int) -> int:
    """Each robot's selections per one replayed without teammates (:data:`COMPARE_EVERY`): a team replays
    about as many a second whatever its size, so the sample does not cost a large team more per robot
    (16 robots replaying one in four spent an eighth of their selection time on it)."""
    return COMPARE_EVERY * max(1, robots // 2)


@dataclass
class RobotLog:
    """What one robot did: its path (t, x, y), viewpoints (t, position, gaze) and distance."""

    path: list = field(default_factory=list)
    viewpoints: list = field(default_factory=list)
    distance_m: float = 0.0
    acquisitions: int = 0
    failed_at_s: float | None = None
    done_at_s: float | None = None
    """When it last became done (None if it was not done at the end)."""
    idle_s: float = 0.0
    """Simulated seconds it was done or could not move."""
    planning_ms: list = field(default_factory=list)

    def state_dict(self) -> dict:
        """The log as JSON-able values (the path is the trajectory's, not saved here)."""
        return {"viewpoints": [viewpoint_state(v) for v in self.viewpoints],
                "distance_m": self.distance_m, "acquisitions": self.acquisitions, "failed_at_s": self.failed_at_s,
                "done_at_s": self.done_at_s, "idle_s": self.idle_s,
                "planning_ms": [None if math.isnan(v) else v for v in self.planning_ms]}

    def load_state_dict(self, s: dict) -> None:
        """Take back a :meth:`state_dict`."""
        self.viewpoints = [viewpoint_from_state(v) for v in s["viewpoints"]]
        self.distance_m, self.acquisitions, self.idle_s = float(s["distance_m"]), int(s["acquisitions"]), float(s["idle_s"])
        self.failed_at_s, self.done_at_s = s["failed_at_s"], s["done_at_s"]
        self.planning_ms = [math.nan if v is None else float(v) for v in s["planning_ms"]]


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
    selections: list | None = None
    """With ``trace``: a row of :data:`entromap.explore.trace.SELECTION_COLUMNS` per viewpoint selection."""


@dataclass
class _Run:
    """The state of one running mission."""

    sim: Simulation
    loc: LocalizationServer
    bus: SimulatedWireless
    team: MapCollector
    own: list
    agents: list
    logs: list
    rng: np.random.Generator
    scorer: MapScorer
    free_seen: FreeVolumeTracker
    reachable: FreeVolumeTracker
    reachable_part: FreeVolumeTracker     # the reachable free volume at free_volume_fraction
    fail_at: dict
    rows: list = field(default_factory=list)
    reached: dict = field(default_factory=dict)
    snapshots: list = field(default_factory=list)
    levels: list = field(default_factory=list)
    odometry: dict = field(default_factory=dict)
    range_cameras: list = field(default_factory=list)
    selections: list | None = None
    coordination: list = field(default_factory=lambda: [0, 0])
    """[sampled selections that chose a viewpoint (:func:`compare_every`), of them those whose choice
    differs from the one made without teammates]"""
    # the host integrates a batch into the team map while the robot selects (its kernels free the GIL)
    host: ThreadPoolExecutor = field(default_factory=lambda: ThreadPoolExecutor(1, thread_name_prefix="entromap-host"))
    hosting: Future | None = None


class MissionRunner:
    """Runs one mission; ``on_loaded(time_s)`` is called once the world is loaded and the robots stand
    at their starts (or where the checkpoint left them), ``progress(time_s, entropy_fraction)`` after
    every cycle, and ``observer.on_cycle(view)`` (a :class:`labsim.mission.record.MissionView`) too, then
    ``observer.on_end(result)`` once the mission has stopped (see :mod:`labsim.mission.record`).
    With ``out_dir``, the mission writes ``out_dir/checkpoint.npz`` every ``checkpoint_interval_s``
    of simulated time (:mod:`labsim.mission.checkpoint`); :meth:`resume` continues from it.
    With ``trace``, the result lists every viewpoint selection (``selections``; a resumed mission
    traces as its checkpoint did)."""

    def __init__(self, config: MissionConfig, progress=None, observer: MissionObserver | None = None, out_dir=None,
                 trace: bool = False, on_loaded=None):
        self.config = config
        self.progress = progress
        self.on_loaded = on_loaded
        self.observer = observer
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.spec = check_mission(config)
        self.master = MasterController()
        self._interrupted = False
        self._resume = None
        self.trace = bool(trace)
        self.resumed_from_s: list[float] = []
        """Simulated times of the checkpoints this mission was resumed from."""

    @classmethod
    def resume(cls, out_dir, progress=None, observer: MissionObserver | None = None) -> "MissionRunner":
        """The mission whose last checkpoint is ``out_dir/checkpoint.npz``, ready to :meth:`run` on from it
        (with the configuration stored there); ValueError naming the file when it cannot be."""
        state = load_checkpoint(Path(out_dir) / CHECKPOINT)
        runner = cls(config_from_dict(state["config"], f"{state['path']}: config"), progress, observer, out_dir)
        runner._resume = state
        runner.resumed_from_s = [*state["resumed_from_s"], state["time_s"]]
        return runner

    def interrupt(self) -> None:
        """Stop the mission at the next cycle boundary (safe from a signal handler or another thread)."""
        self._interrupted = True

    def run(self) -> MissionResult:
        cfg = self.config
        wall0 = time.perf_counter()
        sim_rng, sensor_rng, loc_rng, bus_rng = seed_streams(cfg.seed)
        interval = cfg.checkpoint_interval_s if self.out_dir is not None else 0.0
        starts = self._entrance_starts(sim_rng) if cfg.deploy.mode == "entrance" else None
        # Ctrl-C stops the loop between cycles (interrupt()), never inside a compiled kernel or a file
        jitter_m = 0.0 if starts else cfg.start_jitter_m
        with ctrl_c() as request, request.watching(self), \
                Simulation(self.spec, n_robots=cfg.robots, rng=sim_rng, start_jitter_m=jitter_m, params=cfg.robot,
                           starts=starts) as sim:
            run = self._start(sim, sensor_rng, loc_rng, bus_rng)
            events, next_checkpoint = [(cfg.deploy.start_time_s(i), i) for i in range(cfg.robots)], interval
            if self._resume is not None:
                events = restore(run, self._resume, self._new_map, Snapshot)
                next_checkpoint = self._resume["next_checkpoint_s"]
                wall0 -= self._resume["wall_s"]       # wall_time_s counts the time before the checkpoint too
            else:
                self._deployed(run)
            heapq.heapify(events)
            if self.on_loaded:
                self.on_loaded(events[0][0] if events else 0.0)
            if interval:
                self.out_dir.mkdir(exist_ok=True)
            self.master.start()
            try:
                self._drive(run, events, next_checkpoint, interval, wall0)
            except KeyboardInterrupt:
                self.master.stop("interrupted")
            finally:
                run.host.shutdown()
            end_time = min(max(r[0] for r in run.rows), cfg.max_time_s)
            run.snapshots.append(self._snapshot(run, end_time))
            for robot, log in zip(sim.robots, run.logs):
                log.path = robot.trajectory.waypoints_until(end_time)
            summary = self._summary(run, end_time, time.perf_counter() - wall0)
            result = MissionResult(cfg, summary, run.rows, run.team.map, [a.map for a in run.agents], run.logs,
                                   run.snapshots, run.scorer.truth.occupied.any(axis=2), run.selections)
            if self.observer is not None:
                self.observer.on_end(result)
            return result

    def _drive(self, run: _Run, events: list, next_checkpoint: float, interval: float, wall0: float) -> None:
        """Cycle the robots in time order until a stop: the master's, the time limit or all done."""
        cfg = self.config
        while events and self.master.active:
            self.master.wait_while_paused()
            if self._interrupted:
                self.master.stop("interrupted")
            if not self.master.running:
                break
            if interval and events[0][0] >= next_checkpoint:
                next_checkpoint = (math.floor(events[0][0] / interval) + 1) * interval
                save_checkpoint(self.out_dir / CHECKPOINT, run, cfg, events, next_checkpoint,
                                time.perf_counter() - wall0, self.resumed_from_s)
            now, i = heapq.heappop(events)      # the robot whose cycle comes next
            if now > cfg.max_time_s:
                self.master.stop("time_limit")
                break
            if self._fails(run, i, now):
                continue
            t_seen, duration = self._cycle(run, i, now)
            reason = self._account(run, t_seen) or ("all_done" if cfg.stop_when_done and _all_done(run, now) else None)
            if reason:
                self.master.stop(reason)
            else:
                heapq.heappush(events, (now + duration, i))
        if self.master.running:
            self.master.stop("all_done")

    def _entrance_starts(self, rng) -> list:
        """The team's start poses at the world's entrance, in the order it leaves (jittered per seed)."""
        cfg = self.config
        cluster = EntranceCluster(self.spec, *scout_footprint(), cfg.deploy.gap_m)
        return cluster.jittered(cfg.robots, cfg.start_jitter_m, rng)

    def _start(self, sim, sensor_rng, loc_rng, bus_rng) -> _Run:
        cfg = self.config
        loc = LocalizationServer(sim, mode=cfg.localization.mode, noise_xy_m=cfg.localization.noise_xy_m,
                                 noise_yaw_rad=cfg.localization.noise_yaw_rad, rng=loc_rng)
        for fault in cfg.faults:
            if fault.noise_xy_m is not None or fault.noise_yaw_rad is not None:
                xy, yaw = fault.noise_xy_m, fault.noise_yaw_rad
                loc.set_noise(fault.robot, cfg.localization.noise_xy_m if xy is None else xy,
                              cfg.localization.noise_yaw_rad if yaw is None else yaw)
        scorer = MapScorer(self.spec, cfg.voxel_size_m)
        visible = reachable_free(scorer.truth, sim.clearance, sim.robots[0].body,
                                 [r.base_pose()[:2] for r in sim.robots], cfg.agent.max_range_m, self.spec.solids())
        model, team_map = cfg.channel.path_loss(), self._new_map()
        link = None if model is None else Radio(sim, model).link
        run = _Run(sim=sim, loc=loc, bus=SimulatedWireless(range(cfg.robots), cfg.channel, bus_rng, link),
                   team=MapCollector(team_map, cfg.agent.max_range_m, RedundancyTracker(team_map.grid, cfg.robots),
                                     cfg.agent.teammate_slack_per_m2),
                   own=[MapCollector(self._new_map(), cfg.agent.max_range_m) for _ in sim.robots],
                   agents=[SurveyController(i, self._new_map(), r.body, cfg.strategy, cfg.explore, cfg.agent)
                           for i, r in enumerate(sim.robots)],
                   logs=[RobotLog() for _ in sim.robots], rng=sensor_rng, scorer=scorer,
                   free_seen=FreeVolumeTracker(scorer.truth.grid, scorer.truth.free, cfg.free_volume_fraction),
                   reachable=FreeVolumeTracker(scorer.truth.grid, visible, REACHABLE_FRACTION),
                   reachable_part=FreeVolumeTracker(scorer.truth.grid, visible, cfg.free_volume_fraction),
                   fail_at={f.robot: f.fail_at_s for f in cfg.faults if f.fail_at_s is not None},
                   levels=list(np.linspace(1.0, cfg.stop_entropy_fraction, cfg.snapshots + 1)[1:-1]),
                   selections=[] if self.trace else None)
        if cfg.sensor == "raycast":
            run.range_cameras = [self._range_camera(sim, r) for r in sim.robots]
        run.rows.append(self._entropy_row(0.0, run))
        return run

    @staticmethod
    def _deployed(run: _Run) -> None:
        """Each robot announces where it was deployed, before anyone scans: robots waiting their turn at
        an entrance are bodies their teammates' scans must not map as obstacles, nor their planners
        drive through."""
        for i, robot in enumerate(run.sim.robots):
            pose = robot.sensor_pose_from_base(*robot.base_pose())
            run.bus.broadcast(i, encode(i, 0.0, run.agents[i].standing(pose)), 0.0)

    # -- one robot cycle (Fig. 5) ---------------------------------------------------------
    def _cycle(self, run: _Run, i: int, now: float) -> tuple[float, float]:
        """Read, acquire, share, select, announce, drive. Returns (time the cycle's batch is in the
        maps, the cycle's duration), s."""
        cfg = self.config
        robot, agent, log = run.sim.robots[i], run.agents[i], run.logs[i]
        run.sim.place_at(now)
        base = self._locate(run, i, robot)
        believed = robot.sensor_pose_from_base(*base)
        agent.receive_all(run.bus.receive(i, now))
        t_select, sonar = now, None
        if not agent.done:
            t_select = now + cfg.acquisition_time_s
            sonar = robot.sonar(run.rng)
            if sonar.min() >= cfg.acquire_clearance_m:
                points = self._acquire(run, robot, believed)
                run.hosting = run.host.submit(run.team.integrate, points, believed.position,
                                              self._bodies(run.sim, cfg.agent.teammate_margin_m), also=[run.own[i]],
                                              robot=i, time_s=t_select)
                batch = agent.integrate_batch(points, believed)
                log.acquisitions += 1
                if len(batch.points):
                    run.bus.broadcast(i, encode(i, t_select, batch), t_select)
            agent.receive_all(run.bus.receive(i, t_select))
        was_done = agent.done
        trace = None if run.selections is None else SelectionTrace()
        sampled = len(log.viewpoints) % compare_every(len(run.agents)) == 0
        vp, announcement = agent.select_next(believed, trace, compare=sampled, time_s=t_select)
        if trace is not None:
            run.selections.append(trace.row(t_select, i))
        if vp is not None and sampled:
            run.coordination[0] += 1
            run.coordination[1] += agent.coordination is not None and agent.coordination.changed
        if announcement is not None:
            run.bus.broadcast(i, encode(i, t_select, announcement), t_select)
        if vp is None:
            if not was_done:
                log.done_at_s = t_select
            else:
                log.idle_s += cfg.acquisition_time_s
            return t_select, t_select - now + (cfg.acquisition_time_s if was_done else 0.0)
        log.done_at_s = None
        log.planning_ms.append(vp.terms.get("planning_ms", math.nan))
        waypoints = vp.path.waypoints[1:]
        if sonar is not None and sonar.min() < cfg.acquire_clearance_m:
            # too close to acquire: back away from the nearest echo before heading on
            away = base[2] + math.pi + 2 * math.pi * int(np.argmin(sonar)) / len(sonar)
            waypoints = [(base[0] + cfg.acquire_clearance_m * math.cos(away),
                          base[1] + cfg.acquire_clearance_m * math.sin(away))]
        start = robot.trajectory.end_pose
        move = robot.follow(waypoints, vp.yaw, t_select)
        run.odometry[i] = (base, start, move.final_pose)
        self._note_stop(run, i, move, t_select)
        log.distance_m += move.distance_m
        log.viewpoints.append((t_select, vp.position.copy(), vp.gaze.copy()))
        if not move.reached and move.distance_m < MIN_MOTION_M:
            log.idle_s += t_select - now + move.time_s
        return t_select, t_select - now + move.time_s

    @staticmethod
    def _note_stop(run: _Run, i: int, move, t_select: float) -> None:
        """What robot ``i``'s software learns from a drive its platform stopped: where the sonars met an
        obstacle, or that a teammate's body held it where it stood (it then asks to be let by)."""
        agent = run.agents[i]
        if move.blocked_at is not None:
            agent.note_obstacle(move.blocked_at, move.final_pose[:2])
        if move.reason == "robot" and move.distance_m < MIN_MOTION_M:
            request = agent.way_blocked()
            if request is not None:
                run.bus.broadcast(i, encode(i, t_select + move.time_s, request), t_select + move.time_s)

    def _account(self, run: _Run, t: float) -> str | None:
        """Entropy, fractions reached, snapshots and progress after a cycle; why to stop, if so."""
        cfg = self.config
        if run.hosting is not None:
            run.hosting.result()
            run.hosting = None
        run.free_seen.update(run.team.map, t)
        run.reachable.update(run.team.map, t)
        run.reachable_part.update(run.team.map, t)
        run.rows.append(self._entropy_row(t, run))
        frac = run.rows[-1][1] / run.team.initial_entropy
        for f in cfg.report_fractions:
            if f not in run.reached and frac <= f:
                run.reached[f] = t
        while run.levels and frac <= run.levels[0]:
            run.levels.pop(0)
            run.snapshots.append(self._snapshot(run, t))
        if self.progress:
            self.progress(t, frac)
        if self.observer is not None:
            self.observer.on_cycle(self._view(run, t))
        if frac <= cfg.stop_entropy_fraction:
            return "entropy_fraction"
        if cfg.stop_at_reachable_free and run.reachable.reached_at is not None:
            return "reachable_free_observed"
        return None

    @staticmethod
    def _view(run: _Run, t: float) -> MissionView:
        """The mission at ``t`` for an observer: every robot where it is then."""
        robots = []
        for robot, log, agent in zip(run.sim.robots, run.logs, run.agents):
            base = robot.trajectory.pose_at(t)
            robots.append(RobotView(base_pose=base, sensor_pose=robot.sensor_pose_from_base(*base),
                                    path=robot.trajectory.waypoints_until(t),
                                    viewpoint=log.viewpoints[-1] if log.viewpoints else None,
                                    r=agent.r, alpha=agent.alpha))
        return MissionView(time_s=t, team_map=run.team.map, entropy_row=tuple(run.rows[-1]), robots=robots,
                           reachable_free=run.reachable.voxels)

    def _fails(self, run: _Run, i: int, now: float) -> bool:
        """Whether robot ``i`` fails (a scheduled fault) before the batch of a cycle starting ``now``."""
        if i in run.fail_at and now + self.config.acquisition_time_s > run.fail_at[i]:
            run.logs[i].failed_at_s = run.fail_at[i]
            return True
        return False

    def _acquire(self, run: _Run, robot, believed) -> np.ndarray:
        """One batch V_k in the world frame as the robot believes it (through its localized pose)."""
        T_true = robot.T_world_optical()
        T_believed = robot.T_world_optical(believed)
        if self.config.sensor == "stereo":
            left, right = robot.capture()
            rig = robot.stereo_camera.rig
            return rig.points(rig.disparity(left, right), T_believed)
        pts = run.range_cameras[robot.id].scan(T_true, run.rng)
        correction = T_believed @ np.linalg.inv(T_true)
        return pts @ correction[:3, :3].T + correction[:3, 3]

    @staticmethod
    def _locate(run: _Run, i: int, robot) -> tuple[float, float, float]:
        """The localization server's fix; where the ceiling camera cannot see the robot,
        its last fix advanced by the platform's odometry of the last move."""
        try:
            return run.loc.locate(i)
        except LocalizationError:
            if i not in run.odometry:
                raise
            return dead_reckon(*run.odometry[i])

    def _range_camera(self, sim, robot) -> RangeCamera:
        """The ray-cast sensor: the stereo head's pixel grid, every ``raycast_stride``-th pixel, stereo-like noise."""
        fx = (CAMERA_WIDTH / 2) / math.tan(math.radians(CAMERA_HFOV_DEG) / 2)
        noise = RangeNoise.stereo_like(fx, robot.baseline_m, self.config.raycast_disparity_noise_px)
        return RangeCamera(sim.client, CAMERA_WIDTH, CAMERA_HEIGHT, CAMERA_HFOV_DEG,
                           max_range=self.config.agent.max_range_m, noise=noise, stride=self.config.raycast_stride)

    @staticmethod
    def _bodies(sim, margin_m: float):
        """Every robot's body where it stands, widened by the margin the agents filter teammates with."""
        return [(np.array(r.base_pose()[:2]), r.body_radius + margin_m, r.height + margin_m) for r in sim.robots]

    def _new_map(self) -> VoxelMap:
        cfg = self.config
        return VoxelMap(cfg.voxel_size_m, cfg.bins, self.spec.bounds, cfg.sensor_model)

    @staticmethod
    def _entropy_row(t, run: _Run):
        return (t, run.team.map.entropy(), *[a.map.entropy() for a in run.agents])

    def _snapshot(self, run: _Run, t: float) -> Snapshot:
        k = 0
        robots = run.sim.robots
        pose = robots[k].sensor_pose_from_base(*robots[k].trajectory.pose_at(t))
        paths = [r.trajectory.waypoints_until(t) + [(t, *r.trajectory.pose_at(t)[:2])]
                 for r in robots]
        return Snapshot(t, run.team.map.entropy(), run.team.map.copy(), paths,
                        [list(l.viewpoints) for l in run.logs], k, gradient_field(run.agents[k].map, pose))

    def _summary(self, run: _Run, end_time: float, wall: float) -> dict:
        cfg = self.config
        stats = run.bus.stats()
        messages = {}
        for i in range(cfg.robots):
            per = stats.get(i, {})
            messages[str(i)] = {kind: per.get(kind, {"count": 0, "bytes": 0}) for kind in KIND_NAMES.values()}
        logs = run.logs
        return ordered({
            "robots": cfg.robots,
            "strategy": cfg.strategy,
            "sensor": cfg.sensor,
            "seed": cfg.seed,
            "world": self.spec.name,
            "voxel_size_m": cfg.voxel_size_m,
            "bins": cfg.bins,
            "initial_entropy_bits": run.team.initial_entropy,
            "final_entropy_bits": run.team.map.entropy(),
            "final_entropy_fraction": run.team.entropy_fraction(),
            "mission_time_s": end_time,
            "time_to_entropy_fraction_s": {f"{f:g}": run.reached.get(f) for f in cfg.report_fractions},
            "viewpoints": {str(i): len(l.viewpoints) for i, l in enumerate(logs)},
            "acquisitions": {str(i): l.acquisitions for i, l in enumerate(logs)},
            "distance_m": {str(i): l.distance_m for i, l in enumerate(logs)},
            "idle_s": {str(i): l.idle_s for i, l in enumerate(logs)},
            "done_at_s": {str(i): l.done_at_s for i, l in enumerate(logs) if l.done_at_s is not None},
            "path_planning_ms": {str(i): _median(l.planning_ms) for i, l in enumerate(logs)},
            "robot_final_entropy_bits": {str(i): a.map.entropy() for i, a in enumerate(run.agents)},
            "failed_at_s": {str(i): l.failed_at_s for i, l in enumerate(logs) if l.failed_at_s is not None},
            "messages": messages,
            "messages_dropped": run.bus.dropped,
            "message_rate": message_rate(messages, end_time),
            "radio": radio_summary(cfg.channel.preset, run.bus.link_stats(), cfg.robots, end_time),
            "accuracy": run.scorer.score(run.team.map),
            f"time_to_{cfg.free_volume_fraction:g}_free_observed_s": run.free_seen.reached_at,
            "reachable_free_share": run.reachable.share(run.team.map),
            f"time_to_{cfg.free_volume_fraction:g}_reachable_free_observed_s": run.reachable_part.reached_at,
            f"time_to_{REACHABLE_FRACTION:g}_reachable_free_observed_s": run.reachable.reached_at,
            **team_metrics([len(o.map) for o in run.own], len(run.team.map)),
            "coordination_changed_share": run.coordination[1] / run.coordination[0] if run.coordination[0] else None,
            "redundant_entropy_bits": run.team.redundancy.bits,
            "stop_reason": self.master.stop_reason,
            "resumed_from_s": self.resumed_from_s,
            "wall_time_s": wall,
            "versions": package_versions(),
            "numpy_kernels": numpy_kernels(),
        }, cfg.free_volume_fraction, REACHABLE_FRACTION)


def _all_done(run: _Run, now: float) -> bool:
    """Every robot still running is done and standing still: nothing will change any more."""
    alive = [j for j in range(len(run.agents)) if run.logs[j].failed_at_s is None]
    return all(run.agents[j].done and run.sim.robots[j].trajectory.end_time <= now for j in alive)


def _median(values) -> float | None:
    values = [v for v in values if np.isfinite(v)]
    return float(np.median(values)) if values else None
