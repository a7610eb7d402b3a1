"""Open3D for the writers: imported without Dash and Plotly, its Plotly viewer still there on first use."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_open3d_comes_without_its_plotly_viewer_until_that_is_used(tmp_path):
    code = f"""
import sys
import numpy as np
from entromap.io.o3d import open3d
o3d = open3d()
print(sorted(m for m in ('dash', 'plotly') if m in sys.modules))
cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.eye(3)))
assert o3d.io.write_point_cloud({str(tmp_path / 'c.ply')!r}, cloud)
assert len(o3d.io.read_point_cloud({str(tmp_path / 'c.ply')!r}).points) == 3
figure = o3d.visualization.get_plotly_fig([cloud])
print(type(figure).__module__, sorted(m for m in ('dash', 'plotly') if m in sys.modules))
print(sys.modules['open3d.visualization.draw_plotly'].get_mesh_object.__module__)   # the real module now
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ["[]", "plotly.graph_objs._figure ['dash', 'plotly']",
                                       "open3d.visualization.draw_plotly"], out.stdout


def test_a_map_exports_without_dash_plotly_or_a_numba_kernel(tmp_path):
    from room_maps import wall_and_floor_map

    wall_and_floor_map().save(tmp_path / "map.npz")
    code = (f"import sys, entromap.io; from entromap import VoxelMap; "
            f"entromap.io.export(VoxelMap.load({str(tmp_path / 'map.npz')!r}), {str(tmp_path / 'map.ply')!r}); "
            "print(sorted(m for m in ('dash', 'plotly', 'numba.np.arraymath') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"       # numba.np.arraymath: what the first call of a kernel imports
    assert (tmp_path / "map.ply").stat().st_size > 1000
