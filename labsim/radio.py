"""The robots' radio in the simulated world: which messages get through, from range and walls.

A message from one robot reaches a teammate when the power received, the
transmit power less the path loss between their antennas, reaches the
receiver's threshold. The path loss is the log-distance model with a loss per
wall crossed (the multi-wall model of COST 231 [1]_, the wall-attenuation form
of Seidel and Rappaport [2]_):

    L(d, k) = L(d0) + 10·n·log10(d / d0) + k·L_w,   d0 = 1 m,

(:func:`path_loss_db`), with the walls k counted by PyBullet ray tests against
the world (:class:`WallCounter`): every static object the line between the two
antennas passes through counts once (a wall, or a cabinet in the way), the
robots' bodies do not. The robot software learns only whether a message got
through (:class:`entromap.bus.SimulatedWireless` asks :meth:`Radio.link`).

Presets (``[channel] preset``):

``ideal``
    No range model: every link is always up (the channel of latency, loss and
    bandwidth alone).
``indoor``
    An 802.11b link at 2.4 GHz through office walls, the COST 231 multi-wall
    model [1]_: transmit power 15 dBm (a typical 802.11b card), L(1 m) =
    40.0 dB (free space at 2.4 GHz, 20·log10(4π·d0·f / c)), exponent n = 2
    (the multi-wall model's free-space distance term: the walls carry the
    rest), L_w = 6.9 dB a wall (COST 231's heavy internal wall), and a
    threshold of −80 dBm, the 802.11 DSSS receiver's minimum sensitivity at
    2 Mb/s [3]_ (the channel's default bandwidth). 95 dB of budget: some 560 m
    in the open, about 20 m through four walls.

References
----------
.. [1] COST Action 231, "Digital mobile radio towards future generation systems", final report,
   E. Damosso (ed.), European Commission, 1999, §4.7 (the multi-wall model; L_w1 = 3.4 dB for
   light, L_w2 = 6.9 dB for heavy internal walls).
.. [2] S. Y. Seidel and T. S. Rappaport, "914 MHz path loss prediction models for indoor wireless
   communications in multifloored buildings", IEEE Trans. Antennas Propag. 40(2), 1992,
   pp. 207-217 (log-distance path loss with attenuation factors for what the path crosses).
.. [3] IEEE Std 802.11-1997, §15.4.8.2 (DSSS receiver minimum input level sensitivity, −80 dBm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np
import pybullet as p

from entromap.bus import LINK_STATES, ChannelParams
from entromap.validate import is_real, number, one_of

REFERENCE_DISTANCE_M = 1.0
"""d0 of the log-distance model; nearer antennas lose what they lose at d0."""
MAX_WALLS = 64
"""A line crossing more static objects than this is cut anyway (a ray test per object crossed)."""
_STEP_M = 1e-3
"""How far past an object's face the next ray test of a line starts (a ray starting inside an object
does not hit it)."""


@dataclass(frozen=True)
class PathLoss:
    """The log-distance model with per-wall loss, and the link budget (see the module docstring)."""

    tx_power_dbm: float
    """Transmit power P_t, dBm."""
    reference_loss_db: float
    """L(d0), the path loss at d0 = 1 m, dB."""
    exponent: float
    """Path-loss exponent n."""
    wall_loss_db: float
    """L_w, the loss of one wall crossed, dB."""
    threshold_dbm: float
    """The receiver's sensitivity: a message arrives when at least this much power does, dBm."""

    def __post_init__(self):
        for f in fields(self):
            number(f"channel.{f.name}", getattr(self, f.name))
        number("channel.exponent", self.exponent, 0, lo_open=True)
        number("channel.wall_loss_db", self.wall_loss_db, 0)

    def loss_db(self, distance_m, walls) -> np.ndarray:
        """L(d, k) of :func:`path_loss_db` with this model's parameters."""
        return path_loss_db(distance_m, walls, self.reference_loss_db, self.exponent, self.wall_loss_db)

    def received_dbm(self, distance_m, walls) -> np.ndarray:
        """P_r = P_t − L(d, k), dBm."""
        return self.tx_power_dbm - self.loss_db(distance_m, walls)

    def in_range(self, distance_m, walls) -> np.ndarray:
        """Whether P_r reaches the threshold, per link."""
        return self.received_dbm(distance_m, walls) >= self.threshold_dbm


