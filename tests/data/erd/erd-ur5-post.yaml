# example-robot-data's UR5 (pip install 'nopath[robots]'): its own URDF, SRDF and STL collision
# meshes, every file found by package:// resolution against the installed package. The mesh
# links are their convex hulls. A feasible query: the arm swings its wrist from one side of a
# post to the other (the straight joint-space segment passes through the post).
name: erd-ur5-post
robot:
  urdf: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  srdf: package://example-robot-data/robots/ur_description/srdf/ur5.srdf
scene:
  obstacles:
    - {name: table, type: box, center: [0.3, 0.0, -0.03], size: [1.6, 1.2, 0.05]}
    - {name: post, type: cylinder, center: [0.55, 0.0, 0.25], radius: 0.05, height: 0.5}
allowed_collisions:
  - [base_link, table]
joint_limits:
  shoulder_pan_joint: [-3.1, 3.1]
  shoulder_lift_joint: [-3.1, 0.0]
  elbow_joint: [-3.1, 3.1]
  wrist_1_joint: [-3.1, 3.1]
  wrist_2_joint: [-3.1, 3.1]
  wrist_3_joint: [-3.1, 3.1]
start: [0.8, -1.0, 1.6, -2.1, -1.5708, 0.0]
goal: [-0.8, -1.0, 1.6, -2.1, -1.5708, 0.0]
resolution: 0.1
