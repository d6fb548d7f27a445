# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Recovering a bag that was not closed (a SIGKILL, a power cut): :func:`recover`."""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Dict, Optional, Tuple

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

from .reader import _open_mcap, bag_files
from .writer import BagWriter


def recover(path: Path, out: Optional[Path] = None) -> Tuple[Path, int]:
    """Rewrite a damaged bag (e.g. after SIGKILL) into a clean one with ``metadata.yaml``.

    Every message in a complete chunk (or un-chunked record) is kept; a truncated tail is dropped.

    Returns:
        (path of the clean bag, number of messages recovered).

    Raises:
        BagFormatError: a file of the bag is not MCAP at all (nothing is written then).
        BagIOError: no bag at ``path``, ``out`` exists, or writing it failed.
    """
    path = Path(path)
    out = Path(out) if out is not None else path.with_name(path.name + '_recovered')
    files = bag_files(path)
    for file in files:  # refuse what is not a bag before creating anything
        _open_mcap(file).close()
    writer = BagWriter(out)
    count = 0
    try:
        for file in files:
            schemas: Dict[int, Schema] = {}
            channels: Dict[int, Channel] = {}
            with _open_mcap(file) as stream:
                try:
                    for record in StreamReader(stream, skip_magic=False, emit_chunks=False).records:
                        if isinstance(record, Schema):
                            schemas[record.id] = record
                        elif isinstance(record, Channel):
                            channels[record.id] = record
                        elif isinstance(record, Message) and record.channel_id in channels:
                            channel = channels[record.channel_id]
                            writer.add_topic(
                                channel.topic,
                                schemas[channel.schema_id].name,
                                channel.metadata.get('offered_qos_profiles'),
                            )
                            writer.write(channel.topic, record.data, record.log_time)
                            count += 1
                except (McapError, EOFError, ValueError, KeyError, struct.error):
                    pass  # the truncated tail: everything before it is kept
    finally:
        writer.close()
    return out, count
