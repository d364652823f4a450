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
"""Parameter spec, validation and YAML loading (docs/design.md §4)."""
from __future__ import annotations

import dataclasses
import hashlib
import math
from pathlib import Path

from grasp_stiffness_ros.core.config import (
    config_from_parameters, FingerConfig, GraspConfig, ignored_warning)
from grasp_stiffness_ros.core.errors import GraspConfigError
from grasp_stiffness_ros.core.materials import Material, MATERIALS
from grasp_stiffness_ros.core.param_docs import parameter_table_markdown
from grasp_stiffness_ros.core.param_file import flatten_parameters, load_config, load_parameters
from grasp_stiffness_ros.core.parameters import (
    defaults_for_model, finger_defaults, FINGER_PARAMETERS, finger_parameters, GLOBAL_PARAMETERS,
    OBJECT_PARAMETERS, parameter_spec, ParamSpec)
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DESIGN_EXAMPLE = HERE / 'data' / 'design_example.yaml'
THREE_FINGER = ROOT / 'config' / 'three_finger_paper.yaml'
TWO_FINGER = ROOT / 'config' / 'two_finger_parallel.yaml'
DESIGN_DOC = ROOT / 'docs' / 'design.md'
#: SHA-256 of DESIGN_EXAMPLE, the docs/design.md §4 example copied verbatim (comments included)
#: when it was checked against the document: the copy must not drift from the documentation.
DESIGN_EXAMPLE_SHA256 = 'bd08f1526d78506fb00d1bec48ef772495bf60d3a006332c6c059f2390c06ae2'

# What docs/design.md §4 documents, typed by hand (flattened).
DESIGN_VALUES = {
    'grasp_frame': 'object',
    'fingers': ['f1', 'f2', 'f3'],
    'model': 'soft_finger',
    'normal_stiffness': 'tangent',
    'partial_slip': True,
    'geometric_stiffness': False,
    'friction_coefficient': 0.8,
    'index': 'scaled',
    'characteristic_length': 0.04,
    'min_contact_force': 0.2,
    'stability_threshold': 1000.0,
    'slip_warning_ratio': 0.8,
    'sync_slop': 0.0005,
    'stale_timeout': 0.1,
    'hertz_validity_ratio': 0.2,
    'tare_samples': 100,
    'wrench_filter_cutoff': 0.0,
    'object.material': 'aluminium',
    'object.youngs_modulus': 0.0,
    'object.poisson_ratio': 0.0,
    'object.shear_modulus': 0.0,
    'contacts.f1.wrench_topic': '/f1/wrench',
    'contacts.f1.frame_id': '',
    'contacts.f1.wrench_sign': 1.0,
    'contacts.f1.sensor_position': [0.0, 0.05, 0.0],
    'contacts.f1.sensor_orientation': [0.0, 0.0, 0.0, 1.0],
    'contacts.f1.fingertip_center': [0.0, 0.0, 0.0],
    'contacts.f1.fingertip_radii': [0.01, 0.01, 0.01],
    'contacts.f1.fingertip_material': 'rubber',
    'contacts.f1.object_radius': 0.04,
}


def minimal(**extra):
    """Three fingers with only their sensor positions, plus overrides."""
    values = {
        'contacts.f1.sensor_position': [0.0, 0.05, 0.0],
        'contacts.f2.sensor_position': [0.0, -0.05, 0.0],
        'contacts.f3.sensor_position': [0.05, 0.0, 0.0],
    }
    values.update(extra)
    return values


def write(tmp_path, text, name='params.yaml'):
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return path


def raises_naming(parameter, values):
    with pytest.raises(GraspConfigError) as info:
        config_from_parameters(values)
    err = info.value
    assert err.parameter == parameter, str(err)
    assert str(err).startswith(parameter + ': '), str(err)
    return err


# --- the DESIGN example ---------------------------------------------------------------------

def test_design_example_copy_is_unchanged():
    assert hashlib.sha256(DESIGN_EXAMPLE.read_bytes()).hexdigest() == DESIGN_EXAMPLE_SHA256


def test_design_example_copy_is_verbatim():
    text = DESIGN_DOC.read_text(encoding='utf-8')
    section = text[text.index('## 4. Parameters'):]
    start = section.index('```yaml\n') + len('```yaml\n')
    assert DESIGN_EXAMPLE.read_text(encoding='utf-8') == section[start:section.index('```', start)]


def test_design_example_reads_the_documented_values():
    assert load_parameters(DESIGN_EXAMPLE) == DESIGN_VALUES


def test_design_example_is_abbreviated_so_f2_is_missing():
    # The example lists fingers [f1, f2, f3] but shows only the f1 block; the design's own rule
    # "each finger in fingers has a contacts block" rejects it, naming the missing block.
    with pytest.raises(GraspConfigError) as info:
        load_config(DESIGN_EXAMPLE)
    assert info.value.parameter == 'contacts.f2'
    assert str(DESIGN_EXAMPLE) in str(info.value)


