"""The survey controller: a done robot keeps reading the bus and wakes when it has work; points on
teammates' bodies never enter its map."""
import itertools

import numpy as np
import pytest

from entromap import VoxelMap
from entromap.agent import AgentParams, SurveyController
from entromap.body import RobotBody
from entromap.explore import ExploreParams, Pose, select_viewpoint
from entromap.explore.useful import MeasurementBatch
from entromap.geometry import unpack_keys
from entromap.messages import Message, ViewpointAnnouncement, WayRequest

from explore_maps import EPS, SENSOR_Z, corridor_map, explore_columns

HERE = Pose([0.55, 0.65, SENSOR_Z])


def column_batch(m: VoxelMap, i: int, j: int) -> MeasurementBatch:
    """A teammate's batch exploring column (i, j) top to bottom, as :func:`explore_columns` does."""
    x, y = (i + 0.5) * EPS, (j + 0.5) * EPS
    rays = np.repeat(np.array([[x, y, 0.01], [x, y, 0.69]]), m.model.rays_per_scan, axis=0)
    return MeasurementBatch(np.array([x, y, SENSOR_Z]), rays)


def make_done(agent: SurveyController) -> None:
    """Select from a pose that never observes the frontier until the robot gives up on it."""
    for _ in range(50):
        agent.select_next(HERE)
        if agent.done:
            return
    raise AssertionError("the robot never became done")


def test_a_done_robot_keeps_integrating_its_teammates_batches_and_wakes_for_new_frontier():
    m = corridor_map(explored_to=30)
    agent = SurveyController(0, m, RobotBody(), strategy="coordinated")
    make_done(agent)
    assert agent.select_next(HERE) == (None, None)               # still nothing to do, and nothing to say
    given_up = set(agent.unseeable)
    before = len(m)
    for i in range(30, 45):                                      # a teammate explores the next 1.5 m
        for j in range(12):
            agent.receive(Message(1, 100.0, column_batch(m, i, j)))
    assert len(m) > before                                      # the done robot's map did not freeze
    vp, announcement = agent.select_next(HERE)
    assert not agent.done and vp is not None and vp.path is not None
    assert announcement is not None and announcement.pose.position == pytest.approx(vp.position)
    seen = m.grid.centre(unpack_keys(vp.targets))
    assert np.allclose(seen[:, 0], 4.55)                         # the new frontier, past the teammate's batches
    assert given_up.isdisjoint(vp.targets.tolist())


def test_a_done_robot_stays_done_when_its_teammates_batches_add_no_frontier():
    m = corridor_map(explored_to=30)
    agent = SurveyController(0, m, RobotBody(), strategy="coordinated")
    make_done(agent)
    before = m.entropy()
    for i in range(30):                                          # the whole explored part once more,
        for j in range(12):                                      # evenly: no gradient, no new frontier
            agent.receive(Message(1, 100.0, column_batch(m, i, j)))
    assert m.entropy() < before
    assert agent.select_next(HERE) == (None, None) and agent.done


def announce(agent, sender, base_xy, sensor_z=SENSOR_Z, radius=0.2):
    pose = Pose([base_xy[0] + 0.1, base_xy[1], sensor_z])
    agent.receive(Message(sender, 0.0, ViewpointAnnouncement(pose, 1.5, 0.5, radius, tuple(base_xy))))


FAR = np.array([0.05, 0.6, 0.3])      # a sensor far from every body


def cut_mask(agent, pts):
    return agent.cut_at_team_bodies(pts, FAR)[1]


def test_rays_to_a_teammates_body_are_cut_up_to_its_sensor_with_the_margin():
    agent = SurveyController(0, VoxelMap(EPS, 128), RobotBody(), params=AgentParams(teammate_margin_m=0.05), strategy="coordinated")
    announce(agent, 1, (2.0, 0.6))                              # radius 0.2, sensor at 0.35 m
    pts = np.array([[2.24, 0.6, 0.2],       # 0.24 m from its axis: inside radius + margin
                    [2.26, 0.6, 0.2],       # 0.26 m: outside
                    [2.0, 0.6, 0.39],       # just above its sensor, within the margin
                    [2.0, 0.6, 0.45],       # above its sensor: a shelf over the robot, say
                    [1.0, 0.6, 0.2]])       # nowhere near it
    np.testing.assert_array_equal(cut_mask(agent, pts), [True, False, True, False, False])


