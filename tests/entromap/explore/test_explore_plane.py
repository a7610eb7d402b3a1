"""Eqs. (22)-(24)."""
import numpy as np
import pytest

from entromap.explore import Pose
from entromap.explore.plane import neighbourhood, offset_to_voxels, plane_axes, project_on_plane
from entromap.geometry import VoxelGrid


def test_projection_on_a_level_plane_drops_the_vertical():
    p, q = plane_axes(Pose([0, 0, 0], yaw=0.3, pitch=0.2, roll=0.1), "level")
    assert np.allclose(project_on_plane([[1.0, 2.0, 3.0]], p, q), [[1.0, 2.0, 0.0]])


def test_projection_on_the_sensor_plane_follows_its_pitch():
    pitch = np.pi / 6
    p, q = plane_axes(Pose([0, 0, 0], yaw=0.0, pitch=pitch), "sensor")
    assert np.allclose(p, [np.cos(pitch), 0, -np.sin(pitch)]) and np.allclose(q, [0, 1, 0])
    u = np.array([[0.0, 0.0, 1.0]])          # up: its projection lies along p̂, with length sin(pitch)
    assert np.allclose(project_on_plane(u, p, q), -np.sin(pitch) * p)
    with pytest.raises(ValueError, match="plane"):
        plane_axes(Pose([0, 0, 0]), "tilted")


def test_offset_to_voxels_is_centre_minus_position():
    assert np.allclose(offset_to_voxels([1.0, 1.0, 1.0], [[1.5, 0.5, 1.0]]), [[0.5, -0.5, 0.0]])


def test_neighbourhood_of_a_3x3x3_box_is_the_plane_layer_within_r():
    grid = VoxelGrid(1.0, ((0, 0, 0), (3, 3, 3)))
    x = np.array([1.5, 1.5, 1.5])
    p, q = plane_axes(Pose(x), "level")
    got = set(map(tuple, neighbourhood(grid, x, 1.0, p, q)))
    assert got == {(1, 1, 1), (0, 1, 1), (2, 1, 1), (1, 0, 1), (1, 2, 1)}
    # r = 1.5 adds the layer's corners; still nothing above or below.
    assert set(map(tuple, neighbourhood(grid, x, 1.5, p, q))) == {(i, j, 1) for i in range(3) for j in range(3)}


def test_neighbourhood_stays_inside_the_bounds():
    grid = VoxelGrid(1.0, ((0, 0, 0), (3, 3, 3)))
    x = np.array([0.5, 0.5, 1.5])
    p, q = plane_axes(Pose(x), "level")
    idx = neighbourhood(grid, x, 2.0, p, q)
    assert grid.inside(idx).all() and len(idx) == 6     # (0..2, 0..1) and (0, 2) within 2 of (0, 0)


@pytest.mark.parametrize("tilt", [0.0, 0.3, 1.2])
def test_the_neighbourhood_is_every_voxel_of_the_box_on_the_plane(tilt):
    from entromap.explore.plane import _on_plane
    grid = VoxelGrid(0.1, ((0, 0, 0), (4.0, 4.0, 3.0)))
    x = np.array([2.03, 1.97, 1.26])
    p, q = np.array([1.0, 0.0, 0.0]), np.array([0.0, np.cos(tilt), np.sin(tilt)])
    box = [np.arange(a, b) for a, b in zip(grid.lo_index, grid.hi_index)]
    want = _on_plane(grid, x, 1.5, p, q, box)
    got = neighbourhood(grid, x, 1.5, p, q)
    assert len(want) > 100 and np.array_equal(got, want)
