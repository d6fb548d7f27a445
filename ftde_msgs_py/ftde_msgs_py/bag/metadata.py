# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The rosbag2 metadata a bag carries: ``metadata.yaml`` and the QoS text of a topic.

:func:`bag_metadata` builds the ``rosbag2_bagfile_information`` mapping (metadata version 9)
that :class:`~.writer.BagWriter` writes to ``metadata.yaml`` and into each MCAP file's
``rosbag2`` metadata record; :func:`qos_profiles_yaml` is the ``offered_qos_profiles`` text of
a channel.
"""

from __future__ import annotations

import yaml

ROS_DISTRO = 'jazzy'


def qos_profiles_yaml(
    reliability: str = 'reliable', depth: int = 10, history: str = 'keep_last'
) -> str:
    """Return the ``offered_qos_profiles`` text rosbag2 stores for a publisher (one profile)."""
    infinite = {'sec': 9223372036, 'nsec': 854775807}
    profile = {
        'history': history,
        'depth': depth,
        'reliability': reliability,
        'durability': 'volatile',
        'deadline': infinite,
        'lifespan': infinite,
        'liveliness': 'automatic',
        'liveliness_lease_duration': infinite,
        'avoid_ros_namespace_conventions': False,
    }
    return yaml.safe_dump([profile], sort_keys=False)


def bag_metadata(topics, files) -> dict:
    """Build ``rosbag2_bagfile_information`` for topics and files.

    Args:
        topics: objects with ``name``, ``type``, ``qos`` and ``count``.
        files: objects with ``name``, ``count``, ``start_ns`` and ``end_ns``.
    """
    starts = [f.start_ns for f in files if f.start_ns is not None]
    ends = [f.end_ns for f in files if f.end_ns is not None]
    start = min(starts) if starts else 0
    duration = (max(ends) - start) if ends else 0
    return {
        'rosbag2_bagfile_information': {
            'version': 9,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(t.count for t in topics),
            'topics_with_message_count': [
                {
                    'topic_metadata': {
                        'name': t.name,
                        'type': t.type,
                        'serialization_format': 'cdr',
                        'offered_qos_profiles': t.qos,
                        'type_description_hash': '',
                    },
                    'message_count': t.count,
                }
                for t in topics
            ],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [f.name for f in files],
            'files': [
                {
                    'path': f.name,
                    'starting_time': {'nanoseconds_since_epoch': f.start_ns or 0},
                    'duration': {'nanoseconds': (f.end_ns or 0) - (f.start_ns or 0)},
                    'message_count': f.count,
                }
                for f in files
            ],
            'custom_data': {},
            'ros_distro': ROS_DISTRO,
        }
    }
