# Balls at shoulder angles 0 and 1.5 rad each block the upper arm for every elbow angle: on the
# shoulder's circle they cut off the arc between them, where the start lies. The goal is on the
# other arc, so no path exists either way round.
name: two-balls-circle
description: Two balls cut the continuous shoulder's circle into two arcs; start and goal lie on different ones.
robot: {urdf: continuous_arm.urdf}
scene:
  obstacles:
    - {name: ball_0, type: sphere, center: [0.7, 0.0, 0.0], radius: 0.2}
    - {name: ball_1, type: sphere, center: [0.0495160, 0.6982465, 0.0], radius: 0.2}
start: [0.75, 0.0]
goal: [2.5, 0.0]
resolution: 0.05
rays: 10