def path_loss_db(distance_m, walls, reference_loss_db: float, exponent: float, wall_loss_db: float) -> np.ndarray:
    """L(d, k) = L(d0) + 10·n·log10(d / d0) + k·L_w, dB: log-distance path loss with k walls crossed
    ([1]_, [2]_ of the module; d0 = :data:`REFERENCE_DISTANCE_M`, nearer is d0)."""
    d = np.maximum(np.asarray(distance_m, dtype=np.float64), REFERENCE_DISTANCE_M)
    return reference_loss_db + 10.0 * exponent * np.log10(d / REFERENCE_DISTANCE_M) + np.asarray(walls) * wall_loss_db


PRESETS: dict[str, PathLoss | None] = {
    "ideal": None,
    "indoor": PathLoss(tx_power_dbm=15.0, reference_loss_db=40.0, exponent=2.0, wall_loss_db=6.9,
                       threshold_dbm=-80.0),
}
"""The named radios of ``[channel] preset`` (see the module docstring); None: no range model."""


@dataclass(frozen=True)
class ChannelConfig(ChannelParams):
    """The ``[channel]`` table: the bus's channel (latency, loss, bandwidth, store and forward) and the
    radio's range model, a :data:`PRESETS` entry whose parameters may each be given instead."""

    preset: str = "ideal"
    tx_power_dbm: float | None = None
    """Instead of the preset's P_t, dBm."""
    reference_loss_db: float | None = None
    """Instead of the preset's L(1 m), dB."""
    exponent: float | None = None
    """Instead of the preset's path-loss exponent n."""
    wall_loss_db: float | None = None
    """Instead of the preset's loss per wall, dB."""
    threshold_dbm: float | None = None
    """Instead of the preset's receiver threshold, dBm."""

    def __post_init__(self):
        super().__post_init__()
        one_of("channel.preset", self.preset, tuple(PRESETS))
        given = [name for name in _MODEL_FIELDS if getattr(self, name) is not None]
        if given and PRESETS[self.preset] is None:
            raise ValueError(f"channel.{given[0]} needs a range model, but preset {self.preset!r} has none "
                             f"(choose one of {', '.join(k for k, v in PRESETS.items() if v is not None)})")
        for name in given:
            if not is_real(getattr(self, name)):
                raise ValueError(f"channel.{name} must be a finite number, got {getattr(self, name)!r}")
        self.path_loss()            # the combination must make a valid model

    def path_loss(self) -> PathLoss | None:
        """The range model: the preset's, with the parameters given here; None for ``ideal``."""
        model = PRESETS[self.preset]
        if model is None:
            return None
        given = {name: getattr(self, name) for name in _MODEL_FIELDS}
        return replace(model, **{name: value for name, value in given.items() if value is not None})


_MODEL_FIELDS = tuple(f.name for f in fields(PathLoss))


def channel_config(channel: ChannelParams) -> ChannelConfig:
    """``channel`` as a :class:`ChannelConfig` (a plain ChannelParams gets the ``ideal`` radio)."""
    if isinstance(channel, ChannelConfig):
        return channel
    return ChannelConfig(**{f.name: getattr(channel, f.name) for f in fields(ChannelParams)})


