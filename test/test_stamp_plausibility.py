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
Stamp plausibility, clock jumps and the monitor's own alerts (issue #14), in the ROS-free core.

A far-future stamp is rejected as ``stamp_ahead`` and costs that message only; a whole-stream
jump back resets the ordering state and raises ``clock_jump``; one finger going back stays
``out_of_order``; rejections raise ``bad_input`` while they happen and ``not_monitored`` after
``stale_timeout`` of nothing accepted; the per-message and the batch (whole and windowed) paths
apply the same rule.
"""
from pathlib import Path

from grasp_stiffness_ros.core.alerts import alert_level
from grasp_stiffness_ros.core.config import config_from_parameters
from grasp_stiffness_ros.core.conventions import Level
from grasp_stiffness_ros.core.monitor import MonitorCore
from grasp_stiffness_ros.core.param_file import load_parameters
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'three_finger_paper.yaml'
T0 = 1_700_000_000 * 1_000_000_000
DT = 1_000_000  # 1 kHz
FAR = (2 ** 31 - 1) * 1_000_000_000
STALE = 100_000_000  # stale_timeout 0.1 s of the config
NAN6 = (float('nan'),) * 6


def make_config(**changes):
    params = load_parameters(CONFIG)
    params.update(changes)
    return config_from_parameters(params)


def good_wrenches(config):
    """Per finger a wrench of a 3 N contact at the facing pole (f = -P n, m = c x f)."""
    out = []
    for finger in config.contacts:
        n = np.asarray(finger.facing, dtype=float)
        c = np.asarray(finger.fingertip_center, dtype=float) + finger.fingertip_radii[0] * n
        f = -3.0 * n
        out.append(tuple(float(v) for v in np.concatenate([f, np.cross(c, f)])))
    return out


class Feed:
    """Messages to a core, finger by finger per tick, with the clock given or not."""

    def __init__(self, config, clock=True):
        self.core = MonitorCore(config)
        self.good = good_wrenches(config)
        self.clock = clock
        self.states = []
        self.messages = []  # (finger, stamp, wrench, clock) as sent
        #: per message sent: the effective alert set after it (samples' and the monitor's)
        self.effective = []

    def send(self, j, stamp, wrench, clock_ns):
        self.messages.append((j, stamp, wrench, clock_ns))
        self.states += self.core.on_wrench(j, stamp, '', wrench, clock_ns,
                                           clock_ns if self.clock else None)
        last = self.core.last_state
        self.effective.append(set(last.alerts if last else ()) | set(self.core.watch.keys()))

    def ticks(self, n, stamp0, clock0, wrench=None, fingers=(0, 1, 2)):
        for k in range(n):
            for j in fingers:
                w = self.good[j] if wrench is None else wrench
                self.send(j, stamp0 + k * DT + j * 1000, w, clock0 + k * DT + j * 1000 + 200_000)


def test_a_far_future_stamp_is_rejected_and_costs_that_message_only():
    config = make_config()
    for clock in (True, False):
        clean, hostile = Feed(config, clock), Feed(config, clock)
        clean.ticks(600, T0, T0)
        for k in range(600):
            for j in range(3):
                t, c = T0 + k * DT + j * 1000, T0 + k * DT + j * 1000 + 200_000
                hostile.send(j, t, hostile.good[j], c)
                if k in (100, 300) and j == 0:  # f1 also sends a message stamped in 2038
                    hostile.send(0, FAR, hostile.good[0], c)
        assert [s.stamp_ns for s in hostile.states] == [s.stamp_ns for s in clean.states]
        assert len(hostile.states) >= 590
        assert hostile.core.rejected['stamp_ahead'] == 2
        assert hostile.core.rejected['out_of_order'] == 0
        assert hostile.core.finger_rejected[0]['stamp_ahead'] == 2
        # bad_input for f1 at once (before any sample), then held by the samples and cleared
        i = hostile.messages.index((0, FAR, hostile.good[0], T0 + 100 * DT + 200_000))
        assert ('bad_input', 'f1') in hostile.effective[i]
        assert ('bad_input', 'f1') not in hostile.effective[i - 1]
        assert ('bad_input', 'f1') in hostile.effective[i + 3 * 5]
        assert ('bad_input', 'f1') not in hostile.effective[i + 3 * 100]
        assert hostile.core.watch.keys() == ()


def test_every_finger_far_ahead_is_rejected_output_goes_on():
    config = make_config()
    feed = Feed(config)
    feed.ticks(100, T0, T0)
    for j in range(3):
        feed.send(j, FAR + j, feed.good[j], T0 + 100 * DT)
    n = len(feed.states)
    feed.ticks(300, T0 + 100 * DT, T0 + 100 * DT)
    assert feed.core.rejected['stamp_ahead'] == 3
    assert len(feed.states) - n >= 295  # every later tick answered
    assert feed.core.clock_resets == 0


@pytest.mark.parametrize('clock', [True, False], ids=['clock', 'no_clock'])
def test_whole_stream_jump_back_resets_and_raises_clock_jump(clock):
    config = make_config()
    feed = Feed(config, clock)
    feed.ticks(300, T0, T0)
    n = len(feed.states)
    back = T0 - 10 * 1_000_000_000  # every finger 10 s back (an NTP step)
    feed.ticks(300, back, T0 + 300 * DT)
    new = [s for s in feed.states[n:] if s.stamp_ns < T0]
    assert feed.core.clock_resets == 1
    assert len(new) >= 290
    # output resumes within stale_timeout of the jump (stamps of the new time line)
    assert new[0].stamp_ns - back <= STALE
    raised = [e for e in feed.core.watch.events if e['kind'] == 'clock_jump']
    assert [e['event'] for e in raised] == ['raised', 'cleared']
    assert alert_level([('clock_jump', '')]) == Level.WARN
    # and it cleared after alert_clear_samples samples
    assert ('clock_jump', '') not in feed.effective[-1]


def test_clock_jump_forward_of_every_finger_raises_clock_jump():
    """A driver clock 5 s behind steps forward to the node's: within the lead, not a pause."""
    config = make_config()
    feed = Feed(config)
    lag = 5 * 1_000_000_000
    feed.ticks(200, T0 - lag, T0)
    n = len(feed.states)
    feed.ticks(300, T0 + 200 * DT, T0 + 200 * DT)
    assert [e['event'] for e in feed.core.watch.events if e['kind'] == 'clock_jump'] == \
        ['raised', 'cleared']
    after = [s for s in feed.states[n:] if s.stamp_ns >= T0 + 200 * DT]
    assert after and after[0].stamp_ns - (T0 + 200 * DT) <= STALE
    assert len(after) >= 280
    assert feed.core.rejected['out_of_order'] == 0


