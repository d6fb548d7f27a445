# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""``ftde tune-mbar``: TDE's M̄ found on the arm itself (docs/design.md, "Tuning M̄ on the arm").

:mod:`.search` is the search (pure numpy), :mod:`.param_file` writes the result into the
controller's parameter file (pure Python), :mod:`.live` runs the controller on the arm (rclpy)
and :mod:`.command` is the command line. Only :mod:`.live` imports rclpy, and only when run.
"""
