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
Elastic material constants of fingertips and objects.

The library holds the paper's Table I exactly as tabulated (Dong et al.: rubber, polyethylene and
aluminium with E, G and nu as printed; their G agree with ``E / (2 (1 + nu))`` to 0.4 %, see
docs/contact_mechanics.md §1.1) plus common gripper and object materials, each with its source.
Where the source tabulates a shear modulus it is used as given, otherwise
``G = E / (2 (1 + nu))`` (isotropic linear elasticity).

Elastomer moduli are estimated from a stated Shore A hardness with Gent's relation
(:func:`youngs_modulus_from_shore_a`); real compounds of the same hardness scatter by tens of
percent and rubber is viscoelastic, so use ``material: custom`` with measured values where it
matters. Names are case-insensitive; spaces and hyphens count as underscores, and a few aliases
(``aluminum``, ``pmma``, ``teflon``, ...) are accepted.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
import numbers
from typing import Final

from grasp_stiffness_ros.core.errors import GraspConfigError

__all__ = [
    'Material', 'MATERIALS', 'MATERIAL_ALIASES', 'get_material', 'custom_material',
    'material_names', 'isotropic_shear_modulus', 'youngs_modulus_from_shore_a',
]


@dataclass(frozen=True)
class Material:
    """
    Isotropic linear-elastic constants of one material.

    Parameters
    ----------
    name : str
        Library name (lower case) or ``'custom'``.
    youngs_modulus : float
        Young's modulus E [Pa], > 0.
    poisson_ratio : float
        Poisson's ratio nu, -1 < nu <= 0.5.
    shear_modulus : float
        Shear modulus G [Pa], > 0.
    source : str
        Where the numbers come from.

    """

    name: str
    youngs_modulus: float
    poisson_ratio: float
    shear_modulus: float
    source: str

    def __post_init__(self) -> None:
        e, nu, g = self.youngs_modulus, self.poisson_ratio, self.shear_modulus
        if not (math.isfinite(e) and e > 0.0):
            raise ValueError(f'material {self.name!r}: youngs_modulus must be > 0 (got {e!r})')
        if not (math.isfinite(nu) and -1.0 < nu <= 0.5):
            raise ValueError(
                f'material {self.name!r}: poisson_ratio must be in (-1, 0.5] (got {nu!r})')
        if not (math.isfinite(g) and g > 0.0):
            raise ValueError(f'material {self.name!r}: shear_modulus must be > 0 (got {g!r})')


def isotropic_shear_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """
    Shear modulus of an isotropic linear-elastic solid.

    Parameters
    ----------
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        nu, -1 < nu <= 0.5.

    Returns
    -------
    float
        ``G = E / (2 (1 + nu))`` [Pa].

    """
    return youngs_modulus / (2.0 * (1.0 + poisson_ratio))


def youngs_modulus_from_shore_a(hardness: float) -> float:
    """
    Estimate an elastomer's Young's modulus from its Shore A hardness.

    Gent's empirical relation (A. N. Gent, "On the relation between indentation hardness and
    Young's modulus", Trans. Inst. Rubber Ind. 34 (1958) 46-57), in SI units:
    ``E = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S))`` MPa.

    Parameters
    ----------
    hardness : float
        Shore A hardness S, 0 < S < 100 (the relation is meant for roughly 20-80).

    Returns
    -------
    float
        E [Pa].

    """
    if not 0.0 < hardness < 100.0:
        raise ValueError(f'Shore A hardness must be in (0, 100) (got {hardness!r})')
    return 0.0981 * (56.0 + 7.62336 * hardness) / (0.137505 * (254.0 - 2.54 * hardness)) * 1e6


_TABLE_I: Final = 'Dong et al., Table I'
_CALLISTER_6_1: Final = (
    'Callister & Rethwisch, Materials Science and Engineering: An Introduction, 10th ed., '
    'Table 6.1')
_CALLISTER_B: Final = (
    'Callister & Rethwisch, Materials Science and Engineering: An Introduction, 10th ed., '
    'Appendix B, Tables B.2 (E) and B.3 (nu)')
_ISO: Final = 'G = E/(2(1+nu))'
_NU_ELASTOMER: Final = 0.49


