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
``grasp-stiffness analyze BAG --params FILE --out DIR``: the node's pipeline on a bag, no DDS.

The messages are gated and synchronised by :class:`core.monitor.MonitorCore` in recorded order,
exactly as the node does live, and the samples are evaluated by the vectorised
:meth:`core.pipeline.GraspPipeline.update_many` (same numbers as the node's per-sample path).
Writes ``samples.csv``, ``summary.json``, ``results.mcap`` and ``index.png`` (DESIGN.md section 6).
Exit status: 0 success, 1 the bag broke part-way (what came before is written), 2 bad arguments or
parameters.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import json
import math
from pathlib import Path
import sys
import time
from typing import Any, Sequence

import numpy as np

from ..core.config import GraspConfig
from ..core.conventions import ALERT_LEVELS, FINGER_STATUS_NAMES, NS_PER_S
from ..core.errors import GraspConfigError
from ..core.monitor import MonitorCore
from ..core.param_file import load_config
from ..core.state import BatchResult, GatheredWrenches
from .errors import BagError, BagTruncatedError
from .poses import feed_poses, read_finger_poses
from .reader import read_wrenches

PER_FINGER_COLUMNS = ('in_contact', 'contact_x', 'contact_y', 'contact_z', 'normal_x',
                      'normal_y', 'normal_z', 'normal_force', 'tangential_force', 'torsion')
EXTRA_FINGER_COLUMNS = ('status', 'friction_use', 'hertz_ratio')
CONTACT_FINGER_COLUMNS = ('normal_stiffness', 'contact_semi_major', 'contact_semi_minor',
                          'hertz_caveat')


def resolve_topic(topic: str) -> str:
    """A node in the root namespace resolves a relative topic ``f1/wrench`` to ``/f1/wrench``."""
    return topic if topic.startswith('/') else '/' + topic


@dataclass
class Analysis:
    """What one analysis produced (also what the tests inspect)."""

    config: GraspConfig
    result: BatchResult
    core: MonitorCore
    events: list[dict[str, Any]] = field(default_factory=list)
    error: str | None = None
    timings: dict[str, float] = field(default_factory=dict)
    topics: tuple[str, ...] = ()


def run_pipeline(config: GraspConfig, records: Any, topics: Sequence[str],
                 progress: Any = None, poses: dict | None = None
                 ) -> tuple[BatchResult, MonitorCore]:
    """
    Gate, synchronise (recorded order) and evaluate every message of ``records``.

    Parameters
    ----------
    config : GraspConfig
    records : WrenchRecords
        From :func:`bag.reader.read_wrenches`.
    topics : sequence of str
        Wrench topic of each finger, in ``fingers`` order.
    """
    core = MonitorCore(config)
    feed_poses(core, poses or {})  # contacts.<f>.pose_topic (bag/poses.py)
    per_topic = [records.topics[t] for t in topics]
    frame_ok = []
    for finger, r in zip(config.contacts, per_topic):
        table = np.array([fid == finger.frame_id for fid in r.frame_ids] or [True], bool)
        frame_ok.append(table[r.frame_index] if len(r.frame_index) else np.zeros(0, bool))
    topic_to_finger = np.full(len(records.topic_names), -1)
    for j, t in enumerate(topics):
        topic_to_finger[records.topic_names.index(t)] = j
    order_finger = topic_to_finger[records.order_topic]
    keep = order_finger >= 0
    if progress is not None:
        progress(0, 2)
    rec = core.ingest_recording([r.stamp_ns for r in per_topic], frame_ok,
                                [r.wrench for r in per_topic], order_finger[keep],
                                records.order_index[keep], [r.log_ns for r in per_topic])
    samples = rec.samples
    # Gathered block by block (no (N, F, 6) copy); lambda_min(K) is a samples.csv column,
    # computed here with the rest, not while writing.
    result = core.pipeline.update_many(
        samples.stamp_ns, GatheredWrenches(rec.corrected, samples.index), samples.stale,
        rec.rejected, raw_min_eigenvalue=True, poses=core.sample_poses(samples))
    core.samples = len(samples)
    for j in range(len(topics)):
        codes = result.status[:, j]
        for code, name in enumerate(FINGER_STATUS_NAMES):
            if name in ('ok', 'stale', 'missing'):
                continue
            n = int(np.count_nonzero(codes == code))
            if n:
                core.rejected[name] += n
                core.finger_rejected[j][name] += n
    if progress is not None:
        progress(2, 2)
    return result, core


def alert_events(result: BatchResult, fingers: Sequence[str]) -> list[dict[str, Any]]:
    """Raise and clear events of every alert (kind, finger), in sample order."""
    events: list[dict[str, Any]] = []
    previous: tuple = ()
    changed = np.flatnonzero(result.alerts_changed)
    for i in changed.tolist():
        active = result.alerts[i]
        now = set(active)
        before = set(previous)
        from ..core.alerts import alert_message
        message = alert_message(active)
        stamp = int(result.stamp_ns[i])
        for kind, finger in [k for k in active if k not in before]:
            events.append({'stamp_ns': stamp, 'kind': kind, 'finger': finger,
                           'level': int(ALERT_LEVELS[kind]), 'message': message,
                           'event': 'raised'})
        for kind, finger in [k for k in previous if k not in now]:
            events.append({'stamp_ns': stamp, 'kind': kind, 'finger': finger,
                           'level': int(ALERT_LEVELS[kind]), 'message': message,
                           'event': 'cleared'})
        previous = active
    return events


def _json_safe(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def summary_dict(analysis: Analysis) -> dict[str, Any]:
    """summary.json content (DESIGN.md section 6 keys first)."""
    r = analysis.result
    n = len(r.stamp_ns)
    index = r.index[np.isfinite(r.index)]
    duration = float((r.stamp_ns[-1] - r.stamp_ns[0]) / NS_PER_S) if n > 1 else 0.0
    summary = {
        'samples': n,
        'duration_s': duration,
        'index': {
            'min': float(index.min()) if index.size else None,
            'median': float(np.median(index)) if index.size else None,
            'max': float(index.max()) if index.size else None,
        },
        'alerts': analysis.events,
        'rejected': analysis.core.rejected_summary() | {
            k: int(v) for k, v in analysis.core.rejected.items()},
        'index_mode': analysis.config.index,
        'model': analysis.config.model,
        'fingers': list(analysis.config.fingers),
        'topics': list(analysis.topics),
        'rejected_per_finger': {
            name: dict(c) for name, c in zip(analysis.config.fingers,
                                             analysis.core.finger_rejected)},
        'error': analysis.error,
        'timings_s': analysis.timings,
    }
    return _json_safe(summary)


def write_samples_csv(path: Path, analysis: Analysis) -> None:
    """samples.csv with the DESIGN.md section 6 columns, round-trip float precision."""
    r = analysis.result
    fingers = analysis.config.fingers
    header = ['stamp_ns', 'index', 'raw_min_eigenvalue', 'level'] + [f'eig_{i}' for i in range(6)]
    for f in fingers:
        header += [f'{f}.{c}' for c in PER_FINGER_COLUMNS]
    for f in fingers:
        header += [f'{f}.{c}' for c in EXTRA_FINGER_COLUMNS]
    header += ['alerts']
    # Contact-mechanics columns (issue #12), appended after the others.
    for f in fingers:
        header += [f'{f}.{c}' for c in CONTACT_FINGER_COLUMNS]
    n = len(r.stamp_ns)
    F = len(fingers)
    # Columns as Python lists: repr(float) is the shortest round-trip form ('nan' for NaN).
    cols: list[list[str]] = [list(map(str, r.stamp_ns.tolist())),
                             list(map(repr, r.index.tolist())),
                             list(map(repr, r.raw_min_eigenvalue.tolist())),
                             list(map(str, r.level.tolist()))]
    cols += [list(map(repr, r.eigenvalues[:, i].tolist())) for i in range(6)]
    contact = r.in_contact
    for j in range(F):
        point = np.where(contact[:, j, None], r.point[:, j], np.nan)
        normal = np.where(contact[:, j, None], r.normal[:, j], np.nan)
        cols.append(list(map(str, contact[:, j].astype(int).tolist())))
        cols += [list(map(repr, point[:, i].tolist())) for i in range(3)]
        cols += [list(map(repr, normal[:, i].tolist())) for i in range(3)]
        cols.append(list(map(repr, r.normal_force[:, j].tolist())))
        cols.append(list(map(repr, np.where(contact[:, j], r.tangential_force[:, j],
                                            np.nan).tolist())))
        cols.append(list(map(repr, np.where(contact[:, j], r.torsion[:, j],
                                            np.nan).tolist())))
    for j in range(F):
        cols.append([FINGER_STATUS_NAMES[c] for c in r.status[:, j].tolist()])
        cols.append(list(map(repr, r.friction_use[:, j].tolist())))
        cols.append(list(map(repr, r.hertz_ratio[:, j].tolist())))
    from ..core.alerts import alert_message
    messages: dict[tuple, str] = {}
    alert_col = []
    for active in r.alerts:
        m = messages.get(active)
        if m is None:
            m = messages[active] = '"' + alert_message(active) + '"'
        alert_col.append(m)
    cols.append(alert_col)
    for j in range(F):  # CONTACT_FINGER_COLUMNS
        cols.append(list(map(repr, r.normal_stiffness[:, j].tolist())))
        cols.append(list(map(repr, r.contact_semi_major[:, j].tolist())))
        cols.append(list(map(repr, r.contact_semi_minor[:, j].tolist())))
        cols.append(list(map(str, r.hertz_caveat[:, j].astype(int).tolist())))
    # -- optional measures (core/measures.py): 'nan' when off or unknown
    for name in ('index_std', 'natural_frequency_min', 'epsilon'):
        values = getattr(r, name)
        header.append(name)
        cols.append(list(map(repr, values.tolist())) if values is not None else ['nan'] * n)
    with open(path, 'w', encoding='utf-8', newline='') as fh:
        fh.write(','.join(header) + '\n')
        rows = zip(*cols) if n else ()
        fh.writelines(','.join(row) + '\n' for row in rows)


def write_results_mcap(path: Path, analysis: Analysis) -> None:
    """
    results.mcap: the node's output topics, log time = input stamp (DESIGN.md section 6).

    ``~/stability_index`` and ``~/stiffness`` every sample, ``~/contact_points`` every sample
    (as the node publishes it, :func:`..ros.conversions.contact_slots`: the fingers in contact in
    ``fingers`` order, a finger not in contact left out, quaternion with ``w >= 0``) and
    ``~/alert`` on every change of the active set.
    """
    from scipy.spatial.transform import Rotation

    from ..core.alerts import alert_message
    from .results import ResultsWriter
    from ..cdr import pose_array_cdr, stiffness_cdr

    r = analysis.result
    cfg = analysis.config
    n, F = r.in_contact.shape
    shown = (r.in_contact & np.isfinite(r.point_grasp).all(axis=-1)
             & np.isfinite(r.frame_grasp).all(axis=(-2, -1)))
    quat = np.zeros((n, F, 4))
    quat[..., 3] = 1.0
    if shown.any():
        quat[shown] = Rotation.from_matrix(r.frame_grasp[shown]).as_quat()
        quat[quat[..., 3] < 0.0] *= -1.0  # the node's sign (conversions.quaternion_from_matrix)
    position = r.point_grasp
    stamps = r.stamp_ns.tolist()
    index = r.index.tolist()
    with ResultsWriter(path) as writer:
        writer.add_result_topics()
        status_type = writer.types['diagnostic_msgs/msg/DiagnosticStatus']
        key_value = writer.types['diagnostic_msgs/msg/KeyValue']
        for i in range(n):
            t = stamps[i]
            writer.write_float64('/grasp_monitor/stability_index', t, index[i])
            writer.write('/grasp_monitor/stiffness', t, stiffness_cdr(r.stiffness[i]))
            writer.write('/grasp_monitor/contact_points', t,
                         pose_array_cdr(t, cfg.grasp_frame, position[i][shown[i]],
                                        quat[i][shown[i]]))
            if r.alerts_changed[i]:
                message = alert_message(r.alerts[i])
                writer.write('/grasp_monitor/alert', t, status_type(
                    level=int(r.level[i]), name='grasp_monitor: grasp', message=message,
                    hardware_id='none', values=[key_value(key='alerts', value=message),
                                                key_value(key='index', value=repr(index[i]))]))


def write_index_png(path: Path, analysis: Analysis) -> None:
    """index.png: the index and per-finger normal force over time, alerts marked (bag/plot.py)."""
    from .plot import plot_index_samples

    r = analysis.result
    cfg = analysis.config
    unit = 'N/m' if cfg.index == 'scaled' else 'SI'
    plot_index_samples(path, r.stamp_ns, r.index, r.normal_force, analysis.events,
                       fingers=cfg.fingers, threshold=cfg.stability_threshold,
                       min_contact_force=cfg.min_contact_force,
                       index_label=f'index ({cfg.index}, {unit})')


class _Progress:
    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self._last = -1

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        pct = int(100 * done / total)
        if pct != self._last:
            self._last = pct
            bar = '#' * (pct // 4)
            sys.stderr.write(f'\ranalyze [{bar:<25}] {pct:3d}% ({done}/{total} messages)')
            if done >= total:
                sys.stderr.write('\n')
            sys.stderr.flush()


def analyze(bag: str | Path, params: str | Path, out_dir: str | Path, *,
            start_s: float | None = None, end_s: float | None = None,
            remap: dict[str, str] | None = None, quiet: bool = True) -> tuple[Analysis, int]:
    """
    Analyse a bag and write the four outputs; return the analysis and the exit status.

    Raises
    ------
    GraspConfigError
        Invalid params file (exit status 2 at the command line).
    BagError
        The bag cannot be read at all, or a topic is missing / of the wrong type.
    """
    config = load_config(params)
    remap = remap or {}
    topics = tuple(resolve_topic(remap.get(resolve_topic(f.wrench_topic),
                                           remap.get(f.wrench_topic, f.wrench_topic)))
                   for f in config.contacts)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    status = 0
    error = None
    try:
        records = read_wrenches(Path(bag), list(topics), start_s=start_s, end_s=end_s)
    except BagTruncatedError as err:
        records = err.partial
        status = 1
        error = str(err)
    timings['read_decode'] = time.perf_counter() - t0
    t1 = time.perf_counter()
    progress = _Progress(not quiet)
    poses = read_finger_poses(Path(bag), config, remap, start_s=start_s, end_s=end_s)
    result, core = run_pipeline(config, records, topics, progress, poses)
    timings['compute'] = time.perf_counter() - t1
    analysis = Analysis(config, result, core, alert_events(result, config.fingers), error,
                        timings, topics)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t2 = time.perf_counter()
    write_samples_csv(out / 'samples.csv', analysis)
    write_results_mcap(out / 'results.mcap', analysis)
    write_index_png(out / 'index.png', analysis)
    timings['write'] = time.perf_counter() - t2
    (out / 'summary.json').write_text(json.dumps(summary_dict(analysis), indent=2) + '\n')
    return analysis, status


def add_analyze_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``grasp-stiffness analyze``."""
    parser.add_argument('bag', help='rosbag2 directory or a bare .mcap / .db3 file')
    parser.add_argument('--params', required=True, help='params YAML (DESIGN.md section 4)')
    parser.add_argument('--out', required=True, help='output directory (created)')
    parser.add_argument('--start', type=float, default=None,
                        help='seconds from the bag start to begin at')
    parser.add_argument('--end', type=float, default=None,
                        help='seconds from the bag start to stop at')
    parser.add_argument('--remap', action='append', default=[], metavar='OLD:=NEW',
                        help='read topic NEW for the configured topic OLD (repeatable)')
    parser.add_argument('--quiet', action='store_true', help='no progress bar or summary')


def run_analyze(args: argparse.Namespace) -> int:
    """Run ``analyze`` from parsed arguments; print a short summary; return the exit status."""
    remap = {}
    for item in args.remap:
        if ':=' not in item:
            print(f'error: --remap expects OLD:=NEW, got {item!r}', file=sys.stderr)
            return 2
        old, new = item.split(':=', 1)
        remap[old] = new
    try:
        analysis, status = analyze(args.bag, args.params, args.out, start_s=args.start,
                                   end_s=args.end, remap=remap, quiet=args.quiet)
    except GraspConfigError as err:
        print(f'error: {args.params}: {err}', file=sys.stderr)
        return 2
    except BagError as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    except FileNotFoundError as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    if analysis.error:
        print(f'error: {analysis.error} (results up to the break are written)',
              file=sys.stderr)
    if not args.quiet:
        s = summary_dict(analysis)
        idx = s['index']
        print(f"{s['samples']} samples over {s['duration_s']:.3f} s; index min/median/max = "
              f"{idx['min']}/{idx['median']}/{idx['max']}")
        for ev in s['alerts']:
            print(f"  {ev['stamp_ns']}  {ev['event']:<7} {ev['kind']} {ev['finger']}")
        print(f"rejected: { {k: v for k, v in s['rejected'].items() if v} }")
        print(f'wrote {args.out}/samples.csv, summary.json, results.mcap, index.png')
    return status
