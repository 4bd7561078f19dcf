# nopath's UR5-class arm (ur5_arm.urdf: the UR5's published DH parameters, capsule and cylinder
# links) with its sanding disc inside a cabinet. The cabinet stands behind a low shelf; its
# front wall has a 0.20 m x 0.16 m window. The goal holds the disc (0.32 m across, wider than
# the window's 0.256 m diagonal) inside the cabinet with the tool shaft through the window: the
# disc cannot come out, so the goal cannot be reached, and the certificate names the
# cabinet's front boards and walls.
#
# All six joints are coordinates: the 6-D trace at the resolution below stops once the boundary
# round the goal's pocket is closed, after about 5 M crossing edges, 35 s and 0.6 GB on 2 cores
# (benchmarks/dimension_scaling.py). ur5-cabinet-locked is the
# same scene with wrist_3 locked, exact and faster (no solid depends on wrist_3). The joint
# limits are the scenario's work window around the cabinet (the real arm's are +-2 pi).
name: ur5-cabinet
cost: about half a minute and 0.6 GB on 2 cores once compiled (the first run compiles for about a minute more)
description: >
  UR5-class 6-DOF arm on its table, self-collision on, its sanding disc inside a cabinet behind
  a shelf: the disc is wider than the cabinet's window, so it cannot be taken out. A 6-D
  trace (about 35 s on 2 cores).
robot:
  urdf: ur5_arm.urdf
scene:
  obstacles:
    - {name: table, type: box, center: [0.3, 0.0, -0.025], size: [1.6, 1.2, 0.05]}
    - {name: shelf, type: box, center: [0.325, 0.0, 0.19], size: [0.25, 0.8, 0.02]}
    - {name: cabinet_back, type: box, center: [0.81, 0.0, 0.36], size: [0.02, 0.6, 0.52]}
    - {name: cabinet_left, type: box, center: [0.635, 0.29, 0.36], size: [0.37, 0.02, 0.52]}
    - {name: cabinet_right, type: box, center: [0.635, -0.29, 0.36], size: [0.37, 0.02, 0.52]}
    - {name: cabinet_top, type: box, center: [0.635, 0.0, 0.61], size: [0.37, 0.6, 0.02]}
    - {name: cabinet_bottom, type: box, center: [0.635, 0.0, 0.11], size: [0.37, 0.6, 0.02]}
    # the front wall: four boards around the window (y in [-0.1, 0.1], z in [0.32, 0.48])
    - {name: front_left, type: box, center: [0.46, 0.2, 0.36], size: [0.02, 0.2, 0.52]}
    - {name: front_right, type: box, center: [0.46, -0.2, 0.36], size: [0.02, 0.2, 0.52]}
    - {name: front_top, type: box, center: [0.46, 0.0, 0.55], size: [0.02, 0.2, 0.14]}
    - {name: front_bottom, type: box, center: [0.46, 0.0, 0.21], size: [0.02, 0.2, 0.22]}
allowed_collisions:
  - [base_link, table]
self_collision: true
joint_limits:
  shoulder_pan_joint: [-0.2, 1.2]
  shoulder_lift_joint: [-1.9, -0.4]
  elbow_joint: [-2.4, -1.2]
  wrist_1_joint: [-3.6, -2.2]
  wrist_2_joint: [-1.8, -0.6]
  wrist_3_joint: [-0.5, 0.5]
# start: the disc above the cabinet, tilted 45 degrees; goal: the disc 0.24 m inside the
# window, its axis along +x (both solved for with the arm's forward kinematics)
start: [0.7629, -0.7551, -1.9012, -2.682, -1.0603, 0.0]
goal: [0.3101, -1.4499, -1.7336, -3.0998, -1.2607, 0.0]
resolution: 0.1
