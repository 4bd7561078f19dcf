<?xml version="1.0"?>
<!-- ur5_arm: a UR5-class 6-DOF industrial arm, written by nopath from the published
     Denavit-Hartenberg parameters of the UR5 (Universal Robots):

       joint  d (m)       a (m)      alpha
       1      0.089159    0          pi/2
       2      0           -0.425     0
       3      0           -0.39225   0
       4      0.10915     0          pi/2
       5      0.09465     0          -pi/2
       6      0.0823      0          0

     Link k's frame is DH frame k-1 turned by q_k about its z axis (the joint axis), so joint
     k+1 sits at xyz = (a_k, 0, d_k), rpy = (alpha_k, 0, 0) in link k. The kinematics are
     exactly the DH chain (checked against a plain DH product in tests/test_ur5.py).

     Geometry: capsules and cylinders of the arm's size (housings about 0.12 m across, the
     upper arm tube 0.108 m, the forearm 0.09 m). The UR5 carries its upper arm and forearm
     beside each other along the shoulder axis (offsets 0.13585 m and 0.13585 - 0.1197 m; DH
     sums them into d4), so the solids are placed at those offsets along the joint axes: the
     elbow can fold without the forearm passing through the upper arm. The tool is an
     axisymmetric sanding disc (0.32 m across on a 0.25 m shaft) about the flange axis: no
     solid depends on wrist_3, so locking it at any value loses nothing.

     Limits: +-2 pi on every joint as on the real arm would make the configuration box 12.6
     rad wide per joint; the scenarios narrow them with joint_limits. -->
<robot name="ur5_arm">
  <link name="base_link">
    <!-- base housing on the mounting flange (z = 0) -->
    <collision>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <!-- column about the base axis -->
    <collision>
      <origin xyz="0 0 0.06"/>
      <geometry><cylinder radius="0.06" length="0.09"/></geometry>
    </collision>
    <!-- shoulder housing about the shoulder axis (local -y at z = d1), out to the upper arm -->
    <collision>
      <origin xyz="0 -0.07 0.089159" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <!-- upper arm tube along -x, 0.13585 m along the shoulder axis -->
    <collision>
      <origin xyz="-0.2125 0 0.13585" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.054" length="0.425"/></geometry>
    </collision>
    <!-- elbow housing about the elbow axis, from the upper arm's plane to the forearm's -->
    <collision>
      <origin xyz="-0.425 0 0.076"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <!-- forearm tube along -x, 0.13585 - 0.1197 = 0.01615 m along the elbow axis, ending
         short of the wrist 1 axis (the wrist 1 housing joins them) -->
    <collision>
      <origin xyz="-0.17 0 0.01615" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.045" length="0.34"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <!-- wrist 1 housing about its axis, from the forearm's plane to the wrist 2 axis -->
    <collision>
      <origin xyz="0 0 0.065"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <!-- wrist 2 housing about its axis, up to the wrist 3 axis -->
    <collision>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <!-- tool flange -->
    <collision>
      <origin xyz="0 0 0.0523"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <link name="tool">
    <!-- sanding disc on its shaft, both about the flange axis -->
    <collision>
      <origin xyz="0 0 0.125"/>
      <geometry><capsule radius="0.025" length="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.26"/>
      <geometry><cylinder radius="0.16" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.15"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0 0.0823"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="tool0"/><child link="tool"/>
    <origin xyz="0 0 0"/>
  </joint>
</robot>
