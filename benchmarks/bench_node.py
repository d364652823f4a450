#!/usr/bin/env python3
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
Node speed (docs/design.md §7): the live ``grasp_monitor`` node against a bare rclpy relay.

Four runs, each with fresh processes in a private ROS domain (localhost discovery only):

* ``node/reliable``: ``grasp_monitor`` (``python -m grasp_stiffness_ros monitor``) with its input
  QoS overridden to reliable keep_last ``--depth`` and deep output queues;
* ``relay/reliable``: a bare rclpy node in its own process that subscribes the same three wrench
  topics with the same QoS, matches them by header stamp (a dict keyed by stamp) and, when all
  fingers of a stamp are in, publishes an empty PoseArray carrying that stamp on ``/relay/out``;
* ``node/sensor`` and ``relay/sensor``: the same at the default sensor QoS (best effort, depth 5,
  no input override; the outputs stay reliable and deep so that only the input can lose).

In each run a separate publisher process publishes 3 fingers x ``--rate`` Hz WrenchStamped for
``--seconds`` s (a squeeze with tangential load and torsion, P varying slowly), the three
messages of a tick stamped with the same wall-clock ``now``, paced by a monotonic deadline
scheduler (absolute deadlines: no drift; late ticks are published at once, none skipped). It
starts only when each of its publishers has a matched subscription. A listener in this process
subscribes the output (``~/contact_points`` for the node, stamped with the sample's input stamp,
and ``~/stability_index``; ``/relay/out`` for the relay) and measures per sample

    latency = wall time in the listener's callback - input stamp.

