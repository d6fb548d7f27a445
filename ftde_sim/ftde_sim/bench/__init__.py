# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde bench``: the speed figures of ftde, each measured side by side with what it compares.

* :mod:`.core`: ``Controller.step()`` per law at n = 2 and 7 (in this process);
* :mod:`.probe`: the controller node at 500 Hz, 1 kHz and 2 kHz against a probe, its state →
  command latency against the ``echo`` node's (the floor of the same path), and the realtime
  closed loop against ``driver_arm``;
* :mod:`.lockstep`: ``ftde demo``'s lockstep loop, simulated s per wall s;
* :mod:`.recorder`: the recorder's rate without a drop, bag reading and analysis speed;
* :mod:`.runner`: all of them in one run, the goals, the table and the JSON.
"""
