"""Open3D for the writers: imported without Dash and Plotly, its Plotly viewer still there on first use."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LOADED = "sorted(m for m in ('dash', 'plotly', 'numba.np.arraymath') if m in sys.modules)"
"""What a line of the probe prints: numba.np.arraymath is what the first call of a kernel imports."""


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    """One interpreter (Open3D takes a second to import) that exports a map, then uses Open3D through its
    stand-in as a writer and as a viewer, printing what each step has loaded."""
    from room_maps import wall_and_floor_map

    tmp = tmp_path_factory.mktemp("o3d")
    wall_and_floor_map().save(tmp / "map.npz")
    code = f"""
import sys
import numpy as np
import entromap.io
from entromap import VoxelMap
entromap.io.export(VoxelMap.load({str(tmp / 'map.npz')!r}), {str(tmp / 'map.ply')!r})
print({LOADED})
from entromap.io.o3d import open3d
o3d = open3d()
print({LOADED})
cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.eye(3)))
assert o3d.io.write_point_cloud({str(tmp / 'c.ply')!r}, cloud)
print(len(o3d.io.read_point_cloud({str(tmp / 'c.ply')!r}).points))
figure = o3d.visualization.get_plotly_fig([cloud])
print(type(figure).__module__, {LOADED})
print(sys.modules['open3d.visualization.draw_plotly'].get_mesh_object.__module__)   # the real module now
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return tmp, out.stdout.splitlines()


def test_a_map_exports_without_dash_plotly_or_a_numba_kernel(probe):
    tmp, lines = probe
    assert lines[0] == "[]"
    assert (tmp / "map.ply").stat().st_size > 1000


def test_open3d_comes_without_its_plotly_viewer_until_that_is_used(probe):
    _, lines = probe
    assert lines[1:] == ["[]", "3", "plotly.graph_objs._figure ['dash', 'plotly']",
                         "open3d.visualization.draw_plotly"], lines
