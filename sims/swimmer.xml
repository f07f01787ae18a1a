<!--
  onsac model: three-link swimmer (Swimmer-v5)

  Three 1 m capsule links (radius 0.1 m, 35.605 kg each) in a viscous fluid, in the horizontal plane.
  The head link "torso" moves freely in the plane through "slider1" (x), "slider2" (y) and
  "free_body_rot" (rotation about z); "motor1_rot" and "motor2_rot" bend the chain at the two
  junctions (limited to [-100, 100] deg). Two unnamed motors (gear 150, ctrl in [-1, 1]) drive the
  junction hinges. Nothing collides; propulsion comes from MuJoCo's legacy inertia-box fluid model.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [slider1, slider2 (m), free_body_rot, motor1_rot, motor2_rot (rad)], qpos0 = 0
    total mass 106.814 kg; every joint has armature 0.1
    RK4, timestep 0.01 s, medium density 4000 and viscosity 0.1
  Units: metres, kilograms (geom volumes at density 1000), degrees.
-->
<mujoco model="swimmer">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4" density="4000" viscosity="0.1"/>

  <default>
    <joint armature="0.1"/>
    <geom contype="0" conaffinity="0" condim="1" rgba="0.8 0.6 0.4 1"/>
    <default class="link">
      <geom type="capsule" size="0.1" density="1000"/>
    </default>
    <default class="junction">
      <joint type="hinge" axis="0 0 1" limited="true" range="-100 100"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -0.1" size="40 40 0.1" condim="3" rgba="0.8 0.9 0.8 1"/>
    <!-- the head link spans x = 0.5 .. 1.5 of its own frame -->
    <body name="torso">
      <joint name="slider1" type="slide" axis="1 0 0"/>
      <joint name="slider2" type="slide" axis="0 1 0"/>
      <joint name="free_body_rot" type="hinge" axis="0 0 1"/>
      <geom class="link" fromto="1.5 0 0 0.5 0 0"/>
      <body name="mid" pos="0.5 0 0">
        <joint name="motor1_rot" class="junction"/>
        <geom class="link" fromto="0 0 0 -1 0 0"/>
        <body name="back" pos="-1 0 0">
          <joint name="motor2_rot" class="junction"/>
          <geom class="link" fromto="0 0 0 -1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor joint="motor1_rot" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="motor2_rot" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
