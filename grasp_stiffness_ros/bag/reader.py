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
Open any rosbag2 bag, iterate its raw messages, read WrenchStamped topics into arrays fast.

A bag is a rosbag2 directory (``metadata.yaml`` + ``.mcap`` or ``.db3`` files) or a bare
``.mcap``/``.db3`` storage file. Metadata and the general path go through rosbags'
``AnyReader``; MCAP storage is also read directly (:mod:`.mcapfile`,
:mod:`grasp_stiffness_ros.cdr`), which makes :func:`read_wrenches` fast and lets a truncated or
corrupt MCAP give up what precedes the break.

Examples
--------
>>> records = read_wrenches('bags/pinch', ['/f1/wrench', '/f2/wrench'])   # doctest: +SKIP
>>> f1 = records['/f1/wrench']; f1.wrench.shape                            # doctest: +SKIP
(20000, 6)

"""
from __future__ import annotations

from contextlib import suppress
from pathlib import Path, PurePath
from typing import Any, Callable, Iterable, Iterator, Sequence

import yaml

from .decompress import bound_rosbags_decompressors
from .errors import BagEmptyError, BagError, BagTopicError, BagTruncatedError
from .mcapfile import ChunkError, McapFile
from .mcapread import break_of, iter_fast_windows, iter_mcap, MAX_NS, read_fast, wrench_fields
from .records import TopicWrenches, WrenchCollector, WrenchRecords
from ..cdr import WRENCH_STAMPED

__all__ = ['BagSource', 'DEFAULT_WINDOW_MESSAGES', 'Progress', 'TopicWrenches', 'WrenchRecords',
           'WrenchWindows', 'iter_wrench_windows', 'normalize_msgtype', 'read_wrenches']

#: Messages per window of :func:`iter_wrench_windows` (about 2 s of a 3-finger 1 kHz grasp...
#: times 3: 20 000 messages, a few MB of arrays per window).
DEFAULT_WINDOW_MESSAGES = 20_000

#: The largest ``metadata.yaml`` read [bytes] (a real one is a few kB per storage file).
MAX_METADATA_BYTES = 16 * 1024 * 1024

#: ``progress(done, total)``: called while reading, in bytes of chunk data for the MCAP fast path
#: and in messages for the rosbags path.
Progress = Callable[[int, int], None]


def normalize_msgtype(msgtype: str) -> str:
    """
    Spell a message type ``pkg/msg/Type`` (rosbag2 also accepts ``pkg/Type``).

    Examples
    --------
    >>> normalize_msgtype('geometry_msgs/WrenchStamped')
    'geometry_msgs/msg/WrenchStamped'

    """
    parts = msgtype.split('/')
    if len(parts) == 2:
        return f'{parts[0]}/msg/{parts[1]}'
    return msgtype


def _read_metadata(meta_path: Path) -> tuple[str, list[str], str]:
    """
    Return ``(storage, storage file names, compression mode)`` of a rosbag2 ``metadata.yaml``.

    Raises
    ------
    BagError
        Naming the file and, where the text is at fault, the byte offset or line.

    """
    try:
        size = meta_path.stat().st_size
        if size > MAX_METADATA_BYTES:
            raise BagError(meta_path, f'{size} bytes, more than the {MAX_METADATA_BYTES} a '
                                      'rosbag2 metadata file may have')
        data = meta_path.read_bytes()
    except OSError as err:
        raise BagError(meta_path, f'cannot read: {err.strerror or err}') from err
    try:
        text = data.decode('utf-8')
    except UnicodeDecodeError as err:
        raise BagError(meta_path, f'not UTF-8 text ({err.reason})', offset=err.start,
                       where=f'byte offset {err.start}') from err
    try:
        doc = yaml.safe_load(text)
    except (yaml.YAMLError, RecursionError) as err:
        raise BagError(meta_path, f'not valid YAML ({err})'.replace('\n', ' ')) from err
    info = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise BagError(meta_path, 'unreadable rosbag2 metadata (no '
                                  'rosbag2_bagfile_information mapping)')
    storage = info.get('storage_identifier')
    paths = info.get('relative_file_paths')
    mode = info.get('compression_mode') or ''
    if not isinstance(storage, str):
        raise BagError(meta_path, 'unreadable rosbag2 metadata (storage_identifier is '
                                  f'{storage!r}, not a name)')
    if not isinstance(paths, list) or not all(isinstance(x, str) and PurePath(x).name
                                              for x in paths):
        raise BagError(meta_path, 'unreadable rosbag2 metadata (relative_file_paths is '
                                  f'{paths!r}, not a list of file names)')
    if not isinstance(mode, str):
        raise BagError(meta_path, f'unreadable rosbag2 metadata (compression_mode is {mode!r})')
    return storage, [PurePath(x).name for x in paths], mode.lower()


def _jazzy_typestore() -> Any:
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


class BagSource:
    """
    A rosbag2 bag, opened for reading on construction (a context manager; ``close()`` it).

    Parameters
    ----------
    path : str or Path
        A bag directory, or a bare ``.mcap`` / ``.db3`` file.

    Attributes
    ----------
    path : Path
        As given.
    storage : str
        ``'mcap'`` or ``'sqlite3'``.
    files : list of Path
        The storage files, in bag order.
    damaged : BagTruncatedError or None
        Set when rosbags could not open an MCAP bag (e.g. a truncated file) and the bag is read
        through the MCAP scanner up to the break instead.

    Raises
    ------
    BagError
        If the path does not exist or is no readable bag.

    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(self.path, 'no such bag (file or directory)')
        self.storage, self.files, self.compression_mode, self._open_path = self._resolve()
        self.damaged: BagTruncatedError | None = None
        self._reader: Any = None
        self._mcaps: list[McapFile] | None = None
        self._topics: dict[str, str] = {}
        self._counts: dict[str, int] = {}
        self._start: int | None = None
        self._end: int | None = None
        self.typestore: Any = None
        self._open()

    # -- opening ----------------------------------------------------------------------------
    def _resolve(self) -> tuple[str, list[Path], str, Path]:
        path = self.path
        if path.is_dir():
            meta_path = path / 'metadata.yaml'
            if not meta_path.exists():
                found = sorted(path.glob('*.mcap')) or sorted(path.glob('*.db3'))
                if len(found) != 1:
                    raise BagError(path, 'no metadata.yaml and not exactly one storage file')
                return self._resolve_file(found[0])
            storage, names, mode = _read_metadata(meta_path)
            if storage not in ('mcap', 'sqlite3'):
                raise BagError(meta_path, f'storage {storage!r} is not supported')
            if not names:
                raise BagEmptyError(meta_path, 'relative_file_paths lists no storage file: '
                                               'the bag holds no data')
            files = [path / name for name in names]
            return storage, files, '' if mode == 'none' else mode, path
        return self._resolve_file(path)

    @staticmethod
    def _resolve_file(path: Path) -> tuple[str, list[Path], str, Path]:
        if path.suffix == '.mcap':
            return 'mcap', [path], '', path
        if path.suffix == '.db3':
            return 'sqlite3', [path], '', path
        raise BagError(path, f'unrecognised storage file {path.suffix!r} (expected .mcap or .db3)')

    def _open(self) -> None:
        from rosbags.highlevel import AnyReader
        bound_rosbags_decompressors()   # rosbags may decompress chunks while opening
        default = _jazzy_typestore()
        try:
            reader = AnyReader([self._open_path], default_typestore=default)
            reader.open()
        except Exception as err:  # noqa: BLE001 - rosbags raises many kinds here
            if not self.fast_capable:
                raise BagError(self.path, f'cannot open ({err})') from err
            self.typestore = default
            self._open_damaged(err)
            return
        self._reader = reader
        self.typestore = reader.typestore
        counts: dict[str, int] = {}
        for name, info in reader.topics.items():
            self._topics[name] = normalize_msgtype(info.msgtype or '')
            counts[name] = int(info.msgcount)
        self._counts = counts
        if reader.message_count:
            self._start = int(reader.start_time)
            self._end = int(reader.end_time) - 1

    def _open_damaged(self, err: Exception) -> None:
        """Take the metadata from the MCAP scanner (rosbags refused the file), note the break."""
        counts: dict[int, int]
        for index, mcap in enumerate(self.mcap_files()):
            counts, start, end, error = mcap.inventory()
            for cid, channel in mcap.channels.items():
                self._topics.setdefault(channel.topic, normalize_msgtype(channel.msgtype))
                self._counts[channel.topic] = self._counts.get(channel.topic, 0) + counts.get(
                    cid, 0)
            if start is not None:
                self._start = start if self._start is None else min(self._start, start)
                self._end = end if self._end is None else max(self._end or 0, end or 0)
            where, problem, offset = break_of(mcap, error)
            if where is not None:
                self.damaged = BagTruncatedError(mcap.path, problem, where=where, offset=offset)
                break
        if self.damaged is None:
            self.damaged = BagTruncatedError(self.path, f'rosbags cannot open it ({err})')

    def close(self) -> None:
        """Close the bag (``with`` does it); closing twice is harmless."""
        if self._reader is not None:
            with suppress(Exception):
                self._reader.close()
            self._reader = None
        for mcap in self._mcaps or []:
            mcap.close()
        self._mcaps = None

    def __enter__(self) -> BagSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- metadata ---------------------------------------------------------------------------
    @property
    def fast_capable(self) -> bool:
        """Tell whether the storage can be read directly (MCAP, no rosbag2 file compression)."""
        return self.storage == 'mcap' and self.compression_mode in ('', 'none')

    @property
    def topics(self) -> dict[str, str]:
        """Topic name -> message type (``pkg/msg/Type``)."""
        return dict(self._topics)

    @property
    def start_ns(self) -> int | None:
        """Log time of the first message (ns), None for an empty bag."""
        return self._start

    @property
    def end_ns(self) -> int | None:
        """Log time of the last message (ns, inclusive), None for an empty bag."""
        return self._end

    def message_count(self, topic: str) -> int:
        """Return the number of messages on ``topic`` (BagTopicError if there is none)."""
        self.check_topics([topic])
        return self._counts.get(topic, 0)

    def check_topics(self, topics: Iterable[str], msgtype: str | None = None) -> None:
        """
        Check that every topic is in the bag (and has ``msgtype`` when given).

        Raises
        ------
        BagTopicError
            Naming the first missing or mistyped topic and listing the bag's topics.
        BagTruncatedError
            If the bag is :attr:`damaged` and a topic is not among the channels found before
            its break (the damage is reported where it is, not as a missing topic).

        """
        for topic in topics:
            if topic not in self._topics and self.damaged is not None:
                err = self.damaged
                raise BagTruncatedError(err.path, f'{err.problem}; no channel of {topic} comes '
                                                  'before the break', topic=topic,
                                        where=err.where, offset=err.offset)
            if topic not in self._topics:
                raise BagTopicError(self.path, 'no such topic in the bag', topic=topic,
                                    available=self._topics)
            if msgtype is not None and self._topics[topic] != msgtype:
                raise BagTopicError(self.path, f'has type {self._topics[topic]}, expected '
                                               f'{msgtype}', topic=topic, available=self._topics)

    def mcap_files(self) -> list[McapFile]:
        """Return the MCAP storage files, scanned (opened on first use)."""
        if self.storage != 'mcap':
            raise BagError(self.path, 'not an MCAP bag')
        if self._mcaps is None:
            opened: list[McapFile] = []
            try:
                for path in self.files:
                    opened.append(McapFile(path))
            except BaseException:
                for mcap in opened:
                    mcap.close()
                raise
            self._mcaps = opened
        return self._mcaps

    # -- messages ---------------------------------------------------------------------------
    def deserialize(self, raw: bytes | memoryview, msgtype: str) -> Any:
        """
        Deserialize CDR bytes into a rosbags message object.

        Raises
        ------
        BagError
            If the bytes do not decode as ``msgtype``.

        """
        try:
            return self.typestore.deserialize_cdr(raw, normalize_msgtype(msgtype))
        except Exception as err:  # noqa: BLE001 - SerdeError, KeyError for unknown types
            raise BagError(self.path, f'cannot deserialize as {msgtype} ({err})') from err

    def iter_raw(self, topics: Sequence[str] | None = None, start_ns: int | None = None,
                 end_ns: int | None = None) -> Iterator[tuple[str, int, bytes]]:
        """
        Yield ``(topic, log_time_ns, raw CDR bytes)`` in log-time order (ties in file order).

        Parameters
        ----------
        topics : sequence of str, optional
            Only these topics (all must exist); default every topic.
        start_ns, end_ns : int, optional
            Keep log times in ``[start_ns, end_ns]``.

        Raises
        ------
        BagTopicError
            If a requested topic is not in the bag.
        BagTruncatedError
            After the last readable message, when the bag breaks part-way.

        """
        wanted = set(self._topics if topics is None else topics)
        self.check_topics(wanted)
        lo = 0 if start_ns is None else int(start_ns)
        hi = MAX_NS if end_ns is None else int(end_ns)
        if self.fast_capable:
            yield from iter_mcap(self.mcap_files(), wanted, lo, hi)
        else:
            yield from self._iter_rosbags(wanted, lo, hi)

    def _iter_rosbags(self, wanted: set[str], lo: int, hi: int
                      ) -> Iterator[tuple[str, int, bytes]]:
        reader = self._reader
        conns = [c for c in reader.connections if c.topic in wanted]
        count = 0
        try:
            for conn, stamp, raw in reader.messages(connections=conns, start=lo,
                                                    stop=min(hi, MAX_NS - 1) + 1):
                yield conn.topic, int(stamp), bytes(raw)
                count += 1
        except (GeneratorExit, KeyboardInterrupt):
            raise
        except Exception as err:  # noqa: BLE001 - storage errors of any kind
            path, where, offset = self._locate_break()
            raise BagTruncatedError(path, f'read failed ({err})', offset=offset,
                                    where=where or f'after message {count}') from err

    def _locate_break(self) -> tuple[Path, str | None, int | None]:
        """Find where an MCAP bag rosbags failed on breaks: ``(file, where, offset)``."""
        if self.storage != 'mcap':
            return self.path, None, None
        try:
            for mcap in self.mcap_files():
                for chunk in mcap.chunks:
                    try:
                        mcap.read_chunk(chunk)
                    except ChunkError as err:
                        where, _, offset = break_of(mcap, err)
                        return mcap.path, where, offset
                where, _, offset = break_of(mcap, None)
                if where is not None:
                    return mcap.path, where, offset
        except BagError:
            pass
        return self.path, None, None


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
        or if no requested topic has a message.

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
    if not any(counts.values()):
        raise BagEmptyError(bag.path, f'no messages on {", ".join(names)} (in the time range '
                                      'read)', partial=partial)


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
        total = sum(bag.message_count(t) for t in out.topics)
        done = 0
        topic_index = {t: i for i, t in enumerate(out.topics)}
        rows: list[tuple[int, int, int, str, tuple[float, ...]]] = []
        stream = bag.iter_raw(out.topics, self._lo, self._hi)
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
                where = f'message {done} of the bag ({topic})'
                raise BagTruncatedError(bag.path, f'cannot decode ({err})', topic=topic,
                                        where=where, partial=out.finish()) from err
            rows.append((topic_index[topic], log_ns) + wrench_fields(msg))
            done += 1
            if len(rows) >= self.window_messages:
                out.add_rows(rows)
                rows = []
                if self._progress is not None:
                    self._progress(done, total)
                yield out.take_before(MAX_NS)
        out.add_rows(rows)
        if self._progress is not None:
            self._progress(done, total)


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
            where = f'message {out.count(topic)} of {topic}'
            raise BagTruncatedError(bag.path, f'cannot decode ({err})', topic=topic,
                                    where=where, partial=out.finish()) from err
        rows.append((topic_index[topic], log_ns) + wrench_fields(msg))
        done += 1
        if len(rows) >= 65536:
            out.add_rows(rows)
            rows = []
            if progress is not None:
                progress(done, total)
    out.add_rows(rows)
    if progress is not None:
        progress(done, total)
