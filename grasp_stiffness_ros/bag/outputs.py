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
``analyze``'s output files, written window by window in bounded memory (docs/design.md §6).

:class:`AnalysisOutputs` takes the samples of a recording one window at a time
(:meth:`~AnalysisOutputs.write_window`, a :class:`core.state.BatchResult` per window) and appends
each to its file, never holding the whole recording:

* ``samples.csv`` (or ``samples.parquet`` with ``format='parquet'``): the columns of
  :func:`sample_columns`, one table per window through pyarrow's columnar writers;
* ``results.mcap``: the node's output topics, CDR built from the window's arrays
  (:mod:`grasp_stiffness_ros.cdr`'s ``*_many`` encoders,
  :meth:`bag.results.ResultsWriter.write_rows`);
* ``index.png``: index and normal-force envelopes accumulated per window
  (:class:`bag.plot.Envelope`) and drawn at the end;
* ``summary.json`` last, by :meth:`~AnalysisOutputs.close` (complete) or
  :meth:`~AnalysisOutputs.abort` (interrupted).

Every file is written as ``<name>.partial`` in the output directory and renamed into place only
when complete; an interrupted run keeps its ``.partial`` files (valid files holding the windows
written so far) and says so in summary.json (``complete: false``, ``interrupted``,
``analysed_until_ns``, ``partial_files``). The outputs of an earlier run in the directory
(:data:`OUTPUT_FILES` and their ``.partial`` forms) are removed when a run starts
(:func:`clear_outputs`), so a directory never mixes two runs. :class:`Progress` is the run's
progress bar (tqdm, on a terminal only).

