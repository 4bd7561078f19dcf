name: plan-planar-open
description: >
  The built-in planar-2dof scenario with disk_upper removed: the forearm can leave the gap
  above, so a collision-free path exists (the witness planner's feasible test case).
robot:
  urdf: ../../src/nopath/scenarios/planar_2dof.urdf
  geometry: collision
scene:
  obstacles:
    - {name: disk_lower, type: sphere, center: [1.4, -0.6, 0.0], radius: 0.45}
    - {name: crate, type: box, center: [-1.1, 0.9, 0.0], size: [0.5, 0.4, 0.3], rpy: [0, 0, 0.3]}
start: [1.8, -0.5]
goal: [0.0, 0.0]
resolution: 0.05
rays: 20