def test_a_pause_of_the_whole_stream_is_no_clock_jump():
    config = make_config()
    feed = Feed(config)
    feed.ticks(100, T0, T0)
    feed.ticks(100, T0 + 5_000_000_000, T0 + 5_000_000_000)
    assert not [e for e in feed.core.watch.events if e['kind'] == 'clock_jump']
    assert feed.core.rejected['stamp_ahead'] == 0


def test_one_finger_going_back_stays_out_of_order():
    config = make_config()
    feed = Feed(config)
    feed.ticks(200, T0, T0)
    n = len(feed.states)
    for k in range(200, 1200):
        t, c = T0 + k * DT, T0 + k * DT + 200_000
        feed.send(0, t - 10 * 1_000_000_000, feed.good[0], c)  # f1 10 s back
        feed.send(1, t + 1000, feed.good[1], c)
        feed.send(2, t + 2000, feed.good[2], c)
    assert feed.core.clock_resets == 0
    assert feed.core.finger_rejected[0]['out_of_order'] == 1000
    later = feed.states[n:]
    # f2 and f3 go on without f1 once sync_wait_timeout (0.5 s) of arrivals has passed
    assert len(later) >= 450
    assert later[-1].fingers[0].status == 'stale'
    assert ('bad_input', 'f1') in feed.effective[-1]