Value rules of samples.csv (the same values as the per-value writer it replaces): ``stamp_ns``
and ``level`` integers, ``<f>.in_contact`` 0/1, floats in their shortest round-trip form
(pyarrow's: ``1`` for 1.0, ``2.5e-05`` as ``0.000025``, read back to the same double), NaN as
``nan``, text (``<f>.status``, ``alerts``) quoted. In samples.parquet (zstd) ``in_contact`` and
``level`` are int8 (the CSV's 0/1 and 0..3 values, not bool), text columns are strings.

(Somewhat over 500 lines: the four outputs share the window protocol, the ``.partial`` naming
and the summary, which are clearest in one place.)
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import sys
import time
from typing import Any, Callable, Iterable, NamedTuple, Sequence

import numpy as np

from .lanes import WriterLane
from ..core.alerts import alert_message
from ..core.config import GraspConfig
from ..core.conventions import FINGER_STATUS_NAMES
from ..core.state import BatchResult

__all__ = ['AnalysisOutputs', 'clear_outputs', 'Column', 'FORMATS', 'IndexPlot', 'OUTPUT_FILES',
           'PARTIAL', 'Progress', 'ResultsMcap', 'SamplesCsv', 'SamplesParquet', 'sample_columns',
           'write_summary']

#: Formats of the samples table: ``--format`` of ``analyze`` and ``analyze-many``.
FORMATS = ('csv', 'parquet')
#: Samples encoded into results.mcap at a time: bounds the writer's transient memory (~4 kB a
#: sample; 8192 peaked 25 MB above 2048, which is also ~15 % faster: it stays in cache).
RESULTS_BLOCK = 2048
#: Every file an analysis writes into its directory (summary.json last).
OUTPUT_FILES = ('samples.csv', 'samples.parquet', 'results.mcap', 'index.png', 'summary.json')
#: Suffix of a file being written, or left by a run that did not complete.
PARTIAL = '.partial'


def clear_outputs(out_dir: str | Path) -> list[str]:
    """
    Remove the outputs of an earlier run from ``out_dir``; return the names removed.

    Only :data:`OUTPUT_FILES` and their ``.partial`` forms are touched (any other file stays).
    """
    removed = []
    for name in OUTPUT_FILES:
        for candidate in (name, name + PARTIAL):
            path = Path(out_dir) / candidate
            if path.is_file() or path.is_symlink():
                path.unlink()
                removed.append(candidate)
    return removed


def write_summary(out_dir: str | Path, summary: dict[str, Any]) -> None:
    """Write ``summary.json`` via ``summary.json.partial`` and a rename (never half-written)."""
    path = Path(out_dir) / 'summary.json'
    tmp = path.with_name(path.name + PARTIAL)
    tmp.write_text(json.dumps(summary, indent=2) + '\n')
    os.replace(tmp, path)


class Column(NamedTuple):
    """
    One samples-table column.

    ``kind`` is ``'int'`` (int64), ``'flag'`` (0/1, int8), ``'small'`` (int8), ``'float'``
    (float64) or ``'text'``; ``get(result)`` returns the window's values: an (n,) array, or for
    ``'text'`` a pair ``(codes (n,) int, labels)`` with value ``labels[codes[i]]``.
    """

    name: str
    kind: str
    get: Callable[[BatchResult], Any]


def _masked(field: str, j: int, axis: int | None = None) -> Callable[[BatchResult], Any]:
    """Return a getter of finger ``j``'s ``field`` (component ``axis``), NaN out of contact."""
    def get(r: BatchResult) -> np.ndarray:
        values = getattr(r, field)[:, j] if axis is None else getattr(r, field)[:, j, axis]
        return np.where(r.in_contact[:, j], values, np.nan)
    return get


def _alert_texts(r: BatchResult) -> tuple[np.ndarray, list[str]]:
    """Return codes and messages of the samples' active alert sets (the ``~/alert`` message)."""
    n = len(r.alerts)
    if not n:
        return np.zeros(0, np.int32), []
    # The set changes only where alerts_changed says so: look it up there, repeat in between.
    starts = np.flatnonzero(np.r_[True, r.alerts_changed[1:n]])
    table: dict[tuple, int] = {}
    at = [table.setdefault(r.alerts[i], len(table)) for i in starts.tolist()]
    codes = np.repeat(np.asarray(at, np.int32), np.diff(np.r_[starts, n]))
    return codes, [alert_message(a) for a in table]


def sample_columns(config: GraspConfig) -> list[Column]:
    """
    Return the samples table's columns in order (docs/design.md §6 samples.csv).

    The contract's columns first, then the extensions; a new column is one more line at the end.
    """
    cols = [Column('stamp_ns', 'int', lambda r: r.stamp_ns),
            Column('index', 'float', lambda r: r.index),
            Column('raw_min_eigenvalue', 'float', lambda r: r.raw_min_eigenvalue),
            Column('level', 'small', lambda r: r.level)]
    cols += [Column(f'eig_{i}', 'float', lambda r, i=i: r.eigenvalues[:, i]) for i in range(6)]
    for j, f in enumerate(config.fingers):
        cols.append(Column(f'{f}.in_contact', 'flag', lambda r, j=j: r.in_contact[:, j]))
        cols += [Column(f'{f}.contact_{a}', 'float', _masked('point', j, i))
                 for i, a in enumerate('xyz')]
        cols += [Column(f'{f}.normal_{a}', 'float', _masked('normal', j, i))
                 for i, a in enumerate('xyz')]
        cols += [Column(f'{f}.normal_force', 'float', lambda r, j=j: r.normal_force[:, j]),
                 Column(f'{f}.tangential_force', 'float', _masked('tangential_force', j)),
                 Column(f'{f}.torsion', 'float', _masked('torsion', j))]
    for j, f in enumerate(config.fingers):
        cols += [Column(f'{f}.status', 'text',
                        lambda r, j=j: (r.status[:, j], FINGER_STATUS_NAMES)),
                 Column(f'{f}.friction_use', 'float', lambda r, j=j: r.friction_use[:, j]),
                 Column(f'{f}.hertz_ratio', 'float', lambda r, j=j: r.hertz_ratio[:, j])]
    cols.append(Column('alerts', 'text', _alert_texts))
    # Contact-mechanics columns (issue #12): elliptical Hertz and the Hertz caveat.
    for j, f in enumerate(config.fingers):
        cols += [Column(f'{f}.normal_stiffness', 'float',
                        lambda r, j=j: r.normal_stiffness[:, j]),
                 Column(f'{f}.contact_semi_major', 'float',
                        lambda r, j=j: r.contact_semi_major[:, j]),
                 Column(f'{f}.contact_semi_minor', 'float',
                        lambda r, j=j: r.contact_semi_minor[:, j]),
                 Column(f'{f}.hertz_caveat', 'flag', lambda r, j=j: r.hertz_caveat[:, j])]
    # Optional grasp measures (core/measures.py): nan when off or unknown.
    for name in ('index_std', 'natural_frequency_min', 'epsilon'):
        cols.append(Column(name, 'float', lambda r, name=name: _measure(r, name)))
    return cols


def _measure(r: BatchResult, name: str) -> np.ndarray:
    values = getattr(r, name)
    return np.full(len(r.stamp_ns), np.nan) if values is None else values


def _arrow_type(kind: str) -> Any:
    import pyarrow as pa
    return {'int': pa.int64(), 'flag': pa.int8(), 'small': pa.int8(), 'float': pa.float64(),
            'text': pa.string()}[kind]


def _schema(columns: Sequence[Column]) -> Any:
    import pyarrow as pa
    return pa.schema([(c.name, _arrow_type(c.kind)) for c in columns])


def _table(columns: Sequence[Column], schema: Any, r: BatchResult) -> Any:
    """Return one window's samples as a pyarrow Table of ``schema``."""
    import pyarrow as pa
    import pyarrow.compute as pc

    arrays = []
    for col, field in zip(columns, schema):
        if col.kind == 'text':
            codes, labels = col.get(r)
            arrays.append(pc.take(pa.array(list(labels), pa.string()),
                                  pa.array(np.asarray(codes, np.int32))))
        else:
            values = np.ascontiguousarray(col.get(r))
            arrays.append(pa.array(values.astype(field.type.to_pandas_dtype(), copy=False)))
    return pa.Table.from_arrays(arrays, schema=schema)


class SamplesCsv:
    """samples.csv, appended one window (:meth:`write`) at a time by pyarrow's CSV writer."""

    def __init__(self, path: str | Path, columns: Sequence[Column]) -> None:
        import pyarrow as pa
        import pyarrow.csv as pacsv

        self.columns = list(columns)
        self.schema = _schema(self.columns)
        self._sink = pa.OSFile(str(path), 'wb')
        # The header as the contract spells it (unquoted); pyarrow would quote the names.
        self._sink.write((','.join(c.name for c in self.columns) + '\n').encode())
        # Batches of 32768 rows format ~10 % faster than pyarrow's default 1024.
        self._writer = pacsv.CSVWriter(self._sink, self.schema, write_options=pacsv.WriteOptions(
            include_header=False, batch_size=32768))

    def write(self, r: BatchResult) -> None:
        """Append the window's rows."""
        if len(r.stamp_ns):
            self._writer.write_table(_table(self.columns, self.schema, r))

    def close(self) -> None:
        """Flush and close the file."""
        self._writer.close()
        self._sink.close()


class SamplesParquet:
    """samples.parquet (zstd), one row group per window (:meth:`write`)."""

    def __init__(self, path: str | Path, columns: Sequence[Column]) -> None:
        import pyarrow.parquet as pq

        self.columns = list(columns)
        self.schema = _schema(self.columns)
        self._writer = pq.ParquetWriter(str(path), self.schema, compression='zstd')

    def write(self, r: BatchResult) -> None:
        """Append the window's rows."""
        if len(r.stamp_ns):
            self._writer.write_table(_table(self.columns, self.schema, r))

    def close(self) -> None:
        """Write the footer and close the file."""
        self._writer.close()


class ResultsMcap:
    """
    results.mcap: the node's output topics, log time = input stamp (docs/design.md §6).

    ``~/stability_index`` and ``~/stiffness`` every sample, ``~/contact_points`` every sample
    (as the node publishes it, :func:`ros.conversions.contact_slots`: the fingers in contact
    with finite geometry, in ``fingers`` order, the others left out; quaternion with
    ``w >= 0``) and ``~/alert`` on every change of the active set.
    """

    def __init__(self, path: str | Path, grasp_frame: str) -> None:
        from .results import ResultsWriter

        self.grasp_frame = grasp_frame
        self.writer = ResultsWriter(path)
        self.writer.add_result_topics()
        types = self.writer.types
        self._status = types['diagnostic_msgs/msg/DiagnosticStatus']
        self._key_value = types['diagnostic_msgs/msg/KeyValue']

    def write(self, r: BatchResult) -> None:
        """Append the window's messages (encoded ``RESULTS_BLOCK`` samples at a time)."""
        n = len(r.stamp_ns)
        for lo in range(0, n, RESULTS_BLOCK):
            self._write_block(r, slice(lo, min(n, lo + RESULTS_BLOCK)))

    def _write_block(self, r: BatchResult, rows: slice) -> None:
        from ..cdr import float64_cdr_many, pose_array_cdr_many, stiffness_cdr_many
        from ..core.spatial import quaternion_from_rotation

        stamps = r.stamp_ns[rows]
        point, frame = r.point_grasp[rows], r.frame_grasp[rows]
        shown = (r.in_contact[rows] & np.isfinite(point).all(axis=-1)
                 & np.isfinite(frame).all(axis=(-2, -1)))
        n, F = shown.shape
        quat = np.zeros((n, F, 4))
        quat[..., 3] = 1.0
        if shown.any():
            # Shepperd, w >= 0: the node's ros.conversions.quaternion_from_matrix, vectorised
            quat[shown] = quaternion_from_rotation(frame[shown])
        # Each message's poses first, in fingers order (contact_slots).
        poses = np.zeros((n, F, 7))
        i, j = np.nonzero(shown)
        slot = np.cumsum(shown, axis=1) - 1
        poses[i, slot[i, j], :3] = point[i, j]
        poses[i, slot[i, j], 3:] = quat[i, j]
        index = r.index[rows]
        extra = {}
        for k in np.flatnonzero(r.alerts_changed[rows]).tolist():
            s = rows.start + k
            message = alert_message(r.alerts[s])
            extra[k] = [('/grasp_monitor/alert', self._status(
                level=int(r.level[s]), name='grasp_monitor: grasp', message=message,
                hardware_id='none', values=[
                    self._key_value(key='alerts', value=message),
                    self._key_value(key='index', value=repr(float(index[k])))]))]
        self.writer.write_rows(stamps, [
            ('/grasp_monitor/stability_index', float64_cdr_many(index), None),
            ('/grasp_monitor/stiffness', stiffness_cdr_many(r.stiffness[rows]), None),
            ('/grasp_monitor/contact_points',
             *pose_array_cdr_many(stamps, self.grasp_frame, poses, shown.sum(axis=1)))],
            extra)

    def close(self) -> None:
        """Write the summary and footer."""
        self.writer.close()


class IndexPlot:
    """index.png: index and per-finger normal-force envelopes, fed per window, drawn at the end."""

    def __init__(self, config: GraspConfig, *, span_ns: int | None = None) -> None:
        from .plot import Envelope

        self.config = config
        self.index = Envelope(span_ns=span_ns)
        self.force = Envelope(span_ns=span_ns)
        self.events: list[dict[str, Any]] = []
        self.first_ns: int | None = None
        self.last_ns: int | None = None

    def add(self, r: BatchResult, events: Iterable[dict[str, Any]] = ()) -> None:
        """Add a window's samples and alert events."""
        self.events.extend(events)
        if not len(r.stamp_ns):
            return
        self.index.add(r.stamp_ns, r.index)
        self.force.add(r.stamp_ns, r.normal_force)
        lo, hi = int(r.stamp_ns.min()), int(r.stamp_ns.max())
        self.first_ns = lo if self.first_ns is None else min(self.first_ns, lo)
        self.last_ns = hi if self.last_ns is None else max(self.last_ns, hi)

    def draw(self, path: str | Path) -> None:
        """Write the PNG (:func:`bag.plot.plot_index`), whatever ``path``'s suffix."""
        from .plot import EnvelopeArrays, intervals_from_events, plot_index

        cfg = self.config
        first = self.first_ns or 0
        last = self.last_ns if self.last_ns is not None else first
        if self.index.count:
            idx, force = self.index.result(), self.force.result()
        else:
            idx = force = EnvelopeArrays(np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 1)))
        unit = 'N/m' if cfg.index == 'scaled' else 'SI'
        with open(path, 'wb') as fh:   # a file object: PNG also for a name ending in .partial
            plot_index(fh, idx, force, intervals_from_events(self.events, last),
                       fingers=cfg.fingers, threshold=cfg.stability_threshold,
                       min_contact_force=cfg.min_contact_force,
                       index_label=f'index ({cfg.index}, {unit})', first_ns=first,
                       last_ns=last)


