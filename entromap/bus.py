"""The communication module (paper Fig. 1): a message bus and a simulated wireless channel.

A :class:`Bus` broadcasts a robot's bytes to its teammates and hands each
robot what has arrived by a given (simulated) time. :class:`SimulatedWireless`
models one shared radio channel: each broadcast occupies the channel for its
size over the bandwidth, arrives after a latency, and is lost per recipient
with a given probability.
"""
from __future__ import annotations

import abc
import heapq
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from entromap.messages import Message, decode, kind_of
from entromap.validate import non_negative, number, positive


@dataclass(frozen=True)
class ChannelParams:
    """The wireless channel."""

    latency_s: float = 0.02
    """Propagation and stack delay of every message, s."""
    loss_rate: float = 0.0
    """Probability that a recipient does not get a broadcast, in [0, 1)."""
    bandwidth_bps: float = 2e6
    """Shared channel rate in bits per second (an 802.11b link in practice)."""

    def __post_init__(self):
        non_negative("ChannelParams.latency_s", self.latency_s)
        number("ChannelParams.loss_rate", self.loss_rate, 0, 1, hi_open=True)
        positive("ChannelParams.bandwidth_bps", self.bandwidth_bps)


class Bus(abc.ABC):
    """Interface of the team's message bus; counts what each robot sends, per kind."""

    def __init__(self, members):
        self.members = list(members)
        self.sent = defaultdict(lambda: defaultdict(lambda: {"count": 0, "bytes": 0}))

    def broadcast(self, sender: int, data: bytes, now: float) -> None:
        stats = self.sent[sender][kind_of(data)]
        stats["count"] += 1
        stats["bytes"] += len(data)
        self._transmit(sender, data, now)

    @abc.abstractmethod
    def receive(self, robot: int, now: float) -> list[Message]:
        """Messages that have reached ``robot`` by time ``now``, oldest first."""

    @abc.abstractmethod
    def _transmit(self, sender: int, data: bytes, now: float) -> None:
        """Carry one broadcast towards the other members."""

    def stats(self) -> dict:
        """{robot: {kind: {count, bytes}}} of what each robot sent."""
        return {r: {k: dict(v) for k, v in kinds.items()} for r, kinds in self.sent.items()}


class SimulatedWireless(Bus):
    """An in-process shared radio channel with latency, loss and bandwidth."""

    def __init__(self, members, params: ChannelParams, rng: np.random.Generator):
        super().__init__(members)
        self.params = params
        self.rng = rng
        self._channel_free_at = 0.0
        self._queue = []             # (arrival time, sequence, recipient, bytes)
        self._seq = 0
        self.dropped = 0

    def _transmit(self, sender, data, now):
        start = max(now, self._channel_free_at)
        self._channel_free_at = start + 8 * len(data) / self.params.bandwidth_bps
        arrival = self._channel_free_at + self.params.latency_s
        for robot in self.members:
            if robot == sender:
                continue
            if self.rng.random() < self.params.loss_rate:
                self.dropped += 1
                continue
            heapq.heappush(self._queue, (arrival, self._seq, robot, data))
            self._seq += 1

    def receive(self, robot, now):
        ready, keep = [], []
        while self._queue and self._queue[0][0] <= now:
            item = heapq.heappop(self._queue)
            (ready if item[2] == robot else keep).append(item)
        for item in keep:
            heapq.heappush(self._queue, item)
        return [decode(item[3]) for item in ready]


def message_rate(sent: dict, duration_s: float) -> dict:
    """Bytes and messages each robot sent per minute of ``duration_s``, on average over the robots.

    ``sent`` is ``{robot: {kind: {"count", "bytes"}}}`` (a mission summary's ``messages``, every robot of
    the team listed). Returns ``bytes_per_robot_per_min`` and ``messages_per_robot_per_min`` over all
    kinds, and the same per kind; None where ``duration_s`` or the team is empty.
    """
    per_kind: dict[str, dict[str, int]] = {}
    for kinds in sent.values():
        for kind, stats in kinds.items():
            total = per_kind.setdefault(kind, {"count": 0, "bytes": 0})
            total["count"] += stats["count"]
            total["bytes"] += stats["bytes"]
    scale = 60.0 / (len(sent) * duration_s) if sent and duration_s > 0 else None

    def rate(count: int, size: int) -> dict:
        return {"bytes_per_robot_per_min": None if scale is None else size * scale,
                "messages_per_robot_per_min": None if scale is None else count * scale}
    return {**rate(sum(k["count"] for k in per_kind.values()), sum(k["bytes"] for k in per_kind.values())),
            **{kind: rate(k["count"], k["bytes"]) for kind, k in sorted(per_kind.items())}}
