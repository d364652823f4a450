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
The recording processed window by window equals the whole-recording path.

MonitorCore.ingest_window + finish (then GraspPipeline.update_many per window) against
MonitorCore.ingest_recording (then one update_many), which test_offline_ingest.py proves equal to
the node's per-message path: same samples, stamps, stale flags, corrected wrenches, bad_input
flags, rejection counters, pending rejections, index (to 1e-12) and alert events; on every
bundled bag and on fuzzed streams, with window boundaries at random places (inside a sync
window, an alert's clearing count, a dropout).
"""
from pathlib import Path

from grasp_stiffness_ros.bag.analyze import (
    _window_inputs, alert_events, AlertEvents, iter_pipeline, run_pipeline)
from grasp_stiffness_ros.bag.reader import iter_wrench_windows, read_wrenches
from grasp_stiffness_ros.core.batch import concatenate_results, PendingBatch
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.param_file import load_config, load_parameters
from grasp_stiffness_ros.core.state import GatheredWrenches
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())


def whole(config, stamps, frame_ok, wrenches, order, arrivals):
    core = MonitorCore(config)
    rec = core.ingest_recording(stamps, frame_ok, wrenches, order[:, 0], order[:, 1], arrivals)
    return core, rec


def windows_of(sizes, stamps, frame_ok, wrenches, order, arrivals):
    """Yield each window's per-finger arrays and local order (windows of ``sizes`` messages)."""
    F = len(stamps)
    start = 0
    for size in sizes:
        part = order[start:start + size]
        start += size
        if not len(part):
            continue
        local = np.empty(len(part), dtype=np.int64)
        per = []
        for j in range(F):
            sel = part[:, 0] == j
            ks = part[sel, 1]
            local[sel] = np.arange(len(ks))
            per.append(ks)
        yield ([stamps[j][per[j]] for j in range(F)], [frame_ok[j][per[j]] for j in range(F)],
               [wrenches[j][per[j]] for j in range(F)], part[:, 0], local,
               None if arrivals is None else [arrivals[j][per[j]] for j in range(F)])


def streamed(config, sizes, *inputs):
    core = MonitorCore(config)
    parts = [core.ingest_window(*w) for w in windows_of(sizes, *inputs)]
    parts.append(core.finish())
    return core, parts


def random_sizes(rng, total, low=1, high=400):
    sizes = []
    while sum(sizes) < total:
        sizes.append(int(rng.integers(low, high)))
    return sizes


def compare(config, sizes, stamps, frame_ok, wrenches, order, arrivals):
    """Assert streamed == whole (samples, wrenches, flags, counters); return the sample count."""
    inputs = (stamps, frame_ok, wrenches, order, arrivals)
    ref_core, ref = whole(config, *inputs)
    core, parts = streamed(config, sizes, *inputs)
    F = len(stamps)
    got_stamp = np.concatenate([p.samples.stamp_ns for p in parts])
    got_ref = np.concatenate([p.samples.reference_ns for p in parts])
    got_stale = np.concatenate([p.samples.stale.reshape(-1, F) for p in parts])
    got_flags = np.concatenate([p.rejected.reshape(-1, F) for p in parts])
    np.testing.assert_array_equal(got_stamp, ref.samples.stamp_ns)
    np.testing.assert_array_equal(got_ref, ref.samples.reference_ns)
    np.testing.assert_array_equal(got_stale, ref.samples.stale)
    np.testing.assert_array_equal(got_flags, ref.rejected)
    got_w = np.concatenate([GatheredWrenches(p.corrected, p.samples.index)[:]
                            for p in parts]) if len(got_stamp) else np.zeros((0, F, 6))
    want_w = GatheredWrenches(ref.corrected, ref.samples.index)[:]
    np.testing.assert_array_equal(got_w, want_w)
    assert dict(core.rejected) == dict(ref_core.rejected)
    assert [dict(c) for c in core.finger_rejected] == [dict(c) for c in ref_core.finger_rejected]
    assert [sorted(p) for p in core._pending] == [sorted(p) for p in ref_core._pending]
    assert [g.bias for g in core.gates] == [g.bias for g in ref_core.gates]
    return len(got_stamp)


def bag_inputs(bag):
    config = load_config(bag / 'grasp_monitor.yaml')
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    rec = read_wrenches(bag, topics)
    per = [rec.topics[t] for t in topics]
    tmap = np.array([topics.index(t) for t in rec.topic_names])
    order = np.stack([tmap[rec.order_topic], rec.order_index], axis=1)
    frame_ok = [np.array([f == c.frame_id for f in p.frame_id_list()], bool)
                for p, c in zip(per, config.contacts)]
    return config, ([p.stamp_ns for p in per], frame_ok, [p.wrench for p in per], order,
                    [p.log_ns for p in per])


@pytest.mark.parametrize('bag', BAGS, ids=[b.name for b in BAGS])
def test_bundled_bags_window_by_window(bag):
    config, inputs = bag_inputs(bag)
    rng = np.random.default_rng(len(bag.name))
    total = len(inputs[3])
    for sizes in (random_sizes(rng, total), [1] * 50 + [total], [7919] * (total // 7919 + 1)):
        assert compare(config, sizes, *inputs) > 2000


def fuzzed(seed):
    """Jitter, dropouts, reversed/duplicate stamps, NaN, wrong frames, silent fingers."""
    rng = np.random.default_rng(seed)
    values = load_parameters(ROOT / 'config' / 'three_finger_paper.yaml')
    values['contacts.f2.frame_id'] = 'f2_link'
    values['tare_at_start'] = bool(seed % 2)
    values['tare_samples'] = 7
    values['wrench_filter_cutoff'] = 0.0 if seed < 4 else 40.0
    if seed >= 6:
        values['sync_slop'] = 0.0025  # wider than the period: windows overlap
    config = config_from_parameters(values)
    stamps, frames, wrenches = [], [], []
    for j in range(3):
        n = 900
        t = 10**18 + np.arange(n) * 1_000_000 + rng.integers(0, 300_000, n)
        if seed >= 2 and j == 1:
            keep = np.ones(n, bool)
            keep[200:200 + 150 * (seed % 3 + 1)] = False  # a silent finger
            keep[700:710] = False  # a short dropout
            t = t[keep]
        if seed % 4 == 3 and j == 2:
            t = t[40:]  # a finger starting late
        t = t.copy()
        swap = rng.choice(len(t) - 1, 5, replace=False)
        t[swap], t[swap + 1] = t[swap + 1].copy(), t[swap].copy()
        dup = rng.choice(len(t) - 1, 3, replace=False)
        t[dup + 1] = t[dup]
        w = rng.normal(scale=2.0, size=(len(t), 6))
        w[:, 2] += 6.0 * (j != 2 or seed % 2)  # mostly in contact
        w[rng.random(len(t)) < 0.01, 0] = np.nan
        w[rng.random(len(t)) < 0.005, 4] = np.inf
        fr = ['f2_link' if (j != 1 or rng.random() > 0.02) else 'base' for _ in t]
        stamps.append(t)
        frames.append(fr)
        wrenches.append(w)
    arrivals = [(int(t) + int(rng.integers(0, 400_000)), j, k)
                for j in range(3) for k, t in enumerate(stamps[j])]
    by_finger = [sorted(a[0] for a in arrivals if a[1] == j) for j in range(3)]
    arrivals = sorted((by_finger[j][k], j, k) for j in range(3) for k in range(len(stamps[j])))
    order = np.array([(j, k) for _, j, k in arrivals], dtype=np.int64)
    when = [np.zeros(len(stamps[j]), np.int64) for j in range(3)]
    for t, j, k in arrivals:
        when[j][k] = t
    frame_ok = [np.array([f == c.frame_id for f in fr], bool)
                for fr, c in zip(frames, config.contacts)]
    return config, (stamps, frame_ok, wrenches, order, when)


@pytest.mark.parametrize('seed', range(8))
def test_fuzzed_streams_window_by_window(seed):
    config, inputs = fuzzed(seed)
    rng = np.random.default_rng(100 + seed)
    total = len(inputs[3])
    for sizes in (random_sizes(rng, total, 1, 12), random_sizes(rng, total),
                  [total // 2, total]):
        assert compare(config, sizes, *inputs) > 100
    # without arrival times (stamps only)
    assert compare(config, random_sizes(rng, total, 1, 50), *inputs[:4], None) > 100


def records_windows(records, sizes):
    """Split WrenchRecords into consecutive windows of ``sizes`` messages (recorded order)."""
    from grasp_stiffness_ros.bag.records import WrenchRecords
    start = 0
    for size in sizes:
        sel = slice(start, start + size)
        start += size
        ot, oi = records.order_topic[sel], records.order_index[sel]
        if not len(ot):
            continue
        topics, local = {}, np.empty(len(ot), dtype=np.int64)
        for t, name in enumerate(records.topic_names):
            mine = ot == t
            ks = oi[mine]
            local[mine] = np.arange(len(ks))
            r = records.topics[name]
            topics[name] = type(r)(name, r.stamp_ns[ks], r.log_ns[ks], r.wrench[ks],
                                   r.frame_index[ks], r.frame_ids)
        yield WrenchRecords(records.path, records.topic_names, topics, ot, local)


def assert_results_equal(got, want):
    np.testing.assert_array_equal(got.stamp_ns, want.stamp_ns)
    np.testing.assert_allclose(got.index, want.index, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(got.status, want.status)
    np.testing.assert_array_equal(got.level, want.level)
    np.testing.assert_array_equal(got.alerts_changed, want.alerts_changed)
    assert got.alerts == want.alerts
    np.testing.assert_allclose(got.stiffness, want.stiffness, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(got.frame_grasp, want.frame_grasp, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize('bag', BAGS, ids=[b.name for b in BAGS])
def test_pipeline_and_alert_events_window_by_window(bag):
    """run_pipeline over windows (random sizes) == the whole-recording run_pipeline."""
    config = load_config(bag / 'grasp_monitor.yaml')
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    records = read_wrenches(bag, topics)
    want, ref_core = run_pipeline(config, records, topics)
    want_monitor = ref_core.watch.take_events()
    rng = np.random.default_rng(7)
    for sizes in (random_sizes(rng, len(records), 1, 3000),
                  random_sizes(rng, len(records), 3000, 12000)):
        results = []
        events = AlertEvents()
        got_events, got_monitor = [], []
        core = None
        # blocks of 64 samples: each window's eigenvalues queue on the eigen worker, still
        # there when the next window begins (the bundled bags' windows are < BATCH_CHUNK)
        for result, core, monitor_events in iter_pipeline(
                config, records_windows(records, sizes), topics, chunk_size=64):
            results.append(result)
            got_events += events.add(result)
            got_monitor += monitor_events
        got = concatenate_results(results)
        assert_results_equal(got, want)
        assert got_events == alert_events(want, config.fingers)
        assert got_monitor == want_monitor
        assert dict(core.rejected) == dict(ref_core.rejected)
        assert core.samples == ref_core.samples == len(want.stamp_ns)


def test_monitor_events_come_with_the_window_that_raised_them():
    # Every finger's stamps step back 5 s (more than stale_timeout) halfway: clock_jump. Each
    # Window carries the monitor's events of its own ingest, as one window at a time would.
    bag = ROOT / 'bags' / 'three_finger_hold'
    config = load_config(bag / 'grasp_monitor.yaml')
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    records = read_wrenches(bag, topics)
    middle = int(np.median(records.topics[topics[0]].stamp_ns))
    for r in records.topics.values():
        r.stamp_ns[r.stamp_ns > middle] -= 5_000_000_000
    sizes = random_sizes(np.random.default_rng(11), len(records), 500, 4000)
    reference = MonitorCore(config)
    want = []
    for window in records_windows(records, sizes):
        reference.ingest_window(*_window_inputs(config, window, topics))
        want.append(reference.watch.take_events())
    reference.finish()
    want.append(reference.watch.take_events())
    got = [w.monitor_events for w in iter_pipeline(config, records_windows(records, sizes),
                                                   topics, chunk_size=64)]
    assert got == want
    assert any(e['kind'] == 'clock_jump' for events in got for e in events)


def test_an_abandoned_iteration_cancels_the_window_in_flight(monkeypatch):
    bag = ROOT / 'bags' / 'three_finger_hold'
    config = load_config(bag / 'grasp_monitor.yaml')
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    records = read_wrenches(bag, topics)
    cancelled = []
    original = PendingBatch.cancel

    def cancel(self):
        cancelled.append(self.sequence)
        original(self)
    monkeypatch.setattr(PendingBatch, 'cancel', cancel)
    windows = iter_pipeline(config, records_windows(records, [3000] * 20), topics,
                            chunk_size=16)
    first = next(windows)
    assert len(first.result.stamp_ns) and np.isfinite(first.result.index).all()
    windows.close()   # the second window had begun: cancelled, not left to the worker
    assert cancelled == [2]
    assert first.core.pipeline._batches_completed == 1


def test_window_reader_equals_the_whole_read(tmp_path):
    """iter_wrench_windows yields the recorded order in pieces; a break ends it, error kept."""
    bag = ROOT / 'bags' / 'three_finger_hold'
    topics = ['/f1/wrench', '/f2/wrench', '/f3/wrench']
    want = read_wrenches(bag, topics)
    for engine in ('fast', 'rosbags'):
        for size in (1000, 4096, 10**9):
            windows = iter_wrench_windows(bag, topics, window_messages=size, engine=engine)
            parts = list(windows)
            assert windows.error is None
            assert sum(len(p) for p in parts) == len(want)
            assert all(len(p) >= size for p in parts[:-1])
            for t in topics:
                for name in ('stamp_ns', 'log_ns', 'wrench'):
                    np.testing.assert_array_equal(
                        np.concatenate([getattr(p.topics[t], name) for p in parts]),
                        getattr(want.topics[t], name))
                np.testing.assert_array_equal(
                    [f for p in parts for f in p.topics[t].frame_id_list()],
                    want.topics[t].frame_id_list())
            names = np.array(want.topic_names)
            np.testing.assert_array_equal(
                np.concatenate([names[p.order_topic] for p in parts]), names[want.order_topic])
    # a truncated bag: what came before the break, then the error
    src = next((bag).glob('*.mcap'))
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(src.read_bytes()[:src.stat().st_size * 2 // 3])
    try:
        read_wrenches(cut, topics)
        raise AssertionError('expected a break')
    except Exception as err:  # BagTruncatedError
        partial = err.partial
    windows = iter_wrench_windows(cut, topics, window_messages=3000)
    parts = list(windows)
    assert windows.error is not None
    assert sum(len(p) for p in parts) == len(partial) > 0
    np.testing.assert_array_equal(
        np.concatenate([p.topics['/f1/wrench'].stamp_ns for p in parts]),
        partial.topics['/f1/wrench'].stamp_ns)
