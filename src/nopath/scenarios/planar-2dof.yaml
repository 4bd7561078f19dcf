name: planar-2dof
description: >
  A two-link planar arm (1.0 m and 0.8 m capsules) whose goal pose threads the forearm between
  two disks. The elbow can only move on a circle about the shoulder, so the forearm cannot be
  withdrawn from the gap: the goal is enclosed by the two disks' C-space obstacles (in the
  spirit of Fig. 1 of the paper). Removing either disk frees it; the box plays no part.
robot:
  urdf: planar_2dof.urdf
  geometry: collision
scene:
  obstacles:
    # Obstacles are spheres centred in the arm's plane: in that plane they are disks.
    - {name: disk_upper, type: sphere, center: [1.4, 0.6, 0.0], radius: 0.45}
    - {name: disk_lower, type: sphere, center: [1.4, -0.6, 0.0], radius: 0.45}
    - {name: crate, type: box, center: [-1.1, 0.9, 0.0], size: [0.5, 0.4, 0.3], rpy: [0, 0, 0.3]}
start: [1.8, -0.5]
goal: [0.0, 0.0]
resolution: 0.05
rays: 20
