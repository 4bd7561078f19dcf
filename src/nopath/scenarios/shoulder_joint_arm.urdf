<?xml version="1.0"?>
<!-- shoulder_joint_arm: nopath's rebuild of the paper's ShoulderJointdummy.urdf
     (reference/paper_scenes), written by tools/make_paper_scenarios.py.
     A two-link arm with a 3-DOF spherical shoulder at the origin (yaw about z, pitch
     about y, roll about x, all three joint frames coincide) and an elbow pitch joint.
     Geometry: each link has one <collision> element, the paper's first <visual> of the same
     link (the paper's code read only that element; its <collision> elements and second
     visuals were ignored). Sizes, origins, axes and limits are the paper's numbers.
     Zero-size shapes of the paper's file are kept: a zero-size box or sphere is a point
     solid, which can touch an obstacle like any other solid, so keeping it keeps the
     C-space exactly the paper's.
     Load it with geometry: collision. -->
<robot name="shoulder_joint_arm">
  <link name="base">
    <!-- zero-radius sphere: a point solid at the origin -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0"/></geometry>
    </collision>
  </link>
  <link name="shoulder_yaw_link">
    <!-- zero-size box: a point solid at the shoulder -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0 0 0"/></geometry>
    </collision>
  </link>
  <link name="shoulder_pitch_link">
    <!-- zero-size box: a point solid at the shoulder -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0 0 0"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <!-- 0.7 m -->
    <collision>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.7"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <!-- 0.5 m, starting 0.05 m past the elbow -->
    <collision>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.5"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="base"/>
    <child link="shoulder_yaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_yaw_link"/>
    <child link="shoulder_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="shoulder_roll" type="revolute">
    <parent link="shoulder_pitch_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785" upper="0.785" effort="5" velocity="1"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.7" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="5" velocity="1"/>
  </joint>
</robot>
