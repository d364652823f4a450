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
Node soak (issue #14): ``grasp_monitor`` under 3 fingers x 1 kHz for minutes, memory and pace.

One run in a private ROS domain (localhost discovery). The processes, and their measurement,
are those of ``bench_node.py`` (imported, not copied): its publisher process sends 3 fingers x
``--rate`` Hz WrenchStamped for ``--minutes`` (absolute-deadline pacing, the three messages of
a tick stamped with the same wall-clock ``now``), and its bare rclpy relay (match the fingers by
stamp, publish the stamp) runs ALONGSIDE the node for the same duration, subscribed to the same
publisher with the same QoS: it is the baseline of "kept up" under the same load on the same
machine at the same moment. Two of bench_node's listeners (each in its own thread) take the
node's ``~/contact_points`` (stamped with the sample's input stamp) and the relay's output.

Every ``--interval`` seconds (60: every minute) and at start (after start-up, before input):

* RSS (``VmRSS`` of ``/proc/<pid>/status``) of the node and the relay;
* CPU of the node, the relay and the machine over the interval (% of one core);
* the node's own counts from ``/diagnostics`` (messages received per finger, samples).

Per window of input stamps (``--interval`` s from the first tick): ticks sent, outputs received
with a sent stamp, ``kept up`` = outputs / ticks sent, and the latency (listener callback wall
time - input stamp) p50 / p99, for the node and for the relay. At the end: RSS growth (MB, and
MB/min from a least-squares line over the snapshots after the first minute, or over all of them
when the run is shorter), the node's messages vs samples (``/diagnostics``), the relay's counts.

