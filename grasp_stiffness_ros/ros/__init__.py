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
The thin rclpy shell around :mod:`grasp_stiffness_ros.core` (the ``grasp_monitor`` node).

Modules: :mod:`.conversions` (messages <-> plain values), :mod:`.params` (ROS parameters from the
core's spec), :mod:`.diagnostics` (``/diagnostics`` as diagnostic_updater builds it),
:mod:`.markers` (RViz/Foxglove markers), :mod:`.node` (``GraspMonitorNode`` and ``main``),
:mod:`.replay` (``grasp-stiffness replay``: publish a bag's serialized messages, timed) and
:mod:`.demo` (``grasp-stiffness demo``). Nothing numeric is computed here: every number comes
from :class:`~grasp_stiffness_ros.core.monitor.MonitorCore` and
:class:`~grasp_stiffness_ros.core.state.GraspState`.
"""
