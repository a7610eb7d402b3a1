"""λ over the teammates' ways and announced views (information-rate-paths)."""
import numpy as np
import pytest

from entromap.explore import Pose, Teammate, select_viewpoint
from entromap.explore.baselines import rebuilt
from entromap.explore.context import SelectionContext
from entromap.explore.routes import ROUTE_SPACING, route_poses, route_visible

from explore_maps import SENSOR_Z, context_through_teammates, corridor_map

R, ALPHA = 1.5, 0.5
ME = Pose([1.5, 0.6, SENSOR_Z])
# a teammate that stood at the corridor's start and announced a view of its wall near the frontier
# (x = 3 m): its own view holds nothing unexplored, its way runs along the corridor into the frontier
DRIVER = Teammate(Pose([2.7, 0.3, SENSOR_Z], yaw=-np.pi / 2), R, ALPHA, position=np.array([0.4, 0.6]))


@pytest.fixture(scope="module")
def corridor():
    return corridor_map(explored_to=30)


def context(m, mates) -> SelectionContext:
    return rebuilt(context_through_teammates(m, ME, R, ALPHA, mates))


def test_poses_follow_the_way_gazing_along_it(corridor):
    ctx = context(corridor, [DRIVER])
    poses = route_poses(ctx, DRIVER, ctx.planner.traversability(ctx.planner.obstacles))
    positions = np.array([p for p, _ in poses])
    gazes = np.array([g for _, g in poses])
    goal = ctx.body.base_of(DRIVER.pose.position, DRIVER.pose.yaw)
    way = np.linalg.norm(goal - DRIVER.position)
    assert len(poses) == int(np.ceil(way / (ROUTE_SPACING * R)))
    np.testing.assert_allclose(np.linalg.norm(np.diff(positions[:, :2], axis=0), axis=1), ROUTE_SPACING * R, atol=0.05)
    assert np.all(gazes[:, 0] > 0.95) and np.all(positions[:, 2] == SENSOR_Z)


def test_the_teams_map_grows_by_what_a_driving_teammate_faces(corridor):
    alone, driving = context(corridor, []), context(corridor, [DRIVER])
    assert not route_visible(alone).any()
    seen = route_visible(driving)
    assert np.all(seen[driving.team_visible]) and seen.sum() > 10 * driving.team_visible.sum()
    assert seen[~driving.observed].any()                       # the unexplored corridor ahead of its way


def test_a_robot_leaves_to_its_teammate_the_frontier_it_drives_into(corridor):
    rate, paths = (select_viewpoint(corridor, ME, R, ALPHA, [DRIVER], strategy=s, avoid_teammates=False)
                   for s in ("information-rate", "information-rate-paths"))
    assert rate.terms["lambda"] == 1.0 and rate.gaze[0] > 0.9      # its announced view alone: no discount
    assert paths.terms["lambda"] < 1.0
    assert paths.terms["information"] * paths.terms["lambda"] < rate.terms["information"]
    assert not np.array_equal(paths.position, rate.position)
