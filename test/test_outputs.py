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
Test analyze's window-by-window output writers (bag/outputs.py).

Against the per-value writers they replace: samples.csv values, samples.parquet columns,
results.mcap messages; several windows against one; interrupted runs (.partial files,
summary.json); exit codes; the progress bar; the vectorised CDR encoders against rosbags'
serializer.
"""
import csv
import dataclasses
import io
import json
import math
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys

from grasp_stiffness_ros.bag import outputs
from grasp_stiffness_ros.bag.analyze import analyze
from grasp_stiffness_ros.bag.results import ResultsWriter
from grasp_stiffness_ros.cdr import float64_cdr, pose_array_cdr, stiffness_cdr
from grasp_stiffness_ros.cdr import float64_cdr_many, pose_array_cdr_many, stiffness_cdr_many
from grasp_stiffness_ros.core.alerts import alert_message
from grasp_stiffness_ros.core.conventions import FINGER_STATUS_NAMES
import numpy as np
import pyarrow.csv as pacsv
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores

pa = pytest.importorskip('pyarrow')
pq = pytest.importorskip('pyarrow.parquet')

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())
TS = get_typestore(Stores.ROS2_JAZZY)


def cli(*args):
    return subprocess.run([sys.executable, '-m', 'grasp_stiffness_ros', *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


# -- the writers analyze had before bag/outputs.py (per-value, per-message), as references ----
def legacy_samples_csv(path, analysis):
    """samples.csv as written by repr() per value (the writer outputs.SamplesCsv replaced)."""
    r = analysis.result
    fingers = analysis.config.fingers
    header = ['stamp_ns', 'index', 'raw_min_eigenvalue', 'level'] + [f'eig_{i}' for i in range(6)]
    for f in fingers:
        header += [f'{f}.{c}' for c in (
            'in_contact', 'contact_x', 'contact_y', 'contact_z', 'normal_x', 'normal_y',
            'normal_z', 'normal_force', 'tangential_force', 'torsion')]
    for f in fingers:
        header += [f'{f}.{c}' for c in ('status', 'friction_use', 'hertz_ratio')]
    header += ['alerts']
    for f in fingers:
        header += [f'{f}.{c}' for c in (
            'normal_stiffness', 'contact_semi_major', 'contact_semi_minor', 'hertz_caveat')]
    header += ['index_std', 'natural_frequency_min', 'epsilon']
    cols = [list(map(str, r.stamp_ns.tolist())), list(map(repr, r.index.tolist())),
            list(map(repr, r.raw_min_eigenvalue.tolist())), list(map(str, r.level.tolist()))]
    cols += [list(map(repr, r.eigenvalues[:, i].tolist())) for i in range(6)]
    contact = r.in_contact
    for j in range(len(fingers)):
        point = np.where(contact[:, j, None], r.point[:, j], np.nan)
        normal = np.where(contact[:, j, None], r.normal[:, j], np.nan)
        cols.append(list(map(str, contact[:, j].astype(int).tolist())))
        cols += [list(map(repr, point[:, i].tolist())) for i in range(3)]
        cols += [list(map(repr, normal[:, i].tolist())) for i in range(3)]
        cols.append(list(map(repr, r.normal_force[:, j].tolist())))
        cols.append(list(map(repr, np.where(contact[:, j], r.tangential_force[:, j],
                                            np.nan).tolist())))
        cols.append(list(map(repr, np.where(contact[:, j], r.torsion[:, j], np.nan).tolist())))
    for j in range(len(fingers)):
        cols.append([FINGER_STATUS_NAMES[c] for c in r.status[:, j].tolist()])
        cols.append(list(map(repr, r.friction_use[:, j].tolist())))
        cols.append(list(map(repr, r.hertz_ratio[:, j].tolist())))
    cols.append(['"' + alert_message(a) + '"' for a in r.alerts])
    for j in range(len(fingers)):
        cols += [list(map(repr, r.normal_stiffness[:, j].tolist())),
                 list(map(repr, r.contact_semi_major[:, j].tolist())),
                 list(map(repr, r.contact_semi_minor[:, j].tolist())),
                 list(map(str, r.hertz_caveat[:, j].astype(int).tolist()))]
    n = len(r.stamp_ns)
    for name in ('index_std', 'natural_frequency_min', 'epsilon'):
        values = getattr(r, name)
        cols.append(['nan'] * n if values is None else list(map(repr, values.tolist())))
    with open(path, 'w', encoding='utf-8', newline='') as fh:
        fh.write(','.join(header) + '\n')
        fh.writelines(','.join(row) + '\n' for row in (zip(*cols) if len(r.stamp_ns) else ()))


def legacy_results_mcap(path, analysis):
    """
    results.mcap written message by message (the writer outputs.ResultsMcap replaced).

    The quaternions are the node's: ros.conversions.quaternion_from_matrix, finger by finger.
    """
    from grasp_stiffness_ros.ros.conversions import quaternion_from_matrix
    r = analysis.result
    n, F = r.in_contact.shape
    shown = (r.in_contact & np.isfinite(r.point_grasp).all(axis=-1)
             & np.isfinite(r.frame_grasp).all(axis=(-2, -1)))
    quat = np.zeros((n, F, 4))
    quat[..., 3] = 1.0
    for i, j in zip(*np.nonzero(shown)):
        quat[i, j] = quaternion_from_matrix(r.frame_grasp[i, j].tolist())
    stamps, index = r.stamp_ns.tolist(), r.index.tolist()
    with ResultsWriter(path) as writer:
        writer.add_result_topics()
        status = writer.types['diagnostic_msgs/msg/DiagnosticStatus']
        key_value = writer.types['diagnostic_msgs/msg/KeyValue']
        for i in range(n):
            t = stamps[i]
            writer.write_float64('/grasp_monitor/stability_index', t, index[i])
            writer.write('/grasp_monitor/stiffness', t, stiffness_cdr(r.stiffness[i]))
            writer.write('/grasp_monitor/contact_points', t, pose_array_cdr(
                t, analysis.config.grasp_frame, r.point_grasp[i][shown[i]], quat[i][shown[i]]))
            if r.alerts_changed[i]:
                message = alert_message(r.alerts[i])
                writer.write('/grasp_monitor/alert', t, status(
                    level=int(r.level[i]), name='grasp_monitor: grasp', message=message,
                    hardware_id='none', values=[key_value(key='alerts', value=message),
                                                key_value(key='index', value=repr(index[i]))]))


@pytest.fixture(scope='module')
def analysed(tmp_path_factory):
    """Analyse each bundled bag (new writers); the legacy writers' files beside."""
    out = {}
    for bag in BAGS:
        d = tmp_path_factory.mktemp(bag.name)
        analysis, status = analyze(bag, bag / 'grasp_monitor.yaml', d)
        assert status == 0
        legacy_samples_csv(d / 'legacy.csv', analysis)
        legacy_results_mcap(d / 'legacy.mcap', analysis)
        out[bag.name] = (bag, d, analysis)
    return out


