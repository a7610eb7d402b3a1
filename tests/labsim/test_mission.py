"""Scenario suite of team missions (raycast sensor, short limits, to stay fast)."""

import numpy as np
import pytest

from entromap.bus import ChannelParams
from labsim.mission.config import Fault, MissionConfig
from labsim.mission.runner import COMPARE_EVERY, WALL_CLOCK_FIELDS, MissionRunner, compare_every

pytestmark = pytest.mark.slow     # whole missions

QUICK = dict(sensor="raycast", max_time_s=900.0, stop_entropy_fraction=0.75)


def run(**kw):
    return MissionRunner(MissionConfig(**{**QUICK, **kw})).run()


@pytest.fixture(scope="module")
def one_robot():
    # alone, a robot first goes to see every room's frontier: 0.8 H0 takes it over 900 s in the lab
    return run(robots=1, max_time_s=1800.0)


@pytest.fixture(scope="module")
def two_robots():
    return run(robots=2)


@pytest.fixture(scope="module")
def seed_1():
    """One robot and two on another seed, so a team's speed-up is not one draw's luck."""
    return run(robots=1, max_time_s=1800.0, seed=1), run(robots=2, seed=1)


def test_one_robot_lowers_entropy_and_observes_the_free_volume(one_robot):
    s = one_robot.summary
    assert s["final_entropy_bits"] < 0.8 * s["initial_entropy_bits"]
    assert s["accuracy"]["observed_free_share"] > 0.9
    assert s["accuracy"]["occupied_precision"] > 0.8
    assert s["viewpoints"]["0"] > 10 and s["distance_m"]["0"] > 1.0
    entropy = np.array(one_robot.entropy_rows)[:, 1]
    assert entropy[-1] < entropy[len(entropy) // 2] < entropy[0]


def test_two_robots_reach_the_entropy_sooner(one_robot, two_robots, seed_1):
    ratios = []
    for alone, team in ((one_robot, two_robots), seed_1):
        t1 = alone.summary["time_to_entropy_fraction_s"]["0.8"]
        t2 = team.summary["time_to_entropy_fraction_s"]["0.8"]
        assert t1 is not None and t2 is not None
        assert t2 < t1
        ratios.append(t2 / t1)
    # twice the acquisitions per second: clearly sooner on average, if not twice as soon
    assert np.mean(ratios) < 0.8


def test_robots_share_viewpoints_and_measurements(two_robots):
    msgs = two_robots.summary["messages"]
    for robot in ("0", "1"):
        assert msgs[robot]["viewpoint"]["count"] > 5
        assert msgs[robot]["measurements"]["count"] > 5
        # shared batches hold only the useful part of each acquisition
        assert msgs[robot]["measurements"]["bytes"] / msgs[robot]["measurements"]["count"] < 2000 * 12 + 100


def test_same_seed_gives_the_same_mission(two_robots):
    again = run(robots=2)
    a, b = dict(two_robots.summary), dict(again.summary)
    for key in WALL_CLOCK_FIELDS:
        a.pop(key), b.pop(key)
    assert a == b
    assert two_robots.entropy_rows == again.entropy_rows


def test_other_seed_gives_another_mission(two_robots, seed_1):
    assert seed_1[1].entropy_rows != two_robots.entropy_rows


def test_mission_completes_with_message_loss_and_a_failed_robot():
    fail_at = 25.0      # well inside the mission: a team of two reaches the stop fraction after about 50 s
    res = run(robots=2, channel=ChannelParams(loss_rate=0.3), faults=(Fault(robot=1, fail_at_s=fail_at),))
    s = res.summary
    assert s["messages_dropped"] > 0
    assert s["failed_at_s"]["1"] >= fail_at
    assert s["stop_reason"] in ("entropy_fraction", "time_limit", "all_done")
    assert s["final_entropy_bits"] < 0.85 * s["initial_entropy_bits"]
    # the failed robot stopped exploring; the other carried on past its failure
    last_vp_1 = res.logs[1].viewpoints[-1][0]
    last_vp_0 = res.logs[0].viewpoints[-1][0]
    assert last_vp_1 < fail_at < last_vp_0


def test_noisier_localization_of_one_robot_still_maps():
    res = run(robots=2, faults=(Fault(robot=0, noise_xy_m=0.05, noise_yaw_rad=0.05),))
    assert res.summary["final_entropy_bits"] < 0.85 * res.summary["initial_entropy_bits"]


def test_master_controller_states():
    from labsim.mission.host import MasterController

    mc = MasterController()
    with pytest.raises(ValueError, match="cannot pause"):
        mc.pause()
    mc.start()
    mc.pause()
    assert not mc.running
    mc.resume()
    assert mc.running
    mc.stop("user")
    mc.stop("again")
    assert mc.state == "stopped" and mc.stop_reason == "user"


def test_pause_blocks_the_mission_until_resumed():
    import threading

    runner = MissionRunner(MissionConfig(**{**QUICK, "max_time_s": 120.0}, robots=1))
    events, paused = [], threading.Event()

    def progress(t, frac):
        events.append(("progress", t))
        if len(events) == 3:
            runner.master.pause()
            events.append(("pause", t))
            paused.set()

    def resume_after_watching():
        # while paused no cycle may report progress: watch half a second (a running mission reports
        # every cycle), then resume
        paused.wait()
        n = len(events)
        threading.Event().wait(0.5)
        events.append(("resume", len(events) - n))
        runner.master.resume()

    watcher = threading.Thread(target=resume_after_watching)
    watcher.start()
    runner.progress = progress
    res = runner.run()
    watcher.join()
    kinds = [k for k, _ in events]
    assert kinds.index("resume") == kinds.index("pause") + 1, "progress was made while paused"
    assert dict(events)["resume"] == 0
    assert kinds.count("progress") > 3                 # and the mission went on after the resume
    assert res.summary["stop_reason"] in ("time_limit", "entropy_fraction")


def test_interrupt_stops_cleanly_and_keeps_results():
    calls = []

    def progress(t, frac):
        calls.append(t)
        if len(calls) == 5:
            raise KeyboardInterrupt

    runner = MissionRunner(MissionConfig(**QUICK, robots=1), progress=progress)
    res = runner.run()
    assert res.summary["stop_reason"] == "interrupted"
    assert len(res.entropy_rows) == 6
    assert res.snapshots


def test_stereo_mission_runs():
    res = run(robots=1, sensor="stereo", max_time_s=60.0)
    s = res.summary
    assert s["sensor"] == "stereo" and s["acquisitions"]["0"] >= 3
    assert s["final_entropy_bits"] < s["initial_entropy_bits"]
    # the matched points land on surfaces: what the map calls occupied lies at an obstacle
    assert s["accuracy"]["occupied_precision"] > 0.5


def test_on_loaded_comes_once_before_the_first_cycle_and_callbacks_change_nothing():
    from cli.progress import MissionProgress

    cfg = MissionConfig(world="box", sensor="raycast", max_time_s=60.0, robots=1)
    calls = []
    runner = MissionRunner(cfg, progress=lambda t, f: calls.append("cycle"),
                           on_loaded=lambda t: calls.append(("loaded", t)))
    watched = runner.run().summary
    assert calls[0] == ("loaded", 0.0) and calls[1:] == ["cycle"] * (len(calls) - 1) and len(calls) > 2
    with MissionProgress(quiet=True) as progress:
        shown = MissionRunner(cfg, progress=progress, on_loaded=progress.on_loaded).run().summary
    plain = MissionRunner(cfg).run().summary
    for s in (watched, shown, plain):
        for key in WALL_CLOCK_FIELDS:
            s.pop(key)
    assert watched == plain and shown == plain


def test_a_larger_team_replays_a_smaller_share_of_each_robots_selections():
    assert compare_every(1) == compare_every(2) == COMPARE_EVERY         # the pin's team of two as before
    assert [compare_every(n) // COMPARE_EVERY for n in (3, 4, 8, 16)] == [1, 2, 4, 8]

