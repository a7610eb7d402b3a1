<?xml version="1.0"?>
<!-- Scout-like differential-drive robot (Nomadic Technologies Scout, as in Rocha, Dias & Carvalho).
     Frames: base_link origin on the floor below the axis of the body, x forward, z up.
     Body: cylinder 0.41 m across, 0.05-0.35 m high; two drive wheels and a rear caster;
     16 sonar transducers (sonar_00..sonar_15, x axis = beam axis) every 22.5 deg at 0.30 m;
     stereo head: stereo_rig pitched 12 deg towards the floor, left_camera/right_camera 0.09 m apart
     (x axis = viewing direction); marker plate on top, behind the cameras, carrying marker_front
     and marker_back, whose colours are set per robot at load time.
     labsim.robot reads its geometry (footprint, sonar, camera and marker frames) from this file. -->
<robot name="scout">
  <material name="body"><color rgba="0.22 0.22 0.24 1"/></material>
  <material name="tire"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="transducer"><color rgba="0.35 0.33 0.30 1"/></material>
  <material name="head"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="lens"><color rgba="0.02 0.02 0.02 1"/></material>
  <material name="plate"><color rgba="0.12 0.12 0.12 1"/></material>
  <material name="marker"><color rgba="1 1 1 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="23.0"/><inertia ixx="0.2300" iyy="0.2300" izz="0.2300" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><cylinder radius="0.205" length="0.3"/></geometry><material name="body"/></visual>
    <collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><cylinder radius="0.205" length="0.3"/></geometry></collision>
  </link>
  <link name="left_wheel">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.0050" iyy="0.0050" izz="0.0050" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry><material name="tire"/></visual>
    <collision><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry></collision>
  </link>
  <joint name="left_wheel_joint" type="continuous"><parent link="base_link"/><child link="left_wheel"/><origin xyz="0 0.16 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <link name="right_wheel">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.0050" iyy="0.0050" izz="0.0050" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry><material name="tire"/></visual>
    <collision><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.05" length="0.03"/></geometry></collision>
  </link>
  <joint name="right_wheel_joint" type="continuous"><parent link="base_link"/><child link="right_wheel"/><origin xyz="0 -0.16 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <link name="caster">
    <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia ixx="0.0020" iyy="0.0020" izz="0.0020" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.025"/></geometry><material name="tire"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.025"/></geometry></collision>
  </link>
  <joint name="caster_joint" type="fixed"><parent link="base_link"/><child link="caster"/><origin xyz="-0.15 0 0.025" rpy="0 0 0"/></joint>
  <link name="sonar_00">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_00_joint" type="fixed"><parent link="base_link"/><child link="sonar_00"/><origin xyz="0.205000 0.000000 0.3" rpy="0 0 0.000000"/></joint>
  <link name="sonar_01">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_01_joint" type="fixed"><parent link="base_link"/><child link="sonar_01"/><origin xyz="0.189395 0.078450 0.3" rpy="0 0 0.392699"/></joint>
  <link name="sonar_02">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_02_joint" type="fixed"><parent link="base_link"/><child link="sonar_02"/><origin xyz="0.144957 0.144957 0.3" rpy="0 0 0.785398"/></joint>
  <link name="sonar_03">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_03_joint" type="fixed"><parent link="base_link"/><child link="sonar_03"/><origin xyz="0.078450 0.189395 0.3" rpy="0 0 1.178097"/></joint>
  <link name="sonar_04">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_04_joint" type="fixed"><parent link="base_link"/><child link="sonar_04"/><origin xyz="0.000000 0.205000 0.3" rpy="0 0 1.570796"/></joint>
  <link name="sonar_05">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_05_joint" type="fixed"><parent link="base_link"/><child link="sonar_05"/><origin xyz="-0.078450 0.189395 0.3" rpy="0 0 1.963495"/></joint>
  <link name="sonar_06">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_06_joint" type="fixed"><parent link="base_link"/><child link="sonar_06"/><origin xyz="-0.144957 0.144957 0.3" rpy="0 0 2.356194"/></joint>
  <link name="sonar_07">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_07_joint" type="fixed"><parent link="base_link"/><child link="sonar_07"/><origin xyz="-0.189395 0.078450 0.3" rpy="0 0 2.748894"/></joint>
  <link name="sonar_08">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_08_joint" type="fixed"><parent link="base_link"/><child link="sonar_08"/><origin xyz="-0.205000 0.000000 0.3" rpy="0 0 3.141593"/></joint>
  <link name="sonar_09">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_09_joint" type="fixed"><parent link="base_link"/><child link="sonar_09"/><origin xyz="-0.189395 -0.078450 0.3" rpy="0 0 3.534292"/></joint>
  <link name="sonar_10">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_10_joint" type="fixed"><parent link="base_link"/><child link="sonar_10"/><origin xyz="-0.144957 -0.144957 0.3" rpy="0 0 3.926991"/></joint>
  <link name="sonar_11">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_11_joint" type="fixed"><parent link="base_link"/><child link="sonar_11"/><origin xyz="-0.078450 -0.189395 0.3" rpy="0 0 4.319690"/></joint>
  <link name="sonar_12">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_12_joint" type="fixed"><parent link="base_link"/><child link="sonar_12"/><origin xyz="-0.000000 -0.205000 0.3" rpy="0 0 4.712389"/></joint>
  <link name="sonar_13">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_13_joint" type="fixed"><parent link="base_link"/><child link="sonar_13"/><origin xyz="0.078450 -0.189395 0.3" rpy="0 0 5.105088"/></joint>
  <link name="sonar_14">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_14_joint" type="fixed"><parent link="base_link"/><child link="sonar_14"/><origin xyz="0.144957 -0.144957 0.3" rpy="0 0 5.497787"/></joint>
  <link name="sonar_15">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.002 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.006"/></geometry><material name="transducer"/></visual>
  </link>
  <joint name="sonar_15_joint" type="fixed"><parent link="base_link"/><child link="sonar_15"/><origin xyz="0.189395 -0.078450 0.3" rpy="0 0 5.890486"/></joint>
  <link name="mast">
    <inertial><origin xyz="0 0 0"/><mass value="0.3"/><inertia ixx="0.0030" iyy="0.0030" izz="0.0030" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.0575" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.115"/></geometry><material name="head"/></visual>
    <collision><origin xyz="0 0 0.0575" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.115"/></geometry></collision>
  </link>
  <joint name="mast_joint" type="fixed"><parent link="base_link"/><child link="mast"/><origin xyz="0.03 0 0.35" rpy="0 0 0"/></joint>
  <link name="stereo_rig">
    <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia ixx="0.0020" iyy="0.0020" izz="0.0020" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.026 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.16 0.04"/></geometry><material name="head"/></visual>
    <collision><origin xyz="-0.026 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.16 0.04"/></geometry></collision>
  </link>
  <joint name="stereo_rig_joint" type="fixed"><parent link="base_link"/><child link="stereo_rig"/><origin xyz="0.1 0 0.44" rpy="0 0.209440 0"/></joint>
  <link name="left_camera">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.004 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.008"/></geometry><material name="lens"/></visual>
  </link>
  <joint name="left_camera_joint" type="fixed"><parent link="stereo_rig"/><child link="left_camera"/><origin xyz="0 0.045 0" rpy="0 0 0"/></joint>
  <link name="right_camera">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.004 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.008"/></geometry><material name="lens"/></visual>
  </link>
  <joint name="right_camera_joint" type="fixed"><parent link="stereo_rig"/><child link="right_camera"/><origin xyz="0 -0.045 0" rpy="0 0 0"/></joint>
  <link name="marker_plate">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="0.0010" iyy="0.0010" izz="0.0010" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.28 0.09 0.01"/></geometry><material name="plate"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.28 0.09 0.01"/></geometry></collision>
  </link>
  <joint name="marker_plate_joint" type="fixed"><parent link="base_link"/><child link="marker_plate"/><origin xyz="-0.06 0 0.47" rpy="0 0 0"/></joint>
  <link name="marker_front">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.004"/></geometry><material name="marker"/></visual>
  </link>
  <joint name="marker_front_joint" type="fixed"><parent link="base_link"/><child link="marker_front"/><origin xyz="0.04 0 0.477" rpy="0 0 0"/></joint>
  <link name="marker_back">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.004"/></geometry><material name="marker"/></visual>
  </link>
  <joint name="marker_back_joint" type="fixed"><parent link="base_link"/><child link="marker_back"/><origin xyz="-0.15 0 0.477" rpy="0 0 0"/></joint>
</robot>
