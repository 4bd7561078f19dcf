<?xml version="1.0"?>
<!-- One prismatic joint carrying a cylinder: a GJK pair against a cylinder obstacle
     (tests/test_cspace.py, clearance inside the undecided band). -->
<robot name="slider">
  <link name="base"/>
  <link name="carriage">
    <collision><geometry><cylinder radius="0.1" length="0.4"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1"/>
  </joint>
</robot>
