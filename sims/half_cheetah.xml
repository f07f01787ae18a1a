<!--
  onsac model: planar half cheetah (HalfCheetah-v5)

  A 1 m torso capsule with a head and two three-segment legs (back: bthigh, bshin, bfoot; front:
  fthigh, fshin, ffoot) in the x-z plane. The torso moves in the plane through "rootx" (slide x),
  "rootz" (slide z) and "rooty" (pitch), starting at z = 0.7 with qpos0 = 0. Six named motors, one
  per leg joint, with gears 120, 90, 60, 120, 60, 30 and ctrl in [-1, 1].

  Each leg joint is a stiff, damped spring about y with its own stiffness and damping. Segment
  capsules are placed by position and a rotation angle about y. Masses come from the geom volumes
  and are then scaled so that the whole model weighs exactly 14 kg.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [rootx, rootz (m), rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot (rad)], qpos0 = 0
    total mass 14 kg; leg joints armature 0.1, limit solref (0.02, 1) and solimp (0, 0.8, 0.03)
    contacts: condim 3, friction 0.4, solref (0.02, 1), solimp (0, 0.8, 0.01); only the floor has
    conaffinity, so the body never collides with itself
    Euler integrator (MuJoCo's default), timestep 0.01 s
  Units: metres, kilograms, radians.
-->
<mujoco model="half_cheetah">
  <compiler angle="radian" inertiafromgeom="true" settotalmass="14"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <size nstack="300000"/>

  <default>
    <joint limited="true" armature="0.1" damping="0.01" stiffness="8"
           solreflimit="0.02 1" solimplimit="0 0.8 0.03"/>
    <geom type="capsule" size="0.046" contype="1" conaffinity="0" condim="3" friction="0.4 0.1 0.1"
          solref="0.02 1" solimp="0 0.8 0.01" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <default class="leg">
      <joint type="hinge" axis="0 1 0"/>
    </default>
    <default class="lower">
      <geom rgba="0.9 0.6 0.6 1"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 0.7">
      <joint name="rootx" class="root" type="slide" axis="1 0 0"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso" fromto="-0.5 0 0 0.5 0 0"/>
      <geom name="head" pos="0.6 0 0.1" axisangle="0 1 0 0.87" size="0.046 0.15"/>

      <body name="bthigh" pos="-0.5 0 0">
        <joint name="bthigh" class="leg" range="-0.52 1.05" stiffness="240" damping="6"/>
        <geom name="bthigh" pos="0.1 0 -0.13" axisangle="0 1 0 -3.8" size="0.046 0.145"/>
        <body name="bshin" pos="0.16 0 -0.25">
          <joint name="bshin" class="leg" range="-0.785 0.785" stiffness="180" damping="4.5"/>
          <geom name="bshin" class="lower" pos="-0.14 0 -0.07" axisangle="0 1 0 -2.03" size="0.046 0.15"/>
          <body name="bfoot" pos="-0.28 0 -0.14">
            <joint name="bfoot" class="leg" range="-0.4 0.785" stiffness="120" damping="3"/>
            <geom name="bfoot" class="lower" pos="0.03 0 -0.097" axisangle="0 1 0 -0.27" size="0.046 0.094"/>
          </body>
        </body>
      </body>

      <body name="fthigh" pos="0.5 0 0">
        <joint name="fthigh" class="leg" range="-1 0.7" stiffness="180" damping="4.5"/>
        <geom name="fthigh" pos="-0.07 0 -0.12" axisangle="0 1 0 0.52" size="0.046 0.133"/>
        <body name="fshin" pos="-0.14 0 -0.24">
          <joint name="fshin" class="leg" range="-1.2 0.87" stiffness="120" damping="3"/>
          <geom name="fshin" class="lower" pos="0.065 0 -0.09" axisangle="0 1 0 -0.6" size="0.046 0.106"/>
          <body name="ffoot" pos="0.13 0 -0.18">
            <joint name="ffoot" class="leg" range="-0.5 0.5" stiffness="60" damping="1.5"/>
            <geom name="ffoot" class="lower" pos="0.045 0 -0.07" axisangle="0 1 0 -0.6" size="0.046 0.07"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120"/>
    <motor name="bshin" joint="bshin" gear="90"/>
    <motor name="bfoot" joint="bfoot" gear="60"/>
    <motor name="fthigh" joint="fthigh" gear="120"/>
    <motor name="fshin" joint="fshin" gear="60"/>
    <motor name="ffoot" joint="ffoot" gear="30"/>
  </actuator>
</mujoco>
