<?xml version="1.0"?>
<!-- Generated from reference.robots (dany_walker) by `python -m biped_envs.assets`;
     source: Cuevas, Zaldívar & Rojas (2004), sections 2 and 4. Do not edit: change the description and regenerate. -->
<robot name="dany_walker">
  <link name="r_foot">
    <inertial>
      <origin xyz="0.009714285714285713 0 -0.049999999999999996" rpy="-3.141592653589793 -1.5707963267948966 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.734761904761905e-05" ixy="0" ixz="0" iyy="3.0095952380952383e-05" iyz="0" izz="3.9748333333333334e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.002 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.004 0.06 0.1"/></geometry>
      <material name="r_foot_0"><color rgba="0.8 0.2 0.2 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.002 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.004 0.06 0.1"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.014 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
      <material name="r_foot_1"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.014 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
    </collision>
  </link>
  <link name="r_ankle">
    <inertial>
      <origin xyz="0.0030000000000000027 0 0.005250000000000005" rpy="0 -1.2224218645431937 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.1715363574161685e-05" ixy="0" ixz="0" iyy="1.401625e-05" iyz="0" izz="2.0550886425838315e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
      <material name="r_ankle_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.011999999999999997 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.02 0.05 0.004"/></geometry>
      <material name="r_ankle_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.011999999999999997 0 0.021" rpy="0 0 0"/>
      <geometry><box size="0.02 0.05 0.004"/></geometry>
    </collision>
  </link>
  <link name="r_shin">
    <inertial>
      <origin xyz="0.06375 -0.0029999999999999957 0" rpy="1.5707963267948968 0 0.16716878549497266"/>
      <mass value="0.06"/>
      <inertia ixx="1.1101740380529772e-05" ixy="0" ixz="0" iyy="2.5711249999999995e-05" iyz="0" izz="3.167200961947022e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.06999999999999999 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
      <material name="r_shin_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.06999999999999999 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.045 -0.011999999999999997 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
      <material name="r_shin_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.045 -0.011999999999999997 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
    </collision>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.06375 0.0030000000000000027 0" rpy="1.5707963267948968 0 -0.16716878549497274"/>
      <mass value="0.06"/>
      <inertia ixx="1.110174038052977e-05" ixy="0" ixz="0" iyy="2.5711250000000012e-05" iyz="0" izz="3.167200961947024e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.07 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
      <material name="r_thigh_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.07 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.044999999999999984 0.011999999999999997 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
      <material name="r_thigh_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.044999999999999984 0.011999999999999997 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
    </collision>
  </link>
  <link name="r_hip">
    <inertial>
      <origin xyz="0.015250000000000014 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
      <mass value="0.06"/>
      <inertia ixx="1.0836249999999996e-05" ixy="0" ixz="0" iyy="1.1421249999999995e-05" iyz="0" izz="1.5415e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.01200000000000001 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.02 0.038 0.04"/></geometry>
      <material name="r_hip_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.01200000000000001 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.02 0.038 0.04"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.024999999999999994 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.004 0.04 0.04"/></geometry>
      <material name="r_hip_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.024999999999999994 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><box size="0.004 0.04 0.04"/></geometry>
    </collision>
  </link>
  <link name="pelvis">
    <inertial>
      <origin xyz="0.0375 0.04200000000000001 0" rpy="1.5707963267948966 0 -3.141592653589793"/>
      <mass value="0.1"/>
      <inertia ixx="2.8333333333333335e-05" ixy="0" ixz="0" iyy="0.00011770833333333331" iyz="0" izz="0.00013104166666666662"/>
    </inertial>
    <visual>
      <origin xyz="0.0375 0.04200000000000001 0" rpy="0 0 1.5707963267948966"/>
      <geometry><box size="0.03 0.11499999999999999 0.05"/></geometry>
      <material name="pelvis_0"><color rgba="0.1 0.5 0.25 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.0375 0.04200000000000001 0" rpy="0 0 1.5707963267948966"/>
      <geometry><box size="0.03 0.11499999999999999 0.05"/></geometry>
    </collision>
  </link>
  <link name="l_hip">
    <inertial>
      <origin xyz="-0.015250000000000014 0 0" rpy="-3.141592653589793 -1.5707963267948966 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.0836249999999996e-05" ixy="0" ixz="0" iyy="1.1421249999999995e-05" iyz="0" izz="1.5415e-05"/>
    </inertial>
    <visual>
      <origin xyz="-0.01200000000000001 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.02 0.038 0.04"/></geometry>
      <material name="l_hip_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="-0.01200000000000001 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.02 0.038 0.04"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.024999999999999994 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.004 0.04 0.04"/></geometry>
      <material name="l_hip_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="-0.024999999999999994 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.004 0.04 0.04"/></geometry>
    </collision>
  </link>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.026249999999999996 -0.0030000000000000027 0" rpy="-1.5707963267948968 0 -0.1671687854949727"/>
      <mass value="0.06"/>
      <inertia ixx="1.110174038052977e-05" ixy="0" ixz="0" iyy="2.5711250000000012e-05" iyz="0" izz="3.167200961947024e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.01999999999999999 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
      <material name="l_thigh_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.01999999999999999 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.04500000000000001 -0.011999999999999997 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
      <material name="l_thigh_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.04500000000000001 -0.011999999999999997 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
    </collision>
  </link>
  <link name="l_shin">
    <inertial>
      <origin xyz="0.026249999999999996 0.0029999999999999957 0" rpy="-1.5707963267948966 0 0.16716878549497272"/>
      <mass value="0.06"/>
      <inertia ixx="1.1101740380529772e-05" ixy="0" ixz="0" iyy="2.5711249999999995e-05" iyz="0" izz="3.167200961947022e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.020000000000000004 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
      <material name="l_shin_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.020000000000000004 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.038 0.04 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.045 0.011999999999999997 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
      <material name="l_shin_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.045 0.011999999999999997 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.09 0.045 0.004"/></geometry>
    </collision>
  </link>
  <link name="l_ankle">
    <inertial>
      <origin xyz="-0.003000000000000006 -0.005250000000000005 0" rpy="1.5707963267948966 0 -1.9191707890465994"/>
      <mass value="0.06"/>
      <inertia ixx="1.1715363574161685e-05" ixy="0" ixz="0" iyy="1.401625e-05" iyz="0" izz="2.0550886425838315e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
      <material name="l_ankle_0"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.012 -0.021000000000000005 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.02 0.05 0.004"/></geometry>
      <material name="l_ankle_1"><color rgba="0.78 0.8 0.84 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="-0.012 -0.021000000000000005 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
      <geometry><box size="0.02 0.05 0.004"/></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.020285714285714282 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.734761904761905e-05" ixy="0" ixz="0" iyy="3.0095952380952383e-05" iyz="0" izz="3.9748333333333334e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.027999999999999997 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.004 0.06 0.1"/></geometry>
      <material name="l_foot_0"><color rgba="0.8 0.2 0.2 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.027999999999999997 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.004 0.06 0.1"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.015999999999999997 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
      <material name="l_foot_1"><color rgba="0.12 0.12 0.14 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0.015999999999999997 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><box size="0.02 0.04 0.038"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_foot"/>
    <child link="r_ankle"/>
    <origin xyz="0.03 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_ankle"/>
    <child link="r_shin"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_shin"/>
    <child link="r_thigh"/>
    <origin xyz="0.09 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="0.1" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_hip"/>
    <origin xyz="0.09 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip"/>
    <origin xyz="0.075 0 0" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shin"/>
    <origin xyz="0.09 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="2.0" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shin"/>
    <child link="l_ankle"/>
    <origin xyz="0.09 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="0.5" velocity="5.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
