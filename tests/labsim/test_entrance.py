"""Start poses at a world's entrance: a collision-free cluster for any team size the floor there holds."""
import math

import numpy as np
import pytest

from labsim.assets import list_worlds
from labsim.entrance import EntranceCluster
from labsim.robot import scout_footprint
from labsim.world import load_world

RADIUS, HEIGHT = scout_footprint()
GAP = 0.15
CAPACITY = {"box": 6}
"""Shipped worlds whose entrance holds fewer than 16 robots at the default gap (a 2.5 m room)."""


def linked_within(poses, reach_m: float) -> bool:
    """Whether the poses form one group when poses closer than ``reach_m`` are linked."""
    xy = np.array([p[:2] for p in poses])
    group, todo = {0}, [0]
    while todo:
        i = todo.pop()
        for j in np.flatnonzero(np.hypot(*(xy - xy[i]).T) <= reach_m):
            if j not in group:
                group.add(int(j))
                todo.append(int(j))
    return len(group) == len(poses)


@pytest.mark.parametrize("name", list_worlds())
def test_every_shipped_world_declares_an_entrance_that_holds_a_team(name):
    spec = load_world(name)
    assert "entrance" in spec.raw and spec.entrance == tuple(float(spec.raw["entrance"][k]) for k in ("x", "y", "yaw"))
    cluster = EntranceCluster(spec, RADIUS, HEIGHT, GAP)
    team = cluster.poses(CAPACITY.get(name, 16))
    # the gap from every solid as well as between teammates, so the sonars let each robot acquire where it stands
    assert all(spec.start_problem(x, y, RADIUS + GAP - 0.01, HEIGHT) is None for x, y, _ in team)
    for n in range(1, len(team) + 1):
        poses = cluster.poses(n)
        assert len(poses) == n and poses[-1] == spec.entrance        # the robot at the door leaves last
        assert set(poses) <= set(team)                               # a smaller team: the robots nearest the door
        xy = np.array([p[:2] for p in poses])
        gaps = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))[np.triu_indices(n, 1)]
        assert np.all(gaps >= 2 * RADIUS + GAP - 1e-9)
        assert all(yaw == spec.entrance[2] for *_, yaw in poses)
        assert linked_within(poses, 1.0)                             # each robot within 1 m of the next


def test_a_team_too_large_for_the_entrance_is_refused_with_the_capacity():
    cluster = EntranceCluster(load_world("box"), RADIUS, HEIGHT, GAP)
    with pytest.raises(ValueError, match=r"box.toml: the entrance at \(0.45, 0.4\) holds 6 robot\(s\) 0.56 m "
                                         r"apart, not 7"):
        cluster.poses(7)


def test_the_cluster_grows_along_the_floor_not_through_walls(tmp_path):
    world = tmp_path / "walled.toml"
    world.write_text('bounds = [[0, 0, 0], [4, 4, 0.7]]\n[room]\n'
                     '[[objects]]\ntype = "box"\nsize = [0.1, 3.4, 1.2]\nposition = [1.2, 1.7, 0.6]\n'
                     '[[starts]]\nx = 0.4\ny = 1.0\n[entrance]\nx = 0.4\ny = 1.0\nyaw = 0.0\n')
    poses = EntranceCluster(load_world(world), RADIUS, HEIGHT, GAP).poses(6)
    assert all(x < 1.2 for x, _, _ in poses)           # up the strip beside the wall, none just behind it


def test_the_cluster_keeps_out_from_under_furniture():
    lab = load_world("lab")                           # the table (1.3..2.5 x 3.5..4.2) would hide markers
    for x, y, _ in EntranceCluster(lab, RADIUS, HEIGHT, GAP).poses(25):
        assert not (1.3 - RADIUS < x < 2.5 + RADIUS and 3.5 - RADIUS < y < 4.2 + RADIUS)


def test_jittered_clusters_are_seeded_and_move_by_at_most_the_jitter():
    spec = load_world("hall")
    cluster = EntranceCluster(spec, RADIUS, HEIGHT, GAP)
    first = cluster.jittered(6, 0.1, np.random.default_rng(3))
    assert first == cluster.jittered(6, 0.1, np.random.default_rng(3))
    assert first != cluster.jittered(6, 0.1, np.random.default_rng(4))
    door = first[-1]
    assert 0 < math.hypot(door[0] - spec.entrance[0], door[1] - spec.entrance[1]) <= 0.1
    assert cluster.jittered(6, 0.0, None) == cluster.poses(6)
