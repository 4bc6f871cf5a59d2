<?xml version="1.0"?>
<!-- Generated from reference.robots (dany_walker) by `python -m biped_envs.assets`;
     source: Cuevas, Zaldívar & Rojas (2004), sections 2 and 4. Do not edit: change the description and regenerate. -->
<mujoco model="dany_walker">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3"/>
    <joint damping="0" armature="0" frictionloss="0"/>
  </default>
  <worldbody>
    <body name="r_foot" pos="0 0 0" quat="0 0.7071067811865476 0 0.7071067811865475">
      <freejoint name="root"/>
      <inertial pos="0.009714285714285713 0 -0.049999999999999996" quat="0 0.7071067811865476 0 0.7071067811865475" mass="0.07" diaginertia="1.734761904761905e-05 3.0095952380952383e-05 3.9748333333333334e-05"/>
      <geom name="r_foot_0" type="box" size="0.002 0.03 0.05" pos="0.002 0 -0.05" quat="1.0 0 0 0" rgba="0.8 0.2 0.2 1.0"/>
      <geom name="r_foot_1" type="box" size="0.01 0.02 0.019" pos="0.014 0 -0.05" quat="1.0 0 0 0" rgba="0.12 0.12 0.14 1.0"/>
      <body name="r_ankle" pos="0.03 0 -0.05" quat="1.0 0 0 0">
        <joint name="r_ankle_roll" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
        <inertial pos="0.0030000000000000027 0 0.005250000000000005" quat="0.8189537133720153 0 -0.5738595780800274 0" mass="0.06" diaginertia="1.1715363574161685e-05 1.401625e-05 2.0550886425838315e-05"/>
        <geom name="r_ankle_0" type="box" size="0.01 0.02 0.019" pos="0 0 0" quat="1.0 0 0 0" rgba="0.12 0.12 0.14 1.0"/>
        <geom name="r_ankle_1" type="box" size="0.01 0.025 0.002" pos="0.011999999999999997 0 0.021" quat="1.0 0 0 0" rgba="0.78 0.8 0.84 1.0"/>
        <body name="r_shin" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
          <joint name="r_ankle_pitch" type="hinge" axis="0 0 1" range="-1.0 1.0"/>
          <inertial pos="0.06375 -0.0029999999999999957 0" quat="0.7046381709217517 0.7046381709217518 0.05903429579530911 0.05903429579530911" mass="0.06" diaginertia="1.1101740380529772e-05 2.5711249999999995e-05 3.167200961947022e-05"/>
          <geom name="r_shin_0" type="box" size="0.019 0.02 0.01" pos="0.06999999999999999 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.12 0.12 0.14 1.0"/>
          <geom name="r_shin_1" type="box" size="0.045 0.0225 0.002" pos="0.045 -0.011999999999999997 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.78 0.8 0.84 1.0"/>
          <body name="r_thigh" pos="0.09 0 0" quat="1.0 0 0 0">
            <joint name="r_knee" type="hinge" axis="0 0 1" range="-2.0 0.1"/>
            <inertial pos="0.06375 0.0030000000000000027 0" quat="0.7046381709217517 0.7046381709217518 -0.05903429579530914 -0.05903429579530914" mass="0.06" diaginertia="1.110174038052977e-05 2.5711250000000012e-05 3.167200961947024e-05"/>
            <geom name="r_thigh_0" type="box" size="0.019 0.02 0.01" pos="0.07 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.12 0.12 0.14 1.0"/>
            <geom name="r_thigh_1" type="box" size="0.045 0.0225 0.002" pos="0.044999999999999984 0.011999999999999997 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.78 0.8 0.84 1.0"/>
            <body name="r_hip" pos="0.09 0 0" quat="1.0 0 0 0">
              <joint name="r_hip_pitch" type="hinge" axis="0 0 1" range="-1.5 1.5"/>
              <inertial pos="0.015250000000000014 0 0" quat="0.5 0.5 0.5 0.5" mass="0.06" diaginertia="1.0836249999999996e-05 1.1421249999999995e-05 1.5415e-05"/>
              <geom name="r_hip_0" type="box" size="0.01 0.019 0.02" pos="0.01200000000000001 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.12 0.12 0.14 1.0"/>
              <geom name="r_hip_1" type="box" size="0.002 0.02 0.02" pos="0.024999999999999994 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0" rgba="0.78 0.8 0.84 1.0"/>
              <body name="pelvis" pos="0 0 0" quat="0.5 -0.5 -0.5 -0.5">
                <joint name="r_hip_roll" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
                <inertial pos="0.0375 0.04200000000000001 0" quat="0 0 0.7071067811865476 0.7071067811865475" mass="0.1" diaginertia="2.8333333333333335e-05 0.00011770833333333331 0.00013104166666666662"/>
                <geom name="pelvis_0" type="box" size="0.015 0.057499999999999996 0.025" pos="0.0375 0.04200000000000001 0" quat="0.7071067811865476 0 0 0.7071067811865475" rgba="0.1 0.5 0.25 1.0"/>
                <body name="l_hip" pos="0.075 0 0" quat="0.7071067811865476 0 0 -0.7071067811865475">
                  <joint name="l_hip_roll" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
                  <inertial pos="-0.015250000000000014 0 0" quat="0 0.7071067811865476 0 0.7071067811865475" mass="0.06" diaginertia="1.0836249999999996e-05 1.1421249999999995e-05 1.5415e-05"/>
                  <geom name="l_hip_0" type="box" size="0.01 0.019 0.02" pos="-0.01200000000000001 0 0" quat="0 0 0 1.0" rgba="0.12 0.12 0.14 1.0"/>
                  <geom name="l_hip_1" type="box" size="0.002 0.02 0.02" pos="-0.024999999999999994 0 0" quat="0 0 0 1.0" rgba="0.78 0.8 0.84 1.0"/>
                  <body name="l_thigh" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0">
                    <joint name="l_hip_pitch" type="hinge" axis="0 0 1" range="-1.5 1.5"/>
                    <inertial pos="0.026249999999999996 -0.0030000000000000027 0" quat="0.7046381709217517 -0.7046381709217518 0.05903429579530916 -0.059034295795309076" mass="0.06" diaginertia="1.110174038052977e-05 2.5711250000000012e-05 3.167200961947024e-05"/>
                    <geom name="l_thigh_0" type="box" size="0.019 0.02 0.01" pos="0.01999999999999999 0 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.12 0.12 0.14 1.0"/>
                    <geom name="l_thigh_1" type="box" size="0.045 0.0225 0.002" pos="0.04500000000000001 -0.011999999999999997 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.78 0.8 0.84 1.0"/>
                    <body name="l_shin" pos="0.09 0 0" quat="1.0 0 0 0">
                      <joint name="l_knee" type="hinge" axis="0 0 1" range="-0.1 2.0"/>
                      <inertial pos="0.026249999999999996 0.0029999999999999957 0" quat="0.7046381709217518 -0.7046381709217518 -0.05903429579530909 0.05903429579530917" mass="0.06" diaginertia="1.1101740380529772e-05 2.5711249999999995e-05 3.167200961947022e-05"/>
                      <geom name="l_shin_0" type="box" size="0.019 0.02 0.01" pos="0.020000000000000004 0 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.12 0.12 0.14 1.0"/>
                      <geom name="l_shin_1" type="box" size="0.045 0.0225 0.002" pos="0.045 0.011999999999999997 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.78 0.8 0.84 1.0"/>
                      <body name="l_ankle" pos="0.09 0 0" quat="1.0 0 0 0">
                        <joint name="l_ankle_pitch" type="hinge" axis="0 0 1" range="-1.0 1.0"/>
                        <inertial pos="-0.003000000000000006 -0.005250000000000005 0" quat="0.40577999910923845 0.40577999910923845 -0.5790877242032562 -0.5790877242032562" mass="0.06" diaginertia="1.1715363574161685e-05 1.401625e-05 2.0550886425838315e-05"/>
                        <geom name="l_ankle_0" type="box" size="0.01 0.02 0.019" pos="0 0 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.12 0.12 0.14 1.0"/>
                        <geom name="l_ankle_1" type="box" size="0.01 0.025 0.002" pos="-0.012 -0.021000000000000005 0" quat="0 0 -0.7071067811865475 0.7071067811865476" rgba="0.78 0.8 0.84 1.0"/>
                        <body name="l_foot" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
                          <joint name="l_ankle_roll" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
                          <inertial pos="0.020285714285714282 0 0" quat="0.7071067811865476 0 0.7071067811865475 0" mass="0.07" diaginertia="1.734761904761905e-05 3.0095952380952383e-05 3.9748333333333334e-05"/>
                          <geom name="l_foot_0" type="box" size="0.002 0.03 0.05" pos="0.027999999999999997 0 0" quat="0 0 0 1.0" rgba="0.8 0.2 0.2 1.0"/>
                          <geom name="l_foot_1" type="box" size="0.01 0.02 0.019" pos="0.015999999999999997 0 0" quat="0 0 0 1.0" rgba="0.12 0.12 0.14 1.0"/>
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
    <motor name="l_hip_roll" joint="l_hip_roll" gear="1" ctrllimited="false"/>
    <motor name="l_hip_pitch" joint="l_hip_pitch" gear="1" ctrllimited="false"/>
    <motor name="l_knee" joint="l_knee" gear="1" ctrllimited="false"/>
    <motor name="l_ankle_pitch" joint="l_ankle_pitch" gear="1" ctrllimited="false"/>
    <motor name="l_ankle_roll" joint="l_ankle_roll" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>
