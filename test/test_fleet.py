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
grasp-stiffness analyze-many: serial, local processes and a Dask cluster give one table.

Bad bags become partial / failed rows without stopping the others; rows equal summary.json.
A fleet stopped by SIGTERM or Ctrl-C writes fleet.csv.partial (``interrupted`` rows), never
fleet.csv.
"""
import csv
import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

from grasp_stiffness_ros.bag import fleet
from grasp_stiffness_ros.bag.analyze import analyze
import pytest

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / 'bags'
COLUMNS = ['bag', 'name', 'status', 'error', 'samples', 'duration_s', 'index_min',
           'index_median', 'index_max', 'alerts_raised', 'rejected']


def cli(*args):
    return subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


def read_table(path):
    with open(path, newline='') as fh:
        reader = csv.DictReader(fh)
        assert reader.fieldnames == COLUMNS
        return list(reader)


def expected_row(summary):
    """Count the fleet.csv values of one summary.json here, independently of fleet.py."""
    raised = [ev for ev in summary['alerts'] if ev['event'] == 'raised']
    cleared = [ev for ev in summary['alerts'] if ev['event'] == 'cleared']
    assert len(raised) + len(cleared) == len(summary['alerts'])
    return {'samples': summary['samples'], 'duration_s': summary['duration_s'],
            'index_min': summary['index']['min'], 'index_median': summary['index']['median'],
            'index_max': summary['index']['max'], 'alerts_raised': len(raised),
            'rejected': sum(summary['rejected'].values())}


def parsed(row):
    """Numbers of a fleet.csv row as Python values."""
    return {'samples': int(row['samples']), 'duration_s': float(row['duration_s']),
            'index_min': float(row['index_min']), 'index_median': float(row['index_median']),
            'index_max': float(row['index_max']), 'alerts_raised': int(row['alerts_raised']),
            'rejected': int(row['rejected'])}


@pytest.fixture(scope='module')
def bagset(tmp_path_factory):
    """Two good bags, a truncated copy (same name), a bag without params, a non-bag file."""
    tmp = tmp_path_factory.mktemp('bagset')
    cut = tmp / 'cut' / 'three_finger_hold'
    shutil.copytree(BAGS / 'three_finger_hold', cut)
    mcap = cut / 'three_finger_hold.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(len(data) * 0.6)])  # mid-chunk: the reader keeps the prefix
    lone = tmp / 'lone'
    lone.mkdir()
    for name in ('metadata.yaml', 'two_finger_pinch.mcap'):
        shutil.copy(BAGS / 'two_finger_pinch' / name, lone / name)
    notes = tmp / 'notes.txt'
    notes.write_text('not a bag\n')
    return [BAGS / 'three_finger_hold', BAGS / 'two_finger_pinch', cut, lone, notes]


@pytest.fixture(scope='module')
def dask_address(request):
    """Start a real 2-process Dask cluster for this module; close it at the end."""
    distributed = pytest.importorskip('dask.distributed')
    cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                       dashboard_address=None)
    request.addfinalizer(cluster.close)
    return cluster.scheduler_address


@pytest.fixture(scope='module')
def tables(bagset, dask_address, tmp_path_factory):
    """fleet.csv of the bag set run serially, with --jobs 2 and on the Dask cluster."""
    tmp = tmp_path_factory.mktemp('fleet')
    out = {}
    for label, extra in (('serial', ['--jobs', '1']), ('jobs2', ['--jobs', '2']),
                         ('dask', ['--scheduler', dask_address])):
        r = cli('analyze-many', *bagset, '--out', tmp / label, '--quiet', *extra)
        assert r.returncode == 1, r.stderr
        out[label] = (tmp / label, read_table(tmp / label / 'fleet.csv'))
    return out


def test_serial_jobs_and_dask_tables_are_equal(tables):
    serial = tables['serial'][1]
    assert len(serial) == 5
    assert tables['jobs2'][1] == serial
    assert tables['dask'][1] == serial


def test_rows_status_names_and_errors(bagset, tables):
    rows = tables['serial'][1]
    assert [r['bag'] for r in rows] == [str(b) for b in bagset]
    assert [r['name'] for r in rows] == ['three_finger_hold', 'two_finger_pinch',
                                         'three_finger_hold-2', 'lone', 'notes']
    assert [r['status'] for r in rows] == ['ok', 'ok', 'partial', 'failed', 'failed']
    assert rows[0]['error'] == rows[1]['error'] == ''
    assert 'three_finger_hold.mcap' in rows[2]['error']
    assert 'params' in rows[3]['error']
    assert 'not a bag' in rows[4]['error']
    for row in rows[3:]:
        assert all(row[c] == '' for c in COLUMNS[4:])


def test_rows_equal_summary_json_and_a_separate_analyze(bagset, tables, tmp_path):
    out, rows = tables['serial']
    for bag, row in list(zip(bagset, rows))[:3]:
        summary = json.loads((out / row['name'] / 'summary.json').read_text())
        assert parsed(row) == expected_row(summary)
        if row['status'] == 'partial':
            assert summary['error'] and row['error'] == summary['error']
        assert all((out / row['name'] / f).is_file()
                   for f in ('samples.csv', 'results.mcap', 'index.png'))
        analysis, status = analyze(bag, bag / 'grasp_monitor.yaml', tmp_path / row['name'])
        assert status == (0 if row['status'] == 'ok' else 1)
        alone = json.loads((tmp_path / row['name'] / 'summary.json').read_text())
        assert parsed(row) == expected_row(alone)
        assert parsed(row)['samples'] == len(analysis.result.stamp_ns)


def test_all_ok_exits_0_with_shared_params(tmp_path, tables):
    params = BAGS / 'two_finger_pinch' / 'grasp_monitor.yaml'
    r = cli('analyze-many', BAGS / 'two_finger_pinch', '--params', params, '--out', tmp_path,
            '--jobs', '1')
    assert r.returncode == 0, r.stderr
    assert 'two_finger_pinch: ok' in r.stderr
    (row,) = read_table(tmp_path / 'fleet.csv')
    assert {k: v for k, v in row.items() if k != 'bag'} == {
        k: v for k, v in tables['serial'][1][1].items() if k != 'bag'}


def test_bad_arguments_exit_2(tmp_path):
    bag = BAGS / 'two_finger_pinch'
    assert cli('analyze-many', '--out', tmp_path / 'a').returncode == 2
    r = cli('analyze-many', bag, '--out', tmp_path / 'b', '--jobs', '0')
    assert r.returncode == 2 and '--jobs' in r.stderr
    r = cli('analyze-many', bag, '--out', tmp_path / 'c', '--format', 'xml')
    assert r.returncode == 2 and 'xml' in r.stderr
    blocker = tmp_path / 'file'
    blocker.write_text('')
    r = cli('analyze-many', bag, '--out', blocker / 'sub')
    assert r.returncode == 2 and 'cannot create' in r.stderr
    if 'format' not in fleet.inspect.signature(analyze).parameters:
        r = cli('analyze-many', bag, '--out', tmp_path / 'd', '--format', 'parquet')
        assert r.returncode == 2 and 'not yet supported by analyze' in r.stderr
        row = fleet.analyze_one(bag, None, tmp_path / 'e', 'parquet')
        assert row['status'] == 'failed' and 'not yet supported' in row['error']


def test_directory_of_bags_expands_and_names_get_suffixes(tmp_path):
    for name in ('b', 'a', 'empty'):
        (tmp_path / 'set' / name).mkdir(parents=True)
    (tmp_path / 'set' / 'a' / 'metadata.yaml').write_text('')
    (tmp_path / 'set' / 'b' / 'metadata.yaml').write_text('')
    (tmp_path / 'set' / 'readme.txt').write_text('')
    mcap = tmp_path / 'x' / 'a.mcap'
    mcap.parent.mkdir()
    mcap.write_bytes(b'')
    bags = fleet.expand_inputs([tmp_path / 'set', mcap, tmp_path / 'set' / 'empty'])
    assert bags == [tmp_path / 'set' / 'a', tmp_path / 'set' / 'b', mcap,
                    tmp_path / 'set' / 'empty']
    assert fleet.unique_names(bags) == ['a', 'b', 'a-2', 'empty']
    (tmp_path / 'x' / 'zz.yaml').write_text('')
    (tmp_path / 'x' / 'metadata.yaml').write_text('')
    (tmp_path / 'x' / 'params.yaml').write_text('')
    assert fleet.default_params(mcap) == tmp_path / 'x' / 'params.yaml'
    assert fleet.default_params(BAGS / 'slip_onset') == BAGS / 'slip_onset' / 'grasp_monitor.yaml'


def test_analyze_one_never_raises(tmp_path):
    row = fleet.analyze_one(tmp_path / 'missing', None, tmp_path / 'o')
    assert row['status'] == 'failed' and 'no such file' in row['error']
    bad = tmp_path / 'bad.yaml'
    bad.write_text('grasp_monitor:\n  ros__parameters:\n    friction_coefficient: -1\n')
    row = fleet.analyze_one(BAGS / 'two_finger_pinch', bad, tmp_path / 'p')
    assert row['status'] == 'failed' and str(bad) in row['error']
    garbage = tmp_path / 'junk.mcap'
    garbage.write_bytes(b'\x00' * 100)
    row = fleet.analyze_one(garbage, bad, tmp_path / 'q')
    assert row['status'] == 'failed' and row['error']


def test_a_bag_broken_before_its_first_sample_is_a_failed_row_with_a_summary(tmp_path):
    early = tmp_path / 'bags' / 'early'
    shutil.copytree(BAGS / 'two_finger_pinch', early)
    mcap = early / 'two_finger_pinch.mcap'
    mcap.write_bytes(mcap.read_bytes()[:300])
    r = cli('analyze-many', early, BAGS / 'two_finger_pinch', '--out', tmp_path / 'out',
            '--jobs', '1', '--quiet')
    assert r.returncode == 1, r.stderr
    rows = read_table(tmp_path / 'out' / 'fleet.csv')
    assert [row['status'] for row in rows] == ['failed', 'ok']
    summary = json.loads((tmp_path / 'out' / 'early' / 'summary.json').read_text())
    assert summary['error'] and rows[0]['error'] == summary['error']
    assert summary['samples'] == 0 and summary['interrupted'] is False


@pytest.mark.parametrize('sig, jobs', [(signal.SIGTERM, '1'), (signal.SIGINT, '2')],
                         ids=['SIGTERM-serial', 'SIGINT-jobs2'])
def test_a_stopped_fleet_writes_only_fleet_csv_partial(tmp_path, sig, jobs):
    sys.path.insert(0, str(Path(__file__).parent))
    from long_bag import long_bag

    bags = tmp_path / 'bags'
    (bags / 'long').mkdir(parents=True)
    long_bag(bags / 'long' / 'long.mcap', 24)
    shutil.copy(BAGS / 'three_finger_hold' / 'grasp_monitor.yaml', bags / 'long')
    shutil.copytree(BAGS / 'three_finger_hold', bags / 'zz_hold')
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'fleet.csv').write_text('of an earlier run\n')
    proc = subprocess.Popen([sys.executable, '-m', 'grasp_stiffness_ros', 'analyze-many',
                             str(bags / 'long' / 'long.mcap'), str(bags / 'zz_hold'),
                             '--out', str(out), '--jobs', jobs, '--quiet'],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    partial = out / 'long' / 'samples.csv.partial'
    deadline = time.monotonic() + 180
    while proc.poll() is None and time.monotonic() < deadline:
        if partial.exists() and partial.stat().st_size > 400_000:
            break
        time.sleep(0.005)
    assert proc.poll() is None, 'analyze-many ended before it could be stopped'
    proc.send_signal(sig)   # to analyze-many only, not its workers (as a kill PID does)
    try:
        _, stderr = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:   # hung (once: a worker died holding the queue's lock)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise
    assert proc.returncode == (143 if sig == signal.SIGTERM else 130), stderr
    assert 'Traceback' not in stderr
    assert not (out / 'fleet.csv').exists()
    rows = read_table(out / 'fleet.csv.partial')
    assert [r['name'] for r in rows] == ['long', 'zz_hold']
    assert rows[0]['status'] == 'interrupted'
    summary = json.loads((out / 'long' / 'summary.json').read_text())
    assert summary['interrupted'] is True and summary['complete'] is False
    assert int(rows[0]['samples']) == summary['samples'] > 0
    assert not (out / 'long' / 'samples.csv').exists()
    if jobs == '1':   # not started
        assert rows[1]['status'] == 'interrupted' and rows[1]['samples'] == ''
    else:             # ran beside it: finished (short) or stopped as well
        assert rows[1]['status'] in ('ok', 'interrupted')
