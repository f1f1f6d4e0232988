<?xml version="1.0"?>
<!--
  Universal Robots UR5, 6-DOF arm.

  Written for this project from the robot's published kinematic parameters (joint origins,
  axes and limits as in the manufacturer/community description of the robot, so forward
  kinematics is identical). It is ONLY the kinematic chain that CollisionIK solves over:
    base_link -> ee_link, 6 movable joints:
      shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,
      wrist_2_joint, wrist_3_joint.
  No visual meshes and no inertial data. Collision geometry: one cylinder per link along the
  segment from the link's frame origin to the next joint's origin (origin at the midpoint,
  local z along the segment), radius sized to the real link; links whose segment is shorter
  than 1 cm, and the tip frame, have none.
-->
<robot name="ur5">

  <!-- mounting base (149 mm diameter foot) up to the shoulder-pan axis -->
  <link name="base_link">
    <!-- cylinder r 0.075 m along the 0.089159 m segment to joint shoulder_pan_joint -->
    <collision>
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.089159"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0.0 0.0 0.089159" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="150.0" velocity="3.15"/>
  </joint>

  <!-- shoulder housing, pan axis to the shoulder-lift axis -->
  <link name="shoulder_link">
    <!-- cylinder r 0.06 m along the 0.13585 m segment to joint shoulder_lift_joint -->
    <collision>
      <origin xyz="0 0.067925 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.13585"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.0 0.13585 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="150.0" velocity="3.15"/>
  </joint>

  <!-- upper arm, 425 mm tube from shoulder lift to elbow -->
  <link name="upper_arm_link">
    <!-- cylinder r 0.06 m along the 0.441534925 m segment to joint elbow_joint -->
    <collision>
      <origin xyz="0 -0.05985 0.2125" rpy="0 0.274535366 -1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.441534925"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.0 -0.1197 0.425" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="150.0" velocity="3.15"/>
  </joint>

  <!-- forearm, 392 mm tube from elbow to wrist 1 -->
  <link name="forearm_link">
    <!-- cylinder r 0.05 m along the 0.39225 m segment to joint wrist_1_joint -->
    <collision>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.39225"/></geometry>
    </collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0.0 0.0 0.39225" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="28.0" velocity="3.2"/>
  </joint>

  <!-- wrist 1 housing -->
  <link name="wrist_1_link">
    <!-- cylinder r 0.045 m along the 0.093 m segment to joint wrist_2_joint -->
    <collision>
      <origin xyz="0 0.0465 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.045" length="0.093"/></geometry>
    </collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0.0 0.093 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="28.0" velocity="3.2"/>
  </joint>

  <!-- wrist 2 housing -->
  <link name="wrist_2_link">
    <!-- cylinder r 0.045 m along the 0.09465 m segment to joint wrist_3_joint -->
    <collision>
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09465"/></geometry>
    </collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0.0 0.0 0.09465" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="28.0" velocity="3.2"/>
  </joint>

  <!-- wrist 3 housing and tool flange -->
  <link name="wrist_3_link">
    <!-- cylinder r 0.04 m along the 0.0823 m segment to joint ee_fixed_joint -->
    <collision>
      <origin xyz="0 0.04115 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.04" length="0.0823"/></geometry>
    </collision>
  </link>

  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ee_link"/>
    <origin xyz="0.0 0.0823 0.0" rpy="0.0 0.0 1.570796325"/>
  </joint>

  <!-- end-effector frame (tool flange, x out of the flange) -->
  <link name="ee_link"/>  <!-- chain tip: no geometry of its own -->

</robot>
