# The paper's Table I row "Universal" (reference/paper_scenes/scenarios.json):
# robot robots/Universaldummy.urdf, scene scenes/scene10.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.6071 m (gate_post_left), goal 0.0193 m (gate_post_left)
name: universal
description: >
  A UR5-inspired 5-DOF arm (shoulder pan, shoulder lift, elbow and two wrist pitch joints; box
  links) stands among obstacles on the floor: a gate of two 0.5 m posts bridged by a beam
  0.8-1.2 m in front of it, two more posts further out and a ball of radius 0.2 m. From upright,
  the goal reaches forward and down so that the wrist passes through the gate under its beam,
  0.17 m above the floor. The paper reports this goal infeasible (Table I, "Universal"). Robot:
  the paper's Universaldummy.urdf (with its alternative Universal.urdf this goal collides).
robot:
  urdf: universal_arm.urdf
  geometry: collision
  base_xyz: [0, 0, 0]
# The paper's collision model: robot against obstacles only, no self-collision.
self_collision: false
scene:
  obstacles:
    # Posts on the floor; the beam (yaw -1 rad) lies across the two gate posts, making a
    # gate; left = +y, right = -y. The ball rests on the floor.
    - {name: gate_post_left, type: box, center: [0.8, 0.2, 0.25], size: [0.2, 0.2, 0.5], rpy: [0, 0, 0]}
    - {name: gate_post_right, type: box, center: [1.2, -0.2, 0.25], size: [0.2, 0.2, 0.5], rpy: [0, 0, 0]}
    - {name: post_far_left, type: box, center: [1.5, 0.3, 0.25], size: [0.2, 0.2, 0.5], rpy: [0, 0, 0]}
    - {name: post_far_right, type: box, center: [1.9, -0.2, 0.25], size: [0.2, 0.2, 0.5], rpy: [0, 0, 0]}
    - {name: gate_beam, type: box, center: [1, 0, 0.6], size: [0.5, 0.2, 0.2], rpy: [0, 0, -1]}
    - {name: ball_left, type: sphere, center: [1.2, 0.5, 0.2], radius: 0.2}
start: [0, 0, 0, 0, 0]
goal: [-0.2, 1.05, 1.27, -0.75, 0]
resolution: 0.1
rays: 10