class WallCounter:
    """How many static objects the straight lines between pairs of points pass through.

    Each line is ray-tested in PyBullet (one ``rayTestBatch`` for every line still going), restarted
    just past each face it hits; an object counts where the line enters it, and a hit on a body of
    ``ignore`` (the robots) is passed without counting.
    """

    def __init__(self, client: int, ignore=()):
        self.client = client
        self.ignore = frozenset(int(b) for b in ignore)

    def count(self, a, b) -> np.ndarray:
        """Objects crossed from each ``a[i]`` to ``b[i]`` ((N, 3) m), (N,) ints."""
        a = np.array(a, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        walls = np.zeros(len(a), dtype=np.int64)
        length = np.linalg.norm(b - a, axis=1)
        unit = (b - a) / np.where(length > 0, length, 1.0)[:, None]
        going = np.flatnonzero(length > _STEP_M)
        for _ in range(MAX_WALLS):
            if len(going) == 0:
                break
            hits = p.rayTestBatch(a[going].tolist(), b[going].tolist(), physicsClientId=self.client)
            still = []
            for i, hit in zip(going, hits):
                if hit[0] < 0:
                    continue
                at = np.asarray(hit[3])
                # a face entered, not one left nor the one just passed (a mesh's hull reports it again)
                entered = np.dot(hit[4], unit[i]) < 0 and np.linalg.norm(at - a[i]) > 2 * _STEP_M
                walls[i] += entered and hit[0] not in self.ignore
                a[i] = at + _STEP_M * unit[i]
                if np.dot(b[i] - a[i], unit[i]) > 0:
                    still.append(i)
            going = np.array(still, dtype=np.int64)
        walls[going] = MAX_WALLS
        return walls


class Radio:
    """Which teammates a robot's message reaches (:data:`entromap.bus.Link`): the path-loss model of
    the distance and walls between their antennas, on top of each body, where the robots' trajectories
    have them at the time of sending.

    Walls are counted once per pair of cells the two robots stand in (an x-y grid of side radius·√2,
    so a cell's centre, from which its lines start, always lies under the body of a robot in it, never
    in a wall); distances are the robots' own.
    """

    def __init__(self, sim, model: PathLoss):
        self.sim, self.model = sim, model
        robot = sim.robots[0]
        self.antenna_z = robot.height
        self.cell_m = robot.body_radius * math.sqrt(2.0)
        self.walls = WallCounter(sim.client, ignore=[r.body_id for r in sim.robots])
        self._cache: dict[tuple, int] = {}

    def link(self, sender: int, recipients, time_s: float) -> list[bool]:
        here = self._where(sender, time_s)
        there = np.array([self._where(r, time_s) for r in recipients]).reshape(-1, 2)
        cells = [self._cell(here), *map(self._cell, there)]
        pairs = [tuple(sorted((cells[0], c))) for c in cells[1:]]
        todo = sorted({pair for pair in pairs if pair not in self._cache})
        if todo:
            ends = np.array([[(np.array(c) + 0.5) * self.cell_m for c in pair] for pair in todo])
            z = np.full((len(todo), 1), self.antenna_z)
            counted = self.walls.count(np.hstack([ends[:, 0], z]), np.hstack([ends[:, 1], z]))
            self._cache.update(zip(todo, counted.tolist()))
        distance = np.linalg.norm(there - here, axis=1)
        return self.model.in_range(distance, [self._cache[pair] for pair in pairs]).tolist()

    def _where(self, robot: int, time_s: float) -> np.ndarray:
        return np.array(self.sim.robots[robot].trajectory.pose_at(time_s)[:2])

    def _cell(self, xy) -> tuple[int, int]:
        return int(math.floor(xy[0] / self.cell_m)), int(math.floor(xy[1] / self.cell_m))


def radio_summary(preset: str, stats: dict, robots: int, duration_s: float) -> dict:
    """summary.json's ``radio``: the preset, the bus's :meth:`~entromap.bus.SimulatedWireless.link_stats`
    and, per link state (:data:`~entromap.bus.LINK_STATES`), bytes per robot per simulated minute
    (a broadcast to k teammates counts on each of its k links; None for an empty duration)."""
    scale = 60.0 / (robots * duration_s) if robots and duration_s > 0 else None
    rates = {state: None if scale is None else scale * sum(link[state]["bytes"] for link in stats["links"].values())
             for state in LINK_STATES}
    return {"preset": preset, "delivery_ratio": stats["delivery_ratio"], "bytes_per_robot_per_min": rates,
            **{k: v for k, v in stats.items() if k != "delivery_ratio"}}
