"""A robot's trajectory: poses linear in time between keyframes."""
import math

import pytest

from labsim.trajectory import Trajectory


def test_poses_are_interpolated_and_held_before_and_after():
    t = Trajectory(2.0, (0.0, 0.0, 0.0))
    t.append(4.0, 2.0, 0.0, 0.0)
    t.append(5.0, 2.0, 0.0, math.pi / 2)
    assert t.pose_at(0.0) == pytest.approx((0.0, 0.0, 0.0))
    assert t.pose_at(3.0) == pytest.approx((1.0, 0.0, 0.0))
    assert t.pose_at(4.5) == pytest.approx((2.0, 0.0, math.pi / 4))
    assert t.pose_at(99.0) == pytest.approx((2.0, 0.0, math.pi / 2))
    assert t.end_time == 5.0 and t.end_pose == pytest.approx((2.0, 0.0, math.pi / 2))
    assert t.waypoints() == [(2.0, 0.0, 0.0), (4.0, 2.0, 0.0)]


def test_turns_take_the_short_way_round():
    t = Trajectory(0.0, (0.0, 0.0, 3.0))
    t.append(1.0, 0.0, 0.0, -3.0)               # through ±π, not back through 0
    mid = t.pose_at(0.5)[2]
    assert abs(abs(mid) - math.pi) < 0.01


def test_keyframes_must_not_go_back_in_time():
    t = Trajectory(1.0, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="precedes"):
        t.append(0.5, 1.0, 0.0, 0.0)


def test_the_path_so_far_and_the_poses_follow_each_new_keyframe():
    t = Trajectory(0.0, (0.0, 0.0, 0.0))
    t.append(1.0, 1.0, 0.0, 0.0)
    assert t.pose_at(2.0) == pytest.approx((1.0, 0.0, 0.0)) and t.waypoints_until(2.0) == t.waypoints()
    t.append(3.0, 1.0, 2.0, 0.0)                # read before: what was kept must not stay
    t.append(4.0, 1.0, 2.0, 1.0)                # a turn in place: no new waypoint
    assert t.pose_at(2.0) == pytest.approx((1.0, 1.0, 0.0)) and t.pose_at(9.0) == pytest.approx((1.0, 2.0, 1.0))
    for time_s in (-1.0, 0.0, 0.5, 1.0, 2.9, 3.0, 99.0):
        assert t.waypoints_until(time_s) == [w for w in t.waypoints() if w[0] <= time_s]
    t.waypoints_until(99.0).append((5.0, 0.0, 0.0))      # a copy: the trajectory's own stays
    assert t.waypoints() == [(0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (3.0, 1.0, 2.0)]
