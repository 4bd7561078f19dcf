# The paper's Table I row "4DOF(link 2)" (reference/paper_scenes/scenarios.json):
# robot robots/4DOFBoxRoboticArm.urdf, scene scenes/scene5updated.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.0500 m (frame_bottom), goal 0.0500 m (frame_bottom)
name: 4dof-link2
description: >
  A 4-DOF arm (base yaw, then shoulder, elbow and wrist pitch; box links 0.5, 0.5, 0.3 and 0.3 m
  long) starts upright and must reach a pose whose upper arm lies horizontally at z = 0.65 m
  inside the window of a rectangular frame centred at x = 0.3 m (four boxes around a 0.3 m x 0.3
  m window, 0.4 m deep). The paper reports this goal infeasible (Table I, "4DOF(link 2)"), the
  frame being the culprit.
robot:
  urdf: box_arm_4dof.urdf
  geometry: collision
  base_xyz: [0, 0, 0]
# The paper's collision model: robot against obstacles only, no self-collision.
self_collision: false
scene:
  obstacles:
    # A rectangular frame (window 0.3 m x 0.3 m, 0.4 m deep along x); left = +y, right = -y.
    - {name: frame_left, type: box, center: [0.3, 0.2, 0.7], size: [0.4, 0.1, 0.5], rpy: [0, 0, 0]}
    - {name: frame_right, type: box, center: [0.3, -0.2, 0.7], size: [0.4, 0.1, 0.5], rpy: [0, 0, 0]}
    - {name: frame_bottom, type: box, center: [0.3, 0, 0.5], size: [0.4, 0.4, 0.1], rpy: [0, 0, 0]}
    - {name: frame_top, type: box, center: [0.3, 0, 0.9], size: [0.4, 0.4, 0.1], rpy: [0, 0, 0]}
start: [0, 0, 0, 0]
goal: [0, 1.57, -0.3, 0]
resolution: 0.1
rays: 100
