<?xml version="1.0"?>
<!--
  Kinova Jaco2 7-DOF spherical wrist, 3-finger hand (j2s7s300); fingers left out.

  Written for this project from the robot's published kinematic parameters (joint origins,
  axes and limits as in the manufacturer/community description of the robot, so forward
  kinematics is identical). It is ONLY the kinematic chain that CollisionIK solves over:
    root -> j2s7s300_end_effector, 7 movable joints:
      j2s7s300_joint_1, j2s7s300_joint_2, j2s7s300_joint_3, j2s7s300_joint_4,
      j2s7s300_joint_5, j2s7s300_joint_6, j2s7s300_joint_7.
  No visual meshes and no inertial data. Collision geometry: one cylinder per link along the
  segment from the link's frame origin to the next joint's origin (origin at the midpoint,
  local z along the segment), radius sized to the real link; links whose segment is shorter
  than 1 cm, and the tip frame, have none.
-->
<robot name="j2s7s300">

  <!-- robot root frame -->
  <link name="root"/>  <!-- next joint at this origin: no segment, no collision -->

  <joint name="j2s7s300_joint_base" type="fixed">
    <parent link="root"/>
    <child link="j2s7s300_link_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- base, up to actuator 1 -->
  <link name="j2s7s300_link_base">
    <!-- cylinder r 0.05 m along the 0.15675 m segment to joint j2s7s300_joint_1 -->
    <collision>
      <origin xyz="0 0 0.078375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15675"/></geometry>
    </collision>
  </link>

  <!-- continuous in the published model; the +-2 pi limit it carries is kept -->
  <joint name="j2s7s300_joint_1" type="continuous">
    <parent link="j2s7s300_link_base"/>
    <child link="j2s7s300_link_1"/>
    <origin xyz="0 0 0.15675" rpy="0 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="2000" velocity="1"/>
  </joint>

  <!-- shoulder, actuator 1 -> 2 -->
  <link name="j2s7s300_link_1">
    <!-- cylinder r 0.05 m along the 0.118760778 m segment to joint j2s7s300_joint_2 -->
    <collision>
      <origin xyz="0 0.0008 -0.059375" rpy="0 3.128119785 1.570796327"/>
      <geometry><cylinder radius="0.05" length="0.118760778"/></geometry>
    </collision>
  </link>

  <joint name="j2s7s300_joint_2" type="revolute">
    <parent link="j2s7s300_link_1"/>
    <child link="j2s7s300_link_2"/>
    <origin xyz="0 0.0016 -0.11875" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.820304748437" upper="5.46288055874" effort="2000" velocity="1"/>
  </joint>

  <!-- upper arm (first half) 2 -> 3 -->
  <link name="j2s7s300_link_2">
    <!-- cylinder r 0.045 m along the 0.205 m segment to joint j2s7s300_joint_3 -->
    <collision>
      <origin xyz="0 -0.1025 0" rpy="0 1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
  </link>

  <!-- continuous in the published model; the +-2 pi limit it carries is kept -->
  <joint name="j2s7s300_joint_3" type="continuous">
    <parent link="j2s7s300_link_2"/>
    <child link="j2s7s300_link_3"/>
    <origin xyz="0 -0.205 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="2000" velocity="1"/>
  </joint>

  <!-- upper arm (second half) 3 -> 4 -->
  <link name="j2s7s300_link_3">
    <!-- cylinder r 0.045 m along the 0.205 m segment to joint j2s7s300_joint_4 -->
    <collision>
      <origin xyz="0 0 -0.1025" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
  </link>

  <joint name="j2s7s300_joint_4" type="revolute">
    <parent link="j2s7s300_link_3"/>
    <child link="j2s7s300_link_4"/>
    <origin xyz="0 0 -0.205" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.523598775598" upper="5.75958653158" effort="2000" velocity="1"/>
  </joint>

  <!-- forearm 4 -> 5 -->
  <link name="j2s7s300_link_4">
    <!-- cylinder r 0.04 m along the 0.207613222 m segment to joint j2s7s300_joint_5 -->
    <collision>
      <origin xyz="0 0.10365 -0.0057" rpy="0 1.625733755 1.570796327"/>
      <geometry><cylinder radius="0.04" length="0.207613222"/></geometry>
    </collision>
  </link>

  <!-- continuous in the published model; the +-2 pi limit it carries is kept -->
  <joint name="j2s7s300_joint_5" type="continuous">
    <parent link="j2s7s300_link_4"/>
    <child link="j2s7s300_link_5"/>
    <origin xyz="0 0.2073 -0.0114" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="2000" velocity="1"/>
  </joint>

  <!-- wrist 5 -> 6 -->
  <link name="j2s7s300_link_5">
    <!-- cylinder r 0.035 m along the 0.10375 m segment to joint j2s7s300_joint_6 -->
    <collision>
      <origin xyz="0 0 -0.051875" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.035" length="0.10375"/></geometry>
    </collision>
  </link>

  <joint name="j2s7s300_joint_6" type="revolute">
    <parent link="j2s7s300_link_5"/>
    <child link="j2s7s300_link_6"/>
    <origin xyz="0 0 -0.10375" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="1.1344640138" upper="5.14872129338" effort="2000" velocity="1"/>
  </joint>

  <!-- wrist 6 -> 7 -->
  <link name="j2s7s300_link_6">
    <!-- cylinder r 0.035 m along the 0.10375 m segment to joint j2s7s300_joint_7 -->
    <collision>
      <origin xyz="0 0.051875 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.035" length="0.10375"/></geometry>
    </collision>
  </link>

  <!-- continuous in the published model; the +-2 pi limit it carries is kept -->
  <joint name="j2s7s300_joint_7" type="continuous">
    <parent link="j2s7s300_link_6"/>
    <child link="j2s7s300_link_7"/>
    <origin xyz="0 0.10375 0" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="2000" velocity="1"/>
  </joint>

  <!-- last actuator and the 3-finger hand, up to the end-effector frame -->
  <link name="j2s7s300_link_7">
    <!-- cylinder r 0.045 m along the 0.16 m segment to joint j2s7s300_joint_end_effector -->
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.045" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="j2s7s300_joint_end_effector" type="fixed">
    <parent link="j2s7s300_link_7"/>
    <child link="j2s7s300_end_effector"/>
    <origin xyz="0 0 -0.1600" rpy="3.14159265359 0 0"/>
  </joint>

  <!-- end-effector frame (between the fingertips) -->
  <link name="j2s7s300_end_effector"/>  <!-- chain tip: no geometry of its own -->

</robot>