def test_design_example_yields_the_documented_defaults():
    values = load_parameters(DESIGN_EXAMPLE)
    values['fingers'] = ['f1']
    cfg = config_from_parameters(values)
    for name, expected in DESIGN_VALUES.items():
        if name == 'fingers':
            continue
        got = cfg.parameters[name]
        assert (list(got) if isinstance(got, tuple) else got) == expected, name
    assert cfg.fingers == ('f1',)
    assert (cfg.grasp_frame, cfg.model, cfg.normal_stiffness, cfg.index) == (
        'object', 'soft_finger', 'tangent', 'scaled')
    assert cfg.partial_slip is True and cfg.geometric_stiffness is False
    assert (cfg.friction_coefficient, cfg.characteristic_length, cfg.min_contact_force) == (
        0.8, 0.04, 0.2)
    assert (cfg.stability_threshold, cfg.slip_warning_ratio, cfg.sync_slop) == (
        1000.0, 0.8, 0.0005)
    assert (cfg.stale_timeout, cfg.hertz_validity_ratio, cfg.tare_samples) == (0.1, 0.2, 100)
    assert cfg.wrench_filter_cutoff == 0.0
    # extensions keep their documented defaults
    assert (cfg.alert_clear_samples, cfg.alert_hysteresis, cfg.max_force, cfg.max_torque,
            cfg.marker_rate, cfg.diagnostic_period) == (20, 0.1, 2000.0, 200.0, 30.0, 1.0)
    assert cfg.object_material is MATERIALS['aluminium']
    f1 = cfg.contacts[0]
    assert f1.name == 'f1' and f1.wrench_topic == '/f1/wrench' and f1.frame_id == ''
    assert f1.wrench_sign == 1.0
    np.testing.assert_array_equal(f1.sensor_position, [0.0, 0.05, 0.0])
    np.testing.assert_array_equal(f1.sensor_orientation, [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(f1.sensor_rotation, np.eye(3))
    np.testing.assert_array_equal(f1.fingertip_center, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(f1.fingertip_radii, [0.01, 0.01, 0.01])
    assert f1.fingertip_material is MATERIALS['rubber']
    assert f1.object_radius == 0.04
    # facing: from the fingertip centre (0, 0.05, 0) towards the origin = -y
    np.testing.assert_allclose(f1.facing, [0.0, -1.0, 0.0])
    assert f1.facing_auto and f1.half_angle == pytest.approx(math.pi / 2)


def test_spec_has_every_design_name():
    globals_ = {p.name for p in GLOBAL_PARAMETERS}
    fingers = {p.name for p in FINGER_PARAMETERS}
    for name in DESIGN_VALUES:
        if name.startswith('contacts.f1.'):
            assert name[len('contacts.f1.'):] in fingers
        else:
            assert name in globals_
    assert {'alert_clear_samples', 'alert_hysteresis', 'max_force', 'max_torque',
            'marker_rate', 'diagnostic_period'} <= globals_
    assert {'fingertip_youngs_modulus', 'fingertip_poisson_ratio', 'fingertip_shear_modulus',
            'fingertip_facing', 'fingertip_half_angle'} <= fingers
    assert [p.name for p in OBJECT_PARAMETERS] == [
        'object.material', 'object.youngs_modulus', 'object.poisson_ratio',
        'object.shear_modulus', 'object.mass', 'object.inertia']


def test_read_only_parameters_are_the_structural_ones():
    # the structure of the grasp, and the node's executor (chosen before it spins)
    assert {p.name for p in GLOBAL_PARAMETERS if p.read_only} == {
        'grasp_frame', 'fingers', 'model', 'executor'}
    assert {p.name for p in FINGER_PARAMETERS if p.read_only} == {
        'wrench_topic', 'frame_id', 'pose_topic'}


def test_spec_types_and_extension_defaults():
    by_name = {p.name: p for p in GLOBAL_PARAMETERS}
    assert by_name['alert_clear_samples'].param_type == 'integer'
    assert by_name['alert_clear_samples'].default == 20
    assert by_name['marker_rate'].maximum == 30.0
    fingers = {p.name: p for p in FINGER_PARAMETERS}
    assert fingers['wrench_topic'].default == '{finger}/wrench'
    assert fingers['fingertip_facing'].default == (0.0, 0.0, 0.0)
    assert fingers['fingertip_half_angle'].default == pytest.approx(math.pi / 2)
    assert fingers['sensor_position'].required
    with pytest.raises(ValueError):
        ParamSpec('x', 'float', 1.0, 'not a ROS type')


# --- the typed config names each parameter once --------------------------------------------

#: The numeric fields of a Material, each set by one ``*youngs_modulus`` ... parameter.
MATERIAL_PROPERTIES = ('youngs_modulus', 'poisson_ratio', 'shear_modulus')
#: FingerConfig fields resolved from a finger parameter of another name.
FINGER_FIELD_OF = {'fingertip_facing': 'facing', 'fingertip_half_angle': 'half_angle'}
#: Fields that no parameter sets (computed, or the containers of the resolved values).
GRASP_NON_PARAMETER_FIELDS = {'contacts', 'parameters', 'ignored'}
FINGER_NON_PARAMETER_FIELDS = {'name', 'sensor_rotation', 'facing_auto'}


def _field_paths(cls):
    """Give every field of a config class, plus ``<field>.<property>`` for its Materials."""
    paths = set()
    for f in dataclasses.fields(cls):
        paths.add(f.name)
        if f.type == 'Material':
            paths |= {f'{f.name}.{p}' for p in MATERIAL_PROPERTIES}
    return paths


def _global_path(name):
    if name == 'object.material':
        return 'object_material'
    if name in ('object.mass', 'object.inertia'):
        return 'object_' + name[len('object.'):]
    if name.startswith('object.'):
        return 'object_material.' + name[len('object.'):]
    return name


def _finger_path(name):
    if name in FINGER_FIELD_OF:
        return FINGER_FIELD_OF[name]
    sub = name[len('fingertip_'):]
    if name.startswith('fingertip_') and sub in MATERIAL_PROPERTIES:
        return 'fingertip_material.' + sub
    return name


def _check_one_to_one(specs, to_path, cls, non_parameter):
    paths = {spec.name: to_path(spec.name) for spec in specs}
    assert len(set(paths.values())) == len(paths), paths  # no two parameters share a field
    fields = _field_paths(cls)
    assert set(paths.values()) <= fields, set(paths.values()) - fields
    assert fields - set(paths.values()) == non_parameter  # every other field is a parameter's


def test_material_has_one_field_per_material_parameter():
    assert [f.name for f in dataclasses.fields(Material)] == [
        'name', *MATERIAL_PROPERTIES, 'source']


def test_every_global_parameter_is_one_grasp_config_field_and_back():
    _check_one_to_one(GLOBAL_PARAMETERS, _global_path, GraspConfig, GRASP_NON_PARAMETER_FIELDS)


def test_every_finger_parameter_is_one_finger_config_field_and_back():
    _check_one_to_one(FINGER_PARAMETERS, _finger_path, FingerConfig,
                      FINGER_NON_PARAMETER_FIELDS)


def test_same_named_fields_hold_the_resolved_parameter_values():
    cfg = config_from_parameters(minimal(**{
        'object.material': 'custom', 'object.youngs_modulus': 2e9, 'object.poisson_ratio': 0.25,
        'object.shear_modulus': 7e8, 'contacts.f2.fingertip_material': 'custom',
        'contacts.f2.fingertip_youngs_modulus': 1e6, 'contacts.f2.fingertip_poisson_ratio': 0.45,
        'contacts.f2.fingertip_shear_modulus': 3e5, 'contacts.f2.fingertip_facing': [0, 0, 1],
        'contacts.f2.fingertip_half_angle': 1.0}))

    def value(obj, path):
        for part in path.split('.'):
            obj = getattr(obj, part)
        if isinstance(obj, Material):
            return obj.name
        return tuple(obj.tolist()) if isinstance(obj, np.ndarray) else obj

    for spec in GLOBAL_PARAMETERS:
        assert value(cfg, _global_path(spec.name)) == cfg.parameters[spec.name], spec.name
    f2 = cfg.finger('f2')
    for spec in FINGER_PARAMETERS:  # facing: a unit vector given, so stored as given
        assert value(f2, _finger_path(spec.name)) == cfg.parameters[spec.full_name('f2')], \
            spec.name


# --- integer literals and YAML number forms ------------------------------------------------

def test_integer_literals_are_accepted_for_doubles(tmp_path):
    path = write(tmp_path, """
/**:
  ros__parameters:
    fingers: [f1]
    stability_threshold: 1000
    friction_coefficient: 1
    contacts:
      f1:
        sensor_position: [0, 0.05, 0]
        sensor_orientation: [0, 0, 0, 1]
        fingertip_radii: [0.01, 0.01, 0.01]
        wrench_sign: -1
        object_radius: 1
""")
    cfg = load_config(path)
    assert cfg.stability_threshold == 1000.0 and type(cfg.stability_threshold) is float
    assert type(cfg.friction_coefficient) is float
    assert type(cfg.parameters['contacts.f1.sensor_position'][0]) is float
    assert cfg.contacts[0].wrench_sign == -1.0
    assert cfg.contacts[0].object_radius == 1.0
    np.testing.assert_array_equal(cfg.contacts[0].sensor_position, [0.0, 0.05, 0.0])


def test_yaml_exponents_and_infinities_read_as_ros_reads_them(tmp_path):
    path = write(tmp_path, """
/**:
  ros__parameters:
    fingers: [f1, f2]
    object: {material: custom, youngs_modulus: 2.5e6, poisson_ratio: 0.5, shear_modulus: 8.3e+5}
    sync_slop: 1e-3
    contacts:
      f1: {sensor_position: [0.0, 0.05, 0.0], object_radius: .inf}
      f2: {sensor_position: [0.0, -0.05, 0.0], object_radius: -.inf}
""")
    cfg = load_config(path)
    assert cfg.object_material.youngs_modulus == 2.5e6
    assert cfg.object_material.shear_modulus == 8.3e5
    assert cfg.sync_slop == 1e-3
    assert cfg.contacts[0].object_radius == math.inf
    assert cfg.contacts[1].object_radius == -math.inf


def test_numpy_and_rclpy_like_values_are_accepted():
    import array
    cfg = config_from_parameters(minimal(**{
        'contacts.f1.sensor_position': np.array([0.0, 0.05, 0.0]),
        'contacts.f2.sensor_position': array.array('d', [0.0, -0.05, 0.0]),
        'stability_threshold': np.float64(12.5),
        'tare_samples': np.int64(7),
        'partial_slip': np.bool_(False),
    }))
    assert cfg.stability_threshold == 12.5 and cfg.tare_samples == 7
    assert cfg.partial_slip is False
    np.testing.assert_array_equal(cfg.contacts[1].sensor_position, [0.0, -0.05, 0.0])


# --- every invalid value class ---------------------------------------------------------------

INVALID = [
    # bool where a number is expected
    ('stability_threshold', True),
    ('friction_coefficient', False),
    ('tare_samples', True),
    ('contacts.f1.sensor_position', [True, 0.0, 0.0]),
    ('contacts.f1.wrench_sign', True),
    # wrong types
    ('grasp_frame', 5),
    ('model', 3),
    ('fingers', 'f1'),
    ('fingers', [1, 2]),
    ('partial_slip', 'yes'),
    ('partial_slip', 1),
    ('geometric_stiffness', None),
    ('index', 1),
    ('object.material', 7),
    ('object.youngs_modulus', '2.5e6'),
    ('contacts.f1.sensor_position', 'abc'),
    ('contacts.f1.sensor_position', 0.5),
    ('contacts.f1.sensor_position', [[0.0], [0.05], [0.0]]),
    ('contacts.f1.sensor_position', np.zeros((3, 1))),
    ('contacts.f1.frame_id', None),
    ('contacts.f1.wrench_topic', 3),
    ('contacts.f1.fingertip_material', ['rubber']),
    ('tare_samples', 100.0),
    ('tare_samples', '100'),
    ('alert_clear_samples', 2.5),
    ('stability_threshold', '1000'),
    # wrong lengths
    ('contacts.f1.sensor_position', [0.0, 0.05]),
    ('contacts.f1.sensor_orientation', [0.0, 0.0, 1.0]),
    ('contacts.f1.fingertip_radii', [0.01, 0.01, 0.01, 0.01]),
    ('contacts.f1.fingertip_center', []),
    ('contacts.f1.fingertip_facing', [1.0, 0.0]),
    # NaN / infinite
    ('stability_threshold', math.nan),
    ('friction_coefficient', math.inf),
    ('contacts.f1.sensor_position', [math.nan, 0.0, 0.0]),
    ('contacts.f1.sensor_position', [math.inf, 0.0, 0.0]),
    ('contacts.f1.object_radius', math.nan),
    ('contacts.f1.fingertip_radii', [0.01, math.inf, 0.01]),
    ('max_force', 10 ** 400),
    # out of range
    ('friction_coefficient', 0.0),
    ('friction_coefficient', -0.1),
    ('characteristic_length', -0.01),
    ('min_contact_force', -1.0),
    ('stability_threshold', -1.0),
    ('slip_warning_ratio', -0.1),
    ('sync_slop', 0.0),
    ('sync_slop', -0.001),
    ('stale_timeout', 0.0005),
    ('stale_timeout', 0.0001),
    ('hertz_validity_ratio', -0.1),
    ('tare_samples', 0),
    ('wrench_filter_cutoff', -1.0),
    ('alert_clear_samples', 0),
    ('alert_hysteresis', -0.1),
    ('alert_hysteresis', 1.0),
    ('max_force', 0.0),
    ('max_torque', -1.0),
    ('marker_rate', 0.0),
    ('marker_rate', 30.5),
    ('diagnostic_period', 0.0),
    ('contacts.f1.fingertip_radii', [0.01, 0.0, 0.01]),
    ('contacts.f1.fingertip_radii', [-0.01, 0.01, 0.01]),
    ('contacts.f1.fingertip_half_angle', 0.0),
    ('contacts.f1.fingertip_half_angle', 3.5),
    ('contacts.f1.object_radius', 0.0),
    ('contacts.f1.object_radius', -0.01),
    ('contacts.f1.object_radius', -0.005),
    ('object.poisson_ratio', 0.7),
    ('object.youngs_modulus', -1.0),
    # unknown choices
    ('model', 'soft'),
    ('model', 'Paper'),
    ('normal_stiffness', 'tangential'),
    ('index', 'scaled_index'),
    ('contacts.f1.wrench_sign', 0.5),
    ('contacts.f1.wrench_sign', 0.0),
    ('contacts.f1.wrench_sign', 2),
    ('object.material', 'unobtainium'),
    ('contacts.f1.fingertip_material', 'jelly'),
    # names
    ('grasp_frame', ''),
    ('grasp_frame', '/object'),
    ('contacts.f1.wrench_topic', ''),
    ('contacts.f1.wrench_topic', 'f1 wrench'),
    ('contacts.f1.wrench_topic', '1bad/wrench'),
    ('contacts.f1.wrench_topic', '/f1/wrench/'),
    # quaternion
    ('contacts.f1.sensor_orientation', [0.0, 0.0, 0.0, 0.0]),
    ('contacts.f1.sensor_orientation', [0.0, 0.0, 0.0, 2.0]),
    ('contacts.f1.sensor_orientation', [0.0, 0.0, 0.0, 1.01]),
    ('contacts.f1.sensor_orientation', [0.5, 0.5, 0.5, 0.4]),
    # facing
    ('contacts.f1.fingertip_facing', [1e-12, 0.0, 0.0]),
]


@pytest.mark.parametrize(('name', 'value'), INVALID, ids=[f'{n}={v!r}' for n, v in INVALID])
def test_invalid_values_are_rejected_naming_the_parameter(name, value):
    raises_naming(name, minimal(**{name: value}))


@pytest.mark.parametrize(('overrides', 'parameter'), [
    ({'object.material': 'custom'}, 'object.youngs_modulus'),
    ({'object.material': 'Custom', 'object.youngs_modulus': 1e9, 'object.poisson_ratio': -1.0},
     'object.poisson_ratio'),
    ({'object.material': 'custom', 'object.youngs_modulus': 1e9, 'object.poisson_ratio': 0.3,
      'object.shear_modulus': -1.0}, 'object.shear_modulus'),
    ({'contacts.f2.fingertip_material': 'custom'}, 'contacts.f2.fingertip_youngs_modulus'),
    ({'contacts.f2.fingertip_material': 'custom', 'contacts.f2.fingertip_youngs_modulus': 1e6,
      'contacts.f2.fingertip_poisson_ratio': -1.5}, 'contacts.f2.fingertip_poisson_ratio'),
    ({'contacts.f2.fingertip_material': 'custom', 'contacts.f2.fingertip_youngs_modulus': 1e6,
      'contacts.f2.fingertip_shear_modulus': -2.0}, 'contacts.f2.fingertip_shear_modulus'),
])
def test_custom_materials_are_validated(overrides, parameter):
    raises_naming(parameter, minimal(**overrides))


def test_custom_materials_resolve():
    cfg = config_from_parameters(minimal(**{
        'object.material': 'custom', 'object.youngs_modulus': 2e9, 'object.poisson_ratio': 0.25,
        'contacts.f3.fingertip_material': 'custom',
        'contacts.f3.fingertip_youngs_modulus': 1e6, 'contacts.f3.fingertip_poisson_ratio': 0.5,
        'contacts.f3.fingertip_shear_modulus': 3e5}))
    assert cfg.object_material.shear_modulus == pytest.approx(2e9 / 2.5)
    tip = cfg.contacts[2].fingertip_material
    assert (tip.youngs_modulus, tip.poisson_ratio, tip.shear_modulus) == (1e6, 0.5, 3e5)
    # the custom fields are read only with material: custom
    cfg = config_from_parameters(minimal(**{'object.youngs_modulus': 5.0}))
    assert cfg.object_material is MATERIALS['aluminium']


@pytest.mark.parametrize(('overrides', 'parameter'), [
    ({'fingers': []}, 'fingers'),
    ({'fingers': ['f1', 'f2', 'f1']}, 'fingers'),
    ({'fingers': ['1abc']}, 'fingers'),
    ({'fingers': ['f.1']}, 'fingers'),
    ({'fingers': ['']}, 'fingers'),
    ({'fingers': ['f1', 'f2', 'f3', 'f4']}, 'contacts.f4'),
])
def test_structure_errors(overrides, parameter):
    raises_naming(parameter, minimal(**overrides))


# Names outside the spec were errors; issue #11 (bring-up): a shared `/**:` parameter file holds
# other nodes' parameters, so they are ignored and named in a warning instead.
@pytest.mark.parametrize(('name', 'value', 'reason'), [
    ('stability_treshold', 10.0, "unknown parameter (did you mean 'stability_threshold'?)"),
    ('robot_description', '<robot/>', 'unknown parameter'),
    ('other_node_param', 3, 'unknown parameter'),
    ('object.colour', 'red', "unknown parameter (did you mean 'object.poisson_ratio'?)"),
    ('object', 'aluminium', "unknown parameter (did you mean 'object.mass'?)"),
    ('contacts', {}, 'not a finger parameter (contacts.<finger>.<name>)'),
    ('contacts.f1', [0.0, 0.05, 0.0], 'not a finger parameter (contacts.<finger>.<name>)'),
    ('contacts.f1.sensor_pos', [0.0, 0.0, 0.0],
     "unknown finger parameter (did you mean 'sensor_position'?)"),
    ('contacts.f9.sensor_position', [0.0, 0.0, 0.0],
     "finger 'f9' is not listed in fingers ['f1', 'f2', 'f3']"),
    ('contacts.f1.fingertip_radius', 0.01,
     "unknown finger parameter (did you mean 'fingertip_radii'?)"),
])
def test_unknown_names_are_ignored_and_named(name, value, reason):
    cfg = config_from_parameters(minimal(**{name: value}))
    assert cfg.ignored == {name: reason}
    assert name not in cfg.parameters
    assert cfg.fingers == ('f1', 'f2', 'f3')
    assert cfg.parameters == config_from_parameters(minimal()).parameters
    warning = ignored_warning(cfg.ignored)
    assert f'{name}: {reason}' in warning and '\n' not in warning


def test_a_misspelt_required_parameter_is_named_in_the_error():
    # the ignored typo would otherwise only be logged after the error stopped the start-up
    values = minimal(**{'contacts.f2.sensor_pos': [0.0, -0.05, 0.0]})
    del values['contacts.f2.sensor_position']
    err = raises_naming('contacts.f2', values)
    assert "contacts.f2.sensor_pos: unknown finger parameter (did you mean 'sensor_position'?)" \
        in str(err)
    values['contacts.f2.fingertip_material'] = 'silicone'
    err = raises_naming('contacts.f2.sensor_position', values)
    assert '(ignored contacts.f2.sensor_pos: unknown finger parameter' in str(err)
    values = minimal(**{'contacts.f3.object_radius': 0.04})
    del values['contacts.f3.sensor_position']
    assert 'ignored' not in str(raises_naming('contacts.f3.sensor_position', values))


def test_a_block_for_a_finger_not_in_fingers_is_ignored():
    # e.g. another hand's node in the same file; it was an error before issue #11
    cfg = config_from_parameters(minimal(fingers=['f1', 'f2']))
    assert cfg.fingers == ('f1', 'f2') and len(cfg.contacts) == 2
    assert cfg.ignored == {
        'contacts.f3.sensor_position': "finger 'f3' is not listed in fingers ['f1', 'f2']"}


def test_a_typo_suggests_the_name():
    cfg = config_from_parameters(minimal(stability_treshold=10.0))
    assert "did you mean 'stability_threshold'" in ignored_warning(cfg.ignored)
    assert cfg.stability_threshold == 1000.0  # the typo does not set the parameter
    assert config_from_parameters(minimal()).ignored == {}
    assert ignored_warning({}) == ''


def test_unknown_names_do_not_hide_invalid_known_values():
    raises_naming('stability_threshold', minimal(robot_description='<robot/>',
                                                 stability_threshold=-1.0))
    raises_naming('contacts.f1.fingertip_radii', minimal(**{
        'contacts.f9.sensor_position': [0.0, 0.0, 0.0],
        'contacts.f1.fingertip_radii': [0.01, -0.01, 0.01]}))


def test_missing_block_and_missing_sensor_position():
    values = minimal()
    del values['contacts.f2.sensor_position']
    raises_naming('contacts.f2', values)
    values['contacts.f2.fingertip_material'] = 'silicone'
    raises_naming('contacts.f2.sensor_position', values)


def test_rclpy_parameters_are_ignored():
    cfg = config_from_parameters(minimal(**{
        'use_sim_time': True,
        'start_type_description_service': True,
        'qos_overrides./f1/wrench.subscription.reliability': 'reliable',
        'diagnostic_updater.period': 1.0,
    }))
    assert 'use_sim_time' not in cfg.parameters
    assert not any(k.startswith('qos_overrides') for k in cfg.parameters)


@pytest.mark.parametrize(('name', 'value'), [
    ('contacts.f1.wrench_sign', -1.0),
    ('contacts.f1.object_radius', math.inf),
    ('contacts.f1.object_radius', -math.inf),
    ('contacts.f1.object_radius', -0.0101),
    ('contacts.f1.fingertip_half_angle', math.pi),
    ('marker_rate', 30.0),
    ('alert_hysteresis', 0.0),
    ('characteristic_length', 0.0),
    ('stability_threshold', 0.0),
    ('wrench_filter_cutoff', 5.0),
    ('object.material', 'Aluminum'),
    ('contacts.f1.wrench_topic', '~/f1_wrench'),
    ('contacts.f1.wrench_topic', 'gripper/left_ft/wrench'),
    ('contacts.f1.sensor_orientation', [0.0, 0.0, 0.0, 1.0005]),
    ('fingers', ['f1', 'f2', 'f3']),
])
def test_valid_edges_are_accepted(name, value):
    config_from_parameters(minimal(**{name: value}))


# --- bounds (issue #14): every number has a stated range -----------------------------------

#: (parameter, value beyond its bound, the bound's words in the message).
BEYOND_BOUNDS = [
    ('diagnostic_period', 1e-9, 'in [0.1, 60.0]'),
    ('diagnostic_period', 3600.0, 'in [0.1, 60.0]'),
    ('tare_samples', 10 ** 20, 'in [1, 100000]'),
    ('tare_samples', 2 ** 63 - 1, 'in [1, 100000]'),
    ('alert_clear_samples', 10 ** 6, 'in [1, 100000]'),
    ('stale_timeout', 2.0 ** 63, 'in [0.001, 3600.0]'),
    ('stale_timeout', 1e300, 'in [0.001, 3600.0]'),
    ('pose_timeout', 1e-6, 'in [0.001, 3600.0]'),
    ('sync_wait_timeout', 1e9, 'in [0.0, 60.0]'),
    ('sync_slop', 2.0, 'in (0.0, 1.0]'),
    ('ferrari_canny_rate', 1e6, 'in (0.0, 100.0]'),
    ('wrench_filter_cutoff', 1e12, 'in [0.0, 10000.0]'),
    ('characteristic_length', 1e200, 'in [0.0, 10.0]'),
    ('friction_coefficient', 1e30, 'in (0.0, 10.0]'),
    ('max_force', 1e30, 'in (0.0, 1e+06]'),
    ('max_torque', 1e30, 'in (0.0, 100000.0]'),
    ('object.youngs_modulus', 1e300, 'in [0.0, 1e+13]'),
    ('object.mass', 1e9, 'in [0.0, 10000.0]'),
    ('object.inertia', [1e9, 1.0, 1.0, 0.0, 0.0, 0.0], 'element 0 must be in [-10000.0, 10000.0]'),
    ('contacts.f1.sensor_position', [1e200, 0.0, 0.0], 'element 0 must be in [-10.0, 10.0]'),
    ('contacts.f1.sensor_position', [0.0, 0.0, -10.5], 'element 2 must be in [-10.0, 10.0]'),
    ('contacts.f1.fingertip_center', [0.0, 2.0, 0.0], 'element 1 must be in [-1.0, 1.0]'),
    ('contacts.f1.fingertip_radii', [0.01, 0.01, 1.5], 'element 2 must be in (0.0, 1.0]'),
    ('contacts.f1.object_radius', 1e200, 'in [-1000.0, 1000.0]'),
    ('contacts.f1.fingertip_youngs_modulus', 1e300, 'in [0.0, 1e+13]'),
    ('contacts.f1.fingertip_facing', [1e200, 0.0, 0.0], 'in [-1000.0, 1000.0]'),
    ('contacts.f1.force_noise_std', 1e9, 'in [0.0, 1000.0]'),
    ('stability_threshold', 1e300, 'in [0.0, 1e+12]'),
]


@pytest.mark.parametrize(('name', 'value', 'bound'), BEYOND_BOUNDS,
                         ids=[f'{n}={v!r}' for n, v, _ in BEYOND_BOUNDS])
def test_values_beyond_the_bounds_are_rejected_naming_parameter_and_bound(name, value, bound):
    err = raises_naming(name, minimal(**{name: value}))
    assert bound in str(err), str(err)


@pytest.mark.parametrize(('name', 'value'), [
    ('diagnostic_period', 0.1), ('diagnostic_period', 60.0), ('tare_samples', 100_000),
    ('alert_clear_samples', 100_000), ('stale_timeout', 3600.0), ('pose_timeout', 0.001),
    ('sync_wait_timeout', 60.0), ('contacts.f1.sensor_position', [10.0, -10.0, 0.0]),
    ('contacts.f1.fingertip_radii', [1.0, 1.0, 1.0]), ('contacts.f1.object_radius', -1000.0),
    ('contacts.f1.object_radius', 1000.0), ('object.youngs_modulus', 1e13),
])
def test_the_bounds_themselves_are_accepted(name, value):
    config_from_parameters(minimal(**{name: value}))


#: Numbers whose range is not a spec bound: the quaternion is bounded by its unit norm.
UNBOUNDED_ABOVE = {'sensor_orientation'}


def test_every_number_has_a_lower_and_an_upper_bound():
    """Audit: every double, integer and double array states both bounds (or a choice list)."""
    for spec in GLOBAL_PARAMETERS + FINGER_PARAMETERS:
        if spec.param_type not in ('double', 'integer', 'double_array'):
            continue
        if spec.choices is not None or spec.name in UNBOUNDED_ABOVE:
            continue
        assert spec.minimum is not None and spec.maximum is not None, spec.name
        assert spec.constraint_text(), spec.name


def test_the_bounds_are_stated_in_the_parameter_table():
    table = parameter_table_markdown()
    row = next(line for line in table.splitlines() if line.startswith('| `diagnostic_period`'))
    assert '[in [0.1, 60.0]]' in row
    row = next(line for line in table.splitlines()
               if line.startswith('| `contacts.<finger>.sensor_position`'))
    assert 'each in [-10.0, 10.0]' in row
    row = next(line for line in table.splitlines()
               if line.startswith('| `contacts.<finger>.object_radius`'))
    assert 'in [-1000.0, 1000.0] or .inf / -.inf' in row


def test_params_command_refuses_the_issue_14_files(tmp_path):
    """``grasp-stiffness params`` goes through the same validation: exit 2, parameter named."""
    import subprocess
    import sys
    text = THREE_FINGER.read_text(encoding='utf-8')
    cases = [('diagnostic_period: 1.0', 'diagnostic_period: 1e-9', 'diagnostic_period'),
             ('tare_samples: 100', 'tare_samples: 100000000000000000000', 'tare_samples')]
    position = text.split('sensor_position: ', 1)[1].split('\n', 1)[0]
    cases.append((f'sensor_position: {position}', 'sensor_position: [1.0e200, 0.0, 0.0]',
                  'contacts.f1.sensor_position'))
    for old, new, name in cases:
        assert old in text, old
        path = write(tmp_path, text.replace(old, new, 1))
        proc = subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', 'params', str(path)],
                              capture_output=True, text=True, cwd=ROOT)
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert f'error: {name}: ' in proc.stderr and 'must be in' in proc.stderr, proc.stderr


def test_concave_limit_uses_the_largest_radius_of_curvature():
    # semi-axes (10, 10, 5) mm: largest principal radius of curvature 10^2 / 5 = 20 mm
    radii = [0.01, 0.01, 0.005]
    raises_naming('contacts.f1.object_radius', minimal(**{
        'contacts.f1.fingertip_radii': radii, 'contacts.f1.object_radius': -0.015}))
    raises_naming('contacts.f1.object_radius', minimal(**{
        'contacts.f1.fingertip_radii': radii, 'contacts.f1.object_radius': -0.02}))
    config_from_parameters(minimal(**{
        'contacts.f1.fingertip_radii': radii, 'contacts.f1.object_radius': -0.021}))


def test_stale_timeout_must_exceed_sync_slop():
    raises_naming('stale_timeout', minimal(sync_slop=0.2, stale_timeout=0.1))
    cfg = config_from_parameters(minimal(sync_slop=0.2, stale_timeout=0.2000001))
    assert cfg.sync_slop == 0.2


# --- model: paper defaults ------------------------------------------------------------------

def test_model_paper_switches_the_defaults():
    cfg = config_from_parameters(minimal(model='paper'))
    assert (cfg.normal_stiffness, cfg.partial_slip, cfg.index) == ('secant', False, 'raw')
    cfg = config_from_parameters(minimal())
    assert (cfg.normal_stiffness, cfg.partial_slip, cfg.index) == ('tangent', True, 'scaled')


def test_model_paper_explicit_settings_win():
    cfg = config_from_parameters(minimal(
        model='paper', normal_stiffness='tangent', partial_slip=True, index='scaled'))
    assert (cfg.normal_stiffness, cfg.partial_slip, cfg.index) == ('tangent', True, 'scaled')
    cfg = config_from_parameters(minimal(model='soft_finger', index='raw'))
    assert cfg.index == 'raw' and cfg.normal_stiffness == 'tangent'


def test_defaults_for_model():
    paper = defaults_for_model('paper')
    soft = defaults_for_model('soft_finger')
    assert set(paper) == {p.name for p in GLOBAL_PARAMETERS}
    assert {k for k in paper if paper[k] != soft[k]} == {
        'normal_stiffness', 'partial_slip', 'index'}
    assert (paper['normal_stiffness'], paper['partial_slip'], paper['index']) == (
        'secant', False, 'raw')
    assert soft['stability_threshold'] == 1000.0
    with pytest.raises(GraspConfigError, match='^model: '):
        defaults_for_model('bogus')


def test_finger_spec_helpers():
    specs = finger_parameters('thumb')
    assert [s.name for s in specs] == [f'contacts.thumb.{p.name}' for p in FINGER_PARAMETERS]
    assert specs[0].default == 'thumb/wrench'
    defaults = finger_defaults('thumb')
    assert defaults['contacts.thumb.wrench_topic'] == 'thumb/wrench'
    assert 'contacts.thumb.sensor_position' not in defaults
    assert parameter_spec('contacts.thumb.fingertip_radii').name == 'fingertip_radii'
    assert parameter_spec('object.material').name == 'object.material'
    assert parameter_spec('contacts.thumb') is None
    assert parameter_spec('nope') is None


# --- resolved geometry ----------------------------------------------------------------------

@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1))
def test_sensor_rotation_matches_scipy(q):
    q = np.asarray(q) / np.linalg.norm(q)
    cfg = config_from_parameters(minimal(**{'contacts.f1.sensor_orientation': q.tolist()}))
    f1 = cfg.contacts[0]
    np.testing.assert_allclose(f1.sensor_rotation, Rotation.from_quat(q).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(f1.sensor_orientation), 1.0, rtol=1e-15)


