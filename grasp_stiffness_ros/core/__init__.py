"""
ROS-free numerical core (numpy/scipy only).

Nothing under this package imports rclpy or ROS message packages; ``test/test_core_is_ros_free.py``
proves it. Conventions (units, frames, the names of scalar/batch twins) are stated once in
:mod:`grasp_stiffness_ros.core.conventions`.
"""
