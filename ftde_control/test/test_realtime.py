# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""SCHED_FIFO for every thread of a process: what is set, what a refusal leaves behind."""

import os
import subprocess
import sys
import textwrap

import pytest

from ftde_control import realtime
from ftde_control.realtime import MAX_PRIORITY, RealtimeError, set_fifo_priority


@pytest.mark.parametrize('priority', [0, -1, MAX_PRIORITY + 1])
def test_a_priority_out_of_range_is_a_value_error(priority):
    with pytest.raises(ValueError, match='1 to 99'):
        set_fifo_priority(priority)


def test_a_refusal_puts_the_threads_already_changed_back(monkeypatch, tmp_path):
    tasks = tmp_path / 'task'
    for tid in (11, 12, 13):
        (tasks / str(tid)).mkdir(parents=True)
    calls = []

    def sched_setscheduler(tid, policy, param):
        calls.append((tid, policy, param.sched_priority))
        if tid == 12 and policy == os.SCHED_FIFO:
            raise PermissionError(1, 'Operation not permitted')

    monkeypatch.setattr(realtime, 'Path', lambda _path: tasks)
    monkeypatch.setattr(realtime.os, 'sched_setscheduler', sched_setscheduler)
    with pytest.raises(RealtimeError, match='priority 40 refused: Operation not permitted'):
        set_fifo_priority(40)
    # 11 was changed, 12 refused, 13 never tried; 11 is back at normal scheduling
    assert calls == [(11, os.SCHED_FIFO, 40), (12, os.SCHED_FIFO, 40), (11, os.SCHED_OTHER, 0)]


def test_a_thread_that_ended_meanwhile_is_skipped(monkeypatch, tmp_path):
    tasks = tmp_path / 'task'
    for tid in (21, 22):
        (tasks / str(tid)).mkdir(parents=True)

    def sched_setscheduler(tid, _policy, _param):
        if tid == 21:
            raise ProcessLookupError(3, 'No such process')

    monkeypatch.setattr(realtime, 'Path', lambda _path: tasks)
    monkeypatch.setattr(realtime.os, 'sched_setscheduler', sched_setscheduler)
    assert set_fifo_priority(10) == 1


def test_every_thread_of_the_process_and_every_later_one_runs_at_sched_fifo():
    """In a child process: this test's own process must not become realtime."""
    script = textwrap.dedent(
        """
        import os, threading
        from ftde_control.realtime import RealtimeError, set_fifo_priority
        threading.Thread(target=threading.Event().wait, args=(5,), daemon=True).start()
        try:
            changed = set_fifo_priority(1)
        except RealtimeError as error:
            print('refused', error)
            raise SystemExit(0)
        later = threading.Thread(target=threading.Event().wait, args=(5,), daemon=True)
        later.start()
        tids = [int(t) for t in os.listdir('/proc/self/task')]
        policies = {os.sched_getscheduler(t) for t in tids}
        print('changed', changed, 'threads', len(tids), 'fifo', policies == {os.SCHED_FIFO})
        """
    )
    run = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    if run.stdout.startswith('refused'):
        pytest.skip(f'this machine refuses SCHED_FIFO to this user: {run.stdout.strip()}')
    # every thread there was was changed (the main one, the test's, any a library made); the
    # one started after it inherited SCHED_FIFO
    words = run.stdout.split()
    assert words[0::2] == ['changed', 'threads', 'fifo'], run.stdout
    changed, threads, fifo = words[1::2]
    assert int(changed) >= 2 and int(threads) == int(changed) + 1 and fifo == 'True', run.stdout