def test_a_teammates_new_announcement_moves_the_body_that_cuts_rays():
    agent = SurveyController(0, VoxelMap(EPS, 128), RobotBody(), strategy="coordinated")
    announce(agent, 1, (2.0, 0.6))
    announce(agent, 1, (3.0, 0.6))                              # it has moved on
    pts = np.array([[2.0, 0.6, 0.2], [3.0, 0.6, 0.2]])
    np.testing.assert_array_equal(cut_mask(agent, pts), [False, True])


def test_rays_to_a_teammates_way_to_its_announced_viewpoint_are_cut():
    agent = SurveyController(0, VoxelMap(EPS, 128), RobotBody(), strategy="coordinated")
    mate = Pose([3.1, 0.6, SENSOR_Z])                           # its base will stand at (3.0, 0.6)
    agent.receive(Message(1, 0.0, ViewpointAnnouncement(mate, 1.5, 0.5, 0.2, (2.0, 0.6))))
    pts = np.array([[2.5, 0.6, 0.2],        # on its way there
                    [3.0, 0.6, 0.2],        # where it goes
                    [2.5, 0.95, 0.2],       # 0.35 m beside its way
                    [3.4, 0.6, 0.2]])       # beyond where it goes
    np.testing.assert_array_equal(cut_mask(agent, pts), [True, True, False, False])


def test_a_teammates_scan_of_the_robot_leaves_no_obstacle_where_it_stands():
    agent = SurveyController(0, corridor_map(), RobotBody(), strategy="coordinated")
    vp, _ = agent.select_next(HERE)
    base = vp.path.waypoints[0]
    pts = np.array([[*base, 0.3], [base[0], base[1] + 0.4, 0.3], [*base, 0.6]])   # on it, beside it, above it
    np.testing.assert_array_equal(cut_mask(agent, pts), [True, False, False])


def hits_on(point, n=5):
    return np.repeat(np.asarray(point, dtype=float)[None], n, axis=0)


def test_a_delivery_received_at_once_leaves_what_its_messages_one_by_one_would():
    # A batch that sees robot 2, robot 2's announcement, then the same batch again: the first is
    # mapped as an obstacle, the second is cut at the body announced before it, whether the robot
    # takes the delivery message by message or all at once.
    body = np.array([2.05, 0.65, 0.25])
    origin = Pose([0.55, 0.65, 0.25])
    batch = Message(1, 0.0, MeasurementBatch(origin.position, hits_on(body)))
    mate = Pose([body[0] + 0.1, body[1], SENSOR_Z])
    delivery = [batch, Message(2, 0.0, ViewpointAnnouncement(mate, 1.5, 0.5, 0.2, tuple(body[:2]))), batch]
    agents = [SurveyController(0, VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 1.2, 0.7))), RobotBody()) for _ in range(2)]
    for message in delivery:
        agents[0].receive(message)
    agents[1].receive_all(delivery)
    one, all_ = (a.map.arrays() for a in agents)
    assert one.keys() == all_.keys() and all(np.array_equal(one[k], all_[k]) for k in one)
    assert agents[1].teammates.keys() == {2}
    once = SurveyController(0, VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 1.2, 0.7))), RobotBody())
    once.receive_all([batch])
    assert agents[1].map.expected_coverage(body[None])[0] == once.map.expected_coverage(body[None])[0] > 0.5


