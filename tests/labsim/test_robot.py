"""The Scout body, its sensor geometry, sonar ring and platform control, and the simulation."""
import math

import numpy as np
from labsim.bullet import p
import pytest

from labsim.robot import MAX_ROBOTS, RobotParams, marker_colors, marker_hues, scout_footprint
from labsim.sim import Simulation
from labsim.world import load_world

QUIET = RobotParams(sonar_noise_std_m=0.0)

EMPTY = """\
bounds = [[0.0, 0.0, 0.0], [4.0, 4.0, 0.7]]
[room]
wall_height = 1.0
[[starts]]
x = 1.0
y = 2.0
[[starts]]
x = 3.0
y = 2.0
[[starts]]
x = 2.0
y = 3.3
"""

# A table whose top clears the robot, and two posts 0.3 m apart, narrower than the robot.
FURNISHED = EMPTY + """
[[objects]]
type = "urdf"
name = "table"
path = "{table}"
position = [2.0, 1.0, 0.0]
[[objects]]
type = "cylinder"
name = "post_a"
radius = 0.05
height = 0.6
position = [0.6, 3.2, 0.3]
[[objects]]
type = "cylinder"
name = "post_b"
radius = 0.05
height = 0.6
position = [0.95, 3.2, 0.3]
"""


@pytest.fixture(scope="module")
def empty_world(tmp_path_factory):
    path = tmp_path_factory.mktemp("worlds") / "empty.toml"
    path.write_text(EMPTY)
    return load_world(path)


@pytest.fixture(scope="module")
def furnished_world(tmp_path_factory):
    from labsim.world import WORLD_DIR
    path = tmp_path_factory.mktemp("worlds") / "furnished.toml"
    path.write_text(FURNISHED.format(table=(WORLD_DIR / "urdf" / "table.urdf").as_posix()))
    return load_world(path)


@pytest.fixture()
def sim(empty_world):
    with Simulation(empty_world, n_robots=1, params=QUIET) as s:
        yield s


def test_footprint_and_head_geometry_come_from_the_urdf(sim):
    robot = sim.robots[0]
    assert robot.body_radius == pytest.approx(0.205)
    assert scout_footprint() == (robot.body_radius, robot.height)
    assert 0.35 < robot.height < 0.6
    assert robot.baseline_m == pytest.approx(0.09, abs=1e-6)
    assert math.degrees(robot.head_pitch_rad) == pytest.approx(12.0, abs=1e-3)


def test_the_agents_range_noise_is_the_simulated_heads(sim):
    # what the robot software allows for at a teammate's body is the noise the ray-cast sensor adds
    from entromap.agent import AgentParams
    from entromap.body import CAMERA_HFOV_DEG, CAMERA_WIDTH
    from labsim.mission.config import MissionConfig
    from labsim.rangecam import RangeNoise
    fx = (CAMERA_WIDTH / 2) / math.tan(math.radians(CAMERA_HFOV_DEG) / 2)
    rig = RangeNoise.stereo_like(fx, sim.robots[0].baseline_m, MissionConfig().raycast_disparity_noise_px)
    assert AgentParams().range_noise_per_m2 == pytest.approx(rig.k_per_m, rel=0.01)


def test_left_optical_frame_is_the_urdf_camera_link(sim):
    robot = sim.robots[0]
    robot.set_base_pose(1.3, 2.2, 0.7)
    T = robot.T_world_optical()
    link = {p.getJointInfo(robot.body_id, j, physicsClientId=sim.client)[12].decode(): j
            for j in range(p.getNumJoints(robot.body_id, physicsClientId=sim.client))}["left_camera"]
    state = p.getLinkState(robot.body_id, link, computeForwardKinematics=True, physicsClientId=sim.client)
    R = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    np.testing.assert_allclose(T[:3, 3], state[4], atol=1e-5)
    np.testing.assert_allclose(T[:3, 2], R[:, 0], atol=1e-5)        # optical z = the link's viewing axis
    np.testing.assert_allclose(T[:3, 0], -R[:, 1], atol=1e-5)       # optical x = right = -left
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    assert T[2, 2] < 0 and T[2, 1] < 0                               # looks down; image y points down
    # The sensor pose from a base pose is the same as from the body's own pose.
    pose = robot.sensor_pose_from_base(1.3, 2.2, 0.7)
    assert pose == robot.sensor_pose()
    assert pose.pitch == pytest.approx(robot.head_pitch_rad) and pose.yaw == pytest.approx(0.7)
    np.testing.assert_allclose(robot.T_world_optical(pose), T)


