# The example mesh arm (mesh_arm.urdf, meshes written by tools/make_mesh_arm.py) with its
# gripper in a lidded bin: the forearm passes through the lid's slot, the gripper is wider
# than the slot. Needs the optional extra "mesh" (pip install 'nopath[mesh]').
name: mesh-arm-bin
description: >
  Three-joint arm with mesh links (convex hulls) on a table. The goal holds the gripper inside
  a bin whose lid has a slot: the forearm fits through the slot, the 0.12 m gripper does not,
  so the goal cannot be reached; the lid's plates separate it.
robot:
  urdf: mesh_arm.urdf
  package_paths: [..]        # the directory that holds the package "mesh_arm" (this one)
scene:
  obstacles:
    - {name: table, type: box, center: [0.3, 0.0, -0.025], size: [1.4, 1.0, 0.05]}
    - {name: bin_wall_near, type: box, center: [0.335, 0.0, 0.15], size: [0.03, 0.30, 0.30]}
    - {name: bin_wall_far, type: box, center: [0.665, 0.0, 0.15], size: [0.03, 0.30, 0.30]}
    - {name: bin_wall_left, type: box, center: [0.5, 0.135, 0.15], size: [0.30, 0.03, 0.30]}
    - {name: bin_wall_right, type: box, center: [0.5, -0.135, 0.15], size: [0.30, 0.03, 0.30]}
    - {name: lid_left, type: box, center: [0.5, 0.0975, 0.315], size: [0.36, 0.105, 0.03]}
    - {name: lid_right, type: box, center: [0.5, -0.0975, 0.315], size: [0.36, 0.105, 0.03]}
allowed_collisions:
  - [pedestal, table]
start: {yaw: 0.8, shoulder: -0.6, elbow: 0.6}
goal: {yaw: 0.0, shoulder: 0.0, elbow: 1.5708}
resolution: 0.05
