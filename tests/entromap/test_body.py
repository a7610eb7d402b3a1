"""The platform's description: where the base stands under a sensor pose."""
import numpy as np

from entromap.body import RobotBody


def test_the_base_of_one_pose_is_the_batched_base_bit_for_bit_and_behind_the_sensor():
    body = RobotBody()
    rng = np.random.default_rng(0)
    sensors, yaws = rng.normal(0.0, 5.0, (500, 3)), rng.uniform(-10.0, 10.0, 500)
    batched = body.base_from_sensor(sensors[:, :2], np.column_stack([np.cos(yaws), np.sin(yaws)]))
    one = np.array([body.base_of(p, y) for p, y in zip(sensors, yaws)])
    assert np.array_equal(one, batched)
    assert np.allclose(np.hypot(*(sensors[:, :2] - one).T), body.sensor_forward_m)
    # the base lies behind the sensor along the heading
    assert np.all(np.einsum("ij,ij->i", sensors[:, :2] - one, np.column_stack([np.cos(yaws), np.sin(yaws)])) > 0)


def test_a_gaze_of_no_direction_leaves_the_base_under_the_sensor():
    base = RobotBody().base_from_sensor([[1.0, 2.0], [0.5, 0.5]], [[0.0, 0.0], [0.0, 2.0]])
    assert np.array_equal(base, [[1.0, 2.0], [0.5, 0.4]])
