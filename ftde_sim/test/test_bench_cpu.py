# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Reading another process's CPU time (ftde_sim.bench.cpu): /proc's format, the clock, errors."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from ftde_sim.bench.cpu import CpuReadError, ProcessCpu, process_clock_id, stat_cpu_ticks

#: a /proc/<pid>/stat line whose command name holds spaces and parentheses; utime 250, stime 30
STAT = (
    '4242 (bench (echo) x) S 1 4242 4242 0 -1 4194560 1875 0 0 0 250 30 0 0 20 0 9 0 '
    '123456 987654321 12345 18446744073709551615 1 1 0 0 0 0 0 4096 0 0 0 17 1 0 0 0 0 0'
)


def test_utime_and_stime_are_counted_from_the_last_parenthesis():
    assert stat_cpu_ticks(STAT) == 280


@pytest.mark.parametrize(
    'text', ['', '4242 (echo S 1 2', '4242 (echo) S 1 2 3', STAT.replace(' 250 ', ' x ')]
)
def test_a_line_that_is_not_procs_is_refused(text):
    with pytest.raises(CpuReadError):
        stat_cpu_ticks(text)


def test_without_the_clock_the_stat_file_is_read_in_clock_ticks(tmp_path):
    (tmp_path / '4242').mkdir()
    (tmp_path / '4242' / 'stat').write_text(STAT + '\n')
    cpu = ProcessCpu(4242, proc=tmp_path, use_clock=False)
    assert cpu.source == 'proc_stat'
    assert cpu.seconds() == pytest.approx(280 * cpu.resolution_s)
    assert cpu.resolution_s == pytest.approx(1.0 / os.sysconf('SC_CLK_TCK'))


def test_a_process_that_has_exited_cannot_be_read(tmp_path):
    child = subprocess.Popen(['true'])
    child.wait()  # reaped: neither its clock nor its /proc entry is left
    with pytest.raises(CpuReadError):
        ProcessCpu(child.pid)
    with pytest.raises(CpuReadError):
        ProcessCpu(child.pid, proc=tmp_path, use_clock=False)


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason="Linux's process CPU clocks")
def test_the_clock_reads_what_another_process_says_it_used():
    # the child burns CPU until its own process_time() (CLOCK_PROCESS_CPUTIME_ID) says 0.2 s,
    # prints it and sleeps; read from outside, its process clock must say the same
    script = (
        'import time, sys\n'
        'while time.process_time() < 0.2: pass\n'
        'print(time.process_time(), flush=True)\n'
        'time.sleep(30)\n'
    )
    child = subprocess.Popen(['python3', '-c', script], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None
        own = float(child.stdout.readline())
        cpu = ProcessCpu(child.pid)
        assert cpu.source == 'clock'
        assert cpu.seconds() == pytest.approx(own, abs=0.01)
        assert process_clock_id(child.pid) < 0  # the kernel's encoding: ~pid in the high bits
    finally:
        child.kill()
        child.wait()
