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
"""Stamp-only grouping: hand-made stamp sequences with known samples."""
import itertools
import random

from grasp_stiffness_ros.core.sync import StampSynchronizer

MS = 1_000_000
SLOP = MS // 2
STALE = 100 * MS


def run(sync, events, final=True):
    samples = []
    for finger, stamp in events:
        out = sync.push(finger, stamp, (finger, stamp))
        samples.extend(out or [])
    if final:
        samples.extend(sync.flush())
    return samples


def test_aligned_fingers_make_one_sample_per_period():
    sync = StampSynchronizer(3, SLOP, STALE)
    events = [(f, 1000 * MS + k * MS + f * 100_000) for k in range(50) for f in range(3)]
    samples = run(sync, events)
    assert len(samples) == 50
    for k, s in enumerate(samples):
        assert s.reference_ns == 1000 * MS + k * MS
        assert s.stamp_ns == 1000 * MS + k * MS + 200_000  # latest stamp in the sample
        assert [w[0] for w in s.wrenches] == [0, 1, 2]
        assert s.stale == (False, False, False)


def test_result_does_not_depend_on_arrival_order():
    rng = random.Random(3)
    events = [(f, 5000 * MS + k * MS + rng.randrange(0, 300_000)) for k in range(200)
              for f in range(3)]
    reference = run(StampSynchronizer(3, SLOP, STALE), sorted(events, key=lambda e: e[1]))
    # Each finger's own messages stay in order, but the topics interleave arbitrarily
    # (bounded delay), as DDS delivers them.
    for trial in range(5):
        per_finger = [[e for e in events if e[0] == f] for f in range(3)]
        shuffled = []
        cursors = [0, 0, 0]
        while any(c < len(p) for c, p in zip(cursors, per_finger)):
            f = rng.choice([i for i in range(3) if cursors[i] < len(per_finger[i])])
            # Deliver a burst of up to 5 messages from one finger (bounded reordering).
            for _ in range(rng.randrange(1, 6)):
                if cursors[f] < len(per_finger[f]):
                    shuffled.append(per_finger[f][cursors[f]])
                    cursors[f] += 1
        got = run(StampSynchronizer(3, SLOP, STALE), shuffled)
        assert [(s.stamp_ns, s.wrenches, s.stale) for s in got] == \
               [(s.stamp_ns, s.wrenches, s.stale) for s in reference]


def test_nearest_within_slop_and_unmatched_dropped():
    sync = StampSynchronizer(2, SLOP, STALE)
    t0 = 10_000 * MS
    # finger 1 is 0.7 ms late: outside the slop for the first window.
    events = [(0, t0), (1, t0 + 700_000), (0, t0 + MS), (1, t0 + MS + 700_000)]
    samples = run(sync, events)
    assert [(s.wrenches[0][1], s.wrenches[1][1]) for s in samples] == [
        (t0 + MS, t0 + 700_000)]  # the 2nd window pairs f1@0.7 with f0@1.0
    assert sync.unmatched == [1, 1]  # f0@0 alone (f1 not stale), f1@1.7 alone at the end


