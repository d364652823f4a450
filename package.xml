<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!--
  Copyright 2026 grasp_stiffness_ros developers

  Licensed under the Apache License, Version 2.0 (the "License");
  you may not use this file except in compliance with the License.
  You may obtain a copy of the License at

      http://www.apache.org/licenses/LICENSE-2.0

  Unless required by applicable law or agreed to in writing, software
  distributed under the License is distributed on an "AS IS" BASIS,
  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
  See the License for the specific language governing permissions and
  limitations under the License.
-->
<package format="3">
  <name>grasp_stiffness_ros</name>
  <!-- The one version of the package: setup.py and grasp_stiffness_ros.__version__ read it. -->
  <version>0.1.0</version>
  <description>
    Online grasp-stability monitor: intrinsic contact sensing on fingertip F/T sensors,
    Hertz/Mindlin/torsional contact stiffness, 6x6 grasp stiffness and its stability index.
  </description>
  <maintainer email="dev@grasp-stiffness.invalid">grasp_stiffness_ros developers</maintainer>
  <license>Apache-2.0</license>

  <!-- ROS packages: rosdep resolves them through the Jazzy distribution. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosidl_runtime_py</exec_depend>
  <!-- launch/grasp_monitor.launch.py -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <!-- System / Python keys, each found in ros/rosdistro rosdep/python.yaml: -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- rosbags: key python3-rosbags-pip (pip package rosbags), added to rosdep/python.yaml by
       ros/rosdistro pull request 37795 ("Add python3-rosbags-pip", merged 2023-06). -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- No rosdep key verified (not in the rosdep/python.yaml looked at; no rosdistro change
       found naming one): mcap, mcap-ros2-support (a key was added by ros/rosdistro pull request
       36081 in 2023, its name not seen), zstandard, lz4, pyarrow, dask, distributed.
       Install them with pip: `pip install -r requirements.txt` (or setup.py's extras
       `pip install .[bags]`). A key added here that rosdep does not know makes
       `rosdep install` fail for the whole workspace, hence none is guessed. -->

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
