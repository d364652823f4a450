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
Open a rosbag2 bag: its storage files, metadata and topics, and raw iteration of its messages.

:class:`BagSource` resolves a bag directory (``metadata.yaml``, checked field by field) or a
bare storage file, opens it with rosbags' ``AnyReader`` (its chunk decompression bounded,
:mod:`.decompress`) and, for an MCAP file rosbags refuses (a truncated or corrupt one), takes
the metadata from the MCAP scanner (:mod:`.mcapfile`) up to the break. Reading WrenchStamped
topics into arrays is :mod:`.reader`.
"""
from __future__ import annotations

from contextlib import suppress
from pathlib import Path, PurePath
from typing import Any, Iterable, Iterator, Sequence

import yaml

from .decompress import bound_rosbags_decompressors
from .errors import BagEmptyError, BagError, BagTopicError, BagTruncatedError
from .mcapfile import ChunkError, McapFile
from .mcapread import break_of, iter_mcap, MAX_NS

__all__ = ['BagSource', 'MAX_METADATA_BYTES', 'normalize_msgtype']

#: The largest ``metadata.yaml`` read [bytes] (a real one is a few kB per storage file).
MAX_METADATA_BYTES = 16 * 1024 * 1024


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
        from rosbags.highlevel import AnyReader, AnyReaderError
        bound_rosbags_decompressors()   # rosbags may decompress chunks while opening
        try:
            try:
                # A bag that carries its message definitions (MCAP) needs no default types:
                # building rosbags' Jazzy store takes ~0.3 s, so only a bag without them pays.
                reader = AnyReader([self._open_path])
                reader.open()
            except AnyReaderError as err:
                # a bag without definitions (a sqlite3 bag of an older ROS); another refusal
                # (a truncated file) is not opened twice
                if 'no type definitions' not in str(err):
                    raise
                reader = AnyReader([self._open_path], default_typestore=_jazzy_typestore())
                reader.open()
        except Exception as err:  # noqa: BLE001 - rosbags raises many kinds here
            if not self.fast_capable:
                raise BagError(self.path, f'cannot open ({err})') from err
            self.typestore = _jazzy_typestore()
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
        if self.fast_capable:
            damaged = [m for m in self.mcap_files() if m.summary_damaged]
            if damaged:
                # rosbags believed a summary section that fails its CRC: take the topics from
                # the scanner instead (the data section may well be intact).
                self._topics, self._counts = {}, {}
                self._start = self._end = None
                self._open_damaged(BagTruncatedError(
                    damaged[0].path, 'the summary section fails its CRC',
                    where=f'byte offset {damaged[0].summary_start}',
                    offset=damaged[0].summary_start))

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
        if self.damaged is None and isinstance(err, BagTruncatedError):
            self.damaged = err
        elif self.damaged is None:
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
            If the bag is :attr:`damaged` at a known offset and a topic is not among the
            channels found before the break (the damage is reported where it is, not as a
            missing topic).

        """
        for topic in topics:
            known = self._topics.get(topic)
            if known is None or (msgtype is not None and known != msgtype):
                scanned = self._scanned_type(topic)
                if scanned is not None and (msgtype is None or scanned == msgtype):
                    # rosbags' view (a summary or metadata.yaml) disagrees with the channels
                    # of the storage files, which are what the fast path reads.
                    self._topics[topic] = scanned
                    continue
            if (topic not in self._topics and self.damaged is not None
                    and self.damaged.offset is not None):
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

    def _scanned_type(self, topic: str) -> str | None:
        """Return the message type of ``topic`` in the scanned MCAP channels (None: absent)."""
        if not self.fast_capable:
            return None
        try:
            for mcap in self.mcap_files():
                for channel in mcap.channels.values():
                    if channel.topic == topic:
                        return normalize_msgtype(channel.msgtype)
        except BagError:
            pass
        return None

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
