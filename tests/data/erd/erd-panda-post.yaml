# example-robot-data's Franka Panda (pip install 'nopath[robots]') with its primitive collision
# model (panda_collision.urdf: spheres and cylinders), its SRDF's disabled pairs, the fingers
# locked (panda_finger_joint1 at 0.02 m; panda_finger_joint2 mimics it and is fixed with it):
# 7 coordinates. Every file is found by package:// resolution against the installed package.
# A feasible query: the hand swings from one side of a post to the other.
name: erd-panda-post
robot:
  urdf: package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf
  srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
locked:
  panda_finger_joint1: 0.02
scene:
  obstacles:
    - {name: table, type: box, center: [0.3, 0.0, -0.03], size: [1.6, 1.2, 0.05]}
    - {name: post, type: cylinder, center: [0.55, 0.0, 0.25], radius: 0.05, height: 0.5}
allowed_collisions:
  - [panda_link0, table]
  - [panda_link1, table]   # its lowest collision sphere (about the base axis) sits in the table
start: [0.8, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
goal: [-0.8, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
resolution: 0.1
