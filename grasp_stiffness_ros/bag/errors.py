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
Exceptions of the bag tools.

Every error names the bag file, the topic when one is concerned, and where in the bag it broke,
for example ``bags/x/x.mcap: /f1/wrench: message 5012 of /f1/wrench: CDR string too long``;
``file`` and ``offset`` carry the file and the byte offset for programs.

``grasp-stiffness analyze`` maps them to its exit status: a :class:`BagTruncatedError` (the bag
broke, what came before it is analysed; :class:`BagEmptyError` included) is exit 1, any other
:class:`BagError` (no such bag, not a bag, a missing topic: a usage problem) exit 2.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ['BagEmptyError', 'BagError', 'BagTopicError', 'BagTruncatedError']


class BagError(Exception):
    """
    A bag cannot be read (or written) as asked.

    Parameters
    ----------
    path : str or Path
        The bag directory or storage file concerned.
    problem : str
        What went wrong, in words.
    topic : str, optional
        The topic concerned, if any.
    where : str, optional
        Where in the bag it happened, e.g. ``'chunk at byte offset 123456'`` or
        ``'message 5012 of /f1/wrench'``.
    offset : int, optional
        The byte offset in ``path`` where it happened (the record or chunk), when known.

    """

    def __init__(self, path: str | Path, problem: str, *, topic: str | None = None,
                 where: str | None = None, offset: int | None = None) -> None:
        self.path = Path(path)
        self.problem = problem
        self.topic = topic
        self.where = where
        self.offset = offset
        parts = [str(self.path)]
        if topic:
            parts.append(topic)
        if where:
            parts.append(where)
        parts.append(problem)
        super().__init__(': '.join(parts))

    @property
    def file(self) -> Path:
        """Return ``path``: the storage file, metadata file or bag directory concerned."""
        return self.path


class BagTruncatedError(BagError):
    """
    The bag breaks part-way (truncated file, corrupt chunk, CRC mismatch, undecodable message).

    ``partial`` carries what was read before the break (for :func:`read_wrenches` a
    ``WrenchRecords``; for raw iteration ``None``, the messages before it were already yielded),
    ``where`` says where it broke.
    """

    def __init__(self, path: str | Path, problem: str, *, partial: Any = None,
                 topic: str | None = None, where: str | None = None,
                 offset: int | None = None) -> None:
        super().__init__(path, problem, topic=topic, where=where, offset=offset)
        self.partial = partial


class BagEmptyError(BagTruncatedError):
    """
    The bag holds nothing to read on the requested topics, although it lists them.

    Its ``metadata.yaml`` names topics no storage file holds, or lists no storage file, or the
    topics have no messages: a damaged or empty recording (exit 1 in ``analyze``, never a
    silent success with 0 samples). ``partial`` is what was read: nothing.
    """


class BagTopicError(BagError):
    """
    A requested topic is missing from the bag or has another message type.

    The message lists every topic of the bag with its type; ``available`` holds them as a dict.
    """

    def __init__(self, path: str | Path, problem: str, *, topic: str,
                 available: dict[str, str]) -> None:
        self.available = dict(available)
        listing = ', '.join(f'{name} ({msgtype})' for name, msgtype in sorted(available.items()))
        super().__init__(path, f'{problem}; the bag has: {listing or "no topics"}', topic=topic)
