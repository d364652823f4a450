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
The elastic constants of the simulated materials.

A copy of the numbers, not an import of ``grasp_stiffness_ros.core.materials``: the simulator is
the independent ground truth (``test/test_simulate.py`` checks that both agree). SI units.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Final


@dataclass(frozen=True)
class MaterialProperties:
    """
    Elastic constants of one material, as the simulator uses them.

    Attributes
    ----------
    name : str
        Library name (docs/design.md §4), e.g. ``'rubber'``.
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        nu [-].
    shear_modulus : float
        G [Pa].
    source : str
        Where the numbers come from.

    """

    name: str
    youngs_modulus: float
    poisson_ratio: float
    shear_modulus: float
    source: str


#: The materials the scenarios use. Table I of the paper exactly (rubber, polyethylene,
#: aluminium); PLA from typical data sheets. Rubber tips dominate E*, so a different PLA value in
#: a library changes E* by less than 0.1 %.
MATERIAL_PROPERTIES: Final[dict[str, MaterialProperties]] = {
    'rubber': MaterialProperties('rubber', 2.5e6, 0.5, 8.3e5, 'paper Table I'),
    'polyethylene': MaterialProperties('polyethylene', 1.1e9, 0.42, 3.87e8, 'paper Table I'),
    'aluminium': MaterialProperties('aluminium', 7.1e10, 0.33, 2.67e10, 'paper Table I'),
    'pla': MaterialProperties(
        'pla', 3.5e9, 0.36, 3.5e9 / (2.0 * 1.36),
        'typical PLA data sheets (E ~ 3.5 GPa, nu ~ 0.36), G = E / (2 (1 + nu))'),
}


def material_properties(name: str) -> MaterialProperties:
    """
    Look up a scenario material by library name.

    Parameters
    ----------
    name : str
        Case-insensitive; ``'aluminum'`` is accepted for ``'aluminium'``.

    Returns
    -------
    MaterialProperties
        The elastic constants.

    Raises
    ------
    KeyError
        If the material is not one the scenarios know.

    """
    key = name.strip().lower()
    key = 'aluminium' if key == 'aluminum' else key
    return MATERIAL_PROPERTIES[key]
