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
The direct MCAP path of the bag reader: raw iteration, and WrenchStamped chunks into arrays.

:func:`iter_mcap` merges the loose messages and chunks of scanned MCAP files (:mod:`.mcapfile`)
in log-time order for :meth:`BagSource.iter_raw <.source.BagSource.iter_raw>`. :func:`read_fast`
is the fast engine of :func:`~.reader.read_wrenches`: the chunks that hold wanted channels are
decompressed up to two ahead on a second thread while this one decodes them with the vectorised
CDR decoder (:func:`grasp_stiffness_ros.cdr.decode_wrench_stamped`), rosbags decoding any
message it refuses. :mod:`.source` opens bags and :mod:`.reader` holds the rosbags path; this
module imports neither.
"""
from __future__ import annotations

from collections import deque
from concurrent.futures import ThreadPoolExecutor
from contextlib import closing
from functools import partial
import heapq
import os
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np

from .errors import BagTruncatedError
from .mcapfile import ChunkError, ChunkMessages, McapFile
from .records import WrenchCollector, WrenchRecords
from ..cdr import decode_wrench_stamped, WRENCH_STAMPED

__all__ = ['MAX_NS', 'break_of', 'iter_fast_windows', 'iter_mcap', 'read_fast', 'wrench_fields']

#: The largest log time (ns): an open upper time bound.
MAX_NS = 2**63 - 1


def iter_mcap(mcaps: Sequence[McapFile], wanted: set[str], lo: int, hi: int
              ) -> Iterator[tuple[str, int, bytes]]:
    """
    Yield ``(topic, log_time_ns, raw CDR bytes)`` of MCAP files in log-time order.

    The engine of :meth:`.source.BagSource.iter_raw` for MCAP storage:
    loose messages and chunks are merged lazily, so a chunk is decompressed only when its time
    comes. Ties go in file order. Raises BagTruncatedError after the last readable message
    when a file breaks part-way.
    """
    sources = []
    failures: list[BagTruncatedError] = []
    for index, mcap in enumerate(mcaps):
        sources.append(_loose_source(mcap, index, wanted, lo, hi))
        for chunk in mcap.chunks:
            if _outside(chunk, lo, hi):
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
    for mcap in mcaps:
        if mcap.broken is not None:
            pos, problem = mcap.broken
            raise BagTruncatedError(mcap.path, problem, where=f'record at byte offset {pos}',
                                    offset=pos)


def _outside(chunk: Any, lo: int, hi: int) -> bool:
    """
    Tell whether a chunk's header places it outside the log-time range ``[lo, hi]``.

    Without a range nothing is skipped: the header's times are not covered by the CRC, and a
    damaged one must not drop a chunk silently (reading it checks them, :meth:`McapFile.locate`).
    """
    if lo <= 0 and hi >= MAX_NS:
        return False
    return chunk.end_time < lo or chunk.start_time > hi


def break_of(mcap: McapFile, error: ChunkError | None) -> tuple[str | None, str, int | None]:
    """
    Return ``(where, problem, byte offset)`` of a scanned file's break.

    ``(None, '', None)`` if it has none.
    """
    if error is not None:
        return f'chunk at byte offset {error.offset}', error.problem, error.offset
    if mcap.broken is not None:
        pos, problem = mcap.broken
        return f'record at byte offset {pos}', problem, pos
    return None, '', None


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
        failures.append(BagTruncatedError(mcap.path, err.problem, offset=err.offset,
                                          where=f'chunk at byte offset {err.offset}'))
        return
    yield from _sorted_items(mcap, index, chunk.offset, part, wanted, lo, hi)


def wrench_fields(msg: Any) -> tuple[int, str, tuple[float, ...]]:
    """Return ``(stamp_ns, frame_id, wrench 6-tuple)`` of a rosbags WrenchStamped object."""
    stamp = msg.header.stamp
    force, torque = msg.wrench.force, msg.wrench.torque
    return (stamp.sec * 1_000_000_000 + stamp.nanosec, msg.header.frame_id,
            (force.x, force.y, force.z, torque.x, torque.y, torque.z))


def read_fast(mcaps: Sequence[McapFile], typestore: Any, out: WrenchCollector, lo: int, hi: int,
              progress: Callable[[int, int], None] | None) -> None:
    """
    Read the WrenchStamped messages of MCAP files chunk by chunk into ``out``.

    The fast engine of :func:`.reader.read_wrenches`: messages with log time in ``[lo, hi]``;
    ``typestore`` (rosbags) decodes what the vectorised decoder refuses; ``progress(done,
    total)`` counts bytes of chunk data.

    On a break the messages read so far are kept. Inside the breaking chunk, messages before
    the bad one are kept only when the chunk carries a CRC that matched: without one, bytes
    that still decode may be damaged too, so nothing of that chunk is kept.
    """
    for _ in iter_fast_windows(mcaps, typestore, out, lo, hi, None, progress):
        pass  # window_messages=None: everything stays in out


def iter_fast_windows(mcaps: Sequence[McapFile], typestore: Any, out: WrenchCollector, lo: int,
                      hi: int, window_messages: int | None,
                      progress: Callable[[int, int], None] | None
                      ) -> Iterator[WrenchRecords]:
    """
    :func:`read_fast` window by window: yield WrenchRecords of about ``window_messages``.

    The windows are consecutive pieces of the whole read's order (log time, ties in the order
    decoded). After each chunk, the messages logged before the earliest start time of the
    chunks still to read are final (no later chunk holds an earlier message, and a message at
    that very time may tie with one to come, so it waits); once there are ``window_messages``
    of them they are yielded. ``window_messages=None``: nothing is yielded, everything stays
    in ``out`` (what :func:`read_fast` does). At the end the rest stays in ``out`` too; a
    break raises BagTruncatedError whose ``partial`` holds the messages not yielded.
    """
    jobs = []
    for mcap in mcaps:
        wanted = {cid for cid, ch in mcap.channels.items() if ch.topic in out.topic_index}
        for chunk in mcap.chunks:
            if _outside(chunk, lo, hi):
                continue
            held = mcap.chunk_channels(chunk)
            if held is not None and wanted and not (held & wanted):
                continue
            jobs.append((mcap, chunk))
    total = sum(chunk.data_length for _, chunk in jobs)
    # horizon[i]: earliest start time of the chunks after job i
    horizon = [MAX_NS] * len(jobs)
    for i in range(len(jobs) - 2, -1, -1):
        horizon[i] = min(horizon[i + 1], int(jobs[i + 1][1].start_time))
    done = 0
    for mcap in mcaps:
        failure = _decode_part(typestore, out, mcap, mcap.read_loose(), lo, hi)
        if failure is not None:
            topic, index, err = failure
            raise BagTruncatedError(mcap.path, f'cannot decode ({err})', topic=topic,
                                    where=f'message {index} of {topic} (outside chunks)',
                                    partial=out.finish()) from err
    with closing(_decompressed(jobs)) as chunks:
        for i, (mcap, chunk, raw) in enumerate(chunks):
            _read_chunk(typestore, out, mcap, chunk, raw, lo, hi)
            done += chunk.data_length
            if progress is not None:
                progress(done, total)
            if window_messages is not None and len(out) >= window_messages and i + 1 < len(jobs):
                head = out.take_before(horizon[i])
                if len(head):
                    yield head
    for mcap in mcaps:
        if mcap.broken is not None:
            pos, problem = mcap.broken
            raise BagTruncatedError(mcap.path, problem, partial=out.finish(), offset=pos,
                                    where=f'record at byte offset {pos}')


def _decompressed(jobs: Sequence[tuple[McapFile, Any]], ahead: int = 2
                  ) -> Iterator[tuple[McapFile, Any, Callable[[], bytes]]]:
    """
    Yield ``(mcap, chunk, raw)`` for each job in order.

    ``raw()`` returns the chunk's records or raises its :class:`ChunkError`. Up to ``ahead``
    chunks are decompressed on a second thread while this one decodes (zstd and crc32 release
    the GIL); on a single core, each when asked for.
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


