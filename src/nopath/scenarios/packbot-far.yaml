# The paper's Table I row "Packbot (far)" (reference/paper_scenes/scenarios.json):
# robot robots/PackBotdummy.urdf, scene scenes/scene11updated.json, start and goal.
# Rebuilt by tools/make_paper_scenarios.py (run it to regenerate this file).
# clearance: start 0.2326 m (table_top), goal 0.0741 m (table_top)
name: packbot-far
description: >
  The table of packbot-near raised by 0.2 m (legs at y = +-0.65 m) and the goal adapted (with
  the 1.9 rad goal of packbot-near the arm would cut into the raised table top). A
  PackBot-510-inspired 5-DOF arm (turret yaw and four pitch joints; 1.0, 1.25 and 1.25 m box
  links and a 0.3 m cube head) stands under a table whose 3.0 m x 1.5 m top spans z = 1.8-2.0 m.
  It starts folded under the table top and must reach over the table's back edge to hold its
  head above the table top (upper elbow at 1.55 rad). The paper reports this goal infeasible
  (Table I, "Packbot (far)"): the arm cannot get out from under the table. Wide joint limits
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
    - {name: table_top, type: box, center: [0.6, 0, 1.9], size: [3, 1.5, 0.2], rpy: [0, 0, 0]}
    - {name: table_leg_front_left, type: box, center: [2, 0.65, 0.85], size: [0.2, 0.2, 1.9], rpy: [0, 0, 0]}
    - {name: table_leg_back_left, type: box, center: [-0.8, 0.65, 0.85], size: [0.2, 0.2, 1.9], rpy: [0, 0, 0]}
    - {name: table_leg_front_right, type: box, center: [2, -0.65, 0.85], size: [0.2, 0.2, 1.9], rpy: [0, 0, 0]}
    - {name: table_leg_back_right, type: box, center: [-0.8, -0.65, 0.85], size: [0.2, 0.2, 1.9], rpy: [0, 0, 0]}
start: [0, 1.27, -2.52, 2.57, 0]
goal: [0, -1.1, 0.65, 1.55, 0]
resolution: 0.1
rays: 0
