# A ball at x = 0.7 m blocks the upper arm whenever the shoulder is within ~0.36 rad of 0, for
# every elbow angle: the only way from shoulder 2.5 to shoulder -2.5 goes round through +-pi.
name: wrap-around
description: The only path turns the continuous shoulder the short way round, through +-pi.
robot: {urdf: continuous_arm.urdf}
scene:
  obstacles:
    - {name: ball, type: sphere, center: [0.7, 0.0, 0.0], radius: 0.2}
start: [2.5, 0.0]
goal: [-2.5, 0.0]
resolution: 0.05
rays: 10
