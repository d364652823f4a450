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
Read WrenchStamped topics of any rosbag2 bag into arrays fast, whole or window by window.

A bag is a rosbag2 directory (``metadata.yaml`` + ``.mcap`` or ``.db3`` files) or a bare
``.mcap``/``.db3`` storage file, opened by :class:`.source.BagSource` (re-exported here).
Metadata and the general path go through rosbags' ``AnyReader``; MCAP storage is also read
directly (:mod:`.mcapfile`, :mod:`grasp_stiffness_ros.cdr`), which makes :func:`read_wrenches`
fast and lets a truncated or corrupt MCAP give up what precedes the break. A read that finds
nothing where the bag promised something is an error (:class:`.errors.BagEmptyError`), never
an empty success.

Examples
--------
>>> records = read_wrenches('bags/pinch', ['/f1/wrench', '/f2/wrench'])   # doctest: +SKIP
>>> f1 = records['/f1/wrench']; f1.wrench.shape                            # doctest: +SKIP
(20000, 6)

"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterator, Sequence

from .errors import BagEmptyError, BagError, BagTruncatedError
from .mcapread import iter_fast_windows, MAX_NS, read_fast, wrench_fields
from .records import TopicWrenches, WrenchCollector, WrenchRecords
from .source import BagSource, normalize_msgtype
from ..cdr import WRENCH_STAMPED

__all__ = ['BagSource', 'DEFAULT_WINDOW_MESSAGES', 'Progress', 'TopicWrenches', 'WrenchRecords',
           'WrenchWindows', 'iter_wrench_windows', 'normalize_msgtype', 'read_wrenches']

#: Messages per window of :func:`iter_wrench_windows` (about 2 s of a 3-finger 1 kHz grasp...
#: times 3: 20 000 messages, a few MB of arrays per window).
DEFAULT_WINDOW_MESSAGES = 20_000

#: ``progress(done, total)``: called while reading, in bytes of chunk data for the MCAP fast path
#: and in messages for the rosbags path.
Progress = Callable[[int, int], None]


# -- read_wrenches ----------------------------------------------------------------------------
def read_wrenches(path: str | Path, topics: Sequence[str], *, start_ns: int | None = None,
                  end_ns: int | None = None, start_s: float | None = None,
                  end_s: float | None = None, progress: Progress | None = None,
                  engine: str = 'auto') -> WrenchRecords:
    """
    Read WrenchStamped topics of a bag into arrays, with their interleaved arrival order.

    Parameters
    ----------
    path : str or Path
        A bag directory or a bare ``.mcap``/``.db3`` file.
    topics : sequence of str
        The topics to read; each must exist with type ``geometry_msgs/msg/WrenchStamped``.
    start_ns, end_ns : int, optional
        Keep messages whose log time is in ``[start_ns, end_ns]`` (absolute nanoseconds).
    start_s, end_s : float, optional
        The same in seconds from the bag's first message (``analyze --start/--end``); not
        together with ``start_ns``/``end_ns``.
    progress : callable, optional
        ``progress(done, total)``, see :data:`Progress`.
    engine : {'auto', 'fast', 'rosbags'}
        ``'auto'`` reads MCAP storage directly (chunks + vectorised CDR, rosbags for any message
        it cannot decode) and everything else through rosbags; ``'fast'`` insists on the direct
        path, ``'rosbags'`` deserializes every message with rosbags (the reference).

    Returns
    -------
    WrenchRecords
        Per-topic arrays in log-time order plus the global order, see :class:`WrenchRecords`.

    Raises
    ------
    BagTopicError
        A topic is missing or has another type (the message lists the bag's topics).
    BagTruncatedError
        The bag breaks part-way; ``.partial`` holds the WrenchRecords read before the break and
        ``.where`` where it broke.
    BagEmptyError
        A topic yields no message (its channel is absent from the storage files although
        ``metadata.yaml`` lists it, or it has none in the range read), or ``metadata.yaml``
        lists no storage file; ``.partial`` holds what was read.
    BagError
        The bag cannot be opened at all.
    ValueError
        For an unknown engine, no topics, or both forms of a time bound.

    """
    names = _check_arguments(topics, start_ns, end_ns, start_s, end_s, engine)
    kind = 'rosbags' if engine == 'rosbags' else 'fast'
    try:
        bag = BagSource(path)
    except BagTruncatedError as err:   # e.g. metadata.yaml lists no storage file
        raise _with_partial(err, Path(path), names, kind)
    with bag:
        try:
            lo, hi, use_fast = _plan(bag, names, start_ns, end_ns, start_s, end_s, engine)
        except BagTruncatedError as err:   # damage before any channel of a topic
            raise _with_partial(err, bag.path, names, kind)
        if not use_fast and bag.damaged is not None:
            err = bag.damaged
            raise BagTruncatedError(err.path, err.problem, where=err.where, offset=err.offset,
                                    partial=WrenchCollector(bag.path, names, 'rosbags').finish())
        collector = WrenchCollector(bag.path, names, 'fast' if use_fast else 'rosbags')
        if use_fast:
            read_fast(bag.mcap_files(), bag.typestore, collector, lo, hi, progress)
        else:
            _read_rosbags(bag, collector, lo, hi, progress)
        records = collector.finish()
        _check_read(bag, _counts(records), use_fast, records)
        return records


