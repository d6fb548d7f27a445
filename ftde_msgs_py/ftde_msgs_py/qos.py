# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""QoS profiles of ftde's topics, and why: nothing a recorder has not acknowledged is lost.

Everything that feeds a recording is RELIABLE: a lost message would stall a lockstep loop,
and a real driver's joint_state_broadcaster offers RELIABLE too. Reliability alone does not
keep data, the writer's *history* does: a RELIABLE writer re-sends only what its history still
holds, so a reader that stalls (a recorder swapped out, or stopped with SIGSTOP) loses every
sample the writer dropped from its history before the reader acknowledged it. Measured with
rmw_fastrtps (Fast DDS 2.14) on one machine, a reader stopped while a writer published at
1 kHz:

* KEEP_LAST(10) loses what exceeds the shared-memory transport's queue (~500 samples): a 2 s
  stall lost 1490 of 3000. ``make demo`` lost 143 samples per topic in a 233 ms recorder stall.
* KEEP_ALL loses nothing, but Fast DDS caps its history at 5000 samples (its default resource
  limits); past that ``publish()`` blocks for 100 ms (``max_blocking_time``) and then raises
  ``RCLError: cannot publish data``. A reader killed with SIGKILL counts as a stalled one until
  its participant's lease runs out (~20 s): a KEEP_ALL writer is held up that long.
* KEEP_LAST(depth) with a deep history never blocks and loses nothing of a stall shorter than
  ``depth`` samples (10 000: 10 s at 1 kHz lost nothing of a 6 s stall); beyond, the oldest go.

Hence two kinds of writers. Those that may wait — the simulator in lockstep
(:data:`STATE_QOS`, :data:`CLOCK_QOS`) — are KEEP_ALL and publish with
:func:`publish_waiting`: a stalled recorder slows the loop instead of losing data, for as long
as it stalls. Those that must never wait for a reader — the controller, which may drive a real
arm, the player, and an arm on its own clock (arm_sim in realtime mode, driver_arm; a real
driver does not wait either) — keep :data:`REPAIR_DEPTH` samples (:data:`COMMAND_QOS`,
:data:`CONTROLLER_STATE_QOS`, :data:`PLAYBACK_QOS`, :data:`LIVE_STATE_QOS`). A realtime arm
that waited stalled for seconds when a 20 kHz command flood held up a reader of its states.
In lockstep the controller publishes one command and one state per
simulated step, so its backlog toward a stalled recorder is the simulator's, which the
simulator's KEEP_ALL history bounds at 5000: the controller loses nothing either.

Readers: the recorder's (:data:`RECORDER_QOS`) is KEEP_ALL, so that a recorder whose Python
thread falls behind its DDS threads acknowledges nothing it has not queued, and the writer
keeps the rest. The controller needs only the newest joint state, and an arm on its own clock
only the newest command (:data:`FEEDBACK_QOS`, depth 1): a KEEP_LAST reader acknowledges what
it overwrites, so it never holds a writer back, and a flood leaves no backlog of stale
messages behind it. (BEST_EFFORT was tried for both, when a restarted arm_sim got the
commands late or never in 1 restart in 8; but under a 20 kHz flood the BEST_EFFORT reader's
process grew by 2 MB/s, the controller's under a BEST_EFFORT flood, arm_sim's under a RELIABLE
one, against < 1 MB in 30 s with RELIABLE readers. That restart failure was mostly the
test's own observer, which rescanned all it had received at every message and took a core
from the processes under test; with it fixed, RELIABLE readers tracked in 14 restarts of 14
under one controller (UDPv4 alone, beside two CPU hogs) and in 63 test restarts of 64. In
the one left the restarted arm got nothing, start after start, from the controller's matched
KEEP_LAST(10 000) writer; ``benchmarks/dds_restart_repro.py`` shows this with plain rclpy,
more often the deeper the writer (none in 40 restarts at depth 1000, 15 of 80 at 10 000), and
a new writer delivering at once, which the controller now creates when the arm applies nothing
of a start: the README's Safety section.) A lockstep arm takes every
command (one per step: :data:`COMMAND_QOS`). rclpy's time source subscribes /clock
BEST_EFFORT, depth 1, which a RELIABLE writer serves and which acknowledges nothing either.
"""

from typing import Any, Callable

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: samples a writer that must never wait keeps for a reader that has not acknowledged them
REPAIR_DEPTH = 10_000


def _keep_all() -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def _keep_last(depth: int) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


#: /joint_states and ground truth as the simulator publishes them: waits for slow readers
STATE_QOS = _keep_all()
#: /clock as the simulator publishes it: waits for slow readers
CLOCK_QOS = _keep_all()
#: /effort_controller/commands as the controller publishes them (and a recorder reads them)
COMMAND_QOS = _keep_last(REPAIR_DEPTH)
#: ~/state of the controller: never waits, keeps REPAIR_DEPTH samples
CONTROLLER_STATE_QOS = _keep_last(REPAIR_DEPTH)
#: the controller's /joint_states and a realtime arm's commands: only the newest matters
FEEDBACK_QOS = _keep_last(1)
#: /joint_states, /clock and ground truth of an arm on its own clock: never waits
LIVE_STATE_QOS = _keep_last(REPAIR_DEPTH)
#: what the recorder subscribes with: acknowledges only what it has queued
RECORDER_QOS = _keep_all()
#: what the player publishes a bag with: never waits, keeps REPAIR_DEPTH samples
PLAYBACK_QOS = _keep_last(REPAIR_DEPTH)
#: /diagnostics: what diagnostic_updater publishes with (the default, reliable, depth 10)
DIAGNOSTICS_QOS = _keep_last(10)
#: ~/reference: trajectories are rare and each one matters, so reliable
REFERENCE_QOS = _keep_last(10)


def publish_waiting(
    publisher: Publisher, msg: Any, keep_waiting: Callable[[], bool], on_wait=None
) -> None:
    """Publish ``msg`` on a KEEP_ALL writer, waiting while a reader holds its history full.

    Fast DDS gives up a ``publish()`` after 100 ms with a full KEEP_ALL history (see above);
    this tries again while ``keep_waiting()`` (e.g. the context is still valid), calling
    ``on_wait()`` before each new try.

    Raises:
        RCLError: publishing failed and ``keep_waiting()`` is false.
    """
    while True:
        try:
            publisher.publish(msg)
            return
        except _rclpy.RCLError:
            if not keep_waiting():
                raise
            if on_wait is not None:
                on_wait()
