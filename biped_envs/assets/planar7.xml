<?xml version="1.0"?>
<!-- Generated from reference.robots (planar7) by `python -m biped_envs.assets`;
     source: Al-Shuka, Corves, Vanderborght & Zhu (2019), sections 1.1-1.2; Winter's anthropometric Table 4.1. Do not edit: change the description and regenerate. -->
<mujoco model="planar7">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3"/>
    <joint damping="0" armature="0" frictionloss="0"/>
  </default>
  <worldbody>
    <body name="r_foot" pos="0 0 0" quat="0 0.7071067811865476 0 0.7071067811865475">
      <freejoint name="root"/>
      <inertial pos="0.034 0 -0.133" quat="0.7071067811865476 0 0.7071067811865475 0" mass="1.0150000000000001" diaginertia="0.00045675000000000007 0.0097182418375 0.0097182418375"/>
      <geom name="r_foot_0" type="box" size="0.034 0.05 0.133" pos="0.034 0 -0.133" quat="1.0 0 0 0" rgba="0.25 0.25 0.28 1.0"/>
      <body name="r_shank" pos="0.068 0 -0.206" quat="0.7071067811865476 0.7071067811865475 0 0">
        <joint name="r_ankle" type="hinge" axis="0 0 1" range="-0.8 0.8"/>
        <inertial pos="0.24381000000000003 0 0" quat="1.0 0 0 0" mass="3.255" diaginertia="0.00406875 0.054891081798 0.054891081798"/>
        <geom name="r_shank_0" type="cylinder" size="0.05 0.215" pos="0.24381000000000003 0 0" quat="0.5 -0.5 0.5 -0.5" rgba="0.3 0.45 0.7 1.0"/>
        <body name="r_thigh" pos="0.43 0 0" quat="1.0 0 0 0">
          <joint name="r_knee" type="hinge" axis="0 0 1" range="-2.3 0"/>
          <inertial pos="0.24380999999999997 0 0" quat="1.0 0 0 0" mass="7.0" diaginertia="0.0196875 0.13503302470000003 0.13503302470000003"/>
          <geom name="r_thigh_0" type="cylinder" size="0.075 0.215" pos="0.24380999999999997 0 0" quat="0.5 -0.5 0.5 -0.5" rgba="0.3 0.45 0.7 1.0"/>
          <body name="torso" pos="0.43 0 0" quat="1.0 0 0 0">
            <joint name="r_hip" type="hinge" axis="0 0 1" range="-0.6 2.0"/>
            <inertial pos="0.315504 0 0.09" quat="1.0 0 0 0" mass="47.46" diaginertia="0.533925 2.9658703321497604 2.9658703321497604"/>
            <geom name="torso_0" type="box" size="0.252 0.16999999999999998 0.11" pos="0.315504 0 0.09" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.85 0.7 0.55 1.0"/>
            <body name="l_thigh" pos="0 0 0.18" quat="0 0 0 1.0">
              <joint name="l_hip" type="hinge" axis="0 0 1" range="-2.0 0.6"/>
              <inertial pos="0.18618999999999997 0 0" quat="0 0 0 1.0" mass="7.0" diaginertia="0.0196875 0.13503302470000003 0.13503302470000003"/>
              <geom name="l_thigh_0" type="cylinder" size="0.075 0.215" pos="0.18618999999999997 0 0" quat="0.5 -0.5 -0.5000000000000001 0.5" rgba="0.3 0.45 0.7 1.0"/>
              <body name="l_shank" pos="0.43 0 0" quat="1.0 0 0 0">
                <joint name="l_knee" type="hinge" axis="0 0 1" range="0 2.3"/>
                <inertial pos="0.1861899999999999 0 0" quat="0 0 0 1.0" mass="3.255" diaginertia="0.00406875 0.054891081798 0.054891081798"/>
                <geom name="l_shank_0" type="cylinder" size="0.05 0.215" pos="0.1861899999999999 0 0" quat="0.5 -0.5 -0.5000000000000001 0.5" rgba="0.3 0.45 0.7 1.0"/>
                <body name="l_foot" pos="0.43 0 0" quat="1.0 0 0 0">
                  <joint name="l_ankle" type="hinge" axis="0 0 1" range="-0.8 0.8"/>
                  <inertial pos="0.03399999999999996 -0.07299999999999987 0" quat="0.7071067811865476 0 0 0.7071067811865475" mass="1.0150000000000001" diaginertia="0.00045675000000000007 0.0097182418375 0.0097182418375"/>
                  <geom name="l_foot_0" type="box" size="0.034 0.05 0.133" pos="0.03399999999999996 -0.07299999999999987 0" quat="0 0 0.7071067811865475 -0.7071067811865476" rgba="0.25 0.25 0.28 1.0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="r_ankle" joint="r_ankle" gear="1" ctrllimited="false"/>
    <motor name="r_knee" joint="r_knee" gear="1" ctrllimited="false"/>
    <motor name="r_hip" joint="r_hip" gear="1" ctrllimited="false"/>
    <motor name="l_hip" joint="l_hip" gear="1" ctrllimited="false"/>
    <motor name="l_knee" joint="l_knee" gear="1" ctrllimited="false"/>
    <motor name="l_ankle" joint="l_ankle" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>
