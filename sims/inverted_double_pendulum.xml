<!--
  onsac model: inverted double pendulum (InvertedDoublePendulum-v5)

  A cart on a rail (slide joint "slider", x) carries two 0.6 m poles in series, each on an unlimited
  hinge about y ("hinge", "hinge2"). The site "tip" marks the free end of the upper pole; at qpos0 it
  is at (0, 0, 1.2). A motor "slide" drives the cart with gear 500 for ctrl in [-1, 1].
  Nothing collides (every geom, including the floor far below, has contype 0).

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [slider (m), hinge (rad), hinge2 (rad)], qpos0 = 0
    cart 10.472 kg, pole 4.1987 kg, pole2 4.1987 kg, total 18.8695 kg
    slider limited to [-1, 1] m with limit margin 0.01; joint damping 0.05
    RK4, timestep 0.01 s, gravity (1e-5, 0, -9.81): the tiny x component breaks the symmetry
  Units: metres, kilograms (geom volumes at density 1000); no angles appear.
-->
<mujoco model="inverted_double_pendulum">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4" gravity="1e-5 0 -9.81"/>
  <size nstack="3000"/>

  <default>
    <joint damping="0.05"/>
    <geom contype="0" friction="1 0.1 0.1"/>
    <default class="along_x">
      <geom type="capsule" quat="0.707 0 0.707 0"/>
    </default>
    <default class="pole">
      <joint type="hinge" axis="0 1 0" limited="false"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.6" size="0.045" rgba="0 0.7 0.7 1"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -3" size="40 40 40" rgba="0.8 0.9 0.8 1"/>
    <geom name="rail" class="along_x" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-1 1" margin="0.01"/>
      <geom name="cart" class="along_x" size="0.1 0.1" rgba="0.7 0.7 0 1"/>
      <body name="pole">
        <joint name="hinge" class="pole"/>
        <geom name="cpole" class="pole"/>
        <body name="pole2" pos="0 0 0.6">
          <joint name="hinge2" class="pole"/>
          <geom name="cpole2" class="pole"/>
          <site name="tip" pos="0 0 0.6" size="0.01 0.01"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="slide" joint="slider" gear="500" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
