"""MinPos (Bautin et al. 2012) over information-rate's views: a view's rank is the number of
teammates that reach it before the robot does, and the robot takes a view of least rank."""
import numpy as np
import pytest

from entromap.explore import ExploreParams, Pose, Teammate, select_viewpoint
from entromap.explore.baselines import rebuilt, scan_gain, score_views
from entromap.explore.context import SelectionContext
from entromap.explore.minpos import least_rank_view, teammate_arrival, view_ranks

from explore_maps import SENSOR_Z, context_through_teammates

R, ALPHA = 1.5, 0.5
ME = Pose([0.5, 0.5, SENSOR_Z])


def mate_at(xy, stood=None) -> Teammate:
    """A teammate that announced a view at ``xy`` gazing −y (into the explored corner, so λ and η have
    nothing from it), from where its base stood (``stood``; by default under the view)."""
    pose = Pose([*xy, SENSOR_Z], yaw=-np.pi / 2)
    return Teammate(pose, R, ALPHA, position=None if stood is None else np.array(stood))


def whole(quadrant_map, mates) -> SelectionContext:
    return rebuilt(context_through_teammates(quadrant_map, ME, R, ALPHA, mates), whole_map=True)


def test_a_teammate_reaches_a_view_after_its_drive_and_acquisition(quadrant_map):
    stood, goal = (0.6, 3.0), (1.8, 3.0)
    ctx = whole(quadrant_map, [mate_at(goal, stood)])
    base = ctx.body.base_of(ctx.teammates[0].pose.position, ctx.teammates[0].pose.yaw)
    travel = np.array([[0.0, 2.0]])
    arrival = teammate_arrival(ctx, travel)
    rest = np.linalg.norm(base - stood)
    np.testing.assert_allclose(arrival, travel + rest + ExploreParams().rate_distance_m)


def test_views_a_teammate_reaches_first_rank_above_the_robots_own(quadrant_map):
    ctx = whole(quadrant_map, [mate_at((1.9, 0.3))])       # beside the x = 2 m frontier, far from the robot
    views = score_views(ctx, scan_gain)
    rank, own = view_ranks(ctx, views)
    centres = ctx.candidates.centres[views.which]
    by_mate = np.linalg.norm(centres[:, :2] - [1.9, 0.5], axis=1) < 0.3
    by_me = np.linalg.norm(centres[:, :2] - ME.position[:2], axis=1) < 0.3
    assert by_mate.any() and by_me.any()
    assert np.all(rank[by_me] == 0) and rank[by_mate].mean() > 0.5     # its acquisition there delays it
    assert own[by_mate].min() > own[by_me].max()


def test_the_robot_takes_a_view_of_least_rank(quadrant_map):
    mates = [mate_at((1.9, 0.3)), mate_at((0.3, 1.9))]       # one at each frontier's near end
    ctx = whole(quadrant_map, mates)
    vp = least_rank_view(ctx)
    views = score_views(ctx, scan_gain)
    rank, _ = view_ranks(ctx, views)
    assert vp.terms["rank"] == rank[views.share >= views.gain.least_share].min()
    assert least_rank_view(ctx, only_rank=int(vp.terms["rank"]) + 1) is None
    # the choice in a mission: a view of that rank, the best rate among them
    chosen = select_viewpoint(quadrant_map, ME, R, ALPHA, mates, strategy="information-rate-minpos",
                              avoid_teammates=False)
    assert chosen.terms["rank"] <= vp.terms["rank"]


@pytest.mark.parametrize("strategy", ["information-rate-minpos", "information-rate-minpos-uncoordinated"])
def test_alone_it_chooses_as_information_rate(quadrant_map, strategy):
    own = select_viewpoint(quadrant_map, ME, R, ALPHA, strategy=strategy)
    rate = select_viewpoint(quadrant_map, ME, R, ALPHA, strategy="information-rate")
    np.testing.assert_array_equal(own.position, rate.position)
    np.testing.assert_array_equal(own.gaze, rate.gaze)
