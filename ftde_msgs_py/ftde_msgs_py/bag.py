"""rosbag2-compatible MCAP bags: a folder with ``metadata.yaml`` and ``<name>_0.mcap``.

The layout follows rosbag2 (Jazzy, metadata version 9): MCAP profile ``ros2``, schemas
``pkg/msg/Type`` in encoding ``ros2msg`` holding the full definition text, channels in
``cdr`` with ``offered_qos_profiles`` metadata, and a ``rosbag2`` metadata record with
the serialized ``metadata.yaml``. Messages are the CDR bytes as they came off the wire.
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple

import yaml
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from .msgdefs import message_definition

ROS_DISTRO = 'jazzy'


class BagError(OSError):
    """A bag cannot be written or read."""


def qos_profiles_yaml(reliability: str = 'reliable', depth: int = 10) -> str:
    """The ``offered_qos_profiles`` text rosbag2 stores for a publisher (one profile)."""
    profile = {
        'history': 'keep_last', 'depth': depth, 'reliability': reliability, 'durability': 'volatile',
        'deadline': {'sec': 9223372036, 'nsec': 854775807}, 'lifespan': {'sec': 9223372036, 'nsec': 854775807},
        'liveliness': 'automatic', 'liveliness_lease_duration': {'sec': 9223372036, 'nsec': 854775807},
        'avoid_ros_namespace_conventions': False,
    }
    return yaml.safe_dump([profile], sort_keys=False)


@dataclass
class _Topic:
    name: str
    type: str
    channel_id: int
    qos: str
    count: int = 0


@dataclass
class BagWriter:
    """Writes one rosbag2 MCAP bag; use as a context manager or call :meth:`close`.

    Args:
        path: the bag folder to create (must not exist yet).
        compression: ``'zstd'``, ``'lz4'`` or ``'none'`` chunk compression.
        chunk_size: bytes per chunk; a crash loses at most the chunk being written.
    """

    path: Path
    compression: str = 'zstd'
    chunk_size: int = 1 << 20
    _topics: Dict[str, _Topic] = field(default_factory=dict, init=False)
    _schemas: Dict[str, int] = field(default_factory=dict, init=False)
    _start_ns: Optional[int] = field(default=None, init=False)
    _end_ns: Optional[int] = field(default=None, init=False)

    def __post_init__(self) -> None:
        self.path = Path(self.path)
        compressions = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4, 'none': CompressionType.NONE}
        if self.compression not in compressions:
            raise BagError(f'compression must be one of {sorted(compressions)}, got {self.compression!r}')
        if self.path.exists():
            raise BagError(f'bag folder {self.path} already exists')
        try:
            self.path.mkdir(parents=True)
            self._file_name = f'{self.path.name}_0.mcap'
            self._stream = open(self.path / self._file_name, 'wb')
        except OSError as error:
            raise BagError(f'cannot create bag {self.path}: {error.strerror or error}') from error
        self._writer = Writer(self._stream, chunk_size=self.chunk_size, compression=compressions[self.compression])
        self._writer.start(profile='ros2', library='ftde_msgs_py')
        self._closed = False

    def add_topic(self, name: str, type_name: str, qos: Optional[str] = None) -> None:
        """Declare a topic of type ``pkg/msg/Type`` before writing to it."""
        if name in self._topics:
            return
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            schema_id = self._writer.register_schema(type_name, 'ros2msg', message_definition(type_name).encode())
            self._schemas[type_name] = schema_id
        qos = qos_profiles_yaml() if qos is None else qos
        channel_id = self._writer.register_channel(name, 'cdr', schema_id, {'offered_qos_profiles': qos})
        self._topics[name] = _Topic(name, type_name, channel_id, qos)

    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Append one CDR-serialized message received at ``log_time_ns`` (ns since the epoch or sim start)."""
        entry = self._topics[topic]
        try:
            self._writer.add_message(entry.channel_id, log_time_ns, data, log_time_ns, sequence=entry.count)
        except OSError as error:
            raise BagError(f'writing {self.path}: {error.strerror or error}') from error
        entry.count += 1
        self._start_ns = log_time_ns if self._start_ns is None else min(self._start_ns, log_time_ns)
        self._end_ns = log_time_ns if self._end_ns is None else max(self._end_ns, log_time_ns)

    def metadata(self) -> dict:
        """The ``rosbag2_bagfile_information`` mapping for what has been written so far."""
        start = self._start_ns or 0
        duration = (self._end_ns or 0) - start
        total = sum(t.count for t in self._topics.values())
        topics = [{'topic_metadata': {'name': t.name, 'type': t.type, 'serialization_format': 'cdr',
                                      'offered_qos_profiles': t.qos, 'type_description_hash': ''},
                   'message_count': t.count} for t in self._topics.values()]
        return {'rosbag2_bagfile_information': {
            'version': 9, 'storage_identifier': 'mcap', 'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start}, 'message_count': total,
            'topics_with_message_count': topics, 'compression_format': '', 'compression_mode': '',
            'relative_file_paths': [self._file_name],
            'files': [{'path': self._file_name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': total}],
            'custom_data': {}, 'ros_distro': ROS_DISTRO}}

    def close(self) -> None:
        """Finish the MCAP file (summary, metadata record) and write ``metadata.yaml``."""
        if self._closed:
            return
        self._closed = True
        text = yaml.safe_dump(self.metadata(), sort_keys=False)
        try:
            self._writer.add_metadata('rosbag2', {'serialized_metadata': text})
            self._writer.finish()
            self._stream.close()
            (self.path / 'metadata.yaml').write_text(text)
        except OSError as error:
            raise BagError(f'closing {self.path}: {error.strerror or error}') from error

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def bag_file(path: Path) -> Path:
    """The MCAP file of a bag folder (or the file itself)."""
    path = Path(path)
    if path.is_file():
        return path
    files = sorted(path.glob('*.mcap'))
    if not files:
        raise BagError(f'no .mcap file in {path}')
    return files[0]


def read_messages(path: Path, topics: Optional[List[str]] = None) -> Iterator[Tuple[str, str, int, bytes]]:
    """Yield ``(topic, type name, log time ns, CDR bytes)`` in log-time order."""
    with open(bag_file(path), 'rb') as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages(topics=topics, log_time_order=True):
            yield channel.topic, schema.name, message.log_time, message.data


def local_time_stamp() -> str:
    """A time stamp for bag names, evaluated when called: ``YYYY_MM_DD-HH_MM_SS``."""
    return datetime.datetime.now().strftime('%Y_%m_%d-%H_%M_%S')


def default_bag_path(folder: Path = Path('bags')) -> Path:
    """``<folder>/ftde_<timestamp>``, unique within the folder."""
    base = Path(folder) / f"ftde_{local_time_stamp()}"
    candidate, suffix = base, 1
    while candidate.exists():
        candidate = Path(f'{base}_{suffix}')
        suffix += 1
    return candidate


__all__ = ['BagError', 'BagWriter', 'bag_file', 'default_bag_path', 'qos_profiles_yaml', 'read_messages']
