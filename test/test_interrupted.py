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
Outputs never look complete when they are not (issue #14, item 7), with real processes.

``grasp-stiffness analyze`` stopped by SIGINT or SIGTERM while it writes: nothing under a final
name, summary.json says ``interrupted`` and how far, the ``.partial`` files are valid and hold
exactly that far. An earlier analysis in the output directory is never mixed with a new one
(a successful, a broken and a failing second run). A bag that fails before its first sample, and
a write error part-way, still give summary.json with the error.
"""
import csv
import json
from pathlib import Path
import resource
import shutil
import signal
import subprocess
import sys
import time

from long_bag import long_bag, PARAMS, SAMPLES_PER_TILE
from mcap.reader import make_reader
import pytest

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / 'bags'
OUTPUT_NAMES = {'samples.csv', 'samples.parquet', 'results.mcap', 'index.png', 'summary.json'}
TILES = 24   # long enough that a signal after the first windows lands mid-run


def command(*args):
    return [sys.executable, '-m', 'grasp_stiffness_ros', *map(str, args)]


def cli(*args, **kwargs):
    return subprocess.run(command(*args), capture_output=True, text=True, cwd=ROOT, **kwargs)


def listing(folder):
    return sorted(p.name for p in Path(folder).iterdir())


def csv_rows(path):
    with open(path, newline='') as fh:
        return list(csv.reader(fh))[1:]


def summary_of(folder):
    return json.loads((Path(folder) / 'summary.json').read_text())


@pytest.fixture(scope='module')
def long(tmp_path_factory):
    """Write a bag of TILES copies of three_finger_hold's wrenches (seconds to analyse)."""
    return long_bag(tmp_path_factory.mktemp('long') / 'long.mcap', TILES)


@pytest.fixture(scope='module')
def earlier(tmp_path_factory):
    """Run an earlier, complete analysis (two_finger_pinch, samples.parquet) to copy."""
    out = tmp_path_factory.mktemp('earlier')
    bag = BAGS / 'two_finger_pinch'
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', out, '--quiet',
            '--format', 'parquet')
    assert r.returncode == 0, r.stderr
    assert listing(out) == ['index.png', 'results.mcap', 'samples.parquet', 'summary.json']
    assert summary_of(out)['complete'] is True and summary_of(out)['error'] is None
    return out


def with_earlier(earlier, folder):
    """Copy the earlier analysis into ``folder`` (plus a file of the user's); return it."""
    shutil.copytree(earlier, folder)
    (folder / 'notes.txt').write_text('mine\n')
    return folder


