<?xml version="1.0"?>
<!-- Generated from reference.robots (spejbl) by `python -m biped_envs.assets`;
     source: Tlalolini, Aoustin & Chevallereau (2008), sections 2.1-2.2, Tables 1-2. Do not edit: change the description and regenerate. -->
<robot name="spejbl">
  <link name="r_foot">
    <inertial>
      <origin xyz="0.006205479452054794 0 -0.09" rpy="0 1.5707963267948966 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.0003277512557077625" ixy="0" ixz="0" iyy="0.0008417512557077624" iyz="0" izz="0.0011233333333333332"/>
    </inertial>
    <visual>
      <origin xyz="0.003 0 -0.09" rpy="0 0 0"/>
      <geometry><box size="0.006 0.11 0.18"/></geometry>
      <material name="r_foot_0"><color rgba="0.85 0.45 0.15 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.003 0 -0.09" rpy="0 0 0"/>
      <geometry><box size="0.006 0.11 0.18"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.020999999999999998 0 -0.09" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.04"/></geometry>
      <material name="r_foot_1"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.020999999999999998 0 -0.09" rpy="0 0 0"/>
      <geometry><box size="0.03 0.02 0.04"/></geometry>
    </collision>
  </link>
  <link name="r_ankle">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
      <mass value="0.065"/>
      <inertia ixx="7.0416666666666664e-06" ixy="0" ixz="0" iyy="1.0833333333333334e-05" iyz="0" izz="1.3541666666666668e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
      <material name="r_ankle_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
    </collision>
  </link>
  <link name="r_shin">
    <inertial>
      <origin xyz="0.060000000000000005 0 0" rpy="1.5707963267948966 0 -3.141592653589793"/>
      <mass value="0.05"/>
      <inertia ixx="5.416666666666667e-06" ixy="0" ixz="0" iyy="6.166666666666666e-05" iyz="0" izz="6.374999999999999e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.060000000000000005 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.12 0.03 0.02"/></geometry>
      <material name="r_shin_0"><color rgba="0.75 0.76 0.8 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.060000000000000005 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.12 0.03 0.02"/></geometry>
    </collision>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.06 0 0" rpy="1.5707963267948966 0 -3.141592653589793"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="0.000153" iyz="0" izz="0.00016"/>
    </inertial>
    <visual>
      <origin xyz="0.06 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.12 0.04 0.03"/></geometry>
      <material name="r_thigh_0"><color rgba="0.75 0.76 0.8 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.06 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.12 0.04 0.03"/></geometry>
    </collision>
  </link>
  <link name="r_hip_pitch_roll">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
      <mass value="0.08666666666666667"/>
      <inertia ixx="9.388888888888889e-06" ixy="0" ixz="0" iyy="1.4444444444444446e-05" iyz="0" izz="1.8055555555555558e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
      <material name="r_hip_pitch_roll_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
    </collision>
  </link>
  <link name="r_hip_roll_yaw">
    <inertial>
      <origin xyz="0 0.025000000000000022 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
      <mass value="0.08666666666666667"/>
      <inertia ixx="9.388888888888889e-06" ixy="0" ixz="0" iyy="1.4444444444444446e-05" iyz="0" izz="1.8055555555555558e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.025000000000000022 0" rpy="0 0 1.5707963267948966"/>
      <geometry><box size="0.02 0.03 0.04"/></geometry>
      <material name="r_hip_roll_yaw_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0.025000000000000022 0" rpy="0 0 1.5707963267948966"/>
      <geometry><box size="0.02 0.03 0.04"/></geometry>
    </collision>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.06500000000000002 0 0.11230769230769233" rpy="1.5707963267948966 1.5707963267948966 0"/>
      <mass value="0.5633333333333334"/>
      <inertia ixx="0.0017001111111111112" ixy="0" ixz="0" iyy="0.0017621111111111116" iyz="0" izz="0.003202222222222223"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04999999999999999" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.04 0.02 0.03"/></geometry>
      <material name="torso_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.04999999999999999" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.04 0.02 0.03"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.13 0 0.04999999999999999" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.04 0.02 0.03"/></geometry>
      <material name="torso_1"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.13 0 0.04999999999999999" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.04 0.02 0.03"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.06500000000000002 0 0.14" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.14 0.16 0.06"/></geometry>
      <material name="torso_2"><color rgba="0.2 0.4 0.75 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.06500000000000002 0 0.14" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.14 0.16 0.06"/></geometry>
    </collision>
  </link>
  <link name="l_hip_yaw_roll">
    <inertial>
      <origin xyz="0 0 0.025000000000000022" rpy="3.141592653589793 0 1.5707963267948966"/>
      <mass value="0.08666666666666667"/>
      <inertia ixx="9.388888888888889e-06" ixy="0" ixz="0" iyy="1.4444444444444446e-05" iyz="0" izz="1.8055555555555558e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025000000000000022" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.02 0.03 0.04"/></geometry>
      <material name="l_hip_yaw_roll_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.025000000000000022" rpy="1.5707963267948966 -1.5707963267948966 0"/>
      <geometry><box size="0.02 0.03 0.04"/></geometry>
    </collision>
  </link>
  <link name="l_hip_roll_pitch">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
      <mass value="0.08666666666666667"/>
      <inertia ixx="9.388888888888889e-06" ixy="0" ixz="0" iyy="1.4444444444444446e-05" iyz="0" izz="1.8055555555555558e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
      <material name="l_hip_roll_pitch_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
    </collision>
  </link>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.06000000000000005 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="0.000153" iyz="0" izz="0.00016"/>
    </inertial>
    <visual>
      <origin xyz="0.06000000000000005 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.12 0.04 0.03"/></geometry>
      <material name="l_thigh_0"><color rgba="0.75 0.76 0.8 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.06000000000000005 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.12 0.04 0.03"/></geometry>
    </collision>
  </link>
  <link name="l_shin">
    <inertial>
      <origin xyz="0.06000000000000001 0 0" rpy="1.5707963267948966 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="5.416666666666667e-06" ixy="0" ixz="0" iyy="6.166666666666666e-05" iyz="0" izz="6.374999999999999e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.06000000000000001 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.12 0.03 0.02"/></geometry>
      <material name="l_shin_0"><color rgba="0.75 0.76 0.8 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.06000000000000001 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.12 0.03 0.02"/></geometry>
    </collision>
  </link>
  <link name="l_ankle">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267948966 1.5707963267948966 0"/>
      <mass value="0.065"/>
      <inertia ixx="7.0416666666666664e-06" ixy="0" ixz="0" iyy="1.0833333333333334e-05" iyz="0" izz="1.3541666666666668e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
      <material name="l_ankle_0"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.03 0.04 0.02"/></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.03579452054794525 0 0" rpy="-3.141592653589793 -1.5707963267948966 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.0003277512557077625" ixy="0" ixz="0" iyy="0.0008417512557077624" iyz="0" izz="0.0011233333333333332"/>
    </inertial>
    <visual>
      <origin xyz="0.03900000000000004 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.006 0.11 0.18"/></geometry>
      <material name="l_foot_0"><color rgba="0.85 0.45 0.15 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.03900000000000004 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.006 0.11 0.18"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.021000000000000043 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.03 0.02 0.04"/></geometry>
      <material name="l_foot_1"><color rgba="0.15 0.15 0.18 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.021000000000000043 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.03 0.02 0.04"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_foot"/>
    <child link="r_ankle"/>
    <origin xyz="0.042 0 -0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_ankle"/>
    <child link="r_shin"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_shin"/>
    <child link="r_thigh"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2" upper="0.1" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_hip_pitch_roll"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_pitch_roll"/>
    <child link="r_hip_roll_yaw"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="r_hip_roll_yaw"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="l_hip_yaw_roll"/>
    <origin xyz="0.13 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_roll"/>
    <child link="l_hip_roll_pitch"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_pitch"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shin"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="2.2" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shin"/>
    <child link="l_ankle"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2.0" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
