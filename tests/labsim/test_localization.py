"""The localization server: true poses with noise, and the ceiling camera's marker segmentation."""
import math

import cv2
import numpy as np
import pytest

from labsim.localization import LocalizationError, LocalizationServer, dead_reckon, find_markers, pairing_tolerance
from labsim.robot import RobotParams, wrap_angle
from labsim.sim import Simulation
from labsim.world import load_world


@pytest.fixture(scope="module")
def sim():
    with Simulation(load_world("lab"), n_robots=4, params=RobotParams(sonar_noise_std_m=0.0)) as s:
        yield s


def random_free_poses(sim, rng, n):
    """n poses anywhere in the lab where a robot fits, apart from each other, not under the table."""
    spec, r = sim.spec, sim.robots[0].body_radius
    poses = []
    while len(poses) < n:
        x, y = rng.uniform(spec.bounds[0, :2] + r, spec.bounds[1, :2] - r)
        under_table = 1.3 - r < x < 2.5 + r and y > 3.5 - r
        if under_table or spec.start_problem(x, y, r, sim.robots[0].height) is not None:
            continue
        if all(math.hypot(x - q[0], y - q[1]) > 2 * r + 0.05 for q in poses):
            poses.append((x, y, rng.uniform(-math.pi, math.pi)))
    return poses


@pytest.mark.slow   # several seconds: the full suite runs it, the fast loop does not
def test_ceiling_camera_localizes_within_a_few_centimetres(sim):
    loc = LocalizationServer(sim, mode="ceiling")
    rng = np.random.default_rng(42)
    errors, headings = [], []
    for _ in range(6):
        for robot, pose in zip(sim.robots, random_free_poses(sim, rng, len(sim.robots))):
            robot.set_base_pose(*pose)
        for robot in sim.robots:
            x, y, yaw = loc.locate(robot.id)
            tx, ty, tyaw = robot.base_pose()
            errors.append(math.hypot(x - tx, y - ty))
            headings.append(abs(wrap_angle(yaw - tyaw)))
    assert max(errors) < 0.03
    assert np.mean(errors) < 0.01
    assert math.degrees(max(headings)) < 3.0


def test_ceiling_detection_is_cached_until_a_robot_moves(sim):
    loc = LocalizationServer(sim, mode="ceiling")
    first = loc.detect()
    assert loc.detect() == first                                     # same image, same answer
    robot = sim.robots[0]
    x, y, yaw = robot.base_pose()
    robot.set_base_pose(x, y, yaw + 0.5)
    try:
        turned = loc.detect()[0]
        assert abs(wrap_angle(turned[2] - (yaw + 0.5))) < math.radians(3)
    finally:
        robot.set_base_pose(x, y, yaw)


def test_robot_under_the_table_is_not_seen(sim):
    loc = LocalizationServer(sim, mode="ceiling")
    robot = sim.robots[0]
    before = robot.base_pose()
    robot.set_base_pose(1.9, 3.85, 0.0)                              # between the legs, under the top
    try:
        with pytest.raises(LocalizationError, match="robot 0"):
            loc.locate(0)
        assert loc.detect()[1] is not None                           # the others are still seen
    finally:
        robot.set_base_pose(*before)


