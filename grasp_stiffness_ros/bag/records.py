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
Array containers for WrenchStamped topics read from a bag.

Frame ids are stored as a small table per topic (``frame_ids``, in order of first appearance)
plus an int32 index per message (``frame_index``): a 10-minute 1 kHz topic has 600 000 messages
but usually one frame id.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ['TopicWrenches', 'WrenchRecords', 'WrenchCollector']


@dataclass(frozen=True)
class TopicWrenches:
    """
    The WrenchStamped messages of one topic, in log-time order.

    Attributes
    ----------
    topic : str
        The topic name.
    stamp_ns : ndarray of int64, shape (N,)
        ``header.stamp`` in integer nanoseconds.
    log_ns : ndarray of int64, shape (N,)
        The bag's log (receive) time in nanoseconds.
    wrench : ndarray of float64, shape (N, 6)
        ``[fx, fy, fz, tx, ty, tz]`` as recorded (sensor frame, moment about the sensor origin).
    frame_index : ndarray of int32, shape (N,)
        Index of each message's ``header.frame_id`` in ``frame_ids``.
    frame_ids : tuple of str
        The distinct frame ids of this topic, in order of first appearance.

    """

    topic: str
    stamp_ns: NDArray[np.int64]
    log_ns: NDArray[np.int64]
    wrench: NDArray[np.float64]
    frame_index: NDArray[np.int32]
    frame_ids: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.stamp_ns.shape[0])

    def frame_id(self, i: int) -> str:
        """Return the ``header.frame_id`` of message ``i``."""
        return self.frame_ids[int(self.frame_index[i])]

    def frame_id_list(self) -> list[str]:
        """Every message's ``header.frame_id`` as a list (N strings)."""
        table = self.frame_ids
        return [table[i] for i in self.frame_index.tolist()]


@dataclass(frozen=True)
class WrenchRecords:
    """
    WrenchStamped topics read from one bag, with the order in which they were recorded.

    Attributes
    ----------
    path : Path
        The bag.
    topic_names : tuple of str
        The requested topics, in the order asked.
    topics : dict of str to TopicWrenches
        Per-topic arrays, in the same order (also reachable as ``records[topic]``).
    order_topic : ndarray of int32, shape (M,)
        For the j-th message of the bag (log-time order, ties in file order), the index of its
        topic in ``topic_names``.
    order_index : ndarray of int64, shape (M,)
        ... and its index in that topic's arrays. Visiting
        ``topics[topic_names[order_topic[j]]]`` at ``order_index[j]`` for j = 0..M-1
        interleaves the topics exactly as recorded.
    engine : str
        ``'fast'`` (direct MCAP + vectorised CDR) or ``'rosbags'``.
    fallback_decoded : int
        Messages of the fast path that the vectorised decoder left to rosbags.

    """

    path: Path
    topic_names: tuple[str, ...]
    topics: dict[str, TopicWrenches]
    order_topic: NDArray[np.int32]
    order_index: NDArray[np.int64]
    engine: str = 'fast'
    fallback_decoded: int = 0

    def __getitem__(self, topic: str) -> TopicWrenches:
        return self.topics[topic]

    def __len__(self) -> int:
        return int(self.order_topic.shape[0])

    def interleaved(self) -> Iterator[tuple[str, int]]:
        """Yield ``(topic, index into that topic's arrays)`` in recorded order."""
        names = self.topic_names
        for t, i in zip(self.order_topic.tolist(), self.order_index.tolist()):
            yield names[t], i


