"""The communication module (paper Fig. 1): a message bus and a simulated wireless channel.

A :class:`Bus` broadcasts a robot's bytes to its teammates and hands each
robot what has arrived by a given (simulated) time. :class:`SimulatedWireless`
models one shared radio channel: each broadcast occupies the channel for its
size over the bandwidth, arrives after a latency, and is lost per recipient
with a given probability.

Links can be down. Whether one is up (sender → recipient, at the time of
sending) the bus asks a ``link`` function: the simulator's radio decides, the
robots only learn whether a message got through. A robot out of contact keeps
exploring on its own map; its messages for a teammate it cannot reach wait in
that link's buffer and are forwarded, oldest first, the next time it sends
with the link up (store and forward, as delay-tolerant networks do). The
buffer is bounded: past ``ChannelParams.buffer_messages`` the oldest message
is dropped, and a held viewpoint announcement or way request gives way to a
newer one of its kind (only the last a teammate sent matters to its planner).
"""
from __future__ import annotations

import abc
import heapq
from collections import defaultdict, deque
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from entromap.messages import Message, decode, kind_of
from entromap.validate import integer, non_negative, number, positive

LINK_STATES = ("in_range", "out_of_range", "forwarded")
"""What became of a message on one link: sent with the link up, held while it was down, sent on from
the buffer once it was up again."""
SUPERSEDED = ("viewpoint", "way")
"""Kinds of message of which a link's buffer holds only the newest."""
Link = Callable[[int, Sequence[int], float], Sequence[bool]]
"""``link(sender, recipients, time)``: for each recipient, whether a message sent at ``time`` reaches it."""