def test_quaternion_within_tolerance_is_normalised():
    cfg = config_from_parameters(minimal(**{
        'contacts.f1.sensor_orientation': [0.0, 0.0, 0.0, 1.0009]}))
    np.testing.assert_allclose(cfg.contacts[0].sensor_orientation, [0.0, 0.0, 0.0, 1.0])


def test_rotation_convention_is_sensor_to_grasp():
    # 90 deg about z: sensor x is grasp y
    s = math.sqrt(0.5)
    cfg = config_from_parameters(minimal(**{'contacts.f1.sensor_orientation': [0, 0, s, s]}))
    np.testing.assert_allclose(cfg.contacts[0].sensor_rotation @ [1.0, 0.0, 0.0],
                               [0.0, 1.0, 0.0], atol=1e-15)


def test_automatic_facing_points_from_the_fingertip_centre_to_the_grasp_origin():
    s = math.sqrt(0.5)
    cfg = config_from_parameters(minimal(**{
        # sensor at (0.1, 0, 0), rotated 90 deg about z (sensor x = grasp y, sensor y = -grasp x)
        'contacts.f1.sensor_position': [0.1, 0.0, 0.0],
        'contacts.f1.sensor_orientation': [0.0, 0.0, s, s],
        'contacts.f1.fingertip_center': [0.0, 0.0, 0.03],
    }))
    # grasp origin in the sensor frame: (0, 0.1, 0); minus the centre (0, 0, 0.03)
    expected = np.array([0.0, 0.1, -0.03]) / math.hypot(0.1, 0.03)
    np.testing.assert_allclose(cfg.contacts[0].facing, expected, atol=1e-12)
    assert cfg.contacts[0].facing_auto


