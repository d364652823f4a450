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
``grasp-stiffness analyze-many BAG [BAG ...] --out DIR``: ``analyze`` on a set of bags.

Each BAG is a bag (a rosbag2 directory with ``metadata.yaml``, or a bare ``.mcap``/``.db3``
file) or a directory whose immediate subdirectories are bags (subdirectories that are not bags
are skipped). Every bag goes through the function the ``analyze`` command uses, with
``--params FILE`` or, without it, the first ``*.yaml`` (sorted, ``metadata.yaml`` excluded) of the
bag's own directory (a ``.mcap`` file: its parent directory). One bag's failure never stops the
others: it becomes a ``failed`` row.

Outputs: ``DIR/<name>/`` holds the files ``analyze`` writes for that bag (``<name>`` is the bag
directory's name or the ``.mcap``'s stem; a clash gets ``-2``, ``-3``, ... in input order), and
``DIR/fleet.csv`` one row per bag, in input order, with the columns :data:`FLEET_COLUMNS`:
``status`` is ``ok``, ``partial`` (the bag broke part-way: what came before is analysed) or
``failed`` (not a bag, bad params, ...), ``error`` the message (empty when ok), the other values
those of the bag's ``summary.json``. Exit status: 0 every row ok, 1 some row partial or failed,
2 bad arguments, 130 / 143 when stopped by Ctrl-C / SIGTERM.

Stopped part-way (Ctrl-C or SIGTERM): the bags being analysed are stopped as ``analyze`` stops
(their outputs stay ``.partial``, their summary.json says ``interrupted``), the others are not
started, and ``fleet.csv`` is not written: ``fleet.csv.partial`` holds a row per bag, the
finished ones as they are and the others with status ``interrupted``. A ``fleet.csv`` of an
earlier run in DIR is removed when a run starts.

Where the bags run:

* ``--jobs N`` (default: the number of CPUs): N local worker processes
  (:class:`concurrent.futures.ProcessPoolExecutor`, ``spawn`` context, since the core runs a
  background eigenvalue thread that must not be forked). ``--jobs 1`` runs the bags one after
  the other in this process.
* ``--scheduler tcp://HOST:8786``: every bag is a task of a running Dask distributed scheduler,
  for a lab's cluster. Start it once, e.g.::

      # on the scheduler machine (port 8786; dashboard on :8787)
      dask scheduler
      # on every compute machine, same Python environment with grasp_stiffness_ros installed;
      # one single-threaded worker process per core suits analyze (it is numpy-bound)
      dask worker tcp://SCHEDULER_HOST:8786 --nworkers auto --nthreads 1
      # then, from any machine that sees the same files
      grasp-stiffness analyze-many /lab/bags --out /lab/results \
          --scheduler tcp://SCHEDULER_HOST:8786

  The workers read the bags and write the outputs themselves, so the bags, the params files and
  ``--out`` must be on a filesystem shared by every worker and the submitting machine, under the
  same paths (they are sent as absolute paths). ``fleet.csv`` is written by the submitting
  machine once every task has finished.
