import numpy as np
import pytest

from entromap.bus import ChannelParams, SimulatedWireless, message_rate
from entromap.explore.useful import MeasurementBatch
from entromap.messages import ViewpointAnnouncement, WayRequest, decode, encode, kind_of
from entromap.pose import Pose


def announcement():
    return ViewpointAnnouncement(Pose([1.0, 2.0, 0.4], yaw=0.3, pitch=0.2), r=1.8, alpha=0.5, body_radius=0.205,
                                 position=(0.9, 2.0))


def test_viewpoint_round_trip_is_exact():
    data = encode(3, 12.5, announcement())
    msg = decode(data)
    assert msg.sender == 3 and msg.time == 12.5 and kind_of(data) == "viewpoint"
    assert msg.content == announcement()
    assert len(data) == 16 + 88


def test_way_request_round_trip_is_exact_and_a_truncated_one_is_named():
    route = np.array([[0.5, 0.25], [1.5, 2.0], [3.0, 2.0]])
    data = encode(2, 40.0, WayRequest(route, 0.205))
    msg = decode(data)
    assert kind_of(data) == "way" and msg.sender == 2 and len(data) == 16 + 10 + 48
    assert np.array_equal(msg.content.route, route) and msg.content.body_radius == 0.205
    with pytest.raises(ValueError, match="way payload of 57 bytes, expected 58 for 3 points"):
        decode(data[:-1])


def test_measurement_batch_round_trip():
    rng = np.random.default_rng(0)
    batch = MeasurementBatch(np.array([0.5, 0.5, 0.4]), rng.uniform(0, 3, (100, 3)))
    msg = decode(encode(1, 3.0, batch))
    assert kind_of(encode(1, 3.0, batch)) == "measurements"
    np.testing.assert_allclose(msg.content.points, batch.points, atol=1e-3)
    np.testing.assert_allclose(msg.content.origin, batch.origin, atol=1e-6)


def test_decode_rejects_foreign_bytes():
    with pytest.raises(ValueError):
        decode(b"hello world, this is not a message")
    with pytest.raises(ValueError):
        decode(b"EM")


def test_wireless_delivers_after_latency_and_transmission_time():
    bus = SimulatedWireless(range(3), ChannelParams(latency_s=0.1, loss_rate=0.0, bandwidth_bps=8000),
                            np.random.default_rng(0))
    data = encode(0, 0.0, announcement())          # 104 bytes = 832 bits = 0.104 s at 8 kbit/s
    bus.broadcast(0, data, 1.0)
    assert bus.receive(1, 1.19) == []
    got = bus.receive(1, 1.21)
    assert len(got) == 1 and got[0].sender == 0
    assert bus.receive(0, 5.0) == []                 # no echo to the sender
    assert len(bus.receive(2, 5.0)) == 1
    assert bus.stats()[0]["viewpoint"] == {"count": 1, "bytes": 104}


def test_shared_channel_queues_broadcasts():
    bus = SimulatedWireless(range(2), ChannelParams(latency_s=0.0, bandwidth_bps=832), np.random.default_rng(0))
    data = encode(0, 0.0, announcement())            # one second of channel each
    bus.broadcast(0, data, 0.0)
    bus.broadcast(0, data, 0.0)
    assert len(bus.receive(1, 1.5)) == 1
    assert len(bus.receive(1, 2.0)) == 1


def test_loss_rate_drops_about_that_share_reproducibly():
    def run(seed):
        bus = SimulatedWireless(range(2), ChannelParams(loss_rate=0.3), np.random.default_rng(seed))
        for k in range(1000):
            bus.broadcast(0, encode(0, k, announcement()), float(k))
        return len(bus.receive(1, 1e9)), bus.dropped

    got, dropped = run(5)
    assert got + dropped == 1000
    assert 250 < dropped < 350
    assert run(5) == (got, dropped)


@pytest.mark.parametrize("kwargs", [dict(latency_s=-1), dict(loss_rate=1.0), dict(loss_rate=-0.1), dict(bandwidth_bps=0)])
def test_bad_channel_params(kwargs):
    with pytest.raises(ValueError):
        ChannelParams(**kwargs)


