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
Writes ``samples.csv``, ``summary.json``, ``results.mcap`` and ``index.png`` (docs/design.md §6).
Exit status: 0 success, 1 the bag broke part-way (what came before is written), 2 bad arguments or
parameters.

Streaming: the bag is read in windows (:func:`bag.reader.iter_wrench_windows`, about
``window_messages`` messages each) and each window is gated, synchronised
(:meth:`MonitorCore.ingest_window`, the undecided samples stay queued) and evaluated
(``update_many`` continues the alert and contact state), so memory is bounded by the window;
the result equals the whole-recording path :func:`run_pipeline` (``test/test_streaming.py``).
The output writers get one window at a time through this interface::

    out = Writer(out_dir, config, topics)             # opened before the first window
    for each window:
        out.write_window(window_result, events)      # BatchResult of the window's samples,
                                                     # and the alert events raised or cleared
                                                     # in it (AlertEvents.add, incremental)
    out.close(summary)                               # the summary.json dict, written last

``window_result`` is dropped after ``write_window`` (a writer keeps only what it needs).
:class:`_Outputs` implements it with :class:`bag.outputs.AnalysisOutputs`.

Stopped part-way (Ctrl-C; SIGTERM under :func:`bag.interrupt.sigterm_as_interrupt`, as the
command runs it; an error while writing) the outputs stay ``.partial`` and summary.json says
so; a run never leaves files of an earlier one beside its own (docs/design.md §6 *Outputs*).

(Somewhat over 500 lines: the pipeline, the summary and every way a run can end are kept beside
each other, since summary.json must describe each of them.)
"""
from __future__ import annotations

import argparse
from collections import deque
from dataclasses import dataclass, field
import math
from pathlib import Path
import sys
import time
from typing import Any, Iterable, Iterator, NamedTuple, Sequence

import numpy as np

from .errors import BagError, BagTruncatedError
from .index_stats import IndexStats
from .interrupt import (deferred_signals, interrupt_exit_status, interrupt_reason,
                        sigterm_as_interrupt)
from .outputs import AnalysisOutputs, clear_outputs, FORMATS, Progress, write_summary
from .poses import feed_poses, read_finger_poses
from .reader import DEFAULT_WINDOW_MESSAGES, iter_wrench_windows, WrenchRecords
from ..core.alerts import alert_message
from ..core.batch import concatenate_results, PendingBatch
from ..core.config import GraspConfig
from ..core.conventions import ALERT_LEVELS, FINGER_STATUS_NAMES, REJECT_REASONS
from ..core.eigen_worker import BATCH_CHUNK
from ..core.errors import GraspConfigError
from ..core.monitor import MonitorCore
from ..core.param_file import load_config
from ..core.state import BatchResult, GatheredWrenches


def resolve_topic(topic: str) -> str:
    """Resolve a relative topic ``f1/wrench`` to ``/f1/wrench`` (a node in the root namespace)."""
    return topic if topic.startswith('/') else '/' + topic


@dataclass
class Analysis:
    """What one analysis produced (also what the tests inspect)."""

    config: GraspConfig
    result: BatchResult | None  # None when analyze() ran with keep_result=False
    core: MonitorCore
    events: list[dict[str, Any]] = field(default_factory=list)
    error: str | None = None
    timings: dict[str, float] = field(default_factory=dict)
    topics: tuple[str, ...] = ()
    #: count, duration and index statistics of every sample (what summary.json needs;
    #: default: ``result``'s)
    stats: IndexStats | None = None
    #: False when the outputs stayed ``.partial`` (the run stopped before completing them)
    complete: bool = True

    def __post_init__(self) -> None:
        if self.stats is None:
            self.stats = IndexStats()
            if self.result is not None:
                self.stats.add(self.result.stamp_ns, self.result.index)


def _window_inputs(config: GraspConfig, records: WrenchRecords, topics: Sequence[str]
                   ) -> tuple[list, list, list, np.ndarray, np.ndarray, list]:
    """Return the arguments of :meth:`MonitorCore.ingest_recording` for ``records``."""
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
    # the log times are the arrivals and the stamp-plausibility clock (max_stamp_lead)
    logs = [r.log_ns for r in per_topic]
    return ([r.stamp_ns for r in per_topic], frame_ok, [r.wrench for r in per_topic],
            order_finger[keep], records.order_index[keep], logs, logs)


def _begin(core: MonitorCore, rec: Any, chunk_size: int = BATCH_CHUNK) -> PendingBatch:
    """Begin evaluating grouped samples (``RecordingSamples``), continuing the pipeline's state."""
    samples = rec.samples
    # Gathered block by block (no (N, F, 6) copy); lambda_min(K) is a samples.csv column,
    # computed here with the rest, not while writing.
    return core.pipeline.begin_many(
        samples.stamp_ns, GatheredWrenches(rec.corrected, samples.index), samples.stale,
        rec.rejected, chunk_size=chunk_size, raw_min_eigenvalue=True,
        poses=core.sample_poses(samples))


