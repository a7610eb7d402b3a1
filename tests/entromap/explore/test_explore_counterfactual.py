"""Did coordination change a choice: the choice without teammates and the terms that changed it."""
import numpy as np
import pytest

from entromap.explore import ExploreParams, Pose, Teammate, select_viewpoint
from entromap.explore.counterfactual import compare_alone, same_choice
from entromap.explore.trace import SELECTION_COLUMNS, SelectionTrace

R, ALPHA = 2.0, 0.5
STRAIGHT = ExploreParams(frontier_views="fallback", path="straight", kappa=0.0)
POSE = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)


def choices(m, mate, strategy="coordinated"):
    """``choose(team_terms)`` of the quadrant map's robot with one teammate."""
    def choose(terms):
        mates = [] if terms is None else [mate]
        return select_viewpoint(m, POSE, R, ALPHA, mates, params=STRAIGHT, strategy=strategy,
                                team_terms=() if terms is None else terms)
    return choose


def test_a_teammate_on_the_same_frontier_changes_the_choice_through_lambda(quadrant_map):
    alone = select_viewpoint(quadrant_map, POSE, R, ALPHA, params=STRAIGHT, strategy="coordinated")
    mate = Teammate(alone.pose, R, ALPHA, 0.205)                  # already looking there
    choose = choices(quadrant_map, mate)
    chosen = choose(("lambda", "eta", "rho"))
    c = compare_alone(chosen, choose, quadrant_map.voxel_size, STRAIGHT.gaze_directions, attribute=True)
    assert c.changed and same_choice(c.alone, alone, quadrant_map.voxel_size, 72)
    assert "lambda" in c.changed_by
    # the teammate seen by no term is no teammate: the same choice as alone
    assert same_choice(choose(()), alone, quadrant_map.voxel_size, 72)
    # without asking, no attribution
    assert compare_alone(chosen, choose, quadrant_map.voxel_size, 72).changed_by is None


def test_a_strategy_blind_to_teammates_views_is_not_changed(quadrant_map):
    alone = select_viewpoint(quadrant_map, POSE, R, ALPHA, params=STRAIGHT, strategy="coordinated")
    far = Teammate(Pose([3.5, 3.5, 0.35], yaw=0.0), R, ALPHA, 0.205)    # out of the way
    choose = choices(quadrant_map, far, "uncoordinated")
    c = compare_alone(choose(("lambda", "eta", "rho")), choose, quadrant_map.voxel_size, 72, attribute=True)
    assert not c.changed and c.changed_by == () and same_choice(c.alone, alone, quadrant_map.voxel_size, 72)


def test_same_choice_within_half_a_voxel_and_half_a_gaze_step(half_map):
    vp = select_viewpoint(half_map, Pose([1.0, 1.2, 0.35], yaw=0.0), R, ALPHA, params=STRAIGHT, strategy="coordinated")
    moved = lambda dx, dyaw: type(vp)(**{**vp.__dict__, "position": vp.position + [dx, 0, 0], "yaw": vp.yaw + dyaw})
    assert same_choice(vp, moved(0.04, 0.04), 0.1, 72)
    assert not same_choice(vp, moved(0.06, 0.0), 0.1, 72)
    assert not same_choice(vp, moved(0.0, 0.05), 0.1, 72)         # π/72 = 0.044 rad
    assert same_choice(vp, moved(0.0, 2 * np.pi), 0.1, 72)
    assert same_choice(None, None, 0.1, 72) and not same_choice(vp, None, 0.1, 72)


def test_the_trace_row_carries_the_choice_alone_and_what_changed_it(quadrant_map):
    alone = select_viewpoint(quadrant_map, POSE, R, ALPHA, params=STRAIGHT, strategy="coordinated")
    choose = choices(quadrant_map, Teammate(alone.pose, R, ALPHA, 0.205))
    trace = SelectionTrace()
    chosen = select_viewpoint(quadrant_map, POSE, R, ALPHA, [Teammate(alone.pose, R, ALPHA, 0.205)],
                              params=STRAIGHT, trace=trace, strategy="coordinated")
    trace.compare(compare_alone(chosen, choose, quadrant_map.voxel_size, 72, attribute=True))
    row = dict(zip(SELECTION_COLUMNS, trace.row(3.0, 1)))
    assert [row[f"alone_{c}"] for c in "xyz"] == pytest.approx(alone.position.tolist())
    assert row["alone_yaw"] == pytest.approx(alone.yaw)
    assert row["coordination_changed"] is True and "lambda" in row["changed_by"].split(";")
    trace.reset("coordinated", "eq33")
    assert trace.row(4.0, 1)[-6:] == [None] * 6                 # not compared: empty
