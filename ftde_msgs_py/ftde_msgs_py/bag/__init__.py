# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""rosbag2-compatible MCAP bags: a folder with ``metadata.yaml`` and ``<name>_<i>.mcap`` files.

The layout follows rosbag2 (Jazzy, metadata version 9): MCAP profile ``ros2``, schemas
``pkg/msg/Type`` in encoding ``ros2msg`` holding the full definition text, channels in
``cdr`` with ``offered_qos_profiles`` metadata, and a ``rosbag2`` metadata record with
the serialized ``metadata.yaml``. Messages are the CDR bytes as they came off the wire.

Durability: chunks go to the file unbuffered (so after a SIGKILL every completed chunk is in
the file) and a thread of the writer's fsyncs each right after it is written, without holding
the writer up (so after a power cut too, but for the last fsync's time); :func:`recover`
rewrites such a bag (no summary, no ``metadata.yaml``) into a clean one. A chunk closes when it
holds ``chunk_size`` bytes or when it has been open ``max_chunk_duration_s`` seconds of *wall*
time (steady clock), whichever comes first: on the next :meth:`BagWriter.write`, or when the
owner calls :meth:`BagWriter.close_chunk_if_due` (the recorder does from a timer, so a quiet
topic does not hold data back). Wall time, not the messages' log time: what a crash loses is
what the process held in memory for so long, and log times may be simulated ones that run
faster than the wall clock, or stop.

Errors: every failure of this module is a :class:`BagError` (like ``mcap``'s ``McapError``:
one root, typed subclasses): :class:`BagArgumentError` (also a ``ValueError``) for a bad
argument, :class:`BagIOError` (also an ``OSError``) when the operating system refused or
failed, :class:`BagFormatError` for content that is not a usable rosbag2 MCAP bag.

The code: :mod:`.writer` (:class:`BagWriter`, the durable file it writes through,
:func:`default_bag_path`), :mod:`.reader` (:func:`bag_files`, :func:`read_messages`,
:func:`topic_types`), :mod:`.recovery` (:func:`recover`), :mod:`.metadata` (``metadata.yaml``
and the QoS text) and :mod:`.errors`. Every name is imported from here,
``ftde_msgs_py.bag``, as before the split.
"""

from .errors import BagArgumentError, BagError, BagFormatError, BagIOError
from .metadata import ROS_DISTRO, bag_metadata, qos_profiles_yaml
from .reader import MCAP_MAGIC, bag_files, read_messages, topic_types
from .recovery import recover
from .writer import COMPRESSIONS, BagWriter, default_bag_path, local_time_stamp

__all__ = [
    'COMPRESSIONS',
    'MCAP_MAGIC',
    'ROS_DISTRO',
    'BagArgumentError',
    'BagError',
    'BagFormatError',
    'BagIOError',
    'BagWriter',
    'bag_files',
    'bag_metadata',
    'default_bag_path',
    'local_time_stamp',
    'qos_profiles_yaml',
    'read_messages',
    'recover',
    'topic_types',
]