def _elastomer(name: str, shore_a: float, youngs_modulus: float, what: str) -> Material:
    # youngs_modulus is Gent's value at shore_a rounded to 3 significant digits (see the tests).
    return Material(
        name, youngs_modulus, _NU_ELASTOMER,
        isotropic_shear_modulus(youngs_modulus, _NU_ELASTOMER),
        f'{what}: E from Shore A {shore_a:g} by Gent (Trans. IRI 34 (1958) 46); '
        f'nu {_NU_ELASTOMER} (nearly incompressible, typical); {_ISO}')


def _isotropic(name: str, youngs_modulus: float, poisson_ratio: float, source: str) -> Material:
    return Material(
        name, youngs_modulus, poisson_ratio,
        isotropic_shear_modulus(youngs_modulus, poisson_ratio), f'{source}; {_ISO}')


_LIBRARY: Final[tuple[Material, ...]] = (
    # --- the paper's Table I, exactly as tabulated -------------------------------------------
    Material('rubber', 2.5e6, 0.5, 8.3e5, _TABLE_I),
    Material('polyethylene', 1.1e9, 0.42, 3.87e8, _TABLE_I),
    Material('aluminium', 7.1e10, 0.33, 2.67e10, _TABLE_I),
    # --- elastomers (fingertip pads) -----------------------------------------------------------
    _elastomer('silicone', 35, 1.39e6, 'silicone rubber, Shore A ~35'),
    _elastomer('natural_rubber', 40, 1.69e6, 'natural rubber (polyisoprene), Shore A ~40'),
    _elastomer('neoprene', 60, 3.61e6, 'neoprene (polychloroprene), Shore A ~60'),
    _elastomer('nitrile', 70, 5.52e6, 'nitrile rubber (NBR), Shore A ~70'),
    _elastomer('polyurethane', 80, 9.35e6, 'polyurethane elastomer, Shore A ~80'),
    # --- metals (Callister Table 6.1 tabulates G) ---------------------------------------------
    Material('steel', 207e9, 0.30, 83e9, _CALLISTER_6_1),
    _isotropic('stainless_steel', 193e9, 0.30, f'{_CALLISTER_B}: stainless alloy 304'),
    Material('copper', 110e9, 0.34, 46e9, _CALLISTER_6_1),
    Material('brass', 97e9, 0.34, 37e9, _CALLISTER_6_1),
    Material('titanium', 107e9, 0.34, 45e9, _CALLISTER_6_1),
    # --- polymers -------------------------------------------------------------------------------
    _isotropic('abs', 2.28e9, 0.35, f'{_CALLISTER_B}: ABS'),
    _isotropic(
        'pla', 3.5e9, 0.36,
        'MatWeb typical for PLA (moulded/extruded; FDM prints are anisotropic and often '
        '20-40 % less stiff)'),
    _isotropic('nylon', 2.69e9, 0.39, f'{_CALLISTER_B}: nylon 6,6, mid-range of 1.59-3.79 GPa'),
    _isotropic(
        'acrylic', 2.74e9, 0.40,
        f'{_CALLISTER_B}: PMMA, mid-range of 2.24-3.24 GPa and nu 0.37-0.44'),
    _isotropic('polycarbonate', 2.38e9, 0.36, f'{_CALLISTER_B}: polycarbonate'),
    _isotropic('ptfe', 0.475e9, 0.46, f'{_CALLISTER_B}: PTFE, mid-range of 0.40-0.55 GPa'),
    _isotropic(
        'polypropylene', 1.345e9, 0.40,
        f'{_CALLISTER_B}: polypropylene, mid-range of 1.14-1.55 GPa'),
    # --- glass, ceramic, wood -------------------------------------------------------------------
    _isotropic('glass', 69e9, 0.23, f'{_CALLISTER_B}: soda-lime glass'),
    _isotropic('ceramic', 380e9, 0.22, f'{_CALLISTER_B}: aluminium oxide (99.9 % alumina)'),
    Material(
        'wood', 13.4e9, 0.292, 0.064 * 13.4e9,
        'USDA FPL Wood Handbook (FPL-GTR-190, 2010), Tables 5-3a, 5-2, 5-1: Douglas-fir (coast), '
        '12 % moisture, along the grain: E_L, nu_LR, G_LR = 0.064 E_L (orthotropic: the '
        'isotropic contact formulas are only an approximation)'),
)

#: Every library material by its lower-case name.
MATERIALS: Final[dict[str, Material]] = {m.name: m for m in _LIBRARY}

