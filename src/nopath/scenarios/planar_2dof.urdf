<?xml version="1.0"?>
<!-- A two-link planar arm for nopath's built-in scenario "planar-2dof".
     Both joints rotate about the world z axis; the links are capsules lying in the z = 0 plane.
     Link 1 is 1.0 m long, link 2 is 0.8 m long, both 0.05 m in radius. -->
<robot name="planar_2dof">
  <link name="base"/>
  <link name="upper_arm">
    <collision>
      <!-- capsule axis is local z; pitch pi/2 turns it onto the link's x axis -->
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
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="1"/>
  </joint>
</robot>
