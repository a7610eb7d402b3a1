"""labsim.meshes: closed, outward-facing box and cylinder meshes whose UVs are in metres / tile."""
import numpy as np
import pytest

from labsim.meshes import box_mesh, cylinder_mesh


def _signed_volume(vertices, triangles):
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0


def test_box_mesh_is_closed_outward_and_tiles_its_texture_in_metres():
    size = np.array([2.0, 1.0, 0.5])
    v, tri, uv, n = box_mesh(size, tile=0.5)
    assert len(v) == len(uv) == len(n) == 24 and tri.shape == (12, 3)
    assert _signed_volume(v, tri) == pytest.approx(size.prod())         # counter-clockwise seen from outside
    np.testing.assert_allclose(np.abs(v), np.broadcast_to(size / 2, v.shape))
    assert uv.max() == pytest.approx(2.0 / 0.5)                           # the 2 m edge holds 4 tiles
    centres = v[tri].mean(axis=1)
    face_normals = n[tri[:, 0]]
    assert np.all(np.einsum("ij,ij->i", centres, face_normals) > 0)      # normals point outward


def test_cylinder_mesh_is_closed_outward_with_a_seam_for_the_uvs():
    v, tri, uv, n = cylinder_mesh(0.3, 1.2, tile=0.1, segments=64)
    assert _signed_volume(v, tri) == pytest.approx(np.pi * 0.3 ** 2 * 1.2, rel=0.01)
    assert uv[:, 0].max() == pytest.approx(2 * np.pi * 0.3 / 0.1)        # the circumference in tiles
    assert uv[:, 1].max() == pytest.approx(1.2 / 0.1)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
