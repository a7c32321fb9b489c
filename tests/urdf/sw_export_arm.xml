<?xml version="1.0" encoding="utf-8"?>
<!-- This URDF was automatically created by SolidWorks to URDF Exporter! Originally created by Stephen Brawner (brawner@gmail.com)
     Commit Version: 1.6.0-4-g7f85cfe  Build Version: 1.6.7995.38578
     For more information, please see http://wiki.ros.org/sw_urdf_exporter -->
<robot
  name="sw_arm.SLDASM">
  <link
    name="base_link">
    <inertial>
      <origin
        xyz="-0.00012745 0.00034179 0.042134"
        rpy="0 0 0" />
      <mass
        value="1.2345" />
      <inertia
        ixx="0.0021374"
        ixy="-1.2318E-07"
        ixz="3.4567E-06"
        iyy="0.0022081"
        iyz="-5.6021E-07"
        izz="0.0031144" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/base_link.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/base_link.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="link_1.0">
    <inertial>
      <origin
        xyz="1.2E-05 -0.0021 0.061"
        rpy="0 0 0" />
      <mass
        value="0.98765" />
      <inertia
        ixx="0.0012"
        ixy="6.9389E-18"
        ixz="-2.1E-06"
        iyy="0.0011"
        iyz="4.3E-05"
        izz="0.00052" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_1.0.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_1.0.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="link_2.0">
    <inertial>
      <origin
        xyz="0.11234 1.1E-05 0.0152"
        rpy="0 0 0" />
      <mass
        value="1.4567" />
      <inertia
        ixx="0.00071"
        ixy="-3.3E-06"
        ixz="0.00044"
        iyy="0.0063"
        iyz="1.0842E-19"
        izz="0.0059" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_2.0.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_2.0.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="link_3.0">
    <inertial>
      <origin
        xyz="0.0921 -0.00031 0.0032"
        rpy="0.1 0.2 0.3" />
      <mass
        value="0.76543" />
      <inertia
        ixx="0.00031"
        ixy="1.1E-06"
        ixz="-8.2E-05"
        iyy="0.0027"
        iyz="-2.2E-07"
        izz="0.0026" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_3.0.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_3.0.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="link_4.0">
    <inertial>
      <origin
        xyz="-3.2E-05 0.0113 0.0427"
        rpy="0 0 0" />
      <mass
        value="0.45678" />
      <inertia
        ixx="0.00041"
        ixy="-4.4E-08"
        ixz="1.3E-07"
        iyy="0.00038"
        iyz="-6.1E-05"
        izz="0.00019" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_4.0.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_4.0.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="link_5.0">
    <inertial>
      <origin
        xyz="2.1E-05 -0.0121 0.0311"
        rpy="0 0 0" />
      <mass
        value="0.34567" />
      <inertia
        ixx="0.00021"
        ixy="2.7E-08"
        ixz="-1.9E-07"
        iyy="0.00019"
        iyz="3.3E-05"
        izz="0.00011" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_5.0.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_5.0.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="link_6.0">
    <inertial>
      <origin
        xyz="-1.1E-06 4.4E-06 0.0108"
        rpy="0 0 0" />
      <mass
        value="0.12345" />
      <inertia
        ixx="4.1E-05"
        ixy="-1.7E-10"
        ixz="2.2E-09"
        iyy="4.2E-05"
        iyz="-3.9E-09"
        izz="6.8E-05" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_6.0.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/link_6.0.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="flange">
    <inertial>
      <origin
        xyz="0 0 0.004"
        rpy="0 0 0" />
      <mass
        value="0.021" />
      <inertia
        ixx="1.1E-06"
        ixy="0"
        ixz="0"
        iyy="1.1E-06"
        iyz="0"
        izz="2.0E-06" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/flange.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/flange.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="tool0" />
  <link
    name="camera_link">
    <inertial>
      <origin
        xyz="0.0012 0 0.0035"
        rpy="0 0 0" />
      <mass
        value="1E-06" />
      <inertia
        ixx="1E-10"
        ixy="0"
        ixz="0"
        iyy="2.1E-09"
        iyz="0"
        izz="-3.5E-08" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/camera_link.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/camera_link.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="imu_link">
    <inertial>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <mass
        value="0.002" />
      <inertia
        ixx="1.0E-07"
        ixy="0"
        ixz="0"
        iyy="1.0E-07"
        iyz="0"
        izz="3.0E-07" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/imu_link.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/imu_link.STL" />
      </geometry>
    </collision>
  </link>
  <link
    name="cable_guide">
    <inertial>
      <origin
        xyz="0.01 0 0"
        rpy="0 0 0" />
      <mass
        value="0" />
      <inertia
        ixx="0"
        ixy="0"
        ixz="0"
        iyy="0"
        iyz="0"
        izz="0" />
    </inertial>
    <visual>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/cable_guide.STL" />
      </geometry>
      <material
        name="">
        <color
          rgba="0.79216 0.81961 0.93333 1" />
      </material>
    </visual>
    <collision>
      <origin
        xyz="0 0 0"
        rpy="0 0 0" />
      <geometry>
        <mesh
          filename="package://sw_arm_description/meshes/cable_guide.STL" />
      </geometry>
    </collision>
  </link>
  <joint
    name="joint_0.0"
    type="revolute">
    <origin
      xyz="0 0 0.0895"
      rpy="0 0 0" />
    <parent
      link="base_link" />
    <child
      link="link_1.0" />
    <axis
      xyz="0 0 1" />
    <limit
      lower="-3.14"
      upper="3.14"
      effort="50"
      velocity="3.14" />
    <dynamics
      damping="0.05"
      friction="0.02" />
  </joint>
  <joint
    name="joint_1.0"
    type="revolute">
    <origin
      xyz="0 0 0.0805"
      rpy="1.5708 0 0" />
    <parent
      link="link_1.0" />
    <child
      link="link_2.0" />
    <axis
      xyz="0 0 -1" />
    <limit
      lower="-3.14"
      upper="3.14"
      effort="50"
      velocity="3.14" />
    <dynamics
      damping="0.05"
      friction="0.01" />
  </joint>
  <joint
    name="joint_2.0"
    type="revolute">
    <origin
      xyz="0.2235 0 0"
      rpy="0 0 0" />
    <parent
      link="link_2.0" />
    <child
      link="link_3.0" />
    <axis
      xyz="0 0 -1" />
    <limit
      lower="-3.14"
      upper="3.14"
      effort="50"
      velocity="3.14" />
  </joint>
  <joint
    name="joint_3.0"
    type="revolute">
    <origin
      xyz="0.1876 0 0"
      rpy="0 0 -1.5708" />
    <parent
      link="link_3.0" />
    <child
      link="link_4.0" />
    <axis
      xyz="-1 0 0" />
    <limit
      lower="-3.14"
      upper="3.14"
      effort="50"
      velocity="3.14" />
    <dynamics
      damping="0.01"
      friction="0" />
  </joint>
  <joint
    name="joint_4.0"
    type="revolute">
    <origin
      xyz="0 0.0653 0.0512"
      rpy="-1.5708 0 0" />
    <parent
      link="link_4.0" />
    <child
      link="link_5.0" />
    <axis
      xyz="0 0 1" />
    <limit
      lower="-3.14"
      upper="3.14"
      effort="50"
      velocity="3.14" />
  </joint>
  <joint
    name="joint_5.0"
    type="continuous">
    <origin
      xyz="0 -0.0452 0.0431"
      rpy="1.5708 0 0" />
    <parent
      link="link_5.0" />
    <child
      link="link_6.0" />
    <axis
      xyz="0 0 1" />
  </joint>
  <joint
    name="flange_joint"
    type="fixed">
    <origin
      xyz="0 0 0.0235"
      rpy="0 0 0" />
    <parent
      link="link_6.0" />
    <child
      link="flange" />
  </joint>
  <joint
    name="tool0_joint"
    type="fixed">
    <origin
      xyz="0 0 0.008"
      rpy="0 0 0" />
    <parent
      link="flange" />
    <child
      link="tool0" />
  </joint>
  <joint
    name="camera_joint"
    type="fixed">
    <origin
      xyz="0.031 0 0.012"
      rpy="0 -1.5708 0" />
    <parent
      link="link_6.0" />
    <child
      link="camera_link" />
  </joint>
  <joint
    name="imu_joint"
    type="fixed">
    <origin
      xyz="0.02 0.01 0.005"
      rpy="0 0 0" />
    <parent
      link="base_link" />
    <child
      link="imu_link" />
  </joint>
  <joint
    name="cable_joint"
    type="fixed">
    <origin
      xyz="0.1 0 0.03"
      rpy="0 0 0" />
    <parent
      link="link_2.0" />
    <child
      link="cable_guide" />
  </joint>
  <transmission name="joint_0.0_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_0.0"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_0.0_motor"><mechanicalReduction>100</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="link_1.0"><material>Gazebo/Grey</material></gazebo>
</robot>
