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
"""Alert set with clearing hysteresis, levels and the message format of docs/design.md §5."""
from grasp_stiffness_ros.core.alerts import alert_level, alert_message, AlertTracker
from grasp_stiffness_ros.core.conventions import Level


def test_raise_is_immediate_clear_needs_consecutive_releases():
    t = AlertTracker(['f1', 'f2'], clear_samples=3)
    key = ('slip_risk', 'f1')
    assert t.step([key], []) is True
    assert t.active == (key,)
    # Neither raised nor released (inside the hysteresis band): holds, and resets the count.
    assert t.step([], [key]) is False
    assert t.step([], []) is False
    assert t.step([], [key]) is False
    assert t.step([], [key]) is False
    assert t.active == (key,)
    assert t.step([], [key]) is True  # third consecutive release
    assert t.active == ()


def test_canonical_order_and_message():
    t = AlertTracker(['f1', 'f2', 'f3'], clear_samples=1)
    t.step([('hertz_validity', 'f3'), ('stale', 'f2'), ('hertz_validity', 'f1'),
            ('unstable', '')], [])
    assert t.active == (('unstable', ''), ('stale', 'f2'), ('hertz_validity', 'f1'),
                        ('hertz_validity', 'f3'))
    assert alert_message(t.active) == 'unstable; stale: f2; hertz_validity: f1, f3'
    assert alert_level(t.active) == Level.STALE
    assert alert_level(()) == Level.OK
    assert alert_level([('unstable', ''), ('contact_lost', 'f1')]) == Level.ERROR


def test_vectorised_tracker_equals_sequential():
    import numpy as np

    rng = np.random.default_rng(2)
    for clear in (1, 2, 3, 7):
        for p_raise in (0.01, 0.1, 0.4):
            n, k = 600, 4
            roll = rng.random((n, k))
            raised = roll < p_raise
            released = roll > 0.3  # some samples hold (neither)
            keys = [('unstable', ''), ('slip_risk', 'a'), ('stale', 'b'), ('bad_input', 'c')]
            t = AlertTracker(['a', 'b', 'c'], clear_samples=clear)
            expected = []
            for i in range(n):
                t.step([keys[j] for j in range(k) if raised[i, j]],
                       [keys[j] for j in range(k) if released[i, j] and not raised[i, j]])
                expected.append([key in t.active for key in keys])
            batch = AlertTracker(['a', 'b', 'c'], clear_samples=clear)
            got = batch.step_many(keys, raised, released)
            assert got.tolist() == expected
            assert batch.state() == t.state()
            # Continuing from a carried state equals one long run.
            half = n // 2
            split = AlertTracker(['a', 'b', 'c'], clear_samples=clear)
            first = split.step_many(keys, raised[:half], released[:half])
            second = split.step_many(keys, raised[half:], released[half:])
            assert np.vstack([first, second]).tolist() == expected


def test_vectorised_tracker_from_any_carried_state():
    """A carried count at or beyond clear_samples (clear_samples lowered by reconfigure) too."""
    import numpy as np

    rng = np.random.default_rng(3)
    keys = [('unstable', ''), ('slip_risk', 'a'), ('stale', 'b'), ('bad_input', 'c'),
            ('stale', 'a'), ('hertz_validity', 'b')]
    k = len(keys)
    for _ in range(500):
        clear = int(rng.integers(1, 6))
        n = int(rng.integers(0, 30))
        roll = rng.random((n, k))
        raised = roll < rng.uniform(0.0, 0.3) * rng.random(k)
        released = roll > rng.uniform(0.0, 0.6)
        initial = np.where(rng.random(k) < 0.5, rng.integers(0, clear + 3, k), -1)
        t = AlertTracker(['a', 'b', 'c'], clear_samples=clear)
        t.set_state({keys[j]: int(initial[j]) for j in range(k) if initial[j] >= 0})
        expected = []
        for i in range(n):
            t.step([keys[j] for j in range(k) if raised[i, j]],
                   [keys[j] for j in range(k) if released[i, j]])
            expected.append([key in t.active for key in keys])
        batch = AlertTracker(['a', 'b', 'c'], clear_samples=clear)
        batch.set_state({keys[j]: int(initial[j]) for j in range(k) if initial[j] >= 0})
        got = batch.step_many(keys, raised, released)
        assert got.shape == (n, k) and got.tolist() == expected
        assert batch.state() == t.state()


def test_step_many_refuses_an_active_key_without_a_column():
    import numpy as np
    import pytest

    t = AlertTracker(['a'], clear_samples=2)
    t.step([('stale', 'a')], [])
    with pytest.raises(ValueError, match='stale'):
        t.step_many([('unstable', '')], np.zeros((3, 1), bool), np.ones((3, 1), bool))