@dataclass(frozen=True)
class ChannelParams:
    """The wireless channel."""

    latency_s: float = 0.02
    """Propagation and stack delay of every message, s."""
    loss_rate: float = 0.0
    """Probability that a recipient does not get a broadcast, in [0, 1)."""
    bandwidth_bps: float = 2e6
    """Shared channel rate in bits per second (an 802.11b link in practice)."""
    buffer_messages: int = 100
    """Store and forward: most messages held per link (sender → recipient) while it is down, the oldest
    dropped first; at one batch a cycle of some 5 s, about eight minutes out of contact."""

    def __post_init__(self):
        non_negative("ChannelParams.latency_s", self.latency_s)
        number("ChannelParams.loss_rate", self.loss_rate, 0, 1, hi_open=True)
        positive("ChannelParams.bandwidth_bps", self.bandwidth_bps)
        integer("ChannelParams.buffer_messages", self.buffer_messages, 0)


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
    """An in-process shared radio channel with latency, loss, bandwidth and, given ``link``
    (:data:`Link`; None: every link always up), links that go down, with store and forward."""

    def __init__(self, members, params: ChannelParams, rng: np.random.Generator, link: Link | None = None):
        super().__init__(members)
        self.params = params
        self.rng = rng
        self.link = link
        self._channel_free_at = 0.0
        self._queue = []             # (arrival time, sequence, recipient, bytes)
        self._seq = 0
        self.dropped = 0
        """Messages lost on the air (``loss_rate``)."""
        self.held: dict[tuple[int, int], deque] = defaultdict(deque)
        """(sender, recipient) -> the bytes waiting for that link to come up, oldest first."""
        self.links = defaultdict(lambda: {s: {"count": 0, "bytes": 0} for s in LINK_STATES})
        """(sender, recipient) -> {link state: {count, bytes}}: what each link carried or held."""
        self.delivered = defaultdict(int)
        """(sender, recipient) -> messages that reached the recipient's queue (directly or forwarded)."""
        self.overflow = 0
        """Held messages dropped because their link's buffer was full."""
        self.superseded = 0
        """Held viewpoint announcements and way requests replaced by a newer one on the same link."""

    def state_dict(self) -> dict:
        """The channel's state between two sends (:meth:`load_state_dict`): counters and the messages
        under way (``queue``: [arrival, sequence, recipient, bytes]) or held (``held``: [sender,
        recipient, [bytes, ...]]), the messages as ``bytes``."""
        return {"sent": self.stats(), "dropped": self.dropped, "channel_free_at": self._channel_free_at,
                "seq": self._seq, "queue": [list(item) for item in sorted(self._queue)],
                "held": [[s, r, list(m)] for (s, r), m in sorted(self.held.items()) if m],
                "links": [[s, r, states, self.delivered[s, r]] for (s, r), states in sorted(self.links.items())],
                "overflow": self.overflow, "superseded": self.superseded}

    def load_state_dict(self, s: dict) -> None:
        """Take back a :meth:`state_dict`."""
        for sender, kinds in s["sent"].items():
            for kind, stats in kinds.items():
                self.sent[int(sender)][kind] = {"count": int(stats["count"]), "bytes": int(stats["bytes"])}
        self.dropped, self._channel_free_at, self._seq = int(s["dropped"]), float(s["channel_free_at"]), int(s["seq"])
        self._queue = [(float(a), int(q), int(r), bytes(d)) for a, q, r, d in s["queue"]]
        for sender, recipient, messages in s["held"]:
            self.held[int(sender), int(recipient)].extend(bytes(d) for d in messages)
        for sender, recipient, states, delivered in s["links"]:
            self.links[int(sender), int(recipient)] = {k: {"count": int(v["count"]), "bytes": int(v["bytes"])}
                                                       for k, v in states.items()}
            self.delivered[int(sender), int(recipient)] = int(delivered)
        self.overflow, self.superseded = int(s["overflow"]), int(s["superseded"])

    def _transmit(self, sender, data, now):
        others = [r for r in self.members if r != sender]
        up = [True] * len(others) if self.link is None or not others else list(self.link(sender, others, now))
        for robot, ok in zip(others, up):
            if ok:
                self._forward(sender, robot, now)
        arrival = self._occupy(len(data), now)
        for robot, ok in zip(others, up):
            if ok:
                self._send(sender, robot, data, arrival, "in_range")
            else:
                self._hold(sender, robot, data)

    def _occupy(self, size: int, now: float) -> float:
        """Take the channel for ``size`` bytes from ``now`` on; the time they arrive, s."""
        start = max(now, self._channel_free_at)
        self._channel_free_at = start + 8 * size / self.params.bandwidth_bps
        return self._channel_free_at + self.params.latency_s

    def _send(self, sender, robot, data, arrival, state):
        stats = self.links[sender, robot][state]
        stats["count"] += 1
        stats["bytes"] += len(data)
        if self.rng.random() < self.params.loss_rate:
            self.dropped += 1
            return
        heapq.heappush(self._queue, (arrival, self._seq, robot, data))
        self._seq += 1
        self.delivered[sender, robot] += 1

    def _hold(self, sender, robot, data):
        stats = self.links[sender, robot]["out_of_range"]
        stats["count"] += 1
        stats["bytes"] += len(data)
        held = self.held[sender, robot]
        kind = kind_of(data)
        if kind in SUPERSEDED:
            older = [d for d in held if kind_of(d) == kind]
            for d in older:
                held.remove(d)
            self.superseded += len(older)
        held.append(data)
        while len(held) > self.params.buffer_messages:
            held.popleft()
            self.overflow += 1

    def _forward(self, sender, robot, now):
        """Send on, oldest first, what waited for the link sender → robot, each on its own."""
        held = self.held.get((sender, robot))
        while held:
            data = held.popleft()
            self._send(sender, robot, data, self._occupy(len(data), now), "forwarded")

    def receive(self, robot, now):
        ready, keep = [], []
        while self._queue and self._queue[0][0] <= now:
            item = heapq.heappop(self._queue)
            (ready if item[2] == robot else keep).append(item)
        for item in keep:
            heapq.heappush(self._queue, item)
        return [decode(item[3]) for item in ready]

    def link_stats(self) -> dict:
        """What the links carried: ``delivery_ratio`` (messages that reached a recipient over those addressed
        to one, each teammate of a broadcast counting once; None before any), the ``overflow``,
        ``superseded`` and still ``held`` counts, and per link ``"s->r"`` its states' counts and bytes
        (:data:`LINK_STATES`) and delivery ratio."""
        per_link = {}
        for (s, r), states in sorted(self.links.items()):
            addressed = states["in_range"]["count"] + states["out_of_range"]["count"]
            per_link[f"{s}->{r}"] = {**{k: dict(v) for k, v in states.items()},
                                     "delivery_ratio": self.delivered[s, r] / addressed if addressed else None}
        addressed = sum(v["in_range"]["count"] + v["out_of_range"]["count"] for v in self.links.values())
        return {"delivery_ratio": sum(self.delivered.values()) / addressed if addressed else None,
                "overflow": self.overflow, "superseded": self.superseded,
                "held": sum(len(h) for h in self.held.values()), "links": per_link}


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