def assert_only_new(folder, summary, expected):
    """No file of the earlier run is left: only ``expected`` outputs and the user's file."""
    assert listing(folder) == sorted(set(expected) | {'notes.txt'})
    assert summary['fingers'] == ['f1', 'f2', 'f3']   # this run's (the earlier had two)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_mid_run_leaves_only_partial_files_and_says_how_far(long, earlier, tmp_path,
                                                                     sig):
    out = with_earlier(earlier, tmp_path / 'out')
    proc = subprocess.Popen(command('analyze', long, '--params', PARAMS, '--out', out,
                                    '--quiet'), cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    partial = out / 'samples.csv.partial'
    deadline = time.monotonic() + 120
    # The earlier analysis is gone as soon as the run starts, before any sample is written.
    while not partial.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert not (out / 'summary.json').exists() and not (out / 'samples.parquet').exists()
    while proc.poll() is None and time.monotonic() < deadline:   # a few windows written
        if partial.exists() and partial.stat().st_size > 400_000:
            break
        time.sleep(0.005)
    assert proc.poll() is None, 'analyze ended before it could be stopped'
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == (130 if sig == signal.SIGINT else 143), stderr
    assert 'Traceback' not in stderr and 'interrupted' in stderr
    summary = summary_of(out)
    assert summary['interrupted'] is True and summary['complete'] is False
    assert summary['error'] == ('interrupted: KeyboardInterrupt' if sig == signal.SIGINT
                                else 'interrupted: SIGTERM')
    assert sorted(summary['partial_files']) == [
        'index.png.partial', 'results.mcap.partial', 'samples.csv.partial']
    assert_only_new(out, summary, summary['partial_files'] + ['summary.json'])
    # How far: the samples written, all of them in the .partial files, and no more.
    rows = csv_rows(partial)
    assert 0 < summary['samples'] == len(rows) < TILES * SAMPLES_PER_TILE
    assert summary['analysed_until_ns'] == int(rows[-1][0])
    with open(out / 'results.mcap.partial', 'rb') as fh:   # a valid file, summary included
        stats = make_reader(fh).get_summary().statistics
        fh.seek(0)
        index = [m.log_time for _, ch, m in make_reader(fh).iter_messages()
                 if ch.topic == '/grasp_monitor/stability_index']
    assert stats.message_count >= len(index) == summary['samples']
    assert index[-1] == summary['analysed_until_ns']
    assert (out / 'index.png.partial').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_a_second_successful_run_replaces_every_earlier_output(earlier, tmp_path):
    out = with_earlier(earlier, tmp_path / 'out')
    (out / 'results.mcap.partial').write_bytes(b'left by a crashed run')
    bag = BAGS / 'three_finger_hold'
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', out, '--quiet')
    assert r.returncode == 0, r.stderr
    summary = summary_of(out)
    assert summary['complete'] is True and summary['interrupted'] is False
    assert summary['error'] is None and summary['partial_files'] == []
    assert_only_new(out, summary, ['index.png', 'results.mcap', 'samples.csv', 'summary.json'])
    assert len(csv_rows(out / 'samples.csv')) == summary['samples'] == 4000


def test_a_second_run_on_a_broken_bag_is_not_mixed_with_the_first(earlier, tmp_path):
    bag = tmp_path / 'cut'
    shutil.copytree(BAGS / 'three_finger_hold', bag)
    mcap = bag / 'three_finger_hold.mcap'
    mcap.write_bytes(mcap.read_bytes()[:int(mcap.stat().st_size * 0.6)])
    out = with_earlier(earlier, tmp_path / 'out')
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', out, '--quiet')
    assert r.returncode == 1, r.stderr
    summary = summary_of(out)
    # The bag broke: what came before it is analysed, complete, and summary.json says where.
    assert 'three_finger_hold.mcap' in summary['error'] and summary['interrupted'] is False
    assert summary['complete'] is True and summary['partial_files'] == []
    assert_only_new(out, summary, ['index.png', 'results.mcap', 'samples.csv', 'summary.json'])
    assert 1000 < len(csv_rows(out / 'samples.csv')) == summary['samples'] < 4000


@pytest.mark.parametrize('damage', ['cut', 'garbage'])
def test_a_bag_that_fails_before_its_first_sample_still_gets_a_summary(earlier, tmp_path,
                                                                       damage):
    bag = tmp_path / 'early'
    shutil.copytree(BAGS / 'three_finger_hold', bag)
    mcap = bag / 'three_finger_hold.mcap'
    data = mcap.read_bytes()
    # Cut in the first chunk's header (no message), or no MCAP at all.
    mcap.write_bytes(data[:300] if damage == 'cut' else b'not an mcap file\n' * 100)
    out = with_earlier(earlier, tmp_path / 'out')
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', out, '--quiet')
    assert r.returncode in (1, 2), r.stderr      # broken (1) or no readable topic (2)
    assert 'Traceback' not in r.stderr
    summary = summary_of(out)
    assert summary['error'] and str(bag.name) in summary['error']
    assert summary['error'] in r.stderr
    assert summary['samples'] == 0 and summary['analysed_until_ns'] is None
    assert summary['interrupted'] is False
    if r.returncode == 2:   # nothing was written but summary.json
        assert summary['complete'] is False and summary['partial_files'] == []
        assert_only_new(out, summary, ['summary.json'])
    else:
        assert set(listing(out)) - {'notes.txt'} <= OUTPUT_NAMES


def _small_files():
    """Limit the files this process writes to 1 MB (the write then fails: EFBIG)."""
    resource.setrlimit(resource.RLIMIT_FSIZE, (1_000_000, 1_000_000))


def test_a_write_error_part_way_keeps_partial_files_and_the_error(earlier, tmp_path):
    out = with_earlier(earlier, tmp_path / 'out')
    bag = BAGS / 'three_finger_hold'
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out', out, '--quiet',
            preexec_fn=_small_files)
    assert r.returncode == 1, r.stderr
    assert 'Traceback' not in r.stderr and '.partial' in r.stderr
    summary = summary_of(out)
    assert summary['complete'] is False and summary['interrupted'] is False
    assert 'File too large' in summary['error']
    assert 'samples.csv.partial' in summary['partial_files']
    assert_only_new(out, summary, summary['partial_files'] + ['summary.json'])
    rows = csv_rows(out / 'samples.csv.partial')
    assert summary['samples'] <= len(rows)    # the window that failed may be part-written
    assert (summary['analysed_until_ns'] is None) == (summary['samples'] == 0)


def test_an_unwritable_out_dir_is_an_argument_error(tmp_path):
    (tmp_path / 'file').write_text('')
    bag = BAGS / 'two_finger_pinch'
    r = cli('analyze', bag, '--params', bag / 'grasp_monitor.yaml', '--out',
            tmp_path / 'file' / 'sub', '--quiet')
    assert r.returncode == 2 and 'cannot write' in r.stderr and 'Traceback' not in r.stderr