def test_sonar_ranges_match_known_wall_distances(sim):
    robot = sim.robots[0]
    robot.set_base_pose(0.6, 2.0, 0.0)
    r = robot.body_radius
    ranges = robot.sonar(np.random.default_rng(0))
    assert ranges.shape == (16,)
    # Sonar k faces 22.5° k: 0 -> +x wall (3.4 m from the body, beyond the 3 m range), 4 -> +y, 8 -> -x, 12 -> -y.
    np.testing.assert_allclose(ranges[[0, 4, 8, 12]], [3.0, 2.0 - r, 0.6 - r, 2.0 - r], atol=2e-3)
    robot.set_base_pose(0.6, 2.0, math.pi / 2)                       # turned: sonar 4 now faces -x
    np.testing.assert_allclose(robot.sonar(np.random.default_rng(0))[[0, 4]], [2.0 - r, 0.6 - r], atol=2e-3)
    # The diagonal beam towards the nearest corner sees its closer wall through the beam's edge.
    robot.set_base_pose(1.0, 1.0, 0.0)
    diagonal = robot.sonar(np.random.default_rng(0))[10]             # 225°: towards the (0, 0) corner
    edge = math.radians(225 - 180 - 11.25)                           # beam edge 33.75° off the -x axis
    expected = (1.0 - r * math.cos(math.radians(45))) / math.cos(edge)
    assert diagonal == pytest.approx(expected, abs=5e-3)


def test_sonar_noise_is_seeded(empty_world):
    with Simulation(empty_world, n_robots=1, params=RobotParams(sonar_noise_std_m=0.02)) as s:
        robot = s.robots[0]
        a = robot.sonar(np.random.default_rng(7))
        np.testing.assert_array_equal(a, robot.sonar(np.random.default_rng(7)))
        assert not np.array_equal(a, robot.sonar(np.random.default_rng(8)))
        rng = np.random.default_rng(1)
        samples = np.array([robot.sonar(rng)[8] for _ in range(400)])
        assert samples.mean() == pytest.approx(1.0 - robot.body_radius, abs=0.005)
        assert samples.std() == pytest.approx(0.02, rel=0.2)


def test_move_in_open_space_reaches_the_target_in_the_expected_time(sim):
    robot = sim.robots[0]
    params = RobotParams(linear_speed_mps=0.5, angular_speed_radps=1.0)
    result = robot.move_to(1.0, 3.0, math.pi, params)                # turn +90°, drive 1 m, turn +90°
    assert result.reached and result.reason == "reached"
    assert result.final_pose == pytest.approx((1.0, 3.0, math.pi))
    assert result.distance_m == pytest.approx(1.0)
    assert result.turned_rad == pytest.approx(math.pi)
    assert result.time_s == pytest.approx(1.0 / 0.5 + math.pi / 1.0)
    turn_only = robot.move_to(1.0, 3.0, 0.0)
    assert turn_only.reached and turn_only.distance_m == 0.0 and turn_only.turned_rad == pytest.approx(math.pi)


def test_robot_cannot_drive_through_a_wall(sim):
    robot = sim.robots[0]
    result = robot.move_to(-1.0, 2.0, 0.0)                           # through the x = 0 wall
    x, y, _ = result.final_pose
    assert not result.reached and result.reason == "obstacle"
    gap = x - robot.body_radius                                      # distance from the body to the wall
    assert QUIET.sonar_stop_m <= gap <= QUIET.sonar_stop_m + 0.06
    assert result.distance_m == pytest.approx(1.0 - x)
    assert y == pytest.approx(2.0)
    # Asking again goes nowhere: the wall is already within the sonar stop distance.
    again = robot.move_to(-1.0, 2.0, 0.0)
    assert again.distance_m == 0.0 and not again.reached
    # Driving away from the wall is free.
    assert robot.move_to(2.0, 2.0, 0.0).reached


def test_robots_cannot_drive_through_each_other(empty_world):
    with Simulation(empty_world, n_robots=2, params=QUIET) as s:
        a, b = s.robots
        result = a.move_to(3.8, 2.0, 0.0)                            # b stands at (3, 2) on the way
        assert not result.reached and result.reason == "robot"
        gap = math.dist(result.final_pose[:2], b.base_pose()[:2]) - 2 * a.body_radius
        assert QUIET.sonar_stop_m <= gap <= QUIET.sonar_stop_m + 0.06
        assert not a.in_contact()
        # A path that passes beside the teammate is free.
        assert a.move_to(2.0, 3.0, 0.0).reached and a.move_to(3.5, 3.0, 0.0).reached


