<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>grasp_stiffness_ros</name>
  <version>0.1.0</version>
  <description>
    Online grasp-stability monitor: intrinsic contact sensing on fingertip F/T sensors,
    Hertz/Mindlin/torsional contact stiffness, 6x6 grasp stiffness and its stability index.
  </description>
  <maintainer email="dev@grasp-stiffness.invalid">grasp_stiffness_ros developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosbags, mcap and mcap-ros2-support have no rosdep keys: install them with
       `pip install rosbags mcap mcap-ros2-support` (setup.py lists them). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