def rows(path):
    with open(path, newline='', encoding='utf-8') as fh:
        return list(csv.reader(fh))


def same_value(a, b):
    """Compare two CSV cells: the same double (NaN equals NaN) or the same text."""
    try:
        x, y = float(a), float(b)
    except ValueError:
        return a == b
    return x == y or (math.isnan(x) and math.isnan(y))


def test_samples_csv_values_round_trip_as_the_old_writer(analysed):
    for name, (_, d, analysis) in analysed.items():
        old, new = rows(d / 'legacy.csv'), rows(d / 'samples.csv')
        assert new[0] == old[0], name
        assert len(new) == len(old) == len(analysis.result.stamp_ns) + 1
        for i in range(1, len(old)):
            assert len(new[i]) == len(old[i])
            bad = [(old[0][k], a, b) for k, (a, b) in enumerate(zip(old[i], new[i]))
                   if not same_value(a, b)]
            assert not bad, (name, i, bad[:3])
        # The byte-level rules kept: integers, 0/1 flags, NaN as nan, the header unquoted,
        # the alerts column quoted.
        text = (d / 'samples.csv').read_text()
        assert text.split('\n', 1)[0] == ','.join(old[0])
        assert ',nan,' in text and 'NaN' not in text
        first = text.split('\n')[1].split(',')
        assert first[0] == old[1][0] and first[10] in ('0', '1')
        alerts = old[1][old[0].index('alerts')]
        assert ',"' + alerts + '",' in text.split('\n')[1]  # the alerts column quoted


