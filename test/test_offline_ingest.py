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
The offline analysis gives exactly the node's samples.

MonitorCore.ingest_recording gives the samples, corrected wrenches, bad_input flags and
counters of MonitorCore.ingest called per message (the node).
"""
from pathlib import Path

from grasp_stiffness_ros.bag.reader import read_wrenches
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.param_file import load_config, load_parameters
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())


def streaming(config, stamps, frames, wrenches, order, arrivals=None):
    core = MonitorCore(config)
    out = []
    for j, k in order:
        arrival = None if arrivals is None else int(arrivals[j][k])
        for s in core.ingest(j, int(stamps[j][k]), frames[j][k], tuple(wrenches[j][k]),
                             arrival):
            out.append((s, core.take_rejected(s)))
    for s in core.sync.flush():
        out.append((s, core.take_rejected(s)))
    core._collect_sync_counts()
    return core, out


def offline(config, stamps, frames, wrenches, order, arrivals=None):
    core = MonitorCore(config)
    frame_ok = [np.array([f == c.frame_id for f in fr], bool)
                for fr, c in zip(frames, config.contacts)]
    order = np.asarray(order)
    rec = core.ingest_recording([np.asarray(s) for s in stamps], frame_ok,
                                [np.asarray(w) for w in wrenches], order[:, 0], order[:, 1],
                                arrivals)
    return core, rec


def compare(config, stamps, frames, wrenches, order, arrivals=None):
    live, expected = streaming(config, stamps, frames, wrenches, order, arrivals)
    core, rec = offline(config, stamps, frames, wrenches, order, arrivals)
    assert len(rec.samples) == len(expected)
    got = rec.samples
    for i, ((s, flags), got_flags) in enumerate(zip(expected, rec.rejected.tolist())):
        assert (int(got.stamp_ns[i]), int(got.reference_ns[i]), tuple(got.stale[i].tolist())) \
            == (s.stamp_ns, s.reference_ns, s.stale)
        for j, w in enumerate(s.wrenches):
            if w is None:
                assert got.index[i, j] == -1
            else:
                np.testing.assert_allclose(rec.corrected[j][got.index[i, j]], w, rtol=1e-12,
                                           atol=1e-12)
        assert got_flags == list(flags)
    assert dict(core.rejected) == dict(live.rejected)
    assert [dict(c) for c in core.finger_rejected] == [dict(c) for c in live.finger_rejected]
    assert [sorted(p) for p in core._pending] == [sorted(p) for p in live._pending]
    np.testing.assert_allclose([g.bias for g in core.gates], [g.bias for g in live.gates],
                               rtol=1e-12, atol=1e-15)
    return len(expected)


@pytest.mark.parametrize('bag', BAGS, ids=[b.name for b in BAGS])
def test_bundled_bags(bag):
    config = load_config(bag / 'grasp_monitor.yaml')
    topics = ['/' + f.wrench_topic.lstrip('/') for f in config.contacts]
    rec = read_wrenches(bag, topics)
    per = [rec.topics[t] for t in topics]
    tmap = {rec.topic_names.index(t): j for j, t in enumerate(topics)}
    order = [(tmap[t], k) for t, k in zip(rec.order_topic.tolist(), rec.order_index.tolist())]
    n = compare(config, [p.stamp_ns for p in per], [p.frame_id_list() for p in per],
                [p.wrench for p in per], order, [p.log_ns for p in per])
    assert n > 2000


@pytest.mark.parametrize('seed', range(8))
def test_fuzzed_streams(seed):
    """Jitter, dropouts, reversed/duplicate stamps, NaN, wrong frames, silent fingers."""
    rng = np.random.default_rng(seed)
    values = load_parameters(ROOT / 'config' / 'three_finger_paper.yaml')
    values['contacts.f2.frame_id'] = 'f2_link'
    if seed >= 6:
        values['sync_slop'] = 0.0025  # wider than the period: a stamp may serve two windows
    values['tare_at_start'] = bool(seed % 2)
    values['tare_samples'] = 7
    values['wrench_filter_cutoff'] = 0.0 if seed < 4 else 40.0
    config = config_from_parameters(values)
    stamps, frames, wrenches = [], [], []
    for j in range(3):
        n = 600
        t = 10**18 + np.arange(n) * 1_000_000 + rng.integers(0, 300_000, n)
        if seed >= 2 and j == 1:
            t[200:260] += 0  # keep, but drop a burst below
            keep = np.ones(n, bool)
            keep[200:200 + 150 * (seed % 3 + 1)] = False  # a silent finger
            t = t[keep]
        t = t.copy()
        swap = rng.choice(len(t) - 1, 5, replace=False)
        t[swap], t[swap + 1] = t[swap + 1].copy(), t[swap].copy()
        dup = rng.choice(len(t) - 1, 3, replace=False)
        t[dup + 1] = t[dup]
        w = rng.normal(scale=2.0, size=(len(t), 6))
        w[rng.random(len(t)) < 0.01, 0] = np.nan
        w[rng.random(len(t)) < 0.005, 4] = np.inf
        fr = ['f2_link' if (j != 1 or rng.random() > 0.02) else 'base' for _ in t]
        stamps.append(t)
        frames.append(fr)
        wrenches.append(w)
    # Arrival order: by stamp plus a per-message transport delay (bounded reordering).
    arrivals = [(int(t) + int(rng.integers(0, 400_000)), j, k)
                for j in range(3) for k, t in enumerate(stamps[j])]
    # each finger's own messages keep their order
    by_finger = [sorted(a[0] for a in arrivals if a[1] == j) for j in range(3)]
    arrivals = [(by_finger[j][k], j, k) for j in range(3) for k in range(len(stamps[j]))]
    arrivals.sort()
    order = [(j, k) for _, j, k in arrivals]
    when = [np.zeros(len(stamps[j]), np.int64) for j in range(3)]
    for t, j, k in arrivals:
        when[j][k] = t
    assert compare(config, stamps, frames, wrenches, order, when) > 100


def test_backlogged_round_robin_delivery_gives_the_recorded_result():
    """
    Deliver a backlog round-robin: the samples equal the recorded order.

    A node that falls behind takes one message per topic in turn (rclpy's executor), so a
    finger back from a dropout is processed far ahead of the others: with arrival times the
    synchronizer keeps waiting for the lagging fingers, and the samples equal the recorded order.
    """
    from collections import deque
    bag = ROOT / 'bags' / 'sensor_dropout'
    config = load_config(bag / 'grasp_monitor.yaml')
    topics = ['/f1/wrench', '/f2/wrench', '/f3/wrench']
    rec = read_wrenches(bag, topics)
    per = [rec.topics[t] for t in topics]
    tmap = {rec.topic_names.index(t): j for j, t in enumerate(topics)}
    log = [(tmap[t], k) for t, k in zip(rec.order_topic.tolist(), rec.order_index.tolist())]

    def samples(order, arrivals):
        core = MonitorCore(config)
        out = []
        for (j, k), arrival in zip(order, arrivals):
            p = per[j]
            out += core.ingest(j, int(p.stamp_ns[k]), p.frame_id(k), tuple(p.wrench[k]),
                               arrival)
        out += core.sync.flush()
        return [(s.stamp_ns, s.stale) for s in out], dict(core.rejected)

    reference = samples(log, [int(per[j].log_ns[k]) for j, k in log])
    for capacity in (2.0, 2.5, 2.9):  # messages processed per ms; 3 arrive per ms
        queues = [deque() for _ in range(3)]
        arrivals = sorted((int(per[j].log_ns[k]), j, k) for j, k in log)
        t, i, budget, turn = arrivals[0][0], 0, 0.0, 0
        order, when = [], []
        while i < len(arrivals) or any(queues):
            while i < len(arrivals) and arrivals[i][0] <= t:
                queues[arrivals[i][1]].append(arrivals[i][2])
                i += 1
            budget += capacity
            while budget >= 1 and any(queues):
                j = turn % 3  # one message per ready topic in turn
                turn += 1
                if queues[j]:
                    order.append((j, queues[j].popleft()))
                    when.append(t)  # processed (arrives at the core) now
                    budget -= 1
            t += 1_000_000
        assert samples(order, when) == reference