def test_degenerate_automatic_facing_falls_back_to_plus_z():
    cfg = config_from_parameters(minimal(**{'contacts.f1.sensor_position': [0.0, 0.0, 0.0]}))
    np.testing.assert_array_equal(cfg.contacts[0].facing, [0.0, 0.0, 1.0])


def test_explicit_facing_is_normalised():
    cfg = config_from_parameters(minimal(**{'contacts.f1.fingertip_facing': [0.0, 0.0, -2]}))
    np.testing.assert_array_equal(cfg.contacts[0].facing, [0.0, 0.0, -1.0])
    assert not cfg.contacts[0].facing_auto


def test_contacts_follow_the_fingers_order_and_topics_default_relative():
    values = minimal(fingers=['f3', 'f1', 'f2'])
    cfg = config_from_parameters(values)
    assert [c.name for c in cfg.contacts] == ['f3', 'f1', 'f2']
    assert cfg.finger('f1').wrench_topic == 'f1/wrench'
    with pytest.raises(KeyError):
        cfg.finger('f4')


def test_resolved_config_is_immutable():
    cfg = config_from_parameters(minimal())
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.stability_threshold = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.contacts[0].object_radius = 1.0  # type: ignore[misc]
    for array in (cfg.contacts[0].sensor_position, cfg.contacts[0].sensor_rotation,
                  cfg.contacts[0].facing):
        with pytest.raises(ValueError):
            array[0] = 1.0


