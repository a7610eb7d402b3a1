"""The partitioned team: each robot takes the part of the floor nearer to it along the floor."""
import numpy as np
import pytest

from entromap.explore import ExploreParams, Pose, SelectionContext, Teammate, select_viewpoint
from entromap.explore.partition import own_part

from explore_maps import SENSOR_Z, corridor_map, walled_room

R, ALPHA = 2.0, 0.5


def announced(x: float, y: float) -> Teammate:
    pose = Pose([x, y, SENSOR_Z])
    return Teammate(pose, R, ALPHA, position=pose.position[:2] - [0.1, 0.0])


def test_the_robot_keeps_the_candidates_nearer_to_it_than_to_its_teammate():
    m = corridor_map(explored_to=60)
    ctx = SelectionContext(m, Pose([0.55, 0.65, SENSOR_Z]), R, ALPHA, [announced(3.05, 0.65)])
    own = own_part(ctx)
    x = ctx.base_goals(np.arange(len(own)))[:, 0]
    fits = np.isfinite(ctx.travel())                 # where the body fits (the rest no robot goes to)
    assert own[fits & (x < 1.6)].all() and not own[fits & (x > 2.0)].any()


def test_the_split_runs_along_the_floor_not_the_straight_line():
    # Beside the wall, 1.2 m from the robot and 0.8 m from the teammate across it: the robot's, for
    # the teammate's way there is round the wall's end.
    m = walled_room()
    ctx = SelectionContext(m, Pose([0.6, 0.6, SENSOR_Z]), R, ALPHA, [announced(2.6, 0.6)])
    own = own_part(ctx)
    base = ctx.base_goals(np.arange(len(own)))
    near_wall = (np.abs(base[:, 0] - 1.65) < 0.1) & (base[:, 1] < 1.0) & np.isfinite(ctx.travel())
    assert near_wall.any() and own[near_wall].all()
    to_mate = np.linalg.norm(base[near_wall] - [2.5, 0.6], axis=1)
    assert (to_mate < np.linalg.norm(base[near_wall] - [0.5, 0.6], axis=1)).all()   # nearer it in a straight line


def test_partitioned_leaves_the_teammates_side_and_chooses_alone_as_uncoordinated(half_map):
    pose = Pose([1.05, 1.25, SENSOR_Z])              # the frontier at x = 2 m
    params = ExploreParams(frontier_views="fallback")
    alone = select_viewpoint(half_map, pose, R, ALPHA, params=params, strategy="partitioned")
    assert alone.position == pytest.approx(select_viewpoint(half_map, pose, R, ALPHA, params=params,
                                                            strategy="uncoordinated").position)
    mate = announced(1.95, 0.45)                     # a teammate at the frontier, to one side
    ctx = SelectionContext(half_map, pose, R, ALPHA, [mate], params)

    def own(vp):
        return own_part(ctx)[int(np.flatnonzero(np.all(ctx.candidates.index == vp.index, axis=1))[0])]
    greedy = select_viewpoint(half_map, pose, R, ALPHA, [mate], params=params, strategy="uncoordinated")
    shared = select_viewpoint(half_map, pose, R, ALPHA, [mate], params=params, strategy="partitioned")
    assert not own(greedy) and own(shared)
