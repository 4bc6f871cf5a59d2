<?xml version="1.0"?>
<!-- Generated from reference.robots (spejbl) by `python -m biped_envs.assets`;
     source: Tlalolini, Aoustin & Chevallereau (2008), sections 2.1-2.2, Tables 1-2. Do not edit: change the description and regenerate. -->
<mujoco model="spejbl">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3"/>
    <joint damping="0" armature="0" frictionloss="0"/>
  </default>
  <worldbody>
    <body name="r_foot" pos="0 0 0" quat="0 0.7071067811865476 0 0.7071067811865475">
      <freejoint name="root"/>
      <inertial pos="0.006205479452054794 0 -0.09" quat="0.7071067811865476 0 0.7071067811865475 0" mass="0.365" diaginertia="0.0003277512557077625 0.0008417512557077624 0.0011233333333333332"/>
      <geom name="r_foot_0" type="box" size="0.003 0.055 0.09" pos="0.003 0 -0.09" quat="1.0 0 0 0" rgba="0.85 0.45 0.15 1.0"/>
      <geom name="r_foot_1" type="box" size="0.015 0.01 0.02" pos="0.020999999999999998 0 -0.09" quat="1.0 0 0 0" rgba="0.15 0.15 0.18 1.0"/>
      <body name="r_ankle" pos="0.042 0 -0.09" quat="1.0 0 0 0">
        <joint name="r_ankle_roll" type="hinge" axis="0 0 1" range="-0.6 0.6"/>
        <inertial pos="0 0 0" quat="0.7071067811865476 0 0 -0.7071067811865475" mass="0.065" diaginertia="7.0416666666666664e-06 1.0833333333333334e-05 1.3541666666666668e-05"/>
        <geom name="r_ankle_0" type="box" size="0.015 0.02 0.01" pos="0 0 0" quat="1.0 0 0 0" rgba="0.15 0.15 0.18 1.0"/>
        <body name="r_shin" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
          <joint name="r_ankle_pitch" type="hinge" axis="0 0 1" range="-1.2 1.2"/>
          <inertial pos="0.060000000000000005 0 0" quat="0 0 0.7071067811865476 0.7071067811865475" mass="0.05" diaginertia="5.416666666666667e-06 6.166666666666666e-05 6.374999999999999e-05"/>
          <geom name="r_shin_0" type="box" size="0.06 0.015 0.01" pos="0.060000000000000005 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.75 0.76 0.8 1.0"/>
          <body name="r_thigh" pos="0.12 0 0" quat="1.0 0 0 0">
            <joint name="r_knee" type="hinge" axis="0 0 1" range="-2.2 0.1"/>
            <inertial pos="0.06 0 0" quat="0 0 0.7071067811865476 0.7071067811865475" mass="0.12" diaginertia="2.5e-05 0.000153 0.00016"/>
            <geom name="r_thigh_0" type="box" size="0.06 0.02 0.015" pos="0.06 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.75 0.76 0.8 1.0"/>
            <body name="r_hip_pitch_roll" pos="0.12 0 0" quat="1.0 0 0 0">
              <joint name="r_hip_pitch" type="hinge" axis="0 0 1" range="-1.5 1.5"/>
              <inertial pos="0 0 0" quat="0.5 -0.5 -0.5 -0.5" mass="0.08666666666666667" diaginertia="9.388888888888889e-06 1.4444444444444446e-05 1.8055555555555558e-05"/>
              <geom name="r_hip_pitch_roll_0" type="box" size="0.015 0.02 0.01" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.15 0.15 0.18 1.0"/>
              <body name="r_hip_roll_yaw" pos="0 0 0" quat="0.5 -0.5 -0.5 -0.5">
                <joint name="r_hip_roll" type="hinge" axis="0 0 1" range="-0.6 0.6"/>
                <inertial pos="0 0.025000000000000022 0" quat="0.5 -0.5 -0.5 -0.5" mass="0.08666666666666667" diaginertia="9.388888888888889e-06 1.4444444444444446e-05 1.8055555555555558e-05"/>
                <geom name="r_hip_roll_yaw_0" type="box" size="0.01 0.015 0.02" pos="0 0.025000000000000022 0" quat="0.7071067811865476 0 0 0.7071067811865475" rgba="0.15 0.15 0.18 1.0"/>
                <body name="torso" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0">
                  <joint name="r_hip_yaw" type="hinge" axis="0 0 1" range="-0.8 0.8"/>
                  <inertial pos="0.06500000000000002 0 0.11230769230769233" quat="0.5 0.5 0.5 -0.5" mass="0.5633333333333334" diaginertia="0.0017001111111111112 0.0017621111111111116 0.003202222222222223"/>
                  <geom name="torso_0" type="box" size="0.02 0.01 0.015" pos="0 0 0.04999999999999999" quat="0.5 0.5 -0.5 0.5" rgba="0.15 0.15 0.18 1.0"/>
                  <geom name="torso_1" type="box" size="0.02 0.01 0.015" pos="0.13 0 0.04999999999999999" quat="0.5 0.5 -0.5 0.5" rgba="0.15 0.15 0.18 1.0"/>
                  <geom name="torso_2" type="box" size="0.07 0.08 0.03" pos="0.06500000000000002 0 0.14" quat="0.5 0.5 -0.5 0.5" rgba="0.2 0.4 0.75 1.0"/>
                  <body name="l_hip_yaw_roll" pos="0.13 0 0" quat="1.0 0 0 0">
                    <joint name="l_hip_yaw" type="hinge" axis="0 0 1" range="-0.8 0.8"/>
                    <inertial pos="0 0 0.025000000000000022" quat="0 0.7071067811865476 0.7071067811865475 0" mass="0.08666666666666667" diaginertia="9.388888888888889e-06 1.4444444444444446e-05 1.8055555555555558e-05"/>
                    <geom name="l_hip_yaw_roll_0" type="box" size="0.01 0.015 0.02" pos="0 0 0.025000000000000022" quat="0.5 0.5 -0.5 0.5" rgba="0.15 0.15 0.18 1.0"/>
                    <body name="l_hip_roll_pitch" pos="0 0 0" quat="0.5 0.5 0.5 -0.5">
                      <joint name="l_hip_roll" type="hinge" axis="0 0 1" range="-0.6 0.6"/>
                      <inertial pos="0 0 0" quat="0.7071067811865476 0 0 -0.7071067811865475" mass="0.08666666666666667" diaginertia="9.388888888888889e-06 1.4444444444444446e-05 1.8055555555555558e-05"/>
                      <geom name="l_hip_roll_pitch_0" type="box" size="0.015 0.02 0.01" pos="0 0 0" quat="0 0 0 1.0" rgba="0.15 0.15 0.18 1.0"/>
                      <body name="l_thigh" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0">
                        <joint name="l_hip_pitch" type="hinge" axis="0 0 1" range="-1.5 1.5"/>
                        <inertial pos="0.06000000000000005 0 0" quat="0 0 0.7071067811865476 -0.7071067811865475" mass="0.12" diaginertia="2.5e-05 0.000153 0.00016"/>
                        <geom name="l_thigh_0" type="box" size="0.06 0.02 0.015" pos="0.06000000000000005 0 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.75 0.76 0.8 1.0"/>
                        <body name="l_shin" pos="0.12 0 0" quat="1.0 0 0 0">
                          <joint name="l_knee" type="hinge" axis="0 0 1" range="-0.1 2.2"/>
                          <inertial pos="0.06000000000000001 0 0" quat="0.7071067811865476 0.7071067811865475 0 0" mass="0.05" diaginertia="5.416666666666667e-06 6.166666666666666e-05 6.374999999999999e-05"/>
                          <geom name="l_shin_0" type="box" size="0.06 0.015 0.01" pos="0.06000000000000001 0 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.75 0.76 0.8 1.0"/>
                          <body name="l_ankle" pos="0.12 0 0" quat="1.0 0 0 0">
                            <joint name="l_ankle_pitch" type="hinge" axis="0 0 1" range="-1.2 1.2"/>
                            <inertial pos="0 0 0" quat="0.5 0.5 0.5 -0.5" mass="0.065" diaginertia="7.0416666666666664e-06 1.0833333333333334e-05 1.3541666666666668e-05"/>
                            <geom name="l_ankle_0" type="box" size="0.015 0.02 0.01" pos="0 0 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.15 0.15 0.18 1.0"/>
                            <body name="l_foot" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
                              <joint name="l_ankle_roll" type="hinge" axis="0 0 1" range="-0.6 0.6"/>
                              <inertial pos="0.03579452054794525 0 0" quat="0 0.7071067811865476 0 0.7071067811865475" mass="0.365" diaginertia="0.0003277512557077625 0.0008417512557077624 0.0011233333333333332"/>
                              <geom name="l_foot_0" type="box" size="0.003 0.055 0.09" pos="0.03900000000000004 0 0" quat="0 0 0 1.0" rgba="0.85 0.45 0.15 1.0"/>
                              <geom name="l_foot_1" type="box" size="0.015 0.01 0.02" pos="0.021000000000000043 0 0" quat="0 0 0 1.0" rgba="0.15 0.15 0.18 1.0"/>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="r_ankle_roll" joint="r_ankle_roll" gear="1" ctrllimited="false"/>
    <motor name="r_ankle_pitch" joint="r_ankle_pitch" gear="1" ctrllimited="false"/>
    <motor name="r_knee" joint="r_knee" gear="1" ctrllimited="false"/>
    <motor name="r_hip_pitch" joint="r_hip_pitch" gear="1" ctrllimited="false"/>
    <motor name="r_hip_roll" joint="r_hip_roll" gear="1" ctrllimited="false"/>
    <motor name="r_hip_yaw" joint="r_hip_yaw" gear="1" ctrllimited="false"/>
    <motor name="l_hip_yaw" joint="l_hip_yaw" gear="1" ctrllimited="false"/>
    <motor name="l_hip_roll" joint="l_hip_roll" gear="1" ctrllimited="false"/>
    <motor name="l_hip_pitch" joint="l_hip_pitch" gear="1" ctrllimited="false"/>
    <motor name="l_knee" joint="l_knee" gear="1" ctrllimited="false"/>
    <motor name="l_ankle_pitch" joint="l_ankle_pitch" gear="1" ctrllimited="false"/>
    <motor name="l_ankle_roll" joint="l_ankle_roll" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>
