<?xml version="1.0"?>
<!-- Test robot (self-collision): a planar two-link arm whose base carries a post at x = 2 m.
     The shoulder barely turns (+-0.2 rad), so the forearm (1.2 m from the elbow at x = 1 m)
     cannot swing past the post: going from elbow -2 to elbow +2 means driving the forearm
     through the post, which belongs to the robot itself (base link). -->
<robot name="post_arm">
  <link name="base">
    <collision><origin xyz="2.0 0 0"/><geometry><sphere radius="0.15"/></geometry></collision>
  </link>
  <link name="upper_arm">
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="1.0"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <collision>
      <origin xyz="0.6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="1.2"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="1.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
</robot>
