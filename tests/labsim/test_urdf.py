"""labsim.urdf: collision solids of URDF files, placed through their joint chain."""
import numpy as np
import pytest

import labsim.groundtruth
from labsim.transforms import transform
from labsim.urdf import urdf_solids

TWO_LINKS = """<robot name="arm">
  <link name="base"><collision><geometry><cylinder radius="0.1" length="0.4"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="0 0.5 0"/><geometry><box size="0.2 0.4 0.6"/></geometry></collision></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="tip"/>
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
</robot>"""


def test_solids_are_placed_through_the_joint_chain_and_scaled(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(TWO_LINKS)
    base, tip = urdf_solids(path, transform([0.0, 0.0, 1.0]), scale=2.0, name="arm")
    assert (base.shape, base.name, tip.shape, tip.name) == ("cylinder", "arm/base", "box", "arm/tip")
    np.testing.assert_allclose(base.size, [0.2, 0.2, 0.8])
    np.testing.assert_allclose(base.pose[:3, 3], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(tip.size, [0.4, 0.8, 1.2])
    # joint at x = 2 (scaled), turned 90 degrees about z: the tip's +y offset (1 m scaled) points along -x
    np.testing.assert_allclose(tip.pose[:3, 3], [1.0, 0.0, 1.0], atol=1e-12)
    # and the box turned with it: its 0.8 m edge lies along x, its 0.4 m edge along y
    assert tip.contains([[1.35, 0.0, 1.0], [1.0, 0.15, 1.0]]).all()
    assert not tip.contains([[1.0, 0.3, 1.0]]).any()


@pytest.mark.parametrize("text, message", [
    ("<robot><link name='a'>", "cannot read URDF"),
    ("<model/>", "not a URDF file"),
    ("<robot/>", "has no <link>"),
    ("<robot><link name='a'/><link name='b'/></robot>", "exactly one root link"),
    ("<robot><link name='a'/><joint name='j'><parent link='a'/><child link='z'/></joint></robot>",
     "joint 'j' must name an existing parent and child link"),
    ("<robot><link name='a'><collision><origin xyz='1 2'/><geometry><sphere radius='1'/></geometry>"
     "</collision></link></robot>", "origin xyz must be 3 numbers"),
    ("<robot><link name='a'><collision><geometry><capsule radius='1' length='1'/></geometry>"
     "</collision></link></robot>", "unsupported geometry <capsule>"),
])
def test_malformed_urdf_names_the_file_and_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(ValueError, match=f"bad.urdf: .*{message}"):
        urdf_solids(path)


def test_the_ground_truth_module_still_exports_the_parser_and_its_solids():
    from labsim.clearance import ClearanceMap
    from labsim.solids import Solid
    from labsim.transforms import rpy_matrix

    assert labsim.groundtruth.urdf_solids is urdf_solids and labsim.groundtruth.transform is transform
    assert labsim.groundtruth.Solid is Solid and labsim.groundtruth.ClearanceMap is ClearanceMap
    assert labsim.groundtruth.rpy_matrix is rpy_matrix
