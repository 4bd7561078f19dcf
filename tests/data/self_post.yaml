# The forearm must pass through the robot's own post: separated by self-collision only.
name: self-post
description: A planar arm whose only way to the goal drives the forearm through its base's post.
robot: {urdf: post_arm.urdf}
scene: {obstacles: []}
start: {shoulder: 0.0, elbow: -2.0}
goal: {elbow: 2.0, shoulder: 0.0}
resolution: 0.05
rays: 10
