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
"""Material library: the paper's Table I exactly, every entry plausible, lookup and validation."""
from __future__ import annotations

import dataclasses
import math

from grasp_stiffness_ros.core.errors import GraspConfigError
from grasp_stiffness_ros.core.materials import (
    custom_material, get_material, Material, MATERIALS, youngs_modulus_from_shore_a)
import pytest

# Dong et al., Table I, typed from paper.md: (E [Pa], G [Pa], nu).
TABLE_I = {
    'rubber': (2.5e6, 8.3e5, 0.5),
    'polyethylene': (1.1e9, 3.87e8, 0.42),
    'aluminium': (7.1e10, 2.67e10, 0.33),
}

# Plausible Young's modulus ranges [Pa] per class (Callister App. B; Ashby charts).
E_RANGES = {
    'elastomer': (1e5, 1e8),
    'polymer': (1e8, 1e10),
    'metal': (4e10, 5e11),
    'glass_ceramic': (4e10, 5e11),
    'wood': (5e9, 2e10),
}
CLASSES = {
    'rubber': 'elastomer', 'silicone': 'elastomer', 'natural_rubber': 'elastomer',
    'neoprene': 'elastomer', 'nitrile': 'elastomer', 'polyurethane': 'elastomer',
    'polyethylene': 'polymer', 'abs': 'polymer', 'pla': 'polymer', 'nylon': 'polymer',
    'acrylic': 'polymer', 'polycarbonate': 'polymer', 'ptfe': 'polymer',
    'polypropylene': 'polymer',
    'aluminium': 'metal', 'steel': 'metal', 'stainless_steel': 'metal', 'copper': 'metal',
    'brass': 'metal', 'titanium': 'metal',
    'glass': 'glass_ceramic', 'ceramic': 'glass_ceramic',
    'wood': 'wood',
}
# Entries whose G is taken from a table (Table I, Callister Table 6.1, the Wood Handbook); all
# others must use the isotropic G = E / (2 (1 + nu)).
TABULATED_G = {'rubber', 'polyethylene', 'aluminium', 'steel', 'copper', 'brass', 'titanium',
               'wood'}
# Shore A hardness each elastomer entry claims, for Gent's relation.
SHORE_A = {'silicone': 35, 'natural_rubber': 40, 'neoprene': 60, 'nitrile': 70,
           'polyurethane': 80}


def _gent_pa(shore: float) -> float:
    # A. N. Gent (1958): E [MPa] = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S)).
    return 0.0981 * (56 + 7.62336 * shore) / (0.137505 * (254 - 2.54 * shore)) * 1e6


@pytest.mark.parametrize('name', sorted(TABLE_I))
def test_table_i_exactly_as_tabulated(name):
    m = MATERIALS[name]
    e, g, nu = TABLE_I[name]
    assert (m.youngs_modulus, m.shear_modulus, m.poisson_ratio) == (e, g, nu)
    assert m.source == 'Dong et al., Table I'
    assert m.name == name


@pytest.mark.parametrize('name', sorted(TABLE_I))
def test_table_i_consistent_with_isotropy(name):
    # docs/contact_mechanics.md §1.1: the tabulated G agree with E / (2 (1 + nu)) to within 0.5 %.
    e, g, nu = TABLE_I[name]
    assert abs(g / (e / (2 * (1 + nu))) - 1) < 0.005


def test_library_has_the_common_materials():
    required = {'silicone', 'natural_rubber', 'neoprene', 'polyurethane', 'nitrile', 'steel',
                'stainless_steel', 'abs', 'pla', 'nylon', 'acrylic', 'wood', 'glass', 'ceramic',
                'ptfe', 'polycarbonate', 'copper'}
    assert required <= set(MATERIALS)
    assert set(MATERIALS) == set(CLASSES), 'classify every new entry in this test'


@pytest.mark.parametrize('name', sorted(CLASSES))
def test_every_entry_is_physically_plausible(name):
    m = MATERIALS[name]
    lo, hi = E_RANGES[CLASSES[name]]
    assert lo <= m.youngs_modulus <= hi
    assert 0.0 <= m.poisson_ratio <= 0.5
    assert 0.0 < m.shear_modulus < m.youngs_modulus
    assert m.name == name and len(m.source) > 10
    iso = m.youngs_modulus / (2 * (1 + m.poisson_ratio))
    if name not in TABULATED_G:
        assert m.shear_modulus == pytest.approx(iso, rel=1e-12)
        assert 'G = E/(2(1+nu))' in m.source
    elif name != 'wood':
        # tabulated isotropic values scatter a little around the isotropic relation
        assert abs(m.shear_modulus / iso - 1) < 0.15
    else:
        # wood is orthotropic: G_LR is far below E_L / (2 (1 + nu_LR)) (Wood Handbook 5-1)
        assert m.shear_modulus == pytest.approx(0.064 * m.youngs_modulus)


