"""Packaging for colcon (ament_python) and for a plain pip install."""
from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'grasp_stiffness_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.py')),
        (os.path.join('share', package_name, 'config'), glob('config/*.yaml')),
    ],
    python_requires='>=3.10',
    install_requires=['setuptools', 'numpy>=1.24', 'scipy>=1.10', 'pyyaml>=6'],
    extras_require={
        'bags': ['rosbags>=0.11', 'mcap>=1.2', 'mcap-ros2-support>=0.5', 'zstandard',
                 'lz4', 'matplotlib>=3.6'],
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
            'grasp_monitor = grasp_stiffness_ros.ros.node:main',
            'grasp-stiffness = grasp_stiffness_ros.cli:main',
        ],
    },
)