@pytest.mark.parametrize("via", ["own batch", "teammate's batch"])
def test_a_teammate_seen_in_a_batch_does_not_become_an_obstacle_in_the_map(via):
    body = np.array([2.05, 0.65, 0.25])
    maps = {}
    for mate_announced in (False, True):
        agent = SurveyController(0, VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 1.2, 0.7))), RobotBody(), strategy="coordinated")
        if mate_announced:
            announce(agent, 2, tuple(body[:2]))
        origin = Pose([0.55, 0.65, 0.25])
        if via == "own batch":
            agent.integrate_batch(hits_on(body), origin)
        else:                                                    # robot 1 saw robot 2
            agent.receive(Message(1, 0.0, MeasurementBatch(origin.position, hits_on(body))))
        maps[mate_announced] = agent.map
    assert maps[False].expected_coverage(body[None])[0] > 0.5   # without the announcement: an obstacle
    assert maps[True].expected_coverage(body[None])[0] == 0.5   # with it: the body is left unobserved,
    before = np.array([[1.55, 0.65, 0.25]])                      # and the free space before it is kept
    assert maps[True].expected_coverage(before)[0] < 0.5
    assert maps[True].expected_coverage(before)[0] == pytest.approx(maps[False].expected_coverage(before)[0])


def test_a_swept_body_covers_its_whole_segment_and_a_standing_one_its_disc():
    from entromap.geometry import outside_swept_bodies, standing_sweeps
    pts = np.array([[0.0, 0.0, 0.1], [1.0, 0.1, 0.1], [2.0, 0.0, 0.1], [2.3, 0.0, 0.1], [1.0, 0.3, 0.1],
                    [1.0, 0.0, 0.5]])
    keep = outside_swept_bodies(pts, [((0.0, 0.0), (2.0, 0.0), 0.2, 0.4)])
    np.testing.assert_array_equal(keep, [False, False, False, True, True, True])
    np.testing.assert_array_equal(outside_swept_bodies(pts, standing_sweeps([((1.0, 0.0), 0.2, 0.4)])),
                                  [True, False, True, True, True, True])


def test_bodies_beside_the_points_are_left_out_without_changing_which_points_they_hold():
    from entromap.geometry import _outside_swept, outside_swept_bodies
    rng = np.random.default_rng(4)
    sweeps = [(rng.uniform(0, 10, 2), rng.uniform(0, 10, 2), rng.uniform(0.1, 0.5), 0.4) for _ in range(30)]
    table = np.array([(*a, *b, r, top) for a, b, r, top in sweeps])
    for _ in range(20):
        pts = rng.uniform(0, 1, (200, 3)) * [3, 3, 0.6] + [*rng.uniform(0, 8, 2), 0.0]
        np.testing.assert_array_equal(outside_swept_bodies(pts, sweeps), _outside_swept(pts, table))


def test_a_receiver_cuts_at_a_table_of_its_bodies_as_at_their_list():
    from entromap.geometry import cut_at_swept_bodies, sweep_table
    rng = np.random.default_rng(5)
    sweeps = [(rng.uniform(0, 4, 2), rng.uniform(0, 4, 2), rng.uniform(0.1, 0.5), 0.4) for _ in range(12)]
    table = sweep_table(sweeps)
    assert sweep_table(table) is table
    origin = np.array([2.0, 2.0, 0.3])
    pts = origin + rng.normal(size=(300, 3)) * [1.5, 1.5, 0.2]
    by_list, by_table = cut_at_swept_bodies(pts, origin, sweeps), cut_at_swept_bodies(pts, origin, table)
    assert by_list[1].any() and not by_list[1].all()
    for a, b in zip(by_list, by_table):
        np.testing.assert_array_equal(a, b)


def test_a_ray_into_a_body_is_cut_where_it_enters():
    from entromap.geometry import cut_at_swept_bodies, standing_sweeps
    pts = np.array([[1.0, 0.0, 0.1], [1.0, 0.5, 0.1]])            # into the body; beside it
    ends, cut = cut_at_swept_bodies(pts, [0.0, 0.0, 0.1], standing_sweeps([((1.0, 0.0), 0.2, 0.4)]))
    np.testing.assert_array_equal(cut, [True, False])
    np.testing.assert_allclose(ends, [[0.8, 0.0, 0.1], [1.0, 0.5, 0.1]], atol=1e-5)
    assert ends[0, 0] < 0.8                                       # just before the body, not in it


