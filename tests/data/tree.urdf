<?xml version="1.0"?>
<!-- A branching kinematic tree exercising every supported joint type, origin rpy, oblique axes,
     joints listed out of tree order, and several collision elements per link. -->
<robot name="tree">
  <link name="torso">
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.15" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="lift">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="left_upper">
    <collision>
      <origin xyz="0 0 0.15" rpy="0.1 0.2 0.3"/>
      <geometry><box size="0.06 0.08 0.3"/></geometry>
    </collision>
    <collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="left_fore">
    <collision>
      <origin xyz="0 0 0.1"/>
      <geometry><capsule radius="0.03" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="left_hand">
    <collision><geometry><box size="0.05 0.1 0.02"/></geometry></collision>
  </link>
  <link name="right_upper">
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="right_slider">
    <collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
  </link>
  <link name="sensor_mount"/>
  <!-- Joints deliberately not in tree order. -->
  <joint name="left_elbow" type="continuous">
    <parent link="left_upper"/><child link="left_fore"/>
    <origin xyz="0 0 0.3" rpy="0 0.4 0"/>
    <axis xyz="0.6 0 0.8"/>
  </joint>
  <joint name="lift_joint" type="prismatic">
    <parent link="torso"/><child link="lift"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <joint name="left_shoulder" type="revolute">
    <parent link="lift"/><child link="left_upper"/>
    <origin xyz="0 0.12 0.1" rpy="-0.5 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="left_wrist_fixed" type="fixed">
    <parent link="left_fore"/><child link="left_hand"/>
    <origin xyz="0 0 0.2" rpy="0.3 0 0"/>
  </joint>
  <joint name="right_shoulder" type="revolute">
    <parent link="lift"/><child link="right_upper"/>
    <origin xyz="0 -0.12 0.1" rpy="0.5 0 -0.2"/>
    <axis xyz="0 0.8 0.6"/>
    <limit lower="-1.0" upper="2.0" effort="1" velocity="1"/>
  </joint>
  <joint name="right_slide" type="prismatic">
    <parent link="right_upper"/><child link="right_slider"/>
    <origin xyz="0.2 0 0" rpy="0 0 0.7"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.15" effort="1" velocity="1"/>
  </joint>
  <joint name="sensor_fixed" type="fixed">
    <parent link="torso"/><child link="sensor_mount"/>
    <origin xyz="0.1 0 0.3" rpy="0 0 1.0"/>
  </joint>
</robot>