def _with_partial(err: BagTruncatedError, path: Path, names: Sequence[str], engine: str
                  ) -> BagTruncatedError:
    """Give a break found before reading its ``partial``: no messages."""
    if err.partial is None:
        err.partial = WrenchCollector(path, names, engine).finish()
    return err


def _counts(records: WrenchRecords) -> dict[str, int]:
    return {t: len(records[t]) for t in records.topic_names}


def _check_read(bag: BagSource, counts: dict[str, int], fast: bool,
                partial: WrenchRecords) -> None:
    """
    Refuse a read that found nothing where the bag promised something.

    Raises
    ------
    BagEmptyError
        If a requested topic has no channel in any storage file although the bag lists it
        (its ``metadata.yaml`` does; known after a fast read, which registers every channel),
        or if a requested topic has no message (analyze could then compute no sample).

    """
    names = list(counts)
    if fast and bag.path.is_dir():
        held = {ch.topic for mcap in bag.mcap_files() for ch in mcap.channels.values()}
        missing = [t for t in names if t not in held]
        if missing:
            raise BagEmptyError(bag.path / 'metadata.yaml',
                                f'lists {", ".join(missing)}, but no storage file '
                                f'({", ".join(f.name for f in bag.files)}) has a channel of '
                                f'{"it" if len(missing) == 1 else "them"}',
                                topic=missing[0], partial=partial)
    empty = [t for t in names if not counts[t]]
    if empty:
        others = [f'{t} {counts[t]}' for t in names if counts[t]]
        raise BagEmptyError(bag.path, f'no messages on {", ".join(empty)} in the time range '
                                      'read' + (f' (messages on the other topics asked: '
                                                f'{", ".join(others)})' if others else ''),
                            topic=empty[0], partial=partial)


def _check_arguments(topics: Sequence[str], start_ns: int | None, end_ns: int | None,
                     start_s: float | None, end_s: float | None, engine: str
                     ) -> tuple[str, ...]:
    if engine not in ('auto', 'fast', 'rosbags'):
        raise ValueError(f"engine must be 'auto', 'fast' or 'rosbags', not {engine!r}")
    names = tuple(dict.fromkeys(topics))
    if not names:
        raise ValueError('no topics given')
    if (start_ns is not None and start_s is not None) or (
            end_ns is not None and end_s is not None):
        raise ValueError('give each time bound either in ns or in s from the start, not both')
    return names


