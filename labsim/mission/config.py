"""The whole configuration of a mission: one dataclass tree, loaded from TOML and dumped back."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from entromap.agent import AgentParams
from entromap.bus import ChannelParams
from entromap.config import from_dict, to_dict
from entromap.explore import ExploreParams
from entromap.explore.selection import STRATEGIES
from entromap.sensor_model import SensorModel
from labsim.robot import RobotParams

SENSORS = ("stereo", "raycast")
LOCALIZATION_MODES = ("truth", "ceiling")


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
        if self.mode not in LOCALIZATION_MODES:
            raise ValueError(f"localization mode must be one of {', '.join(LOCALIZATION_MODES)}, got {self.mode!r}")
        if self.noise_xy_m < 0 or self.noise_yaw_rad < 0:
            raise ValueError("localization noise must be >= 0")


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


@dataclass(frozen=True)
class MissionConfig:
    """Everything a mission depends on; the same config and seed give the same mission."""

    world: str = "lab"
    """World name (under assets/worlds) or path to a world TOML file."""
    robots: int = 2
    strategy: str = "coordinated"
    sensor: str = "stereo"
    """``stereo``: rendered images matched by entromap.stereo; ``raycast``: ray-cast range camera."""
    seed: int = 0
    max_time_s: float = 3600.0
    """Simulated time limit, s."""
    voxel_size_m: float = 0.1
    bins: int = 128
    stop_entropy_fraction: float = 0.6
    """Stop when the team map's entropy falls to this fraction of its initial value."""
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
    """Start positions are drawn within this distance of the world's start poses (per seed)."""
    acquire_clearance_m: float = 0.1
    """No acquisition when a sonar reads closer than this (the paper's distance threshold), m.
    Below the platform's 0.15 m stopping distance, so it refuses only when something came closer."""
    free_volume_fraction: float = 0.9
    """The summary reports when the team map first observed this share of the free volume."""
    snapshots: int = 4
    """Instants shown in mission.png."""
    robot: RobotParams = field(default_factory=RobotParams)
    explore: ExploreParams = field(default_factory=ExploreParams)
    agent: AgentParams = field(default_factory=AgentParams)
    channel: ChannelParams = field(default_factory=ChannelParams)
    localization: LocalizationConfig = field(default_factory=LocalizationConfig)
    sensor_model: SensorModel = field(default_factory=SensorModel)
    faults: tuple[Fault, ...] = ()

    def __post_init__(self):
        if self.robots < 1:
            raise ValueError(f"robots must be >= 1, got {self.robots}")
        if self.strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {self.strategy!r} (known: {', '.join(sorted(STRATEGIES))})")
        if self.sensor not in SENSORS:
            raise ValueError(f"sensor must be one of {', '.join(SENSORS)}, got {self.sensor!r}")
        if self.seed < 0:
            raise ValueError(f"seed must be >= 0, got {self.seed}")
        for name in ("max_time_s", "voxel_size_m", "acquisition_time_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not 0 < self.stop_entropy_fraction < 1:
            raise ValueError(f"stop_entropy_fraction must be in (0, 1), got {self.stop_entropy_fraction}")
        if any(not 0 < f < 1 for f in self.report_fractions):
            raise ValueError(f"report_fractions must lie in (0, 1), got {list(self.report_fractions)}")
        if self.raycast_stride < 1 or self.raycast_disparity_noise_px < 0:
            raise ValueError("raycast_stride must be >= 1 and raycast_disparity_noise_px >= 0")
        if self.start_jitter_m < 0 or self.acquire_clearance_m < 0 or self.snapshots < 1:
            raise ValueError("start_jitter_m and acquire_clearance_m must be >= 0, snapshots >= 1")
        for fault in self.faults:
            if not 0 <= fault.robot < self.robots:
                raise ValueError(f"fault names robot {fault.robot}, but the team has robots 0..{self.robots - 1}")

    def with_options(self, **options) -> "MissionConfig":
        """A copy with the given top-level fields replaced (None values are ignored)."""
        return replace(self, **{k: v for k, v in options.items() if v is not None})

    def to_dict(self) -> dict:
        return to_dict(self)


def load_config(path) -> MissionConfig:
    """Read a mission TOML file; every problem raises ValueError naming the file and the key."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"config file {path} does not exist") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"config file {path} is not valid TOML: {exc}") from None
    return from_dict(MissionConfig, raw, str(path))


def config_from_dict(raw: dict, where: str = "config") -> MissionConfig:
    """Build a MissionConfig from a parsed table (as written to config.toml)."""
    return from_dict(MissionConfig, raw, where)
