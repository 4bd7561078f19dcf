<?xml version="1.0"?>
<!-- box_arm_4dof: nopath's rebuild of the paper's 4DOFBoxRoboticArm.urdf
     (reference/paper_scenes), written by tools/make_paper_scenarios.py.
     A 4-DOF arm of square-section box links: base yaw, then shoulder, elbow and wrist
     pitch (all pitch axes are y).
     Geometry: each link has one <collision> element, the paper's first <visual> of the same
     link (the paper's code read only that element; its <collision> elements and second
     visuals were ignored). Sizes, origins, axes and limits are the paper's numbers.
     Zero-size shapes of the paper's file are kept: a zero-size box or sphere is a point
     solid, which can touch an obstacle like any other solid, so keeping it keeps the
     C-space exactly the paper's.
     Load it with geometry: collision. -->
<robot name="box_arm_4dof">
  <link name="base">
    <!-- fixed base cylinder -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <!-- column turning about z (0.5 m) -->
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.5"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <!-- 0.5 m -->
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.5"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <!-- 0.3 m -->
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.3"/></geometry>
    </collision>
  </link>
  <link name="wrist">
    <!-- 0.3 m -->
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.3"/></geometry>
    </collision>
  </link>
  <joint name="base_yaw" type="revolute">
    <parent link="base"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="1.57" effort="1.57" velocity="1"/>
  </joint>
</robot>