class WrenchCollector:
    """
    Accumulates decoded messages (in file order) and builds a :class:`WrenchRecords`.

    Parameters
    ----------
    path : Path
        The bag (for the result).
    topics : sequence of str
        The requested topics.
    engine : str
        Recorded in the result.

    """

    def __init__(self, path: Path, topics: Sequence[str], engine: str) -> None:
        self.path = Path(path)
        self.topics = tuple(topics)
        self.topic_index = {t: i for i, t in enumerate(self.topics)}
        self.engine = engine
        self.fallback_decoded = 0
        self._reset()

    def _reset(self) -> None:
        """Forget every message collected (the decoding counter stays)."""
        n = len(self.topics)
        # Per topic, file-order pieces: (stamp, log, wrench, global frame code).
        self._pieces: list[list[tuple[NDArray[np.int64], NDArray[np.int64],
                                      NDArray[np.float64], NDArray[np.int32]]]] = [
            [] for _ in range(n)]
        # Global file order: topic index, log time, rank of the message within its topic.
        self._order: list[tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]] = []
        self._frames: dict[str, int] = {}
        self._counts = np.zeros(n, dtype=np.int64)

    def count(self, topic: str) -> int:
        """Messages of ``topic`` collected so far."""
        return int(self._counts[self.topic_index[topic]])

    def mark(self) -> tuple[int, list[int], NDArray[np.int64], int]:
        """Return a point to :meth:`rollback` to."""
        return (len(self._order), [len(p) for p in self._pieces], self._counts.copy(),
                self.fallback_decoded)

    def rollback(self, mark: tuple[int, list[int], NDArray[np.int64], int]) -> None:
        """Forget everything added since ``mark``."""
        n_order, n_pieces, counts, fallback = mark
        del self._order[n_order:]
        for pieces, n in zip(self._pieces, n_pieces):
            del pieces[n:]
        self._counts = counts.copy()
        self.fallback_decoded = fallback

    def add_arrays(self, topic_idx: NDArray[np.int64], log_ns: NDArray[np.int64],
                   stamp_ns: NDArray[np.int64], wrench: NDArray[np.float64],
                   frame_index: NDArray[np.int32], frame_ids: Sequence[str]) -> None:
        """Add k messages in file order; ``frame_index`` indexes ``frame_ids``."""
        k = len(topic_idx)
        if not k:
            return
        topic_idx = np.asarray(topic_idx, dtype=np.int64)
        log_ns = np.asarray(log_ns, dtype=np.int64)
        stamp_ns = np.asarray(stamp_ns, dtype=np.int64)
        wrench = np.asarray(wrench, dtype=np.float64).reshape(-1, 6)
        lut = np.array([self._frames.setdefault(f, len(self._frames)) for f in frame_ids],
                       dtype=np.int32)
        codes = lut[np.asarray(frame_index)]
        n = len(self.topics)
        per = np.bincount(topic_idx, minlength=n)
        rank = np.empty(k, dtype=np.int64)
        if int(np.count_nonzero(per)) == 1:
            t = int(topic_idx[0])
            self._pieces[t].append((stamp_ns, log_ns, wrench, codes))
            rank[:] = self._counts[t] + np.arange(k)
        else:
            perm = np.argsort(topic_idx, kind='stable')
            starts = np.concatenate(([0], np.cumsum(per)[:-1]))
            sorted_t = topic_idx[perm]
            rank[perm] = self._counts[sorted_t] + np.arange(k) - starts[sorted_t]
            for t in np.flatnonzero(per).tolist():
                idx = perm[starts[t]:starts[t] + per[t]]
                self._pieces[t].append((stamp_ns[idx], log_ns[idx], wrench[idx], codes[idx]))
        self._order.append((topic_idx, log_ns, rank))
        self._counts += per

    def add_rows(self, rows: Sequence[tuple[int, int, int, str, Sequence[float]]]) -> None:
        """Add messages given as ``(topic_idx, log_ns, stamp_ns, frame_id, wrench6)`` rows."""
        if not rows:
            return
        table: dict[str, int] = {}
        codes = np.fromiter((table.setdefault(r[3], len(table)) for r in rows),
                            dtype=np.int32, count=len(rows))
        self.add_arrays(np.fromiter((r[0] for r in rows), dtype=np.int64, count=len(rows)),
                        np.fromiter((r[1] for r in rows), dtype=np.int64, count=len(rows)),
                        np.fromiter((r[2] for r in rows), dtype=np.int64, count=len(rows)),
                        np.array([r[4] for r in rows], dtype=np.float64),
                        codes, list(table))

    def finish(self) -> WrenchRecords:
        """Put everything in log-time order (ties in file order) and build the result."""
        if self._order:
            g_topic, g_log, g_rank = (np.concatenate(x) for x in zip(*self._order))
        else:
            g_topic = g_log = g_rank = np.zeros(0, dtype=np.int64)
        in_order = g_log.shape[0] < 2 or bool(np.all(g_log[1:] >= g_log[:-1]))
        names = list(self._frames)
        series: dict[str, TopicWrenches] = {}
        for k, name in enumerate(self.topics):
            pieces = self._pieces[k]
            if pieces:
                stamp, log, wrench, codes = (np.concatenate(x) for x in zip(*pieces))
            else:
                stamp = log = np.zeros(0, dtype=np.int64)
                wrench = np.zeros((0, 6), dtype=np.float64)
                codes = np.zeros(0, dtype=np.int32)
            if not in_order:
                perm = np.argsort(log, kind='stable')
                stamp, log, wrench, codes = stamp[perm], log[perm], wrench[perm], codes[perm]
                where = np.empty_like(perm)
                where[perm] = np.arange(perm.shape[0])
                mask = g_topic == k
                g_rank[mask] = where[g_rank[mask]]
            uniq, first = np.unique(codes, return_index=True)
            by_first = uniq[np.argsort(first)]
            lut = np.zeros(len(names) + 1, dtype=np.int32)
            lut[by_first] = np.arange(by_first.shape[0], dtype=np.int32)
            series[name] = TopicWrenches(name, stamp, log, wrench, lut[codes],
                                         tuple(names[c] for c in by_first.tolist()))
        if not in_order:
            order = np.argsort(g_log, kind='stable')
            g_topic, g_rank = g_topic[order], g_rank[order]
        return WrenchRecords(self.path, self.topics, series, g_topic.astype(np.int32),
                             g_rank, self.engine, self.fallback_decoded)

    def __len__(self) -> int:
        return int(self._counts.sum())

    def take_before(self, horizon: int) -> WrenchRecords:
        """
        Return the messages with log time before ``horizon`` (in order) and keep the rest.

        For reading a bag window by window: when every message still to come has a log time
        at or after ``horizon``, the returned messages come first in the whole bag's order
        (log time, ties in the order added), and the kept ones stay in front of those to come.
        """
        rec = self.finish()
        M = len(rec)
        log = np.empty(M, dtype=np.int64)
        for t, name in enumerate(rec.topic_names):
            mine = rec.order_topic == t
            log[mine] = rec.topics[name].log_ns[rec.order_index[mine]]
        k = int(np.searchsorted(log, horizon, side='left'))
        if k == M:
            self._reset()
            return rec
        head_counts = np.bincount(rec.order_topic[:k], minlength=len(rec.topic_names))
        head: dict[str, TopicWrenches] = {}
        tail_order = rec.order_topic[k:].astype(np.int64)
        tail_index = rec.order_index[k:]
        stamp = np.empty(M - k, dtype=np.int64)
        wrench = np.empty((M - k, 6))
        codes = np.empty(M - k, dtype=np.int32)
        frame_ids: list[str] = []
        for t, name in enumerate(rec.topic_names):
            r = rec.topics[name]
            c = int(head_counts[t])
            head[name] = TopicWrenches(name, r.stamp_ns[:c], r.log_ns[:c], r.wrench[:c],
                                       r.frame_index[:c], r.frame_ids)
            mine = tail_order == t
            rows = tail_index[mine]
            stamp[mine] = r.stamp_ns[rows]
            wrench[mine] = r.wrench[rows]
            codes[mine] = r.frame_index[rows] + len(frame_ids)
            frame_ids += r.frame_ids
        self._reset()
        self.add_arrays(tail_order, log[k:], stamp, wrench, codes, frame_ids)
        return WrenchRecords(rec.path, rec.topic_names, head, rec.order_topic[:k],
                             rec.order_index[:k], rec.engine, rec.fallback_decoded)
