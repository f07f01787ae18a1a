<!--
  onsac model: inverted pendulum (InvertedPendulum-v5)

  A cart slides along a 2 m rail (slide joint "slider", x) and carries a pole on a hinge ("hinge", y).
  A single motor "slide" pushes the cart with gear 100 for ctrl in [-3, 3]. Nothing collides.

  Quantities this file must reproduce (tests/parity/model_parity_test.cpp):
    qpos = [slider (m), hinge (rad)], qpos0 = 0; cart 10.472 kg, pole 5.0186 kg, total 15.4906 kg
    slider limited to [-1, 1] m, hinge limited to [-90, 90] deg, joint damping 1, no armature
    RK4, timestep 0.02 s, gravity (0, 0, -9.81), friction (1, 0.1, 0.1) on every geom
  Units: metres, kilograms (from geom volumes at density 1000), degrees.
-->
<mujoco model="inverted_pendulum">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <size nstack="3000"/>

  <default>
    <joint limited="true" damping="1" armature="0"/>
    <geom contype="0" friction="1 0.1 0.1"/>
    <!-- capsules lying along x: the rail and the cart body -->
    <default class="along_x">
      <geom type="capsule" quat="0.707 0 0.707 0"/>
    </default>
  </default>

  <worldbody>
    <geom name="rail" class="along_x" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart">
      <joint name="slider" type="slide" axis="1 0 0" range="-1 1"/>
      <geom name="cart" class="along_x" size="0.1 0.1" rgba="0.7 0.7 0 1"/>
      <body name="pole">
        <joint name="hinge" type="hinge" axis="0 1 0" range="-90 90"/>
        <!-- 0.6 m pole, tilted by 1 mm at the top so that it does not start exactly upright -->
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049" rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
