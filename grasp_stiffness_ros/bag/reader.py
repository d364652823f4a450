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

from collections import deque
from concurrent.futures import ThreadPoolExecutor
from contextlib import closing, suppress
from functools import partial
import heapq
import os
from pathlib import Path, PurePath
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np
import yaml

from .errors import BagError, BagTopicError, BagTruncatedError
from .mcapfile import ChunkError, ChunkMessages, McapFile
from .records import TopicWrenches, WrenchCollector, WrenchRecords
from ..cdr import decode_wrench_stamped, WRENCH_STAMPED

__all__ = ['BagSource', 'Progress', 'TopicWrenches', 'WrenchRecords', 'normalize_msgtype',
           'read_wrenches']

#: ``progress(done, total)``: called while reading, in bytes of chunk data for the MCAP fast path
#: and in messages for the rosbags path.
Progress = Callable[[int, int], None]

_MAX_NS = 2**63 - 1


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
            try:
                info = yaml.safe_load(meta_path.read_text())['rosbag2_bagfile_information']
                storage = str(info['storage_identifier'])
                files = [path / PurePath(x).name for x in info['relative_file_paths']]
                mode = str(info.get('compression_mode') or '').lower()
            except (OSError, yaml.YAMLError, KeyError, TypeError) as err:
                raise BagError(meta_path, f'unreadable rosbag2 metadata ({err})') from err
            if storage not in ('mcap', 'sqlite3'):
                raise BagError(meta_path, f'storage {storage!r} is not supported')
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
            where, problem = _break_of(mcap, error)
            if where is not None:
                self.damaged = BagTruncatedError(mcap.path, problem, where=where)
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
        """True when the storage can be read directly (MCAP without rosbag2 file compression)."""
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
        """
        for topic in topics:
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
        hi = _MAX_NS if end_ns is None else int(end_ns)
        if self.fast_capable:
            yield from self._iter_mcap(wanted, lo, hi)
        else:
            yield from self._iter_rosbags(wanted, lo, hi)

    def _iter_rosbags(self, wanted: set[str], lo: int, hi: int
                      ) -> Iterator[tuple[str, int, bytes]]:
        reader = self._reader
        conns = [c for c in reader.connections if c.topic in wanted]
        count = 0
        try:
            for conn, stamp, raw in reader.messages(connections=conns, start=lo,
                                                    stop=min(hi, _MAX_NS - 1) + 1):
                yield conn.topic, int(stamp), bytes(raw)
                count += 1
        except (GeneratorExit, KeyboardInterrupt):
            raise
        except Exception as err:  # noqa: BLE001 - storage errors of any kind
            raise BagTruncatedError(self.path, f'read failed ({err})',
                                    where=f'after message {count}') from err

    def _iter_mcap(self, wanted: set[str], lo: int, hi: int
                   ) -> Iterator[tuple[str, int, bytes]]:
        sources = []
        failures: list[BagTruncatedError] = []
        for index, mcap in enumerate(self.mcap_files()):
            sources.append(_loose_source(mcap, index, wanted, lo, hi))
            for chunk in mcap.chunks:
                if chunk.end_time < lo or chunk.start_time > hi:
                    continue
                sources.append(_chunk_source(mcap, index, chunk, wanted, lo, hi, failures))
            if mcap.broken is not None:
                break
        for item in heapq.merge(*sources):
            if item[3] >= 0:
                yield item[4], item[0], item[5]
            if failures:
                raise failures[0]
        if failures:
            raise failures[0]
        for mcap in self.mcap_files():
            if mcap.broken is not None:
                pos, problem = mcap.broken
                raise BagTruncatedError(mcap.path, problem, where=f'record at byte offset {pos}')


def _break_of(mcap: McapFile, error: ChunkError | None) -> tuple[str | None, str]:
    if error is not None:
        return f'chunk at byte offset {error.offset}', error.problem
    if mcap.broken is not None:
        return f'record at byte offset {mcap.broken[0]}', mcap.broken[1]
    return None, ''


def _channel_topics(mcap: McapFile, wanted: Iterable[str]) -> dict[int, str]:
    names = set(wanted)
    return {cid: ch.topic for cid, ch in mcap.channels.items() if ch.topic in names}


def _sorted_items(mcap: McapFile, index: int, base: int, part: ChunkMessages,
                  wanted: set[str], lo: int, hi: int) -> list[tuple[Any, ...]]:
    topics = _channel_topics(mcap, wanted)
    buf = part.buffer
    items = []
    for cid, stamp, roff, poff, plen in zip(part.channel.tolist(), part.log_time.tolist(),
                                            part.record_offset.tolist(),
                                            part.payload_offset.tolist(),
                                            part.payload_length.tolist()):
        topic = topics.get(cid)
        if topic is not None and lo <= stamp <= hi:
            items.append((stamp, index, base, roff, topic, bytes(buf[poff:poff + plen])))
    items.sort(key=lambda x: (x[0], x[3]))
    return items


def _loose_source(mcap: McapFile, index: int, wanted: set[str], lo: int, hi: int
                  ) -> Iterator[tuple[Any, ...]]:
    yield from _sorted_items(mcap, index, 0, mcap.read_loose(), wanted, lo, hi)


def _chunk_source(mcap: McapFile, index: int, chunk: Any, wanted: set[str], lo: int, hi: int,
                  failures: list[BagTruncatedError]) -> Iterator[tuple[Any, ...]]:
    # A sentinel first, so that heapq.merge decompresses a chunk only when its time comes.
    yield (chunk.start_time, index, chunk.offset, -1, None, None)
    try:
        part = mcap.read_chunk(chunk)
    except ChunkError as err:
        failures.append(BagTruncatedError(mcap.path, err.problem,
                                          where=f'chunk at byte offset {err.offset}'))
        return
    yield from _sorted_items(mcap, index, chunk.offset, part, wanted, lo, hi)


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
    if engine not in ('auto', 'fast', 'rosbags'):
        raise ValueError(f"engine must be 'auto', 'fast' or 'rosbags', not {engine!r}")
    names = tuple(dict.fromkeys(topics))
    if not names:
        raise ValueError('no topics given')
    if (start_ns is not None and start_s is not None) or (
            end_ns is not None and end_s is not None):
        raise ValueError('give each time bound either in ns or in s from the start, not both')
    with BagSource(path) as bag:
        bag.check_topics(names, WRENCH_STAMPED)
        origin = bag.start_ns or 0
        if start_s is not None:
            start_ns = origin + int(round(start_s * 1e9))
        if end_s is not None:
            end_ns = origin + int(round(end_s * 1e9))
        lo = 0 if start_ns is None else max(int(start_ns), 0)
        hi = _MAX_NS if end_ns is None else int(end_ns)
        use_fast = engine == 'fast' or (engine == 'auto' and bag.fast_capable)
        if use_fast and not bag.fast_capable:
            raise BagError(bag.path, 'the fast path reads only MCAP storage without rosbag2 '
                                     'file/message compression')
        if not use_fast and bag.damaged is not None:
            err = bag.damaged
            raise BagTruncatedError(err.path, err.problem, where=err.where,
                                    partial=WrenchCollector(bag.path, names, 'rosbags').finish())
        collector = WrenchCollector(bag.path, names, 'fast' if use_fast else 'rosbags')
        if use_fast:
            _read_fast(bag, collector, lo, hi, progress)
        else:
            _read_rosbags(bag, collector, lo, hi, progress)
        return collector.finish()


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
        rows.append((topic_index[topic], log_ns) + _fields(msg))
        done += 1
        if len(rows) >= 65536:
            out.add_rows(rows)
            rows = []
            if progress is not None:
                progress(done, total)
    out.add_rows(rows)
    if progress is not None:
        progress(done, total)


def _fields(msg: Any) -> tuple[int, str, tuple[float, ...]]:
    stamp = msg.header.stamp
    force, torque = msg.wrench.force, msg.wrench.torque
    return (stamp.sec * 1_000_000_000 + stamp.nanosec, msg.header.frame_id,
            (force.x, force.y, force.z, torque.x, torque.y, torque.z))


def _read_fast(bag: BagSource, out: WrenchCollector, lo: int, hi: int,
               progress: Progress | None) -> None:
    """
    Read the MCAP files chunk by chunk.

    On a break the messages read so far are kept. Inside the breaking chunk, messages before
    the bad one are kept only when the chunk carries a CRC that matched: without one, bytes
    that still decode may be damaged too, so nothing of that chunk is kept.
    """
    mcaps = bag.mcap_files()
    jobs = []
    for mcap in mcaps:
        wanted = {cid for cid, ch in mcap.channels.items() if ch.topic in out.topic_index}
        for chunk in mcap.chunks:
            if chunk.end_time < lo or chunk.start_time > hi:
                continue
            held = mcap.chunk_channels(chunk)
            if held is not None and wanted and not (held & wanted):
                continue
            jobs.append((mcap, chunk))
    total = sum(chunk.data_length for _, chunk in jobs)
    done = 0
    for mcap in mcaps:
        failure = _decode_part(bag, out, mcap, mcap.read_loose(), lo, hi)
        if failure is not None:
            topic, index, err = failure
            raise BagTruncatedError(mcap.path, f'cannot decode ({err})', topic=topic,
                                    where=f'message {index} of {topic} (outside chunks)',
                                    partial=out.finish()) from err
    with closing(_decompressed(jobs)) as chunks:
        for mcap, chunk, raw in chunks:
            _read_chunk(bag, out, mcap, chunk, raw, lo, hi)
            done += chunk.data_length
            if progress is not None:
                progress(done, total)
    for mcap in mcaps:
        if mcap.broken is not None:
            pos, problem = mcap.broken
            raise BagTruncatedError(mcap.path, problem, partial=out.finish(),
                                    where=f'record at byte offset {pos}')


def _decompressed(jobs: Sequence[tuple[McapFile, Any]], ahead: int = 2
                  ) -> Iterator[tuple[McapFile, Any, Callable[[], bytes]]]:
    """
    Yield ``(mcap, chunk, raw)`` for each job in order; ``raw()`` returns the chunk's records
    or raises its :class:`ChunkError`.

    Up to ``ahead`` chunks are decompressed on a second thread while this one decodes (zstd
    and crc32 release the GIL); on a single core, each when asked for.
    """
    if (os.cpu_count() or 1) < 2:
        for mcap, chunk in jobs:
            yield mcap, chunk, partial(mcap.decompress, chunk)
        return
    pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix='mcap_decompress')
    try:
        pending: deque = deque()
        for mcap, chunk in jobs:
            pending.append((mcap, chunk, pool.submit(mcap.decompress, chunk).result))
            if len(pending) > ahead:
                yield pending.popleft()
        while pending:
            yield pending.popleft()
    finally:
        # Nothing may still read the file when the caller closes it.
        pool.shutdown(wait=True, cancel_futures=True)


def _read_chunk(bag: BagSource, out: WrenchCollector, mcap: McapFile, chunk: Any,
                raw: Callable[[], bytes], lo: int, hi: int) -> None:
    """Decode one chunk into ``out``; on a break, raise BagTruncatedError (what is kept: above)."""
    mark = out.mark()
    verified = chunk.crc != 0
    try:
        part = mcap.locate(chunk, raw())
    except ChunkError as err:
        problem = err.problem
        if err.partial is not None and verified:
            if _decode_part(bag, out, mcap, err.partial, lo, hi) is not None:
                out.rollback(mark)
        elif err.partial is not None:
            problem += '; the chunk has no CRC, so none of its messages are kept'
        raise BagTruncatedError(mcap.path, problem, partial=out.finish(),
                                where=f'chunk at byte offset {err.offset}') from err
    failure = _decode_part(bag, out, mcap, part, lo, hi)
    if failure is not None:
        topic, index, err = failure
        problem = f'cannot decode ({err})'
        if not verified:
            out.rollback(mark)
            problem += '; the chunk has no CRC, so none of its messages are kept'
        raise BagTruncatedError(
            mcap.path, problem, topic=topic, partial=out.finish(),
            where=f'message {index} of {topic} (chunk at byte offset {chunk.offset})'
        ) from err


def _decode_part(bag: BagSource, out: WrenchCollector, mcap: McapFile, part: ChunkMessages,
                 lo: int, hi: int) -> tuple[str, int, Exception] | None:
    """
    Decode the wanted messages of one chunk and hand them to the collector.

    Returns None, or ``(topic, index in topic, error)`` for a message that neither decoder can
    read; the messages before it have been added.
    """
    if not part.channel.size:
        return None
    lookup = {cid: out.topic_index[ch.topic] for cid, ch in mcap.channels.items()
              if ch.topic in out.topic_index}
    if not lookup:
        return None
    ids = np.fromiter(lookup.keys(), dtype=np.int64, count=len(lookup))
    vals = np.fromiter(lookup.values(), dtype=np.int64, count=len(lookup))
    mask = np.isin(part.channel, ids)
    if lo > 0 or hi < _MAX_NS:
        mask &= (part.log_time >= lo) & (part.log_time <= hi)
    if not mask.any():
        return None
    sel = part.select(mask)
    order = np.argsort(ids)
    topic_idx = vals[order][np.searchsorted(ids[order], sel.channel)]
    batch = decode_wrench_stamped(sel.buffer, sel.payload_offset, sel.payload_length)
    frame_ids = list(batch.frame_ids)
    frame_index = batch.frame_index
    bad = np.flatnonzero(~batch.ok)
    stop = None
    failure: Exception | None = None
    if bad.size:
        frame_index = frame_index.copy()
        for i in bad.tolist():
            off, size = int(sel.payload_offset[i]), int(sel.payload_length[i])
            try:
                msg = bag.typestore.deserialize_cdr(bytes(sel.buffer[off:off + size]),
                                                    WRENCH_STAMPED)
            except Exception as err:  # noqa: BLE001 - SerdeError and friends
                stop, failure = i, err
                break
            stamp, frame, wrench = _fields(msg)
            batch.stamp_ns[i] = stamp
            batch.wrench[i] = wrench
            if frame not in frame_ids:
                frame_ids.append(frame)
            frame_index[i] = frame_ids.index(frame)
            out.fallback_decoded += 1
    keep = slice(None) if stop is None else slice(0, stop)
    out.add_arrays(topic_idx[keep], sel.log_time[keep], batch.stamp_ns[keep],
                   batch.wrench[keep], frame_index[keep], frame_ids)
    if failure is None:
        return None
    topic = out.topics[int(topic_idx[stop])]
    return topic, out.count(topic), failure