def test_a_return_the_noise_put_short_of_a_body_is_cut_there_and_one_farther_off_is_kept():
    from entromap.geometry import cut_at_swept_bodies, standing_sweeps
    body = standing_sweeps([((2.0, 0.0), 0.2, 0.4)])              # near side at x = 1.8 m, 1.8 m away
    pts = np.array([[1.75, 0.0, 0.1],       # 0.05 m short: within 0.02 x 1.75^2 = 0.061 m of slack
                    [1.70, 0.0, 0.1],       # 0.10 m short: beyond its 0.058 m
                    [2.10, 0.0, 0.1],       # in the body: cut at its entry, slack or not
                    [2.30, 0.0, 0.1]])      # past it: beside the body's far side, a surface behind it
    ends, cut = cut_at_swept_bodies(pts, [0.0, 0.0, 0.1], body, slack_per_m2=0.02)
    np.testing.assert_array_equal(cut, [True, False, True, False])
    np.testing.assert_allclose(ends[[0, 1, 3]], pts[[0, 1, 3]])    # a return short of it ends where it did
    assert 1.79 < ends[2, 0] < 1.8
    plain_ends, plain_cut = cut_at_swept_bodies(pts, [0.0, 0.0, 0.1], body)
    np.testing.assert_array_equal(plain_cut, [False, False, True, False])
    np.testing.assert_array_equal(plain_ends[2], ends[2])


def test_a_teammate_scanned_from_afar_leaves_no_noise_in_front_of_it():
    # σ(z) grows with the range squared: 2σ at 2.5 m is 0.25 m, 0.125 m with half the noise
    agent = SurveyController(0, VoxelMap(EPS, 128), RobotBody(), strategy="coordinated")
    announce(agent, 1, (2.75, 0.6))                              # near side 2.5 m from FAR along +x
    short = np.array([[2.35, 0.6, 0.2]])                         # 0.2 m in front of it
    assert agent.params.teammate_slack_per_m2 == pytest.approx(0.04)
    assert cut_mask(agent, short)[0]
    half = SurveyController(0, VoxelMap(EPS, 128), RobotBody(), params=AgentParams(range_noise_per_m2=0.01),
                            strategy="coordinated")
    announce(half, 1, (2.75, 0.6))
    assert not cut_mask(half, short)[0]


