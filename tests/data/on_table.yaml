# The planar-2dof problem with the robot standing on a table: the base touches the table top in
# every configuration, which the allowed contact declares intended.
name: on-table
description: The planar-2dof arm and disks, the robot's base standing on a table.
robot: {urdf: mounted_arm.urdf}
scene:
  obstacles:
    - {name: disk_upper, type: sphere, center: [1.4, 0.6, 0.0], radius: 0.45}
    - {name: disk_lower, type: sphere, center: [1.4, -0.6, 0.0], radius: 0.45}
    - {name: table, type: box, center: [0.0, 0.0, -0.449], size: [3.0, 3.0, 0.1]}  # 1 mm into the base
allowed_collisions: [[base, table]]
start: [1.8, -0.5]
goal: [0.0, 0.0]
resolution: 0.05
rays: 20
