<?xml version="1.0"?>
<!-- A table 1.2 m x 0.7 m, 0.62 m high: a 3 cm top on four 5 cm legs.
     Root frame: on the floor, under the centre of the top. The top's underside
     (0.59 m) clears a Scout (0.48 m), which can drive between the legs. -->
<robot name="table">
  <material name="wood"><color rgba="0.8 0.7 0.55 1"/></material>
  <link name="top">
    <inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.605"/><geometry><box size="1.2 0.7 0.03"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0 0 0.605"/><geometry><box size="1.2 0.7 0.03"/></geometry></collision>
  </link>
  <link name="leg_1"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><geometry><box size="0.05 0.05 0.59"/></geometry><material name="wood"/></visual><collision><geometry><box size="0.05 0.05 0.59"/></geometry></collision></link>
  <link name="leg_2"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><geometry><box size="0.05 0.05 0.59"/></geometry><material name="wood"/></visual><collision><geometry><box size="0.05 0.05 0.59"/></geometry></collision></link>
  <link name="leg_3"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><geometry><box size="0.05 0.05 0.59"/></geometry><material name="wood"/></visual><collision><geometry><box size="0.05 0.05 0.59"/></geometry></collision></link>
  <link name="leg_4"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><geometry><box size="0.05 0.05 0.59"/></geometry><material name="wood"/></visual><collision><geometry><box size="0.05 0.05 0.59"/></geometry></collision></link>
  <joint name="leg_1_joint" type="fixed"><parent link="top"/><child link="leg_1"/><origin xyz="0.55 0.3 0.295"/></joint>
  <joint name="leg_2_joint" type="fixed"><parent link="top"/><child link="leg_2"/><origin xyz="-0.55 0.3 0.295"/></joint>
  <joint name="leg_3_joint" type="fixed"><parent link="top"/><child link="leg_3"/><origin xyz="0.55 -0.3 0.295"/></joint>
  <joint name="leg_4_joint" type="fixed"><parent link="top"/><child link="leg_4"/><origin xyz="-0.55 -0.3 0.295"/></joint>
</robot>
