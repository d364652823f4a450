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
The ``grasp_monitor`` parameters file of a simulated scenario (docs/design.md §4 layout).

Every bag directory the simulator writes holds this file as ``grasp_monitor.yaml``: the
scenario's fingers, sensor poses, fingertips and materials, and its thresholds, with the
docs/design.md §3 default model (soft finger, tangent ``kn``, partial slip, scaled index) the
ground truth's index is computed with.
"""
from __future__ import annotations

from typing import Any, Final

import yaml

from .scenarios import get_scenario
from .specs import Scenario
from .topics import wrench_topic

#: File name of the parameters file in a bag directory.
PARAMS_FILE: Final[str] = 'grasp_monitor.yaml'


def _params_document(sc: Scenario) -> dict[str, Any]:
    """Return the parameters of a scenario as a ``{'/**': {'ros__parameters': ...}}`` dict."""
    contacts: dict[str, Any] = {}
    for f in sc.fingers:
        contacts[f.name] = {
            'wrench_topic': wrench_topic(f.name).lstrip('/'),  # relative: a namespace moves it
            'frame_id': f.frame_id,
            'wrench_sign': float(f.wrench_sign),
            'sensor_position': [float(v) for v in f.sensor_position],
            'sensor_orientation': [float(v) for v in f.sensor_orientation],
            'fingertip_center': [float(v) for v in f.fingertip_center],
            'fingertip_radii': [float(v) for v in f.fingertip_radii],
            'fingertip_material': f.fingertip_material,
            'object_radius': float(sc.object_radius),
        }
    params = {
        'grasp_frame': sc.grasp_frame,
        'fingers': list(sc.finger_names),
        'model': 'soft_finger',
        'normal_stiffness': 'tangent',
        'partial_slip': True,
        'geometric_stiffness': False,
        'friction_coefficient': float(sc.friction_coefficient),
        'index': 'scaled',
        'characteristic_length': float(sc.characteristic_length),
        'min_contact_force': float(sc.min_contact_force),
        'stability_threshold': float(sc.stability_threshold),
        'slip_warning_ratio': float(sc.slip_warning_ratio),
        'sync_slop': float(sc.sync_slop),
        'stale_timeout': float(sc.stale_timeout),
        'sync_wait_timeout': 0.5,
        'hertz_validity_ratio': float(sc.hertz_validity_ratio),
        'hertz_validity_alert': bool(sc.hertz_validity_alert),
        'tare_samples': 100,
        'tare_at_start': True,
        'wrench_filter_cutoff': 0.0,
        'object': {'material': sc.object_material},
        'contacts': contacts,
    }
    return {'/**': {'ros__parameters': params}}


def params_yaml(scenario: Scenario | str) -> str:
    """
    Render the docs/design.md §4 parameters file of a scenario.

    Parameters
    ----------
    scenario : Scenario or str
        The scenario.

    Returns
    -------
    str
        YAML text (``/**: ros__parameters:``), floats in round-trip precision.

    """
    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    # The header is part of the bundled params files (test_simulate compares their comments):
    # change its wording only together with regenerating bags/ (scripts/make_bags.py).
    head = (f'# grasp_monitor parameters of the simulated scenario {sc.name!r}:\n'
            f'# {sc.summary}.\n'
            f'# Written by `grasp-stiffness simulate {sc.name}` (docs/design.md §4 layout).\n')
    return head + yaml.safe_dump(_params_document(sc), default_flow_style=None, sort_keys=False,
                                 width=99)
