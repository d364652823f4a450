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
