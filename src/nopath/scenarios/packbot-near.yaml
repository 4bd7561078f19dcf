# The paper's Table I row "Packbot (near)" (reference/paper_scenes/scenarios.json):
# robot robots/PackBotdummy.urdf, scene scenes/scene11.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.0326 m (table_top), goal 0.0950 m (table_top)
name: packbot-near
description: >
  A PackBot-510-inspired 5-DOF arm (turret yaw and four pitch joints; 1.0, 1.25 and 1.25 m box
  links and a 0.3 m cube head) stands under a table whose 3.0 m x 1.5 m top spans z = 1.6-1.8 m.
  It starts folded under the table top and must reach over the table's back edge to hold its
  head above the table top (upper elbow at 1.9 rad). The paper reports this goal infeasible
  (Table I, "Packbot (near)"): the arm cannot get out from under the table. Wide joint limits
  (the paper's PackBotdummy.urdf).
robot:
  urdf: packbot_arm.urdf
  geometry: collision
  base_xyz: [0, 0, 0]
# The paper's collision model: robot against obstacles only, no self-collision.
self_collision: false
scene:
  obstacles:
    # A table over the robot; front = +x (x = 2.0 m), back = -x, left = +y.
    - {name: table_top, type: box, center: [0.6, 0, 1.7], size: [3, 1.5, 0.2], rpy: [0, 0, 0]}
    - {name: table_leg_front_left, type: box, center: [2, 0.7, 0.85], size: [0.2, 0.2, 1.7], rpy: [0, 0, 0]}
    - {name: table_leg_back_left, type: box, center: [-0.8, 0.7, 0.85], size: [0.2, 0.2, 1.7], rpy: [0, 0, 0]}
    - {name: table_leg_front_right, type: box, center: [2, -0.7, 0.85], size: [0.2, 0.2, 1.7], rpy: [0, 0, 0]}
    - {name: table_leg_back_right, type: box, center: [-0.8, -0.7, 0.85], size: [0.2, 0.2, 1.7], rpy: [0, 0, 0]}
start: [0, 1.27, -2.52, 2.57, 0]
goal: [0, -1.1, 0.65, 1.9, 0]
resolution: 0.1
rays: 0
