# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Reading a bag: its files, its messages and its topics' types.

:func:`bag_files` lists the MCAP files of a bag folder (or takes one file), each checked to
start with the MCAP magic before it is read; :func:`read_messages` yields the messages and
:func:`topic_types` reads the types from the files' summaries.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader

from .errors import BagFormatError, BagIOError

#: the 8 bytes every MCAP file starts (and ends) with
MCAP_MAGIC = b'\x89MCAP0\r\n'


def bag_files(path: Path) -> List[Path]:
    """List the MCAP files of a bag: in ``metadata.yaml`` order, else by index; or the file itself.

    Raises:
        BagIOError: nothing at ``path``.
        BagFormatError: a folder without ``.mcap`` files.
    """
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise BagIOError(f'no bag at {path}')
    metadata = path / 'metadata.yaml'
    if metadata.is_file():
        try:
            info = yaml.safe_load(metadata.read_text())['rosbag2_bagfile_information']
            files = [path / name for name in info['relative_file_paths']]
            if all(f.is_file() for f in files):
                return files
        except (yaml.YAMLError, KeyError, TypeError):
            pass  # fall back to the files present
    files = sorted(path.glob('*.mcap'), key=lambda p: (len(p.stem), p.stem))
    if not files:
        raise BagFormatError(f'no .mcap file in {path}')
    return files


def _open_mcap(file: Path):
    """Open ``file`` for reading after checking that it starts as an MCAP file does."""
    try:
        stream = open(file, 'rb')
    except OSError as error:
        raise BagIOError(f'cannot read {file}: {error.strerror or error}') from error
    try:
        magic = stream.read(len(MCAP_MAGIC))
        stream.seek(0)
    except OSError as error:
        stream.close()
        raise BagIOError(f'cannot read {file}: {error.strerror or error}') from error
    if magic != MCAP_MAGIC:
        stream.close()
        raise BagFormatError(f'{file} is not an MCAP file (it does not start with the MCAP magic)')
    return stream


def read_messages(
    path: Path, topics: Optional[List[str]] = None
) -> Iterator[Tuple[str, str, int, bytes]]:
    """Yield ``(topic, type name, log time ns, CDR bytes)``, in log-time order within each file.

    Raises:
        BagIOError: no bag at ``path``, or a file cannot be read.
        BagFormatError: a file is not MCAP, or is truncated or damaged.
    """
    for file in bag_files(path):
        with _open_mcap(file) as stream:
            try:
                reader = make_reader(stream)
                for schema, channel, message in reader.iter_messages(
                    topics=topics, log_time_order=True
                ):
                    if schema is None:  # schemaless channel: not written by rosbag2
                        raise BagFormatError(f'{file}: topic {channel.topic!r} has no schema')
                    yield channel.topic, schema.name, message.log_time, message.data
            except OSError as error:
                raise BagIOError(f'cannot read {file}: {error.strerror or error}') from error
            except (
                McapError,
                ValueError,
                EOFError,
                struct.error,
            ) as error:  # a truncated or damaged file
                raise BagFormatError(
                    f'{file} is not a complete MCAP file ({type(error).__name__}: {error}); '
                    f'try `ftde bag recover`'
                ) from error


def topic_types(path: Path) -> Dict[str, str]:
    """Map each topic with messages in the bag to its type name ``pkg/msg/Type``.

    Read from the summary of each MCAP file (channels, schemas and message counts), without
    reading the messages; a file without a summary (a recorder killed before closing it) is
    read through instead.

    Raises:
        BagIOError: no bag at ``path``, or a file cannot be read.
        BagFormatError: a file is not MCAP, or is truncated or damaged, or a topic has no schema.
    """
    types: Dict[str, str] = {}
    for file in bag_files(path):
        with _open_mcap(file) as stream:
            try:
                summary = make_reader(stream).get_summary()
            except OSError as error:
                raise BagIOError(f'cannot read {file}: {error.strerror or error}') from error
            except (McapError, ValueError, EOFError, struct.error):
                summary = None  # no footer: the file was not closed
        if summary is None or summary.statistics is None:
            for topic, type_name, _log_time, _data in read_messages(file):
                types.setdefault(topic, type_name)
            continue
        counts = summary.statistics.channel_message_counts
        for channel_id, channel in sorted(summary.channels.items()):
            if not counts.get(channel_id):
                continue
            schema = summary.schemas.get(channel.schema_id)
            if schema is None:  # schemaless channel: not written by rosbag2
                raise BagFormatError(f'{file}: topic {channel.topic!r} has no schema')
            types.setdefault(channel.topic, schema.name)
    return types