def _complete(core: MonitorCore, pending: PendingBatch) -> BatchResult:
    """Complete :func:`_begin`'s batch and count its samples and rejections in ``core``."""
    result = pending.complete()
    core.samples += len(result.stamp_ns)
    for j in range(len(core.names)):
        codes = result.status[:, j]
        for code, name in enumerate(FINGER_STATUS_NAMES):
            if name in ('ok', 'stale', 'missing'):
                continue
            n = int(np.count_nonzero(codes == code))
            if n:
                core.rejected[name] += n
                core.finger_rejected[j][name] += n
    return result


def _evaluate(core: MonitorCore, rec: Any) -> BatchResult:
    """Evaluate grouped samples (``RecordingSamples``), continuing the pipeline's state."""
    return _complete(core, _begin(core, rec))


def run_pipeline(config: GraspConfig, records: Any, topics: Sequence[str],
                 progress: Any = None, poses: dict | None = None
                 ) -> tuple[BatchResult, MonitorCore]:
    """
    Gate, synchronise (recorded order) and evaluate every message of ``records`` at once.

    The whole-recording path (the reference of :func:`iter_pipeline`).

    Parameters
    ----------
    config : GraspConfig
        The configuration.
    records : WrenchRecords
        From :func:`bag.reader.read_wrenches`.
    topics : sequence of str
        Wrench topic of each finger, in ``fingers`` order.
    progress : callable, optional
        ``progress(done, total)``.
    poses : dict, optional
        Recorded poses per finger (:func:`bag.poses.read_finger_poses`).

    """
    core = MonitorCore(config)
    feed_poses(core, poses or {})  # contacts.<f>.pose_topic (bag/poses.py)
    if progress is not None:
        progress(0, 2)
    rec = core.ingest_recording(*_window_inputs(config, records, topics))
    result = _evaluate(core, rec)
    if progress is not None:
        progress(2, 2)
    return result, core


def iter_pipeline(config: GraspConfig, windows: Iterable[WrenchRecords], topics: Sequence[str],
                  poses: dict | None = None, *, core: MonitorCore | None = None,
                  chunk_size: int = BATCH_CHUNK) -> Iterator[Window]:
    """
    Gate, synchronise and evaluate a recording window by window; yield each window's result.

    ``windows``: consecutive pieces of the recording (:func:`bag.reader.iter_wrench_windows`).
    Yields a :class:`Window` (the ``BatchResult`` of the samples decided in that window, the
    core, the monitor's own alert events of that window), then one more for the samples
    decided at the end; the results concatenated (:func:`core.batch.concatenate_results`)
    equal :func:`run_pipeline` on the whole recording, and the core ends with the same
    counters.

    A window's eigenvalues are decomposed on the eigen worker while this thread reads, gates
    and assembles the next window: each window is yielded once the next has begun.

    ``core``: a new ``MonitorCore(config)`` to use (the caller keeps its counters should the
    iteration be interrupted); ``chunk_size``: samples per block (a speed setting).
    """
    core = MonitorCore(config) if core is None else core
    feed_poses(core, poses or {})  # contacts.<f>.pose_topic (bag/poses.py)
    begun: list[tuple[PendingBatch, list]] = []   # at most two: the one waiting, the next
    try:
        for records in windows:
            rec = core.ingest_window(*_window_inputs(config, records, topics))
            begun.append((_begin(core, rec, chunk_size), core.watch.take_events()))
            if len(begun) == 2:
                pending, events = begun.pop(0)
                yield Window(_complete(core, pending), core, events)
        rec = core.finish()
        begun.append((_begin(core, rec, chunk_size), core.watch.take_events()))
        while begun:
            pending, events = begun.pop(0)
            yield Window(_complete(core, pending), core, events)
    finally:
        # Abandoned (an error, Ctrl-C, the caller stopped): the worker skips what it has not
        # started of the window that will never be completed.
        for pending, _ in begun:
            pending.cancel()


