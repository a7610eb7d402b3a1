"""The radio (labsim.radio): path loss against its formula, presets, walls counted in a real PyBullet
world, per-link delivery through a wall, and the ``[channel]`` table."""
import math
from pathlib import Path

import numpy as np
import pytest

from entromap.bus import ChannelParams
from labsim.mission.config import MissionConfig, config_from_dict
from labsim.mission.checkpoint import CHECKPOINT, load_checkpoint
from labsim.mission.runner import WALL_CLOCK_FIELDS, MissionRunner
from labsim.radio import PRESETS, ChannelConfig, PathLoss, Radio, WallCounter, path_loss_db, radio_summary
from labsim.sim import Simulation
from labsim.world import load_world

Z = 0.475                           # a Scout's top, where its antenna is


@pytest.mark.parametrize("d, walls", [(1.0, 0), (2.0, 0), (10.0, 1), (25.0, 3), (0.3, 2)])
def test_indoor_path_loss_is_the_multi_wall_formula(d, walls):
    model = PRESETS["indoor"]
    by_hand = 40.0 + 20.0 * math.log10(max(d, 1.0)) + 6.9 * walls
    assert model.loss_db(d, walls) == pytest.approx(by_hand, abs=1e-12)
    assert model.received_dbm(d, walls) == pytest.approx(15.0 - by_hand, abs=1e-12)
    assert bool(model.in_range(d, walls)) == (15.0 - by_hand >= -80.0)


def test_walls_and_distance_cut_the_indoor_link_where_the_budget_ends():
    model = PRESETS["indoor"]
    # 95 dB of budget: 10 m through 5 walls is 94.5 dB, through 6 it is 101.4 dB
    assert model.in_range([10.0, 10.0], [5, 6]).tolist() == [True, False]
    reach = 10 ** ((15.0 + 80.0 - 40.0) / 20.0)              # free-space range, m
    assert model.in_range([0.99 * reach, 1.01 * reach], [0, 0]).tolist() == [True, False]


def test_path_loss_exponent_and_reference():
    assert path_loss_db(100.0, 0, 30.0, 3.5, 5.0) == pytest.approx(30.0 + 35.0 * 2)
    assert path_loss_db([1.0, 10.0], [2, 0], 40.0, 2.0, 6.9).tolist() == pytest.approx([53.8, 60.0])


def test_presets_and_overrides():
    assert ChannelConfig().preset == "ideal" and ChannelConfig().path_loss() is None
    assert ChannelConfig(preset="indoor").path_loss() == PRESETS["indoor"]
    tuned = ChannelConfig(preset="indoor", threshold_dbm=-70.0, wall_loss_db=3.4).path_loss()
    assert (tuned.threshold_dbm, tuned.wall_loss_db, tuned.tx_power_dbm) == (-70.0, 3.4, 15.0)
    with pytest.raises(ValueError, match="channel.preset"):
        ChannelConfig(preset="outdoor")
    with pytest.raises(ValueError, match="channel.threshold_dbm needs a range model"):
        ChannelConfig(threshold_dbm=-70.0)
    with pytest.raises(ValueError, match="channel.exponent"):
        ChannelConfig(preset="indoor", exponent=0.0)
    with pytest.raises(ValueError, match="channel.wall_loss_db"):
        ChannelConfig(preset="indoor", wall_loss_db=float("nan"))
    with pytest.raises(ValueError, match="buffer_messages"):
        ChannelConfig(buffer_messages=-1)


def test_channel_table_in_the_mission_config():
    cfg = config_from_dict({"channel": {"preset": "indoor", "threshold_dbm": -60.0, "buffer_messages": 5}})
    assert cfg.channel.path_loss().threshold_dbm == -60.0 and cfg.channel.buffer_messages == 5
    assert config_from_dict(cfg.to_dict()) == cfg                     # dumped back whole
    with pytest.raises(ValueError, match="config.channel: channel.preset"):
        config_from_dict({"channel": {"preset": "space"}})
    # a plain ChannelParams still works: the ideal radio
    plain = MissionConfig(channel=ChannelParams(loss_rate=0.3))
    assert plain.channel.preset == "ideal" and plain.channel.loss_rate == 0.3
    assert MissionConfig().channel == ChannelConfig()


WALL = Path(__file__).resolve().parents[1] / "data" / "wall.toml"


@pytest.fixture(scope="module")
def walled():
    """tests/data/wall.toml with two robots: a 0.1 m wall at x = 2.5 with a door at y in [1.2, 2.1]."""
    with Simulation(load_world(WALL), n_robots=2) as sim:
        yield sim


