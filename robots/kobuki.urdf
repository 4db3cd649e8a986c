<?xml version="1.0"?>
<!--
  Kobuki-like differential-drive base with an RPLidar-A1-like sensor on top.

  Dimensions from the kobuki_description URDF and the Kobuki driver documentation: base cylinder
  radius 0.176 m and height 0.109 m at 0.0102 m ground clearance, 2.4 kg; driven wheels radius
  0.035 m, width 0.021 m, 0.230 m apart; one caster in front and one behind.

  base_link sits on the floor midway between the wheels (where base_footprint is on the real robot),
  so that a pose read from this frame is the pose the planner and the odometry talk about. The mass
  centre is the cylinder's centre, above it; the simulator converts PyBullet's centre-of-mass pose
  back to this frame.

  Casters have no friction at all: with PyBullet's default friction they carry weight and brake the
  robot, which then neither drives straight nor turns on the spot. Load with
  URDF_USE_IMPLICIT_CYLINDER: faceted wheels otherwise roll about 2 % too far per turn.
-->
<robot name="kobuki">
  <material name="kobuki_dark"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="kobuki_wheel"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="lidar_blue"><color rgba="0.1 0.3 0.8 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0647" rpy="0 0 0"/>
      <mass value="2.4"/>
      <!-- solid cylinder r = 0.176, h = 0.109: Ixx = Iyy = m (3 r^2 + h^2) / 12, Izz = m r^2 / 2 -->
      <inertia ixx="0.020962" ixy="0" ixz="0" iyy="0.020962" iyz="0" izz="0.037171"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0647" rpy="0 0 0"/>
      <geometry><cylinder radius="0.176" length="0.109"/></geometry>
      <material name="kobuki_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0647" rpy="0 0 0"/>
      <geometry><cylinder radius="0.176" length="0.109"/></geometry>
    </collision>
  </link>

  <link name="wheel_left_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <!-- solid disc r = 0.035, w = 0.021 about its own axis (local z before the rotation) -->
      <inertia ixx="0.0000343" ixy="0" ixz="0" iyy="0.0000343" iyz="0" izz="0.0000613"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.035" length="0.021"/></geometry>
      <material name="kobuki_wheel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.035" length="0.021"/></geometry>
    </collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.115 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="wheel_right_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0000343" ixy="0" ixz="0" iyy="0.0000343" iyz="0" izz="0.0000613"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.035" length="0.021"/></geometry>
      <material name="kobuki_wheel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.035" length="0.021"/></geometry>
    </collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.115 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="caster_front_link">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="0.000001" ixy="0" ixz="0" iyy="0.000001" iyz="0" izz="0.000001"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.017"/></geometry>
    </collision>
  </link>
  <joint name="caster_front_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_front_link"/>
    <origin xyz="0.115 0 0.019" rpy="0 0 0"/>
  </joint>

  <link name="caster_back_link">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="0.000001" ixy="0" ixz="0" iyy="0.000001" iyz="0" izz="0.000001"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.017"/></geometry>
    </collision>
  </link>
  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.115 0 0.019" rpy="0 0 0"/>
  </joint>

  <!-- lidar_link is the optical centre of the scanner (beams leave from here, 0.15 m up); the
       housing hangs below it down to the top of the base, so rays start inside it and never hit it -->
  <link name="lidar_link">
    <!-- the inertial frame is kept on the optical centre: PyBullet casts rays given in a link's
         frame from its inertial frame -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.17"/>
      <inertia ixx="0.000075" ixy="0" ixz="0" iyy="0.000075" iyz="0" izz="0.000104"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0104" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.04"/></geometry>
      <material name="lidar_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0104" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_link"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
</robot>
