<?xml version="1.0"?>
<!--
  diffbot: robot description of the differential-drive robot of Cerkala et al. (2015).

  Plain URDF (no xacro on Debian): every physical number below is DUPLICATED from
  config/diffbot.yaml, the one source of truth. test/test_description_urdf.cpp fails when the
  two disagree; change both together.

    wheel_radius           0.033    -> wheel cylinders radius, wheel joint origin z
    wheel_separation       0.160    -> wheel joint origins y = +/- 0.080
    chassis_mass           0.85     -> chassis_link inertial mass
    chassis_inertia        0.003593 -> chassis_link inertial izz
    com_offset            -0.02     -> chassis_link inertial origin x
    wheel_mass             0.075    -> wheel inertial mass
    wheel_inertia          1.0e-4   -> wheel inertial iyy (about the wheel axis)
    wheel_inertia_diameter 2.31e-5  -> wheel inertial ixx, izz (about a diameter)

  Frames (REP 103/105): base_link lies on the ground plane under the midpoint P of the wheel
  axle (the paper's reference point, the pose the simulator publishes in odom), x forward,
  y left, z up. The left wheel is at +y, the right at -y. Both wheel joints turn about +y, so a
  positive angle of either wheel moves the robot forward (+x). base_link, the root, carries no
  inertia (KDL, used by robot_state_publisher, rejects an inertial root link): the chassis is
  chassis_link, fixed to base_link with the identity transform.

  Shapes: the chassis is the 0.138 m x 0.178 m box of the YAML inertia comment (TurtleBot3
  Burger footprint), drawn as a plate above the wheels so that the wheels stay visible; a red
  nose marks the front in a top-down view. The caster ball is behind the axle.
-->
<robot name="diffbot">

  <material name="chassis_grey">
    <color rgba="0.35 0.37 0.40 1.0"/>
  </material>
  <material name="nose_red">
    <color rgba="0.85 0.10 0.10 1.0"/>
  </material>
  <material name="tyre_black">
    <color rgba="0.08 0.08 0.08 1.0"/>
  </material>
  <material name="hub_white">
    <color rgba="0.90 0.90 0.90 1.0"/>
  </material>
  <material name="caster_grey">
    <color rgba="0.60 0.60 0.60 1.0"/>
  </material>

  <!-- ==== chassis =========================================================================== -->
  <link name="base_link"/>

  <joint name="chassis_joint" type="fixed">
    <parent link="base_link"/>
    <child link="chassis_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="chassis_link">
    <!-- chassis plate: 0.138 (x) x 0.178 (y) x 0.060 (z) m, bottom 0.072 m above the ground,
         centred 0.032 m behind the axle (TurtleBot3 Burger layout) -->
    <visual>
      <origin xyz="-0.032 0 0.102" rpy="0 0 0"/>
      <geometry>
        <box size="0.138 0.178 0.060"/>
      </geometry>
      <material name="chassis_grey"/>
    </visual>
    <!-- heading marker at the front edge of the plate -->
    <visual>
      <origin xyz="0.027 0 0.134" rpy="0 0 0"/>
      <geometry>
        <box size="0.020 0.060 0.004"/>
      </geometry>
      <material name="nose_red"/>
    </visual>
    <!-- column from the plate down to the caster -->
    <visual>
      <origin xyz="-0.081 0 0.046" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.008" length="0.052"/>
      </geometry>
      <material name="caster_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.032 0 0.102" rpy="0 0 0"/>
      <geometry>
        <box size="0.138 0.178 0.060"/>
      </geometry>
    </collision>
    <!-- m_c = chassis_mass, centre of mass at x = com_offset (d), izz = chassis_inertia (J_c);
         ixx = m (b^2 + h^2) / 12, iyy = m (a^2 + h^2) / 12 for the 0.138 x 0.178 x 0.060 box -->
    <inertial>
      <origin xyz="-0.02 0 0.102" rpy="0 0 0"/>
      <mass value="0.85"/>
      <inertia ixx="0.002499" ixy="0" ixz="0" iyy="0.001604" iyz="0" izz="0.003593"/>
    </inertial>
  </link>

  <!-- ==== driving wheels ===================================================================== -->
  <!-- joint origin: x = 0 (axle through P), y = +/- wheel_separation / 2, z = wheel_radius -->
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.080 0.033" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="left_wheel_link">
    <!-- tyre: cylinder of wheel_radius, 0.018 m wide, its axis turned from z onto y -->
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
      <material name="tyre_black"/>
    </visual>
    <!-- off-centre hub spoke on the outer face (+y), so the wheel's rotation is visible -->
    <visual>
      <origin xyz="0.014 0.0095 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.028 0.002 0.008"/>
      </geometry>
      <material name="hub_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
    </collision>
    <!-- m_w = wheel_mass; iyy = wheel_inertia (J_w, axis); ixx = izz = wheel_inertia_diameter (J_m) -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="2.31e-5" ixy="0" ixz="0" iyy="1.0e-4" iyz="0" izz="2.31e-5"/>
    </inertial>
  </link>

  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.080 0.033" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="right_wheel_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
      <material name="tyre_black"/>
    </visual>
    <!-- hub spoke on the outer face (-y) -->
    <visual>
      <origin xyz="0.014 -0.0095 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.028 0.002 0.008"/>
      </geometry>
      <material name="hub_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="2.31e-5" ixy="0" ixz="0" iyy="1.0e-4" iyz="0" izz="2.31e-5"/>
    </inertial>
  </link>

  <!-- ==== caster ============================================================================ -->
  <!-- passive ball caster behind the axle, touching the ground (not part of the model: the
       paper's dynamics neglect it) -->
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_link"/>
    <origin xyz="-0.081 0 0.010" rpy="0 0 0"/>
  </joint>

  <link name="caster_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.010"/>
      </geometry>
      <material name="caster_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.010"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="2.0e-7" ixy="0" ixz="0" iyy="2.0e-7" iyz="0" izz="2.0e-7"/>
    </inertial>
  </link>

</robot>