#: Other accepted spellings (after lower-casing; spaces and hyphens count as underscores).
MATERIAL_ALIASES: Final[dict[str, str]] = {
    'aluminum': 'aluminium',
    'pe': 'polyethylene',
    'silicone_rubber': 'silicone',
    'polyisoprene': 'natural_rubber',
    'polychloroprene': 'neoprene',
    'nbr': 'nitrile',
    'nitrile_rubber': 'nitrile',
    'pu': 'polyurethane',
    'urethane': 'polyurethane',
    'stainless': 'stainless_steel',
    'pmma': 'acrylic',
    'nylon_6_6': 'nylon',
    'nylon66': 'nylon',
    'pc': 'polycarbonate',
    'teflon': 'ptfe',
    'pp': 'polypropylene',
    'alumina': 'ceramic',
    'soda_lime_glass': 'glass',
}


def _normalise(name: str) -> str:
    return name.strip().lower().replace('-', '_').replace(' ', '_')


def material_names() -> tuple[str, ...]:
    """
    List the library names.

    Returns
    -------
    tuple of str
        The keys of :data:`MATERIALS` in library order (aliases not included).

    """
    return tuple(MATERIALS)


def get_material(name: str, *, parameter: str = 'material') -> Material:
    """
    Look a material up by name.

    Parameters
    ----------
    name : str
        A library name or alias, case-insensitive (``'Aluminum'``, ``'stainless steel'``).
    parameter : str
        Parameter name used in the error (e.g. ``'object.material'``).

    Returns
    -------
    Material

    Raises
    ------
    GraspConfigError
        If the name is unknown; the message lists the known names.

    """
    if not isinstance(name, str):
        raise GraspConfigError(parameter, f'must be a material name string (got {name!r})')
    key = _normalise(name)
    key = MATERIAL_ALIASES.get(key, key)
    try:
        return MATERIALS[key]
    except KeyError:
        known = ', '.join(MATERIALS)
        raise GraspConfigError(
            parameter,
            f"unknown material {name!r}; known: {known} (also 'aluminum'), or 'custom' with "
            'explicit moduli') from None


def custom_material(
    youngs_modulus: float,
    poisson_ratio: float,
    shear_modulus: float = 0.0,
    *,
    parameter_prefix: str,
) -> Material:
    """
    Build and validate a user-defined material.

    Parameters
    ----------
    youngs_modulus : float
        E [Pa], > 0.
    poisson_ratio : float
        nu, -1 < nu <= 0.5.
    shear_modulus : float
        G [Pa], >= 0; 0.0 means ``E / (2 (1 + nu))``.
    parameter_prefix : str
        Prepended to ``youngs_modulus``, ``poisson_ratio``, ``shear_modulus`` to name the
        parameter in errors: ``'object.'`` or ``'contacts.f1.fingertip_'``.

    Returns
    -------
    Material
        Named ``'custom'``.

    Raises
    ------
    GraspConfigError
        Naming e.g. ``object.youngs_modulus`` when a value is out of range or not a number.

    """
    e = _number(youngs_modulus, f'{parameter_prefix}youngs_modulus')
    nu = _number(poisson_ratio, f'{parameter_prefix}poisson_ratio')
    g = _number(shear_modulus, f'{parameter_prefix}shear_modulus')
    if not e > 0.0:
        raise GraspConfigError(
            f'{parameter_prefix}youngs_modulus',
            f'must be > 0 Pa for a custom material (got {e!r})')
    if not -1.0 < nu <= 0.5:
        raise GraspConfigError(
            f'{parameter_prefix}poisson_ratio',
            f'must be in (-1, 0.5] for a custom material (got {nu!r})')
    if g < 0.0:
        raise GraspConfigError(
            f'{parameter_prefix}shear_modulus',
            f'must be >= 0 Pa (0.0 = E/(2(1+nu))) for a custom material (got {g!r})')
    source = f'custom ({parameter_prefix}youngs_modulus/poisson_ratio/shear_modulus)'
    if g == 0.0:
        g = isotropic_shear_modulus(e, nu)
        source += f'; {_ISO}'
    return Material('custom', e, nu, g, source)


def _number(value: object, parameter: str) -> float:
    # bool is an int in Python; a flag is never a modulus (numpy.bool_ is not numbers.Real).
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise GraspConfigError(parameter, f'must be a number (got {value!r})')
    x = float(value)
    if not math.isfinite(x):
        raise GraspConfigError(parameter, f'must be finite (got {x!r})')
    return x