def test_results_mcap_reads_back_as_the_old_file(analysed):
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader
    for name, (_, d, _analysis) in analysed.items():
        got = {}
        for label in ('legacy.mcap', 'results.mcap'):
            with AnyReader([d / label], default_typestore=TS) as reader:
                topics = {k: (v.msgtype, v.msgcount) for k, v in reader.topics.items()}
                msgs = [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]
                decoded = [reader.deserialize(raw, c.msgtype) for c, _, raw
                           in reader.messages() if c.topic.endswith(('alert', 'points'))][:50]
            with open(d / label, 'rb') as fh:
                mcap = make_reader(fh)
                summary = mcap.get_summary()
                indexed = [(c.topic, m.log_time, m.sequence, m.data) for _, c, m in
                           mcap.iter_messages(log_time_order=False)]
            got[label] = (topics, msgs, [repr(m) for m in decoded], indexed,
                          summary.statistics.channel_message_counts)
            assert all(c.compression == 'zstd' for c in summary.chunk_indexes)
            with open(d / label, 'rb') as fh:
                assert type(list(StreamReader(fh, validate_crcs=True).records)[-1]).__name__ \
                    == 'Footer'
        assert got['results.mcap'] == got['legacy.mcap'], name
        assert got['results.mcap'][0]['/grasp_monitor/alert'][1] >= 1 or name == 'x'


def test_parquet_columns_equal_the_csv(analysed, tmp_path):
    bag, d, _ = analysed['corrupt_input']
    analysis, status = analyze(bag, bag / 'grasp_monitor.yaml', tmp_path, format='parquet')
    assert status == 0
    assert (tmp_path / 'samples.parquet').exists() and not (tmp_path / 'samples.csv').exists()
    table = pq.read_table(tmp_path / 'samples.parquet')
    old = rows(d / 'legacy.csv')
    assert table.column_names == old[0]
    assert table.schema.field('f1.in_contact').type == pa.int8()
    assert table.schema.field('stamp_ns').type == pa.int64()
    assert table.schema.field('alerts').type == pa.string()
    assert pq.ParquetFile(tmp_path / 'samples.parquet').metadata.row_group(0).column(
        1).compression == 'ZSTD'
    for k, name in enumerate(old[0]):
        values = table.column(name).to_pylist()
        assert all(same_value(a[k], str(v)) for a, v in zip(old[1:], values)), name


def window(result, lo, hi):
    """Return the samples lo..hi of a BatchResult as one of their own (a streaming window)."""
    fields = {}
    for f in dataclasses.fields(result):
        v = getattr(result, f.name)
        fields[f.name] = v[lo:hi] if isinstance(v, (np.ndarray, list)) else v
    fields['raw_min'] = result.raw_min_eigenvalue[lo:hi]
    return type(result)(**fields)


def write_windows(out, analysis, bounds, fmt='csv'):
    writer = outputs.AnalysisOutputs(out, analysis.config, format=fmt)
    r = analysis.result
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        part = window(r, lo, hi)
        stamps = set(r.stamp_ns[lo:hi].tolist())
        events = [e for e in analysis.events if e['stamp_ns'] in stamps]
        writer.write_window(part, events)
    return writer