def test_silent_finger_becomes_stale_and_resumes():
    sync = StampSynchronizer(3, SLOP, STALE)
    t0 = 0
    events = []
    for k in range(1000):
        for f in range(3):
            if f == 1 and 200 <= k < 500:
                continue  # finger 1 silent for 300 ms
            events.append((f, t0 + k * MS + f * 1000))
    samples = run(sync, events, final=False)
    by_ref = {s.reference_ns // MS: s for s in samples}
    # Within stale_timeout of its last stamp the sample is incomplete (dropped, counted)...
    assert all(k not in by_ref for k in range(200, 300))
    assert sync.unmatched[0] == 100 and sync.unmatched[2] == 100
    # ...then finger 1 is stale and the others go on without it...
    for k in range(301, 500):
        assert by_ref[k].stale == (False, True, False)
        assert by_ref[k].wrenches[1] is None
    # ...and it is back as soon as it publishes again.
    assert by_ref[500].stale == (False, False, False)
    assert by_ref[999 - 1].wrenches[1] is not None


def test_out_of_order_and_duplicates_are_dropped():
    sync = StampSynchronizer(1, SLOP, STALE)
    samples = run(sync, [(0, s) for s in (5 * MS, 6 * MS, 6 * MS, 4 * MS, 7 * MS)])
    assert sync.out_of_order == [2]
    assert [s.stamp_ns for s in samples] == [5 * MS, 6 * MS, 7 * MS]


def test_never_publishing_finger_does_not_block():
    sync = StampSynchronizer(2, SLOP, STALE)
    samples = run(sync, [(0, k * MS) for k in range(300)], final=False)
    # the first 100 ms are dropped (finger 1 not yet stale); then samples flow, each held
    # back stale_timeout / 2 while finger 1 is silent
    assert len(samples) == 300 - 101 - 50  # refs 0..100 ms dropped, 250..299 ms held
    assert all(s.stale == (False, True) for s in samples)
    assert len(sync.flush()) == 50


def test_every_interleaving_of_small_case_agrees():
    events = [(0, 0), (1, 100), (0, MS), (1, MS + 100), (2, 50), (2, MS + 50)]
    results = set()
    for perm in itertools.permutations(events):
        per_finger_ordered = all(
            [e[1] for e in perm if e[0] == f] == sorted(e[1] for e in perm if e[0] == f)
            for f in range(3))
        if not per_finger_ordered:
            continue
        got = run(StampSynchronizer(3, SLOP, STALE), perm)
        results.add(tuple((s.stamp_ns, s.wrenches) for s in got))
    assert len(results) == 1


def test_dropout_result_does_not_depend_on_delivery_bursts():
    """A finger silent for 300 ms, then back; topics delivered in bursts of up to 20 ms."""
    rng = random.Random(8)
    events = []
    for k in range(1000):
        for f in range(3):
            if f == 1 and 400 <= k < 700:
                continue
            events.append((f, k * MS + f * 100_000 + rng.randrange(0, 100_000)))
    reference = run(StampSynchronizer(3, SLOP, STALE), sorted(events, key=lambda e: e[1]))
    for trial in range(4):
        # deliver each finger's stream with its own, varying delay of up to 20 ms
        delay = {f: [rng.randrange(0, 20 * MS) for _ in range(1000)] for f in range(3)}
        arrivals = []
        for f in range(3):
            mine = [e for e in events if e[0] == f]
            t = 0
            for i, e in enumerate(mine):
                t = max(t, e[1] + delay[f][i // 50])  # in order per finger, bursty
                arrivals.append((t, e))
        arrivals.sort(key=lambda a: a[0])
        got = run(StampSynchronizer(3, SLOP, STALE), [e for _, e in arrivals])
        assert [(s.stamp_ns, s.wrenches, s.stale) for s in got] == \
               [(s.stamp_ns, s.wrenches, s.stale) for s in reference]


def _push_many_vs_push(streams, slop=SLOP, stale=STALE):
    """push_many() on whole streams equals push() of every stamp (stamp order) then flush()."""
    import numpy as np
    F = len(streams)
    live = StampSynchronizer(F, slop, stale)
    events = sorted((t, f, k) for f, s in enumerate(streams) for k, t in enumerate(s))
    expected = []
    for t, f, k in events:
        expected.extend(live.push(f, t, k) or [])
    expected.extend(live.flush())
    offline = StampSynchronizer(F, slop, stale)
    got = offline.push_many([np.asarray(s, dtype=np.int64) for s in streams])
    assert len(got) == len(expected)
    for i, s in enumerate(expected):
        assert int(got.stamp_ns[i]) == s.stamp_ns and int(got.reference_ns[i]) == s.reference_ns
        assert got.index[i].tolist() == [-1 if w is None else w for w in s.wrenches]
        assert tuple(got.stale[i].tolist()) == s.stale
    assert offline.unmatched == live.unmatched
    return len(expected)


def test_push_many_equals_push_and_flush_on_aligned_streams():
    streams = [[1000 * MS + k * MS + f * 100_000 for k in range(5000)] for f in range(3)]
    assert _push_many_vs_push(streams) == 5000


def test_push_many_equals_push_and_flush_on_irregular_streams():
    """Jitter beyond the slop, dropouts, a finger ending early and one starting late."""
    rng = random.Random(11)
    for trial in range(30):
        F = rng.randint(1, 4)
        streams = []
        for f in range(F):
            n = rng.randint(0, 400)
            start = rng.choice([0, 0, 50, 300])
            jitter = rng.choice([0, 200_000, 700_000, 3 * MS])
            s = sorted({2000 * MS + (start + k) * MS + rng.randrange(0, jitter + 1)
                        for k in range(n) if rng.random() > rng.choice([0.0, 0.05, 0.5])})
            streams.append(s)
        _push_many_vs_push(streams, stale=rng.choice([STALE, 5 * MS, 2 * MS]))


def test_push_many_keeps_the_rule_state_for_later_pushes():
    import numpy as np
    streams = [[1000 * MS + k * MS + f * 100_000 for k in range(300)] for f in range(2)]
    sync = StampSynchronizer(2, SLOP, STALE)
    sync.push_many([np.asarray(s) for s in streams])
    # a stamp older than the last emitted reference is out of order, as after push()+flush()
    assert sync.push(0, 1000 * MS + 200 * MS, None) is None
    assert sync.push(0, 1000 * MS + 300 * MS, None) == []


def test_push_many_in_pieces_equals_push_then_flush():
    """push_many(final=False) piece by piece, then flush(): the samples of push() of each stamp."""
    import numpy as np
    rng = random.Random(5)
    for trial in range(30):
        F = rng.randint(1, 4)
        slop = rng.choice([SLOP, 3 * MS])
        streams = []
        for f in range(F):
            jitter = rng.choice([0, 200_000, 700_000])
            s = sorted({2000 * MS + k * MS + rng.randrange(0, jitter + 1)
                        for k in range(300) if rng.random() > rng.choice([0.0, 0.05])})
            streams.append(s)
        live = StampSynchronizer(F, slop, STALE)
        events = sorted((t, f, k) for f, s in enumerate(streams) for k, t in enumerate(s))
        expected = []
        for t, f, k in events:
            expected.extend(live.push(f, t, k) or [])
        expected.extend(live.flush())
        pieces = StampSynchronizer(F, slop, STALE)
        got = []
        start = 0
        while start < len(events):
            part = events[start:start + rng.randint(1, 60)]
            start += len(part)
            out = pieces.push_many(
                [np.array([t for t, f, _ in part if f == j], dtype=np.int64) for j in range(F)],
                [np.array([k for _, f, k in part if f == j], dtype=np.int64) for j in range(F)],
                final=False)
            got += [(int(out.stamp_ns[i]), out.index[i].tolist(), out.stale[i].tolist())
                    for i in range(len(out))]
        got += [(s.stamp_ns, [-1 if w is None else w for w in s.wrenches], list(s.stale))
                for s in pieces.flush()]
        assert got == [(s.stamp_ns, [-1 if w is None else w for w in s.wrenches], list(s.stale))
                       for s in expected]
        assert pieces.unmatched == live.unmatched
