# The paper's Table I row "4DOF(link 3)" (reference/paper_scenes/scenarios.json):
# robot robots/4DOFBoxRoboticArm.urdf, scene scenes/scene5updated2.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.4500 m (frame_left), goal 0.0369 m (frame_top)
name: 4dof-link3
description: >
  The arm and goal of 4dof-link2 with the frame moved 0.4 m further out (centred at x = 0.7 m;
  the paper's "robot base moved"), so that at the goal the forearm, not the upper arm, lies
  inside the frame's window. The paper reports this goal infeasible (Table I, "4DOF(link 3)"),
  the frame being the culprit.
robot:
  urdf: box_arm_4dof.urdf
  geometry: collision
  base_xyz: [0, 0, 0]
# The paper's collision model: robot against obstacles only, no self-collision.
self_collision: false
scene:
  obstacles:
    # A rectangular frame (window 0.3 m x 0.3 m, 0.4 m deep along x); left = +y, right = -y.
    - {name: frame_left, type: box, center: [0.7, 0.2, 0.7], size: [0.4, 0.1, 0.5], rpy: [0, 0, 0]}
    - {name: frame_right, type: box, center: [0.7, -0.2, 0.7], size: [0.4, 0.1, 0.5], rpy: [0, 0, 0]}
    - {name: frame_bottom, type: box, center: [0.7, 0, 0.5], size: [0.4, 0.4, 0.1], rpy: [0, 0, 0]}
    - {name: frame_top, type: box, center: [0.7, 0, 0.9], size: [0.4, 0.4, 0.1], rpy: [0, 0, 0]}
start: [0, 0, 0, 0]
goal: [0, 1.57, -0.3, 0]
resolution: 0.1
rays: 100
