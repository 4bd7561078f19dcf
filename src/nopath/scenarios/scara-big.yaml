# The paper's Table I row "SCARA(big)" (reference/paper_scenes/scenarios.json):
# robot robots/SCARA_like_1.urdf, scene scenes/scene9updated.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.1471 m (sphere_front), goal 0.0164 m (box_lid_far)
name: scara-big
description: >
  The arm, box and goal of scara-small with a bigger sphere in front of the box (radius 0.25 m
  instead of 0.15 m, centre moved to [-0.7, 0.2, 0.77]). The paper reports this goal infeasible
  (Table I, "SCARA(big)") and, by its account, the bigger sphere shrinks the free region around
  the goal and so the boundary to trace.
robot:
  urdf: scara_arm.urdf
  geometry: collision
  base_xyz: [0, 0, 0]
# The paper's collision model: robot against obstacles only, no self-collision.
self_collision: false
scene:
  obstacles:
    # An open box: side walls at x = -0.5 m (near the robot) and -0.9 m (far), back wall at
    # y = -0.5 m, two lid plates with a slot between them, open towards +y and downwards;
    # the sphere stands in front of the open side.
    - {name: box_wall_near, type: box, center: [-0.5, -0.3, 0.7], size: [0.05, 0.4, 0.4], rpy: [0, 0, 0]}
    - {name: box_wall_far, type: box, center: [-0.9, -0.3, 0.7], size: [0.05, 0.4, 0.4], rpy: [0, 0, 0]}
    - {name: box_lid_far, type: box, center: [-0.85, -0.3, 0.9], size: [0.125, 0.4, 0.05], rpy: [0, 0, 0]}
    - {name: box_lid_near, type: box, center: [-0.55, -0.3, 0.9], size: [0.125, 0.4, 0.05], rpy: [0, 0, 0]}
    - {name: box_back, type: box, center: [-0.7, -0.5, 0.7], size: [0.4, 0.05, 0.4], rpy: [0, 0, 0]}
    - {name: sphere_front, type: sphere, center: [-0.7, 0.2, 0.77], radius: 0.25}
start: [0, 0, 0, 0]
goal: [1.7, -0.85, 0, -0.06]
resolution: 0.1
rays: 100
