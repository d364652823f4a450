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
The batch path's eigenvalue worker: one background thread and the blocks it shares.

numpy's ``eigvalsh`` releases the GIL while LAPACK runs, so a block of :data:`BATCH_CHUNK`
matrices (a few ms) is decomposed on the second core while the calling thread assembles the next
block. :func:`finish` takes back the jobs the worker has not started, so both cores finish at
about the same time. The thread does not survive ``fork()``: a forked child gets its own.
"""
from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from functools import partial
import os
import threading
from typing import Callable

#: Samples per block of the batch path (its temporaries stay in cache).
BATCH_CHUNK = 4096

_POOL: ThreadPoolExecutor | None = None
_POOL_PID = 0
_POOL_LOCK = threading.Lock()


def eigen_worker() -> ThreadPoolExecutor | None:
    """Return the one background thread for eigenvalue blocks, or None on a single core."""
    global _POOL, _POOL_PID
    if (os.cpu_count() or 1) < 2:
        return None
    with _POOL_LOCK:
        # A forked child inherits the pool but not its thread: it gets its own.
        if _POOL is None or _POOL_PID != os.getpid():
            _POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix='grasp_eigvalsh')
            _POOL_PID = os.getpid()
        return _POOL


def in_blocks(n: int, job: Callable[[slice], None], size: int = BATCH_CHUNK) -> None:
    """
    Run ``job(rows)`` over blocks of ``range(n)``.

    The eigen worker takes the blocks from the first, this thread from the last (:func:`finish`).
    """
    blocks = [slice(start, min(n, start + size)) for start in range(0, n, size)]
    pool = eigen_worker() if len(blocks) > 1 else None
    if pool is None:
        for rows in blocks:
            job(rows)
        return
    finish([(pool.submit(job, rows), partial(job, rows)) for rows in blocks])


def finish(jobs: list[tuple[Future, Callable[[], None]]]) -> None:
    """
    Wait for the worker's jobs, running those it has not started yet on this thread, last first.

    The worker takes them from the front, so both cores finish at about the same time.
    """
    for future, job in reversed(jobs):
        if future.cancel():
            job()
    for future, _ in jobs:
        if not future.cancelled():
            future.result()