def test_robot_drives_under_a_table_but_not_between_close_posts(furnished_world):
    with Simulation(furnished_world, n_robots=1, params=QUIET) as s:
        robot = s.robots[0]
        robot.set_base_pose(2.0, 1.9, -math.pi / 2)
        under = robot.move_to(2.0, 1.0, 0.0)                         # between the legs, under the top
        assert under.reached
        robot.set_base_pose(0.775, 2.5, math.pi / 2)
        squeeze = robot.move_to(0.775, 3.8, 0.0)                     # the posts leave a 0.25 m gap
        assert not squeeze.reached and squeeze.reason == "obstacle"
        assert squeeze.final_pose[1] < 3.2 - 0.05 - 0.05


def test_move_to_rejects_bad_input_and_keeps_the_pose(sim):
    robot = sim.robots[0]
    before = robot.base_pose()
    for bad in [(float("nan"), 1.0, 0.0), (1.0, float("inf"), 0.0), ("a", 1.0, 0.0)]:
        with pytest.raises(ValueError, match="move_to"):
            robot.move_to(*bad)
    with pytest.raises(ValueError, match="RobotParams"):
        robot.move_to(1.0, 1.0, 0.0, params={"linear_speed_mps": 1})
    assert robot.base_pose() == before
    with pytest.raises(ValueError, match="linear_speed_mps"):
        RobotParams(linear_speed_mps=0.0)
    with pytest.raises(ValueError, match="sonar_noise_std_m"):
        RobotParams(sonar_noise_std_m=-0.1)


def test_start_jitter_is_seeded_and_collision_free():
    spec = load_world("lab")

    def starts(seed, jitter):
        with Simulation(spec, n_robots=3, rng=np.random.default_rng(seed), start_jitter_m=jitter) as s:
            return [r.base_pose() for r in s.robots]

    plain, a, b, c = starts(0, 0.0), starts(3, 0.3), starts(3, 0.3), starts(4, 0.3)
    assert plain == spec.starts[:3]
    assert a == b and a != c
    for (x, y, yaw), (x0, y0, yaw0) in zip(a, spec.starts):
        assert 0 < math.hypot(x - x0, y - y0) <= 0.3 and yaw == yaw0
        assert spec.start_problem(x, y, 0.205, 0.475) is None


def test_simulation_rejects_bad_arguments(empty_world):
    with pytest.raises(ValueError, match="n_robots"):
        Simulation(empty_world, n_robots=0)
    with pytest.raises(ValueError, match="n_robots"):
        Simulation(empty_world, n_robots=4)                          # three start poses
    with pytest.raises(ValueError, match="start_jitter_m"):
        Simulation(empty_world, start_jitter_m=-0.1)
    with pytest.raises(ValueError, match="rng"):
        Simulation(empty_world, start_jitter_m=0.1)
    with pytest.raises(ValueError, match="WorldSpec"):
        Simulation("lab")


def test_simulation_rechecks_starts_for_the_real_robot(tmp_path):
    path = tmp_path / "tight.toml"
    path.write_text(EMPTY.replace("x = 3.0\ny = 2.0", "x = 1.3\ny = 2.0"))
    small = load_world(path, robot_radius=0.1)                       # fine for a small robot...
    with pytest.raises(ValueError, match=r"tight.toml: starts\[1\]: it overlaps robot 0"):
        Simulation(small, n_robots=2)                                # ...not for a Scout
    with pytest.raises(ValueError, match=r"tight.toml: starts\[1\]: overlaps starts\[0\]"):
        load_world(path)


def test_simulation_is_a_context_manager_that_disconnects(empty_world):
    with Simulation(empty_world, n_robots=2) as s:
        client = s.client
        assert p.isConnected(client) and len(s.robots) == 2
        assert [r.id for r in s.robots] == [0, 1]
    assert not p.isConnected(client)
    s.close()                                                        # idempotent


def test_marker_codes_are_unique_saturated_and_keep_the_first_six_robots_colours():
    codes = [marker_hues(i) for i in range(MAX_ROBOTS)]
    assert MAX_ROBOTS >= 16 and len(set(codes)) == MAX_ROBOTS
    assert not {f for f, _ in codes} & {b for _, b in codes}          # a hue is only ever a front or a back
    assert codes[:6] == [(0, 240), (120, 300), (60, 180), (30, 270), (90, 210), (330, 150)]
    colours = [c for i in range(MAX_ROBOTS) for c in marker_colors(i)]
    assert all(max(c[:3]) == 1.0 and min(c[:3]) == 0.0 for c in colours)
    for bad in (MAX_ROBOTS, -1, 1.5, True):
        with pytest.raises(ValueError, match=f"unique for at most {MAX_ROBOTS} robots"):
            marker_colors(bad)


