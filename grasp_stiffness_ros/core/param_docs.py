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
"""The README's parameter table, generated from the spec (:mod:`.parameters`)."""
from __future__ import annotations

from grasp_stiffness_ros.core.parameters import (
    FINGER_PARAMETERS, format_value, GLOBAL_PARAMETERS)

__all__ = ['parameter_table_markdown']


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def parameter_table_markdown() -> str:
    """
    Render the parameter spec as a Markdown table for the README.

    Returns
    -------
    str
        Columns name, type, default, unit, read-only, description (with constraints and the
        ``model: paper`` default); finger parameters appear as ``contacts.<finger>.<name>``.

    """
    lines = ['| name | type | default | unit | read-only | description |',
             '|---|---|---|---|---|---|']
    rows = [(p, p.name) for p in GLOBAL_PARAMETERS]
    rows += [(p, f'contacts.<finger>.{p.name}') for p in FINGER_PARAMETERS]
    for spec, name in rows:
        default = 'required' if spec.required else f'`{format_value(spec.default)}`'
        if spec.paper_default is not None:
            default += f' (paper: `{format_value(spec.paper_default)}`)'
        description = spec.description
        constraint = spec.constraint_text()
        if constraint:
            description += f' [{constraint}]'
        lines.append(
            f'| `{_cell(name)}` | {spec.param_type} | {_cell(default)} | {_cell(spec.unit)} | '
            f"{'yes' if spec.read_only else 'no'} | {_cell(description)} |")
    return '\n'.join(lines) + '\n'