"""
from __future__ import annotations

import argparse
import csv
import inspect
import json
import math
import multiprocessing
import os
from pathlib import Path
import signal
import sys
import time
from typing import Any, Callable, Iterable, Sequence

from .interrupt import interrupt_exit_status, interrupt_reason, sigterm_as_interrupt

#: Columns of ``fleet.csv``, in order.
FLEET_COLUMNS = ('bag', 'name', 'status', 'error', 'samples', 'duration_s', 'index_min',
                 'index_median', 'index_max', 'alerts_raised', 'rejected')
FORMATS = ('csv', 'parquet')
#: Keyword of :func:`bag.analyze.analyze` that selects the samples table format, once it has
#: one; until then only ``csv`` (what analyze writes) is accepted.
ANALYZE_FORMAT_KEYWORD = 'format'
BAG_SUFFIXES = ('.mcap', '.db3')


class FleetArgumentError(ValueError):
    """A bad ``analyze-many`` argument (exit status 2)."""


def _analyze_function() -> Callable[..., Any]:
    from .analyze import analyze
    return analyze


def format_kwargs(fmt: str) -> dict[str, str]:
    """
    Return the keyword arguments that make :func:`bag.analyze.analyze` write format ``fmt``.

    Raises
    ------
    FleetArgumentError
        Unknown format, or a format other than ``csv`` while analyze has no format parameter.

    """
    if fmt not in FORMATS:
        raise FleetArgumentError(f'unknown format {fmt!r} (expected one of {", ".join(FORMATS)})')
    if ANALYZE_FORMAT_KEYWORD in inspect.signature(_analyze_function()).parameters:
        return {ANALYZE_FORMAT_KEYWORD: fmt}
    if fmt != 'csv':
        raise FleetArgumentError(f'--format {fmt} is not yet supported by analyze '
                                 '(it writes samples.csv only)')
    return {}


def is_bag(path: Path) -> bool:
    """Return whether ``path`` is a bag: a directory with metadata.yaml or a .mcap/.db3 file."""
    if path.is_dir():
        return (path / 'metadata.yaml').is_file()
    return path.suffix.lower() in BAG_SUFFIXES


def expand_inputs(inputs: Iterable[str | Path]) -> list[Path]:
    """
    Return the bags of the command line, in order.

    A bag (or anything that is not a directory: it fails later as "not a bag") stays as given;
    a directory that is not a bag is replaced by its immediate subdirectories that are bags,
    sorted by name (kept as is when it has none, so that it fails as "not a bag").
    """
    bags: list[Path] = []
    for item in inputs:
        path = Path(item)
        if path.is_dir() and not is_bag(path):
            children = sorted(p for p in path.iterdir() if p.is_dir() and is_bag(p))
            bags.extend(children or [path])
        else:
            bags.append(path)
    return bags


def bag_name(bag: Path) -> str:
    """Return the output name of a bag: its directory's name, or the file's stem."""
    return bag.stem if bag.is_file() or bag.suffix.lower() in BAG_SUFFIXES else bag.name


def unique_names(bags: Sequence[Path]) -> list[str]:
    """Return one output name per bag; a name already taken gets ``-2``, ``-3``, ..."""
    taken: set[str] = set()
    names = []
    for bag in bags:
        base = bag_name(bag) or 'bag'
        name, k = base, 1
        while name in taken:
            k += 1
            name = f'{base}-{k}'
        taken.add(name)
        names.append(name)
    return names


def default_params(bag: Path) -> Path | None:
    """Return the first ``*.yaml`` (sorted) beside a bag, metadata.yaml excluded, or None."""
    folder = bag if bag.is_dir() else bag.parent
    found = sorted(p for p in folder.glob('*.yaml') if p.name != 'metadata.yaml' and p.is_file())
    return found[0] if found else None


def _failed(bag: Path, name: str, error: str) -> dict[str, Any]:
    row: dict[str, Any] = {c: None for c in FLEET_COLUMNS}
    row.update(bag=str(bag), name=name, status='failed', error=error)
    return row


def row_from_summary(bag: str | Path, name: str, status: str,
                     summary: dict[str, Any]) -> dict[str, Any]:
    """
    Return the fleet.csv row of one bag from its summary.json content.

    ``alerts_raised`` counts the events whose ``event`` is ``'raised'`` (the others are
    ``'cleared'``); ``rejected`` is the total over the reasons of ``summary['rejected']``.
    """
    index = summary.get('index') or {}
    return {
        'bag': str(bag), 'name': name, 'status': status,
        'error': '' if status == 'ok' else (summary.get('error') or ''),
        'samples': summary['samples'], 'duration_s': summary['duration_s'],
        'index_min': index.get('min'), 'index_median': index.get('median'),
        'index_max': index.get('max'),
        'alerts_raised': sum(1 for ev in summary['alerts'] if ev.get('event') == 'raised'),
        'rejected': int(sum(summary['rejected'].values())),
    }


def analyze_one(bag: str | Path, params: str | Path | None, out_dir: str | Path,
                fmt: str = 'csv') -> dict[str, Any]:
    """
    Analyse one bag into ``out_dir`` and return its fleet.csv row; never raise.

    Parameters
    ----------
    bag : str or Path
        The bag (directory or .mcap/.db3 file).
    params : str, Path or None
        The params file; None: :func:`default_params` of the bag.
    out_dir : str or Path
        Where :func:`bag.analyze.analyze` writes its files; its name is the row's ``name``.
    fmt : {'csv', 'parquet'}
        Samples table format, passed through to analyze.

    Returns
    -------
    dict
        ``{column: value}`` for :data:`FLEET_COLUMNS`; status ``ok``, ``partial`` (analyze
        status 1) or ``failed`` (any exception, or any other status), with the message.

    """
    bag, out = Path(bag), Path(out_dir)
    name = out.name
    try:
        if not bag.exists():
            return _failed(bag, name, f'{bag}: no such file or directory')
        if not is_bag(bag):
            return _failed(bag, name, f'{bag}: not a bag (no metadata.yaml, not a .mcap/.db3 '
                                      'file, no bag subdirectories)')
        if params is None:
            params = default_params(bag)
            if params is None:
                return _failed(bag, name, f'{bag}: no --params given and no params *.yaml '
                                          'beside the bag')
        kwargs = format_kwargs(fmt)
        stale = out / 'summary.json'
        if stale.exists():
            stale.unlink()
        analyze = _analyze_function()
        with sigterm_as_interrupt():   # SIGTERM stops the bag as Ctrl-C does (main thread only)
            _analysis, status = analyze(bag, params, out, quiet=True, keep_result=False,
                                        **kwargs)
        if status not in (0, 1):
            return _failed(bag, name, f'analyze exited with status {status}')
        summary = json.loads(stale.read_text(encoding='utf-8'))
        return row_from_summary(bag, name, 'ok' if status == 0 else 'partial', summary)
    except BaseException as err:  # noqa: B036 - one bad bag must never stop the others
        if isinstance(err, KeyboardInterrupt):
            raise
        return _failed(bag, name, _message(err, params))


def _message(err: BaseException, params: Any) -> str:
    """Return the error text of a failed row, as ``analyze`` prints it."""
    from ..core.errors import GraspConfigError
    from .errors import BagError
    if isinstance(err, GraspConfigError):
        return f'{params}: {err}'
    if isinstance(err, (BagError, OSError, FleetArgumentError)):
        return str(err)
    return f'{type(err).__name__}: {err}'


def _cell(value: Any) -> str:
    if value is None:
        return ''
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ''
    return str(value)


def write_fleet_csv(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    """Write fleet.csv (floats in shortest round-trip form, None as an empty cell)."""
    tmp = path.with_name(path.name + '.tmp')
    with open(tmp, 'w', encoding='utf-8', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(FLEET_COLUMNS)
        for row in rows:
            writer.writerow([_cell(row[c]) for c in FLEET_COLUMNS])
    os.replace(tmp, path)


class _Reporter:
    """One progress line per finished bag on stderr (a tqdm bar on a terminal, if installed)."""

    def __init__(self, total: int, quiet: bool) -> None:
        self.total, self.quiet, self.done = total, quiet, 0
        self.t0 = time.perf_counter()
        self.bar = None
        if not quiet and sys.stderr.isatty():
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self.bar = tqdm(total=total, unit='bag', file=sys.stderr, desc='analyze-many')

    def __call__(self, row: dict[str, Any]) -> None:
        self.done += 1
        if self.quiet:
            return
        line = f"{row['name']}: {row['status']}"
        if row['error']:
            line += f" ({row['error']})"
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
            self.bar.update(1)
        else:
            elapsed = time.perf_counter() - self.t0
            print(f'analyze-many [{self.done}/{self.total}] {line} [{elapsed:.1f} s]',
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _between_bags(signum: int, frame: Any) -> None:
    """
    SIGTERM to a worker waiting for its next bag: nothing to stop, so nothing happens.

    A waiting worker holds the task queue's lock: had it died of the signal (the default), the
    worker whose bag the same signal stopped would wait for that lock forever after returning
    its row, and the pool's shutdown with it (seen as a hung ``analyze-many`` after Ctrl-C).
    While a bag runs, :func:`analyze_one` turns SIGTERM into an interruption instead.
    """


def _worker_init() -> None:
    """Start a worker process: Ctrl-C goes to the parent, which stops the workers by SIGTERM."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _between_bags)


