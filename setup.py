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
Packaging for colcon (ament_python) and for a plain pip install.

The version is package.xml's ``<version>`` (the one source of truth). ``data_files`` install
``package.xml``, ``config/``, ``launch/`` and every bundled bag under
``share/grasp_stiffness_ros/`` plus the ament index marker; setup.cfg puts the console scripts
in ``lib/grasp_stiffness_ros/`` where ``ros2 run`` and launch_ros look for them.
"""
from glob import glob
import os
import re

from setuptools import find_packages, setup

package_name = 'grasp_stiffness_ros'
HERE = os.path.dirname(os.path.abspath(__file__))


def package_xml_version():
    """Return the ``<version>`` of package.xml."""
    with open(os.path.join(HERE, 'package.xml'), encoding='utf-8') as f:
        match = re.search(r'<version>\s*([^<\s]+)\s*</version>', f.read())
    if not match:
        raise RuntimeError('package.xml has no <version>')
    return match.group(1)


def bag_data_files():
    """Return one ``(share/<pkg>/bags/<name>, [files])`` entry per bundled bag directory."""
    entries = [(os.path.join('share', package_name, 'bags'), ['bags/README.md'])]
    for bag in sorted(glob('bags/*/')):
        files = sorted(f for f in glob(os.path.join(bag, '*')) if os.path.isfile(f))
        if files:
            entries.append((os.path.join('share', package_name, os.path.normpath(bag)), files))
    return entries


setup(
    name=package_name,
    version=package_xml_version(),
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.py')),
        (os.path.join('share', package_name, 'config'), glob('config/*.yaml')),
    ] + bag_data_files(),
    python_requires='>=3.10',
    install_requires=['setuptools', 'numpy>=1.24', 'scipy>=1.10', 'pyyaml>=6'],
    extras_require={
        'bags': ['rosbags>=0.11', 'mcap>=1.2', 'mcap-ros2-support>=0.5', 'zstandard',
                 'lz4', 'matplotlib>=3.6', 'pyarrow'],
        'test': ['pytest', 'hypothesis'],
    },
    zip_safe=True,
    maintainer='grasp_stiffness_ros developers',
    maintainer_email='dev@grasp-stiffness.invalid',
    description='Online grasp stability from fingertip F/T sensors and contact mechanics.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'grasp_monitor = grasp_stiffness_ros.cli:monitor_main',
            'grasp-stiffness = grasp_stiffness_ros.cli:main',
        ],
    },
)