def test_parameters_round_trip_and_runtime_changes():
    cfg = config_from_parameters(minimal(model='paper'))
    again = config_from_parameters(cfg.parameters)
    assert again.parameters == cfg.parameters
    assert again.normal_stiffness == 'secant'
    changed = cfg.with_changes({'stability_threshold': 5, 'contacts.f2.sensor_position':
                                [0.0, -0.06, 0.0]})
    assert changed.stability_threshold == 5.0 and cfg.stability_threshold == 1000.0
    np.testing.assert_array_equal(changed.finger('f2').sensor_position, [0.0, -0.06, 0.0])
    with pytest.raises(GraspConfigError, match='^friction_coefficient: '):
        cfg.with_changes({'friction_coefficient': -1.0})
    with pytest.raises(GraspConfigError, match='^grasp_frame: .*read-only'):
        cfg.with_changes({'grasp_frame': 'other'})
    with pytest.raises(GraspConfigError, match='^contacts.f1.wrench_topic: .*read-only'):
        cfg.with_changes({'contacts.f1.wrench_topic': '/x'})
    assert cfg.with_changes({'grasp_frame': 'object', 'fingers': ['f1', 'f2', 'f3']}).fingers \
        == ('f1', 'f2', 'f3')


# --- YAML files -----------------------------------------------------------------------------