class Window(NamedTuple):
    """One window of :func:`iter_pipeline`."""

    #: The samples decided in the window.
    result: BatchResult
    #: The monitor core. Its sample and status counts end with this window; what the gates
    #: count while ingesting includes the next window, already begun.
    core: MonitorCore
    #: The monitor's own alert events of the window (not_monitored, clock_jump), in order.
    monitor_events: list[dict[str, Any]]


class AlertEvents:
    """
    :func:`alert_events` incrementally: the raise and clear events of consecutive results.

    Carries the active set from one :meth:`add` to the next, so the events of the windows of a
    recording, joined, are those of the whole result.
    """

    def __init__(self) -> None:
        self.previous: tuple = ()

    def add(self, result: BatchResult) -> list[dict[str, Any]]:
        """Return the events of ``result``'s samples, in sample order."""
        events: list[dict[str, Any]] = []
        previous = self.previous
        for i in np.flatnonzero(result.alerts_changed).tolist():
            active = result.alerts[i]
            now = set(active)
            before = set(previous)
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
        self.previous = previous
        return events


def alert_events(result: BatchResult, fingers: Sequence[str]) -> list[dict[str, Any]]:
    """Raise and clear events of every alert (kind, finger), in sample order."""
    return AlertEvents().add(result)


def _in_reason_order(counts: dict[str, int]) -> dict[str, int]:
    """Return ``counts`` ordered as REJECT_REASONS (then any other key by name)."""
    rank = {reason: k for k, reason in enumerate(REJECT_REASONS)}
    return {k: int(counts[k]) for k in sorted(counts, key=lambda k: (rank.get(k, len(rank)), k))}


