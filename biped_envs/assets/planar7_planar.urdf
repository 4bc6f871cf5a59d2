<?xml version="1.0"?>
<!-- Generated from reference.robots (planar7 with its sagittal-plane rig) by `python -m biped_envs.assets`;
     source: Al-Shuka, Corves, Vanderborght & Zhu (2019), sections 1.1-1.2; Winter's anthropometric Table 4.1. Do not edit: change the description and regenerate. -->
<robot name="planar7">
  <link name="rig_world">
    <inertial><mass value="0"/><inertia ixx="1e-10" ixy="0" ixz="0" iyy="1e-10" iyz="0" izz="1e-10"/></inertial>
  </link>
  <link name="rig_x_carriage">
    <inertial><mass value="1e-06"/><inertia ixx="1e-10" ixy="0" ixz="0" iyy="1e-10" iyz="0" izz="1e-10"/></inertial>
  </link>
  <link name="rig_z_carriage">
    <inertial><mass value="1e-06"/><inertia ixx="1e-10" ixy="0" ixz="0" iyy="1e-10" iyz="0" izz="1e-10"/></inertial>
  </link>
  <joint name="rig_x" type="prismatic">
    <parent link="rig_world"/>
    <child link="rig_x_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="rig_z" type="prismatic">
    <parent link="rig_x_carriage"/>
    <child link="rig_z_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="rig_pitch" type="revolute">
    <parent link="rig_z_carriage"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="-3.141592653589793 -1.5707963267948966 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.034 0 -0.133" rpy="0 1.5707963267948966 0"/>
      <mass value="1.0150000000000001"/>
      <inertia ixx="0.00045675000000000007" ixy="0" ixz="0" iyy="0.0097182418375" iyz="0" izz="0.0097182418375"/>
    </inertial>
    <visual>
      <origin xyz="0.034 0 -0.133" rpy="0 0 0"/>
      <geometry><box size="0.068 0.1 0.266"/></geometry>
      <material name="r_foot_0"><color rgba="0.25 0.25 0.28 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.034 0 -0.133" rpy="0 0 0"/>
      <geometry><box size="0.068 0.1 0.266"/></geometry>
    </collision>
  </link>
  <link name="r_shank">
    <inertial>
      <origin xyz="0.24381000000000003 0 0" rpy="0 0 0"/>
      <mass value="3.255"/>
      <inertia ixx="0.00406875" ixy="0" ixz="0" iyy="0.054891081798" iyz="0" izz="0.054891081798"/>
    </inertial>
    <visual>
      <origin xyz="0.24381000000000003 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
      <geometry><cylinder radius="0.05" length="0.43"/></geometry>
      <material name="r_shank_0"><color rgba="0.3 0.45 0.7 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.24381000000000003 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
      <geometry><cylinder radius="0.05" length="0.43"/></geometry>
    </collision>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.24380999999999997 0 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="0.0196875" ixy="0" ixz="0" iyy="0.13503302470000003" iyz="0" izz="0.13503302470000003"/>
    </inertial>
    <visual>
      <origin xyz="0.24380999999999997 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
      <geometry><cylinder radius="0.075" length="0.43"/></geometry>
      <material name="r_thigh_0"><color rgba="0.3 0.45 0.7 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.24380999999999997 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
      <geometry><cylinder radius="0.075" length="0.43"/></geometry>
    </collision>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.315504 0 0.09" rpy="0 0 0"/>
      <mass value="47.46"/>
      <inertia ixx="0.533925" ixy="0" ixz="0" iyy="2.9658703321497604" iyz="0" izz="2.9658703321497604"/>
    </inertial>
    <visual>
      <origin xyz="0.315504 0 0.09" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.504 0.33999999999999997 0.22"/></geometry>
      <material name="torso_0"><color rgba="0.85 0.7 0.55 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.315504 0 0.09" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.504 0.33999999999999997 0.22"/></geometry>
    </collision>
  </link>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.18618999999999997 0 0" rpy="0 0 -3.141592653589793"/>
      <mass value="7.0"/>
      <inertia ixx="0.0196875" ixy="0" ixz="0" iyy="0.13503302470000003" iyz="0" izz="0.13503302470000003"/>
    </inertial>
    <visual>
      <origin xyz="0.18618999999999997 0 0" rpy="-1.5707963267948966 0 1.5707963267948968"/>
      <geometry><cylinder radius="0.075" length="0.43"/></geometry>
      <material name="l_thigh_0"><color rgba="0.3 0.45 0.7 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.18618999999999997 0 0" rpy="-1.5707963267948966 0 1.5707963267948968"/>
      <geometry><cylinder radius="0.075" length="0.43"/></geometry>
    </collision>
  </link>
  <link name="l_shank">
    <inertial>
      <origin xyz="0.1861899999999999 0 0" rpy="0 0 -3.141592653589793"/>
      <mass value="3.255"/>
      <inertia ixx="0.00406875" ixy="0" ixz="0" iyy="0.054891081798" iyz="0" izz="0.054891081798"/>
    </inertial>
    <visual>
      <origin xyz="0.1861899999999999 0 0" rpy="-1.5707963267948966 0 1.5707963267948968"/>
      <geometry><cylinder radius="0.05" length="0.43"/></geometry>
      <material name="l_shank_0"><color rgba="0.3 0.45 0.7 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.1861899999999999 0 0" rpy="-1.5707963267948966 0 1.5707963267948968"/>
      <geometry><cylinder radius="0.05" length="0.43"/></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.03399999999999996 -0.07299999999999987 0" rpy="0 0 1.5707963267948966"/>
      <mass value="1.0150000000000001"/>
      <inertia ixx="0.00045675000000000007" ixy="0" ixz="0" iyy="0.0097182418375" iyz="0" izz="0.0097182418375"/>
    </inertial>
    <visual>
      <origin xyz="0.03399999999999996 -0.07299999999999987 0" rpy="-1.5707963267948966 0 -3.141592653589793"/>
      <geometry><box size="0.068 0.1 0.266"/></geometry>
      <material name="l_foot_0"><color rgba="0.25 0.25 0.28 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.03399999999999996 -0.07299999999999987 0" rpy="-1.5707963267948966 0 -3.141592653589793"/>
      <geometry><box size="0.068 0.1 0.266"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle" type="revolute">
    <parent link="r_foot"/>
    <child link="r_shank"/>
    <origin xyz="0.068 0 -0.206" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="150.0" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_shank"/>
    <child link="r_thigh"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3" upper="0" effort="150.0" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_hip" type="revolute">
    <parent link="r_thigh"/>
    <child link="torso"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="2.0" effort="200.0" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_hip" type="revolute">
    <parent link="torso"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0.18" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="0.6" effort="200.0" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.3" effort="150.0" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_ankle" type="revolute">
    <parent link="l_shank"/>
    <child link="l_foot"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="150.0" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