def test_the_wall_that_stopped_a_drive_is_placed_where_the_sonars_range_it(sim):
    robot = sim.robots[0]
    robot.set_base_pose(1.0, 2.0, 0.0)
    result = robot.move_to(-1.0, 2.0, 0.0)
    assert result.blocked_at == pytest.approx((0.0, 2.0), abs=0.03)   # the wall's face at x = 0
    assert robot.move_to(2.0, 2.0, 0.0).blocked_at is None


def test_a_path_is_followed_leg_by_leg_in_simulated_time(sim):
    robot = sim.robots[0]
    robot.set_base_pose(1.0, 1.0, 0.0)
    params = RobotParams(linear_speed_mps=0.5, angular_speed_radps=1.0, sonar_noise_std_m=0.0)
    start = robot.trajectory.end_time
    result = robot.follow([(2.0, 1.0), (2.0, 3.0)], math.pi, start + 10.0, params)
    assert result.reached and result.distance_m == pytest.approx(3.0)
    assert result.time_s == pytest.approx(3.0 / 0.5 + (math.pi / 2 + math.pi / 2) / 1.0)
    traj = robot.trajectory
    assert traj.pose_at(start + 5.0)[:2] == pytest.approx((1.0, 1.0))           # waiting until it starts
    assert traj.pose_at(start + 11.0)[:2] == pytest.approx((1.5, 1.0))          # half way along the first leg
    turned = start + 10.0 + 2.0 + math.pi / 2                                    # after the first leg and turn
    assert traj.pose_at(turned)[2] == pytest.approx(math.pi / 2)
    assert traj.pose_at(turned + 2.0)[:2] == pytest.approx((2.0, 2.0))
    assert robot.base_pose() == pytest.approx((2.0, 3.0, math.pi))
    with pytest.raises(ValueError, match="busy until"):
        robot.follow([(1.0, 1.0)], 0.0, start)


def test_a_drive_stops_for_a_teammate_where_it_is_at_that_instant(empty_world):
    with Simulation(empty_world, n_robots=2, params=QUIET) as s:
        a, b = s.robots
        a.set_base_pose(1.0, 1.0, 0.0)
        b.set_base_pose(2.5, 3.5, 0.0)
        b.follow([(2.5, 0.5)], 0.0, 0.0)       # b crosses a's way, passing y = 1 after about 10 s
        crossing = a.follow([(3.5, 1.0)], 0.0, 5.0)
        assert not crossing.reached and crossing.reason == "robot"
        later = s.robots[0]
        later.set_base_pose(1.0, 1.5, 0.0)
        # once b is through, the same drive is free
        assert later.follow([(3.5, 1.5)], 0.0, 40.0).reached


def test_a_robot_wedged_against_a_teammate_drives_away(empty_world):
    with Simulation(empty_world, n_robots=2, params=QUIET) as s:
        a, b = s.robots
        a.set_base_pose(1.0, 1.0, 0.0)
        b.set_base_pose(1.0 + 2 * a.body_radius, 1.0, 0.0)              # touching
        assert not a.move_to(1.5, 1.0, 0.0).reached                       # into b: no
        away = a.move_to(1.0, 2.5, 0.0)                                   # sideways and away: free
        assert away.reached and away.distance_m == pytest.approx(1.5)


def test_a_drive_stops_clear_of_where_a_teammate_is_going(empty_world):
    with Simulation(empty_world, n_robots=2, params=QUIET) as s:
        a, b = s.robots
        a.set_base_pose(1.0, 1.0, 0.0)
        b.set_base_pose(3.5, 3.5, 0.0)
        b.follow([(2.0, 2.0)], 0.0, 0.0)          # b's motion is fixed first, with a standing at (1, 1)
        stop = a.follow([(2.0, 1.7)], 0.0, 0.0)   # a would get there long before b, and b drive into it
        assert not stop.reached and stop.reason == "robot"
        reach = 2 * a.body_radius + QUIET.step_m / 2
        assert math.dist(stop.final_pose[:2], (2.0, 2.0)) >= reach
        for t in np.linspace(0.0, max(a.trajectory.end_time, b.trajectory.end_time), 400):
            gap = math.dist(a.trajectory.pose_at(t)[:2], b.trajectory.pose_at(t)[:2])
            assert gap >= 2 * a.body_radius                                 # the bodies never overlap


def test_the_simulation_places_every_robot_where_it_is_at_a_time(empty_world):
    with Simulation(empty_world, n_robots=2, params=QUIET) as s:
        a, b = s.robots
        a.follow([(1.0, 3.0)], 0.0, 0.0)
        s.place_at(0.0)
        assert a.base_pose()[:2] == pytest.approx((1.0, 2.0))
        s.place_at(a.trajectory.end_time)
        assert a.base_pose()[:2] == pytest.approx((1.0, 3.0))
        assert b.base_pose()[:2] == pytest.approx((3.0, 2.0))
