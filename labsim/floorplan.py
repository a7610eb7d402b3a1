"""Generated building floors: rooms along corridors, each behind a door, as a world file.

A floor of ``width_m`` × ``depth_m`` is cut along y into units of a corridor
with a row of rooms on either side; two end corridors along x join the
corridors, so every room is reachable. Each room has one door onto its
corridor, at a random place along it, and a few pieces of furniture against its
back wall. Walls rise to the full height of the mapped volume. Robots start in
the corridors, a metre apart. The same seed gives the same floor.

:func:`floor_plan` returns the world as a dict in the format of
:mod:`labsim.world`; :func:`write_floor_plan` writes it as a TOML file that
:func:`labsim.world.load_world` reads like any other world.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
import tomli_w

from entromap.validate import positive

WALL_THICKNESS_M = 0.1
WALL_COLOR = [0.84, 0.83, 0.79]
FURNITURE_COLOR = [0.62, 0.56, 0.48]


def floor_plan(width_m: float = 50.0, depth_m: float = 30.0, height_m: float = 3.0, robots: int = 8,
               rng: np.random.Generator | None = None, corridor_m: float = 2.0, room_width_m: float = 5.0,
               room_depth_m: float = 5.5, door_m: float = 1.0, name: str = "floor") -> dict:
    """A building floor of rooms along corridors, as the dict of a world file.

    Parameters
    ----------
    width_m, depth_m, height_m : float
        The mapped volume, m; walls rise to ``height_m``.
    robots : int
        How many start poses to list (in the corridors, 1 m apart).
    rng : numpy.random.Generator
        Draws door places and furniture.
    corridor_m, room_width_m, room_depth_m, door_m : float
        Nominal sizes (m); rooms are stretched to fill the floor exactly.
    """
    for key, value in (("width_m", width_m), ("depth_m", depth_m), ("height_m", height_m),
                       ("corridor_m", corridor_m), ("room_width_m", room_width_m),
                       ("room_depth_m", room_depth_m), ("door_m", door_m)):
        positive(key, value)
    if not isinstance(rng, np.random.Generator):
        raise ValueError("rng must be a numpy.random.Generator")
    plan = _layout(width_m, depth_m, height_m, corridor_m, room_width_m, room_depth_m, door_m)
    objects: list[dict] = []
    for u in range(plan.units):
        _corridor_unit(objects, plan, u, rng)
    starts = []
    for i in range(robots):
        u = i % plan.units
        y = u * plan.unit + plan.room_d + corridor_m / 2
        starts.append({"x": plan.x0 + 1.0 + i // plan.units, "y": y, "yaw": 0.0})
    return {"name": name,
            "description": f"generated floor {width_m:g} x {depth_m:g} x {height_m:g} m: {plan.units} corridor(s), "
                           f"{2 * plan.units * plan.n_rooms} rooms of {plan.room_w:.2f} x {plan.room_d:.2f} m",
            "bounds": [[0.0, 0.0, 0.0], [float(width_m), float(depth_m), float(height_m)]],
            "room": {"wall_height": float(height_m) + 0.2, "wall_thickness": WALL_THICKNESS_M},
            "objects": objects, "starts": starts}


class _Layout(NamedTuple):
    """The floor's units along y (a corridor with a row of rooms either side), rooms along x between
    the end corridors (x0 to x1), and the door and wall sizes, m."""
    units: int
    unit: float
    room_d: float
    n_rooms: int
    room_w: float
    x0: float
    x1: float
    corridor_m: float
    door_m: float
    height_m: float


def _layout(width_m, depth_m, height_m, corridor_m, room_width_m, room_depth_m, door_m) -> _Layout:
    """Nominal sizes stretched to fill the floor exactly; an error when the rooms leave no room for a door."""
    units = max(1, round(depth_m / (2 * room_depth_m + corridor_m)))
    unit = depth_m / units
    room_d = (unit - corridor_m) / 2
    inner = width_m - 2 * corridor_m
    n_rooms = max(1, round(inner / room_width_m))
    room_w = inner / n_rooms
    if room_d < door_m + 1.0 or room_w < door_m + 4 * WALL_THICKNESS_M:
        raise ValueError(f"a {width_m:g} x {depth_m:g} m floor leaves rooms of {room_w:.2f} x {room_d:.2f} m, "
                         f"too small for a {door_m:g} m door")
    return _Layout(units, unit, room_d, n_rooms, room_w, corridor_m, width_m - corridor_m, corridor_m, door_m,
                   height_m)


def _corridor_unit(objects: list, plan: _Layout, u: int, rng: np.random.Generator) -> None:
    """The walls of unit ``u`` (its back wall, the corridor's walls with a door per room, the rooms'
    partitions) and the rooms' furniture."""
    def wall(name_, a, b):
        """A wall box from corner a to corner b (x-y), full height."""
        (ax, ay), (bx, by) = a, b
        objects.append({"type": "box", "name": name_, "size": [bx - ax, by - ay, plan.height_m],
                        "position": [(ax + bx) / 2, (ay + by) / 2, plan.height_m / 2], "texture": "wall",
                        "color": WALL_COLOR})

    t = WALL_THICKNESS_M / 2
    x0, x1, n_rooms, room_w, door_m = plan.x0, plan.x1, plan.n_rooms, plan.room_w, plan.door_m
    y0 = u * plan.unit
    corridor = (y0 + plan.room_d, y0 + plan.room_d + plan.corridor_m)
    if u > 0:
        wall(f"back_{u}", (x0, y0 - t), (x1, y0 + t))
    for side, (lo, hi), face in (("s", (y0, corridor[0]), corridor[0]),
                                 ("n", (corridor[1], y0 + plan.unit), corridor[1])):
        slack = door_m / 2 + 2 * WALL_THICKNESS_M
        doors = x0 + np.arange(n_rooms) * room_w + rng.uniform(slack, room_w - slack, n_rooms)
        edges = [x0 - t, *[e for d in doors for e in (d - door_m / 2, d + door_m / 2)], x1 + t]
        for k in range(0, len(edges), 2):
            wall(f"corridor_{u}{side}_{k // 2}", (edges[k], face - t), (edges[k + 1], face + t))
        for k in range(n_rooms + 1):
            x = x0 + k * room_w
            wall(f"partition_{u}{side}_{k}", (x - t, lo), (x + t, hi))
        back = lo if side == "s" else hi
        for k in range(n_rooms):
            _furniture(objects, f"furniture_{u}{side}_{k}", x0 + k * room_w, room_w, back,
                       1.0 if side == "s" else -1.0, rng)


