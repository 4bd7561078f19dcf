# The paper's Table I row "Shoulder-Joint" (reference/paper_scenes/scenarios.json):
# robot robots/ShoulderJointdummy.urdf, scene scenes/scene5updated.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.0500 m (frame_bottom), goal 0.0133 m (frame_left)
name: shoulder-joint
description: >
  A two-link arm with a 3-DOF spherical shoulder at the origin (yaw, pitch, roll) carrying a 0.7
  m upper arm, and an elbow pitch joint carrying a 0.5 m forearm, starts upright. The goal bends
  the elbow by 1.52 rad so that the forearm points into the window of the rectangular frame at x
  = 0.3 m (the scene of 4dof-link2). The paper reports this goal infeasible (Table I,
  "Shoulder-Joint"). The choice of scene for this row was reconstructed from the paper's code
  history (medium confidence).
robot:
  urdf: shoulder_joint_arm.urdf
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
goal: [0.3, 0, 0.1, 1.52]
resolution: 0.1
rays: 100
