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
One output file's writes on a thread of its own, in order, a bounded number of windows behind.

``analyze`` reads and evaluates window k+1 while window k is being written: pyarrow's CSV and
Parquet writers, zstd and zlib.crc32 release the GIL, so on two cores the writing of
samples.csv and results.mcap overlaps the evaluation instead of following it. A
:class:`WriterLane` is a one-thread :class:`concurrent.futures.ThreadPoolExecutor` with two
rules on top:

* at most ``depth`` windows wait (:meth:`~WriterLane.submit` blocks on the oldest), so memory
  stays bounded by a few windows;
* after a write fails, nothing more is written to that file (its state is unknown); the error is
  raised in the caller's thread by the next :meth:`~WriterLane.submit` or
  :meth:`~WriterLane.drain`.

A worker thread is never interrupted: Ctrl-C reaches the main thread, and a window that a lane
has started is written whole before :meth:`~WriterLane.drain` returns.
"""
from __future__ import annotations

from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
import time
from typing import Any, Callable

#: Windows a lane may hold besides the one it writes.
LANE_DEPTH = 2


class WriterLane:
    """
    Calls submitted in order, run one after the other on one worker thread.

    Parameters
    ----------
    name : str
        Names the thread (``grasp-<name>``).
    depth : int
        Submitted calls that may be waiting; :meth:`submit` waits for the oldest beyond it.

    Attributes
    ----------
    seconds : float
        Time the worker spent in the calls [s].
    completed : int
        Calls that returned (in submission order: the first ``completed`` calls).

    """

    def __init__(self, name: str, depth: int = LANE_DEPTH) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix=f'grasp-{name}')
        self._pending: deque[Future] = deque()
        self.depth = max(0, int(depth))
        self.seconds = 0.0
        self.completed = 0
        self.error: BaseException | None = None

    def _run(self, call: Callable[..., Any], args: tuple) -> Any:
        if self.error is not None:   # an earlier write failed: this file takes no more
            raise self.error
        t0 = time.perf_counter()
        try:
            value = call(*args)
        except BaseException as err:  # noqa: B902 - handed to the caller's thread
            self.error = err
            raise
        finally:
            self.seconds += time.perf_counter() - t0
        self.completed += 1
        return value

    def submit(self, call: Callable[..., Any], *args: Any) -> None:
        """Queue ``call(*args)``; wait while more than ``depth`` calls are queued."""
        if self.error is not None:
            raise self.error
        self._pending.append(self._pool.submit(self._run, call, args))
        while len(self._pending) > self.depth + 1:
            self._pending.popleft().result()

    def drain(self) -> None:
        """Wait for every queued call; raise the first error (in the caller's thread)."""
        while self._pending:
            self._pending.popleft().result()

    def close(self) -> None:
        """Wait for the queued calls (errors are left in :attr:`error`), stop the thread."""
        while self._pending:
            try:
                self._pending.popleft().result()
            except Exception:  # noqa: B902 - kept in self.error
                pass
        self._pool.shutdown(wait=True)