def _furniture(objects: list, name: str, x_lo: float, room_w: float, back_y: float, inward: float,
               rng: np.random.Generator) -> None:
    """One to two boxes (desks, cabinets) against a room's back wall, clear of its side walls."""
    margin = WALL_THICKNESS_M + 0.1
    widest = min(1.6, room_w / 2 - 2 * margin)
    if widest < 0.3:
        return
    for k in range(int(rng.integers(1, 3))):
        w, d, h = rng.uniform(0.3, widest), rng.uniform(0.4, 0.8), rng.uniform(0.4, 1.2)
        x = x_lo + margin + w / 2 + k * (room_w / 2) + rng.uniform(0.0, room_w / 2 - w - 2 * margin)
        y = back_y + inward * (margin + d / 2)
        objects.append({"type": "box", "name": f"{name}_{k}", "size": [w, d, h], "position": [x, y, h / 2],
                        "rpy": [0.0, 0.0, 0.0], "color": FURNITURE_COLOR})


def write_floor_plan(path: str | os.PathLike, seed: int = 0, **kwargs) -> Path:
    """Write :func:`floor_plan` (``kwargs``, drawn with ``default_rng(seed)``) to a TOML file; its path."""
    path = Path(path)
    content = floor_plan(rng=np.random.default_rng(seed), **kwargs)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        tomli_w.dump(content, fh)
    os.replace(tmp, path)
    return path
