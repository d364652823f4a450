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
import math
from pathlib import Path
import sys
import time
from typing import Any, Sequence

import numpy as np

from .errors import BagError, BagTruncatedError
from .outputs import AnalysisOutputs, FORMATS, Progress
from .reader import read_wrenches
from ..core.config import GraspConfig
from ..core.conventions import ALERT_LEVELS, FINGER_STATUS_NAMES, NS_PER_S
from ..core.errors import GraspConfigError
from ..core.monitor import MonitorCore
from ..core.param_file import load_config
from ..core.state import BatchResult, GatheredWrenches

PER_FINGER_COLUMNS = ('in_contact', 'contact_x', 'contact_y', 'contact_z', 'normal_x',
                      'normal_y', 'normal_z', 'normal_force', 'tangential_force', 'torsion')
EXTRA_FINGER_COLUMNS = ('status', 'friction_use', 'hertz_ratio')


def resolve_topic(topic: str) -> str:
    """Resolve a topic as a node in the root namespace does (``f1/wrench``: ``/f1/wrench``)."""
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
                 progress: Any = None) -> tuple[BatchResult, MonitorCore]:
    """
    Gate, synchronise (recorded order) and evaluate every message of ``records``.

    Parameters
    ----------
    config : GraspConfig
        The analysis' parameters.
    records : WrenchRecords
        From :func:`bag.reader.read_wrenches`.
    topics : sequence of str
        Wrench topic of each finger, in ``fingers`` order.
    progress : callable, optional
        ``progress(done, total)`` before and after the computation.

    """
    core = MonitorCore(config)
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
        rec.rejected, raw_min_eigenvalue=True)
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
    """samples.csv of a whole analysis (:class:`bag.outputs.SamplesCsv`, one window)."""
    from .outputs import sample_columns, SamplesCsv
    writer = SamplesCsv(path, sample_columns(analysis.config))
    writer.write(analysis.result)
    writer.close()


def write_results_mcap(path: Path, analysis: Analysis) -> None:
    """results.mcap of a whole analysis (:class:`bag.outputs.ResultsMcap`, one window)."""
    from .outputs import ResultsMcap
    writer = ResultsMcap(path, analysis.config.grasp_frame)
    writer.write(analysis.result)
    writer.close()


def write_index_png(path: Path, analysis: Analysis) -> None:
    """index.png of a whole analysis (:class:`bag.outputs.IndexPlot`, one window)."""
    from .outputs import IndexPlot
    plot = IndexPlot(analysis.config)
    plot.add(analysis.result, analysis.events)
    plot.draw(path)


def _bag_bytes(bag: Path) -> int:
    """Return the bag's size on disk [bytes] (the progress bar's total)."""
    try:
        if bag.is_dir():
            return sum(p.stat().st_size for p in bag.iterdir() if p.is_file())
        return bag.stat().st_size
    except OSError:
        return 0


def analyze(bag: str | Path, params: str | Path, out_dir: str | Path, *,
            start_s: float | None = None, end_s: float | None = None,
            remap: dict[str, str] | None = None, quiet: bool = True,
            format: str = 'csv') -> tuple[Analysis, int]:  # noqa: A002 - fleet passes format=
    """
    Analyse a bag and write the four outputs; return the analysis and the exit status.

    ``format`` is that of the samples table, ``'csv'`` (samples.csv) or ``'parquet'``
    (samples.parquet); ``quiet=False`` shows a progress bar on a terminal.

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
    if format not in FORMATS:
        raise ValueError(f'unknown format {format!r} (expected one of {", ".join(FORMATS)})')
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    status = 0
    error = None
    progress = Progress(_bag_bytes(Path(bag)), not quiet)
    try:
        records = read_wrenches(Path(bag), list(topics), start_s=start_s, end_s=end_s,
                                progress=progress.reader(0.5))
    except BagTruncatedError as err:
        records = err.partial
        status = 1
        error = str(err)
    timings['read_decode'] = time.perf_counter() - t0
    t1 = time.perf_counter()
    result, core = run_pipeline(config, records, topics, progress.reader(0.3))
    timings['compute'] = time.perf_counter() - t1
    analysis = Analysis(config, result, core, alert_events(result, config.fingers), error,
                        timings, topics)
    # The outputs, one window (the whole recording): bag/outputs.py.
    outputs = AnalysisOutputs(out_dir, config, format=format)
    try:
        outputs.write_window(result, analysis.events)
        outputs.close(summary_dict(analysis))   # summary.json gets the write timings
    except BaseException as err:  # noqa: B902 - Ctrl-C too: the files stay .partial
        outputs.abort(summary_dict(analysis), error=f'interrupted: {type(err).__name__}')
        raise
    finally:
        timings.update(outputs.timings, write=sum(outputs.timings.values()))
        progress.finish()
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
    parser.add_argument('--format', choices=FORMATS, default='csv',
                        help='samples table: samples.csv (default) or samples.parquet (zstd)')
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
                                   end_s=args.end, remap=remap, quiet=args.quiet,
                                   format=args.format)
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
        print(f'wrote {args.out}/samples.{args.format}, summary.json, results.mcap, index.png')
    return status