def _run_local(tasks: list[tuple], jobs: int, report: Callable,
               rows: list[dict[str, Any] | None]) -> None:
    """Run the tasks here (``jobs == 1``) or in worker processes; fill ``rows`` as they end."""
    if jobs == 1:
        for i, task in enumerate(tasks):
            rows[i] = analyze_one(*task)
            report(rows[i])
        return
    from concurrent.futures import as_completed, ProcessPoolExecutor
    context = multiprocessing.get_context('spawn')
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context,
                             initializer=_worker_init) as pool:
        futures = {pool.submit(analyze_one, *task): i for i, task in enumerate(tasks)}
        try:
            for future in as_completed(futures):
                i = futures[future]
                try:
                    rows[i] = future.result()
                except KeyboardInterrupt:   # SIGTERM to that worker: the bag is interrupted
                    rows[i] = _interrupted_row(Path(tasks[i][0]), Path(tasks[i][2]))
                except Exception as err:  # the worker process died (e.g. killed out of memory)
                    rows[i] = _failed(Path(tasks[i][0]), Path(tasks[i][2]).name,
                                      f'worker process failed: {type(err).__name__}: {err}')
                report(rows[i])
        except KeyboardInterrupt:
            # Stop: nothing new starts, the running bags end as analyze ends on SIGTERM.
            for future in futures:
                future.cancel()
            for process in list(getattr(pool, '_processes', {}).values()):
                process.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            for future, i in futures.items():
                if future.done() and not future.cancelled() and future.exception() is None:
                    rows[i] = future.result()
            raise


