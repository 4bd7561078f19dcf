<?xml version="1.0"?>
<!-- Test robot (allowed contact): the planar two-link arm of planar-2dof on a 0.3 m base block
     whose bottom face (z = -0.4 m) stands on a table. The arm moves in the z = 0 plane. -->
<robot name="mounted_arm">
  <link name="base">
    <collision><origin xyz="0 0 -0.25"/><geometry><box size="0.3 0.3 0.3"/></geometry></collision>
  </link>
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
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="1.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
</robot>