BODY = """
    fingers: [f1]
    contacts:
      f1:
        sensor_position: [0.0, 0.05, 0.0]
"""


@pytest.mark.parametrize('key', ['/**', 'grasp_monitor', '/grasp_monitor', 'my_monitor'])
def test_yaml_top_key_forms(tmp_path, key):
    path = write(tmp_path, f'{key}:\n  ros__parameters:{BODY}')
    assert load_config(path).fingers == ('f1',)


def test_yaml_namespaced_node_key(tmp_path):
    path = write(tmp_path, '/robot:\n  grasp_monitor:\n    ros__parameters:' + BODY.replace(
        '\n    ', '\n      '))
    assert load_parameters(path)['fingers'] == ['f1']


def test_yaml_several_blocks_merge_wildcard_and_this_node(tmp_path):
    path = write(tmp_path, f"""
/**:
  ros__parameters:{BODY}
    stability_threshold: 1.0
grasp_monitor:
  ros__parameters:
    stability_threshold: 2.0
other_node:
  ros__parameters:
    stability_threshold: 3.0
""")
    assert load_config(path).stability_threshold == 2.0
    params = load_parameters(path, node_name='other_node')
    assert params['stability_threshold'] == 3.0


@pytest.mark.parametrize(('text', 'fragment'), [
    ('', 'empty'),
    ('- a\n- b\n', 'expected a top key'),
    ('/**:\n  grasp_frame: object\n', "does not hold 'ros__parameters'"),
    ('/**:\n  ros__parameters: [1, 2]\n', 'must be a mapping'),
    ('/**:\n  ros__parameters:\n    a: [1, 2\n', 'not valid YAML'),
    ('/**:\n  ros__parameters:\n\ta: 1\n', 'not valid YAML'),
    ('/**:\n  ros__parameters:\n    a: 1\n    a: 2\n', 'duplicate key'),
    ('/**:\n  ros__parameters: {}\n  extra: 1\n', 'unexpected keys'),
    ('a:\n  ros__parameters: {}\nb:\n  ros__parameters: {}\n', 'no block'),
])
def test_yaml_errors_name_the_file(tmp_path, text, fragment):
    path = write(tmp_path, text)
    with pytest.raises(GraspConfigError) as info:
        load_parameters(path)
    assert info.value.parameter == str(path)
    assert fragment in str(info.value)