The listener runs rclpy's EventsExecutor with raw (undeserialised) subscriptions, so that it
takes as little CPU as possible from the processes measured on a small machine. With
``--listener-executor single`` it runs a SingleThreadedExecutor instead (about 3x its CPU) and
also shows, from the DDS sample info of the same messages: ``src`` = the output's DDS source
timestamp (when the node/relay wrote it) - stamp, and ``rx`` = the DDS reception timestamp in the
listener - stamp, which split the latency into input transport + queueing + processing, output
transport and the listener's own delay. CPU of the node / relay process is user+system time from
``/proc/<pid>/stat`` over the run (first tick to last sample received) / wall time, in % of one
core; ``other`` is the rest of the machine (/proc/stat busy time minus the benchmark's processes),
i.e. concurrent work that competes for the cores.

Observed with this Fast DDS: a reader holds at most 5000 samples per topic (Fast DDS' default
``max_samples``), so a ``--depth`` above 5000 does not deepen the input queue; a backlog beyond
about 5 s is pushed back onto the publisher by reliable flow control (its tick lateness grows).

Verdict (docs/design.md §7): zero lost samples for the node at reliable QoS (every sent tick
arrives, on both ``~/contact_points`` and ``~/stability_index``, with the sent stamps) and node
p99 (the larger of its ``~/stability_index`` and ``~/contact_points`` p99) <= 1.5 x relay p99
(same run, same QoS). Exit 0 when met, 1 otherwise, 2 on a set-up error.

    .venv/bin/python benchmarks/bench_node.py [--seconds 20] [--rate 1000] [--depth 20000]
        [--domain 91] [--json out.json]
"""
from __future__ import annotations

import argparse
import atexit
import json
import os
from pathlib import Path
import signal
import struct
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'three_finger_paper.yaml'
NODE = '/grasp_monitor'
RELAY_OUT = '/relay/out'
NS = 1_000_000_000
TARGET_RATIO = 1.5

# ---------------------------------------------------------------------------- child scripts
PUBLISHER_SRC = r'''
"""Benchmark wrench publisher: F fingers x rate Hz, one wall-clock stamp per tick."""
import gc, json, math, os, sys, time
from array import array
import rclpy
from rclpy.duration import Duration
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import WrenchStamped

cfg = json.loads(sys.argv[1])
rclpy.init()
node = rclpy.create_node('bench_wrench_publisher')
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=cfg['depth'],
                 reliability=(ReliabilityPolicy.RELIABLE if cfg['reliable']
                              else ReliabilityPolicy.BEST_EFFORT))
pubs = [node.create_publisher(WrenchStamped, t, qos) for t in cfg['topics']]
F = len(pubs)
result = {}
try:
    end = time.monotonic() + cfg['wait_timeout']
    while any(p.get_subscription_count() < 1 for p in pubs):
        if time.monotonic() > end:
            result['error'] = 'no matched subscription on ' + ', '.join(
                t for t, p in zip(cfg['topics'], pubs) if p.get_subscription_count() < 1)
            raise SystemExit(3)
        time.sleep(0.01)
    time.sleep(cfg['settle'])
    msgs = []
    for j in range(F):
        m = WrenchStamped()
        m.header.frame_id = cfg['frames'][j]
        msgs.append(m)
    U = [tuple(u) for u in cfg['u']]
    V = [tuple(v) for v in cfg['v']]
    rate = cfg['rate']
    n = int(round(cfg['seconds'] * rate))
    p0, dp, w = cfg['p0'], cfg['dp'], 2.0 * math.pi * cfg['p_hz'] / rate
    stamps = array('q', bytes(8 * n))
    late = array('q', bytes(8 * n))
    publish = [p.publish for p in pubs]
    gc.collect()
    gc.disable()
    cpu0 = os.times()
    t0 = time.monotonic_ns() + 2_000_000
    first = last = 0
    for i in range(n):
        deadline = t0 + (i * 1_000_000_000) // rate
        d = deadline - time.monotonic_ns()
        if d > 0:
            time.sleep(d * 1e-9)
        tick = time.monotonic_ns()
        if i == 0:
            first = tick
        last = tick
        late[i] = tick - deadline
        P = p0 + dp * math.sin(w * i)
        now = time.time_ns()
        sec, nsec = divmod(now, 1_000_000_000)
        for j in range(F):
            m = msgs[j]
            st = m.header.stamp
            st.sec = sec
            st.nanosec = nsec
            u, v = U[j], V[j]
            f, t = m.wrench.force, m.wrench.torque
            f.x = P * u[0] + v[0]
            f.y = P * u[1] + v[1]
            f.z = P * u[2] + v[2]
            t.x = P * u[3] + v[3]
            t.y = P * u[4] + v[4]
            t.z = P * u[5] + v[5]
            publish[j](m)
        stamps[i] = now
    t_end = time.monotonic_ns()
    cpu1 = os.times()
    gc.enable()
    wall_end = time.time_ns()
    acked = True
    if cfg['reliable']:
        for p in pubs:
            acked = p.wait_for_all_acked(Duration(seconds=cfg['ack_timeout'])) and acked
    else:
        time.sleep(0.3)
    with open(cfg['stamps_file'], 'wb') as fh:
        stamps.tofile(fh)
    ls = sorted(late)
    q = lambda p: ls[min(len(ls) - 1, int(p * len(ls)))] / 1e3
    result.update({
        'ticks': n, 'messages': n * F,
        'first_stamp': stamps[0], 'last_stamp': stamps[n - 1], 'wall_end': wall_end,
        'duration_s': (last - first) / 1e9,
        'rate_hz': (n - 1) / ((last - first) / 1e9) if n > 1 and last > first else 0.0,
        'loop_s': (t_end - t0) / 1e9,
        'late_us': {'p50': q(0.5), 'p99': q(0.99), 'max': ls[-1] / 1e3},
        'late_ticks': sum(1 for x in late if x > 1_000_000_000 // rate),
        'cpu_s': (cpu1.user - cpu0.user) + (cpu1.system - cpu0.system),
        'acked': acked})
except KeyboardInterrupt:
    result['error'] = 'interrupted'
finally:
    print(json.dumps(result), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
'''

RELAY_SRC = r'''
"""Bare rclpy relay: match the fingers' wrenches by header stamp, publish the stamp."""
import json, sys
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import PoseArray, WrenchStamped

cfg = json.loads(sys.argv[1])
rclpy.init()
node = rclpy.create_node('bench_relay')
in_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=cfg['in_depth'],
                    reliability=(ReliabilityPolicy.RELIABLE if cfg['reliable']
                                 else ReliabilityPolicy.BEST_EFFORT))
out_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=cfg['out_depth'],
                     reliability=ReliabilityPolicy.RELIABLE)
pub = node.create_publisher(PoseArray, cfg['out_topic'], out_qos)
F = len(cfg['topics'])
FULL = (1 << F) - 1
frame = cfg['frame']
pending = {}
received = [0] * F
published = [0]


