"""entromap.frames: rigid-transform validation and the optical frame of a camera."""
import numpy as np
import pytest

from entromap.frames import OPTICAL_IN_SENSOR, as_rigid_transform, optical_pose
from entromap.pose import Pose


def test_optical_pose_looks_along_the_heading():
    pose = Pose([1.0, 2.0, 0.4], yaw=0.7, pitch=np.radians(12), roll=0.1)
    T = optical_pose(pose)
    np.testing.assert_allclose(T[:3, 2], pose.heading(), atol=1e-12)       # optical z = heading
    np.testing.assert_allclose(T[:3, 0], -pose.transverse(), atol=1e-12)   # optical x = right
    np.testing.assert_allclose(T[:3, 3], pose.position)
    np.testing.assert_allclose(optical_pose(pose.matrix()), T)
    level = optical_pose(Pose([0, 0, 0]))
    np.testing.assert_allclose(level[:3, 1], [0, 0, -1], atol=1e-12)       # optical y = down
    assert np.linalg.det(OPTICAL_IN_SENSOR[:3, :3]) == pytest.approx(1.0)


@pytest.mark.parametrize("T, message", [
    (np.eye(3), "shape"), (np.diag([2.0, 1, 1, 1]), "rotation"), (np.diag([1.0, 1, -1, 1]), "rotation"),
    (np.vstack([np.eye(4)[:3], [1, 0, 0, 1]]), "last row"), (np.full((4, 4), np.nan), "finite"),
    ("eye", "numeric"),
])
def test_as_rigid_transform_names_the_argument_and_the_problem(T, message):
    with pytest.raises(ValueError, match=f"T_cam.*{message}"):
        as_rigid_transform(T, "T_cam")


def test_as_rigid_transform_returns_a_float_copy_of_a_rigid_transform():
    T = Pose([1.0, 2.0, 0.4], yaw=0.7, pitch=0.2, roll=-0.1).matrix()
    out = as_rigid_transform(T.astype(np.float32))
    assert out.dtype == np.float64
    np.testing.assert_allclose(out, T, atol=1e-6)