def test_yaml_error_reports_the_line(tmp_path):
    path = write(tmp_path, '/**:\n  ros__parameters:\n    a: [1, 2\n    b: 3\n')
    with pytest.raises(GraspConfigError, match='line [0-9]+'):
        load_parameters(path)


def test_unreadable_file(tmp_path):
    missing = tmp_path / 'nope.yaml'
    with pytest.raises(GraspConfigError, match='cannot read') as info:
        load_config(missing)
    assert info.value.parameter == str(missing)
    directory = tmp_path / 'dir.yaml'
    directory.mkdir()
    with pytest.raises(GraspConfigError, match='cannot read'):
        load_parameters(directory)


def test_load_config_errors_name_the_parameter_and_mention_the_file(tmp_path):
    path = write(tmp_path, '/**:\n  ros__parameters:' + BODY + '    friction_coefficient: 0\n')
    with pytest.raises(GraspConfigError) as info:
        load_config(path)
    assert info.value.parameter == 'friction_coefficient'
    assert str(info.value).startswith('friction_coefficient: ')
    assert str(path) in str(info.value)


SHARED_FILE = """\
/**:
  ros__parameters:
    robot_description: '<robot/>'
    other_node_param: 3
    stability_treshold: 5.0
    fingers: [f1]
    contacts:
      f1:
        sensor_position: [0.0, 0.05, 0.0]
      f2:
        sensor_position: [0.0, -0.05, 0.0]
"""


def test_load_config_warns_about_other_nodes_parameters(tmp_path, caplog):
    path = write(tmp_path, SHARED_FILE)
    with caplog.at_level('WARNING', logger='grasp_stiffness_ros.core.param_file'):
        cfg = load_config(path)
    assert cfg.fingers == ('f1',) and cfg.stability_threshold == 1000.0
    assert list(cfg.ignored) == ['robot_description', 'other_node_param', 'stability_treshold',
                                 'contacts.f2.sensor_position']
    records = [r for r in caplog.records if r.name == 'grasp_stiffness_ros.core.param_file']
    assert len(records) == 1 and records[0].levelname == 'WARNING'
    message = records[0].getMessage()
    assert message.startswith(f'{path}: ')
    for name in cfg.ignored:
        assert name in message
    assert "did you mean 'stability_threshold'" in message
    assert "finger 'f2' is not listed in fingers ['f1']" in message


def test_load_config_is_quiet_without_unknown_names(caplog):
    with caplog.at_level('WARNING'):
        cfg = load_config(THREE_FINGER)
    assert cfg.ignored == {} and not caplog.records


def test_flatten_parameters():
    assert flatten_parameters({'a': 1, 'object': {'material': 'x', 'deep': {'k': [1]}}}) == {
        'a': 1, 'object.material': 'x', 'object.deep.k': [1]}
    with pytest.raises(GraspConfigError):
        flatten_parameters({1: 'x'})


# --- the example configs --------------------------------------------------------------------

