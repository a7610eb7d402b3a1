"""The whole configuration of a mission: one dataclass tree, loaded from TOML and dumped back."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from entromap.agent import AgentParams
from entromap.config import from_dict, to_dict
from entromap.explore import ExploreParams
from entromap.explore.selection import DEFAULT_STRATEGY, STRATEGIES
from entromap.io.files import read_text
from entromap.map import MAX_BINS
from entromap.sensor_model import SensorModel
from entromap.validate import did_you_mean, flag, integer, non_negative, number, one_of, positive, shorten
from labsim.deployment import DEFAULT_DEPLOY, DEPLOY_MODES
from labsim.localization import MODES as LOCALIZATION_MODES
from labsim.radio import ChannelConfig, channel_config
from labsim.robot import RobotParams
from labsim.mission import defaults
from labsim.sensors import DEFAULT_SENSOR, SENSORS
MAX_SNAPSHOTS = 12
"""Most instants mission.png shows (each one is a panel with its own gradient field)."""


@dataclass(frozen=True)
class LocalizationConfig:
    """The host's localization server."""

    mode: str = "truth"
    """``truth``: simulator poses with Gaussian noise; ``ceiling``: a top-down camera finds the markers."""
    noise_xy_m: float = 0.01
    """Standard deviation of the position noise (truth mode), m."""
    noise_yaw_rad: float = 0.01
    """Standard deviation of the heading noise (truth mode), rad."""

    def __post_init__(self):
        one_of("localization.mode", self.mode, LOCALIZATION_MODES)
        non_negative("localization.noise_xy_m", self.noise_xy_m)
        non_negative("localization.noise_yaw_rad", self.noise_yaw_rad)


@dataclass(frozen=True)
class DeployConfig:
    """Where the team starts and how it sets off.

    With ``entrance`` the robots leave one after another on a fixed schedule rather than each waiting
    for the one ahead to move away: the schedule does not depend on what a strategy chose, so a
    coordinated strategy and its uncoordinated twin leave the door at the same instants (a comparison
    paired by seed stays paired), and no robot waits forever behind one that never moves. The platform
    still stops any drive short of a teammate still standing in the way.
    """

    mode: str = DEFAULT_DEPLOY
    """``starts``: robot i at the world's start pose i, every robot setting off at once; ``entrance``: the
    team in a cluster at the world's entrance (:mod:`labsim.entrance`), leaving one after another."""
    gap_m: float = 0.15
    """Entrance: free space between the bodies of neighbouring robots, m. The platform's stopping distance
    (``robot.sonar_stop_m``): as close as a drive leaves two robots, and clear of the sonar reading below
    which a robot would not acquire (``acquire_clearance_m``)."""
    interval_s: float = 6.0
    """Entrance: robot k (in the order of departure, the one farthest from the door first) begins its first
    cycle k times this after the mission starts, s. Each robot acquires before it drives, so the one ahead
    has had this long to turn (at most pi at 0.8 rad/s: 3.9 s) and drive one spacing (0.56 m at 0.3 m/s:
    1.9 s) out of its way."""

    def __post_init__(self):
        one_of("deploy.mode", self.mode, DEPLOY_MODES)
        non_negative("deploy.gap_m", self.gap_m)
        non_negative("deploy.interval_s", self.interval_s)

    def start_time_s(self, robot: int) -> float:
        """When robot ``robot`` begins its first cycle, s."""
        return robot * self.interval_s if self.mode == "entrance" else 0.0


@dataclass(frozen=True)
class Fault:
    """A fault injected into one robot."""

    robot: int
    fail_at_s: float | None = None
    """The robot stops for good at this simulated time (its body stays where it is)."""
    noise_xy_m: float | None = None
    """This robot's localization position noise instead of the server's, m."""
    noise_yaw_rad: float | None = None
    """This robot's localization heading noise, rad."""

    def __post_init__(self):
        integer("faults.robot", self.robot, 0)
        for name in ("fail_at_s", "noise_xy_m", "noise_yaw_rad"):
            if getattr(self, name) is not None:
                non_negative(f"faults (robot {self.robot}).{name}", getattr(self, name))




