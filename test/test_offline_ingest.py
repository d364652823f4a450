"""
MonitorCore.ingest_recording (the offline analysis) gives exactly the samples, corrected
wrenches, bad_input flags and counters of MonitorCore.ingest called per message (the node).
"""
from pathlib import Path

import numpy as np
import pytest

from grasp_stiffness_ros.bag.reader import read_wrenches
from grasp_stiffness_ros.core.config import load_config, load_parameters
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.monitor import MonitorCore

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / 'bags').iterdir() if (p / 'metadata.yaml').exists())


def streaming(config, stamps, frames, wrenches, order):
    core = MonitorCore(config)
    out = []
    for j, k in order:
        for s in core.ingest(j, int(stamps[j][k]), frames[j][k], tuple(wrenches[j][k])):
            out.append((s, core.take_rejected(s)))
    for s in core.sync.flush():
        out.append((s, core.take_rejected(s)))
    core._collect_sync_counts()
    return core, out


def offline(config, stamps, frames, wrenches, order):
    core = MonitorCore(config)
    frame_ok = [np.array([f == c.frame_id for f in fr], bool)
                for fr, c in zip(frames, config.contacts)]
    order = np.asarray(order)
    rec = core.ingest_recording([np.asarray(s) for s in stamps], frame_ok,
                                [np.asarray(w) for w in wrenches], order[:, 0], order[:, 1])
    return core, rec


def compare(config, stamps, frames, wrenches, order):
    live, expected = streaming(config, stamps, frames, wrenches, order)
    core, rec = offline(config, stamps, frames, wrenches, order)
    assert len(rec.samples) == len(expected)
    for (s, flags), got, got_flags in zip(expected, rec.samples, rec.rejected.tolist()):
        assert (got.stamp_ns, got.reference_ns, got.stale) == (s.stamp_ns, s.reference_ns,
                                                              s.stale)
        for j, w in enumerate(s.wrenches):
            if w is None:
                assert got.wrenches[j] is None
            else:
                np.testing.assert_allclose(rec.corrected[j][got.wrenches[j]], w, rtol=1e-12,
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
                [p.wrench for p in per], order)
    assert n > 2000


@pytest.mark.parametrize('seed', range(6))
def test_fuzzed_streams(seed):
    """Jitter, dropouts, reversed/duplicate stamps, NaN, wrong frames, silent fingers."""
    rng = np.random.default_rng(seed)
    values = load_parameters(ROOT / 'config' / 'three_finger_paper.yaml')
    values['contacts.f2.frame_id'] = 'f2_link'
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
    assert compare(config, stamps, frames, wrenches, order) > 100
