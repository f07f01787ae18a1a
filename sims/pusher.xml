<!--
  onsac model: seven-joint arm pushing a puck (Pusher-v5)

  A PR2-like right arm in zero gravity: shoulder pan (z), shoulder lift (y), upper-arm roll (x),
  elbow flex (y), forearm roll (x), wrist flex (y) and wrist roll (x), all limited. The body
  "tips_arm" at the wrist carries two small finger spheres; the wrist's three capsules are the only
  arm geoms that collide. A light cylinder "object" (the puck) slides on the table top through
  obj_slidey then obj_slidex (y before x). The "goal" disc is positioned by goal_slidey and
  goal_slidex and never collides. Seven unnamed motors (gear 1, ctrl in [-2, 2]), one per arm hinge.

  This is the v5 model: the puck's density is 0.01 (so that it is heavier than air) and it has no
  extra invisible sphere.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [7 arm hinges (rad), obj_slidey, obj_slidex, goal_slidey, goal_slidex (m)], qpos0 = 0
    total mass 13.6730 kg (geom volumes at density 300); object 7.85e-6 kg, goal 4.0e-10 kg
    xpos at qpos0: tips_arm (0.821, -0.6, 0), object (0.45, -0.05, -0.275), goal (0.45, -0.05, -0.323)
    joints armature 0.04; contacts condim 1, friction 0.8, margin 0.002
    Euler, timestep 0.01 s, gravity 0, 20 solver iterations
  Units: metres, kilograms, radians.
-->
<mujoco model="pusher">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="Euler" gravity="0 0 0" iterations="20"/>

  <default>
    <joint type="hinge" limited="true" armature="0.04" damping="1"/>
    <geom contype="0" conaffinity="0" condim="1" density="300" friction="0.8 0.1 0.1" margin="0.002"/>
    <!-- geoms that take part in contacts -->
    <default class="solid">
      <geom contype="1" conaffinity="1"/>
      <default class="finger">
        <geom type="capsule" size="0.02"/>
      </default>
    </default>
    <default class="eye">
      <geom type="sphere" rgba="0.6 0.6 0.6 1"/>
    </default>
    <!-- the puck and the goal move in the table plane -->
    <default class="planar">
      <joint type="slide" range="-10.3213 10.3" damping="0.5"/>
    </default>
  </default>

  <worldbody>
    <geom name="table" class="solid" type="plane" pos="0 0.5 -0.325" size="1 1 0.1"/>

    <body name="r_shoulder_pan_link" pos="0 -0.6 0">
      <joint name="r_shoulder_pan_joint" axis="0 0 1" range="-2.2854 1.714602" damping="1"/>
      <geom name="e1" class="eye" pos="-0.06 0.05 0.2" size="0.05"/>
      <geom name="e2" class="eye" pos="0.06 0.05 0.2" size="0.05"/>
      <geom name="e1p" class="eye" pos="-0.06 0.09 0.2" size="0.03" rgba="0.1 0.1 0.1 1"/>
      <geom name="e2p" class="eye" pos="0.06 0.09 0.2" size="0.03" rgba="0.1 0.1 0.1 1"/>
      <geom name="sp" type="capsule" fromto="0 0 -0.4 0 0 0.2" size="0.1"/>

      <body name="r_shoulder_lift_link" pos="0.1 0 0">
        <joint name="r_shoulder_lift_joint" axis="0 1 0" range="-0.5236 1.3963" damping="1"/>
        <geom name="sl" type="capsule" fromto="0 -0.1 0 0 0.1 0" size="0.1"/>

        <body name="r_upper_arm_roll_link">
          <joint name="r_upper_arm_roll_joint" axis="1 0 0" range="-1.5 1.7" damping="0.1"/>
          <geom name="uar" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02"/>

          <body name="r_upper_arm_link">
            <geom name="ua" type="capsule" fromto="0 0 0 0.4 0 0" size="0.06"/>

            <body name="r_elbow_flex_link" pos="0.4 0 0">
              <joint name="r_elbow_flex_joint" axis="0 1 0" range="-2.3213 0" damping="0.1"/>
              <geom name="ef" type="capsule" fromto="0 -0.02 0 0 0.02 0" size="0.06"/>

              <body name="r_forearm_roll_link">
                <joint name="r_forearm_roll_joint" axis="1 0 0" range="-1.5 1.5" damping="0.1"/>
                <geom name="fr" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02"/>

                <body name="r_forearm_link">
                  <geom name="fa" type="capsule" fromto="0 0 0 0.291 0 0" size="0.05"/>

                  <body name="r_wrist_flex_link" pos="0.321 0 0">
                    <joint name="r_wrist_flex_joint" axis="0 1 0" range="-1.094 0" damping="0.1"/>
                    <geom name="wf" type="capsule" fromto="0 -0.02 0 0 0.02 0" size="0.01"/>

                    <body name="r_wrist_roll_link">
                      <joint name="r_wrist_roll_joint" axis="1 0 0" range="-1.5 1.5" damping="0.1"/>
                      <!-- a U-shaped gripper: a cross bar and two prongs 0.1 m long -->
                      <geom class="finger" fromto="0 -0.1 0 0 0.1 0"/>
                      <geom class="finger" fromto="0 -0.1 0 0.1 -0.1 0"/>
                      <geom class="finger" fromto="0 0.1 0 0.1 0.1 0"/>
                      <body name="tips_arm">
                        <geom name="tip_arml" type="sphere" pos="0.1 -0.1 0" size="0.01"/>
                        <geom name="tip_armr" type="sphere" pos="0.1 0.1 0" size="0.01"/>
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

    <!-- the puck: a 10 cm wide, 10 cm tall cylinder resting on the table -->
    <body name="object" pos="0.45 -0.05 -0.275">
      <joint name="obj_slidey" class="planar" axis="0 1 0"/>
      <joint name="obj_slidex" class="planar" axis="1 0 0"/>
      <geom type="cylinder" size="0.05 0.05" density="0.01" contype="1" rgba="1 1 1 1"/>
    </body>

    <!-- the goal: a thin red disc just above the table, practically massless -->
    <body name="goal" pos="0.45 -0.05 -0.323">
      <joint name="goal_slidey" class="planar" axis="0 1 0"/>
      <joint name="goal_slidex" class="planar" axis="1 0 0"/>
      <geom type="cylinder" size="0.08 0.001" density="0.00001" rgba="1 0 0 1"/>
    </body>
  </worldbody>

  <actuator>
    <motor joint="r_shoulder_pan_joint" ctrllimited="true" ctrlrange="-2 2"/>
    <motor joint="r_shoulder_lift_joint" ctrllimited="true" ctrlrange="-2 2"/>
    <motor joint="r_upper_arm_roll_joint" ctrllimited="true" ctrlrange="-2 2"/>
    <motor joint="r_elbow_flex_joint" ctrllimited="true" ctrlrange="-2 2"/>
    <motor joint="r_forearm_roll_joint" ctrllimited="true" ctrlrange="-2 2"/>
    <motor joint="r_wrist_flex_joint" ctrllimited="true" ctrlrange="-2 2"/>
    <motor joint="r_wrist_roll_joint" ctrllimited="true" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