@dataclass(frozen=True)
class MissionConfig:
    """Everything a mission depends on; the same config and seed give the same mission."""

    world: str = defaults.WORLD
    """World name (under assets/worlds) or path to a world TOML file."""
    robots: int = defaults.ROBOTS
    strategy: str = DEFAULT_STRATEGY
    sensor: str = DEFAULT_SENSOR
    """``stereo``: rendered images matched by entromap.stereo; ``raycast``: ray-cast range camera."""
    seed: int = defaults.SEED
    max_time_s: float = defaults.MAX_TIME_S
    """Simulated time limit, s."""
    voxel_size_m: float = 0.1
    bins: int = 128
    stop_entropy_fraction: float = defaults.STOP_ENTROPY_FRACTION
    """Stop when the team map's entropy falls to this fraction of its initial value (the paper's map
    was at 0.49 after 1 149 s)."""
    stop_at_reachable_free: bool = False
    """Also stop once the team map observed 99 % of the free volume the robots can reach or see
    (``summary.json``'s ``reachable_free_share``; from the ground truth, so an experiment's stop, as
    ``benchmarks/bench_navigation.py`` uses it: the robots know nothing of it)."""
    stop_when_done: bool = True
    """Stop when every robot still running is done and standing still (nothing will change any more);
    False runs to the time limit regardless, as a soak test does."""
    report_fractions: tuple[float, ...] = (0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3)
    """Entropy fractions whose first time is reported in the summary."""
    raycast_stride: int = 4
    """The ray-cast sensor casts through every n-th pixel of the 160x120 grid on both axes; 4 keeps
    rays 3 cm apart at 1 m, finer than a 0.1 m voxel, and makes a scan 16 times cheaper."""
    raycast_disparity_noise_px: float = 0.25
    """Disparity error (std, px) of the ray-cast sensor's stereo-like depth noise."""
    acquisition_time_s: float = 3.0
    """Simulated time to acquire, process and share one batch, s."""
    start_jitter_m: float = 0.1
    """Start positions are drawn within this distance of the world's start poses (per seed); deployed from
    the entrance, the cluster forms around a point drawn within this distance of it."""
    acquire_clearance_m: float = 0.1
    """No acquisition when a sonar reads closer than this (the paper's distance threshold), m.
    Below the platform's 0.15 m stopping distance, so it refuses only when something came closer."""
    free_volume_fraction: float = 0.9
    """The summary reports when the team map first observed this share of the free volume."""
    snapshots: int = 4
    """Instants shown in mission.png."""
    checkpoint_interval_s: float = 300.0
    """A mission given an output folder writes checkpoint.npz there every this many simulated seconds
    (``entromap mission --resume DIR`` continues from it); 0 writes none."""
    robot: RobotParams = field(default_factory=RobotParams)
    explore: ExploreParams = field(default_factory=ExploreParams)
    agent: AgentParams = field(default_factory=AgentParams)
    channel: ChannelConfig = field(default_factory=ChannelConfig)
    """The bus's channel and the radio's range model (:mod:`labsim.radio`); a plain
    :class:`entromap.bus.ChannelParams` gets the ``ideal`` radio."""
    localization: LocalizationConfig = field(default_factory=LocalizationConfig)
    deploy: DeployConfig = field(default_factory=DeployConfig)
    sensor_model: SensorModel = field(default_factory=SensorModel)
    faults: tuple[Fault, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "channel", channel_config(self.channel))
        integer("robots", self.robots, 1)
        if self.strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {self.strategy!r}{did_you_mean(self.strategy, STRATEGIES)} "
                             f"(known: {', '.join(sorted(STRATEGIES))})")
        one_of("sensor", self.sensor, SENSORS)
        integer("seed", self.seed, 0)
        for name in ("max_time_s", "voxel_size_m", "acquisition_time_s"):
            positive(name, getattr(self, name))
        integer("bins", self.bins, 2, MAX_BINS)
        number("stop_entropy_fraction", self.stop_entropy_fraction, 0, 1, lo_open=True, hi_open=True)
        for name in ("stop_at_reachable_free", "stop_when_done"):
            flag(name, getattr(self, name))
        for f in self.report_fractions:
            number("report_fractions[]", f, 0, 1, lo_open=True, hi_open=True)
        integer("raycast_stride", self.raycast_stride, 1)
        non_negative("raycast_disparity_noise_px", self.raycast_disparity_noise_px)
        non_negative("start_jitter_m", self.start_jitter_m)
        non_negative("acquire_clearance_m", self.acquire_clearance_m)
        number("free_volume_fraction", self.free_volume_fraction, 0, 1, lo_open=True)
        integer("snapshots", self.snapshots, 1, MAX_SNAPSHOTS)
        non_negative("checkpoint_interval_s", self.checkpoint_interval_s)
        seen = set()
        for fault in self.faults:
            if not fault.robot < self.robots:
                raise ValueError(f"fault names robot {fault.robot}, but the team has robots 0..{self.robots - 1}")
            if fault.robot in seen:
                raise ValueError(f"two faults name robot {fault.robot}: give one [[faults]] entry per robot")
            seen.add(fault.robot)

    def with_options(self, **options) -> "MissionConfig":
        """A copy with the given top-level fields replaced (None values are ignored)."""
        return replace(self, **{k: v for k, v in options.items() if v is not None})

    def with_deploy(self, mode: str | None) -> "MissionConfig":
        """A copy deployed in ``mode`` (``DEPLOY_MODES``; None keeps the config's)."""
        return self if mode is None else replace(self, deploy=replace(self.deploy, mode=mode))

    def to_dict(self) -> dict:
        return to_dict(self)


def load_config(path) -> MissionConfig:
    """Read a mission TOML file; every problem raises ValueError naming the file and the key."""
    path = Path(path)
    try:
        raw = tomllib.loads(read_text(path, "config file"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {shorten(path)} is not valid TOML: {exc}") from None
    return from_dict(MissionConfig, raw, str(path))


def config_from_dict(raw: dict, where: str = "config") -> MissionConfig:
    """Build a MissionConfig from a parsed table (as written to config.toml)."""
    return from_dict(MissionConfig, raw, where)
