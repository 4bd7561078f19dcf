<?xml version="1.0"?>
<!-- packbot_arm_tight_limits: nopath's rebuild of the paper's PackBot.urdf
     (reference/paper_scenes), written by tools/make_paper_scenarios.py.
     The PackBot-inspired arm of packbot_arm.urdf with the tighter joint limits of the
     paper's PackBot.urdf (its first visuals, hence its geometry, equal PackBotdummy.urdf's).
     Geometry: each link has one <collision> element, the paper's first <visual> of the same
     link (the paper's code read only that element; its <collision> elements and second
     visuals were ignored). Sizes, origins, axes and limits are the paper's numbers.
     Zero-size shapes of the paper's file are kept: a zero-size box or sphere is a point
     solid, which can touch an obstacle like any other solid, so keeping it keeps the
     C-space exactly the paper's.
     Load it with geometry: collision. -->
<robot name="packbot_arm_tight_limits">
  <link name="base">
    <!-- fixed chassis cylinder -->
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.6"/></geometry>
    </collision>
  </link>
  <link name="turret">
    <!-- zero-size box: a point solid on the turret axis, 0.6 m above the base -->
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><box size="0 0 0"/></geometry>
    </collision>
  </link>
  <link name="lower_arm">
    <!-- 1.0 m -->
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 1"/></geometry>
    </collision>
  </link>
  <link name="middle_arm">
    <!-- 1.25 m -->
    <collision>
      <origin xyz="0 0 0.6" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 1.25"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <!-- 1.25 m -->
    <collision>
      <origin xyz="0 0 0.625" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 1.25"/></geometry>
    </collision>
  </link>
  <link name="head">
    <!-- 0.3 m cube -->
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.3 0.3 0.3"/></geometry>
    </collision>
  </link>
  <joint name="turret_yaw" type="revolute">
    <parent link="base"/>
    <child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" effort="5" velocity="1"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="turret"/>
    <child link="lower_arm"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.27" upper="1.27" effort="5" velocity="1"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="lower_arm"/>
    <child link="middle_arm"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.57" upper="2.57" effort="5" velocity="1"/>
  </joint>
  <joint name="upper_elbow_pitch" type="revolute">
    <parent link="middle_arm"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 1.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.57" upper="2.57" effort="5" velocity="1"/>
  </joint>
  <joint name="head_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="head"/>
    <origin xyz="0 0 1.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.1" effort="1.57" velocity="1"/>
  </joint>
</robot>
