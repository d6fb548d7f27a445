# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Writing a bag: :class:`BagWriter`, on files that a thread of their own fsyncs.

Durability and chunking are described in :mod:`ftde_msgs_py.bag`. :func:`default_bag_path`
names a new bag by the local time.
"""

from __future__ import annotations

import datetime
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

import yaml
from mcap.writer import CompressionType, Writer

from ..msgdefs import message_definition
from .errors import BagArgumentError, BagIOError
from .metadata import bag_metadata, qos_profiles_yaml

COMPRESSIONS = {
    'zstd': CompressionType.ZSTD,
    'lz4': CompressionType.LZ4,
    'none': CompressionType.NONE,
}


class _DurableFile:
    """An unbuffered file whose writes (chunks, records) a thread of its own fsyncs.

    A chunk is in the kernel once :meth:`write` returns, so it survives the process's SIGKILL;
    the fsync makes it survive a power cut too, right after. It runs beside the writer, not in
    its way: beside a busy disk an fsync can take seconds, and a recorder that waited for it
    took no messages meanwhile (in lockstep the whole loop waited for it). Requests that come
    while one runs are served by one more. An fsync's error is raised by the next
    :meth:`write`, :meth:`flush` or :meth:`close`; :meth:`close` fsyncs once more, and waits.
    """

    def __init__(self, path: Path) -> None:
        self._raw = open(path, 'wb', buffering=0)
        self.bytes_written = 0
        #: the longest an fsync took, s
        self.slowest_sync_s = 0.0
        self._wanted = threading.Event()
        self._closing = False
        self._error: Optional[OSError] = None
        self._syncer = threading.Thread(target=self._sync_when_wanted, daemon=True)
        self._syncer.start()

    def _sync_when_wanted(self) -> None:
        while True:
            self._wanted.wait()
            self._wanted.clear()
            if self._closing:
                return
            started = time.monotonic()
            try:
                os.fsync(self._raw.fileno())
            except OSError as error:
                self._error = error
                return
            self.slowest_sync_s = max(self.slowest_sync_s, time.monotonic() - started)

    def _raise_sync_error(self) -> None:
        if self._error is not None:
            raise self._error

    def write(self, data) -> int:
        self._raise_sync_error()
        written = self._raw.write(data)
        self.bytes_written += written
        self._wanted.set()  # mcap writes to the stream only what is complete: a chunk, a record
        return written

    def tell(self) -> int:
        return self._raw.tell()

    def flush(self) -> None:
        self._raise_sync_error()
        self._wanted.set()

    def close(self) -> None:
        if self._raw.closed:
            return
        self._closing = True
        self._wanted.set()
        self._syncer.join()
        try:
            self._raise_sync_error()
            os.fsync(self._raw.fileno())
        finally:
            self._raw.close()


@dataclass
class _Topic:
    name: str
    type: str
    qos: str
    count: int = 0


@dataclass
class _File:
    name: str
    count: int = 0
    start_ns: Optional[int] = None
    end_ns: Optional[int] = None


class BagWriter:
    """Writes one rosbag2 MCAP bag; use as a context manager or call :meth:`close`.

    Args:
        path: the bag folder to create (must not exist yet).
        compression: ``'zstd'``, ``'lz4'`` or ``'none'`` chunk compression.
        chunk_size: uncompressed bytes per chunk; a crash loses at most the chunk being filled.
        max_chunk_duration_s: close a chunk open for this many wall-clock seconds (0: by size
            only); see :mod:`ftde_msgs_py.bag`.
        max_file_bytes: start a new ``.mcap`` file past this size (0: never).
        max_file_duration_s: start a new file when a file spans this many seconds (0: never).

    Raises:
        BagArgumentError: an invalid option.
        BagIOError: the folder exists or cannot be created, or (from :meth:`write`/:meth:`close`)
            the disk is full or the file became unwritable.
    """

    def __init__(
        self,
        path: Path,
        compression: str = 'zstd',
        chunk_size: int = 1 << 20,
        max_file_bytes: int = 0,
        max_file_duration_s: float = 0.0,
        max_chunk_duration_s: float = 1.0,
    ) -> None:
        self.path = Path(path)
        if compression not in COMPRESSIONS:
            raise BagArgumentError(
                f'compression must be one of {sorted(COMPRESSIONS)}, got {compression!r}'
            )
        if chunk_size < 1024 or min(max_file_bytes, max_file_duration_s, max_chunk_duration_s) < 0:
            raise BagArgumentError('chunk_size must be >= 1024 and the time and size limits >= 0')
        self.compression = compression
        self.chunk_size = int(chunk_size)
        self.max_file_bytes = int(max_file_bytes)
        self.max_file_duration_ns = int(max_file_duration_s * 1e9)
        self.max_chunk_duration_s = float(max_chunk_duration_s)
        #: steady-clock time of the first message of the chunk being filled (None: it has none)
        self._chunk_opened: Optional[float] = None
        self._topics: Dict[str, _Topic] = {}
        self._files: List[_File] = []
        self._closed = False
        self._failed: Optional[BagIOError] = None
        self._slowest_closed_sync_s = 0.0
        # mkdir alone, no exists() first: that one raised a bare OSError for a name the file
        # system refuses (ENAMETOOLONG), and mkdir tells an existing folder apart atomically
        try:
            self.path.mkdir(parents=True)
        except FileExistsError as error:
            raise BagIOError(f'bag folder {self.path} already exists') from error
        except OSError as error:
            raise BagIOError(f'cannot create bag {self.path}: {error.strerror or error}') from error
        self._open_file()

    def _guard(self, action: str, function, *args):
        if self._failed is not None:
            raise self._failed
        try:
            return function(*args)
        except OSError as error:
            self._failed = BagIOError(f'{action} {self.path}: {error.strerror or error}')
            raise self._failed from error

    def _open_file(self) -> None:
        entry = _File(f'{self.path.name}_{len(self._files)}.mcap')
        self._stream = self._guard('cannot create bag', _DurableFile, self.path / entry.name)
        self._writer = Writer(
            self._stream, chunk_size=self.chunk_size, compression=COMPRESSIONS[self.compression]
        )
        self._guard('writing', self._writer.start, 'ros2', 'ftde_msgs_py')
        self._chunk_opened = None
        self._files.append(entry)
        self._schema_ids: Dict[str, int] = {}
        self._channel_ids: Dict[str, int] = {}
        for topic in self._topics.values():
            self._register(topic)

    def _register(self, topic: _Topic) -> None:
        schema_id = self._schema_ids.get(topic.type)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                topic.type, 'ros2msg', message_definition(topic.type).encode()
            )
            self._schema_ids[topic.type] = schema_id
        self._channel_ids[topic.name] = self._writer.register_channel(
            topic.name, 'cdr', schema_id, {'offered_qos_profiles': topic.qos}
        )

    @property
    def slowest_sync_s(self) -> float:
        """The longest an fsync of this bag's chunks has taken so far, s (they run beside)."""
        return max(self._slowest_closed_sync_s, self._stream.slowest_sync_s)

    def _finish_file(self) -> None:
        self._guard(
            'writing',
            self._writer.add_metadata,
            'rosbag2',
            {'serialized_metadata': yaml.safe_dump(self.metadata(), sort_keys=False)},
        )
        self._guard('writing', self._writer.finish)
        self._guard('closing', self._stream.close)
        self._slowest_closed_sync_s = max(self._slowest_closed_sync_s, self._stream.slowest_sync_s)

    def add_topic(self, name: str, type_name: str, qos: Optional[str] = None) -> None:
        """Declare a topic of type ``pkg/msg/Type`` before writing to it."""
        if name in self._topics:
            return
        topic = _Topic(name, type_name, qos_profiles_yaml() if qos is None else qos)
        self._topics[name] = topic
        self._guard('writing', self._register, topic)

    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Append one CDR-serialized message received at ``log_time_ns``.

        Raises:
            BagArgumentError: ``topic`` was not declared with :meth:`add_topic`.
            BagIOError: writing failed (the bag keeps what is on disk; see :meth:`close`).
        """
        entry = self._topics.get(topic)
        if entry is None:
            raise BagArgumentError(
                f'topic {topic!r} was not declared: call add_topic() first '
                f'(declared: {sorted(self._topics)})'
            )
        current = self._files[-1]
        if current.count and (
            (self.max_file_bytes and self._stream.bytes_written >= self.max_file_bytes)
            or (
                self.max_file_duration_ns
                and current.start_ns is not None
                and log_time_ns - current.start_ns >= self.max_file_duration_ns
            )
        ):
            self._finish_file()
            self._open_file()
            current = self._files[-1]
        written = self._stream.bytes_written
        self._guard(
            'writing',
            self._writer.add_message,
            self._channel_ids[topic],
            log_time_ns,
            data,
            log_time_ns,
            entry.count,
        )
        if self._stream.bytes_written != written:  # the chunk was full: written, a new one begins
            self._chunk_opened = None
        elif self._chunk_opened is None:
            self._chunk_opened = time.monotonic()
        entry.count += 1
        current.count += 1
        current.start_ns = (
            log_time_ns if current.start_ns is None else min(current.start_ns, log_time_ns)
        )
        current.end_ns = log_time_ns if current.end_ns is None else max(current.end_ns, log_time_ns)
        self.close_chunk_if_due()

    def close_chunk_if_due(self) -> bool:
        """Write the chunk being filled if it has been open ``max_chunk_duration_s`` (then fsync).

        Returns:
            Whether a chunk was written.

        Raises:
            BagIOError: writing failed.
        """
        if (
            self._closed
            or self._chunk_opened is None
            or not self.max_chunk_duration_s
            or time.monotonic() - self._chunk_opened < self.max_chunk_duration_s
        ):
            return False
        self._guard('writing', self._writer.flush)  # finishes the chunk; _DurableFile fsyncs it
        self._chunk_opened = None
        return True

    def metadata(self) -> dict:
        """Return the ``rosbag2_bagfile_information`` mapping of what has been written so far."""
        return bag_metadata(list(self._topics.values()), self._files)

    def close(self) -> None:
        """Finish the last MCAP file (summary, metadata record) and write ``metadata.yaml``."""
        if self._closed:
            return
        self._closed = True
        if self._failed is None:
            self._finish_file()
        else:
            try:
                self._stream.close()
            except OSError:
                pass  # already failing; the metadata below is what the chunks on disk hold
        self._guard_metadata()

    def _guard_metadata(self) -> None:
        try:
            (self.path / 'metadata.yaml').write_text(
                yaml.safe_dump(self.metadata(), sort_keys=False)
            )
        except OSError as error:
            raise BagIOError(
                f'writing {self.path / "metadata.yaml"}: {error.strerror or error}'
            ) from error
        if self._failed is not None:
            raise self._failed

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def local_time_stamp() -> str:
    """Return a time stamp for bag names, evaluated when called: ``YYYY_MM_DD-HH_MM_SS``."""
    return datetime.datetime.now().strftime('%Y_%m_%d-%H_%M_%S')


def default_bag_path(folder: Path = Path('bags')) -> Path:
    """``<folder>/ftde_<local time>``, unique within the folder."""
    base = Path(folder) / f'ftde_{local_time_stamp()}'
    candidate, suffix = base, 1
    while candidate.exists():
        candidate = Path(f'{base}_{suffix}')
        suffix += 1
    return candidate
