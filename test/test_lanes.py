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
"""bag/lanes.py: in-order writes on a worker thread, bounded, errors raised in the caller."""
import threading

from grasp_stiffness_ros.bag.lanes import WriterLane
import pytest


def _lane_threads():
    return [t for t in threading.enumerate() if t.name.startswith('grasp-test')]


def test_calls_run_in_order_on_one_other_thread():
    lane = WriterLane('test', depth=2)
    seen = []
    for k in range(50):
        lane.submit(lambda k=k: seen.append((k, threading.current_thread().name)))
    lane.drain()
    assert [k for k, _ in seen] == list(range(50))
    names = {name for _, name in seen}
    assert len(names) == 1 and names.pop().startswith('grasp-test')
    assert lane.completed == 50
    lane.close()
    assert _lane_threads() == []


def test_submit_waits_when_depth_calls_are_queued():
    lane = WriterLane('test', depth=1)
    gate = threading.Event()
    lane.submit(gate.wait)     # running
    lane.submit(lambda: None)  # queued: depth 1 reached
    third = threading.Thread(target=lane.submit, args=(lambda: None,))
    third.start()
    third.join(timeout=0.5)
    assert third.is_alive()     # blocked on the oldest call
    gate.set()
    third.join(timeout=10)
    assert not third.is_alive()
    lane.close()
    assert lane.completed == 3


def test_an_error_is_raised_in_the_caller_and_stops_the_lane():
    lane = WriterLane('test', depth=4)
    ran = []

    def fail():
        raise OSError(28, 'No space left on device')
    lane.submit(ran.append, 1)
    lane.submit(fail)
    lane.submit(ran.append, 2)   # after the failure: never written
    with pytest.raises(OSError, match='No space'):
        lane.drain()
    with pytest.raises(OSError, match='No space'):
        lane.submit(ran.append, 3)
    lane.close()
    assert ran == [1] and isinstance(lane.error, OSError) and lane.completed == 1
    assert _lane_threads() == []


def test_close_waits_for_the_queued_calls():
    lane = WriterLane('test', depth=8)
    done = []
    for k in range(8):
        lane.submit(done.append, k)
    lane.close()
    assert done == list(range(8)) and lane.seconds >= 0.0
