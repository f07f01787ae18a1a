<!--
  onsac model: planar one-legged hopper (Hopper-v5)

  Four capsules in the x-z plane: torso, thigh, leg and a foot pointing forward. The torso moves in
  the plane through "rootx" (slide x), "rootz" (slide z) and "rooty" (pitch); the two slide joints
  sit at the world origin height and rootz has ref 1.25, so qpos[0] and qpos[1] are the torso's
  world x and z. Three unnamed motors (gear 200, ctrl in [-1, 1]) drive thigh, knee and ankle.

  Segment lengths are those of the classic model that was written in world coordinates
  (torso 1.05..1.45 m, thigh 0.6..1.05 m, leg 0.1..0.6 m above the floor). Converting those to local
  frames leaves double-rounding in a few lengths (1.45 - 1.25 = 0.19999999999999996); those exact
  values are written below so that the compiled model is bit-identical, not merely close.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [rootx, rootz (m), rooty, thigh_joint, leg_joint, foot_joint (rad)]
    qpos0 = [0, 1.25, 0, 0, 0, 0]; total mass 15.82 kg (geom volumes at density 1000)
    thigh and knee limited to [-150, 0] deg, ankle to [-45, 45] deg; limb joints armature 1, damping 1
    contacts: condim 1, margin 0.001, solref (0.02, 1), solimp (0.8, 0.8, 0.01); the floor has condim 3
    friction 0.9 on torso, thigh and leg, 2.0 on the foot; RK4, timestep 0.002 s
  Units: metres, kilograms, degrees.
-->
<mujoco model="hopper">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom type="capsule" contype="1" conaffinity="1" condim="1" margin="0.001"
          solref="0.02 1" solimp="0.8 0.8 0.01" rgba="0.8 0.6 0.4 1"/>
    <!-- planar root: no armature, damping or stiffness, unlimited -->
    <default class="root">
      <joint limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <!-- limb joints bend about -y, so a positive angle folds the limb backwards -->
    <default class="limb">
      <joint type="hinge" axis="0 -1 0"/>
      <geom friction="0.9"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.125" condim="3" rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" class="root" type="slide" axis="1 0 0" pos="0 0 -1.25"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso_geom" class="limb" size="0.05 0.19999999999999996"/>
      <body name="thigh" pos="0 0 -0.19999999999999996">
        <joint name="thigh_joint" class="limb" range="-150 0"/>
        <geom name="thigh_geom" class="limb" pos="0 0 -0.2250000000000001" size="0.05 0.22500000000000003"/>
        <body name="leg" pos="0 0 -0.7000000000000001">
          <joint name="leg_joint" class="limb" pos="0 0 0.25" range="-150 0"/>
          <geom name="leg_geom" class="limb" size="0.04 0.25"/>
          <body name="foot" pos="0.13 0 -0.35">
            <joint name="foot_joint" class="limb" pos="-0.13 0 0.1" range="-45 45"/>
            <!-- a capsule along x, from 0.13 m behind the ankle to 0.26 m ahead of it -->
            <geom name="foot_geom" class="limb" pos="-0.065 0 0.1" axisangle="0 -1 0 90" size="0.06 0.195"
                  friction="2"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor joint="thigh_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
