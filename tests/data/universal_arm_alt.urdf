<?xml version="1.0"?>
<!-- universal_arm_alt: nopath's rebuild of the paper's Universal.urdf
     (reference/paper_scenes), written by tools/make_paper_facts.py.
     The Universal row's alternative robot: the arm of universal_arm.urdf with a fixed
     0.55 m elbow offset link inserted before the elbow (the paper's file names both that
     fixed joint and the elbow joint3) and cylinders instead of points at the shoulder
     and the elbow offset. With it the Universal goal collides, so it is not a built-in;
     tests/test_builtin_scenarios.py checks that collision.
     Geometry: each link has one <collision> element, the paper's first <visual> of the same
     link (the paper's code read only that element; its <collision> elements and second
     visuals were ignored). Sizes, origins, axes and limits are the paper's numbers.
     Zero-size shapes of the paper's file are kept: a zero-size box or sphere is a point
     solid, which can touch an obstacle like any other solid, so keeping it keeps the
     C-space exactly the paper's.
     Load it with geometry: collision. -->
<robot name="universal_arm_alt">
  <link name="base">
    <!-- fixed base cylinder -->
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <!-- cylinder across the shoulder (0.4 m, along y) -->
    <collision>
      <origin xyz="0 0.07 0.1" rpy="1.57 0 0"/>
      <geometry><cylinder radius="0.1" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <!-- 0.75 m, offset 0.15 m along y -->
    <collision>
      <origin xyz="0 0.15 0.3" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.75"/></geometry>
    </collision>
  </link>
  <link name="elbow_offset_link">
    <!-- cylinder across the elbow offset (0.4 m) -->
    <collision>
      <origin xyz="0 0.07 0.6" rpy="1.57 0 0"/>
      <geometry><cylinder radius="0.1" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <!-- 0.5 m -->
    <collision>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.5"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <!-- 0.45 m box along y -->
    <collision>
      <origin xyz="0 0.15 0.15" rpy="0 0 0"/>
      <geometry><box size="0.15 0.45 0.15"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <!-- 0.45 m -->
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.45"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="elbow_offset" type="fixed">
    <parent link="upper_arm"/>
    <child link="elbow_offset_link"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="elbow_offset_link"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.3 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
  </joint>
</robot>
