"""The team assigned distinct views on path cost (Burgard et al. 2005), and its uncoordinated twin."""
import numpy as np
import pytest

from entromap.explore import Pose, Teammate, select_viewpoint
from entromap.explore.assignment import SEPARATION, own_target

from explore_maps import SENSOR_Z, corridor_map

R, ALPHA = 1.5, 0.5
PAIR = ((0.65, 0.65), (1.35, 1.35))     # the quadrant map's explored corner: both best see y = 2 m's frontier


def blind(xy) -> Teammate:
    """A teammate standing at ``xy`` that announced no view worth the name: only its place counts."""
    return Teammate(Pose([*xy, SENSOR_Z]), 0.05, ALPHA)


def centre(vp) -> np.ndarray:
    """The centre of a view's cone, half the range along its gaze."""
    return vp.position + 0.5 * R * vp.gaze


@pytest.fixture(scope="module")
def corridor():
    return corridor_map(explored_to=30)


@pytest.fixture(scope="module")
def choices(quadrant_map):
    """Each robot of the pair choosing at once, the other its teammate, per strategy."""
    (a, b) = PAIR
    return {s: [select_viewpoint(quadrant_map, Pose([*me, SENSOR_Z]), R, ALPHA, [blind(mate)], strategy=s)
                for me, mate in ((a, b), (b, a))]
            for s in ("information-rate-uncoordinated", "information-rate", "information-rate-assigned")}


def test_two_robots_whose_best_views_overlap_are_assigned_views_apart(choices):
    for strategy in ("information-rate-uncoordinated", "information-rate"):    # λ has nothing to go on
        a, b = choices[strategy]
        assert np.linalg.norm(centre(a) - centre(b)) <= SEPARATION * R
    a, b = choices["information-rate-assigned"]
    assert np.linalg.norm(centre(a) - centre(b)) > SEPARATION * R
    assert a.gaze @ [0, 1, 0] > 0.8 and b.gaze @ [0, 1, 0] > 0.8            # both still at the frontier
    best = choices["information-rate-uncoordinated"]
    assert any(np.array_equal(vp.position, own.position) for vp, own in zip((a, b), best))   # one keeps its own


def test_a_robot_alone_chooses_as_information_rate(corridor):
    pose = Pose([1.55, 0.35, SENSOR_Z])
    alone = select_viewpoint(corridor, pose, R, ALPHA, strategy="information-rate-assigned")
    rate = select_viewpoint(corridor, pose, R, ALPHA, strategy="information-rate")
    assert np.array_equal(alone.position, rate.position) and np.array_equal(alone.gaze, rate.gaze)
    assert alone.utility == rate.utility


def test_the_twin_ignores_what_the_teammates_announced(corridor):
    pose = Pose([1.55, 0.35, SENSOR_Z])
    best = select_viewpoint(corridor, pose, R, ALPHA, strategy="information-rate-uncoordinated")
    # a teammate announced this robot's best view, or stands there looking at nothing
    looking, standing = Teammate(best.pose, R, ALPHA), Teammate(best.pose, 0.05, ALPHA)
    twin, twin_blind, uncoordinated = (
        select_viewpoint(corridor, pose, R, ALPHA, [mate], strategy=s)
        for mate, s in ((looking, "information-rate-assigned-uncoordinated"),
                        (standing, "information-rate-assigned-uncoordinated"),
                        (looking, "information-rate-uncoordinated")))
    for other in (twin_blind, uncoordinated):
        assert np.array_equal(twin.position, other.position) and np.array_equal(twin.gaze, other.gaze)
    assert twin.terms["lambda"] == twin.terms["eta"] == 1.0
    assigned = select_viewpoint(corridor, pose, R, ALPHA, [looking], strategy="information-rate-assigned")
    assert np.linalg.norm(centre(assigned) - centre(best)) > SEPARATION * R    # the teammate has it


def test_the_assignment_maximises_the_teams_gain_not_the_robots():
    worth = np.array([[0.4, 0.3],        # this robot: best at target 0
                      [0.5, 0.1]])       # its teammate: much better at 0, poor at 1
    assert own_target(worth, np.array([0, 1])) == 1 == own_target(worth, np.array([1, 0]))


def test_ties_fall_alike_for_every_robot_of_the_team():
    tie = np.ones((2, 2))
    # the same team in the same order: robot 0 of one robot's rows is robot 1 of the other's
    assert own_target(tie, np.array([0, 1])) != own_target(tie, np.array([1, 0]))


def test_a_robot_left_without_a_target_is_not_left_idle():
    crowd = np.array([[0.3], [0.9]])                   # one target, the teammate's in the assignment
    assert own_target(crowd, np.arange(2)) == 0
