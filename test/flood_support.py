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
A wrench flood in its own process: F fingers x ``rate`` Hz at sensor QoS until it is stopped.

Used by the signal tests (test_node_signals.py): the node under test computes every tick (the
wrenches are a valid squeeze of ``config/three_finger_paper.yaml``, from the forward model of
:mod:`node_support`), so that a signal lands while a subscription callback runs, as it would
in the field. No ROS imports at module level: the child script imports rclpy itself.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from typing import Sequence

FLOOD_SRC = r"""
import json, sys, time
import rclpy
from rclpy.qos import qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from geometry_msgs.msg import WrenchStamped

cfg = json.loads(sys.argv[1])
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node('wrench_flood')
pubs = [node.create_publisher(WrenchStamped, t, qos_profile_sensor_data) for t in cfg['topics']]
msgs = []
for w in cfg['wrenches']:
    m = WrenchStamped()
    f, t = m.wrench.force, m.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = w
    msgs.append(m)
print('flooding', flush=True)
period = 1.0 / cfg['rate']
t0 = time.monotonic()
i = 0
try:
    while True:
        i += 1
        d = t0 + i * period - time.monotonic()
        if d > 0:
            time.sleep(d)
        now = time.time_ns()
        for pub, m in zip(pubs, msgs):
            m.header.stamp.sec, m.header.stamp.nanosec = divmod(now, 1_000_000_000)
            pub.publish(m)
except KeyboardInterrupt:
    pass
"""


def start_flood(env: dict[str, str], topics: Sequence[str],
                wrenches: Sequence[Sequence[float]], rate: float = 1000.0) -> subprocess.Popen:
    """Start the flood publisher (own process group); it prints ``flooding`` when it starts."""
    cfg = {'topics': list(topics), 'wrenches': [list(map(float, w)) for w in wrenches],
           'rate': rate}
    return subprocess.Popen([sys.executable, '-c', FLOOD_SRC, json.dumps(cfg)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def stop_flood(proc: subprocess.Popen) -> None:
    """SIGINT the flood's process group, SIGKILL if it does not stop within 5 s."""
    import signal
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()