Verdict: node RSS slope <= ``MAX_MB_PER_MIN`` and node kept up overall >= relay kept up -
``MAX_KEPT_GAP`` (both in the same run). Exit 0 when met, 1 otherwise, 2 on a set-up error.
At the default reliable input (deep queues, like bench_node's verdict run) nothing may be lost
and a node that falls behind shows as latency growing window by window; ``--qos sensor`` runs
both at the default sensor QoS (best effort, depth 5), where they may drop under load.

    .venv/bin/python benchmarks/bench_soak.py [--minutes 5] [--interval 60] [--rate 1000]
        [--qos reliable|sensor] [--domain 95] [--json out.json]

A short check that it works: ``--minutes 0.5 --interval 10``.
"""
from __future__ import annotations

import argparse
import atexit
import json
import os
from pathlib import Path
import signal
import sys
import tempfile
import threading
import time

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_node as bn  # noqa: E402  (publisher, relay, listener, CPU and process helpers)

MAX_MB_PER_MIN = 1.0
MAX_KEPT_GAP = 0.01


def rss_mb(pid: int) -> float | None:
    """Resident set size of a process [MB] (``VmRSS``), None when it is gone."""
    try:
        with open(f'/proc/{pid}/status') as fh:
            for line in fh:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def slope_per_min(points: list[tuple[float, float]]) -> float:
    """Least-squares slope of (seconds, MB) points, in MB/min (0.0 for fewer than 2 points)."""
    if len(points) < 2:
        return 0.0
    n = len(points)
    mt = sum(t for t, _ in points) / n
    mv = sum(v for _, v in points) / n
    den = sum((t - mt) ** 2 for t, _ in points)
    if den == 0.0:
        return 0.0
    return 60.0 * sum((t - mt) * (v - mv) for t, v in points) / den


class Spinner(threading.Thread):
    """Spin one bench_node Listener in a thread of its own until stopped."""

    def __init__(self, listener: bn.Listener) -> None:
        super().__init__(daemon=True)
        self.listener = listener
        self.halt = threading.Event()

    def run(self) -> None:
        while not self.halt.is_set():
            try:
                self.listener.spin(0.05)
            except Exception:  # noqa: BLE001 - context shut down at the end
                return


def node_command(config: Path, topics: list[str], reliable: bool, depth: int) -> list[str]:
    """Give the node's command as bench_node runs it (reliable: deep inputs; deep outputs)."""
    cmd = [sys.executable, '-m', 'grasp_stiffness_ros', 'monitor', '--ros-args',
           '--params-file', str(config)]
    if reliable:
        for t in topics:
            for key, value in (('reliability', 'reliable'), ('history', 'keep_last'),
                               ('depth', str(depth))):
                cmd += ['-p', f'qos_overrides.{t}.subscription.{key}:={value}']
    for name in ('stability_index', 'contact_points', 'stiffness'):
        cmd += ['-p', f'qos_overrides.{bn.NODE}/{name}.publisher.depth:={depth}']
    return cmd


def windows(sent, out: list, t0: int, interval_ns: int, count: int) -> list[dict]:
    """Per window of input stamps: ticks sent, outputs with a sent stamp, kept up, latency."""
    import numpy as np
    rows = []
    rec = np.asarray(out, dtype=np.int64).reshape(-1, 4)
    wall, stamps = rec[:, 0], rec[:, 1]
    sent_set = np.unique(sent)
    valid = np.isin(stamps, sent_set)
    for k in range(count):
        lo, hi = t0 + k * interval_ns, t0 + (k + 1) * interval_ns
        n_sent = int(np.sum((sent >= lo) & (sent < hi)))
        inside = valid & (stamps >= lo) & (stamps < hi)
        n_out = int(np.unique(stamps[inside]).size)
        lat = bn.percentiles(wall[inside] - stamps[inside])
        rows.append({'sent': n_sent, 'out': n_out,
                     'kept': n_out / n_sent if n_sent else float('nan'),
                     'p50_ms': lat['p50'] if lat else float('nan'),
                     'p99_ms': lat['p99'] if lat else float('nan')})
    return rows


def run(args, tmp: Path) -> dict:
    import numpy as np
    config, topics, frames, u, v = bn.workload(args.config)
    reliable = args.qos == 'reliable'
    depth = args.depth
    seconds = args.minutes * 60.0
    domain = args.domain
    result: dict = {'minutes': args.minutes, 'rate': args.rate, 'qos': args.qos,
                    'fingers': len(topics)}
    node = relay = publisher = None
    listeners: list[bn.Listener] = []
    spinners: list[Spinner] = []
    try:
        node = bn.spawn(node_command(args.config, topics, reliable, depth), domain,
                        tmp / 'node.log')
        rcfg = {'topics': topics, 'reliable': reliable, 'in_depth': depth if reliable else 5,
                'out_depth': depth, 'out_topic': bn.RELAY_OUT, 'frame': config.grasp_frame}
        relay = bn.spawn([sys.executable, str(tmp / 'relay.py'), json.dumps(rcfg)], domain,
                         tmp / 'relay.log', stdout_pipe=True)
        node_l = bn.Listener(domain, f'{bn.NODE}/contact_points', None, diagnostics=True)
        relay_l = bn.Listener(domain, bn.RELAY_OUT, None, diagnostics=False)
        listeners = [node_l, relay_l]
        t_start = time.monotonic()
        while not (node_l.matched() and relay_l.matched()):
            for name, proc, log in (('node', node, 'node.log'), ('relay', relay, 'relay.log')):
                if proc.poll() is not None:
                    raise RuntimeError(f'{name} exited with {proc.returncode}:\n'
                                       + bn.log_tail(tmp / log))
            if time.monotonic() - t_start > args.wait_timeout:
                raise RuntimeError('no publisher of the node or relay output within '
                                   f'{args.wait_timeout:g} s:\n' + bn.log_tail(tmp / 'node.log'))
            node_l.spin(0.05)
            relay_l.spin(0.05)
        spinners = [Spinner(node_l), Spinner(relay_l)]
        for s in spinners:
            s.start()
        time.sleep(1.0)  # both sides finish matching

        snapshots: list[dict] = []

        def snapshot(label: str, during: bool = False) -> None:
            snapshots.append({
                'label': label, 'wall_ns': time.time_ns(), 'mono': time.monotonic(),
                'during_input': during,
                'node_rss_mb': rss_mb(node.pid), 'relay_rss_mb': rss_mb(relay.pid),
                'node_cpu_s': bn.cpu_seconds(node.pid), 'relay_cpu_s': bn.cpu_seconds(relay.pid),
                'listener_cpu_s': time.process_time(), 'busy_s': bn.system_busy_seconds(),
                'diag': bn.diag_counts(node_l.diag),
                'node_out': len(node_l.out), 'relay_out': len(relay_l.out)})

        snapshot('start')
        pcfg = {'topics': topics, 'frames': frames, 'reliable': reliable,
                'depth': depth if reliable else 5, 'rate': args.rate, 'seconds': seconds,
                'u': u, 'v': v, 'p0': 3.0, 'dp': 0.5, 'p_hz': 0.5, 'settle': 1.0,
                'wait_timeout': args.wait_timeout, 'ack_timeout': 30.0,
                'stamps_file': str(tmp / 'stamps.bin')}
        publisher = bn.spawn([sys.executable, str(tmp / 'publisher.py'), json.dumps(pcfg)],
                             domain, tmp / 'pub.log', stdout_pipe=True)
        next_snap = time.monotonic() + 1.0 + args.interval  # the publisher settles ~1 s
        k = 0
        # a loaded machine slows the publisher down (late ticks are sent at once, none
        # skipped), then it waits up to its ack_timeout for the reliable readers
        deadline = time.monotonic() + args.wait_timeout + 3.0 * seconds + 90.0
        while publisher.poll() is None:
            now = time.monotonic()
            if now >= next_snap:
                k += 1
                snapshot(f'{k * args.interval:g} s', during=True)
                print(f'  {snapshots[-1]["label"]}: node RSS {snapshots[-1]["node_rss_mb"]:.1f} '
                      f'MB, outputs node {snapshots[-1]["node_out"]} relay '
                      f'{snapshots[-1]["relay_out"]}', flush=True)
                next_snap += args.interval
            if now > deadline:
                raise RuntimeError('the publisher did not finish')
            for name, proc in (('node', node), ('relay', relay)):
                if proc.poll() is not None:
                    raise RuntimeError(f'{name} died ({proc.returncode})')
            time.sleep(0.05)
        pub_out = bn.stop(publisher)
        publisher = None
        pub = json.loads(pub_out.strip().splitlines()[-1])
        if 'error' in pub:
            raise RuntimeError(f'publisher: {pub["error"]}\n' + bn.log_tail(tmp / 'pub.log'))
        # drain: until nothing new for --drain s; one more /diagnostics period for the counts
        last, quiet = (-1, -1), time.monotonic()
        while time.monotonic() - quiet < args.drain:
            now_counts = (len(node_l.out), len(relay_l.out))
            if now_counts != last:
                last, quiet = now_counts, time.monotonic()
            time.sleep(0.1)
        time.sleep(1.2)
        snapshot('end')
        for s in spinners:
            s.halt.set()
        for s in spinners:
            s.join(timeout=2.0)
        spinners = []

        sent = np.fromfile(tmp / 'stamps.bin', dtype=np.int64)
        t0 = int(sent[0])
        interval_ns = int(args.interval * bn.NS)
        count = max(1, int(np.ceil((int(sent[-1]) - t0 + 1) / interval_ns)))
        keys = ('ticks', 'rate_hz', 'duration_s', 'late_ticks', 'acked')
        result['publisher'] = {key: pub[key] for key in keys}
        result['node_windows'] = windows(sent, node_l.out, t0, interval_ns, count)
        result['relay_windows'] = windows(sent, relay_l.out, t0, interval_ns, count)
        result['snapshots'] = [{k2: v2 for k2, v2 in s.items() if k2 != 'mono'}
                               for s in snapshots]
        result['sent'] = int(sent.size)
        node_total = sum(w['out'] for w in result['node_windows'])
        relay_total = sum(w['out'] for w in result['relay_windows'])
        result['node_kept'] = node_total / sent.size
        result['relay_kept'] = relay_total / sent.size
        t_ref = snapshots[0]['mono']
        for who in ('node', 'relay'):
            pts = [(s['mono'] - t_ref, s[f'{who}_rss_mb']) for s in snapshots
                   if s[f'{who}_rss_mb'] is not None]
            # the slope: over the input (not the drain), after the first minute when it can
            during = [(s['mono'] - t_ref, s[f'{who}_rss_mb']) for s in snapshots
                      if s[f'{who}_rss_mb'] is not None
                      and (s['during_input'] or s['label'] == 'start')]
            late = [p for p in during if p[0] >= 60.0]
            result[f'{who}_rss'] = {
                'start_mb': pts[0][1], 'end_mb': pts[-1][1], 'growth_mb': pts[-1][1] - pts[0][1],
                'max_mb': max(p[1] for p in pts),
                'mb_per_min': slope_per_min(late if len(late) >= 2 else during),
                'slope_from': ('input, after the first minute' if len(late) >= 2
                               else 'input, every snapshot')}
        # over the input: from the start snapshot to the last periodic one (before the drain)
        a, b = snapshots[0], snapshots[-2] if len(snapshots) > 2 else snapshots[-1]
        wall = (b['wall_ns'] - a['wall_ns']) / 1e9
        if wall > 0:
            result['cpu_pct'] = {
                who: 100.0 * (b[f'{who}_cpu_s'] - a[f'{who}_cpu_s']) / wall
                for who in ('node', 'relay', 'listener') if b[f'{who}_cpu_s'] is not None}
            result['cpu_pct']['machine'] = 100.0 * (b['busy_s'] - a['busy_s']) / wall
        result['node_diagnostics'] = snapshots[-1]['diag']
        relay_out = bn.stop(relay)
        result['relay_rc'] = relay.returncode
        relay = None
        try:
            result['relay'] = json.loads(relay_out.strip().splitlines()[-1])
        except (ValueError, IndexError):
            result['relay'] = {}
        bn.stop(node)
        result['node_rc'] = node.returncode
        node = None
        return result
    finally:
        for s in spinners:
            s.halt.set()
        bn.stop(publisher)
        bn.stop(relay)
        bn.stop(node)
        for listener in listeners:
            listener.close()


def report(r: dict, interval: float) -> None:
    nan = float('nan')
    print()
    print(f'soak: {r["minutes"]:g} min x {r["rate"]} Hz x {r["fingers"]} fingers, input QoS '
          f'{r["qos"]}; publisher {r["publisher"]["rate_hz"]:.1f} Hz over '
          f'{r["publisher"]["duration_s"]:.1f} s, late ticks {r["publisher"]["late_ticks"]}')
    print()
    print('window (input stamps)   sent  |  node out  kept %   p50 ms   p99 ms  |  relay out  '
          'kept %   p50 ms   p99 ms')
    for k, (n, b) in enumerate(zip(r['node_windows'], r['relay_windows'])):
        label = f'{k * interval:g}-{(k + 1) * interval:g} s'
        print(f'{label:<20} {n["sent"]:7d}  | {n["out"]:9d} {100 * n["kept"]:7.2f} '
              f'{n["p50_ms"]:8.3f} {n["p99_ms"]:8.3f}  | {b["out"]:9d} {100 * b["kept"]:7.2f} '
              f'{b["p50_ms"]:8.3f} {b["p99_ms"]:8.3f}')
    print()
    print('snapshot        node RSS MB  relay RSS MB   node outputs  relay outputs  | CPU % since '
          'the previous: node  relay  machine')
    previous = None
    for s in r['snapshots']:
        cpu = ''
        if previous is not None:
            wall = (s['wall_ns'] - previous['wall_ns']) / 1e9

            def pct(key: str) -> float:
                if s[key] is None or previous[key] is None or wall <= 0:
                    return nan
                return 100.0 * (s[key] - previous[key]) / wall
            cpu = (f'  | {pct("node_cpu_s"):30.1f} {pct("relay_cpu_s"):6.1f} '
                   f'{pct("busy_s"):8.1f}')
        print(f'{s["label"]:<14} {s["node_rss_mb"] or nan:12.1f} {s["relay_rss_mb"] or nan:13.1f}'
              f' {s["node_out"]:14d} {s["relay_out"]:14d}{cpu}')
        previous = s
    print()
    for who in ('node', 'relay'):
        m = r[f'{who}_rss']
        print(f'{who:<5} RSS {m["start_mb"]:.1f} -> {m["end_mb"]:.1f} MB (max {m["max_mb"]:.1f}):'
              f' growth {m["growth_mb"]:+.2f} MB, slope {m["mb_per_min"]:+.3f} MB/min '
              f'({m["slope_from"]})')
    cpu = r.get('cpu_pct', {})
    print('CPU % of one core over the run: ' + ', '.join(f'{k} {v:.1f}' for k, v in cpu.items()))
    d = r.get('node_diagnostics') or {}
    why = ', '.join(f'{k[9:]} {v}' for k, v in d.items() if k.startswith('rejected.'))
    print(f'node /diagnostics: received {d.get("received")}, samples {d.get("samples")}, '
          f'rejected {d.get("rejected")} ({why or "-"}); sent ticks {r["sent"]}')
    rl = r.get('relay') or {}
    print(f'relay: received {rl.get("received")}, published {rl.get("published")}, '
          f'incomplete {rl.get("incomplete")}')
    print(f'kept up overall: node {100 * r["node_kept"]:.3f} %, relay '
          f'{100 * r["relay_kept"]:.3f} %')


def verdict(r: dict) -> bool:
    slope = r['node_rss']['mb_per_min']
    mem = slope <= MAX_MB_PER_MIN
    kept = r['node_kept'] >= r['relay_kept'] - MAX_KEPT_GAP
    print()
    print(f'node RSS slope {slope:+.3f} MB/min (<= {MAX_MB_PER_MIN}) -> '
          f'{"OK" if mem else "FAIL"}')
    print(f'node kept up {100 * r["node_kept"]:.3f} % vs relay {100 * r["relay_kept"]:.3f} % '
          f'(gap <= {100 * MAX_KEPT_GAP:g} points) -> {"OK" if kept else "FAIL"}')
    ok = mem and kept
    print(f'VERDICT: {"PASS" if ok else "FAIL"}')
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--minutes', type=float, default=5.0, help='publishing time')
    parser.add_argument('--interval', type=float, default=60.0,
                        help='seconds between two snapshots / per-window rows (default 60)')
    parser.add_argument('--rate', type=int, default=1000, help='ticks per second (per finger)')
    parser.add_argument('--qos', choices=('reliable', 'sensor'), default='reliable',
                        help='input QoS of node and relay (default reliable, deep)')
    parser.add_argument('--depth', type=int, default=20000,
                        help='keep_last depth of the reliable input and of the outputs')
    parser.add_argument('--config', type=Path, default=bn.CONFIG)
    parser.add_argument('--domain', type=int, default=95, help='ROS_DOMAIN_ID of the run')
    parser.add_argument('--wait-timeout', type=float, default=60.0,
                        help='seconds to wait for start-up and matching')
    parser.add_argument('--drain', type=float, default=3.0,
                        help='stop draining after this many seconds without a new output')
    parser.add_argument('--json', type=Path, help='write the results here')
    args = parser.parse_args()
    if not args.minutes > 0 or not args.interval > 0:
        parser.error('--minutes and --interval must be > 0')
    if not 0 <= args.domain <= 232:
        parser.error('--domain must be in 0..232')
    os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

    def on_term(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, on_term)
    atexit.register(bn.kill_all)

    fingerprint = bn.source_fingerprint()
    print(f'bench_soak: {args.config.name}, {args.minutes:g} min, {os.cpu_count()} cpus, load '
          f'{os.getloadavg()[0]:.2f}, sources {fingerprint}', flush=True)
    try:
        with tempfile.TemporaryDirectory(prefix='bench_soak_') as tmpdir:
            tmp = Path(tmpdir)
            (tmp / 'publisher.py').write_text(bn.PUBLISHER_SRC)
            (tmp / 'relay.py').write_text(bn.RELAY_SRC)
            result = run(args, tmp)
    except KeyboardInterrupt:
        print('interrupted', file=sys.stderr)
        bn.kill_all()
        return 2
    except RuntimeError as err:
        print(f'ERROR: {err}', file=sys.stderr)
        bn.kill_all()
        return 2
    report(result, args.interval)
    print(f'\nload {os.getloadavg()[0]:.2f}')
    if bn.source_fingerprint() != fingerprint:
        print('warning: the package sources changed during the soak', file=sys.stderr)
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 0 if verdict(result) else 1


if __name__ == '__main__':
    sys.exit(main())
