# The paper's Table I row "SCARA(small)" (reference/paper_scenes/scenarios.json):
# robot robots/SCARA_like_1.urdf, scene scenes/scene9.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.3277 m (box_wall_near), goal 0.0164 m (box_lid_far)
name: scara-small
description: >
  A SCARA-like arm on a column (shoulder, elbow and wrist yaw, then a prismatic quill carrying a
  0.3 m square gripper plate) must put its quill through the slot between the two lid plates of
  an open box (side walls at x = -0.5 and -0.9 m, back wall at y = -0.5 m, open towards +y) with
  the quill at its lowest. A sphere of radius 0.15 m stands in front of the box's open side. The
  paper reports this goal infeasible (Table I, "SCARA(small)"), the sphere in front of the box
  making it so.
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
    - {name: sphere_front, type: sphere, center: [-0.7, 0.1, 0.7], radius: 0.15}
start: [0, 0, 0, 0]
goal: [1.7, -0.85, 0, -0.06]
resolution: 0.1
rays: 100