def test_message_rate_is_per_robot_per_simulated_minute():
    sent = {"0": {"viewpoint": {"count": 4, "bytes": 416}, "measurements": {"count": 2, "bytes": 6000}},
            "1": {"viewpoint": {"count": 2, "bytes": 208}, "measurements": {"count": 0, "bytes": 0}}}
    rate = message_rate(sent, 120.0)                             # two robots, two minutes
    assert rate["bytes_per_robot_per_min"] == (416 + 6000 + 208) / 2 / 2
    assert rate["messages_per_robot_per_min"] == 8 / 2 / 2
    assert rate["viewpoint"] == {"bytes_per_robot_per_min": 624 / 4, "messages_per_robot_per_min": 6 / 4}
    assert rate["measurements"]["bytes_per_robot_per_min"] == 6000 / 4
    assert message_rate(sent, 0.0)["viewpoint"]["bytes_per_robot_per_min"] is None       # no time: no rate
    assert message_rate({}, 60.0) == {"bytes_per_robot_per_min": None, "messages_per_robot_per_min": None}


class Switch:
    """A link function for the tests: links listed in ``down`` are down."""

    def __init__(self):
        self.down = set()
        self.asked = []

    def __call__(self, sender, recipients, time):
        self.asked.append((sender, tuple(recipients), time))
        return [(sender, r) not in self.down for r in recipients]


def batch(k):
    return MeasurementBatch(np.array([0.5, 0.5, 0.4]), np.full((1, 3), float(k)))


def test_a_link_down_holds_messages_and_forwards_them_oldest_first_on_reconnection():
    link = Switch()
    bus = SimulatedWireless(range(3), ChannelParams(latency_s=0.0), np.random.default_rng(0), link)
    link.down = {(0, 1)}
    for k in range(3):
        bus.broadcast(0, encode(0, float(k), batch(k)), float(k))
    assert link.asked[0] == (0, (1, 2), 0.0)                    # asked at the time of sending
    assert bus.receive(1, 10.0) == []                           # robot 1 out of contact: nothing
    assert len(bus.receive(2, 10.0)) == 3                       # robot 2 got every batch at once
    assert bus.link_stats()["held"] == 3
    link.down = set()
    bus.broadcast(0, encode(0, 10.0, batch(10)), 10.0)          # back in range: the missed first
    got = bus.receive(1, 20.0)
    assert [m.content.points[0, 0] for m in got] == [0.0, 1.0, 2.0, 10.0]
    s = bus.link_stats()
    one = s["links"]["0->1"]
    assert (one["out_of_range"]["count"], one["forwarded"]["count"], one["in_range"]["count"]) == (3, 3, 1)
    assert one["forwarded"]["bytes"] == one["out_of_range"]["bytes"]
    assert one["delivery_ratio"] == 1.0 and s["delivery_ratio"] == 1.0 and s["held"] == 0


def test_the_link_buffer_is_bounded_oldest_dropped_and_counted():
    link = Switch()
    bus = SimulatedWireless(range(2), ChannelParams(latency_s=0.0, buffer_messages=2), np.random.default_rng(0), link)
    link.down = {(0, 1)}
    for k in range(5):
        bus.broadcast(0, encode(0, float(k), batch(k)), float(k))
    link.down = set()
    bus.broadcast(0, encode(0, 9.0, batch(9)), 9.0)
    assert [m.content.points[0, 0] for m in bus.receive(1, 99.0)] == [3.0, 4.0, 9.0]
    s = bus.link_stats()
    assert s["overflow"] == 3
    assert s["delivery_ratio"] == pytest.approx(3 / 6)          # 6 addressed, 3 reached robot 1


def test_a_held_announcement_gives_way_to_a_newer_one():
    link = Switch()
    bus = SimulatedWireless(range(2), ChannelParams(latency_s=0.0), np.random.default_rng(0), link)
    link.down = {(0, 1)}
    bus.broadcast(0, encode(0, 0.0, announcement()), 0.0)
    bus.broadcast(0, encode(0, 1.0, batch(1)), 1.0)
    bus.broadcast(0, encode(0, 2.0, announcement()), 2.0)
    link.down = set()
    bus.broadcast(0, encode(0, 3.0, batch(3)), 3.0)
    got = bus.receive(1, 99.0)
    assert [(m.time, kind_of(encode(0, m.time, m.content))) for m in got] == \
        [(1.0, "measurements"), (2.0, "viewpoint"), (3.0, "measurements")]
    assert bus.link_stats()["superseded"] == 1 and bus.link_stats()["overflow"] == 0


def test_without_a_link_function_every_link_is_up_and_the_loss_draws_are_the_same():
    def run(link):
        bus = SimulatedWireless(range(3), ChannelParams(loss_rate=0.3), np.random.default_rng(7), link)
        for k in range(200):
            bus.broadcast(k % 3, encode(k % 3, k, announcement()), float(k))
        return [(m.sender, m.time) for r in range(3) for m in bus.receive(r, 1e9)], bus.dropped

    assert run(None) == run(Switch())
    assert run(None)[1] > 0
