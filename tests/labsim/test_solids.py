"""labsim.solids and labsim.transforms: inside tests and bounds of posed solids."""
import math

import numpy as np
import pytest

from labsim.solids import Solid
from labsim.transforms import rpy_matrix, transform


def _rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def test_rpy_is_urdfs_fixed_axis_rotation_and_transform_places_it():
    roll, pitch, yaw = 0.3, -0.5, 1.2
    R = rpy_matrix(roll, pitch, yaw)
    np.testing.assert_allclose(R, _rot(2, yaw) @ _rot(1, pitch) @ _rot(0, roll), atol=1e-12)
    T = transform([1.0, 2.0, 3.0], (roll, pitch, yaw))
    np.testing.assert_allclose(T[:3, :3], R)
    np.testing.assert_allclose(T[:, 3], [1.0, 2.0, 3.0, 1.0])
    np.testing.assert_allclose(T[3, :3], 0.0)


def test_a_cylinder_lying_along_x_contains_and_bounds_as_it_lies():
    lying = Solid("cylinder", transform([1.0, 0.0, 0.5], (0.0, math.pi / 2, 0.0)), (0.2, 0.2, 1.0), "pipe")
    assert lying.contains([[1.45, 0.0, 0.5], [1.0, 0.19, 0.5]]).all()
    assert not lying.contains([[1.55, 0.0, 0.5], [1.0, 0.0, 0.75]]).any()
    np.testing.assert_allclose(lying.aabb(), [[0.5, -0.2, 0.3], [1.5, 0.2, 0.7]], atol=1e-12)


def test_a_turned_box_and_a_sphere():
    box = Solid("box", transform([0.0, 0.0, 0.0], (0.0, 0.0, math.pi / 4)), (1.0, 1.0, 1.0))
    assert box.contains([[0.7, 0.0, 0.0]])[0] and not box.contains([[0.5, 0.5, 0.0]])[0]
    np.testing.assert_allclose(box.aabb()[1], [math.sqrt(0.5), math.sqrt(0.5), 0.5])
    ball = Solid("sphere", transform([0.0, 0.0, 1.0]), (0.3, 0.3, 0.3))
    assert ball.contains([[0.0, 0.29, 1.0]])[0] and not ball.contains([[0.2, 0.2, 1.2]])[0]


@pytest.mark.parametrize("shape, pose, size, message", [
    ("cone", np.eye(4), (1, 1, 1), "shape must be one of"),
    ("box", np.eye(3), (1, 1, 1), "4x4 pose"),
    ("box", np.eye(4), (1, 0, 1), "three positive sizes"),
    ("mesh", np.eye(4), (1, 1, 1), "needs vertices and triangles"),
])
def test_bad_solids_name_themselves(shape, pose, size, message):
    with pytest.raises(ValueError, match=f"solid 'x': .*{message}"):
        Solid(shape, pose, size, "x")


@pytest.mark.parametrize("solid", [Solid("box", transform([0.25, -0.125, 0.5]), (0.5, 0.25, 0.125)),
                                   Solid("box", transform([0.25, -0.125, 0.5], [0.0, 0.0, 0.7]), (0.5, 0.25, 0.125)),
                                   Solid("cylinder", transform([0.25, -0.125, 0.5]), (0.2, 0.2, 0.25))])
def test_contains_grid_is_contains_of_the_grid_points(solid):
    # samples 1/64 m apart from the centre: some lie exactly on the unrotated box's faces
    xs, ys, zs = (np.arange(-24, 25) / 64.0 + c for c in (0.25, -0.125, 0.5))
    points = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1).reshape(-1, 3)
    want = solid.contains(points).reshape(len(xs), len(ys), len(zs))
    assert want.any() and not want.all()
    np.testing.assert_array_equal(solid.contains_grid(xs, ys, zs), want)