def test_several_windows_write_the_same_files_as_one(analysed, tmp_path):
    _, _, analysis = analysed['contact_loss']
    n = len(analysis.result.stamp_ns)
    one = write_windows(tmp_path / 'one', analysis, [0, n])
    one.close({'samples': n})
    assert n > 2000
    many = write_windows(tmp_path / 'many', analysis, [0, 1, 1, 8, 700, n // 2 + 1, n - 5, n])
    many.close({'samples': n})
    for name in ('samples.csv', 'results.mcap', 'index.png'):
        assert (tmp_path / 'one' / name).read_bytes() == (tmp_path / 'many' / name).read_bytes()
    assert not list((tmp_path / 'many').glob('*.partial'))
    p1 = write_windows(tmp_path / 'p1', analysis, [0, n], 'parquet')
    p1.close({})
    p2 = write_windows(tmp_path / 'p2', analysis, [0, 10, n // 2, n], 'parquet')
    p2.close({})
    t1 = pq.read_table(tmp_path / 'p1' / 'samples.parquet')
    t2 = pq.read_table(tmp_path / 'p2' / 'samples.parquet')
    assert t1.schema == t2.schema and t1.num_rows == t2.num_rows == n
    for name in t1.column_names:   # NaN equals NaN here (Table.equals says no)
        np.testing.assert_array_equal(t1.column(name).to_numpy(), t2.column(name).to_numpy())
    assert pq.ParquetFile(tmp_path / 'p2' / 'samples.parquet').num_row_groups == 3


def test_interruption_leaves_partial_files_and_says_how_far(analysed, tmp_path):
    _, _, analysis = analysed['three_finger_hold']
    r = analysis.result
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'samples.csv').write_text('from an earlier run\n')
    writer = write_windows(out, analysis, [0, 1000, 2500])
    summary = writer.abort({'samples': 2500, 'error': None, 'timings_s': {'compute': 1.0}},
                           error='interrupted: KeyboardInterrupt')
    on_disk = json.loads((out / 'summary.json').read_text())
    assert on_disk == json.loads(json.dumps(summary))
    assert on_disk['complete'] is False and on_disk['interrupted'] is True
    assert on_disk['analysed_until_ns'] == int(r.stamp_ns[2499])
    assert on_disk['error'] == 'interrupted: KeyboardInterrupt'
    assert sorted(on_disk['partial_files']) == [
        'index.png.partial', 'results.mcap.partial', 'samples.csv.partial']
    assert set(on_disk['timings_s']) >= {'compute', 'write', 'write_samples', 'write_results'}
    for name in ('samples.csv', 'results.mcap', 'index.png'):
        assert not (out / name).exists()   # nothing looks complete, the stale file is gone
    assert len(rows(out / 'samples.csv.partial')) == 2501
    shutil.copy(out / 'results.mcap.partial', tmp_path / 'renamed.mcap')  # a valid file
    with AnyReader([tmp_path / 'renamed.mcap'], default_typestore=TS) as reader:
        assert reader.topics['/grasp_monitor/stability_index'].msgcount == 2500


def test_small_windows_write_the_same_files_as_one_window(tmp_path):
    # corrupt_input rejects messages for several reasons on several fingers: the counts arrive
    # window by window in another order than in one window, but the files are the same bytes
    # (summary.json's timings aside).
    bag = ROOT / 'bags' / 'corrupt_input'
    texts = {}
    for size in (10**9, 2000):
        out = tmp_path / str(size)
        analyze(bag, bag / 'grasp_monitor.yaml', out, window_messages=size)
        summary = json.loads((out / 'summary.json').read_text())
        assert summary['rejected_per_finger'] and summary['complete'] is True
        del summary['timings_s']
        texts[size] = (json.dumps(summary), (out / 'samples.csv').read_bytes(),
                       (out / 'results.mcap').read_bytes())
    assert texts[2000] == texts[10**9]


def test_ctrl_c_while_writing_keeps_partial_files(tmp_path, monkeypatch):
    # Ctrl-C (a real SIGINT: it reaches the main thread) while results.mcap's writer thread
    # writes the second window. The windows already handed to the writers are written whole.
    bag = ROOT / 'bags' / 'two_finger_pinch'
    written = []
    original = outputs.ResultsMcap.write

    def interrupted(self, result):
        if len(written) == 1:
            os.kill(os.getpid(), signal.SIGINT)
        original(self, result)
        written.append(int(result.stamp_ns[-1]))
    monkeypatch.setattr(outputs.ResultsMcap, 'write', interrupted)
    with pytest.raises(KeyboardInterrupt):
        analyze(bag, bag / 'grasp_monitor.yaml', tmp_path, window_messages=600)
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['complete'] is False and 'KeyboardInterrupt' in summary['error']
    assert summary['error'] == 'interrupted: KeyboardInterrupt'   # said once
    assert summary['interrupted'] is True
    assert len(written) >= 2 and summary['analysed_until_ns'] == written[-1]
    rows = pacsv.read_csv(tmp_path / 'samples.csv.partial')
    assert summary['samples'] == rows.num_rows > 0
    assert rows['stamp_ns'][-1].as_py() == written[-1]   # the same windows in every file
    assert not (tmp_path / 'samples.csv').exists()


def test_a_second_ctrl_c_during_the_clean_up_still_leaves_summary_json(tmp_path, monkeypatch):
    # The first Ctrl-C while writing; the second while index.png is drawn in the clean-up.
    bag = ROOT / 'bags' / 'two_finger_pinch'
    original_write, original_draw = outputs.ResultsMcap.write, outputs.IndexPlot.draw
    calls = []

    def write(self, result):
        calls.append('write')
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGINT)
        original_write(self, result)

    def draw(self, path):
        os.kill(os.getpid(), signal.SIGINT)
        original_draw(self, path)
    monkeypatch.setattr(outputs.ResultsMcap, 'write', write)
    monkeypatch.setattr(outputs.IndexPlot, 'draw', draw)
    with pytest.raises(KeyboardInterrupt):
        analyze(bag, bag / 'grasp_monitor.yaml', tmp_path, window_messages=600)
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['interrupted'] is True and summary['complete'] is False
    assert sorted(summary['partial_files']) == [
        'index.png.partial', 'results.mcap.partial', 'samples.csv.partial']
    assert summary['samples'] == pacsv.read_csv(tmp_path / 'samples.csv.partial').num_rows


def test_exit_codes_and_formats_at_the_command_line(tmp_path):
    bag = ROOT / 'bags' / 'two_finger_pinch'
    params = bag / 'grasp_monitor.yaml'
    r = cli('analyze', bag, '--params', params, '--out', tmp_path / 'a', '--quiet')
    assert r.returncode == 0, r.stderr
    assert r.stdout == '' and r.stderr == ''   # --quiet, and no bar off a terminal anyway
    summary = json.loads((tmp_path / 'a' / 'summary.json').read_text())
    assert summary['complete'] is True and summary['partial_files'] == []
    assert summary['interrupted'] is False
    assert sorted(p.name for p in (tmp_path / 'a').iterdir()) == [
        'index.png', 'results.mcap', 'samples.csv', 'summary.json']
    r = cli('analyze', bag, '--params', params, '--out', tmp_path / 'b', '--format', 'parquet')
    assert r.returncode == 0, r.stderr
    assert 'samples.parquet' in r.stdout
    assert sorted(p.name for p in (tmp_path / 'b').iterdir()) == [
        'index.png', 'results.mcap', 'samples.parquet', 'summary.json']
    r = cli('analyze', bag, '--params', params, '--out', tmp_path / 'c', '--format', 'xml')
    assert r.returncode == 2 and 'xml' in r.stderr
    cut = tmp_path / 'cut'
    shutil.copytree(bag, cut)
    mcap = next(cut.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[:int(mcap.stat().st_size * 0.6)])
    r = cli('analyze', cut, '--params', params, '--out', tmp_path / 'd', '--quiet')
    assert r.returncode == 1, r.stderr
    summary = json.loads((tmp_path / 'd' / 'summary.json').read_text())
    # A broken bag is not an interruption: what came before is complete and in place.
    assert summary['error'] and summary['complete'] is True
    assert summary['interrupted'] is False
    assert summary['analysed_until_ns'] > 0
    assert len(rows(tmp_path / 'd' / 'samples.csv')) == summary['samples'] + 1
    assert not list((tmp_path / 'd').glob('*.partial'))


def test_analyze_many_passes_the_format_through(tmp_path):
    bag = ROOT / 'bags' / 'two_finger_pinch'
    r = cli('analyze-many', bag, '--out', tmp_path, '--format', 'parquet', '--quiet')
    assert r.returncode == 0, r.stderr
    assert list(tmp_path.glob('*/samples.parquet'))


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_only_on_a_terminal_and_reader_mapping():
    quiet = outputs.Progress(1000, True, stream=io.StringIO())
    assert not quiet.enabled
    tty = FakeTerminal()
    bar = outputs.Progress(1000, True, stream=tty)
    assert bar.enabled
    read = bar.reader(0.5)
    read(50, 200)
    read(200, 200)          # the reader's whole total is half of this bar's
    assert bar.done == pytest.approx(500)
    bar.advance(300)
    bar.finish()
    assert bar.done == pytest.approx(1000)
    assert '100%' in tty.getvalue() and 'B/s' in tty.getvalue()
    assert not outputs.Progress(10, False, stream=FakeTerminal()).enabled


def test_vectorised_cdr_encoders_match_rosbags():
    rng = np.random.default_rng(3)
    types = TS.types
    values = rng.standard_normal(4) * 1e3
    rows_ = float64_cdr_many(values)
    for v, row in zip(values, rows_):
        msg = types['std_msgs/msg/Float64'](data=float(v))
        assert row.tobytes() == bytes(TS.serialize_cdr(msg, 'std_msgs/msg/Float64'))
        assert row.tobytes() == float64_cdr(v)
    K = rng.standard_normal((3, 6, 6))
    dim = types['std_msgs/msg/MultiArrayDimension']
    for k, row in zip(K, stiffness_cdr_many(K)):
        msg = types['std_msgs/msg/Float64MultiArray'](
            layout=types['std_msgs/msg/MultiArrayLayout'](
                dim=[dim(label='row', size=6, stride=36), dim(label='col', size=6, stride=6)],
                data_offset=0), data=k.reshape(-1))
        assert row.tobytes() == bytes(TS.serialize_cdr(msg, 'std_msgs/msg/Float64MultiArray'))
    stamps = np.array([0, 1_700_000_000_999_999_999, 5, 2_000_000_000])
    poses = rng.standard_normal((4, 3, 7))
    counts = np.array([0, 3, 1, 2])
    for frame in ('', 'object', 'grasp_frame'):
        data, lengths = pose_array_cdr_many(stamps, frame, poses, counts)
        for i in range(4):
            sec, nsec = divmod(int(stamps[i]), 1_000_000_000)
            point, quaternion = (types['geometry_msgs/msg/Point'],
                                 types['geometry_msgs/msg/Quaternion'])
            pose = [types['geometry_msgs/msg/Pose'](
                position=point(x=p[0], y=p[1], z=p[2]),
                orientation=quaternion(x=p[3], y=p[4], z=p[5], w=p[6]))
                for p in poses[i, :counts[i]]]
            msg = types['geometry_msgs/msg/PoseArray'](
                header=types['std_msgs/msg/Header'](
                    stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nsec),
                    frame_id=frame), poses=pose)
            ref = bytes(TS.serialize_cdr(msg, 'geometry_msgs/msg/PoseArray'))
            assert data[i, :lengths[i]].tobytes() == ref, (frame, i)


def test_sample_columns_declare_the_contract_order(analysed):
    _, _, analysis = analysed['two_finger_pinch']
    columns = outputs.sample_columns(analysis.config)
    names = [c.name for c in columns]
    assert names[:10] == ['stamp_ns', 'index', 'raw_min_eigenvalue', 'level'] + [
        f'eig_{i}' for i in range(6)]
    # The contract's and the earlier extensions' columns end with 'alerts'; #12's follow.
    assert names[-3:] == ['index_std', 'natural_frequency_min', 'epsilon']
    assert names[names.index('alerts') + 1] == f'{analysis.config.fingers[0]}.normal_stiffness'
    assert {c.kind for c in columns} <= {'int', 'flag', 'small', 'float', 'text'}
    r = analysis.result
    for c in columns:
        v = c.get(r)
        assert len(v[0] if c.kind == 'text' else v) == len(r.stamp_ns), c.name
