<?xml version="1.0"?>
<!--
  Rethink Robotics Sawyer, 7-DOF arm (right arm, pedestal/head/camera branches left out).

  Written for this project from the robot's published kinematic parameters (joint origins,
  axes and limits as in the manufacturer/community description of the robot, so forward
  kinematics is identical). It is ONLY the kinematic chain that CollisionIK solves over:
    base -> right_hand, 7 movable joints:
      right_j0, right_j1, right_j2, right_j3,
      right_j4, right_j5, right_j6.
  No visual meshes and no inertial data. Collision geometry: one cylinder per link along the
  segment from the link's frame origin to the next joint's origin (origin at the midpoint,
  local z along the segment), radius sized to the real link; links whose segment is shorter
  than 1 cm, and the tip frame, have none.
-->
<robot name="sawyer">

  <!-- robot base frame (pedestal top) -->
  <link name="base"/>  <!-- next joint at this origin: no segment, no collision -->

  <joint name="right_arm_mount" type="fixed">
    <parent link="base"/>
    <child link="right_arm_base_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
  </joint>

  <!-- arm base, up to the J0 axis -->
  <link name="right_arm_base_link">
    <!-- cylinder r 0.08 m along the 0.08 m segment to joint right_j0 -->
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="right_j0" type="revolute">
    <parent link="right_arm_base_link"/>
    <child link="right_l0"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0503" upper="3.0503" effort="80.0" velocity="1.74"/>
  </joint>

  <!-- J0 housing / shoulder, up to the J1 axis -->
  <link name="right_l0">
    <!-- cylinder r 0.08 m along the 0.255401644 m segment to joint right_j1 -->
    <collision>
      <origin xyz="0.0405 0.025 0.1185" rpy="0 0.381921569 0.553031444"/>
      <geometry><cylinder radius="0.08" length="0.255401644"/></geometry>
    </collision>
  </link>

  <joint name="right_j1" type="revolute">
    <parent link="right_l0"/>
    <child link="right_l1"/>
    <origin xyz="0.081 0.05 0.237" rpy="-1.57079632679 1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.8095" upper="2.2736" effort="80.0" velocity="1.328"/>
  </joint>

  <!-- shoulder link J1 -> J2 -->
  <link name="right_l1">
    <!-- cylinder r 0.07 m along the 0.199765488 m segment to joint right_j2 -->
    <collision>
      <origin xyz="0 -0.07 0.07125" rpy="0 0.776548837 -1.570796327"/>
      <geometry><cylinder radius="0.07" length="0.199765488"/></geometry>
    </collision>
  </link>

  <joint name="right_j2" type="revolute">
    <parent link="right_l1"/>
    <child link="right_l2"/>
    <origin xyz="0 -0.14 0.1425" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0426" upper="3.0426" effort="40.0" velocity="1.957"/>
  </joint>

  <!-- upper arm J2 -> J3 -->
  <link name="right_l2">
    <!-- cylinder r 0.06 m along the 0.263370462 m segment to joint right_j3 -->
    <collision>
      <origin xyz="0 -0.021 0.13" rpy="0 0.160154961 -1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.263370462"/></geometry>
    </collision>
  </link>

  <joint name="right_j3" type="revolute">
    <parent link="right_l2"/>
    <child link="right_l3"/>
    <origin xyz="0 -0.042 0.26" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0439" upper="3.0439" effort="40.0" velocity="1.957"/>
  </joint>

  <!-- elbow link J3 -> J4 -->
  <link name="right_l3">
    <!-- cylinder r 0.06 m along the 0.177840518 m segment to joint right_j4 -->
    <collision>
      <origin xyz="0 -0.0625 -0.06325" rpy="0 2.362158634 -1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.177840518"/></geometry>
    </collision>
  </link>

  <joint name="right_j4" type="revolute">
    <parent link="right_l3"/>
    <child link="right_l4"/>
    <origin xyz="0 -0.125 -0.1265" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" effort="9.0" velocity="3.485"/>
  </joint>

  <!-- forearm J4 -> J5 -->
  <link name="right_l4">
    <!-- cylinder r 0.05 m along the 0.276741757 m segment to joint right_j5 -->
    <collision>
      <origin xyz="0 0.0155 0.1375" rpy="0 0.112253389 1.570796327"/>
      <geometry><cylinder radius="0.05" length="0.276741757"/></geometry>
    </collision>
  </link>

  <joint name="right_j5" type="revolute">
    <parent link="right_l4"/>
    <child link="right_l5"/>
    <origin xyz="0 0.031 0.275" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" effort="9.0" velocity="3.485"/>
  </joint>

  <!-- wrist J5 -> J6 -->
  <link name="right_l5">
    <!-- cylinder r 0.045 m along the 0.152276361 m segment to joint right_j6 -->
    <collision>
      <origin xyz="0 -0.055 0.05265" rpy="0 0.807224701 -1.570796327"/>
      <geometry><cylinder radius="0.045" length="0.152276361"/></geometry>
    </collision>
  </link>

  <joint name="right_j6" type="revolute">
    <parent link="right_l5"/>
    <child link="right_l6"/>
    <origin xyz="0 -0.11 0.1053" rpy="-1.57079632679 -0.17453 3.1416"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.7124" upper="4.7124" effort="9.0" velocity="4.545"/>
  </joint>

  <!-- wrist J6 / flange -->
  <link name="right_l6">
    <!-- cylinder r 0.04 m along the 0.0245 m segment to joint right_hand -->
    <collision>
      <origin xyz="0 0 0.01225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0245"/></geometry>
    </collision>
  </link>

  <joint name="right_hand" type="fixed">
    <parent link="right_l6"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.0245" rpy="0 0 1.570796"/>
  </joint>

  <!-- end-effector frame (hand) -->
  <link name="right_hand"/>  <!-- chain tip: no geometry of its own -->

</robot>
