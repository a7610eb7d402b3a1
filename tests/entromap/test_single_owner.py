"""One rule, one owner: what counts as covered is the sensor model's one query, and each shared
constant is defined in one place."""
import ast
from pathlib import Path

import numpy as np
import open3d as o3d
from room_maps import wall_and_floor_map

import entromap.io
from entromap.body import RobotBody
from entromap.navigation import Traversability
from entromap.navigation.traversability import cells_per_side

ROOT = Path(__file__).resolve().parents[2]


def test_the_map_the_exports_and_the_planner_share_the_sensor_models_covered_rule(tmp_path):
    m = wall_and_floor_map()
    rule = m.model.covered(m.observed_counts()[:, 0], m.observed_coverage())
    assert 0 < rule.sum() < (m.observed_coverage() > 0.25).sum()       # a return is needed too
    assert rule.sum() != (m.observed_coverage() > 0.5).sum()            # not the pdf's midpoint
    np.testing.assert_array_equal(m.occupied(), rule)
    np.testing.assert_array_equal(m.observed_covered(), rule)
    entromap.io.export(m, tmp_path / "map.ply")
    cubes = len(o3d.io.read_triangle_mesh(str(tmp_path / "map.ply")).vertices) // 8
    assert cubes == rule.sum()
    entromap.io.export(m, tmp_path / "map.wrl")
    assert f"{rule.sum()} occupied voxels (a return and E[C] > 0.25)" in (tmp_path / "map.wrl").read_text()
    # the planner's obstacles are the cells of the covered voxels in the body's band, nothing else
    body = RobotBody()
    grid = Traversability(m, body, margin_m=0.1, ground_clearance_m=0.05)
    eps, merge = m.voxel_size, cells_per_side(body, m.voxel_size)
    floor = m.bounds[0, 2]
    k0, k1 = int(np.floor((floor + 0.05) / eps + 1e-9)), int(np.floor((floor + body.height_m) / eps - 1e-9))
    idx = m.observed_indices()[rule]
    band = idx[(idx[:, 2] >= k0) & (idx[:, 2] <= k1)]
    cells = {tuple(c) for c in (band[:, :2] // merge - grid.lo).tolist()}
    assert cells and cells == {tuple(c) for c in np.argwhere(grid.obstacle).tolist()}

def _module_level_names(path: Path) -> set[str]:
    names = set()
    for node in ast.parse(path.read_text()).body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        for t in targets:
            for n in ast.walk(t):
                if isinstance(n, ast.Name):
                    names.add(n.id)
    return names


def test_each_shared_constant_is_defined_once():
    defined = {}
    for path in sorted((*ROOT.glob("entromap/**/*.py"), *ROOT.glob("labsim/**/*.py"), *ROOT.glob("cli/**/*.py"))):
        for name in _module_level_names(path):
            defined.setdefault(name, []).append(str(path.relative_to(ROOT)))
    for name in ("DEFAULT_STRATEGY", "PRIOR_COVERAGE", "PER_RAY_COVERED_ABOVE", "PER_SCAN_COVERED_ABOVE",
                 "CAMERA_WIDTH", "CAMERA_HEIGHT", "CAMERA_HFOV_DEG", "EQ33_STRATEGIES", "STRATEGIES"):
        assert len(defined.get(name, [])) == 1, (name, defined.get(name))