@pytest.mark.parametrize(('name', 'e', 'g', 'nu'), [
    ('steel', 207e9, 83e9, 0.30),
    ('copper', 110e9, 46e9, 0.34),
    ('brass', 97e9, 37e9, 0.34),
    ('titanium', 107e9, 45e9, 0.34),
])
def test_callister_table_6_1_values(name, e, g, nu):
    m = MATERIALS[name]
    assert (m.youngs_modulus, m.shear_modulus, m.poisson_ratio) == (e, g, nu)
    assert 'Table 6.1' in m.source


@pytest.mark.parametrize('name', sorted(SHORE_A))
def test_elastomers_follow_gent_at_their_stated_hardness(name):
    m = MATERIALS[name]
    shore = SHORE_A[name]
    assert f'Shore A {shore}' in m.source
    assert m.youngs_modulus == pytest.approx(_gent_pa(shore), rel=0.01)
    assert m.poisson_ratio == pytest.approx(0.49)


def test_gent_relation_values():
    # hand-evaluated: S = 50 -> 0.0981 * 437.168 / (0.137505 * 127) = 2.4558 MPa
    assert youngs_modulus_from_shore_a(50) == pytest.approx(2.4558e6, rel=1e-4)
    values = [youngs_modulus_from_shore_a(s) for s in range(10, 95, 5)]
    assert all(b > a for a, b in zip(values, values[1:]))
    with pytest.raises(ValueError):
        youngs_modulus_from_shore_a(100)


@pytest.mark.parametrize(('spelling', 'name'), [
    ('rubber', 'rubber'), ('RUBBER', 'rubber'), ('  Rubber ', 'rubber'),
    ('aluminium', 'aluminium'), ('aluminum', 'aluminium'), ('Aluminum', 'aluminium'),
    ('ALUMINIUM', 'aluminium'), ('stainless steel', 'stainless_steel'),
    ('Stainless-Steel', 'stainless_steel'), ('PMMA', 'acrylic'), ('Teflon', 'ptfe'),
    ('Silicone', 'silicone'), ('PLA', 'pla'),
])
def test_get_material_is_case_insensitive_with_aliases(spelling, name):
    assert get_material(spelling) is MATERIALS[name]


def test_get_material_unknown_lists_the_known_names():
    with pytest.raises(GraspConfigError) as info:
        get_material('unobtainium', parameter='object.material')
    err = info.value
    assert err.parameter == 'object.material'
    assert str(err).startswith('object.material: ')
    assert 'unobtainium' in str(err)
    for name in MATERIALS:
        assert name in str(err)


@pytest.mark.parametrize('bad', [None, 3, ['rubber']])
def test_get_material_rejects_non_strings(bad):
    with pytest.raises(GraspConfigError, match='^contacts.f1.fingertip_material: '):
        get_material(bad, parameter='contacts.f1.fingertip_material')


def test_custom_material_derives_g():
    m = custom_material(2.0e6, 0.25, parameter_prefix='object.')
    assert m.shear_modulus == pytest.approx(2.0e6 / 2.5)
    assert m.name == 'custom'
    m = custom_material(3, 0.5, 0.0, parameter_prefix='object.')
    assert m.youngs_modulus == 3.0 and m.shear_modulus == pytest.approx(1.0)


def test_custom_material_keeps_explicit_g_and_accepts_edges():
    m = custom_material(2.0e9, 0.5, 5.0e8, parameter_prefix='object.')
    assert m.shear_modulus == 5.0e8
    assert custom_material(1.0, -0.99, parameter_prefix='object.').poisson_ratio == -0.99


@pytest.mark.parametrize('prefix', ['object.', 'contacts.f1.fingertip_'])
@pytest.mark.parametrize(('e', 'nu', 'g', 'field'), [
    (0.0, 0.3, 0.0, 'youngs_modulus'),
    (-1e6, 0.3, 0.0, 'youngs_modulus'),
    (math.nan, 0.3, 0.0, 'youngs_modulus'),
    (math.inf, 0.3, 0.0, 'youngs_modulus'),
    (True, 0.3, 0.0, 'youngs_modulus'),
    ('1e6', 0.3, 0.0, 'youngs_modulus'),
    (1e6, 0.51, 0.0, 'poisson_ratio'),
    (1e6, -1.0, 0.0, 'poisson_ratio'),
    (1e6, math.nan, 0.0, 'poisson_ratio'),
    (1e6, 0.3, -1.0, 'shear_modulus'),
    (1e6, 0.3, False, 'shear_modulus'),
])
def test_custom_material_errors_name_the_parameter(prefix, e, nu, g, field):
    with pytest.raises(GraspConfigError) as info:
        custom_material(e, nu, g, parameter_prefix=prefix)
    assert info.value.parameter == prefix + field
    assert str(info.value).startswith(prefix + field + ': ')


def test_material_is_frozen_and_validated():
    m = MATERIALS['rubber']
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.youngs_modulus = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        Material('x', 0.0, 0.3, 1.0, 's')
    with pytest.raises(ValueError):
        Material('x', 1.0, 0.6, 1.0, 's')
    with pytest.raises(ValueError):
        Material('x', 1.0, 0.3, 0.0, 's')