def _json_safe(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def summary_dict(analysis: Analysis) -> dict[str, Any]:
    """summary.json content (docs/design.md §6 keys first)."""
    stats = analysis.stats
    summary = {
        'samples': stats.samples,
        'duration_s': stats.duration_s,
        'index': {'min': stats.min, 'median': stats.median(), 'max': stats.max},
        'alerts': analysis.events,
        'rejected': analysis.core.rejected_summary() | {
            k: int(v) for k, v in analysis.core.rejected.items()},
        'index_mode': analysis.config.index,
        'model': analysis.config.model,
        'fingers': list(analysis.config.fingers),
        'topics': list(analysis.topics),
        'rejected_per_finger': {
            name: _in_reason_order(c) for name, c in zip(analysis.config.fingers,
                                                         analysis.core.finger_rejected)},
        'error': '; '.join(filter(None, [analysis.error, stats.error])) or None,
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


class _Outputs:
    """
    :class:`bag.outputs.AnalysisOutputs` fed window by window, plus what the summary needs.

    Every output file is appended per window; the summary's statistics
    (:class:`bag.index_stats.IndexStats`, bounded memory, its exact median included) and alert
    events count a window once it is written to every file (the writers run behind the
    evaluation, bag/lanes.py), so that after :meth:`finish` they describe the files.
    """

    def __init__(self, out: Path, config: GraspConfig, fmt: str) -> None:
        self.files = AnalysisOutputs(out, config, format=fmt)
        self.stats = IndexStats()
        self.events: list[dict[str, Any]] = []
        self._pending: deque[tuple[np.ndarray, np.ndarray, list]] = deque()
        self._counted = 0

    def write_window(self, result: BatchResult, events: list[dict[str, Any]]) -> None:
        """Hand one window's samples (and its alert events) to every output."""
        self.files.write_window(result, events)
        self._pending.append((result.stamp_ns, result.index, events))
        self._count()

    def _count(self) -> None:
        while self._pending and self._counted < self.files.windows_written:
            stamps, index, events = self._pending[0]
            self.stats.add(stamps, index)
            self.events += events
            self._pending.popleft()
            self._counted += 1

    def finish(self, tolerant: bool = False) -> None:
        """Wait for the writers and complete the files (:meth:`AnalysisOutputs.finish`)."""
        try:
            self.files.finish(tolerant)
        finally:
            self._count()
            self._pending.clear()   # never written (a write failed)


def _guarded(windows: Iterable[Any], broke: list[BaseException]) -> Iterator[Any]:
    """Yield from ``windows``; a BagError raised while reading ends it, stored in ``broke``."""
    it = iter(windows)
    while True:
        try:
            item = next(it)
        except StopIteration:
            return
        except BagError as err:
            broke.append(err)
            return
        yield item


def _failure_summary(config: GraspConfig, topics: Sequence[str], error: str,
                     interrupted: bool) -> dict[str, Any]:
    """Return the summary.json of a run that stopped before its outputs were opened."""
    analysis = Analysis(config, None, MonitorCore(config), [], error,
                        {'read_decode': 0.0, 'compute': 0.0, 'write': 0.0}, tuple(topics))
    return summary_dict(analysis) | {'complete': False, 'interrupted': interrupted,
                                     'analysed_until_ns': None, 'partial_files': []}


def analyze(bag: str | Path, params: str | Path, out_dir: str | Path, *,
            start_s: float | None = None, end_s: float | None = None,
            remap: dict[str, str] | None = None, quiet: bool = True,
            window_messages: int = DEFAULT_WINDOW_MESSAGES,
            keep_result: bool = True,
            format: str = 'csv') -> tuple[Analysis, int]:  # noqa: A002 - fleet passes format=
    """
    Analyse a bag window by window and write the outputs; return the analysis and status.

    Status 0: complete; 1: the bag broke part-way (the outputs hold what came before, under
    their final names, and summary.json the ``error``) or writing failed part-way (the outputs
    stay ``.partial``). The outputs of an earlier run in ``out_dir`` are removed first; every
    path out of here that has opened the bag leaves a summary.json, written last (see
    docs/design.md §6 for its keys).

    Parameters
    ----------
    bag : str or Path
        The bag (directory or bare storage file).
    params : str or Path
        The params YAML.
    out_dir : str or Path
        Output directory (created).
    start_s, end_s : float, optional
        Time bounds in seconds from the bag's first message.
    remap : dict, optional
        Configured topic -> topic read instead.
    quiet : bool, optional
        No progress bar.
    window_messages : int, optional
        About how many messages (all fingers) are read, evaluated and written at a time.
    keep_result : bool, optional
        Also join the windows' results into ``Analysis.result`` (for callers that inspect
        it; memory then grows with the recording). ``grasp-stiffness analyze`` does not.
    format : {'csv', 'parquet'}, optional
        The samples table: ``samples.csv`` or ``samples.parquet`` (bag/outputs.py).

    Raises
    ------
    GraspConfigError
        Invalid params file (exit status 2 at the command line); ``out_dir`` is not touched.
    BagError
        ``out_dir`` cannot be written, or the bag cannot be read at all, or a topic is
        missing / of the wrong type (summary.json then holds the ``error``).
    KeyboardInterrupt
        Ctrl-C (or :class:`Terminated`, SIGTERM under :func:`sigterm_as_interrupt`): the
        outputs stay ``.partial`` and summary.json says ``interrupted`` and how far it got.

    """
    config = load_config(params)
    if format not in FORMATS:
        raise ValueError(f'unknown format {format!r} (expected one of {", ".join(FORMATS)})')
    remap = remap or {}
    topics = tuple(resolve_topic(remap.get(resolve_topic(f.wrench_topic),
                                           remap.get(f.wrench_topic, f.wrench_topic)))
                   for f in config.contacts)
    timings = {'read_decode': 0.0, 'compute': 0.0, 'write': 0.0}
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        clear_outputs(out)   # the run starts: nothing of an earlier one stays beside it
    except OSError as err:
        raise BagError(out, f'cannot write: {err.strerror or err}') from err
    progress = Progress(_bag_bytes(Path(bag)), not quiet)
    try:
        windows = iter_wrench_windows(Path(bag), list(topics), start_s=start_s, end_s=end_s,
                                      window_messages=window_messages,
                                      progress=progress.reader())
        writer = _Outputs(out, config, format)
    except BaseException as err:  # noqa: B902 - also Ctrl-C: summary.json says what happened
        progress.close()
        interrupted = isinstance(err, KeyboardInterrupt)
        text = interrupt_reason(err) if interrupted else str(err)
        try:
            write_summary(out, _failure_summary(config, topics, text, interrupted))
        except OSError:   # DIR itself cannot be written: the error says so
            pass
        raise
    kept: list[BatchResult] = []
    tracker = AlertEvents()
    core = MonitorCore(config)
    broke: list[BaseException] = []
    done = False
    try:
        source = _timed(_guarded(windows, broke), timings, 'read_decode')
        t1 = time.perf_counter()
        poses = read_finger_poses(Path(bag), config, remap, start_s=start_s, end_s=end_s)
        for result, core, monitor_events in iter_pipeline(config, source, topics, poses,
                                                          core=core):
            t2 = time.perf_counter()
            timings['compute'] += t2 - t1
            # the sample alerts' events and the monitor's own (not_monitored, clock_jump)
            events = tracker.add(result) + monitor_events
            events.sort(key=lambda e: e['stamp_ns'])
            with deferred_signals():   # a window is written whole, or not at all
                writer.write_window(result, events)
            if keep_result:
                kept.append(result)
            t1 = time.perf_counter()
            timings['write'] += t1 - t2
        timings['compute'] += time.perf_counter() - t1
        timings['compute'] -= timings['read_decode']  # the reader ran inside the loop
        cause = windows.error if windows.error is not None else (broke[0] if broke else None)
        error = None if cause is None else str(cause)
        with deferred_signals():   # the files are completed whole (a Ctrl-C waits for it)
            writer.finish()   # every window handed over is written; a write error raises here
        if cause is not None and not writer.stats.samples:
            # Broke before its first sample: as a bag that cannot be opened.
            writer.files.discard(summary_dict(Analysis(
                config, None, core, writer.events, error, timings, topics, writer.stats,
                complete=False)))
            done = True
            raise cause
        analysis = Analysis(config, concatenate_results(kept) if keep_result else None, core,
                            writer.events, error, timings, topics, writer.stats)
        writer.files.close(summary_dict(analysis))
        done = True
    except BaseException as err:  # noqa: B902 - Ctrl-C too: the files stay .partial
        interrupted = isinstance(err, KeyboardInterrupt)
        with deferred_signals():   # a second Ctrl-C waits until summary.json is written
            windows.close()
            progress.close()
            if not done:
                if interrupted:
                    text = interrupt_reason(err)
                else:   # the reader's errors name file and offset themselves
                    text = (str(err) if isinstance(err, BagError)
                            else f'{type(err).__name__}: {err}')
                writer.finish(tolerant=True)   # the windows handed over are written whole
                analysis = Analysis(
                    config, concatenate_results(kept) if keep_result and kept else None,
                    core, writer.events, text, timings, topics, writer.stats, complete=False)
                try:
                    writer.files.abort(summary_dict(analysis), interrupted=interrupted)
                except Exception:  # noqa: B902 - e.g. a full disk: the .partial names tell
                    pass
            writer.stats.close()
        if done or interrupted or not isinstance(err, OSError):
            raise   # done: the outputs and summary.json are complete, nothing to undo
        return analysis, 1   # writing failed part-way: what was written stays .partial
    timings.update(writer.files.timings)
    writer.stats.close()
    progress.finish()
    return analysis, 0 if error is None else 1


def _timed(items: Iterable[Any], timings: dict[str, float], key: str) -> Iterator[Any]:
    """Yield from ``items``, adding the time spent producing them to ``timings[key]``."""
    it = iter(items)
    while True:
        t0 = time.perf_counter()
        try:
            item = next(it)
        except StopIteration:
            timings[key] += time.perf_counter() - t0
            return
        timings[key] += time.perf_counter() - t0
        yield item


def add_analyze_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``grasp-stiffness analyze``."""
    parser.add_argument('bag', help='rosbag2 directory or a bare .mcap / .db3 file')
    parser.add_argument('--params', required=True, help='params YAML (docs/design.md §4)')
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
        with sigterm_as_interrupt():
            analysis, status = analyze(args.bag, args.params, args.out, start_s=args.start,
                                       end_s=args.end, remap=remap, quiet=args.quiet,
                                       keep_result=False, format=args.format)
    except KeyboardInterrupt as err:   # Ctrl-C or SIGTERM: 130 / 143
        print(f'{interrupt_reason(err)}: the outputs in {args.out} are left as *.partial '
              '(summary.json says how far it got)', file=sys.stderr)
        return interrupt_exit_status(err)
    except GraspConfigError as err:
        print(f'error: {args.params}: {err}', file=sys.stderr)
        return 2
    except BagTruncatedError as err:    # broken before the first sample (summary.json says so)
        print(f'error: {err}', file=sys.stderr)
        return 1
    except (BagError, ValueError) as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    except FileNotFoundError as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    if analysis.error:
        where = ('results up to the break are written' if analysis.complete
                 else f'the outputs in {args.out} are left as *.partial')
        print(f'error: {analysis.error} ({where})', file=sys.stderr)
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
