<!--
  onsac model: 3D humanoid lying on the floor (HumanoidStandup-v5)

  The body of humanoid.xml (same bodies, joints, geoms, actuators, masses and options) laid out
  along +x on the floor: the torso frame starts 0.105 m above the floor with the identity
  orientation, and the abdomen, legs and feet are placed along x instead of down -z. The arms keep
  their humanoid.xml placement. The only joint difference is the left hip_y range, [-120, 20] deg
  (the right one stays [-110, 20]). The task rewards raising the torso.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [x, y, z, qw, qx, qy, qz, 17 hinges (rad)], qpos0 z = 0.105, 14 bodies
    total mass 42.1160 kg (geom volumes at density 1000)
    joints, tendons, actuators, contacts and options exactly as in humanoid.xml
  Units: metres, kilograms, degrees.
-->
<mujoco model="humanoidstandup">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.003" integrator="RK4" solver="PGS" iterations="50"/>

  <default>
    <joint type="hinge" limited="true" armature="1" damping="1"/>
    <geom contype="1" conaffinity="1" condim="1" margin="0.001" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-0.4 0.4"/>
    <default class="abdomen">
      <joint armature="0.02" damping="5" stiffness="10"/>
    </default>
    <default class="hip">
      <joint armature="0.01" damping="5" stiffness="10"/>
    </default>
    <default class="knee">
      <joint armature="0.006" pos="0 0 0.02" axis="0 -1 0" range="-160 -2"/>
    </default>
    <default class="arm">
      <joint stiffness="1"/>
    </default>
    <default class="foot">
      <geom type="sphere" pos="0 0 0.1" size="0.075"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.125" condim="3" friction="1 0.1 0.1"
          rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 0.105">
      <joint name="root" type="free" limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso1" type="capsule" fromto="0 -0.07 0 0 0.07 0" size="0.07"/>
      <geom name="head" type="sphere" pos="-0.15 0 0" size="0.09"/>
      <geom name="uwaist" type="capsule" fromto="0.11 -0.06 0 0.11 0.06 0" size="0.06"/>

      <!-- both abdomen links lean back very slightly (quaternion (1, 0, -0.002, 0)) -->
      <body name="lwaist" pos="0.21 0 0" quat="1 0 -0.002 0">
        <geom name="lwaist" type="capsule" fromto="0 -0.06 0 0 0.06 0" size="0.06"/>
        <joint name="abdomen_z" class="abdomen" pos="0 0 0.065" axis="0 0 1" range="-45 45" stiffness="20"/>
        <joint name="abdomen_y" class="abdomen" pos="0 0 0.065" axis="0 1 0" range="-75 30"/>
        <body name="pelvis" pos="0.165 0 0" quat="1 0 -0.002 0">
          <joint name="abdomen_x" class="abdomen" pos="0 0 0.1" axis="1 0 0" range="-35 35"/>
          <geom name="butt" type="capsule" fromto="-0.02 -0.07 0 -0.02 0.07 0" size="0.09"/>

          <body name="right_thigh" pos="0 -0.1 0">
            <joint name="right_hip_x" class="hip" axis="1 0 0" range="-25 5"/>
            <joint name="right_hip_z" class="hip" axis="0 0 1" range="-60 35"/>
            <joint name="right_hip_y" class="hip" axis="0 1 0" range="-110 20" stiffness="20" armature="0.008"/>
            <geom name="right_thigh1" type="capsule" fromto="0 0 0 0.34 0.01 0" size="0.06"/>
            <body name="right_shin" pos="0.403 0.01 0">
              <joint name="right_knee" class="knee"/>
              <geom name="right_shin1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="right_foot" pos="0.35 0 -0.1">
                <geom name="right_foot" class="foot"/>
              </body>
            </body>
          </body>

          <!-- the left hip axes x and z are mirrored (-x, -z), so equal angles give mirrored poses -->
          <body name="left_thigh" pos="0 0.1 0">
            <joint name="left_hip_x" class="hip" axis="-1 0 0" range="-25 5"/>
            <joint name="left_hip_z" class="hip" axis="0 0 -1" range="-60 35"/>
            <joint name="left_hip_y" class="hip" axis="0 1 0" range="-120 20" stiffness="20"/>
            <geom name="left_thigh1" type="capsule" fromto="0 0 0 0.34 -0.01 0" size="0.06"/>
            <body name="left_shin" pos="0.403 -0.01 0">
              <joint name="left_knee" class="knee" stiffness="1"/>
              <geom name="left_shin1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.049"/>
              <body name="left_foot" pos="0.35 0 -0.1">
                <geom name="left_foot" class="foot"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="right_upper_arm" pos="0 -0.17 0.06">
        <joint name="right_shoulder1" class="arm" axis="2 1 1" range="-85 60" armature="0.0068"/>
        <joint name="right_shoulder2" class="arm" axis="0 -1 1" range="-85 60" armature="0.0051"/>
        <geom name="right_uarm1" type="capsule" fromto="0 0 0 0.16 -0.16 -0.16" size="0.04"/>
        <body name="right_lower_arm" pos="0.18 -0.18 -0.18">
          <joint name="right_elbow" axis="0 -1 1" range="-90 50" armature="0.0028"/>
          <geom name="right_larm" type="capsule" fromto="0.01 0.01 0.01 0.17 0.17 0.17" size="0.031"/>
          <geom name="right_hand" type="sphere" pos="0.18 0.18 0.18" size="0.04"/>
        </body>
      </body>

      <body name="left_upper_arm" pos="0 0.17 0.06">
        <joint name="left_shoulder1" class="arm" axis="2 -1 1" range="-60 85" armature="0.0068"/>
        <joint name="left_shoulder2" class="arm" axis="0 1 1" range="-60 85" armature="0.0051"/>
        <geom name="left_uarm1" type="capsule" fromto="0 0 0 0.16 0.16 -0.16" size="0.04"/>
        <body name="left_lower_arm" pos="0.18 0.18 -0.18">
          <joint name="left_elbow" axis="0 -1 -1" range="-90 50" armature="0.0028"/>
          <geom name="left_larm" type="capsule" fromto="0.01 -0.01 0.01 0.17 -0.17 0.17" size="0.031"/>
          <geom name="left_hand" type="sphere" pos="0.18 -0.18 0.18" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="left_hipknee">
      <joint joint="left_hip_y" coef="-1"/>
      <joint joint="left_knee" coef="1"/>
    </fixed>
    <fixed name="right_hipknee">
      <joint joint="right_hip_y" coef="-1"/>
      <joint joint="right_knee" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <motor name="abdomen_y" joint="abdomen_y" gear="100"/>
    <motor name="abdomen_z" joint="abdomen_z" gear="100"/>
    <motor name="abdomen_x" joint="abdomen_x" gear="100"/>
    <motor name="right_hip_x" joint="right_hip_x" gear="100"/>
    <motor name="right_hip_z" joint="right_hip_z" gear="100"/>
    <motor name="right_hip_y" joint="right_hip_y" gear="300"/>
    <motor name="right_knee" joint="right_knee" gear="200"/>
    <motor name="left_hip_x" joint="left_hip_x" gear="100"/>
    <motor name="left_hip_z" joint="left_hip_z" gear="100"/>
    <motor name="left_hip_y" joint="left_hip_y" gear="300"/>
    <motor name="left_knee" joint="left_knee" gear="200"/>
    <motor name="right_shoulder1" joint="right_shoulder1" gear="25"/>
    <motor name="right_shoulder2" joint="right_shoulder2" gear="25"/>
    <motor name="right_elbow" joint="right_elbow" gear="25"/>
    <motor name="left_shoulder1" joint="left_shoulder1" gear="25"/>
    <motor name="left_shoulder2" joint="left_shoulder2" gear="25"/>
    <motor name="left_elbow" joint="left_elbow" gear="25"/>
  </actuator>
</mujoco>
