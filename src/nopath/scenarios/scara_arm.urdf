<?xml version="1.0"?>
<!-- scara_arm: nopath's rebuild of the paper's SCARA_like_1.urdf
     (reference/paper_scenes), written by tools/make_paper_scenarios.py.
     A SCARA-like arm: three yaw joints (shoulder, elbow, wrist) and a prismatic quill
     along z that carries a flat gripper plate on a fixed joint.
     Geometry: each link has one <collision> element, the paper's first <visual> of the same
     link (the paper's code read only that element; its <collision> elements and second
     visuals were ignored). Sizes, origins, axes and limits are the paper's numbers.
     Zero-size shapes of the paper's file are kept: a zero-size box or sphere is a point
     solid, which can touch an obstacle like any other solid, so keeping it keeps the
     C-space exactly the paper's.
     Load it with geometry: collision. -->
<robot name="scara_arm">
  <link name="base">
    <!-- column cylinder (z from 0.55 m to 1.65 m) -->
    <collision>
      <origin xyz="0 0 1.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="1.1"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <!-- 0.5 m box along y -->
    <collision>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.5 0.1"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <!-- 0.5 m box along y -->
    <collision>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.5 0.1"/></geometry>
    </collision>
  </link>
  <link name="wrist">
    <!-- zero-size box: a point solid 0.25 m off the wrist axis (it turns with the wrist) -->
    <collision>
      <origin xyz="0 0.25 0" rpy="0 0 0"/>
      <geometry><box size="0 0 0"/></geometry>
    </collision>
  </link>
  <link name="quill">
    <!-- 0.4 m vertical shaft on the prismatic joint -->
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.4"/></geometry>
    </collision>
  </link>
  <link name="gripper">
    <!-- 0.3 m x 0.3 m plate, 0.45 m below the quill frame -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.3 0.05"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 1.05" rpy="0 0 0.7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8326" upper="1.8326" effort="5" velocity="1"/>
  </joint>
  <joint name="elbow_yaw" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0.4 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7489" upper="2.7489" effort="5" velocity="1"/>
  </joint>
  <joint name="wrist_yaw" type="revolute">
    <parent link="forearm"/>
    <child link="wrist"/>
    <origin xyz="0 0.45 -0.45" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
  </joint>
  <joint name="quill_slide" type="prismatic">
    <parent link="wrist"/>
    <child link="quill"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.06" upper="0.1" effort="5" velocity="1"/>
  </joint>
  <joint name="gripper_mount" type="fixed">
    <parent link="quill"/>
    <child link="gripper"/>
    <origin xyz="0 0 -0.45" rpy="0 0 0"/>
  </joint>
</robot>