class Progress:
    """
    The run's progress bar (tqdm on stderr, only when stderr is a terminal and ``enabled``).

    Parameters
    ----------
    total : int, optional
        Units of the whole run (e.g. bytes of the bag's chunks); settable later.
    enabled : bool
        False (``--quiet``): no output at all.
    unit : str
        Unit shown with the rate (``'B'``: bytes, scaled to kB/MB).

    """

    def __init__(self, total: int | None = None, enabled: bool = True, *, unit: str = 'B',
                 desc: str = 'analyze', stream: Any = None) -> None:
        stream = sys.stderr if stream is None else stream
        isatty = getattr(stream, 'isatty', None)
        self.enabled = bool(enabled and isatty is not None and isatty())
        self._bar = None
        self.done = 0
        self.total = total
        if self.enabled:
            from tqdm import tqdm
            self._bar = tqdm(total=total, unit=unit, unit_scale=unit == 'B', desc=desc,
                             file=stream, dynamic_ncols=True, smoothing=0.05, leave=True)

    def set_total(self, total: int) -> None:
        """Set the units of the whole run."""
        self.total = total
        if self._bar is not None:
            self._bar.total = total
            self._bar.refresh()

    def advance(self, n: int | float) -> None:
        """Count ``n`` more units done."""
        self.done += n
        if self._bar is not None and n:
            self._bar.update(n)

    def reader(self, share: float = 1.0) -> Callable[[int, int], None]:
        """
        Return a ``progress(done, total)`` callback (the bag reader's) that advances this bar.

        The reader's ``done / total`` maps onto ``share`` of this bar's total (the whole total
        when it has none).
        """
        last = [0.0]

        def callback(done: int, total: int) -> None:
            if total <= 0:
                return
            scale = share * (self.total or total) / total
            now = done * scale
            self.advance(now - last[0])
            last[0] = now
        return callback

    def finish(self) -> None:
        """Advance to the total and close the bar."""
        if self.total is not None and self.done < self.total:
            self.advance(self.total - self.done)
        self.close()

    def close(self) -> None:
        """Close the bar (leaves the last state on the terminal)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _samples_name(fmt: str) -> str:
    if fmt not in FORMATS:
        raise ValueError(f'unknown format {fmt!r} (expected one of {", ".join(FORMATS)})')
    return f'samples.{fmt}'


class AnalysisOutputs:
    """
    The output files of one analysis, appended window by window (see the module docstring).

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created).
    config : GraspConfig
        The analysis' parameters (fingers, grasp frame, index, thresholds).
    format : {'csv', 'parquet'}
        Samples table: ``samples.csv`` or ``samples.parquet``.
    span_ns : int, optional
        Expected time span of the samples (fixes the plot's bin width; else it adapts).
    plot : bool
        Write index.png.

    """

    def __init__(self, out_dir: str | Path, config: GraspConfig, *,
                 format: str = 'csv',  # noqa: A002 - analyze's keyword
                 span_ns: int | None = None, plot: bool = True) -> None:
        from .errors import BagError

        self.dir = Path(out_dir)
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
            clear_outputs(self.dir)   # the run starts: nothing of an earlier one stays beside it
        except OSError as err:
            raise BagError(self.dir, f'cannot write: {err.strerror or err}') from err
        self.config = config
        self.format = format
        self.columns = sample_columns(config)
        self.names = [_samples_name(format), 'results.mcap'] + (['index.png'] if plot else [])
        self._marks: list[tuple[int, int | None]] = []   # (samples, last stamp) per window
        self._waited = 0.0
        self._plot_seconds = 0.0
        writer = SamplesCsv if format == 'csv' else SamplesParquet
        try:
            self._samples = writer(self._partial(self.names[0]), self.columns)
        except OSError as err:
            raise BagError(self.dir, f'cannot write: {err.strerror or err}') from err
        self._results = ResultsMcap(self._partial('results.mcap'), config.grasp_frame)
        self._plot = IndexPlot(config, span_ns=span_ns) if plot else None
        # samples.csv and results.mcap are written on threads of their own (bag/lanes.py)
        self._lanes = {'write_samples': WriterLane('samples'),
                       'write_results': WriterLane('results')}
        self._finished = False

    @property
    def samples(self) -> int:
        """Return the number of samples written to every file so far."""
        return self._written()[0]

    @property
    def last_ns(self) -> int | None:
        """Return the stamp of the last sample written to every file (None before the first)."""
        return self._written()[1]

    def _written(self) -> tuple[int, int | None]:
        done = self.windows_written
        return self._marks[done - 1] if done else (0, None)

    @property
    def timings(self) -> dict[str, float]:
        """
        Return the writing times [s].

        Each file's own (``write_samples`` and ``write_results`` on their threads, overlapping
        the evaluation; ``write_plot``), ``write_wait``, the time the caller waited for the
        writers, and ``write`` = ``write_wait + write_plot``, the run's time spent on writing
        besides what overlapped the evaluation.
        """
        return {key: lane.seconds for key, lane in self._lanes.items()} | {
            'write_plot': self._plot_seconds, 'write_wait': self._waited,
            'write': self._waited + self._plot_seconds}

    def _partial(self, name: str) -> Path:
        return self.dir / f'{name}.partial'

    def write_window(self, result: BatchResult, events: Sequence[dict[str, Any]] | None = None
                     ) -> None:
        """
        Append one window's samples to every output.

        Parameters
        ----------
        result : BatchResult
            The window's samples (in order, after the previous window's).
        events : list of dict, optional
            The window's alert events (:func:`bag.analyze.alert_events` style, for index.png);
            default ``result.events`` when the result carries them, else none.

        """
        if events is None:
            events = getattr(result, 'events', None) or ()
        t0 = time.perf_counter()
        self._lanes['write_samples'].submit(self._samples.write, result)
        self._lanes['write_results'].submit(self._results.write, result)
        t1 = time.perf_counter()
        if self._plot is not None:
            self._plot.add(result, events)
        self._waited += t1 - t0
        self._plot_seconds += time.perf_counter() - t1
        n = len(result.stamp_ns)
        before, last = self._marks[-1] if self._marks else (0, None)
        self._marks.append((before + n, int(result.stamp_ns[-1]) if n else last))

    @property
    def windows_written(self) -> int:
        """Return how many of the windows handed over are written to every file."""
        return min(min(lane.completed for lane in self._lanes.values()), len(self._marks))

    def finish(self, tolerant: bool = False) -> None:
        """
        Write what was handed over, close the samples table and results.mcap, draw index.png.

        The files keep their ``.partial`` names (:meth:`close` renames them). Runs once: later
        calls (from :meth:`close`, :meth:`abort`, :meth:`discard`) do nothing.

        ``tolerant``: errors are swallowed (the end of a run that failed). Otherwise the first
        error is raised after every file was completed that could be: a file whose writer
        failed stays as it is, and is still closed.
        """
        if self._finished:
            return
        self._finished = True
        errors: list[Exception] = []

        def attempt(step: Callable[[], Any]) -> None:
            try:
                step()
            except Exception as err:  # noqa: B902 - see tolerant
                errors.append(err)

        closed = set()

        def closer(key: str, close: Callable[[], None]) -> Callable[[], None]:
            def step() -> None:
                close()
                closed.add(key)
            return step

        files = {'write_samples': self._samples.close, 'write_results': self._results.close}
        t0 = time.perf_counter()
        try:
            for key, close in files.items():   # on their lanes: closed while the plot is drawn
                attempt(lambda key=key, close=close: self._lanes[key].submit(closer(key, close)))
            if self._plot is not None:
                t1 = time.perf_counter()
                attempt(lambda: self._plot.draw(self._partial('index.png')))
                self._plot_seconds += time.perf_counter() - t1
                t0 += time.perf_counter() - t1
            for lane in self._lanes.values():
                attempt(lane.drain)
        finally:
            for lane in self._lanes.values():
                lane.close()
            for key, close in files.items():
                if key not in closed:   # its writer failed: close what it holds
                    attempt(close)
            self._waited += time.perf_counter() - t0
        if errors and not tolerant:
            raise errors[0]

    def close(self, summary: dict[str, Any]) -> dict[str, Any]:
        """
        Complete every file, rename it into place, then write summary.json; return it.

        ``summary`` (:func:`bag.analyze.summary_dict`) gains ``complete: true``,
        ``interrupted: false``, ``analysed_until_ns`` (last sample's stamp), ``partial_files: []``
        and the writers' timings under ``timings_s`` (:attr:`timings`).
        """
        self.finish()
        for name in self.names:
            os.replace(self._partial(name), self.dir / name)
        return self._summary(summary, complete=True, partial=[], interrupted=False)

    def abort(self, summary: dict[str, Any], error: str | None = None, *,
              interrupted: bool = True) -> dict[str, Any]:
        """
        End a run that did not complete: keep its files as ``.partial``, write summary.json.

        The ``.partial`` files are valid files holding the windows written so far (a file that
        cannot be completed stays as it is); a file this run had already renamed into place
        (an interruption inside :meth:`close`) goes back to its ``.partial`` name, so no file
        under a final name is left beside the summary. ``summary`` gains ``complete: false``,
        ``interrupted`` (Ctrl-C or SIGTERM: true; an error: false), ``analysed_until_ns``,
        ``partial_files`` and, when given and not already there, ``error``. Returns it.
        """
        self.finish(tolerant=True)
        for name in self.names:
            final, partial = self.dir / name, self._partial(name)
            if final.exists() and not partial.exists():
                os.replace(final, partial)   # completed by this run, but the run was not
        if error is not None and error not in (summary.get('error') or ''):
            summary = dict(summary, error='; '.join(filter(None, [summary.get('error'), error])))
        return self._summary(summary, complete=False, interrupted=interrupted,
                             partial=[self._partial(n).name for n in self.names
                                      if self._partial(n).exists()])

    def discard(self, summary: dict[str, Any]) -> dict[str, Any]:
        """
        End a run that broke before its first sample: remove its (empty) files.

        As a bag that cannot be opened: nothing is left but summary.json, which gains
        ``complete: false``, ``interrupted: false`` and ``partial_files: []``. Returns it.
        """
        self._plot = None   # nothing to draw
        self.finish(tolerant=True)
        for name in self.names:
            self._partial(name).unlink(missing_ok=True)
        return self._summary(summary, complete=False, interrupted=False, partial=[])

    def _summary(self, summary: dict[str, Any], *, complete: bool, interrupted: bool,
                 partial: list[str]) -> dict[str, Any]:
        summary = dict(summary)
        timings = summary.get('timings_s')
        if isinstance(timings, dict):
            summary['timings_s'] = dict(timings) | self.timings
        summary['complete'] = complete
        summary['interrupted'] = interrupted
        summary['analysed_until_ns'] = self.last_ns
        summary['partial_files'] = partial
        write_summary(self.dir, summary)
        return summary
