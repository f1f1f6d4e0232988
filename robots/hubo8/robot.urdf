<?xml version="1.0"?>
<!--
  DRC-Hubo: waist + right arm, 8-DOF.

  Written for this project from the robot's published kinematic parameters (joint origins,
  axes and limits as in the manufacturer/community description of the robot, so forward
  kinematics is identical). It is ONLY the kinematic chain that CollisionIK solves over:
    Body_WST -> Body_RHAND, 8 movable joints:
      WAIST, RIGHT_SHOULDER_PITCH, RIGHT_SHOULDER_ROLL, RIGHT_SHOULDER_YAW,
      RIGHT_ELBOW, RIGHT_WRIST_YAW, RIGHT_WRIST_PITCH, RIGHT_WRIST_YAW_2.
  No visual meshes and no inertial data. Collision geometry: one cylinder per link along the
  segment from the link's frame origin to the next joint's origin (origin at the midpoint,
  local z along the segment), radius sized to the real link; links whose segment is shorter
  than 1 cm, and the tip frame, have none.

  Base link: Body_WST (the pelvis), the info file's fixed frame. In the reference model the
  pelvis hangs from the torso (Body_TORSO -WAIST-> Body_WST) and the torso is rooted at
  base_footprint by a duplicate waist joint WAIST2, so no single chain from a fixed base runs
  through a joint named WAIST. Here the tree is re-rooted at the pelvis: WAIST (Body_WST ->
  Body_TORSO, origin identity, axis +z, WAIST's limits) turns the torso on the pelvis.
  All origins are identities at the waist, so Body_WST here coincides with base_footprint
  in the reference: FK of every link relative to Body_WST equals the reference FK relative to
  base_footprint with WAIST2 = q_WAIST (reference WAIST = 0), and equals the reference FK
  relative to its Body_WST with reference WAIST = -q_WAIST. The extra wrist joint RWFT is
  removed (see RIGHT_WRIST_YAW_2); legs, neck, left arm and fingers are left out.
-->
<robot name="hubo8">

  <!-- pelvis (fixed base); the waist joint turns the upper body on it -->
  <link name="Body_WST"/>  <!-- next joint at this origin: no segment, no collision -->

  <!-- Waist: turns the torso about the pelvis z axis. The reference model hangs the pelvis
       (Body_WST) from the torso through WAIST and roots the torso at base_footprint through a
       second joint WAIST2 with the same origin, axis and limits. Here the pelvis is the fixed
       base and this joint carries WAIST2's role: torso = Rz(q) relative to the pelvis. -->
  <joint name="WAIST" type="revolute">
    <parent link="Body_WST"/>
    <child link="Body_TORSO"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="100000" velocity="2.0"/>
  </joint>

  <!-- torso, from the waist axis to the right shoulder -->
  <link name="Body_TORSO">
    <!-- cylinder r 0.08 m along the 0.51623638 m segment to joint RIGHT_SHOULDER_PITCH -->
    <collision>
      <origin xyz="0 -0.121 0.228" rpy="0 0.487906281 -1.570796327"/>
      <geometry><cylinder radius="0.08" length="0.51623638"/></geometry>
    </collision>
  </link>

  <joint name="RIGHT_SHOULDER_PITCH" type="revolute">
    <parent link="Body_TORSO"/>
    <child link="Body_RSP"/>
    <origin xyz="0 -0.242 0.456" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-4.537856055185257" upper="1.3962634015954636" effort="100000" velocity="4.254240051736178"/>
  </joint>

  <!-- right shoulder pitch (shoulder joints are coincident) -->
  <link name="Body_RSP"/>  <!-- next joint at this origin: no segment, no collision -->

  <joint name="RIGHT_SHOULDER_ROLL" type="revolute">
    <parent link="Body_RSP"/>
    <child link="Body_RSR"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.6651914291880923" upper="0.52" effort="100000" velocity="4.254240051736178"/>
  </joint>

  <!-- right shoulder roll -->
  <link name="Body_RSR"/>  <!-- next joint at this origin: no segment, no collision -->

  <joint name="RIGHT_SHOULDER_YAW" type="revolute">
    <parent link="Body_RSR"/>
    <child link="Body_RSY"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2" upper="2.2" effort="100000" velocity="7.644542123735163"/>
  </joint>

  <!-- right upper arm, shoulder -> elbow -->
  <link name="Body_RSY">
    <!-- cylinder r 0.06 m along the 0.351745647 m segment to joint RIGHT_ELBOW -->
    <collision>
      <origin xyz="0.0175 0 -0.175" rpy="0 3.041924001 0"/>
      <geometry><cylinder radius="0.06" length="0.351745647"/></geometry>
    </collision>
  </link>

  <joint name="RIGHT_ELBOW" type="revolute">
    <parent link="Body_RSY"/>
    <child link="Body_REB"/>
    <origin xyz="0.035 0 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.96705972839036" upper="-0.5" effort="100000" velocity="7.644542123735163"/>
  </joint>

  <!-- right forearm, elbow -> wrist -->
  <link name="Body_REB">
    <!-- cylinder r 0.05 m along the 0.341796723 m segment to joint RIGHT_WRIST_YAW -->
    <collision>
      <origin xyz="-0.0175 0 -0.17" rpy="0 3.039012801 3.141592654"/>
      <geometry><cylinder radius="0.05" length="0.341796723"/></geometry>
    </collision>
  </link>

  <joint name="RIGHT_WRIST_YAW" type="revolute">
    <parent link="Body_REB"/>
    <child link="Body_RWY"/>
    <origin xyz="-0.035 0 -0.34" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" effort="100000" velocity="8.901179185171081"/>
  </joint>

  <!-- right wrist yaw (wrist joints are coincident) -->
  <link name="Body_RWY"/>  <!-- next joint at this origin: no segment, no collision -->

  <joint name="RIGHT_WRIST_PITCH" type="revolute">
    <parent link="Body_RWY"/>
    <child link="Body_RWP"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="100000" velocity="14.66076571675237"/>
  </joint>

  <!-- right wrist pitch -->
  <link name="Body_RWP"/>  <!-- next joint at this origin: no segment, no collision -->

  <!-- The reference has one more joint here, RWFT (Body_RWP -> Body_RWFT, z -0.0326, axis z),
       followed by this joint at z +0.0326. The two offsets cancel and both axes are z, so RWFT
       is folded away (RWFT = 0; it is not among the info file's joints): this joint sits on the
       wrist pitch axis and the hand frame is 0.2 below it. (The info file's displacement list
       keeps only the +0.0326 and would put the hand 0.1674 below; we follow the URDF geometry.) -->
  <joint name="RIGHT_WRIST_YAW_2" type="revolute">
    <parent link="Body_RWP"/>
    <child link="Body_RF1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="100000" velocity="14.66076571675237"/>
  </joint>

  <!-- right hand, wrist -> hand frame -->
  <link name="Body_RF1">
    <!-- cylinder r 0.05 m along the 0.2 m segment to joint RIGHT_HAND -->
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="RIGHT_HAND" type="fixed">
    <parent link="Body_RF1"/>
    <child link="Body_RHAND"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>

  <!-- end-effector frame (palm centre) -->
  <link name="Body_RHAND"/>  <!-- chain tip: no geometry of its own -->

</robot>
