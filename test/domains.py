"""
ROS domain ids of the test modules, derived from the run's own ``ROS_DOMAIN_ID``.

``scripts/test.sh`` picks a random domain per run (100-199); each module that talks DDS takes
``run + offset``, so modules of one run do not see each other's nodes and two runs on one
machine do not cross (discovery is also kept on localhost). No ROS imports here: modules call
this before importing rclpy.
"""
import os

#: The run's domain, fixed at the first import (modules then change ROS_DOMAIN_ID).
RUN_DOMAIN = int(os.environ.setdefault('GRASP_TEST_RUN_DOMAIN',
                                       os.environ.get('ROS_DOMAIN_ID') or '100'))


def module_domain(offset: int) -> int:
    """``RUN_DOMAIN + offset``, kept within Fast DDS' valid ids (0-232), and made current."""
    domain = (RUN_DOMAIN + offset) % 233
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return domain