def _plan(bag: BagSource, names: Sequence[str], start_ns: int | None, end_ns: int | None,
          start_s: float | None, end_s: float | None, engine: str) -> tuple[int, int, bool]:
    """Check the topics; return the log-time bounds ``(lo, hi)`` and whether to read fast."""
    bag.check_topics(names, WRENCH_STAMPED)
    origin = bag.start_ns or 0
    if start_s is not None:
        start_ns = origin + int(round(start_s * 1e9))
    if end_s is not None:
        end_ns = origin + int(round(end_s * 1e9))
    lo = 0 if start_ns is None else max(int(start_ns), 0)
    hi = MAX_NS if end_ns is None else int(end_ns)
    if lo > hi or (bag.start_ns is not None and bag.end_ns is not None
                   and (lo > bag.end_ns or hi < bag.start_ns)):
        span = ('it is empty' if bag.start_ns is None or bag.end_ns is None else
                f'it spans {(bag.end_ns - origin) / 1e9:.3f} s')
        raise BagError(bag.path, f'the time range asked ({(lo - origin) / 1e9:.3f} .. '
                                 f'{(hi - origin) / 1e9:.3f} s from the start) holds no part of '
                                 f'the bag: {span}')
    use_fast = engine == 'fast' or (engine == 'auto' and bag.fast_capable)
    if use_fast and not bag.fast_capable:
        raise BagError(bag.path, 'the fast path reads only MCAP storage without rosbag2 '
                                 'file/message compression')
    return lo, hi, use_fast


# -- iter_wrench_windows ----------------------------------------------------------------------
class WrenchWindows:
    """
    The WrenchStamped topics of a bag as consecutive windows (:func:`iter_wrench_windows`).

    Iterate it once for :class:`WrenchRecords` of about ``window_messages`` messages
    each, in the bag's recorded order; concatenated they are what :func:`read_wrenches` reads.

    The bag is opened and its topics checked on construction (so a missing topic raises
    before anything is read); it is closed when the iteration ends (or by :meth:`close`).
    A break of the bag ends the iteration after the messages before it (the same ones
    :func:`read_wrenches` keeps in ``partial``); the error is then in :attr:`error`.

    Attributes
    ----------
    error : BagTruncatedError or None
        Set when the iteration ended at a break.
    engine : str
        ``'fast'`` or ``'rosbags'``.

    """

    def __init__(self, path: str | Path, topics: Sequence[str], *,
                 window_messages: int = DEFAULT_WINDOW_MESSAGES, start_ns: int | None = None,
                 end_ns: int | None = None, start_s: float | None = None,
                 end_s: float | None = None, progress: Progress | None = None,
                 engine: str = 'auto') -> None:
        self.names = _check_arguments(topics, start_ns, end_ns, start_s, end_s, engine)
        if window_messages < 1:
            raise ValueError('window_messages must be >= 1')
        self.window_messages = int(window_messages)
        self.error: BagTruncatedError | None = None
        self._progress = progress
        self._started = False
        self.engine = 'rosbags' if engine == 'rosbags' else 'fast'
        # A break found before reading (a broken bag, not a usage problem) is the iteration's
        # error: it then reads nothing, and its caller writes what it writes for a break.
        self._pending: BagTruncatedError | None = None
        self._bag: BagSource | None = None
        try:
            self._bag = BagSource(path)
            self._lo, self._hi, use_fast = _plan(self._bag, self.names, start_ns, end_ns,
                                                 start_s, end_s, engine)
        except BagTruncatedError as err:
            self._pending = _with_partial(err, Path(path), self.names, self.engine)
            self.close()
            return
        except BaseException:
            self.close()
            raise
        self.engine = 'fast' if use_fast else 'rosbags'

    def close(self) -> None:
        """Close the bag (the end of the iteration does it)."""
        if self._bag is not None:
            self._bag.close()
            self._bag = None

    def __enter__(self) -> WrenchWindows:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self) -> Iterator[WrenchRecords]:
        if self._started or (self._bag is None and self._pending is None):
            raise RuntimeError('WrenchWindows can be iterated once')
        self._started = True
        if self._pending is not None:
            self.error = self._pending
            return
        bag = self._bag
        seen = dict.fromkeys(self.names, 0)
        try:
            out = WrenchCollector(bag.path, self.names, self.engine)
            try:
                for window in self._windows(bag, out):
                    for topic in self.names:
                        seen[topic] += len(window[topic])
                    yield window
                rest = out.finish()
                for topic in self.names:
                    seen[topic] += len(rest[topic])
                _check_read(bag, seen, self.engine == 'fast', rest)
            except BagTruncatedError as err:
                self.error = err
                rest = err.partial
            if rest is not None and len(rest):
                yield rest
        finally:
            self.close()

    def _windows(self, bag: BagSource, out: WrenchCollector) -> Iterator[WrenchRecords]:
        if self.engine == 'fast':
            yield from iter_fast_windows(bag.mcap_files(), bag.typestore, out, self._lo,
                                         self._hi, self.window_messages, self._progress)
        elif bag.damaged is not None:
            err = bag.damaged
            raise BagTruncatedError(err.path, err.problem, where=err.where, offset=err.offset,
                                    partial=out.finish())
        else:
            yield from self._rosbags_windows(bag, out)

    def _rosbags_windows(self, bag: BagSource, out: WrenchCollector
                         ) -> Iterator[WrenchRecords]:
        """Read through rosbags window by window (its messages come in order: cut by count)."""
        for _ in _rosbags_batches(bag, out, self._lo, self._hi, self.window_messages,
                                  self._progress, windowed=True):
            yield out.take_before(MAX_NS)


