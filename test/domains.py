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
