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
``grasp-stiffness demo`` end to end.

A small bag written here is replayed through the live node subprocess; the demo's output and
exit status are checked.
"""
from __future__ import annotations

import os
from pathlib import Path
import re
import subprocess
import sys

from domains import module_domain  # noqa: E402

DOMAIN = module_domain(5)  # this run's domain + 5, localhost discovery
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from grasp_stiffness_ros.core.param_file import load_config  # noqa: E402
from node_support import CONFIG, DT_NS, forward_wrench, node_env, T0_NS  # noqa: E402
import pytest  # noqa: E402

rosbag2 = pytest.importorskip('rosbags.rosbag2')
typesys = pytest.importorskip('rosbags.typesys')

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = 600


def write_bag(path: Path) -> None:
    """Write 0.6 s of a 3-finger grasp at 1 kHz: 3 N, then 0.8 N (unstable) from 0.3 s."""
    ts = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    T = ts.types
    config = load_config(CONFIG)
    with rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP) as writer:
        conns = [writer.add_connection(f'/{f.name}/wrench', 'geometry_msgs/msg/WrenchStamped',
                                       typestore=ts) for f in config.contacts]
        for i in range(SAMPLES):
            stamp = T0_NS + i * DT_NS
            P = 3.0 if i < SAMPLES // 2 else 0.8
            for conn, finger in zip(conns, config.contacts):
                w = forward_wrench(finger, P)
                msg = T['geometry_msgs/msg/WrenchStamped'](
                    header=T['std_msgs/msg/Header'](
                        stamp=T['builtin_interfaces/msg/Time'](sec=stamp // 10**9,
                                                               nanosec=stamp % 10**9),
                        frame_id=''),
                    wrench=T['geometry_msgs/msg/Wrench'](
                        force=T['geometry_msgs/msg/Vector3'](x=w[0], y=w[1], z=w[2]),
                        torque=T['geometry_msgs/msg/Vector3'](x=w[3], y=w[4], z=w[5])))
                writer.write(conn, stamp, bytes(ts.serialize_cdr(msg, msg.__msgtype__)))


def test_demo_replays_through_the_node_and_summarises(tmp_path):
    bag = tmp_path / 'grasp'
    write_bag(bag)
    proc = subprocess.run(
        [sys.executable, '-m', 'grasp_stiffness_ros', 'demo', str(bag), '--params',
         str(CONFIG), '--rate', '1.0'], env=node_env(DOMAIN), capture_output=True, text=True,
        timeout=120, cwd=ROOT)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert 'node up; replaying' in out
    assert re.search(rf'samples: {SAMPLES}\b', out), out
    assert re.search(r'index: min [0-9.]+  median [0-9.]+  max [0-9.]+', out), out
    assert 'unstable' in out  # the alert change is shown live and in the summary
    assert 'Traceback' not in out


def test_demo_bad_arguments_exit_2(tmp_path):
    proc = subprocess.run(
        [sys.executable, '-m', 'grasp_stiffness_ros', 'demo', str(tmp_path / 'missing')],
        env=node_env(DOMAIN), capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 2
    assert 'not found' in proc.stderr
