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
ros/usage.py StopRequest: a signal that lands while the main thread waits on the event.

The replay hung on Ctrl-C (in CI, and 3 times in ~250 runs under load here; py-spy:
``Event.set`` in the handler waiting for the lock that the interrupted ``Event.wait`` held).
The state is made exactly here: the main thread holds the event's condition lock, as
``Event.wait`` does between its checks, when the signal's handler runs. Each case runs in a
subprocess, so a hang is a timeout, not a hung suite.
"""
from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]

PRELUDE = """
import os, signal, sys
from grasp_stiffness_ros.ros.usage import StopRequest
"""


def run(code: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get('PYTHONPATH', ''))
    return subprocess.run([sys.executable, '-c', PRELUDE + code], env=env, capture_output=True,
                          text=True, timeout=30)


@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_a_signal_while_the_event_lock_is_held_sets_the_event(sig):
    proc = run(f"""
with StopRequest() as stop:
    with stop.event._cond:   # held by Event.wait() between its checks
        os.kill(os.getpid(), signal.{sig})
        for _ in range(1000):   # the handler runs in here, between two bytecodes
            pass
    print('handler returned', flush=True)
    print(stop.event.wait(10.0), stop.signum == signal.{sig}, flush=True)
print(signal.set_wakeup_fd(-1), signal.getsignal(signal.{sig}) is not None, flush=True)
""")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split('\n')[:3] == ['handler returned', 'True True', '-1 True']


def test_a_second_sigint_is_pythons_keyboard_interrupt():
    proc = run("""
import time
with StopRequest() as stop:
    os.kill(os.getpid(), signal.SIGINT)
    assert stop.event.wait(10.0)
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5.0)
    except KeyboardInterrupt:
        print('KeyboardInterrupt', flush=True)
""")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == 'KeyboardInterrupt'


def test_other_signals_through_the_wakeup_pipe_are_not_a_stop():
    # The pipe keeps the numbers in order: SIGUSR1's byte is read (and ignored) before
    # SIGINT's, so the stop is SIGINT's whatever the load.
    proc = run("""
signal.signal(signal.SIGUSR1, lambda *a: None)   # its number goes through the pipe too
with StopRequest() as stop:
    os.kill(os.getpid(), signal.SIGUSR1)
    os.kill(os.getpid(), signal.SIGINT)
    print(stop.event.wait(10.0), stop.signum == signal.SIGINT, flush=True)
""")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == 'True True'
