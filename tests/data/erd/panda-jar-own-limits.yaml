# The built-in panda-jar (nopath/scenarios/panda-jar.yaml, where the argument is) with the
# Panda's own joint limits (those of panda_collision.urdf) instead of the scenario's work
# window. The geometric argument does not use the limits, so the answer is the same; the goal's
# pocket is much larger (joint 7 turns the ball about its own centre, and the arm's self-motion
# is free), so the trace is: benchmarks/dimension_scaling.py, row panda-jar-own-limits.
name: panda-jar-own-limits
description: >
  The built-in panda-jar with the Panda's own joint limits instead of its work window: the
  same answer by the same argument, at a much larger trace.
robot:
  urdf: package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf
  srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
locked:
  panda_finger_joint1: 0.02
attached:
  - {name: ball, link: panda_hand, type: sphere, center: [0.0, 0.0, 0.2], radius: 0.16}
scene:
  obstacles:
    - {name: table, type: box, center: [0.3, 0.0, -0.025], size: [1.6, 1.2, 0.05]}
    - {name: jar_front, type: box, center: [0.29, 0.0, 0.22], size: [0.02, 0.44, 0.44]}
    - {name: jar_back, type: box, center: [0.71, 0.0, 0.22], size: [0.02, 0.44, 0.44]}
    - {name: jar_left, type: box, center: [0.5, 0.21, 0.22], size: [0.44, 0.02, 0.44]}
    - {name: jar_right, type: box, center: [0.5, -0.21, 0.22], size: [0.44, 0.02, 0.44]}
    # the lid, z in [0.42, 0.44]: four boards round the hole
    - {name: lid_front, type: box, center: [0.325, 0.0, 0.43], size: [0.07, 0.44, 0.02]}
    - {name: lid_back, type: box, center: [0.675, 0.0, 0.43], size: [0.07, 0.44, 0.02]}
    - {name: lid_left, type: box, center: [0.5, 0.175, 0.43], size: [0.28, 0.07, 0.02]}
    - {name: lid_right, type: box, center: [0.5, -0.175, 0.43], size: [0.28, 0.07, 0.02]}
allowed_collisions:
  - [panda_link0, table]
  - [panda_link1, table]   # its lowest collision sphere (about the base axis) sits in the table
# start and goal: solved for with the arm's kinematics (hand pointing down at the goal; the
# hand's y axis along the hole's diagonal, where the hand has the most room)
start: [0.2166, 0.2261, 0.5842, -1.7696, -0.1338, 1.956, -1.5166]
goal: [-0.1074, -0.1438, 0.1038, -2.224, 0.017, 2.0809, -1.5838]
resolution: 0.1
