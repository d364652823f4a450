# Copyright 2026 grasp_stiffness_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
ROS-free numerical core (numpy/scipy only).

Nothing under this package imports rclpy or ROS message packages; ``test/test_core_is_ros_free.py``
proves it. Conventions (units, frames, the names of scalar/batch twins) are stated once in
:mod:`grasp_stiffness_ros.core.conventions`.
"""
