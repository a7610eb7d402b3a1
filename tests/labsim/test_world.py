"""World files, their validation, textures and the ground truth computed from their geometry."""
import math
import textwrap

import cv2
import numpy as np
from labsim.bullet import p
import pytest
import tomli_w

from entromap.geometry import VoxelGrid
from labsim import textures
from labsim.groundtruth import MAX_SAMPLE_SPACING_M, compute_ground_truth
from labsim.world import list_worlds, load_world

BASE = """\
bounds = [[0.0, 0.0, 0.0], [4.0, 4.0, 0.7]]
[room]
wall_height = 1.0
[[objects]]
type = "box"
name = "crate"
size = [0.4, 0.4, 0.4]
position = [2.0, 2.0, 0.2]
[[starts]]
x = 0.5
y = 0.5
yaw = 0.0
[[starts]]
x = 3.5
y = 3.5
"""


def write(tmp_path, text, name="w.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def clipped_volume_and_surface(solid, zlo, zhi):
    """Exact volume and surface of an upright box or cylinder clipped to heights [zlo, zhi]."""
    box = solid.aabb()
    h = max(0.0, min(box[1, 2], zhi) - max(box[0, 2], zlo))
    if solid.shape == "box":
        sx, sy = solid.size[:2]
        return sx * sy * h, 2 * (sx * sy + (sx + sy) * h)
    r = solid.size[0]
    return math.pi * r * r * h, 2 * math.pi * r * (r + h)


def test_shipped_worlds_are_listed():
    assert {"lab", "storeroom", "tworooms"} <= set(list_worlds())


@pytest.mark.parametrize("name", ["lab", "storeroom", "tworooms", "floor"])
def test_world_loads_with_starts_and_textured_surfaces(name):
    spec = load_world(name)
    assert spec.name == name and spec.path.is_file()
    assert spec.bounds.shape == (2, 3) and np.all(spec.bounds[1] > spec.bounds[0])
    assert len(spec.starts) >= 4
    assert all(obj.texture is not None and obj.texture.is_file() for obj in spec.objects)
    assert spec.objects[0].name == "floor"


def test_lab_is_the_papers_volume():
    spec = load_world("lab")
    np.testing.assert_allclose(spec.bounds, [[0, 0, 0], [4.1, 4.4, 0.7]])
    tops = [s.aabb()[1, 2] for s in spec.solids() if s.aabb()[0, 2] < 0.7 and "wall" not in s.name]
    assert max(tops) > 0.7                      # some clutter is taller than the volume
    kinds = {obj.kind for obj in spec.objects}
    assert kinds == {"box", "cylinder", "urdf"}


@pytest.mark.parametrize("name", ["lab", "storeroom", "tworooms"])
def test_ground_truth_volume_matches_the_primitives(name):
    spec = load_world(name)
    lo, hi = spec.bounds
    expected, tolerance = 0.0, 0.0
    for solid in spec.solids():
        box = solid.aabb()
        if box[1, 2] <= lo[2] or box[0, 2] >= hi[2] or np.any(box[1, :2] <= lo[:2]) or np.any(box[0, :2] >= hi[:2]):
            continue                            # floor and walls lie outside the volume
        assert np.all(box[0, :2] >= lo[:2] - 1e-9) and np.all(box[1, :2] <= hi[:2] + 1e-9), solid.name
        volume, surface = clipped_volume_and_surface(solid, lo[2], hi[2])
        expected += volume
        # Sampling at spacing h misplaces each face by at most h/2.
        tolerance += surface * MAX_SAMPLE_SPACING_M / 2
    coarse, fine = spec.ground_truth(0.1), spec.ground_truth(0.05)
    assert expected > 0.3
    assert abs(coarse.occupied_volume_m3 - expected) <= tolerance
    assert abs(fine.occupied_volume_m3 - expected) <= tolerance
    # Same samples at both voxel sizes: the volumes agree to rounding.
    assert fine.occupied_volume_m3 == pytest.approx(coarse.occupied_volume_m3, rel=1e-9)
    assert fine.occupied.sum() > coarse.occupied.sum()
    assert not np.any(fine.occupied & fine.free)


def test_ground_truth_uses_voxelgrid_indexing_and_coverage_shares(tmp_path):
    # A 5 cm slab covers exactly half of each voxel it lies in (its faces fall between samples).
    path = write(tmp_path, BASE.replace("size = [0.4, 0.4, 0.4]\nposition = [2.0, 2.0, 0.2]",
                                        "size = [0.05, 0.4, 0.2]\nposition = [1.025, 2.0, 0.1]"))
    gt = load_world(path).ground_truth(0.1)
    grid = VoxelGrid(0.1, [[0, 0, 0], [4, 4, 0.7]])
    np.testing.assert_array_equal(gt.grid.lo_index, grid.lo_index)
    np.testing.assert_array_equal(gt.grid.hi_index, grid.hi_index)
    assert gt.coverage.shape == grid.shape
    half = gt.coverage_at([[1.01, 1.85, 0.05], [1.04, 2.15, 0.15]])
    np.testing.assert_allclose(half, 0.5)
    assert gt.coverage_at([[1.15, 2.0, 0.05]])[0] == 0.0
    assert np.isnan(gt.coverage_at([[5.0, 2.0, 0.05]])[0])
    assert gt.occupied.sum() == 8 and gt.free.sum() == grid.n_voxels - 8        # 4 (y) x 2 (z) voxels at share 0.5
    assert gt.occupied_volume_m3 == pytest.approx(0.05 * 0.4 * 0.2)
    centres = gt.occupied_centres()
    np.testing.assert_allclose(centres[:, 0], 1.05)
    strict = compute_ground_truth(load_world(path).solids(), [[0, 0, 0], [4, 4, 0.7]], 0.1, occupied_share=0.6)
    assert strict.occupied.sum() == 0


def test_urdf_mesh_object_is_voxelised_and_loads_in_pybullet(tmp_path):
    (tmp_path / "cube.obj").write_text(
        "v 0 0 0\nv 0.3 0 0\nv 0.3 0.3 0\nv 0 0.3 0\nv 0 0 0.3\nv 0.3 0 0.3\nv 0.3 0.3 0.3\nv 0 0.3 0.3\n"
        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n")
    (tmp_path / "cube.urdf").write_text(
        '<robot name="cube"><link name="body"><collision><geometry><mesh filename="cube.obj"/></geometry>'
        '</collision><visual><geometry><mesh filename="cube.obj"/></geometry></visual></link></robot>')
    path = write(tmp_path, BASE.replace('type = "box"\nname = "crate"\nsize = [0.4, 0.4, 0.4]\nposition = [2.0, 2.0, 0.2]',
                                        'type = "urdf"\nname = "cube"\npath = "cube.urdf"\nposition = [1.5, 1.5, 0.0]'))
    spec = load_world(path)
    assert spec.ground_truth(0.05).occupied_volume_m3 == pytest.approx(0.027, rel=0.03)
    client = p.connect(p.DIRECT)
    try:
        body = spec.spawn(client)["cube"]
        lo, hi = p.getAABB(body, physicsClientId=client)
        np.testing.assert_allclose(lo, [1.5, 1.5, 0.0], atol=0.01)
        np.testing.assert_allclose(hi, [1.8, 1.8, 0.3], atol=0.01)
    finally:
        p.disconnect(client)


def test_pybullet_bodies_match_the_ground_truth_solids():
    spec = load_world("lab")
    solids = spec.solids()
    client = p.connect(p.DIRECT)
    try:
        bodies = spec.spawn(client)
        for obj in spec.objects:
            mine = [s.aabb() for s in solids if s.name == obj.name or s.name.startswith(obj.name + "/")]
            want = np.stack([np.min([b[0] for b in mine], axis=0), np.max([b[1] for b in mine], axis=0)])
            body = bodies[obj.name]
            links = range(-1, p.getNumJoints(body, physicsClientId=client))
            boxes = np.array([p.getAABB(body, k, physicsClientId=client) for k in links])
            got = np.stack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
            np.testing.assert_allclose(got, want, atol=0.012, err_msg=obj.name)
    finally:
        p.disconnect(client)


def test_to_dict_round_trips_through_toml(tmp_path):
    spec = load_world("lab")
    data = spec.to_dict()
    assert data["name"] == "lab" and data["bounds"] == [[0.0, 0.0, 0.0], [4.1, 4.4, 0.7]]
    path = tmp_path / "copy.toml"                                    # elsewhere: file paths must be absolute
    path.write_text(tomli_w.dumps(data))
    again = load_world(path)
    assert again.name == "lab" and again.starts == spec.starts
    assert [o.name for o in again.objects] == [o.name for o in spec.objects]
    assert again.ground_truth(0.1).occupied_volume_m3 == pytest.approx(spec.ground_truth(0.1).occupied_volume_m3)


def test_textures_are_deterministic_high_contrast_and_shipped():
    a = textures.make_texture("speckle", 7)
    np.testing.assert_array_equal(a, textures.make_texture("speckle", 7))
    assert not np.array_equal(a, textures.make_texture("speckle", 8))
    for name, image in textures.catalogue_textures().items():
        assert image.dtype == np.uint8 and image.shape == (textures.SIZE, textures.SIZE)
        assert image.min() == 0 and image.max() == 255 and image.std() > 60
        shipped = cv2.imread(str(textures.texture_path(name)), cv2.IMREAD_UNCHANGED)
        assert shipped is not None and shipped.shape == image.shape, name
        assert np.abs(shipped.astype(int) - image).max() <= 1, name
    with pytest.raises(ValueError, match="kind"):
        textures.make_texture("plaid", 1)
    with pytest.raises(ValueError, match="unknown texture"):
        textures.texture_path("no_such_texture")


BAD_CASES = {
    "malformed": (lambda t: t + "\nbounds = [", "malformed TOML"),
    "unknown top key": (lambda t: "gravity = 9.8\n" + t, r"top level: unknown key\(s\) gravity;"),
    "unknown object key": (lambda t: t.replace('name = "crate"', 'name = "crate"\nmass = 3.0'),
                           r"objects\[0\] \(crate\): unknown key\(s\) mass;"),
    "mistyped object key": (lambda t: t.replace('name = "crate"', 'name = "crate"\ncolour = [1, 0, 0]'),
                            r"unknown key\(s\) colour \(did you mean 'color'\?\)"),
    "unknown type": (lambda t: t.replace('type = "box"', 'type = "cone"'), r"objects\[0\].type: must be one of"),
    "size not numbers": (lambda t: t.replace("size = [0.4, 0.4, 0.4]", 'size = "big"'),
                         r"objects\[0\] \(crate\).size: must be a list of 3 numbers"),
    "negative size": (lambda t: t.replace("size = [0.4, 0.4, 0.4]", "size = [0.4, -0.4, 0.4]"),
                      r"size\[1\]: must be positive"),
    "zero bounds": (lambda t: t.replace("[4.0, 4.0, 0.7]]", "[4.0, 0.0, 0.7]]"), "bounds: must have positive size"),
    "negative bounds": (lambda t: t.replace("[4.0, 4.0, 0.7]]", "[4.0, 4.0, -0.7]]"), "bounds: must have positive size"),
    "no bounds": (lambda t: t.replace("bounds = [[0.0, 0.0, 0.0], [4.0, 4.0, 0.7]]\n", ""), "bounds: missing"),
    "missing urdf": (lambda t: t.replace('type = "box"\nname = "crate"\nsize = [0.4, 0.4, 0.4]',
                                         'type = "urdf"\nname = "crate"\npath = "nowhere.urdf"'),
                     r"objects\[0\] \(crate\).path: URDF file 'nowhere.urdf' does not exist"),
    "missing texture": (lambda t: t.replace('name = "crate"', 'name = "crate"\ntexture = "velvet"'),
                        "unknown texture 'velvet'"),
    "missing texture file": (lambda t: t.replace('name = "crate"', 'name = "crate"\ntexture = "gone.png"'),
                             "texture file 'gone.png' does not exist"),
    "saturated colour": (lambda t: t.replace('name = "crate"', 'name = "crate"\ncolor = [1.0, 0.0, 0.0]'),
                         "reserved for the robots' markers"),
    "start outside": (lambda t: t.replace("x = 0.5\ny = 0.5", "x = -1.0\ny = 0.5"),
                      r"starts\[0\]: .* not inside the bounds"),
    "start at the edge": (lambda t: t.replace("x = 0.5\ny = 0.5", "x = 0.1\ny = 0.5"),
                          r"starts\[0\]: .* not inside the bounds"),
    "start in obstacle": (lambda t: t.replace("x = 0.5\ny = 0.5", "x = 1.7\ny = 2.0"),
                          r"starts\[0\]: .* inside obstacle 'crate'"),
    "starts overlap": (lambda t: t.replace("x = 3.5\ny = 3.5", "x = 0.8\ny = 0.6"),
                       r"starts\[1\]: overlaps starts\[0\]"),
    "no starts": (lambda t: t[:t.index("[[starts]]")], "starts: at least one start pose"),
    "entrance in obstacle": (lambda t: t + "[entrance]\nx = 2.0\ny = 1.9\n", r"entrance: .* inside obstacle 'crate'"),
    "entrance outside": (lambda t: t + "[entrance]\nx = 5.0\ny = 1.0\n", r"entrance: .* not inside the bounds"),
    "entrance key": (lambda t: t + "[entrance]\nx = 0.5\ny = 2.0\nz = 0.0\n", r"entrance: unknown key\(s\) z; allowed: \['x', 'y', 'yaw'\]"),
    "entrance no y": (lambda t: t + "[entrance]\nx = 0.5\n", "entrance: missing key 'y'"),
    "duplicate names": (lambda t: t.replace('name = "crate"', 'name = "floor"'), "two objects are named 'floor'"),
    "bool number": (lambda t: t.replace("wall_height = 1.0", "wall_height = true"),
                    "room.wall_height: must be a finite number"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_world_files_name_the_file_and_the_problem(tmp_path, case):
    edit, message = BAD_CASES[case]
    path = write(tmp_path, edit(BASE), name=f"bad_{case.replace(' ', '_')}.toml")
    with pytest.raises(ValueError, match=message) as info:
        load_world(path)
    assert path.name in str(info.value)


def test_urdf_naming_a_missing_mesh_is_rejected(tmp_path):
    (tmp_path / "ghost.urdf").write_text(
        '<robot name="ghost"><link name="body"><collision><geometry><mesh filename="ghost.obj"/></geometry>'
        '</collision></link></robot>')
    path = write(tmp_path, BASE.replace('type = "box"\nname = "crate"\nsize = [0.4, 0.4, 0.4]',
                                        'type = "urdf"\nname = "crate"\npath = "ghost.urdf"'))
    with pytest.raises(ValueError, match=r"w.toml: object 'crate': .*ghost.urdf: mesh file 'ghost.obj'"):
        load_world(path)


def test_malformed_urdf_is_rejected(tmp_path):
    (tmp_path / "broken.urdf").write_text("<robot><link name='a'>")
    path = write(tmp_path, BASE.replace('type = "box"\nname = "crate"\nsize = [0.4, 0.4, 0.4]',
                                        'type = "urdf"\nname = "crate"\npath = "broken.urdf"'))
    with pytest.raises(ValueError, match="broken.urdf: cannot read URDF"):
        load_world(path)


def test_unknown_world_name_lists_the_shipped_ones():
    with pytest.raises(ValueError, match=r"unknown world 'atlantis'.*'lab'"):
        load_world("atlantis")
    with pytest.raises(ValueError, match=r"unknown world 'offcies' \(did you mean 'offices'\?\)"):
        load_world("offcies")


# -- world files cannot steer outputs or reads outside their folder ------------------------------------------

CUBE_OBJ = ("v 0 0 0\nv 0.3 0 0\nv 0.3 0.3 0\nv 0 0.3 0\nv 0 0 0.3\nv 0.3 0 0.3\nv 0.3 0.3 0.3\nv 0 0.3 0.3\n"
            "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n")


def _urdf(mesh):
    return (f'<robot name="cube"><link name="body"><collision><geometry><mesh filename="{mesh}"/></geometry>'
            '</collision></link></robot>')


@pytest.mark.parametrize("name", ["../../../elsewhere/EVIL", "a/b", "..", "lab.v2", "with space", "", "x" * 65])
def test_world_name_must_be_an_identifier(tmp_path, name):
    path = write(tmp_path, f"name = {name!r}\n" + BASE)
    with pytest.raises(ValueError, match="name: must be letters, digits"):
        load_world(path)


def test_identifier_names_are_accepted(tmp_path):
    assert load_world(write(tmp_path, 'name = "my-lab_2"\n' + BASE)).name == "my-lab_2"


@pytest.fixture
def outside(tmp_path):
    """A world folder ``w`` and, beside it, a folder ``outside`` holding a PNG, a URDF and a mesh."""
    (tmp_path / "w").mkdir()
    out = tmp_path / "outside"
    out.mkdir()
    (out / "t.png").write_bytes(textures.texture_path("crate").read_bytes())
    (out / "cube.obj").write_text(CUBE_OBJ)
    (out / "cube.urdf").write_text(_urdf("cube.obj"))
    return tmp_path


ESCAPES = {
    "texture": lambda t: t.replace('name = "crate"', 'name = "crate"\ntexture = "../outside/t.png"'),
    "floor texture": lambda t: t.replace("wall_height = 1.0", 'wall_height = 1.0\nfloor_texture = "../outside/t.png"'),
    "urdf": lambda t: t.replace('type = "box"\nname = "crate"\nsize = [0.4, 0.4, 0.4]',
                                'type = "urdf"\nname = "crate"\npath = "../outside/cube.urdf"'),
}


@pytest.mark.parametrize("case", sorted(ESCAPES))
def test_relative_paths_may_not_leave_the_world_folder(outside, case):
    path = write(outside / "w", ESCAPES[case](BASE))
    with pytest.raises(ValueError, match="outside .* and the shipped assets"):
        load_world(path)


@pytest.mark.parametrize("case", sorted(ESCAPES))
def test_absolute_paths_are_the_users_explicit_choice(outside, case):
    text = ESCAPES[case](BASE).replace("../outside/", f"{outside / 'outside'}/")
    load_world(write(outside / "w", text))


def test_urdf_mesh_may_not_leave_the_urdf_folder(outside):
    (outside / "w" / "cube.urdf").write_text(_urdf("../outside/cube.obj"))
    path = write(outside / "w", ESCAPES["urdf"](BASE).replace("../outside/cube.urdf", "cube.urdf"))
    with pytest.raises(ValueError, match="mesh of 'crate/body': '../outside/cube.obj' resolves to .* outside"):
        load_world(path)


def test_shipped_world_urdfs_still_resolve():
    assert any(obj.kind == "urdf" for obj in load_world("lab").objects)


def test_world_with_too_many_objects_is_refused(tmp_path):
    from labsim.world import MAX_OBJECTS

    boxes = "".join(f'[[objects]]\ntype = "box"\nsize = [0.01, 0.01, 0.01]\nposition = [{1 + (i % 100) * 0.02:.2f}, '
                    f'{1 + (i // 100) * 0.02:.2f}, 0.3]\n' for i in range(MAX_OBJECTS))     # and the crate
    text = BASE.replace("[[starts]]", boxes + "[[starts]]", 1)
    with pytest.raises(ValueError, match=f"{MAX_OBJECTS + 1} objects, more than the {MAX_OBJECTS}"):
        load_world(write(tmp_path, text))


@pytest.mark.parametrize("position", ["[52.0, 2.0, 0.2]", "[2.0, -50.0, 0.2]"])
def test_object_outside_the_room_is_refused(tmp_path, position):
    path = write(tmp_path, BASE.replace("position = [2.0, 2.0, 0.2]", f"position = {position}"))
    with pytest.raises(ValueError, match=r"objects\[0\] \(crate\).position: .* outside the bounds"):
        load_world(path)


def test_the_entrance_is_declared_or_the_first_start(tmp_path):
    plain = load_world(write(tmp_path, BASE))
    assert plain.entrance == plain.starts[0]
    spec = load_world(write(tmp_path, BASE + "[entrance]\nx = 0.4\ny = 2.0\nyaw = 0.5\n", name="door.toml"))
    assert spec.entrance == (0.4, 2.0, 0.5) and spec.to_dict()["entrance"] == {"x": 0.4, "y": 2.0, "yaw": 0.5}


FLOOR_ROOMS = {"s1": (3, 6.25, 0, 4.4), "s2": (6.25, 9.5, 0, 4.4), "s3": (9.5, 12.75, 0, 4.4), "s4": (12.75, 16, 0, 4.4),
               "n1": (3, 6.25, 5.6, 10), "n2": (6.25, 9.5, 5.6, 10), "n3": (9.5, 12.75, 5.6, 10),
               "n4": (12.75, 16, 5.6, 10)}
"""The floor's rooms (x0, x1, y0, y1), m, off the corridor along y = 4.45..5.55; the lobby is x < 3."""


def test_the_floor_is_a_large_world_of_furnished_rooms_behind_doors_reachable_from_its_entrance():
    from scipy import ndimage

    from labsim.robot import scout_footprint

    spec = load_world("floor")
    size = spec.bounds[1] - spec.bounds[0]
    assert size[0] * size[1] >= 150 and len(spec.starts) >= 8
    for row in ("corridor_south", "corridor_north"):               # one 0.9 m door into each room
        walls = sorted((o.position[0] - o.size[0] / 2, o.position[0] + o.size[0] / 2)
                       for o in spec.objects if o.name.startswith(row))
        assert np.allclose([b[0] - a[1] for a, b in zip(walls, walls[1:])], 0.9)
    radius, height = scout_footprint()
    clearance = spec.clearance_map(height, resolution_m=0.02)
    labels, _ = ndimage.label(clearance.distance > radius, structure=np.ones((3, 3), dtype=bool))

    def cells(x0, x1, y0, y1):
        i = slice(*np.floor((np.array([x0, x1]) - clearance.origin[0]) / 0.02).astype(int))
        j = slice(*np.floor((np.array([y0, y1]) - clearance.origin[1]) / 0.02).astype(int))
        return labels[i, j]

    door = labels[tuple(np.floor((np.array(spec.entrance[:2]) - clearance.origin) / 0.02).astype(int))]
    assert door > 0
    for name, (x0, x1, y0, y1) in FLOOR_ROOMS.items():
        assert (cells(x0, x1, y0, y1) == door).mean() > 0.3, f"room {name} is not reachable from the entrance"
        furniture = [o for o in spec.objects if not o.name.startswith(("floor", "wall", "corridor", "divider", "lobby"))
                     and x0 < o.position[0] < x1 and y0 < o.position[1] < y1]
        assert len(furniture) >= 3, f"room {name} holds {len(furniture)} pieces of furniture"


def test_ground_truth_sampled_in_slabs_is_the_same(monkeypatch):
    from labsim import groundtruth
    from labsim.solids import Solid
    from labsim.transforms import transform
    solids = [Solid("box", transform([0.5, 0.6, 0.2]), (0.7, 0.3, 0.4)),
              Solid("box", transform([1.1, 0.9, 0.3], [0.0, 0.0, 0.5]), (0.4, 0.6, 0.5))]
    bounds = [[0.0, 0.0, 0.0], [1.6, 1.4, 0.6]]
    whole = compute_ground_truth(solids, bounds, 0.1).coverage
    assert 0 < whole.max() and whole.min() == 0
    monkeypatch.setattr(groundtruth, "SLAB_SAMPLES", 1)        # one voxel layer a slab
    monkeypatch.setattr(groundtruth, "SOLID_SAMPLES", 20000)   # a solid a few rows at a time
    np.testing.assert_array_equal(compute_ground_truth(solids, bounds, 0.1).coverage, whole)


def test_the_coverage_grown_round_the_truth_is_the_coverage_of_the_grown_box():
    from labsim.groundtruth import box_coverage, grown_coverage
    from labsim.solids import Solid
    from labsim.transforms import transform
    solids = [Solid("box", transform([0.5, 0.6, 0.2]), (1.4, 0.3, 0.4)),             # through the bounds' side
              Solid("box", transform([0.8, 0.7, 0.75], [0.0, 0.0, 0.5]), (0.4, 0.6, 0.5))]   # above them
    truth = compute_ground_truth(solids, [[0.0, 0.0, 0.0], [1.0, 1.4, 0.6]], 0.1)
    lo, hi = truth.grid.lo_index - [2, 1, 1], truth.grid.hi_index + [1, 3, 5]
    np.testing.assert_array_equal(grown_coverage(truth, solids, lo, hi), box_coverage(solids, lo, hi, 0.1))
    with pytest.raises(ValueError, match="must hold the truth's"):
        grown_coverage(truth, solids, lo + [3, 0, 0], hi)
