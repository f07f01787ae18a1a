<!--
  onsac model: two-link planar reacher (Reacher-v5)

  A two-link arm in the horizontal plane, 1 cm above the floor. "joint0" turns the first 0.1 m link
  about the vertical axis (unlimited), "joint1" turns the second 0.1 m link (limited to [-3, 3] rad).
  The body "fingertip" sits 0.11 m beyond the elbow, so it is 0.21 m from the base at zero angles.
  The body "target" is moved by two slide joints whose ref values equal its start offset, so that
  qpos[2:4] are the target's world x and y. Two unnamed motors (gear 200, ctrl in [-1, 1]) drive
  joint0 and joint1. Nothing collides: the arena is drawn only.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [joint0, joint1 (rad), target_x, target_y (m)], qpos0 = [0, 0, 0.1, -0.1]
    arm joints: armature 1, damping 1; target joints: no armature, damping or stiffness
    total mass 0.0784519 kg (geom volumes at density 1000)
    xpos(fingertip) = (0.21, 0, 0.01) and xpos(target) = (0.1, -0.1, 0.01) at qpos0
    RK4, timestep 0.01 s, gravity (0, 0, -9.81)
  Units: metres, kilograms, radians.
-->
<mujoco model="reacher">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4" gravity="0 0 -9.81"/>

  <default>
    <joint type="hinge" axis="0 0 1" limited="true" armature="1" damping="1"/>
    <geom contype="0" friction="1 0.1 0.1"/>
    <!-- drawn only: neither collides nor is collided with -->
    <default class="drawn">
      <geom conaffinity="0"/>
    </default>
    <default class="wall">
      <geom conaffinity="0" type="capsule" size="0.02" rgba="0.9 0.4 0.6 1"/>
    </default>
    <default class="link">
      <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" rgba="0 0.4 0.6 1"/>
    </default>
    <default class="target">
      <joint type="slide" limited="true" range="-0.27 0.27" armature="0" damping="0" stiffness="0"/>
    </default>
  </default>

  <worldbody>
    <!-- arena: a 0.6 m square fence on the floor -->
    <geom name="ground" class="drawn" type="plane" size="1 1 10" rgba="0.9 0.9 0.9 1"/>
    <geom name="sideS" class="wall" fromto="-0.3 -0.3 0.01  0.3 -0.3 0.01"/>
    <geom name="sideE" class="wall" fromto=" 0.3 -0.3 0.01  0.3  0.3 0.01"/>
    <geom name="sideN" class="wall" fromto="-0.3  0.3 0.01  0.3  0.3 0.01"/>
    <geom name="sideW" class="wall" fromto="-0.3 -0.3 0.01 -0.3  0.3 0.01"/>

    <!-- arm -->
    <geom name="root" class="drawn" type="cylinder" fromto="0 0 0 0 0 0.02" size="0.011"
          rgba="0.9 0.4 0.6 1"/>
    <body name="body0" pos="0 0 0.01">
      <joint name="joint0" limited="false"/>
      <geom name="link0" class="link"/>
      <body name="body1" pos="0.1 0 0">
        <joint name="joint1" range="-3 3"/>
        <geom name="link1" class="link"/>
        <body name="fingertip" pos="0.11 0 0">
          <geom name="fingertip" type="sphere" size="0.01" rgba="0 0.8 0.6 1"/>
        </body>
      </body>
    </body>

    <!-- target: its frame starts at (0.1, -0.1); ref makes the slide coordinates absolute -->
    <body name="target" pos="0.1 -0.1 0.01">
      <joint name="target_x" class="target" axis="1 0 0" ref="0.1"/>
      <joint name="target_y" class="target" axis="0 1 0" ref="-0.1"/>
      <geom name="target" class="drawn" type="sphere" size="0.009" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>

  <actuator>
    <motor joint="joint0" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="joint1" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
