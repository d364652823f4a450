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
The grasp simulator: physically consistent fingertip wrenches from a known grasp, as bags.

This is an *independent forward model*: it imports nothing from ``grasp_stiffness_ros.core``
or ``grasp_stiffness_ros.bag`` (only numpy, scipy, pyyaml and, when writing, rosbags), so the
bags it writes are the ground truth the contact-sensing solver, the stiffness code and the
monitor are tested against. ``bags/`` holds one bag per scenario (``scripts/make_bags.py``).

* :mod:`.scenarios` -- the catalogue: :func:`get_scenario`, :data:`SCENARIO_NAMES`; the types
  it is built from are in :mod:`.specs` (:class:`Scenario`, :class:`FingerSpec`, :class:`Fault`,
  :class:`Profile`, :func:`~.specs.mount_finger`), with :mod:`.geometry` (rotations, ellipsoid
  points) and :mod:`.materials`.
* :mod:`.ground_truth` -- :func:`ground_truth`: equilibrium contact loads, sensor wrenches and
  the Hertz quantities, friction use and scaled index of :mod:`.mechanics`.
* :mod:`.sensor` -- :func:`record`: sensor noise and quantisation, stamps and delays, faults.
* :mod:`.expected` -- the expected alert events.
* :mod:`.topics`, :mod:`.params`, :mod:`.bag_writer` -- the bag's topics, its
  ``grasp_monitor.yaml`` and :func:`write_bag`.
* :mod:`.cli` -- :func:`simulate` and ``grasp-stiffness simulate``.

The names below are the simulator's public interface.
"""
from __future__ import annotations

from .bag_writer import bag_messages, write_bag
from .cli import add_simulate_arguments, run_simulate, simulate
from .geometry import rotation_from_quaternion
from .ground_truth import FingerGeometry, ground_truth, GroundTruth
from .materials import material_properties, MaterialProperties
from .params import PARAMS_FILE, params_yaml
from .scenarios import get_scenario, SCENARIO_NAMES
from .sensor import FORCE_RESOLUTION, record, Recording, TORQUE_RESOLUTION, WrenchRecord
from .specs import Fault, FingerSpec, Profile, Scenario
from .topics import (
    contact_topic, EVENTS_TOPIC, EXTERNAL_TOPIC, normal_force_topic, topic_list, topic_types,
    torsion_topic, wrench_topic,
)

__all__ = [
    'EVENTS_TOPIC', 'EXTERNAL_TOPIC', 'FORCE_RESOLUTION', 'Fault', 'FingerGeometry', 'FingerSpec',
    'GroundTruth', 'MaterialProperties', 'PARAMS_FILE', 'Profile', 'Recording', 'SCENARIO_NAMES',
    'Scenario', 'TORQUE_RESOLUTION', 'WrenchRecord', 'add_simulate_arguments', 'bag_messages',
    'contact_topic', 'get_scenario', 'ground_truth', 'material_properties', 'normal_force_topic',
    'params_yaml', 'record', 'rotation_from_quaternion', 'run_simulate', 'simulate',
    'topic_list', 'topic_types', 'torsion_topic', 'wrench_topic', 'write_bag',
]
