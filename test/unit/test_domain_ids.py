"""Per-run ROS domain ids: two runs on one machine never hold the same id, and the lock files
that say so follow no symlink, truncate nothing, live in a folder of the user's own and are
removed when the run ends (issue 13). The lock is plain POSIX: ``laser_station.ros.domain_lock``
imports nothing of ROS (issue 20)."""

import os
from pathlib import Path
import re
import subprocess
import sys

import pytest

from laser_station.ros import domain_lock
from laser_station.ros.errors import RunError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def locks(tmp_path, monkeypatch):
    folder = tmp_path / "locks"
    monkeypatch.setattr(domain_lock, "LOCK_DIR", folder)
    return folder


def test_claimed_ids_are_distinct_while_held_and_their_files_go_with_them(locks):
    held = [domain_lock.claim_domain_id() for _ in range(5)]
    ids = [d for d, _ in held]
    assert len(set(ids)) == 5 and all(1 <= d <= 101 for d in ids)
    assert oct(locks.stat().st_mode & 0o777) == oct(0o700)
    assert (locks / f"{ids[0]}.lock").read_text() == f"{os.getpid()}\n"  # the holder's pid
    for _, lock in held:
        lock.close()
        lock.close()  # twice is harmless
    assert list(locks.iterdir()) == []  # removed at the end: nothing accumulates
    again, lock = domain_lock.claim_domain_id(ids[0])
    assert again == ids[0]  # released ids are free again
    lock.close()


def test_a_held_id_is_refused_with_the_holders_pid(locks):
    d, lock = domain_lock.claim_domain_id(42)
    assert d == 42
    with pytest.raises(domain_lock.DomainTakenError, match=rf"ROS domain id 42 .* \(pid "
                                                       rf"{os.getpid()}\)") as info:
        domain_lock.claim_domain_id(42)
    assert len(str(info.value)) <= 300
    lock.close()
    d, lock = domain_lock.claim_domain_id(42)
    lock.close()


def test_the_lock_files_of_killed_runs_are_removed_by_the_next_claim(locks):
    locks.mkdir(mode=0o700)
    for d in (41, 42):
        (locks / f"{d}.lock").write_text("999999999\n")  # no one holds their locks
    d, lock = domain_lock.claim_domain_id(42)
    assert (locks / "42.lock").read_text() == f"{os.getpid()}\n"
    assert not (locks / "41.lock").exists()
    held, other = domain_lock.claim_domain_id(43)
    assert (locks / "42.lock").exists()  # a held one stays
    for lk in (lock, other):
        lk.close()
    assert list(locks.iterdir()) == []


def test_a_symlinked_lock_file_is_not_followed_and_its_target_kept(locks, tmp_path):
    locks.mkdir(mode=0o700)
    target = tmp_path / "precious.txt"
    target.write_text("keep me\n")
    (locks / "42.lock").symlink_to(target)
    with pytest.raises(RunError, match="42.lock.*symlink"):
        domain_lock.claim_domain_id(42)
    assert target.read_text() == "keep me\n"  # not truncated, not written


@pytest.mark.parametrize("case", ["symlink", "not ours", "open to others", "a file"])
def test_a_lock_folder_that_is_not_ours_alone_is_refused_in_one_line(locks, tmp_path, case):
    if case == "symlink":
        real = tmp_path / "real"
        real.mkdir(mode=0o700)
        locks.symlink_to(real)
        fragment = "is a symlink or not a folder"
    elif case == "not ours":
        if os.geteuid() != 0:
            pytest.skip("needs root to give a folder away")
        locks.mkdir(mode=0o700)
        os.chown(locks, 12345, 12345)
        fragment = "belongs to uid 12345"
    elif case == "open to others":
        locks.mkdir()
        locks.chmod(0o777)
        fragment = "open to other users (mode 777)"
    else:
        locks.write_text("")
        fragment = "is a symlink or not a folder"
    with pytest.raises(RunError, match=re.escape(fragment)) as info:
        domain_lock.claim_domain_id()
    assert "\n" not in str(info.value) and len(str(info.value)) <= 300
    if case == "symlink":
        assert list((tmp_path / "real").iterdir()) == []


# Each process claims id 42 over and over (waiting when it is taken); while it holds the id it
# creates a marker file that only one holder at a time may create (O_EXCL), and removes it
# before it releases. The holders remove the lock file while others are about to lock it: a
# claimer that locked a removed file and took it for the id would create the marker twice.
RACE = """
import os, sys, time
from pathlib import Path
from laser_station.ros import domain_lock
domain_lock.LOCK_DIR = Path(sys.argv[1])
marker, rounds, got = Path(sys.argv[2]), int(sys.argv[3]), 0
while got < rounds:
    try:
        d, lock = domain_lock.claim_domain_id(42)
    except domain_lock.DomainTakenError:
        continue
    fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)  # FileExistsError: two holders
    os.close(fd)
    os.unlink(marker)
    lock.close()
    got += 1
print("ok", got)
"""


def test_removing_lock_files_never_lets_two_runs_hold_one_id(locks, tmp_path):
    script = tmp_path / "race.py"
    script.write_text(RACE)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([sys.executable, str(script), str(locks),
                               str(tmp_path / "holder"), "300"], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(4)]
    for p in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0 and out.split() == ["ok", "300"], err[-2000:]
    assert list(locks.iterdir()) == []


def test_the_domain_lock_imports_nothing_of_ros():
    """The lock (and its errors) load without rclpy or a message package: a tool that only
    claims ids, or a test of them, needs no ROS."""
    code = ("import sys; from laser_station.ros import domain_lock, errors; "
            "ros = sorted(m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rcl_interfaces',"
            " 'std_msgs', 'nav_msgs', 'geometry_msgs') or m.endswith('_msgs')); print(ros)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout
