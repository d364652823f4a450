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
summary.json's sample statistics in bounded memory: count, duration, index min / median / max.

The median is exact (``numpy.median`` of the finite values) without holding the recording's
index in memory: the finite values are appended, 8 bytes each, to an anonymous temporary file
(in the system's temporary directory, ``TMPDIR``, unless told otherwise), and the median is
found by radix selection over it: four passes, each a histogram of the next 16 bits of an
order-preserving integer key of the doubles, read back a block at a time. Memory stays at one
block and a 65 536-bin histogram, whatever the recording's length. If the temporary file
cannot be written (a full disk), the median is None and :attr:`IndexStats.error` says why; the
other statistics do not need it.
"""
from __future__ import annotations

from pathlib import Path
import tempfile
from typing import BinaryIO

import numpy as np

from ..core.conventions import NS_PER_S

__all__ = ['IndexStats']

#: Values buffered before they go to the file, and read back at a time.
BLOCK_VALUES = 1 << 17
_SIGN = np.uint64(1 << 63)


def _keys(values: np.ndarray) -> np.ndarray:
    """Map finite doubles to uint64 keys of the same order (sign-magnitude to offset binary)."""
    bits = np.ascontiguousarray(values, dtype=np.float64).view(np.uint64)
    return np.where(bits & _SIGN, ~bits, bits | _SIGN)


def _value(key: int) -> float:
    """Inverse of :func:`_keys` for one key."""
    k = np.uint64(key)
    bits = k & ~_SIGN if k & _SIGN else ~k
    return float(np.array([bits], np.uint64).view(np.float64)[0])


class IndexStats:
    """
    Running statistics of the samples' stamps and index, fed window by window.

    Parameters
    ----------
    spill_dir : str or Path, optional
        Directory of the temporary file of the index values (default: the system's).

    """

    def __init__(self, spill_dir: str | Path | None = None) -> None:
        self.samples = 0
        self.first_ns: int | None = None
        self.last_ns: int | None = None
        self.finite = 0
        self.min: float | None = None
        self.max: float | None = None
        self._spill_dir = None if spill_dir is None else str(spill_dir)
        self._file: BinaryIO | None = None
        self._buffer: list[np.ndarray] = []
        self._buffered = 0
        self._median: tuple[int, float] | None = None   # (finite, median) once found
        self._closed = False
        #: Why the median could not be kept (the temporary file failed), else None.
        self.error: str | None = None

    def add(self, stamp_ns: np.ndarray, index: np.ndarray) -> None:
        """
        Add one window's samples.

        Parameters
        ----------
        stamp_ns : ndarray of int, shape (n,)
            The samples' stamps [ns], in order after the previous window's.
        index : ndarray of float, shape (n,)
            Their stability index (NaN where undefined: left out of min / median / max).

        """
        n = len(stamp_ns)
        if not n:
            return
        if self._closed:
            raise ValueError('IndexStats: add() after close()')
        self.samples += n
        if self.first_ns is None:
            self.first_ns = int(stamp_ns[0])
        self.last_ns = int(stamp_ns[-1])
        values = np.asarray(index, dtype=np.float64)
        values = values[np.isfinite(values)]
        if not values.size:
            return
        lo, hi = float(values.min()), float(values.max())
        self.min = lo if self.min is None else min(self.min, lo)
        self.max = hi if self.max is None else max(self.max, hi)
        self.finite += values.size
        if self.error is not None:
            return
        self._buffer.append(values.copy())
        self._buffered += values.size
        if self._buffered >= BLOCK_VALUES:
            self._flush()

    @property
    def duration_s(self) -> float:
        """Last stamp minus first [s] (0 with fewer than two samples)."""
        if self.samples < 2:
            return 0.0
        return (self.last_ns - self.first_ns) / NS_PER_S

    def _flush(self) -> None:
        if not self._buffer or self.error is not None:
            return
        try:
            if self._file is None:
                self._file = tempfile.TemporaryFile(dir=self._spill_dir)
            self._file.seek(0, 2)
            for values in self._buffer:
                self._file.write(_keys(values).tobytes())
            self._file.flush()
        except OSError as err:
            self._fail(err)
        self._buffer = []
        self._buffered = 0

    def _fail(self, err: OSError) -> None:
        self.error = f'index median not computed: temporary file: {err.strerror or err}'
        self._drop_file()

    def _drop_file(self) -> None:
        if self._file is not None:
            try:
                self._file.close()
            except OSError:
                pass
            self._file = None

    def _blocks(self):
        self._file.seek(0)
        while True:
            data = self._file.read(BLOCK_VALUES * 8)
            if not data:
                return
            yield np.frombuffer(data, dtype=np.uint64)

    def _select(self, k: int) -> float:
        """Return the ``k``-th smallest finite value (0-based): four 16-bit radix passes."""
        prefix = 0
        for shift in (48, 32, 16, 0):
            counts = np.zeros(1 << 16, np.int64)
            for keys in self._blocks():
                if shift < 48:
                    keys = keys[(keys >> np.uint64(shift + 16)) == np.uint64(prefix)]
                digits = ((keys >> np.uint64(shift)) & np.uint64(0xFFFF)).astype(np.intp)
                counts += np.bincount(digits, minlength=1 << 16)
            cum = np.cumsum(counts)
            digit = int(np.searchsorted(cum, k, side='right'))
            k -= int(cum[digit - 1]) if digit else 0
            prefix = (prefix << 16) | digit
        return _value(prefix)

    def median(self) -> float | None:
        """Return the exact median of the finite index values (``numpy.median``'s), or None."""
        m = self.finite
        if not m:
            return None
        if self._median is not None and self._median[0] == m:
            return self._median[1]
        self._flush()
        if self.error is not None:
            return None
        lo, hi = (m - 1) // 2, m // 2
        try:
            a = self._select(lo)
            median = a if hi == lo else float(np.mean(np.array([a, self._select(hi)])))
        except OSError as err:
            self._fail(err)
            return None
        self._median = (m, median)
        return median

    def close(self) -> None:
        """Remove the temporary file (the statistics stay; no :meth:`add` after this)."""
        try:
            if self.finite and not self._closed:
                self.median()   # kept for a summary asked for after this
        finally:
            self._closed = True
            self._drop_file()
            self._buffer = []
