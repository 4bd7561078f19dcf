<?xml version="1.0"?>
<!-- Test robot (continuous joint): a planar two-link arm whose shoulder turns without limits.
     Upper arm 1.0 m, forearm 0.8 m, capsules of radius 0.05 m in the z = 0 plane. -->
<robot name="continuous_arm">
  <link name="base"/>
  <link name="upper_arm">
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="1.0"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <collision>
      <origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="0.8"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper_arm"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="1.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="1" velocity="1"/>
  </joint>
</robot>
