# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""Domain claims: exclusive across processes, released on any exit, least recently used first."""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from ftde_msgs_py import domains
from ftde_msgs_py.domains import DomainClaimError, claim_domain_id


@pytest.fixture(autouse=True)
def private_lock_dir(tmp_path, monkeypatch):
    """Claim in a folder of the test's own, not among the real runs' claims."""
    monkeypatch.setenv(domains.LOCK_DIR_VARIABLE, str(tmp_path / 'locks'))
    return tmp_path / 'locks'


HOLDER = """
import sys, time
from ftde_msgs_py.domains import claim_domain_id
claim = claim_domain_id(candidates=[int(sys.argv[1])])
print('claimed', claim.domain_id, flush=True)
time.sleep(60)
"""


def _holder(domain_id):
    process = subprocess.Popen(
        [sys.executable, '-c', HOLDER, str(domain_id)], stdout=subprocess.PIPE, text=True
    )
    assert process.stdout.readline().split() == ['claimed', str(domain_id)]
    return process


def test_a_claimed_domain_is_not_given_twice_in_one_process():
    first = claim_domain_id(candidates=[5, 6])
    second = claim_domain_id(candidates=[5, 6])
    assert {first.domain_id, second.domain_id} == {5, 6}
    with pytest.raises(DomainClaimError, match='all 2 candidate ROS domains are claimed'):
        claim_domain_id(candidates=[5, 6])
    first.release()
    assert not first.held and claim_domain_id(candidates=[5, 6]).domain_id == first.domain_id


def test_a_claim_holds_across_processes_and_dies_with_its_holder():
    holder = _holder(7)
    try:
        with pytest.raises(DomainClaimError):
            claim_domain_id(candidates=[7])
        assert claim_domain_id(candidates=[7, 8]).domain_id == 8
    finally:
        holder.send_signal(signal.SIGKILL)  # no cleanup runs: the kernel drops the lock
        holder.wait(timeout=10)
    with claim_domain_id(candidates=[7]) as claim:
        assert claim.domain_id == 7 and claim.held
    assert not claim.held


def test_the_least_recently_claimed_domain_goes_first(private_lock_dir):
    order = []
    for _ in range(6):
        with claim_domain_id(candidates=[1, 2, 3]) as claim:
            order.append(claim.domain_id)
    assert sorted(order[:3]) == [1, 2, 3], order  # each once before any comes round again
    assert order[3:] == order[:3], order
    assert claim_domain_id(candidates=[1, 2, 3], exclude=[order[0]]).domain_id == order[1]


def test_the_default_candidates_are_the_documented_linux_range():
    assert list(domains.CLAIMABLE_DOMAINS) == list(range(1, 102))
    claims = [claim_domain_id() for _ in range(3)]
    assert len({claim.domain_id for claim in claims}) == 3
    assert all(1 <= claim.domain_id <= 101 for claim in claims)


def test_an_unusable_lock_folder_is_a_clear_error(tmp_path, monkeypatch):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    monkeypatch.setenv(domains.LOCK_DIR_VARIABLE, str(blocker / 'locks'))
    with pytest.raises(DomainClaimError, match='cannot create the domain lock folder'):
        claim_domain_id()


OTHER_USER = """
import importlib.util, sys
spec = importlib.util.spec_from_file_location('domains', sys.argv[1])
domains = importlib.util.module_from_spec(spec)
spec.loader.exec_module(domains)
print(*(domains.claim_domain_id(candidates=[5, 6]).domain_id for _ in range(2)))
"""


def _as_nobody():
    """Return the command prefix that runs a process as the user nobody, or why it cannot."""
    setpriv = shutil.which('setpriv')
    python = shutil.which('python3', path='/usr/bin:/bin')  # the venv's may be root's only
    if os.geteuid() != 0 or setpriv is None or python is None:
        return None, 'needs root, setpriv and a system python3 to run as another user'
    return [setpriv, '--reuid=65534', '--regid=65534', '--clear-groups', python], ''


def test_another_user_claims_through_the_lock_files_this_user_made(monkeypatch):
    """Found in review: a lock file opened for appending was another user's to open only."""
    prefix, reason = _as_nobody()
    if prefix is None:
        pytest.skip(reason)
    # a folder every user reaches (pytest's own are this user's only), removed afterwards
    folder = Path(tempfile.mkdtemp(prefix='ftde-test-locks-'))
    try:
        folder.chmod(0o1777)
        monkeypatch.setenv(domains.LOCK_DIR_VARIABLE, str(folder))
        with claim_domain_id(candidates=[5]):
            pass  # 5.lock now exists, this user's, mode 0644
        # the module as the other user can read it (this checkout may be this user's only)
        module = folder / 'domains.py'
        shutil.copy(domains.__file__, module)
        module.chmod(0o644)
        result = subprocess.run(
            [*prefix, '-c', OTHER_USER, str(module)],
            env={**os.environ, domains.LOCK_DIR_VARIABLE: str(folder)},
            capture_output=True,
            text=True,
            timeout=30,
            cwd='/',
        )
        assert result.returncode == 0, result.stderr
        assert sorted(result.stdout.split()) == ['5', '6']  # this user's file, and its own
        assert (folder / '6.lock').stat().st_uid == 65534
        with claim_domain_id(candidates=[6]) as claim:  # and back: the other user's file
            assert claim.domain_id == 6
    finally:
        shutil.rmtree(folder)