def test_walls_are_counted_by_ray_tests_in_the_world(walled):
    counter = WallCounter(walled.client, ignore=[r.body_id for r in walled.robots])
    a = [[1.0, 0.6, Z], [1.0, 1.65, Z], [1.0, 0.6, Z], [0.5, 0.3, Z], [2.8, 0.9, Z]]
    b = [[4.0, 0.6, Z], [4.0, 1.65, Z], [2.0, 0.6, Z], [4.8, 0.3, Z], [4.8, 1.5, Z]]
    # through the wall; through the door; short of it; the long way through the wall;
    # the column and then the tall box (furniture in the way counts as a wall)
    assert counter.count(a, b).tolist() == [1, 0, 0, 1, 2]
    assert counter.count([[1.0, 1.5, Z]], [[1.0, 4.0, Z]]).tolist() == [1]        # the room's outer wall
    assert counter.count([[4.0, 0.6, Z]], [[1.0, 0.6, Z]]).tolist() == [1]        # either way
    # a robot's body standing on the line does not count
    walled.robots[1].set_base_pose(1.5, 1.65, 0.0)
    assert counter.count([[1.0, 1.65, Z]], [[2.0, 1.65, Z]]).tolist() == [0]
    assert WallCounter(walled.client).count([[1.0, 1.65, Z]], [[2.0, 1.65, Z]]).tolist() == [1]


def test_a_wall_between_two_robots_cuts_their_link(walled):
    # 3 m apart, 49.5 dB in the open, 56.4 dB through the wall: a threshold between the two
    model = PathLoss(tx_power_dbm=0.0, reference_loss_db=40.0, exponent=2.0, wall_loss_db=6.9, threshold_dbm=-53.0)
    radio = Radio(walled, model)
    a, b = walled.robots
    t = max(a.trajectory.end_time, b.trajectory.end_time)
    a.set_base_pose(1.0, 0.6, 0.0)
    b.set_base_pose(4.0, 0.6, 0.0)
    assert radio.link(0, [1], t) == [False] and radio.link(1, [0], t) == [False]
    a.set_base_pose(1.0, 1.65, 0.0)
    b.set_base_pose(4.0, 1.65, 0.0)
    assert radio.link(0, [1], t) == [True]
    # where the robots are comes from their trajectories at the time of sending
    a.follow([(1.0, 0.6)], 0.0, t)
    assert radio.link(0, [1], t) == [True]
    assert radio.link(0, [1], a.trajectory.end_time) == [False]       # through the wall at the end


def test_radio_summary_rates_per_link_state():
    stats = {"delivery_ratio": 0.5, "overflow": 1, "superseded": 0, "held": 2,
             "links": {"0->1": {"in_range": {"count": 2, "bytes": 600}, "out_of_range": {"count": 2, "bytes": 120},
                                "forwarded": {"count": 1, "bytes": 60}, "delivery_ratio": 0.5}}}
    s = radio_summary("indoor", stats, robots=2, duration_s=60.0)
    assert s["bytes_per_robot_per_min"] == {"in_range": 300.0, "out_of_range": 60.0, "forwarded": 30.0}
    assert s["delivery_ratio"] == 0.5 and s["preset"] == "indoor" and s["overflow"] == 1
    assert radio_summary("ideal", stats, 2, 0.0)["bytes_per_robot_per_min"]["in_range"] is None


CUT = ChannelConfig(preset="indoor", threshold_dbm=-40.0, buffer_messages=3)
"""A radio whose budget one wall exhausts beyond 2.5 m (5.6 m in the open), with a buffer of 3 messages a link."""


@pytest.mark.slow
def test_a_mission_through_a_wall_holds_and_forwards_what_the_wall_cut():
    """tworooms, a robot in each room."""
    cfg = MissionConfig(world="tworooms", sensor="raycast", robots=2, seed=0, max_time_s=120.0, channel=CUT)
    s = MissionRunner(cfg).run().summary
    radio = s["radio"]
    assert radio["preset"] == "indoor"
    rates = radio["bytes_per_robot_per_min"]
    assert rates["in_range"] > 0 and rates["out_of_range"] > 0 and rates["forwarded"] > 0
    assert radio["overflow"] > 0 and radio["delivery_ratio"] < 1.0
    # every message held was forwarded, dropped from a full buffer, replaced by a newer announcement or is still held
    links = radio["links"].values()
    held = sum(link["out_of_range"]["count"] for link in links)
    assert held == sum(link["forwarded"]["count"] for link in links) + radio["overflow"] + radio["superseded"] \
        + radio["held"]
    # out of contact, each robot kept exploring on its own map
    assert all(n > 3 for n in s["viewpoints"].values())


@pytest.mark.slow
def test_a_resumed_mission_keeps_what_its_links_held(tmp_path):
    apart = ChannelConfig(preset="indoor", threshold_dbm=-30.0, buffer_messages=3)     # in touch within 1.8 m
    cfg = MissionConfig(world="tworooms", sensor="raycast", max_time_s=50.0, checkpoint_interval_s=30.0,
                        channel=apart)
    whole = MissionRunner(cfg, out_dir=tmp_path / "run").run()
    held = load_checkpoint(tmp_path / "run" / CHECKPOINT)["bus"]["held"]
    assert held                                                   # messages waiting at the checkpoint
    resumed = MissionRunner.resume(tmp_path / "run").run()

    def comparable(summary):
        return {k: v for k, v in summary.items() if k not in (*WALL_CLOCK_FIELDS, "resumed_from_s")}
    assert comparable(resumed.summary) == comparable(whole.summary)
