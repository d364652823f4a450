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
Tests of bag replay over real DDS (rclpy, Fast DDS), subscriber in its own Context.

Discovery stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) in a domain of this
file's own (40 + a small random offset), so parallel runs do not cross.
"""
from __future__ import annotations

import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import threading
import time

from grasp_stiffness_ros.ros.replay import main, message_class, replay
import pytest

rclpy = pytest.importorskip('rclpy')
rosbags_typesys = pytest.importorskip('rosbags.typesys')
rosbag2 = pytest.importorskip('rosbags.rosbag2')

DOMAIN = 40 + random.Random(os.getpid()).randrange(0, 20)
ROOT = Path(__file__).resolve().parents[1]
TS = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_JAZZY)
T = TS.types
WS = 'geometry_msgs/msg/WrenchStamped'
T0 = 1_700_000_000_000_000_000


@pytest.fixture(autouse=True)
def ros_env(monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', str(DOMAIN))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def make_bag(path, count=30, period_ns=10_000_000):
    """Two wrench topics and a String topic; returns {topic: [raw bytes in order]}."""
    vec = T['geometry_msgs/msg/Vector3']
    sent: dict[str, list[bytes]] = {'/f1/wrench': [], '/f2/wrench': [], '/chatter': []}
    writer = rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP)
    writer.set_compression(rosbag2.CompressionMode.STORAGE, rosbag2.CompressionFormat.ZSTD)
    with writer:
        conns = {t: writer.add_connection(t, WS if 'wrench' in t else 'std_msgs/msg/String',
                                          typestore=TS) for t in sent}
        for i in range(count):
            stamp = T0 + i * period_ns
            sec, nsec = divmod(stamp, 1_000_000_000)
            for k, topic in enumerate(('/f1/wrench', '/f2/wrench')):
                msg = T[WS](T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](sec, nsec),
                                                     f'f{k + 1}_ft_link' + 'x' * i),
                            T['geometry_msgs/msg/Wrench'](vec(i, k, 0.5), vec(-i, 1e-3, 7)))
                raw = bytes(TS.serialize_cdr(msg, WS))
                writer.write(conns[topic], stamp, raw)
                sent[topic].append(raw)
            if i % 3 == 0:
                raw = bytes(TS.serialize_cdr(T['std_msgs/msg/String'](data=f'hello {i}'),
                                             'std_msgs/msg/String'))
                writer.write(conns['/chatter'], stamp, raw)
                sent['/chatter'].append(raw)
    return sent


class Listener:
    """Raw subscriptions in a private Context, spun in a thread."""

    def __init__(self, topics: dict[str, str]) -> None:
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        self.context = Context()
        rclpy.init(context=self.context, domain_id=DOMAIN)
        self.node = Node('replay_listener', context=self.context)
        self.received: dict[str, list[tuple[float, bytes]]] = {t: [] for t in topics}
        self._lock = threading.Lock()
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for topic, msgtype in topics.items():
            self.node.create_subscription(message_class(msgtype), topic,
                                          self._callback(topic), qos, raw=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _callback(self, topic):
        def store(raw, info):
            # the publisher's DDS write time [s]: the replay's pacing, whatever delays this
            # thread's spinning (it shares the GIL and the cores with the replay)
            with self._lock:
                self.received[topic].append((info['source_timestamp'] * 1e-9, bytes(raw)))
        return store

    def _spin(self):
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def count(self) -> int:
        with self._lock:
            return sum(len(v) for v in self.received.values())

    def wait_for(self, total: int, timeout: float = 15.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.count() >= total:
                return True
            time.sleep(0.02)
        return self.count() >= total

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


@pytest.fixture
def listener_factory():
    made = []

    def make(topics):
        made.append(Listener(topics))
        return made[-1]

    yield make
    for item in made:
        item.close()


TOPICS = {'/f1/wrench': WS, '/f2/wrench': WS, '/chatter': 'std_msgs/msg/String'}


def test_every_message_arrives_unchanged_and_roughly_on_time(tmp_path, listener_factory):
    sent = make_bag(tmp_path / 'bag', count=40, period_ns=50_000_000)   # 1.95 s of bag time
    listener = listener_factory(TOPICS)
    total = sum(len(v) for v in sent.values())
    t0 = time.monotonic()
    published = replay(tmp_path / 'bag', rate=10.0, wait_for_subscribers=1, wait_timeout=20)
    elapsed = time.monotonic() - t0
    assert published == total
    assert listener.wait_for(total), f'{listener.count()} of {total} arrived'
    for topic, raws in sent.items():
        assert [raw for _, raw in listener.received[topic]] == raws, topic
    # 1.95 s at rate 10 is 0.195 s: never faster; generous above (discovery, loaded CI).
    written = [t for t, _ in listener.received['/f1/wrench']]
    assert written[-1] - written[0] >= 0.15
    assert elapsed >= 0.19
    assert elapsed < 30


def test_clock_and_topic_selection(tmp_path, listener_factory):
    make_bag(tmp_path / 'bag', count=20, period_ns=20_000_000)
    listener = listener_factory({'/clock': 'rosgraph_msgs/msg/Clock', '/f1/wrench': WS,
                                 '/chatter': 'std_msgs/msg/String'})
    from rosgraph_msgs.msg import Clock
    from rclpy.serialization import deserialize_message

    published = replay(tmp_path / 'bag', rate=2.0, clock=True, topics=['/f1/wrench'],
                       wait_for_subscribers=1, wait_timeout=20)
    assert published == 20
    assert listener.wait_for(20)
    time.sleep(0.3)
    assert listener.received['/chatter'] == []
    clocks = [deserialize_message(raw, Clock).clock for _, raw in listener.received['/clock']]
    assert clocks, 'no /clock message'
    values = [c.sec * 1_000_000_000 + c.nanosec for c in clocks]
    assert values == sorted(values)
    assert T0 <= values[0] and values[-1] == T0 + 19 * 20_000_000


def test_stop_event_interrupts_a_long_replay(tmp_path):
    make_bag(tmp_path / 'bag', count=50, period_ns=200_000_000)   # ~10 s of bag time
    stop = threading.Event()
    threading.Timer(0.5, stop.set).start()
    t0 = time.monotonic()
    published = replay(tmp_path / 'bag', stop_event=stop, flush_timeout=0.5)
    assert time.monotonic() - t0 < 5
    assert 0 < published < 125


def test_bad_arguments_exit_2(tmp_path, capsys):
    make_bag(tmp_path / 'bag', count=3)
    assert main([str(tmp_path / 'bag'), '--topics', '/nope']) == 2
    err = capsys.readouterr().err
    assert '/nope' in err and '/f1/wrench' in err
    assert main([str(tmp_path / 'missing')]) == 2
    with pytest.raises(SystemExit):
        main([str(tmp_path / 'bag'), '--rate', '0'])
    with pytest.raises(ValueError):
        replay(tmp_path / 'bag', rate=-1)


def _subprocess(args):
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROS_DOMAIN_ID=str(DOMAIN),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    return subprocess.Popen([sys.executable, '-m', 'grasp_stiffness_ros.ros.replay', *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=str(ROOT))


def test_cli_plays_and_sigterm_stops_cleanly(tmp_path):
    make_bag(tmp_path / 'short', count=10)
    proc = _subprocess([str(tmp_path / 'short'), '--rate', '10'])
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert 'published 24 messages' in err   # 2 x 10 wrenches + 4 strings

    make_bag(tmp_path / 'long', count=100, period_ns=500_000_000)   # ~50 s
    proc = _subprocess([str(tmp_path / 'long'), '--loop', '--clock'])
    time.sleep(3.0)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert 'Traceback' not in err
    assert 'stopped' in err


def test_cli_ctrl_c_stops_cleanly(tmp_path):
    make_bag(tmp_path / 'long', count=100, period_ns=500_000_000)
    proc = _subprocess([str(tmp_path / 'long')])
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert 'Traceback' not in err and 'stopped' in err


def test_truncated_bag_exits_1_after_what_it_could_publish(tmp_path, capsys):
    make_bag(tmp_path / 'bag', count=5)
    path = tmp_path / 'bag' / 'bag.mcap'
    data = path.read_bytes()
    path.write_bytes(data[:len(data) * 3 // 10])   # inside the only chunk
    assert main([str(tmp_path / 'bag'), '--rate', '10']) == 1
    err = capsys.readouterr().err
    assert 'truncated' in err and 'before the break' in err