def test_all_finger_nan_raises_bad_input_at_once_and_not_monitored_after_stale_timeout():
    config = make_config()
    feed = Feed(config)
    feed.ticks(200, T0, T0)
    start = len(feed.messages)
    fault_clock = T0 + 200 * DT
    feed.ticks(2000, T0 + 200 * DT, fault_clock, wrench=NAN6)  # 2 s of NaN on every finger
    end = len(feed.messages)
    feed.ticks(300, T0 + 2200 * DT, T0 + 2200 * DT)
    core = feed.core
    assert core.rejected['bad_input'] == 6000
    # during the fault: never OK; bad_input per finger from its first rejection on
    for i in range(start, end):
        j, _, _, clock = feed.messages[i]
        active = feed.effective[i]
        assert active and alert_level(active) >= Level.WARN
        assert ('bad_input', config.fingers[j]) in active
        if clock - fault_clock > STALE + 2 * DT:
            assert ('not_monitored', '') in active
            assert alert_level(active) == Level.ERROR
    nm = [e for e in core.watch.events if e['kind'] == 'not_monitored']
    assert [e['event'] for e in nm] == ['raised', 'cleared']
    assert STALE < nm[0]['stamp_ns'] - fault_clock <= STALE + 2 * DT
    assert nm[0]['level'] == int(Level.ERROR)
    # cleared after alert_clear_samples good samples; bad_input too (the samples' own rule)
    assert nm[1]['stamp_ns'] > T0 + 2200 * DT
    assert not feed.effective[-1]


def test_the_node_timer_rule_raises_not_monitored_while_messages_arrive():
    """tick(): nothing computed although messages arrive and are accepted (all unmatched)."""
    config = make_config()
    core = MonitorCore(config)
    good = good_wrenches(config)
    for k in range(50):
        for j in range(3):
            core.on_wrench(j, T0 + k * DT, '', good[j], T0 + k * DT, T0 + k * DT)
    assert not core.tick(T0 + 55 * DT)
    last = core.samples
    # 100 Hz with f2 and f3 3 and 6 ms after f1: no sample completes within sync_slop
    raised_at = None
    for k in range(1, 120):
        t = T0 + 50 * DT + k * 10 * DT
        for j in range(3):
            core.on_wrench(j, t + j * 3 * DT, '', good[j], t + j * 3 * DT, t + j * 3 * DT)
        if core.tick(t + 7 * DT) and raised_at is None:
            raised_at = t + 7 * DT
    assert core.samples == last and core.rejected['unmatched'] > 200
    assert core.rejected['bad_input'] == 0
    # after stale_timeout + sync_wait_timeout (the synchronizer's designed wait) of no sample
    wait = STALE + int(config.sync_wait_timeout * 1e9)
    assert raised_at is not None and wait < raised_at - (T0 + 49 * DT) <= wait + 20 * DT
    assert ('not_monitored', '') in core.watch.keys()
    # without any message for stale_timeout the watchdog's stale speaks, not this rule
    quiet = MonitorCore(config)
    for j in range(3):
        quiet.on_wrench(j, T0, '', good[j], None, T0)
    assert not quiet.tick(T0 + 10 * STALE)