def _all_names(fingers):
    names = {p.name for p in GLOBAL_PARAMETERS}
    for f in fingers:
        names |= {p.full_name(f) for p in FINGER_PARAMETERS}
    return names


def _raw_ros_parameters(path):
    tree = yaml.safe_load(path.read_text(encoding='utf-8'))
    return flatten_parameters(tree['/**']['ros__parameters'])


@pytest.mark.parametrize('path', [THREE_FINGER, TWO_FINGER], ids=['three', 'two'])
def test_example_configs_set_every_parameter_in_ros_compatible_form(path):
    params = load_parameters(path)
    assert set(params) == _all_names(params['fingers'])
    # rcl rejects lists that mix integers and doubles and types `1000` as an integer, so every
    # double (and every element of a double array) is written as a float literal.
    raw = _raw_ros_parameters(path)
    for name, value in raw.items():
        spec = parameter_spec(name)
        if spec.param_type == 'double':
            assert type(value) is float, name
        elif spec.param_type == 'double_array':
            assert all(type(v) is float for v in value), name
        elif spec.param_type == 'integer':
            assert type(value) is int, name


def test_three_finger_paper_config_is_the_papers_grasp():
    cfg = load_config(THREE_FINGER)
    assert cfg.fingers == ('f1', 'f2', 'f3')
    assert cfg.object_material is MATERIALS['aluminium']
    d, r1 = 0.04, 0.01
    for c, t in zip(cfg.contacts, (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)):
        u = np.array([math.sin(t), 0.0, -math.cos(t)])
        assert c.wrench_topic == f'{c.name}/wrench' and c.wrench_sign == 1.0
        assert c.fingertip_material is MATERIALS['rubber']
        np.testing.assert_array_equal(c.fingertip_radii, [r1] * 3)
        np.testing.assert_array_equal(c.fingertip_center, [0.0, 0.0, 0.0])
        assert c.object_radius == d
        np.testing.assert_allclose(c.sensor_position, (d + r1) * u, atol=1e-12)
        # sensor z points from the fingertip centre to the object centre, y is the grasp y
        np.testing.assert_allclose(c.sensor_rotation[:, 2], -u, atol=1e-12)
        np.testing.assert_allclose(c.sensor_rotation[:, 1], [0.0, 1.0, 0.0], atol=1e-12)
        # the contact is the fingertip's +z pole, at d u
        pole = c.sensor_rotation @ np.array([0.0, 0.0, r1]) + c.sensor_position
        np.testing.assert_allclose(pole, d * u, atol=1e-12)
        np.testing.assert_allclose(c.facing, [0.0, 0.0, 1.0], atol=1e-12)


def test_two_finger_config_is_an_antipodal_pinch():
    cfg = load_config(TWO_FINGER)
    assert cfg.fingers == ('left', 'right')
    for c, side in zip(cfg.contacts, (1.0, -1.0)):
        axis = np.array([0.0, side, 0.0])
        pole = c.sensor_rotation @ (c.fingertip_center + [0.0, 0.0, c.fingertip_radii[2]]) \
            + c.sensor_position
        np.testing.assert_allclose(pole, c.object_radius * axis, atol=1e-12)
        np.testing.assert_allclose(c.sensor_rotation[:, 2], -axis, atol=1e-12)
        np.testing.assert_allclose(c.facing, [0.0, 0.0, 1.0], atol=1e-12)


def _hertz(p, r1, r2, tip, obj):
    """Give independent closed forms of a, tangent kt0, k_tau0 (contact_mechanics §1.2-§1.5)."""
    rc = 1.0 / (1.0 / r1 + 1.0 / r2)
    estar = 1.0 / ((1 - tip.poisson_ratio ** 2) / tip.youngs_modulus
                   + (1 - obj.poisson_ratio ** 2) / obj.youngs_modulus)
    a = (3 * p * rc / (4 * estar)) ** (1 / 3)
    s = (2 - tip.poisson_ratio) / tip.shear_modulus + (2 - obj.poisson_ratio) / obj.shear_modulus
    gstar = 1.0 / (1.0 / tip.shear_modulus + 1.0 / obj.shear_modulus)
    return a, 8 * a / s, 16 / 3 * gstar * a ** 3


def test_three_finger_threshold_fits_the_grasp():
    # symmetric grasp, scaled index = (3/2)(kt d^2 + k_tau) / L^2
    # (docs/contact_mechanics.md §4.3, §4.6)
    cfg = load_config(THREE_FINGER)
    c = cfg.contacts[0]
    d = float(np.linalg.norm(c.sensor_position)) - c.fingertip_radii[0]
    length = cfg.characteristic_length

    def index(p):
        _, kt, ktau = _hertz(p, c.fingertip_radii[0], c.object_radius, c.fingertip_material,
                             cfg.object_material)
        return 1.5 * (kt * d ** 2 + ktau) / length ** 2

    assert index(5.0) == pytest.approx(13849, rel=1e-3)  # docs/contact_mechanics.md §4.6
    clear = cfg.stability_threshold * (1 + cfg.alert_hysteresis)
    assert index(1.0) < cfg.stability_threshold        # a 1 N squeeze is unstable
    assert index(5.0) > 1.3 * clear                    # a healthy squeeze clears with margin
    assert index(cfg.min_contact_force) < cfg.stability_threshold


def test_two_finger_threshold_fits_the_pinch():
    # two antipodal contacts: rotation about the pinch axis only by torsion, 2 k_tau / L^2
    cfg = load_config(TWO_FINGER)
    c = cfg.contacts[0]
    r = c.fingertip_radii
    r1 = r[0] * r[1] / r[2]  # principal radii a^2/c at the pole of the c axis (a = b)
    length = cfg.characteristic_length

    def index(p):
        _, kt, ktau = _hertz(p, r1, c.object_radius, c.fingertip_material, cfg.object_material)
        return min(2 * ktau / length ** 2, 2 * kt)

    assert index(5.0) == pytest.approx(22.06 * 5, rel=0.01)
    clear = cfg.stability_threshold * (1 + cfg.alert_hysteresis)
    assert index(1.0) < cfg.stability_threshold
    assert index(5.0) > 1.3 * clear
    three = load_config(THREE_FINGER)
    assert cfg.stability_threshold < three.stability_threshold / 50


# --- documentation ----------------------------------------------------------------------------

def test_parameter_table_markdown():
    table = parameter_table_markdown()
    lines = table.strip().splitlines()
    assert lines[0] == '| name | type | default | unit | read-only | description |'
    rows = lines[2:]
    assert len(rows) == len(GLOBAL_PARAMETERS) + len(FINGER_PARAMETERS)
    for row, spec in zip(rows, list(GLOBAL_PARAMETERS) + list(FINGER_PARAMETERS)):
        cells = row.replace('\\|', '').split('|')[1:-1]
        assert len(cells) == 6, row
        assert spec.name in cells[0]
        assert cells[1].strip() == spec.param_type
        assert cells[4].strip() == ('yes' if spec.read_only else 'no')
    assert '`contacts.<finger>.fingertip_radii`' in table
    assert '(paper: `secant`)' in table
