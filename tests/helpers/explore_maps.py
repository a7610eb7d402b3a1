"""Real maps for the exploration tests, explored column by column with vertical rays."""
import numpy as np

from entromap import VoxelMap

EPS = 0.1
SENSOR_Z = 0.35


def explore_columns(m: VoxelMap, columns, times: int = 1) -> VoxelMap:
    """Integrate, at each (i, j) column, ``times`` scans of rays down to the floor and up to the top layer.

    Every voxel of the column is then observed: layers 1-5 free, 0 and 6 hit. A scan holds
    as many rays through each voxel as the sensor model counts (``rays_per_scan``: one per
    scan, or the per-ray cap), as a real scan at the view range does.
    """
    rays = m.model.rays_per_scan
    for _ in range(times):
        for i, j in columns:
            x, y = (i + 0.5) * EPS, (j + 0.5) * EPS
            m.integrate(np.repeat(np.array([[x, y, 0.01], [x, y, 0.69]]), rays, axis=0), [x, y, SENSOR_Z])
    return m


def corridor_map(explored_to: int = 30) -> VoxelMap:
    """6 x 1.2 m corridor explored from x = 0 up to column ``explored_to``: the frontier is at its end."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (6.0, 1.2, 0.7)))
    return explore_columns(m, [(i, j) for i in range(explored_to) for j in range(12)])


def walled_room(closed: bool = False) -> VoxelMap:
    """4 x 2.4 m, every column observed free, with a wall at x = 2.0-2.1 m from y = 0 to 1.8 m: the way
    from one side to the other is round its end (``closed``: the wall runs across, and there is none)."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 2.4, 0.7)))
    wall = [(20, j) for j in range(24 if closed else 18)]
    explore_columns(m, [(i, j) for i in range(40) for j in range(24) if (i, j) not in wall])
    z = (np.arange(1, 6) + 0.5) * EPS
    for i, j in wall:
        x, y = (i + 0.5) * EPS, (j + 0.5) * EPS
        hits = np.column_stack([np.full(5, x), np.full(5, y), z])
        for _ in range(4):
            m.integrate(np.repeat(hits, m.model.rays_per_scan, axis=0), [x - 0.4, y, SENSOR_Z])
    return m


def context_through_teammates(m: VoxelMap, pose, r: float, alpha: float, mates, params=None):
    """A selection context whose planner drives through the teammates' bodies (the survey
    controller's later rungs), so a test sees the team terms alone."""
    from entromap.explore import ExploreParams, SelectionContext
    from entromap.explore.planner import robot_planner
    params = ExploreParams() if params is None else params
    planner = robot_planner(m, pose, params, teammates=mates, avoid_teammates=False)
    return SelectionContext(m, pose, r, alpha, mates, params=params, planner=planner)