def test_dead_reckoning_applies_the_move_in_the_robots_own_frame():
    # odometry: 1 m forward and 0.5 m to the left of a robot facing +x, turning a quarter left
    move = (0.0, 0.0, 0.0), (1.0, 0.5, math.pi / 2)
    assert dead_reckon((2.0, 3.0, 0.0), *move) == pytest.approx((3.0, 3.5, math.pi / 2))
    # believed facing +y: forward is +y, left is -x
    assert dead_reckon((2.0, 3.0, math.pi / 2), *move) == pytest.approx((1.5, 4.0, math.pi))
    # the same move seen from an odometry frame turned and shifted: only the relative motion counts
    c, s = math.cos(0.7), math.sin(0.7)
    turned = (5.0, -1.0, 0.7), (5.0 + c * 1.0 - s * 0.5, -1.0 + s * 1.0 + c * 0.5, 0.7 + math.pi / 2)
    assert dead_reckon((2.0, 3.0, 0.0), *turned) == pytest.approx((3.0, 3.5, math.pi / 2))
    x, y, yaw = dead_reckon((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    assert yaw == pytest.approx(4.0 - 2 * math.pi)                   # wrapped, as the server's fixes are


def test_a_robot_lost_under_the_table_is_dead_reckoned_from_its_last_fix(sim):
    loc = LocalizationServer(sim, mode="ceiling")
    robot = sim.robots[0]
    before = robot.base_pose()
    robot.set_base_pose(1.6, 3.1, 1.2)                               # in the open, in front of the table
    try:
        fix, start = loc.locate(0), robot.base_pose()
        robot.set_base_pose(1.9, 3.85, 0.2)                          # driven under it
        with pytest.raises(LocalizationError):
            loc.locate(0)
        x, y, yaw = dead_reckon(fix, start, robot.base_pose())
        tx, ty, tyaw = robot.base_pose()
        # off by the last fix's error (< 3 cm, < 3 degrees) and what its heading error does over the 0.8 m
        assert math.hypot(x - tx, y - ty) < 0.03 + 0.8 * math.radians(3)
        assert abs(wrap_angle(yaw - tyaw)) == pytest.approx(abs(wrap_angle(fix[2] - start[2])), abs=1e-9)
    finally:
        robot.set_base_pose(*before)


def test_truth_mode_is_exact_without_noise(sim):
    loc = LocalizationServer(sim)
    for robot in sim.robots:
        assert loc.locate(robot.id) == robot.base_pose()


def test_truth_mode_noise_has_the_configured_spread(sim):
    loc = LocalizationServer(sim, noise_xy_m=0.05, noise_yaw_rad=0.02, rng=np.random.default_rng(3))
    loc.set_noise(1, 0.01, 0.0)
    truth = [np.array(r.base_pose()) for r in sim.robots[:2]]
    samples = [np.array([loc.locate(i) for _ in range(2000)]) - truth[i] for i in (0, 1)]
    samples[0][:, 2] = [wrap_angle(a) for a in samples[0][:, 2]]
    np.testing.assert_allclose(samples[0].std(axis=0), [0.05, 0.05, 0.02], rtol=0.1)
    np.testing.assert_allclose(np.abs(samples[0].mean(axis=0)), 0.0, atol=0.005)
    np.testing.assert_allclose(samples[1][:, :2].std(axis=0), [0.01, 0.01], rtol=0.1)
    np.testing.assert_allclose(samples[1][:, 2], 0.0, atol=1e-12)


def test_noise_is_seeded(sim):
    a = LocalizationServer(sim, noise_xy_m=0.02, rng=np.random.default_rng(9))
    b = LocalizationServer(sim, noise_xy_m=0.02, rng=np.random.default_rng(9))
    assert [a.locate(0) for _ in range(5)] == [b.locate(0) for _ in range(5)]


def test_bad_arguments_are_rejected(sim):
    with pytest.raises(ValueError, match="mode"):
        LocalizationServer(sim, mode="gps")
    with pytest.raises(ValueError, match="noise_xy_m"):
        LocalizationServer(sim, noise_xy_m=-0.1, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="rng"):
        LocalizationServer(sim, noise_yaw_rad=0.1)
    loc = LocalizationServer(sim)
    with pytest.raises(ValueError, match="robot_id"):
        loc.locate(4)
    with pytest.raises(ValueError, match="rng"):
        loc.set_noise(0, 0.1, 0.0)
    with pytest.raises(ValueError, match="ceiling"):
        loc.detect()


# -- two-colour codes: a hue on several robots, always paired by the markers' spacing ---------------------

def test_front_and_back_blobs_of_two_robots_never_pair_up():
    from labsim.robot import scout_footprint

    offsets = np.array([[0.04, 0.0, 0.477], [-0.15, 0.0, 0.477]])      # the Scout's marker_front / marker_back
    radius = scout_footprint()[0]
    assert pairing_tolerance(offsets, radius) == pytest.approx((2 * radius - 0.19 - 0.19) / 2)
    with pytest.raises(ValueError, match="cannot be paired"):          # markers near the rim of the body
        pairing_tolerance(np.array([[0.15, 0.0, 0.5], [-0.15, 0.0, 0.5]]), radius)


def test_every_blob_of_a_hue_is_found_and_small_ones_are_not():
    image = np.zeros((60, 120, 3), dtype=np.uint8)
    for centre, r in (((20, 30), 8), ((90, 30), 8), ((55, 50), 2)):
        cv2.circle(image, centre, r, (0, 255, 0), -1)                  # pure green: hue 120
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    found = find_markers(hsv, 120.0, min_pixels=100)
    assert sorted(map(tuple, np.round(found).astype(int).tolist())) == [(20, 30), (90, 30)]
    assert find_markers(hsv, 240.0, min_pixels=1).shape == (0, 2)


@pytest.mark.slow   # 16 robots' bodies and a ceiling image (several seconds)
def test_the_ceiling_camera_tells_sixteen_robots_apart_side_by_side(tmp_path):
    from labsim.entrance import EntranceCluster
    from labsim.robot import scout_footprint

    world = tmp_path / "hall.toml"
    world.write_text("bounds = [[0, 0, 0], [4, 4, 0.7]]\n[room]\n[[starts]]\nx = 0.4\ny = 2.0\n"
                     "[entrance]\nx = 0.4\ny = 2.0\nyaw = 0.0\n")
    spec = load_world(world)
    starts = EntranceCluster(spec, *scout_footprint(), gap_m=0.15).poses(16)
    rng = np.random.default_rng(5)
    with Simulation(spec, n_robots=16, starts=starts) as sim:
        loc = LocalizationServer(sim, mode="ceiling")
        for _ in range(3):                                             # headings at random: fronts next to backs
            for robot, (x, y, _) in zip(sim.robots, starts):
                robot.set_base_pose(x, y, rng.uniform(-math.pi, math.pi))
            found = loc.detect()
            for robot in sim.robots:
                x, y, yaw = found[robot.id]
                tx, ty, tyaw = robot.base_pose()
                assert math.hypot(x - tx, y - ty) < 0.01 and abs(wrap_angle(yaw - tyaw)) < math.radians(2)