def _run_dask(tasks: list[tuple], address: str, report: Callable,
              rows: list[dict[str, Any] | None]) -> None:
    from dask.distributed import as_completed, Client
    with Client(address) as client:
        futures = [client.submit(analyze_one, *task, pure=False) for task in tasks]
        where = {f.key: i for i, f in enumerate(futures)}
        try:
            for future in as_completed(futures):
                i = where[future.key]
                try:
                    rows[i] = future.result()
                except Exception as err:  # the worker died or the task was lost
                    rows[i] = _failed(Path(tasks[i][0]), Path(tasks[i][2]).name,
                                      f'dask task failed: {type(err).__name__}: {err}')
                report(rows[i])
        except KeyboardInterrupt:
            client.cancel(futures)
            raise


def _interrupted_row(bag: Path, out: Path) -> dict[str, Any]:
    """Return the fleet row of a bag a stopped run did not finish (status ``interrupted``)."""
    summary_path = out / 'summary.json'
    try:
        summary = json.loads(summary_path.read_text(encoding='utf-8'))
    except (OSError, ValueError):
        summary = None
    if summary is not None and summary.get('interrupted'):
        return row_from_summary(bag, out.name, 'interrupted', summary)
    row = _failed(bag, out.name, 'not analysed: the run was interrupted')
    row['status'] = 'interrupted'
    return row


