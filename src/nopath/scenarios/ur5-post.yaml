# nopath's UR5-class arm (ur5_arm.urdf) on its table, self-collision on: a feasible query.
# The disc swings from one side of a 0.6 m post to the other; the straight joint-space segment
# passes through the post, a path goes over or around it. All six joints are coordinates.
# Start and goal: the same arm shape (the disc pointing down, 0.35 m to either side of the
# post, solved for with the arm's forward kinematics), the shoulder pan differing.
name: ur5-post
description: >
  UR5-class 6-DOF arm on its table, self-collision on: the disc moves from one side of a post
  to the other. Feasible: certify answers with a verified path.
robot:
  urdf: ur5_arm.urdf
scene:
  obstacles:
    - {name: table, type: box, center: [0.3, 0.0, -0.025], size: [1.6, 1.2, 0.05]}
    - {name: post, type: cylinder, center: [0.5, 0.0, 0.3], radius: 0.06, height: 0.6}
allowed_collisions:
  - [base_link, table]
self_collision: true
joint_limits:
  shoulder_pan_joint: [-1.5, 1.5]
  shoulder_lift_joint: [-3.1, 0.0]
  elbow_joint: [-2.8, 2.8]
  wrist_1_joint: [-3.6, 0.4]
  wrist_2_joint: [0.0, 3.1]
  wrist_3_joint: [-1.6, 1.6]
start: [0.854, -1.871, -0.744, -2.098, 1.571, 0.0]
goal: [-0.468, -1.871, -0.744, -2.098, 1.571, 0.0]
resolution: 0.1
