<!--
  onsac model: quadruped ant (Ant-v5)

  A sphere torso on a free joint "root" with four legs in an X, pointing to (+x,+y), (-x,+y),
  (-x,-y), (+x,-y). Each leg is a fixed 0.28 m stub ("aux_i_geom"), a thigh that yaws about z at
  hip_i (limited to [-30, 30] deg) and a 0.57 m shin body (unnamed) that pitches at ankle_i about the
  horizontal axis perpendicular to the leg. Ankles 1 and 4 range over [30, 70] deg, ankles 2 and 3
  over [-70, -30] deg, so at qpos0 (all hinges 0) every ankle starts outside its range.
  Eight unnamed motors (gear 150, ctrl in [-1, 1]) in the order hip_4, ankle_4, hip_1, ankle_1,
  hip_2, ankle_2, hip_3, ankle_3.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [x, y, z, qw, qx, qy, qz, hip_1, ankle_1, ..., hip_4, ankle_4], qpos0 z = 0.75
    14 bodies; total mass 0.910880 kg (geom volumes at density 5)
    hinge armature 1, damping 1; contacts: condim 3, friction (1, 0.5, 0.5), margin 0.01
    RK4, timestep 0.01 s
  Units: metres, kilograms, degrees.
-->
<mujoco model="ant">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4"/>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom conaffinity="0" condim="3" density="5" friction="1 0.5 0.5" margin="0.01"
          rgba="0.8 0.6 0.4 1"/>
    <default class="leg">
      <geom type="capsule" size="0.08"/>
    </default>
    <default class="hip">
      <joint type="hinge" axis="0 0 1" range="-30 30"/>
    </default>
    <default class="ankle">
      <joint type="hinge"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 0.75">
      <joint name="root" type="free" limited="false" armature="0" damping="0" margin="0.01"/>
      <geom name="torso_geom" type="sphere" size="0.25"/>

      <body name="front_left_leg">
        <geom name="aux_1_geom" class="leg" fromto="0 0 0 0.2 0.2 0"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint name="hip_1" class="hip"/>
          <geom name="left_leg_geom" class="leg" fromto="0 0 0 0.2 0.2 0"/>
          <body pos="0.2 0.2 0">
            <joint name="ankle_1" class="ankle" axis="-1 1 0" range="30 70"/>
            <geom name="left_ankle_geom" class="leg" fromto="0 0 0 0.4 0.4 0"/>
          </body>
        </body>
      </body>

      <body name="front_right_leg">
        <geom name="aux_2_geom" class="leg" fromto="0 0 0 -0.2 0.2 0"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint name="hip_2" class="hip"/>
          <geom name="right_leg_geom" class="leg" fromto="0 0 0 -0.2 0.2 0"/>
          <body pos="-0.2 0.2 0">
            <joint name="ankle_2" class="ankle" axis="1 1 0" range="-70 -30"/>
            <geom name="right_ankle_geom" class="leg" fromto="0 0 0 -0.4 0.4 0"/>
          </body>
        </body>
      </body>

      <body name="back_leg">
        <geom name="aux_3_geom" class="leg" fromto="0 0 0 -0.2 -0.2 0"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint name="hip_3" class="hip"/>
          <geom name="back_leg_geom" class="leg" fromto="0 0 0 -0.2 -0.2 0"/>
          <body pos="-0.2 -0.2 0">
            <joint name="ankle_3" class="ankle" axis="-1 1 0" range="-70 -30"/>
            <geom name="third_ankle_geom" class="leg" fromto="0 0 0 -0.4 -0.4 0"/>
          </body>
        </body>
      </body>

      <body name="right_back_leg">
        <geom name="aux_4_geom" class="leg" fromto="0 0 0 0.2 -0.2 0"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint name="hip_4" class="hip"/>
          <geom name="rightback_leg_geom" class="leg" fromto="0 0 0 0.2 -0.2 0"/>
          <body pos="0.2 -0.2 0">
            <joint name="ankle_4" class="ankle" axis="1 1 0" range="30 70"/>
            <geom name="fourth_ankle_geom" class="leg" fromto="0 0 0 0.4 -0.4 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor joint="hip_4" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_4" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_3" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_3" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