def pocket_map() -> VoxelMap:
    """A 6 x 2 m room explored to x = 3 m, a robot's pocket at its south-west corner: a wall along
    x = 0.8 m from y = 0 to 1.6 m and crates along y = 1.5 m, leaving a 0.5 m way out north between
    them (the 0.41 m body fits, not with the planner's 0.1 m margin each side), from which the
    frontier at x = 3 m is out of sight."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (6.0, 2.0, 0.7)))
    explore_columns(m, [(i, j) for i in range(30) for j in range(20)])
    solid = [(8, j) for j in range(16)] + [(i, 15) for i in (0, 6, 7)]          # the pocket's sides
    for _ in range(3):
        for (i, j), z in itertools.product(solid, (0.15, 0.25, 0.35, 0.45, 0.55)):
            x, y = (i + 0.5) * EPS, (j + 0.5) * EPS
            origin = [0.3, y, z] if i == 8 else [x, y - 0.3, z]
            m.integrate(np.repeat([[x, y, z]], m.model.rays_per_scan, axis=0), origin)
    return m


def test_a_robot_in_a_pocket_it_fits_out_of_only_without_the_margin_squeezes_out():
    m = pocket_map()
    pose = Pose([0.5, 0.5, SENSOR_Z])
    agent = SurveyController(0, m, RobotBody(), strategy="nearest-frontier")     # work only at the frontier
    tight = select_viewpoint(m, pose, 1.0, 0.5, body=RobotBody(), strategy="nearest-frontier",
                             sensor_range=agent.params.max_range_m)
    assert tight is None or tight.path is None                                   # the margin shuts it in
    agent.r, agent.alpha = 1.0, 0.5
    vp, _ = agent.select_next(pose)
    assert not agent.done and vp is not None and vp.path.waypoints[:, 1].max() > 1.6       # out through the gap


def test_a_single_noisy_return_in_the_only_gap_out_does_not_shut_a_robot_in():
    # The pocket's way north is 0.7 m wide (x = 0.1-0.8 m), room for the body and its margin, but
    # one ray returned from a voxel in its middle, low in the body's band, where the camera does not
    # look from close by: to the planner the gap is two 0.3 m halves.
    m = VoxelMap(EPS, 128, ((0, 0, 0), (6.0, 2.0, 0.7)))
    explore_columns(m, [(i, j) for i in range(30) for j in range(20)])
    solid = [(8, j) for j in range(16)] + [(0, 15)]
    for _ in range(3):
        for (i, j), z in itertools.product(solid, (0.15, 0.25, 0.35, 0.45, 0.55)):
            x, y = (i + 0.5) * EPS, (j + 0.5) * EPS
            m.integrate(np.repeat([[x, y, z]], m.model.rays_per_scan, axis=0), [x - 0.3, y, z])
    speck = [0.45, 1.55, 0.15]
    m.integrate(np.array([speck]), [0.45, 1.0, 0.15])
    at = np.all(np.isclose(m.grid.centre(m.observed_indices()), speck), axis=1)
    assert m.observed_covered()[at] and m.observed_counts()[at, 0] == 1          # one return, believed covered
    pose = Pose([0.5, 0.5, SENSOR_Z])
    for tight in (ExploreParams(), ExploreParams(standoff_m=0.0)):
        shut = select_viewpoint(m, pose, 1.0, 0.5, body=RobotBody(), strategy="nearest-frontier", params=tight,
                                avoid_teammates=False, sensor_range=AgentParams().max_range_m)
        assert shut is None or shut.path is None                                 # the speck shuts it in
    agent = SurveyController(0, m, RobotBody(), strategy="nearest-frontier")
    agent.r, agent.alpha = 1.0, 0.5
    vp, _ = agent.select_next(pose)
    assert not agent.done and vp.path.waypoints[:, 1].max() > 1.6                # out past the speck
    w = vp.path.waypoints
    along = np.concatenate([a + np.linspace(0, 1, 50)[:, None] * (b - a) for a, b in zip(w[:-1], w[1:])])
    assert np.hypot(*(along - speck[:2]).T).min() < agent.body.radius_m          # through where it lies


def test_the_planner_keeps_as_far_from_a_sonar_echo_as_the_platform_stopped():
    # The platform stopped at its start with an echo ahead, towards the frontier: the planner must
    # keep the base at least as far from the echo from then on, or it would choose, again and again,
    # a way the platform refuses to drive.
    agent = SurveyController(0, corridor_map(explored_to=30), RobotBody(), strategy="coordinated")
    start = agent.body.base_of(HERE.position, HERE.yaw)[:2]
    echo = start + np.array([0.4, 0.0])
    agent.note_obstacle(echo, start)
    vp, _ = agent.select_next(HERE)
    w = vp.path.waypoints
    along = np.concatenate([a + np.linspace(0, 1, 50)[:, None] * (b - a) for a, b in zip(w[:-1], w[1:])])
    assert np.linalg.norm(along - echo, axis=1).min() >= 0.4 - EPS / 2
    agent.note_obstacle(echo + 0.01, None)                        # the same echo, ranged again: the disc stays
    assert len(agent.obstacles) == 1 and agent.obstacles[0].radius_m == pytest.approx(0.4 - agent.body.radius_m)


def test_sonar_memory_is_forgotten_before_giving_up():
    # A remembered echo walls off the corridor short of the frontier (beyond the sensor's 4 m): rather
    # than give up, the robot forgets it and drives on.
    from entromap.navigation import Obstacle
    agent = SurveyController(0, corridor_map(explored_to=50), RobotBody(), strategy="coordinated")
    agent.obstacles = [Obstacle((1.5, 0.6), 0.6)]
    vp, _ = agent.select_next(HERE)
    assert vp is not None and not agent.done and agent.obstacles == []


def test_a_way_nearer_an_echo_than_the_platform_stopped_is_refused():
    # A spot nearer an echo beside the robot than where its sonars just stopped it is refused; once
    # they stopped it there twice, so is any way nearer it (a way past it sideways may be clear, once).
    # A way round it or away from it never is.
    from entromap.navigation import Obstacle
    from entromap.navigation.echoes import EchoMemory
    body = RobotBody()
    memory = EchoMemory(body.radius_m, EPS)
    start = np.array([0.5, 0.6])
    echo = (start[0] + 0.4, start[1])
    memory.note(echo, start)
    assert memory.obstacles == [Obstacle(echo, 0.4 - body.radius_m)]
    beside = body.radius_m + 0.1 + EPS

    def refused(*legs):
        return memory.refused(start, start + np.array(legs), beside)
    grazing, away, round_it = [(0.4, 0.15), (0.9, 0.0)], [(-0.5, 0.0)], [(0.0, 0.5), (0.9, 0.5), (0.9, 0.0)]
    assert refused((0.1, 0.0)) and not refused(*grazing)
    memory.note(echo, start)
    assert memory.stops_at(echo) == 2 and len(memory.obstacles) == 1
    assert refused((0.1, 0.0)) and refused(*grazing)
    assert not refused(*round_it) and not refused(*away)
    memory.obstacles = []                                     # forgotten: nothing is refused, the stops stay
    assert not refused((0.1, 0.0)) and memory.stops_at(echo) == 2


def test_a_refused_choice_is_traced_as_refused_with_where_it_was():
    from entromap.explore.trace import REFUSED, SelectionTrace
    agent = SurveyController(0, corridor_map(explored_to=50), RobotBody(), strategy="coordinated")
    start = agent.body.base_of(HERE.position, HERE.yaw)[:2]
    for _ in range(2):                          # stopped twice at an echo that walls the corridor off
        agent.note_obstacle((start[0] + 0.6, start[1]), start)
    trace = SelectionTrace()
    vp, _ = agent.select_next(HERE, trace)
    assert vp is None and agent.done
    assert trace.reason == REFUSED
    assert trace.row(0.0, 0)[4] > start[0]                      # the refused spot, past the echo


def test_with_no_margin_a_robot_goes_round_a_remembered_echo_before_it_forgets_the_echo():
    from entromap.geometry import distance_to_segment
    from entromap.navigation import Obstacle
    agent = SurveyController(0, corridor_map(explored_to=50), RobotBody(), strategy="coordinated")
    start = agent.body.base_of(HERE.position, HERE.yaw)[:2]
    echo = Obstacle((start[0] + 0.4, start[1]), 0.4 - agent.body.radius_m)    # leaves a gap only with no margin
    agent.obstacles = [echo]
    vp, _ = agent.select_next(HERE)
    assert vp is not None and agent.obstacles == [echo]
    way = np.vstack([start, vp.path.waypoints[1:]])
    nearest = min(distance_to_segment(np.reshape(echo.xy, (1, 2)), a, b)[0] for a, b in zip(way[:-1], way[1:]))
    assert nearest >= 0.4 - np.sqrt(2) * EPS        # round it, to within a cell of the planner's grid


@pytest.mark.parametrize("memory, teammate, selections", [(False, False, 3), (True, False, 5), (False, True, 4),
                                                          (True, True, 6)])
def test_a_robot_with_nowhere_to_go_tries_each_distinct_rung_once(memory, teammate, selections, monkeypatch):
    # Rungs alike in what they plan round choose alike: with no sonar memory to forget, forgetting it
    # is the same selection, and so is avoiding teammates when there are none.
    import entromap.agent
    from entromap.navigation import Obstacle
    agent = SurveyController(0, corridor_map(explored_to=60), RobotBody(), strategy="coordinated")
    if memory:
        agent.obstacles = [Obstacle((4.0, 0.6), 0.1)]
    if teammate:
        agent.receive(Message(1, 0.0, ViewpointAnnouncement(Pose([5.0, 0.6, SENSOR_Z]), 1.0, 0.5, 0.2, (5.0, 0.6))))
    made = []                        # what each selection planned round, and with which parameters
    select = entromap.agent.select_viewpoint

    def counted(*a, **k):
        planner = k["planner"]
        made.append((tuple(planner.obstacles), tuple(planner.team_discs), k["params"]))
        return select(*a, **k)
    monkeypatch.setattr(entromap.agent, "select_viewpoint", counted)
    vp, _ = agent.select_next(HERE)
    assert vp is None and agent.done
    assert len(made) == selections and len(set(made)) == selections


def _off_the_way(vp, route, reach) -> float:
    """How far the viewpoint's base stands from the polyline ``route``, m."""
    from entromap.geometry import distance_to_segment
    base = vp.path.waypoints[-1:]
    return min(float(distance_to_segment(base, a, b)[0]) for a, b in zip(route[:-1], route[1:]))


