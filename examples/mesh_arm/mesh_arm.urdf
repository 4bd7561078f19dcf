<?xml version="1.0"?>
<!-- nopath's example mesh arm: a 3-joint arm whose links are meshes (written by
     tools/make_mesh_arm.py into meshes/), the turret a primitive. nopath reads each mesh
     with trimesh (the optional extra "mesh") and uses its convex hull, which contains the
     link. Two mesh URIs use package:// (the package "mesh_arm" is this directory: the
     scenario's robot.package_paths names its parent), one a path relative to this file, to
     show both. -->
<robot name="mesh_arm">
  <link name="pedestal">
    <!-- truncated cone, z from 0 to 0.45 m -->
    <collision>
      <geometry><mesh filename="package://mesh_arm/meshes/pedestal.stl"/></geometry>
    </collision>
  </link>
  <link name="turret">
    <collision>
      <origin xyz="0 0 0.03"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <!-- rounded rod along x, 0.5 m between the shoulder and elbow axes -->
    <collision>
      <geometry><mesh filename="package://mesh_arm/meshes/upper_arm.stl"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <!-- rounded rod along x, 0.3 m; an OBJ file named relative to this URDF -->
    <collision>
      <geometry><mesh filename="meshes/forearm.obj"/></geometry>
    </collision>
  </link>
  <link name="gripper">
    <!-- U-shaped: palm plate and two fingers, 0.12 m wide (its hull is the solid block) -->
    <collision>
      <geometry><mesh filename="package://mesh_arm/meshes/gripper.stl" scale="1 1 1"/></geometry>
    </collision>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="pedestal"/><child link="turret"/>
    <origin xyz="0 0 0.45"/><axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper_arm"/>
    <origin xyz="0 0 0.06"/><axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="0.6"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.2"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="forearm"/><child link="gripper"/>
    <origin xyz="0.3 0 0"/>
  </joint>
</robot>
