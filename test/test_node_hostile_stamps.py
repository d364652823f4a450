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
Hostile live input over real DDS (issue #14): the node's output resumes, it is never OK blind.

A far-future stamp (``sec = 2**31 - 1``) costs that message only; a whole-stream clock jump
back resets the synchronizer and raises ``clock_jump``; NaN on every finger raises ``bad_input``
per finger at once and ``not_monitored`` (ERROR) after ``stale_timeout``, and neither ``~/alert``
nor the ``/diagnostics`` grasp status reads OK until good samples return. The assertions are on
what arrived (counts with margins, generous timeouts): the machine may be loaded.
"""
from __future__ import annotations

import os
import sys
import time

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(31)  # this run's domain + 31, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from grasp_stiffness_ros.core.conventions import Level  # noqa: E402
from node_support import (  # noqa: E402
    base_parameters, diag_values, DT_NS, forward_wrench, Harness, level_of, T0_NS)
import pytest  # noqa: E402

FAR_NS = (2 ** 31 - 1) * 1_000_000_000
NAN6 = (float('nan'),) * 6
PARAMS = {'alert_clear_samples': 5, 'diagnostic_period': 0.1}


@pytest.fixture
def harness():
    with Harness({**base_parameters(), **PARAMS}) as h:
        yield h


class Feed:
    """Good wrenches of the three fingers at 1 kHz of stamps."""

    def __init__(self, h: Harness, stamp: int = T0_NS) -> None:
        self.h = h
        self.good = [forward_wrench(f, 3.0) for f in h.config.contacts]
        self.stamp = stamp
        self.sent = [0, 0, 0]

    def send(self, j: int, stamp: int, wrench) -> None:
        self.h.publish(j, stamp, wrench)
        self.sent[j] += 1

    def samples(self, n: int, wrench=None) -> None:
        for k in range(n):
            self.stamp += DT_NS
            for j in range(3):
                self.send(j, self.stamp + j * 1000, self.good[j] if wrench is None else wrench)
            if k % 40 == 39:
                for _ in range(40):
                    self.h.executor.spin_once(timeout_sec=0.0)

    def received_all(self) -> bool:
        return self.h.node._rate.counts == self.sent


def messages(h: Harness, first: int = 0) -> list[str]:
    return [a.message for a in h.alerts[first:]]


def test_a_far_future_stamp_costs_one_message(harness):
    h = harness
    feed = Feed(h)
    feed.samples(50)
    assert h.spin_until(feed.received_all, timeout=60.0)
    n = len(h.index)
    first = len(h.alerts)
    feed.send(0, FAR_NS, feed.good[0])  # f1 stamped in 2038
    feed.samples(400)
    assert h.spin_until(feed.received_all, timeout=60.0)
    assert h.spin_until(lambda: len(h.index) - n >= 395, timeout=30.0), len(h.index) - n
    monitor = h.node.monitor
    assert monitor.rejected['stamp_ahead'] == 1
    assert monitor.finger_rejected[0]['out_of_order'] == 0
    # bad_input for f1 was shown, and cleared by the good samples that followed
    assert h.spin_until(lambda: any('bad_input: f1' in m for m in messages(h, first))
                        and h.alerts[-1].message == '', timeout=30.0), messages(h, first)


def test_a_whole_stream_clock_jump_back_resets_and_output_resumes(harness):
    h = harness
    feed = Feed(h)
    feed.samples(100)
    assert h.spin_until(feed.received_all, timeout=60.0)
    n = len(h.index)
    first = len(h.alerts)
    feed.stamp -= 10_000_000_000  # every finger 10 s back: an NTP step
    feed.samples(400)
    assert h.spin_until(feed.received_all, timeout=60.0)
    assert h.spin_until(lambda: len(h.index) - n >= 380, timeout=30.0), len(h.index) - n
    assert h.node.monitor.clock_resets == 1
    jumps = [a for a in h.alerts[first:] if 'clock_jump' in a.message]
    assert jumps and all(level_of(a) >= Level.WARN for a in jumps)
    assert h.spin_until(lambda: 'clock_jump' not in h.alerts[-1].message, timeout=30.0)


def test_nan_on_every_finger_is_never_ok(harness):
    h = harness
    feed = Feed(h)
    feed.samples(100)
    assert h.spin_until(feed.received_all, timeout=60.0)
    assert h.spin_until(lambda: h.alerts and h.alerts[-1].message == '', timeout=30.0)
    h.spin_for(0.3)  # let /diagnostics published before the fault arrive
    first_alert, first_diag = len(h.alerts), len(h.diagnostics)
    bad_before = h.node.monitor.rejected['bad_input']
    # 0.8 s of wall time of NaN on every finger, at about 1 kHz, the node spinning meanwhile
    end = time.monotonic() + 0.8
    while time.monotonic() < end:
        feed.samples(1, wrench=NAN6)
        for _ in range(3):
            h.executor.spin_once(timeout_sec=0.0)
        time.sleep(0.0005)
    assert h.spin_until(feed.received_all, timeout=60.0)
    last_alert, last_diag = len(h.alerts), len(h.diagnostics)
    node = h.node
    assert node.monitor.rejected['bad_input'] - bad_before >= 30
    fault_alerts = h.alerts[first_alert:last_alert]
    # bad_input per finger while it happens, then not_monitored (ERROR); never OK
    assert fault_alerts, 'no ~/alert during the fault'
    assert all(level_of(a) != Level.OK for a in fault_alerts), [
        (a.message, level_of(a)) for a in fault_alerts]
    assert any(all(f'f{j}' in a.message for j in (1, 2, 3)) and 'bad_input' in a.message
               for a in fault_alerts)
    blind = [a for a in fault_alerts if 'not_monitored' in a.message]
    assert blind and all(level_of(a) == Level.ERROR for a in blind)
    # /diagnostics: every grasp status the node published once it had seen the fault
    seen = [d for d in h.diagnostics[first_diag:last_diag]
            if int(diag_values(d.status[0])['rejected.bad_input']) > bad_before]
    assert seen, 'no /diagnostics during the fault'
    assert all(level_of(d.status[0]) != Level.OK for d in seen)
    assert any(level_of(d.status[0]) == Level.ERROR
               and 'not_monitored' in d.status[0].message for d in seen)
    # good data again: output resumes, every alert clears
    n = len(h.index)
    feed.samples(200)
    assert h.spin_until(feed.received_all, timeout=60.0)
    assert h.spin_until(lambda: len(h.index) - n >= 190, timeout=30.0)
    assert h.spin_until(lambda: h.alerts[-1].message == '', timeout=30.0), messages(h)[-5:]
    assert level_of(h.alerts[-1]) == Level.OK