def iter_wrench_windows(path: str | Path, topics: Sequence[str], *,
                        window_messages: int = DEFAULT_WINDOW_MESSAGES,
                        start_ns: int | None = None, end_ns: int | None = None,
                        start_s: float | None = None, end_s: float | None = None,
                        progress: Progress | None = None, engine: str = 'auto'
                        ) -> WrenchWindows:
    """
    Read WrenchStamped topics of a bag window by window (memory bounded by the window).

    Arguments as :func:`read_wrenches`, plus ``window_messages``: about how many messages (all
    topics together) each window holds (the fast path cuts between chunks, so a window may be
    up to a chunk larger). Returns a :class:`WrenchWindows`: iterate it for the windows, then
    look at its ``error``.

    Raises
    ------
    BagTopicError, BagError, ValueError
        As :func:`read_wrenches`, on construction.

    """
    return WrenchWindows(path, topics, window_messages=window_messages, start_ns=start_ns,
                         end_ns=end_ns, start_s=start_s, end_s=end_s, progress=progress,
                         engine=engine)


def _read_rosbags(bag: BagSource, out: WrenchCollector, lo: int, hi: int,
                  progress: Progress | None) -> None:
    """Read the whole bag through rosbags into ``out``."""
    for _ in _rosbags_batches(bag, out, lo, hi, 65536, progress, windowed=False):
        pass


def _rosbags_batches(bag: BagSource, out: WrenchCollector, lo: int, hi: int, batch: int,
                     progress: Progress | None, *, windowed: bool) -> Iterator[None]:
    """
    Deserialize the topics' messages through rosbags into ``out``; yield after each ``batch``.

    A break (a damaged bag, a message that does not decode) is a :class:`BagTruncatedError`
    whose ``partial`` holds every message before it. Its ``where`` counts the message in the
    whole bag (``windowed``: ``out`` holds only the current window) or in its topic.
    """
    total = sum(bag.message_count(t) for t in out.topics)
    done = 0
    topic_index = {t: i for i, t in enumerate(out.topics)}
    rows: list[tuple[int, int, int, str, tuple[float, ...]]] = []
    stream = bag.iter_raw(out.topics, lo, hi)
    while True:
        try:
            item = next(stream, None)
        except BagTruncatedError as err:
            out.add_rows(rows)
            raise BagTruncatedError(err.path, err.problem, where=err.where,
                                    partial=out.finish()) from err
        if item is None:
            break
        topic, log_ns, raw = item
        try:
            msg = bag.typestore.deserialize_cdr(raw, WRENCH_STAMPED)
        except Exception as err:  # noqa: BLE001 - SerdeError and friends
            out.add_rows(rows)
            where = (f'message {done} of the bag ({topic})' if windowed
                     else f'message {out.count(topic)} of {topic}')
            raise BagTruncatedError(bag.path, f'cannot decode ({err})', topic=topic,
                                    where=where, partial=out.finish()) from err
        rows.append((topic_index[topic], log_ns) + wrench_fields(msg))
        done += 1
        if len(rows) >= batch:
            out.add_rows(rows)
            rows = []
            if progress is not None:
                progress(done, total)
            yield
    out.add_rows(rows)
    if progress is not None:
        progress(done, total)
