# A ship in a bottle for example-robot-data's Franka Panda (pip install 'nopath[robots]'): its
# primitive collision model (panda_collision.urdf: spheres, cylinders and capsules), its SRDF's
# disabled pairs, the fingers locked (panda_finger_joint1 at 0.02 m; joint2 mimics it), and a
# ball of radius 0.16 m held in the hand. All 7 arm joints are coordinates.
#
# The jar stands on the table: 2 cm boards round the interior x in [0.30, 0.70], y in
# [-0.20, 0.20], z in [0, 0.42] (the table is its floor), and a lid whose four boards leave a
# 0.28 m x 0.28 m hole (x in [0.36, 0.64], y in [-0.14, 0.14]). At the goal the ball is inside
# (centre (0.50, 0.00, 0.235)), the forearm and the hand through the hole; at the start it is
# outside, beside the jar (centre (0.45, 0.42, 0.25)).
#
# Why no path exists, whatever the joint limits and the rest of the arm do: the ball is rigid
# and moves continuously with the hand. To leave the interior its centre must cross the
# interior's boundary. A point of that boundary on the floor or a wall lies on a solid board.
# A point on the ceiling lies on a lid board or in the hole, and every point of the hole is
# within 0.14 m (its half-width) of a lid board. The ball's radius is 0.16 m, so at the
# crossing the ball overlaps a board: every path from the goal to the start collides. The
# argument uses only the ball and the jar, so it holds for any arm, limits or self-collision
# model; the certificate's culprits are the jar's boards and the table.
#
# The joint limits are the scenario's work window round start and goal (0.3 rad beyond each,
# inside the Panda's own limits): the obstacle region in the window is the slice of the
# Panda's, and a path in the window would be one for the Panda, so the argument holds here.
# At resolution 0.1 the trace stops once the boundary round the goal's pocket (about 1.5 M
# crossing edges) is closed: about 25 s and 0.7 GB on 2 cores.
name: panda-jar
cost: about half a minute and 0.6 GB on 2 cores once compiled; needs the robots extra
description: >
  Franka Panda (example-robot-data, 7 joints, fingers locked) holding a 0.32 m ball that sits
  inside a jar: the hole in the lid is 0.28 m wide, narrower than the ball, so the ball cannot
  be taken out. A 7-D trace (about 25 s on 2 cores; needs the 'robots' extra).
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
joint_limits:
  panda_joint1: [-0.41, 0.52]
  panda_joint2: [-0.44, 0.53]
  panda_joint3: [-0.20, 0.88]
  panda_joint4: [-2.52, -1.47]
  panda_joint5: [-0.43, 0.32]
  panda_joint6: [1.66, 2.38]
  panda_joint7: [-1.88, -1.22]
# start and goal: solved for with the arm's kinematics (hand pointing down at the goal; the
# hand's y axis along the hole's diagonal, where the hand has the most room)
start: [0.2166, 0.2261, 0.5842, -1.7696, -0.1338, 1.956, -1.5166]
goal: [-0.1074, -0.1438, 0.1038, -2.224, 0.017, 2.0809, -1.5838]
resolution: 0.1
