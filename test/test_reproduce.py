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
The paper's experiments (``grasp-stiffness reproduce``): the documented results hold.

Case A (Fig. 12): concave > flat > convex and growth with the force (soft finger); the spectra
equal the closed forms of docs/contact_mechanics.md §4.2-4.3; the literal eq. (20) is singular.
Case B (Fig. 14): with equal forces the area [28] and lambda_min agree in rank (Spearman >= 0.9)
and the symmetric grasp is the maximum of both in every group, for several seeds; with eq. (20) the
correlation is undefined (None). Fig. 9: the check values of docs/contact_mechanics.md §1.7.
"""
from __future__ import annotations

import argparse
import json
import math
import time

from grasp_stiffness_ros.reproduce import case_a, case_b, fig9
from grasp_stiffness_ros.reproduce.cli import add_reproduce_arguments, run_reproduce
from grasp_stiffness_ros.reproduce.common import (
    great_circle_contacts, spectrum_error, SYMMETRIC_ANGLES)
import numpy as np
import pytest

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
DESIGN_GROUP_KEYS = ('spearman', 'kendall', 'symmetric_max_area', 'symmetric_max_index')


@pytest.fixture(scope='module')
def case_a_data():
    return case_a.compute()


def _loaded():
    return case_a.FORCES > 0.0


# --- Case A ------------------------------------------------------------------------------------

@pytest.mark.parametrize('kind', case_a.KINDS)
@pytest.mark.parametrize('index', ('raw', 'scaled'))
def test_case_a_concave_flat_convex_and_growth(case_a_data, kind, index):
    lam = {name: case_a_data[name]['soft_finger'][kind][index][:, 0]
           for name, _ in case_a.CURVATURES}
    loaded = _loaded()
    assert np.all(lam['concave'][loaded] > lam['flat'][loaded])
    assert np.all(lam['flat'][loaded] > lam['convex'][loaded])
    for values in lam.values():
        assert np.all(np.diff(values) > 0.0)
        assert values[0] == 0.0  # P = 0: no stiffness (pitfall 15)


@pytest.mark.parametrize('model', case_a.MODELS)
def test_case_a_closed_form_spectrum(case_a_data, model):
    for name, _ in case_a.CURVATURES:
        for kind in case_a.KINDS:
            r = case_a_data[name][model][kind]
            assert spectrum_error(r['raw'], r['raw_closed']) < 1e-9
            assert spectrum_error(r['scaled'], r['scaled_closed']) < 1e-9


def test_case_a_matches_the_printed_spectrum_at_5N(case_a_data):
    i5 = int(np.argmin(np.abs(case_a.FORCES - 5.0)))
    got = case_a_data['convex']['soft_finger']['tangent']['raw'][i5]
    expected = np.array([22.16, 22.16, 44.20, 27623.0, 34612.0, 34612.0])
    np.testing.assert_allclose(got, expected, rtol=2e-4)


def test_case_a_paper_model_is_singular(case_a_data):
    for name, _ in case_a.CURVATURES:
        for kind in case_a.KINDS:
            for index in ('raw', 'scaled'):
                w = case_a_data[name]['paper'][kind][index]
                assert np.all(np.abs(w[:, 0]) <= 1e-9 * w[:, -1])
                assert np.all(w[_loaded(), -1] > 0.0)


def test_case_a_soft_finger_lambda_min_does_not_depend_on_kn(case_a_data):
    for name, _ in case_a.CURVATURES:
        for index in ('raw', 'scaled'):
            tangent = case_a_data[name]['soft_finger']['tangent'][index][:, 0]
            secant = case_a_data[name]['soft_finger']['secant'][index][:, 0]
            np.testing.assert_allclose(tangent, secant, rtol=1e-9, atol=0.0)


def test_case_a_summary():
    summary = case_a.run()
    assert summary['ordering_concave_flat_convex']['soft_finger']['tangent'] == {
        'raw': True, 'scaled': True}
    assert summary['paper_model_lambda_min_max_rel'] < 1e-9
    assert summary['check_5N_convex']['ok']
    shift = summary['reference_shift']
    assert shift['ok']
    assert shift['y']['relative_change'] == pytest.approx(-0.262, abs=0.002)
    assert shift['y']['k_rot'] == pytest.approx(shift['centre']['k_rot'], rel=1e-9)
    geo = summary['with_geometric_stiffness']['convex']['paper']
    assert geo['raw_lambda_min'] == pytest.approx(-600.0, rel=1e-9)


def test_eq18_euler_angles_lose_a_contact_of_the_symmetric_grasp():
    check = case_a.euler_eq18_check()
    # contact 1 (t = pi/2, n = (-1, 0, 0)): atan(0 / -1) = 0 instead of pi, normal flipped
    assert check['wrong_frames'] == 1
    assert check['contacts'][0]['normal_error_deg'] == pytest.approx(180.0)


def test_contact_frames_are_proper_rotations():
    R, p = great_circle_contacts(SYMMETRIC_ANGLES)
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-15)
    np.testing.assert_allclose(p[0], [0.04, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(R[:, :, 1], np.tile([0.0, 1.0, 0.0], (3, 1)), atol=1e-15)
    np.testing.assert_allclose(R[:, :, 2], -p / 0.04, atol=1e-15)  # z towards the centre


# --- Case B ------------------------------------------------------------------------------------

@pytest.mark.parametrize('seed', (0, 1, 2))
def test_case_b_equal_forces_rank_agreement(seed):
    result = case_b.compute(seed, variants=('equal_forces',))['equal_forces']
    assert len(result['groups']) == 6
    for group in result['groups']:
        assert group['n'] == 31
        assert group['spearman'] >= 0.9, group['spearman']
        assert group['symmetric_max_area'] is True
        assert group['symmetric_max_index'] is True
        assert group['area_normalised'][0] == 1.0
        assert group['index_normalised'][0] == 1.0


def test_case_b_paper_model_correlation_is_undefined():
    result = case_b.compute(0, variants=('paper_model',))
    values, _ = result['_values']['paper_model']
    assert np.all(np.abs(values['raw']) <= 1e-9 * values['raw_max'])
    assert np.all(np.abs(values['scaled']) <= 1e-9 * values['scaled_max'])
    summary = result['paper_model']
    assert summary['spearman_min'] is None and summary['kendall_min'] is None
    for group in summary['groups']:
        assert group['spearman'] is None
        assert group['kendall'] is None
        assert group['symmetric_max_index'] is None
        assert group['raw']['spearman'] is None


def test_case_b_variants_exclude_what_they_say():
    result = case_b.compute(0, variants=('equilibrium', 'no_overlap', 'equilibrium_no_overlap'))
    theta = result['theta']
    held = result['_forces']['held']
    overlap = case_b.fingertips_overlap(theta)
    for name, keep in (('equilibrium', held), ('no_overlap', ~overlap),
                       ('equilibrium_no_overlap', held & ~overlap)):
        groups = result[name]['groups']
        assert [g['n'] for g in groups] == list(keep.sum(axis=1))
        for g in groups:
            assert g['configuration'][0] == 1  # the symmetric grasp is always kept
            assert all(k in g for k in DESIGN_GROUP_KEYS)
    assert held[:, 0].all() and not overlap[:, 0].any()


def test_equilibrium_forces_balance_the_object():
    theta = case_b.draw_configurations(3).reshape(-1, 3)
    eq = case_b.equilibrium_forces(theta)
    held = eq['held']
    assert 0 < held.sum() < held.size
    R, p = great_circle_contacts(theta[held])
    f = eq['P'][held][..., None] * R[..., :, 2] + eq['Q'][held][..., None] * R[..., :, 0]
    wrench = np.concatenate([f.sum(axis=1), np.cross(p, f).sum(axis=1)], axis=-1)
    assert np.max(np.abs(wrench)) < 1e-9
    np.testing.assert_allclose(eq['P'][held].sum(axis=1), 15.0)
    assert np.all(np.abs(eq['Q'][held]) <= 0.8 * eq['P'][held] * (1.0 + 1e-9))
    assert np.all(eq['P'][held] >= 0.2 * (1.0 - 1e-6))
    assert np.all(np.isinf(eq['friction_use'][~held]))


def test_equilibrium_forces_known_cases():
    cases = np.array([SYMMETRIC_ANGLES,                         # frictionless equilibrium
                      np.radians([0.0, 10.0, 20.0]),            # all in a 20 deg arc: no hold
                      np.radians([0.0, 150.0, 170.0])])         # centre outside: needs friction
    eq = case_b.equilibrium_forces(cases)
    assert eq['held'].tolist() == [True, False, True]
    np.testing.assert_allclose(eq['P'][0], [5.0, 5.0, 5.0], rtol=1e-9)
    assert eq['friction_use'][0] < 1e-9
    assert 0.0 < eq['friction_use'][2] < 1.0


def test_equilibrium_least_friction_use_matches_linprog():
    linprog = pytest.importorskip('scipy.optimize').linprog
    theta = case_b.draw_configurations(0)[0]           # one group: symmetric + 30 random
    eq = case_b.equilibrium_forces(theta)
    for k, t in enumerate(theta):
        s, c = np.sin(t), np.cos(t)
        A_eq = np.zeros((4, 6))
        A_eq[0, :3], A_eq[0, 3:] = -s, c                # x components of P z_i and Q x_i
        A_eq[1, :3], A_eq[1, 3:] = c, s                 # z components
        A_eq[2, 3:] = 1.0
        A_eq[3, :3] = 1.0
        b_eq = np.array([0.0, 0.0, 0.0, 15.0])

        def feasible(use):
            A = np.zeros((6, 6))
            for i in range(3):
                A[2 * i, 3 + i], A[2 * i, i] = 1.0, -use * 0.8
                A[2 * i + 1, 3 + i], A[2 * i + 1, i] = -1.0, -use * 0.8
            res = linprog(np.zeros(6), A_ub=A, b_ub=np.zeros(6), A_eq=A_eq, b_eq=b_eq,
                          bounds=[(0.2, None)] * 3 + [(None, None)] * 3, method='highs')
            return res.status == 0

        if eq['held'][k]:
            use = eq['friction_use'][k]
            assert feasible(use * (1.0 + 1e-6) + 1e-9)
            assert use < 1e-6 or not feasible(use * (1.0 - 1e-4))
        else:
            assert not feasible(1.0)


def test_fingertips_overlap():
    angles = np.radians([[0.0, 20.0, 180.0], [0.0, 30.0, 180.0], [350.0, 5.0, 180.0]])
    # centres 50 mm from the centre: 20 deg apart -> 17.4 mm < 20 mm; 30 deg -> 25.9 mm
    assert case_b.fingertips_overlap(angles).tolist() == [True, False, True]


def test_correlations_refuse_a_singular_index():
    out = case_b.correlations([1.0, 0.5, 0.2], [1e-13, -2e-13, 3e-14], [1e4, 1e4, 1e4])
    assert out['spearman'] is None and out['kendall'] is None
    out = case_b.correlations([1.0, 0.5, 0.2], [3.0, 2.0, 1.0], [1e4, 1e4, 1e4])
    assert out['spearman'] == pytest.approx(1.0) and out['kendall'] == pytest.approx(1.0)


# --- Fig. 9 ------------------------------------------------------------------------------------

def test_fig9_check_values_and_torsion_finding():
    summary = fig9.run()
    bad = [row for row in summary['check_values'] if not row['ok']]
    assert not bad
    torsion = summary['ktau_independent_of_object_modulus']
    assert torsion['max_relative_spread_across_materials'] < 1e-3
    assert torsion['max_relative_error_vs_4_Gstar_over_Estar_P_Rc'] < 1e-12
    assert summary['tangent_over_secant']['max_abs_deviation'] < 1e-12
    claims = summary['paper_claims']
    assert claims['all_coefficients_increase_with_force']
    assert all(claims['concave_stiffer_than_convex'].values())
    assert claims['increase_with_object_modulus']['kn_tangent']
    assert not claims['increase_with_object_modulus']['ktau0']


# --- command line ------------------------------------------------------------------------------

def _parse(argv):
    parser = argparse.ArgumentParser()
    add_reproduce_arguments(parser)
    return parser.parse_args(argv)


def _no_nan(text):
    def reject(token):
        raise AssertionError(f'non-JSON constant {token} in summary.json')
    return json.loads(text, parse_constant=reject)


def test_cli_writes_summary_and_plots(tmp_path, capsys):
    out = tmp_path / 'new' / 'dir'
    for name in ('fig9', 'case-a', 'case-b'):
        start = time.perf_counter()
        assert run_reproduce(_parse([name, '--out', str(out), '--seed', '1'])) == 0
        assert time.perf_counter() - start < 60.0  # "runs in seconds"; a generous bound
    summary = _no_nan((out / 'summary.json').read_text())
    assert set(summary) == {'fig9', 'case_a', 'case_b'}  # merged across the three runs
    case_b_summary = summary['case_b']
    assert case_b_summary['seed'] == 1
    assert len(case_b_summary['groups']) == 6
    for group in case_b_summary['groups']:
        for key in DESIGN_GROUP_KEYS:
            assert key in group
    for group in case_b_summary['paper_model']['groups']:
        assert group['spearman'] is None
    assert 'ordering_concave_flat_convex' in summary['case_a']
    assert 'paper_model_lambda_min_max_abs' in summary['case_a']
    names = (summary['fig9']['figure'], *summary['case_a']['figures'],
             *case_b_summary['figures'])
    for name in names:
        data = (out / name).read_bytes()
        assert data.startswith(PNG_SIGNATURE)
        assert len(data) < 200_000
    text = capsys.readouterr().out
    assert 'case-b (seed 1)' in text and 'wrote' in text


def test_cli_all_matches_the_experiments(tmp_path):
    assert run_reproduce(_parse(['all', '--out', str(tmp_path)])) == 0
    summary = _no_nan((tmp_path / 'summary.json').read_text())
    assert summary['case_b']['seed'] == 0
    assert summary['case_b']['spearman_min'] >= 0.9
    assert summary['case_a']['curvatures']['convex']['soft_finger']['tangent'][
        'raw_at_5N'] == pytest.approx(22.158, rel=1e-4)
    assert summary['fig9']['check_values_all_ok'] is True
    assert all(math.isfinite(v) for v in summary['case_a']['force_N'])


def test_cli_rejects_an_unusable_out(tmp_path, capsys):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    assert run_reproduce(_parse(['fig9', '--out', str(blocker / 'sub')])) == 2
    assert 'cannot create --out' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _parse(['fig10', '--out', str(tmp_path)])


def test_top_level_command(tmp_path):
    from grasp_stiffness_ros import cli
    parser = cli.build_parser()
    args = parser.parse_args(['reproduce', 'fig9', '--out', str(tmp_path)])
    assert args.experiment == 'fig9' and args.seed == 0
    assert cli.main(['reproduce', 'fig9', '--out', str(tmp_path)]) == 0
    assert 'fig9' in _no_nan((tmp_path / 'summary.json').read_text())
