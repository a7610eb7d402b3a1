<?xml version="1.0"?>
<!-- An open shelf 1.0 m wide (x), 0.35 m deep (y), 1.2 m tall: two 2 cm side panels, a 1 cm back
     panel on the +y side and five 2 cm boards. Root frame: on the floor, under the shelf's centre. -->
<robot name="shelf">
  <material name="board"><color rgba="0.7 0.65 0.6 1"/></material>
  <link name="side_left">
    <inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.49 0 0.6"/><geometry><box size="0.02 0.35 1.2"/></geometry><material name="board"/></visual><collision><origin xyz="-0.49 0 0.6"/><geometry><box size="0.02 0.35 1.2"/></geometry></collision>
  </link>
  <link name="side_right"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.02 0.35 1.2"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.02 0.35 1.2"/></geometry></collision></link>
  <joint name="side_right_joint" type="fixed"><parent link="side_left"/><child link="side_right"/><origin xyz="0.49 0 0.6"/></joint>
  <link name="back"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.96 0.01 1.2"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.96 0.01 1.2"/></geometry></collision></link>
  <joint name="back_joint" type="fixed"><parent link="side_left"/><child link="back"/><origin xyz="0 0.17 0.6"/></joint>
  <link name="board_0"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry></collision></link>
  <joint name="board_0_joint" type="fixed"><parent link="side_left"/><child link="board_0"/><origin xyz="0 -0.005 0.06"/></joint>
  <link name="board_1"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry></collision></link>
  <joint name="board_1_joint" type="fixed"><parent link="side_left"/><child link="board_1"/><origin xyz="0 -0.005 0.34"/></joint>
  <link name="board_2"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry></collision></link>
  <joint name="board_2_joint" type="fixed"><parent link="side_left"/><child link="board_2"/><origin xyz="0 -0.005 0.62"/></joint>
  <link name="board_3"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry></collision></link>
  <joint name="board_3_joint" type="fixed"><parent link="side_left"/><child link="board_3"/><origin xyz="0 -0.005 0.9"/></joint>
  <link name="board_4"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial><visual><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry><material name="board"/></visual><collision><origin xyz="0 0 0"/><geometry><box size="0.96 0.34 0.02"/></geometry></collision></link>
  <joint name="board_4_joint" type="fixed"><parent link="side_left"/><child link="board_4"/><origin xyz="0 -0.005 1.19"/></joint>
</robot>
