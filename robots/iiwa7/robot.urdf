<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 7 R800, 7-DOF arm.

  Written for this project from the robot's published kinematic parameters (joint origins,
  axes and limits as in the manufacturer/community description of the robot, so forward
  kinematics is identical). It is ONLY the kinematic chain that CollisionIK solves over:
    world -> iiwa_link_ee, 7 movable joints:
      iiwa_joint_1, iiwa_joint_2, iiwa_joint_3, iiwa_joint_4,
      iiwa_joint_5, iiwa_joint_6, iiwa_joint_7.
  No visual meshes and no inertial data. Collision geometry: one cylinder per link along the
  segment from the link's frame origin to the next joint's origin (origin at the midpoint,
  local z along the segment), radius sized to the real link; links whose segment is shorter
  than 1 cm, and the tip frame, have none.
-->
<robot name="iiwa7">

  <!-- world frame (robot mounting point) -->
  <link name="world"/>  <!-- next joint at this origin: no segment, no collision -->

  <joint name="world_iiwa_joint" type="fixed">
    <parent link="world"/>
    <child link="iiwa_link_0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- base, up to the A1 axis -->
  <link name="iiwa_link_0">
    <!-- cylinder r 0.08 m along the 0.15 m segment to joint iiwa_joint_1 -->
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.15"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="10"/>
  </joint>

  <!-- A1 -> A2 -->
  <link name="iiwa_link_1">
    <!-- cylinder r 0.07 m along the 0.19 m segment to joint iiwa_joint_2 -->
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.19"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.19" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="10"/>
  </joint>

  <!-- A2 -> A3 -->
  <link name="iiwa_link_2">
    <!-- cylinder r 0.07 m along the 0.21 m segment to joint iiwa_joint_3 -->
    <collision>
      <origin xyz="0 0.105 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.07" length="0.21"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0.21 0" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="10"/>
  </joint>

  <!-- A3 -> A4 -->
  <link name="iiwa_link_3">
    <!-- cylinder r 0.065 m along the 0.19 m segment to joint iiwa_joint_4 -->
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.19"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.19" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="10"/>
  </joint>

  <!-- A4 -> A5 -->
  <link name="iiwa_link_4">
    <!-- cylinder r 0.065 m along the 0.21 m segment to joint iiwa_joint_5 -->
    <collision>
      <origin xyz="0 0.105 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.065" length="0.21"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0.21 0" rpy="-1.57079632679 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="300" velocity="10"/>
  </joint>

  <!-- A5 -> A6 -->
  <link name="iiwa_link_5">
    <!-- cylinder r 0.06 m along the 0.199460497 m segment to joint iiwa_joint_6 -->
    <collision>
      <origin xyz="0 0.03035 0.095" rpy="0 0.309225444 1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.199460497"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0.06070 0.19" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="300" velocity="10"/>
  </joint>

  <!-- A6 -> A7 (wrist) -->
  <link name="iiwa_link_6">
    <!-- cylinder r 0.055 m along the 0.101220008 m segment to joint iiwa_joint_7 -->
    <collision>
      <origin xyz="0 0.0405 0.03035" rpy="0 0.927690397 1.570796327"/>
      <geometry><cylinder radius="0.055" length="0.101220008"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0.081 0.06070" rpy="-1.57079632679 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="300" velocity="10"/>
  </joint>

  <!-- A7 and the media flange -->
  <link name="iiwa_link_7">
    <!-- cylinder r 0.04 m along the 0.045 m segment to joint iiwa_joint_ee -->
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.045"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>

  <!-- end-effector frame (flange face) -->
  <link name="iiwa_link_ee"/>  <!-- chain tip: no geometry of its own -->

</robot>
