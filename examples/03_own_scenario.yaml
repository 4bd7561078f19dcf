# A scenario file of your own: the packaged planar arm, one disk and a wall.
#   nopath certify examples/03_own_scenario.yaml
name: my-cell
description: The planar arm must swing its forearm past a disk and a wall segment.
robot:
  urdf: ../src/nopath/scenarios/planar_2dof.urdf
  geometry: collision
scene:
  obstacles:
    - {name: pillar, type: sphere, center: [1.4, 0.6, 0.0], radius: 0.45}
    - {name: wall, type: box, center: [1.4, -0.6, 0.0], size: [0.9, 0.9, 0.3], rpy: [0, 0, 0]}
start: [1.8, -0.5]
goal: [0.0, 0.0]
resolution: 0.05
rays: 20
