<?xml version="1.0"?>
<!-- one joint, inertial frame rotated rpy="0.1 0.2 0.3" (issue 13: 665 pt overfull) -->
<robot name="rpy_link">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0.02 0.03" rpy="0.1 0.2 0.3"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0.002" iyy="0.02" iyz="0.003" izz="0.03"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
</robot>