def test_a_robot_keeps_its_base_off_the_way_a_teammate_asked_for_until_the_request_expires():
    m = corridor_map(explored_to=30)
    route = np.array([[0.2, 0.65], [1.8, 0.65]])                # a teammate's way past the robot
    reach = 0.2 + RobotBody().radius_m + ExploreParams().standoff_m
    alone = SurveyController(0, m, RobotBody()).select_next(HERE, time_s=10.0)[0]
    assert _off_the_way(alone, route, reach) < reach              # unasked, it would stand on that way
    agent = SurveyController(0, m, RobotBody())
    agent.receive(Message(1, 10.0, WayRequest(route, 0.2)))
    vp, _ = agent.select_next(HERE, time_s=12.0)
    assert _off_the_way(vp, route, reach) >= reach - 1e-9         # it leaves the way, exploring on
    later, _ = agent.select_next(HERE, time_s=10.0 + AgentParams().make_way_s + 1.0)
    assert not agent.ways and later.position == pytest.approx(alone.position)


def test_a_robot_with_nothing_left_to_see_steps_off_a_way_a_teammate_asked_for():
    agent = SurveyController(0, corridor_map(explored_to=60), RobotBody(), strategy="nearest-frontier")
    pose = Pose([1.05, 0.6, SENSOR_Z])
    assert agent.select_next(pose, time_s=0.0)[0] is None and agent.done         # the corridor is mapped
    route = np.array([[1.0, 0.2], [1.0, 1.0]])                   # a teammate's way across, through its spot
    reach = 0.2 + RobotBody().radius_m + ExploreParams().standoff_m
    agent.receive(Message(1, 1.0, WayRequest(route, 0.2)))
    vp, announced = agent.select_next(pose, time_s=2.0)
    assert not agent.done and vp.terms["step_aside"] == 1.0
    assert reach <= _off_the_way(vp, route, reach) < reach + 2 * EPS              # just off the way
    assert announced.pose.position == pytest.approx(vp.position)
    again, standing = agent.select_next(vp.pose, time_s=3.0)                    # off it, it stays
    assert again is None and agent.done and standing.position == pytest.approx(tuple(vp.path.waypoints[-1]))
    far = SurveyController(0, corridor_map(explored_to=60), RobotBody(), strategy="nearest-frontier")
    far.receive(Message(1, 1.0, WayRequest(np.array([[4.0, 0.2], [4.0, 1.0]]), 0.2)))
    assert far.select_next(pose, time_s=2.0)[0] is None and far.done             # on no way: it stays


def test_a_robot_stopped_by_a_teammate_asks_to_keep_clear_of_the_route_it_is_on():
    agent = SurveyController(0, corridor_map(explored_to=30), RobotBody())
    assert agent.way_blocked() is None                            # no route yet
    agent.receive(Message(1, 0.0, WayRequest(np.array([[0.2, 0.65], [1.8, 0.65]]), 0.2)))
    vp, _ = agent.select_next(HERE)                               # off that way: a drive
    request = agent.way_blocked()
    assert np.allclose(request.route[1:], vp.path.waypoints[1:]) and request.body_radius == RobotBody().radius_m
    quiet = SurveyController(0, corridor_map(explored_to=30), RobotBody(), params=AgentParams(make_way_s=0.0))
    quiet.select_next(HERE)
    quiet.receive(Message(1, 0.0, request))
    assert quiet.way_blocked() is None and not quiet.ways