def make_callback(j):
    bit = 1 << j

    def callback(msg):
        received[j] += 1
        stamp = msg.header.stamp
        key = (stamp.sec, stamp.nanosec)
        seen = pending.get(key, 0) | bit
        if seen == FULL:
            pending.pop(key, None)
            out = PoseArray()
            out.header.stamp = stamp
            out.header.frame_id = frame
            pub.publish(out)
            published[0] += 1
        else:
            pending[key] = seen
    return callback


subs = [node.create_subscription(WrenchStamped, t, make_callback(j), in_qos)
        for j, t in enumerate(cfg['topics'])]
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
finally:
    print(json.dumps({'received': received, 'published': published[0],
                      'incomplete': len(pending)}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
'''


# ---------------------------------------------------------------------------- processes
_PROCS: list[subprocess.Popen] = []


def child_env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    env['PYTHONPATH'] = str(ROOT) + os.pathsep + env.get('PYTHONPATH', '')
    return env


def spawn(cmd: list[str], domain: int, log: Path, stdout_pipe: bool = False) -> subprocess.Popen:
    """Start a child in its own process group, stderr (and stdout unless piped) to ``log``."""
    fh = open(log, 'w')
    try:
        proc = subprocess.Popen(cmd, env=child_env(domain), cwd=str(ROOT),
                                stdout=subprocess.PIPE if stdout_pipe else fh, stderr=fh,
                                text=True, start_new_session=True)
    finally:
        fh.close()
    _PROCS.append(proc)
    return proc


def stop(proc: subprocess.Popen | None, timeout: float = 10.0) -> str:
    """SIGINT the child's process group, then SIGKILL after ``timeout``; give piped stdout."""
    if proc is None:
        return ''
    out = ''
    try:
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
        try:
            if proc.stdout is not None:
                out, _ = proc.communicate(timeout=timeout)
            else:
                proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            if proc.stdout is not None:
                out, _ = proc.communicate(timeout=5)
            else:
                proc.wait(timeout=5)
    finally:
        if proc in _PROCS:
            _PROCS.remove(proc)
    return out or ''


def kill_all() -> None:
    for proc in list(_PROCS):
        try:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + 5.0
    for proc in list(_PROCS):
        try:
            proc.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
    _PROCS.clear()


_CLK_TCK = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float | None:
    """User + system CPU seconds of a process (all threads) from /proc/<pid>/stat."""
    try:
        with open(f'/proc/{pid}/stat') as fh:
            text = fh.read()
    except OSError:
        return None
    fields = text[text.rindex(')') + 2:].split()
    return (int(fields[11]) + int(fields[12])) / _CLK_TCK  # utime, stime (fields 14, 15)


def system_busy_seconds() -> float:
    """CPU seconds all cores spent busy (not idle / iowait), from /proc/stat."""
    with open('/proc/stat') as fh:
        v = [int(x) for x in fh.readline().split()[1:9]]
    return (sum(v) - v[3] - v[4]) / _CLK_TCK


def log_tail(path: Path, n: int = 2000) -> str:
    try:
        return path.read_text()[-n:]
    except OSError:
        return ''


# ---------------------------------------------------------------------------- workload
def workload(config_path: Path):
    """Per finger the wrench as P * u + v: a squeeze with 15 % tangential load and torsion."""
    import numpy as np
    sys.path.insert(0, str(ROOT / 'test'))
    from grasp_support import squeeze_wrench
    from grasp_stiffness_ros.core.param_file import load_config
    config = load_config(config_path)
    direction = np.array([1.0, 0.5, 0.0]) / np.linalg.norm([1.0, 0.5, 0.0])
    u = [list(squeeze_wrench(f, 1.0, tangential=0.15 * direction)) for f in config.contacts]
    v = [list(squeeze_wrench(f, 0.0, torsion=1e-3)) for f in config.contacts]
    topics = [t if t.startswith('/') else '/' + t
              for t in (f.wrench_topic for f in config.contacts)]
    frames = [f.frame_id for f in config.contacts]
    return config, topics, frames, u, v


# ---------------------------------------------------------------------------- listener
def _raw_stamp(data: bytes) -> int:
    """Header stamp (ns) of a serialized message that starts with std_msgs/Header."""
    fmt = '<iI' if data[1] & 1 else '>iI'
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return sec * NS + nsec


class Listener:
    """Subscribes the output in this process; records receive times (raw: no deserialising)."""

    def __init__(self, domain: int, out_topic: str, index_topic: str | None,
                 diagnostics: bool, executor: str = 'events') -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from geometry_msgs.msg import PoseArray
        from std_msgs.msg import Float64
        from diagnostic_msgs.msg import DiagnosticArray
        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('bench_listener', context=self.context)
        deep = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50000,
                          reliability=ReliabilityPolicy.RELIABLE)
        self.out: list[tuple[int, int, int, int]] = []  # (cb wall, stamp, source, received)
        self.index: list[tuple[int, int, int]] = []  # (cb wall, source, received)
        self.diag = None
        out_append, index_append = self.out.append, self.index.append
        now = time.time_ns

        def on_out(data, info):
            t = now()
            out_append((t, _raw_stamp(data), info['source_timestamp'],
                        info['received_timestamp']))

        def on_index(data, info):
            index_append((now(), info['source_timestamp'], info['received_timestamp']))

        if executor == 'events':
            # this rclpy's EventsExecutor does not deliver MessageInfo: no DDS timestamps
            def on_out(data):  # noqa: F811
                t = now()
                out_append((t, _raw_stamp(data), 0, 0))

            def on_index(data):  # noqa: F811
                index_append((now(), 0, 0))

        def on_diag(msg):
            self.diag = msg

        self.subs = [self.node.create_subscription(PoseArray, out_topic, on_out, deep, raw=True)]
        if index_topic:
            self.subs.append(self.node.create_subscription(Float64, index_topic, on_index, deep,
                                                           raw=True))
        if diagnostics:
            self.node.create_subscription(
                DiagnosticArray, '/diagnostics', on_diag,
                QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        if executor == 'events':  # C++ executor: less CPU taken from the processes measured
            from rclpy.experimental import EventsExecutor
            self.executor = EventsExecutor(context=self.context)
        else:
            self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def matched(self) -> bool:
        return all(s.get_publisher_count() >= 1 for s in self.subs)

    def spin(self, seconds: float) -> None:
        self.executor.spin_once(timeout_sec=seconds)

    def close(self) -> None:
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            self._rclpy.try_shutdown(context=self.context)


# ---------------------------------------------------------------------------- one run
def percentiles(values_ns) -> dict[str, float] | None:
    import numpy as np
    if len(values_ns) == 0:
        return None
    a = np.asarray(values_ns, dtype=np.float64) / 1e6
    return {'p50': float(np.percentile(a, 50)), 'p90': float(np.percentile(a, 90)),
            'p99': float(np.percentile(a, 99)), 'max': float(a.max())}


def diag_counts(msg) -> dict[str, object]:
    """Per finger 'received' and the grasp's samples / unmatched from the last /diagnostics."""
    if msg is None:
        return {}
    out: dict[str, object] = {'received': []}
    for k, status in enumerate(msg.status):
        values = {kv.key: kv.value for kv in status.values}
        if k == 0:
            for key, value in values.items():
                if key in ('samples', 'rejected') or (key.startswith('rejected.')
                                                      and value not in ('0', '0.0')):
                    out[key] = int(float(value))
        elif 'received' in values:
            out['received'].append(int(float(values['received'])))
    return out


def run_one(kind: str, reliable: bool, args, domain: int, work, tmp: Path) -> dict:
    import numpy as np
    config, topics, frames, u, v = work
    label = f'{kind}/{"reliable" if reliable else "sensor"}'
    print(f'--- {label}: domain {domain}, {args.seconds:g} s x {args.rate} Hz x '
          f'{len(topics)} fingers', flush=True)
    result: dict = {'run': label, 'kind': kind, 'reliable': reliable}
    server = publisher = listener = None
    server_log = tmp / f'{kind}_{int(reliable)}.log'
    pub_log = tmp / f'pub_{kind}_{int(reliable)}.log'
    stamps_file = tmp / f'stamps_{kind}_{int(reliable)}.bin'
    depth = args.depth
    try:
        if kind == 'node':
            cmd = [sys.executable, '-m', 'grasp_stiffness_ros', 'monitor', '--ros-args',
                   '--params-file', str(args.config)]
            if reliable:
                for t in topics:
                    for key, value in (('reliability', 'reliable'), ('history', 'keep_last'),
                                       ('depth', str(depth))):
                        cmd += ['-p', f'qos_overrides.{t}.subscription.{key}:={value}']
            for name in ('stability_index', 'contact_points', 'stiffness'):
                cmd += ['-p', f'qos_overrides.{NODE}/{name}.publisher.depth:={depth}']
            server = spawn(cmd, domain, server_log)
            out_topic, index_topic = f'{NODE}/contact_points', f'{NODE}/stability_index'
        else:
            cfg = {'topics': topics, 'reliable': reliable,
                   'in_depth': depth if reliable else 5, 'out_depth': depth,
                   'out_topic': RELAY_OUT, 'frame': config.grasp_frame}
            server = spawn([sys.executable, str(tmp / 'relay.py'), json.dumps(cfg)], domain,
                           server_log, stdout_pipe=True)
            out_topic, index_topic = RELAY_OUT, None
        listener = Listener(domain, out_topic, index_topic, diagnostics=(kind == 'node'),
                            executor=args.listener_executor)
        t_start = time.monotonic()
        while not listener.matched():
            if server.poll() is not None:
                raise RuntimeError(f'{label}: server exited with {server.returncode}:\n'
                                   + log_tail(server_log))
            if time.monotonic() - t_start > args.wait_timeout:
                raise RuntimeError(f'{label}: the listener found no publisher of its topics '
                                   f'within {args.wait_timeout:g} s:\n' + log_tail(server_log))
            listener.spin(0.05)
        end = time.monotonic() + 1.0  # let both sides finish matching
        while time.monotonic() < end:
            listener.spin(0.05)
        result['startup_s'] = time.monotonic() - t_start

        pcfg = {'topics': topics, 'frames': frames, 'reliable': reliable,
                'depth': depth if reliable else 5, 'rate': args.rate, 'seconds': args.seconds,
                'u': u, 'v': v, 'p0': 3.0, 'dp': 0.5, 'p_hz': 0.5, 'settle': 0.5,
                'wait_timeout': args.wait_timeout, 'ack_timeout': 30.0,
                'stamps_file': str(stamps_file)}
        publisher = spawn([sys.executable, str(tmp / 'publisher.py'), json.dumps(pcfg)], domain,
                          pub_log, stdout_pipe=True)
        # (wall ns, server cpu s, listener cpu s, machine busy cpu s)
        samples: list[tuple[int, float, float, float]] = []

        def sample_cpu() -> None:
            c = cpu_seconds(server.pid)
            if c is not None:
                samples.append((time.time_ns(), c, time.process_time(), system_busy_seconds()))

        run_deadline = time.monotonic() + args.wait_timeout + args.seconds + 60.0
        next_cpu = 0.0
        while publisher.poll() is None:
            now = time.monotonic()
            if now >= next_cpu:
                sample_cpu()
                next_cpu = now + 0.05
            if now > run_deadline:
                raise RuntimeError(f'{label}: the publisher did not finish')
            if server.poll() is not None:
                raise RuntimeError(f'{label}: server died ({server.returncode}):\n'
                                   + log_tail(server_log))
            listener.spin(0.01)
        pub_out = stop(publisher)
        publisher = None
        try:
            pub = json.loads(pub_out.strip().splitlines()[-1])
        except (ValueError, IndexError):
            raise RuntimeError(f'{label}: publisher gave no result:\n{pub_out}\n'
                               + log_tail(pub_log)) from None
        if 'error' in pub:
            raise RuntimeError(f'{label}: publisher: {pub["error"]}\n' + log_tail(pub_log))
        sent = np.fromfile(stamps_file, dtype=np.int64)
        n = int(pub['ticks'])

        # Drain: until every sample arrived, or nothing new for args.drain seconds.
        last_progress, last_count = time.monotonic(), -1
        while True:
            count = len(listener.out)
            done = count >= n and (index_topic is None or len(listener.index) >= n)
            if count != last_count:
                last_count, last_progress = count, time.monotonic()
            if time.monotonic() >= next_cpu:
                sample_cpu()
                next_cpu = time.monotonic() + 0.05
            if done or time.monotonic() - last_progress > args.drain:
                break
            listener.spin(0.01)
        sample_cpu()
        if kind == 'node':  # one more /diagnostics period for the final counts
            end = time.monotonic() + 1.2
            while time.monotonic() < end:
                listener.spin(0.05)
            result['diagnostics'] = diag_counts(listener.diag)

        out = np.asarray(listener.out, dtype=np.int64).reshape(-1, 4)
        recv_stamps = out[:, 1]
        if args.dump:  # (listener wall ns, input stamp, DDS source ns, DDS reception ns)
            Path(args.dump).mkdir(parents=True, exist_ok=True)
            np.save(Path(args.dump) / f'{kind}_{"reliable" if reliable else "sensor"}.npy', out)
        sent_set = set(sent.tolist())
        unique = np.unique(recv_stamps)
        result.update({
            'sent': n, 'received': int(out.shape[0]),
            'sent_not_increasing': int(np.sum(np.diff(sent) <= 0)),
            'received_index': len(listener.index) if index_topic else None,
            'matching_stamps': int(sum(1 for s in unique.tolist() if s in sent_set)),
            'duplicates': int(out.shape[0] - unique.size),
            'in_order': bool(np.all(np.diff(recv_stamps) > 0)) if out.shape[0] > 1 else True,
            'publisher': {k: pub[k] for k in ('rate_hz', 'duration_s', 'late_us', 'late_ticks',
                                              'cpu_s', 'acked')},
        })
        result['lost'] = n - result['matching_stamps']
        result['latency_ms'] = percentiles(out[:, 0] - recv_stamps)
        src = out[:, 2] - recv_stamps
        rx = out[:, 3] - recv_stamps
        result['source_ms'] = percentiles(src[out[:, 2] > 0])
        result['dds_rx_ms'] = percentiles(rx[out[:, 3] > 0])
        if index_topic and len(listener.index) == n and result['lost'] == 0:
            # reliable and complete: the k-th index message belongs to the k-th sent tick
            idx = np.asarray(listener.index, dtype=np.int64).reshape(-1, 3)
            result['index_latency_ms'] = percentiles(idx[:, 0] - sent)
            result['index_source_ms'] = percentiles((idx[:, 1] - sent)[idx[:, 1] > 0])
            result['index_dds_rx_ms'] = percentiles((idx[:, 2] - sent)[idx[:, 2] > 0])
        # CPU over [first tick, last sample received]
        t0 = int(pub['first_stamp'])
        t1 = int(out[:, 0].max()) if out.shape[0] else int(pub['wall_end'])
        t1 = max(t1, int(pub['wall_end']))
        before = [s for s in samples if s[0] <= t0] or samples[:1]
        after = [s for s in samples if s[0] >= t1] or samples[-1:]
        if before and after and after[-1][0] > before[-1][0]:
            a, b = before[-1], after[0]
            wall = (b[0] - a[0]) / 1e9
            result['cpu_pct'] = 100.0 * (b[1] - a[1]) / wall
            result['listener_cpu_pct'] = 100.0 * (b[2] - a[2]) / wall
            result['cpu_window_s'] = wall
            result['machine_busy_pct'] = 100.0 * (b[3] - a[3]) / wall
        result['publisher_cpu_pct'] = 100.0 * pub['cpu_s'] / max(pub['duration_s'], 1e-9)
        if 'machine_busy_pct' in result:  # everything else on the machine (other work)
            result['other_cpu_pct'] = max(0.0, result['machine_busy_pct'] - result['cpu_pct']
                                          - result['listener_cpu_pct']
                                          - result['publisher_cpu_pct'])
        server_out = stop(server)
        result['server_rc'] = server.returncode
        server = None
        if result['server_rc'] != 0:
            print(f'warning: {label}: server exited with {result["server_rc"]}:\n'
                  + log_tail(server_log, 1000), file=sys.stderr)
        if kind == 'relay':
            relay_out = server_out
            try:
                result['relay'] = json.loads(relay_out.strip().splitlines()[-1])
            except (ValueError, IndexError):
                result['relay'] = {}
        return result
    finally:
        stop(publisher)
        if server is not None:
            stop(server)
        if listener is not None:
            listener.close()


# ---------------------------------------------------------------------------- report
def fmt(d: dict | None, key: str) -> str:
    return f'{d[key]:7.3f}' if d else '      -'


def report(results: list[dict]) -> None:
    print()
    nan = float('nan')
    print('run             sent   recv   lost  | latency to listener callback [ms] | '
          'CPU % of one core        | pub rate')
    print('                                    |    p50     p90     p99     max    | '
          'server lstnr  pub other | Hz')
    for r in results:
        lat = r.get('latency_ms')
        print(f'{r["run"]:<14} {r["sent"]:6d} {r["received"]:6d} {r["lost"]:6d} | '
              f'{fmt(lat, "p50")} {fmt(lat, "p90")} {fmt(lat, "p99")} {fmt(lat, "max")} | '
              f'{r.get("cpu_pct", nan):6.1f} {r.get("listener_cpu_pct", nan):5.1f} '
              f'{r.get("publisher_cpu_pct", nan):4.0f} {r.get("other_cpu_pct", nan):5.0f} | '
              f'{r["publisher"]["rate_hz"]:8.2f}')
    print('  (server = grasp_monitor or relay process; other = the rest of the machine, e.g. '
          'concurrent work)')
    if any(r.get('source_ms') for r in results):
        print()
        print('latency split [ms], p50 / p99:   src = DDS source ts of the output - stamp '
              '(input + queue + processing),')
        print('                                 rx  = DDS reception ts in listener - stamp '
              '(+ output transport)')
        for r in results:
            s, x = r.get('source_ms'), r.get('dds_rx_ms')
            line = (f'  {r["run"]:<14} src {fmt(s, "p50")} / {fmt(s, "p99")}   rx '
                    f'{fmt(x, "p50")} / {fmt(x, "p99")}')
            il = r.get('index_latency_ms')
            if il:
                s2, x2 = r.get('index_source_ms'), r.get('index_dds_rx_ms')
                line += (f'\n  {"  ~/stability_index":<14} src {fmt(s2, "p50")} / '
                         f'{fmt(s2, "p99")}   rx {fmt(x2, "p50")} / {fmt(x2, "p99")}   cb '
                         f'{fmt(il, "p50")} / {fmt(il, "p99")}')
            print(line)
    il = [(r['run'], r['index_latency_ms']) for r in results if r.get('index_latency_ms')]
    for run, d in il:
        print(f'  {run}: ~/stability_index latency (k-th message = k-th tick) p50 '
              f'{d["p50"]:.3f} p90 {d["p90"]:.3f} p99 {d["p99"]:.3f} max {d["max"]:.3f} ms')
    print()
    for r in results:
        p = r['publisher']
        extra = ''
        if r['kind'] == 'node':
            d = r.get('diagnostics') or {}
            why = ', '.join(f'{k[9:]} {v}' for k, v in d.items() if k.startswith('rejected.'))
            extra = (f'node received {d.get("received")} samples {d.get("samples")} '
                     f'rejected {d.get("rejected")} ({why or "-"}); index msgs '
                     f'{r["received_index"]}')
        else:
            rl = r.get('relay') or {}
            extra = (f'relay received {rl.get("received")} published {rl.get("published")} '
                     f'incomplete {rl.get("incomplete")}')
        print(f'  {r["run"]:<14} publisher {p["rate_hz"]:.2f} Hz over {p["duration_s"]:.2f} s, '
              f'tick lateness p50 {p["late_us"]["p50"]:.0f} us p99 {p["late_us"]["p99"]:.0f} us '
              f'max {p["late_us"]["max"]:.0f} us, late ticks {p["late_ticks"]}, '
              f'stamps not increasing {r["sent_not_increasing"]}, dup {r["duplicates"]}, '
              f'in order {r["in_order"]}; {extra}')


def verdict(results: list[dict]) -> bool:
    by = {r['run']: r for r in results}
    node, relay = by.get('node/reliable'), by.get('relay/reliable')
    ok = True
    print()
    if node is None or relay is None:
        print('VERDICT: FAIL (a reliable run is missing)')
        return False
    zero = (node['lost'] == 0 and node['received'] == node['sent']
            and node['received_index'] == node['sent'] and node['duplicates'] == 0)
    print(f'zero lost samples (node, reliable): sent {node["sent"]}, contact_points '
          f'{node["received"]}, stability_index {node["received_index"]}, lost {node["lost"]}'
          f' -> {"OK" if zero else "FAIL"}')
    ok &= zero
    # The node's p99: the larger of ~/stability_index (the target's topic, matched to the sent
    # ticks by order) and ~/contact_points (matched by its stamp).
    points = node['latency_ms']['p99'] if node.get('latency_ms') else float('inf')
    index = node['index_latency_ms']['p99'] if node.get('index_latency_ms') else float('inf')
    np99 = max(points, index)
    rp99 = relay['latency_ms']['p99'] if relay.get('latency_ms') else float('nan')
    ratio = np99 / rp99 if rp99 and rp99 == rp99 else float('inf')
    fast = ratio <= TARGET_RATIO
    print(f'p99 latency: node {np99:.3f} ms (stability_index {index:.3f}, contact_points '
          f'{points:.3f}), relay {rp99:.3f} ms, ratio {ratio:.2f} '
          f'(target <= {TARGET_RATIO}) -> {"OK" if fast else "FAIL"}')
    ok &= fast
    for kind in ('node', 'relay'):
        r = by.get(f'{kind}/sensor')
        if r:
            print(f'loss at sensor QoS (best effort, depth 5): {kind:<5} {r["lost"]} of '
                  f'{r["sent"]} ({100.0 * r["lost"] / max(r["sent"], 1):.2f} %)')
    print(f'VERDICT: {"PASS" if ok else "FAIL"}')
    return ok


def source_fingerprint() -> str:
    """Short hash of the package's sources (the node under test), to tell runs apart."""
    import hashlib
    h = hashlib.sha1()
    for path in sorted((ROOT / 'grasp_stiffness_ros').rglob('*.py')):
        h.update(path.relative_to(ROOT).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


# ---------------------------------------------------------------------------- main
def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--seconds', type=float, default=20.0, help='publishing time per run')
    parser.add_argument('--rate', type=int, default=1000, help='ticks per second (per finger)')
    parser.add_argument('--depth', type=int, default=20000,
                        help='keep_last depth of the reliable input and of the outputs')
    parser.add_argument('--config', type=Path, default=CONFIG)
    parser.add_argument('--domain', type=int, default=91,
                        help='ROS_DOMAIN_ID of the first run (each run uses the next one)')
    parser.add_argument('--wait-timeout', type=float, default=60.0,
                        help='seconds to wait for start-up and matching')
    parser.add_argument('--drain', type=float, default=3.0,
                        help='stop draining after this many seconds without a new sample')
    parser.add_argument('--runs', default='node/reliable,relay/reliable,node/sensor,relay/sensor',
                        help='comma-separated subset of the four runs')
    parser.add_argument('--dump', metavar='DIR',
                        help="save each run's per-sample listener records (.npy) in DIR")
    parser.add_argument('--listener-executor', choices=('events', 'single'), default='events',
                        help="the listener's executor: rclpy.experimental.EventsExecutor "
                        '(default: a third of the CPU, callback times only) or '
                        'SingleThreadedExecutor (adds the DDS source/reception timestamp split)')
    parser.add_argument('--json', type=Path, help='write the results here')
    args = parser.parse_args()
    if not 0 <= args.domain <= 228:
        parser.error('--domain must be in 0..228 (four consecutive ids are used)')
    os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

    def on_term(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, on_term)
    atexit.register(kill_all)

    work = workload(args.config)
    runs = [r.strip() for r in args.runs.split(',') if r.strip()]
    order = ['node/reliable', 'relay/reliable', 'node/sensor', 'relay/sensor']
    unknown = [r for r in runs if r not in order]
    if unknown:
        parser.error(f'unknown runs {unknown}; choose from {order}')
    fingerprint = source_fingerprint()
    print(f'bench_node: {args.config.name}, fingers {work[1]}, {os.cpu_count()} cpus, '
          f'load {os.getloadavg()[0]:.2f}, sources {fingerprint}', flush=True)
    results = []
    t_all = time.monotonic()
    try:
        with tempfile.TemporaryDirectory(prefix='bench_node_') as tmpdir:
            tmp = Path(tmpdir)
            (tmp / 'publisher.py').write_text(PUBLISHER_SRC)
            (tmp / 'relay.py').write_text(RELAY_SRC)
            for k, label in enumerate(order):
                if label not in runs:
                    continue
                kind, qos = label.split('/')
                results.append(run_one(kind, qos == 'reliable', args, args.domain + k, work,
                                       tmp))
    except KeyboardInterrupt:
        print('interrupted', file=sys.stderr)
        kill_all()
        return 2
    except RuntimeError as err:
        print(f'ERROR: {err}', file=sys.stderr)
        kill_all()
        if results:
            report(results)
        return 2
    report(results)
    print(f'\ntotal {time.monotonic() - t_all:.1f} s, load {os.getloadavg()[0]:.2f}')
    if source_fingerprint() != fingerprint:
        print('warning: the package sources changed during the benchmark: the runs may have '
              'measured different code', file=sys.stderr)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0 if verdict(results) else 1


if __name__ == '__main__':
    sys.exit(main())