def _recording(config, hostile=True, jump=False):
    """Make a recording (per finger arrays, arrival order) with far-future stamps, a NaN gap."""
    rng = np.random.default_rng(3)
    good = good_wrenches(config)
    rows = []  # (finger, stamp, wrench, log)
    for k in range(3000):
        for j in range(3):
            t = T0 + k * DT + int(rng.integers(0, 200_000))
            log = t + int(rng.integers(100_000, 300_000))
            if jump and k >= 2000:  # every finger 20 s back; the log times go on
                t -= 20_000_000_000
            w = NAN6 if hostile and 1200 <= k < 1500 else good[j]
            rows.append((j, t, w, log))
            if hostile and j == 0 and k % 250 == 7:
                rows.append((0, FAR + k, good[0], log + 100_000))
    rows.sort(key=lambda r: r[3])
    stamps = [np.array([r[1] for r in rows if r[0] == j], np.int64) for j in range(3)]
    wrenches = [np.array([r[2] for r in rows if r[0] == j], float) for j in range(3)]
    logs = [np.array([r[3] for r in rows if r[0] == j], np.int64) for j in range(3)]
    counters = [0, 0, 0]
    order = []
    for r in rows:
        order.append((r[0], counters[r[0]]))
        counters[r[0]] += 1
    frame_ok = [np.ones(len(s), bool) for s in stamps]
    return rows, stamps, frame_ok, wrenches, np.array(order, np.int64), logs


def _nm_events(core):
    return [(e['stamp_ns'], e['kind'], e['event']) for e in core.watch.events
            if e['kind'] in ('not_monitored', 'clock_jump')]


@pytest.mark.parametrize('jump', [False, True], ids=['no_jump', 'jump_back'])
@pytest.mark.parametrize('clock', [True, False], ids=['clock', 'no_clock'])
def test_per_message_whole_and_windowed_paths_apply_the_same_rule(jump, clock):
    config = make_config()
    rows, stamps, frame_ok, wrenches, order, logs = _recording(config, jump=jump)
    clocks = logs if clock else None
    live = MonitorCore(config)
    states = []
    for j, t, w, log in rows:
        states += live.on_wrench(j, t, '', w, log, log if clock else None)
    states += live.flush()
    whole = MonitorCore(config)
    rec = whole.ingest_recording(stamps, frame_ok, wrenches, order[:, 0], order[:, 1], logs,
                                 clocks)
    result = whole.pipeline.update_many(rec.samples.stamp_ns, np.full(
        (len(rec.samples), 3, 6), np.nan), rec.samples.stale, rec.rejected)
    assert rec.samples.stamp_ns.tolist() == [s.stamp_ns for s in states]
    assert len(result.stamp_ns) == len(states)
    assert whole.rejected == live.rejected
    assert whole.rejected['stamp_ahead'] == 12 if clock else whole.rejected['stamp_ahead'] >= 12
    assert whole.clock_resets == live.clock_resets == (1 if jump else 0)
    if not jump:
        assert whole.rejected['out_of_order'] == 0
    assert _nm_events(whole) == _nm_events(live)
    if clock:
        assert ('not_monitored', 'raised') in [e[1:] for e in _nm_events(live)]
    if jump:
        assert [e[2] for e in _nm_events(live) if e[1] == 'clock_jump'] == ['raised', 'cleared']
        assert len(states) >= 2690  # 3000 ticks but the 300 of NaN, the jump costs one
    # windowed, several window sizes: the same samples and the same events
    M = len(order)
    for size in (997, 4000, M):
        core = MonitorCore(config)
        got = []
        for a in range(0, M, size):
            part = order[a:a + size]
            per = [part[part[:, 0] == j, 1] for j in range(3)]
            start = [int(p[0]) if len(p) else 0 for p in per]
            local = part.copy()
            for j in range(3):
                local[local[:, 0] == j, 1] -= start[j]
            r = core.ingest_window([stamps[j][per[j]] for j in range(3)],
                                   [frame_ok[j][per[j]] for j in range(3)],
                                   [wrenches[j][per[j]] for j in range(3)], local[:, 0],
                                   local[:, 1], [logs[j][per[j]] for j in range(3)],
                                   None if clocks is None else
                                   [logs[j][per[j]] for j in range(3)])
            got += r.samples.stamp_ns.tolist()
        got += core.finish().samples.stamp_ns.tolist()
        assert got == rec.samples.stamp_ns.tolist(), size
        assert _nm_events(core) == _nm_events(whole), size
        assert core.rejected == whole.rejected