def _read_chunk(typestore: Any, out: WrenchCollector, mcap: McapFile, chunk: Any,
                raw: Callable[[], bytes], lo: int, hi: int) -> None:
    """Decode one chunk into ``out``; on a break, raise BagTruncatedError (what is kept: above)."""
    mark = out.mark()
    verified = chunk.crc != 0
    try:
        part = mcap.locate(chunk, raw())
    except ChunkError as err:
        problem = err.problem
        if err.partial is not None and verified:
            if _decode_part(typestore, out, mcap, err.partial, lo, hi) is not None:
                out.rollback(mark)
        elif err.partial is not None:
            problem += '; the chunk has no CRC, so none of its messages are kept'
        raise BagTruncatedError(mcap.path, problem, partial=out.finish(), offset=err.offset,
                                where=f'chunk at byte offset {err.offset}') from err
    failure = _decode_part(typestore, out, mcap, part, lo, hi)
    if failure is not None:
        topic, index, err = failure
        problem = f'cannot decode ({err})'
        if not verified:
            out.rollback(mark)
            problem += '; the chunk has no CRC, so none of its messages are kept'
        raise BagTruncatedError(
            mcap.path, problem, topic=topic, partial=out.finish(), offset=chunk.offset,
            where=f'message {index} of {topic} (chunk at byte offset {chunk.offset})'
        ) from err


def _decode_part(typestore: Any, out: WrenchCollector, mcap: McapFile, part: ChunkMessages,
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
    if lo > 0 or hi < MAX_NS:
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
                msg = typestore.deserialize_cdr(bytes(sel.buffer[off:off + size]),
                                                WRENCH_STAMPED)
            except Exception as err:  # noqa: BLE001 - SerdeError and friends
                stop, failure = i, err
                break
            stamp, frame, wrench = wrench_fields(msg)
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