def analyze_many(inputs: Sequence[str | Path], out: str | Path, *,
                 params: str | Path | None = None, jobs: int | None = None,
                 scheduler: str | None = None, fmt: str = 'csv',
                 quiet: bool = True) -> list[dict[str, Any]]:
    """
    Analyse every bag of ``inputs`` into ``out``, write ``out/fleet.csv``; return its rows.

    Raises
    ------
    FleetArgumentError
        No bags, ``jobs < 1``, an unsupported format, or ``out`` cannot be created.

    """
    if not inputs:
        raise FleetArgumentError('no bags given')
    jobs = (os.cpu_count() or 1) if jobs is None else jobs
    if jobs < 1:
        raise FleetArgumentError(f'--jobs must be >= 1, got {jobs}')
    format_kwargs(fmt)
    out = Path(out).absolute()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise FleetArgumentError(f'--out {out}: cannot create: {err}') from err
    given = expand_inputs(inputs)
    bags = [b.absolute() for b in given]
    names = unique_names(bags)
    par = None if params is None else str(Path(params).absolute())
    tasks = [(str(b), par, str(out / n), fmt) for b, n in zip(bags, names)]
    for stale in (out / 'fleet.csv', out / 'fleet.csv.partial'):   # of an earlier run
        if stale.is_file():
            stale.unlink()
    report = _Reporter(len(tasks), quiet)
    rows: list[dict[str, Any] | None] = [None] * len(tasks)
    try:
        if scheduler:
            _run_dask(tasks, scheduler, report, rows)
        else:
            _run_local(tasks, jobs, report, rows)
    except KeyboardInterrupt:   # Ctrl-C or SIGTERM: what is known goes to fleet.csv.partial
        done = [row if row is not None else _interrupted_row(Path(t[0]), Path(t[2]))
                for row, t in zip(rows, tasks)]
        for row, bag in zip(done, given):
            row['bag'] = str(bag)
        write_fleet_csv(out / 'fleet.csv.partial', done)
        raise
    finally:
        report.close()
    for row, bag in zip(rows, given):
        row['bag'] = str(bag)  # as the user named it (the tasks get absolute paths)
    write_fleet_csv(out / 'fleet.csv', rows)
    return rows  # type: ignore[return-value]


def add_analyze_many_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``grasp-stiffness analyze-many`` to ``parser``."""
    parser.add_argument('bags', nargs='*', metavar='BAG',
                        help='bag (rosbag2 directory or .mcap file) or a directory of bags')
    parser.add_argument('--out', required=True,
                        help='output directory: DIR/<name>/ per bag and DIR/fleet.csv')
    parser.add_argument('--params', default=None,
                        help='params YAML for every bag (default: the *.yaml beside each bag)')
    parser.add_argument('--jobs', type=int, default=None,
                        help='local worker processes (default: the number of CPUs)')
    parser.add_argument('--scheduler', default=None, metavar='ADDRESS',
                        help='run on a Dask distributed scheduler (tcp://host:8786) instead')
    parser.add_argument('--format', default='csv', dest='fmt',
                        help='samples table format passed to analyze: csv or parquet')
    parser.add_argument('--quiet', action='store_true', help='no progress lines')


def run_analyze_many(args: argparse.Namespace) -> int:
    """Run ``analyze-many`` from parsed arguments; return the exit status."""
    try:
        with sigterm_as_interrupt():
            rows = analyze_many(args.bags, args.out, params=args.params, jobs=args.jobs,
                                scheduler=args.scheduler, fmt=args.fmt, quiet=args.quiet)
    except FleetArgumentError as err:
        print(f'error: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:   # Ctrl-C or SIGTERM: 130 / 143
        print(f'{interrupt_reason(err)}: {Path(args.out) / "fleet.csv.partial"} lists the bags '
              'done so far', file=sys.stderr)
        return interrupt_exit_status(err)
    bad = [r for r in rows if r['status'] != 'ok']
    if not args.quiet:
        print(f'{len(rows) - len(bad)}/{len(rows)} bags ok; wrote {Path(args.out) / "fleet.csv"}')
    return 1 if bad else 0
