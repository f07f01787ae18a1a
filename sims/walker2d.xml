<!--
  onsac model: planar biped walker (Walker2d-v5)

  A torso with two identical legs (thigh, leg, foot) in the x-z plane. The torso moves in the plane
  through "rootx" (slide x), "rootz" (slide z, ref 1.25, so qpos[1] is the torso's world z) and
  "rooty" (pitch). Six unnamed motors (gear 100, ctrl in [-1, 1]) drive, in order, the right thigh,
  knee and ankle, then the left ones. Both feet have friction 1.9 (the v5 model; in Gymnasium's
  older walker2d.xml the right foot had 0.9).

  The legs share one set of segment classes, so right and left are identical by construction. As in
  hopper.xml, the lengths come from a model first written in world coordinates, and the exact
  doubles of that conversion are kept (0.19999999999999996 = 1.45 - 1.25, ...).

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [rootx, rootz (m), rooty, thigh, leg, foot, thigh_left, leg_left, foot_left (rad)]
    qpos0 = [0, 1.25, 0, ...]; total mass 23.6771 kg (geom volumes at density 1000)
    thighs and knees limited to [-150, 0] deg, ankles to [-45, 45] deg; armature 0.01, damping 0.1
    contacts: condim 3, friction 0.9 (feet 1.9); only the floor has conaffinity, so the legs do not
    collide with each other; RK4, timestep 0.002 s
  Units: metres, kilograms, degrees.
-->
<mujoco model="walker2d">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <geom contype="1" conaffinity="0" condim="3" density="1000" friction="0.7 0.1 0.1"
          rgba="0.8 0.6 0.4 1"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <!-- limb joints bend about -y -->
    <default class="limb">
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule" friction="0.9"/>
      <default class="thigh">
        <joint range="-150 0"/>
        <geom pos="0 0 -0.2250000000000001" size="0.05 0.22500000000000003"/>
      </default>
      <default class="leg">
        <joint pos="0 0 0.25" range="-150 0"/>
        <geom size="0.04 0.25"/>
      </default>
      <!-- a 0.2 m capsule along x under the ankle, pointing forward -->
      <default class="foot">
        <joint pos="-0.2 0 0.1" range="-45 45"/>
        <geom pos="-0.1 0 0.1" axisangle="0 -1 0 90" size="0.06 0.1" friction="1.9"/>
      </default>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" class="root" type="slide" axis="1 0 0" pos="0 0 -1.25"/>
      <joint name="rootz" class="root" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso_geom" class="limb" size="0.05 0.19999999999999996"/>

      <body name="thigh" pos="0 0 -0.19999999999999996">
        <joint name="thigh_joint" class="thigh"/>
        <geom name="thigh_geom" class="thigh"/>
        <body name="leg" pos="0 0 -0.7000000000000001">
          <joint name="leg_joint" class="leg"/>
          <geom name="leg_geom" class="leg"/>
          <body name="foot" pos="0.2 0 -0.35">
            <joint name="foot_joint" class="foot"/>
            <geom name="foot_geom" class="foot"/>
          </body>
        </body>
      </body>

      <body name="thigh_left" pos="0 0 -0.19999999999999996">
        <joint name="thigh_left_joint" class="thigh"/>
        <geom name="thigh_left_geom" class="thigh" rgba="0.7 0.3 0.6 1"/>
        <body name="leg_left" pos="0 0 -0.7000000000000001">
          <joint name="leg_left_joint" class="leg"/>
          <geom name="leg_left_geom" class="leg" rgba="0.7 0.3 0.6 1"/>
          <body name="foot_left" pos="0.2 0 -0.35">
            <joint name="foot_left_joint" class="foot"/>
            <geom name="foot_left_geom" class="foot" rgba="0.7 0.3 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor joint="thigh_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="thigh_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
