"""One ROS domain id per run on a machine: a lock file per claimed id (plain POSIX, no ROS).

Two runs on one domain would join each other's graph; ``claim_domain_id`` gives each run an
id no other laser_station run of this machine holds, and keeps it until the run closes its
:class:`DomainLock` (or its process ends, however it ends). ``LASER_STATION_LOCK_DIR`` moves
the lock folder.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path
import stat

from laser_station.ros.errors import RunError


class DomainTakenError(RunError):
    """The domain id asked for is held by another laser_station run on this machine."""


#: The folder of the domain lock files: this user's own (mode 0700), one a machine, whatever
#: TMPDIR says (two runs must find each other's locks). LASER_STATION_LOCK_DIR overrides it.
LOCK_DIR = Path(os.environ.get("LASER_STATION_LOCK_DIR",
                                    f"/tmp/laser_station_domains-{os.getuid()}"))
#: Ids claimed by this process so far: the next search starts past them, so that a run does
#: not take the id that the previous run of the same process (a study) has just left, whose
#: nodes may still be on the graph for a while if one was killed.
_claims = 0


def _open_lock_dir() -> int:
    """Open (and first create, mode 0700) the lock folder; return its descriptor.

    Refused (RunError) if it is a symlink, not a folder, not this user's, or open to others:
    a lock file there must be one no one else can plant or replace.
    """
    folder = LOCK_DIR
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.mkdir(folder, 0o700)
        except FileExistsError:
            pass
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError as exc:
        what = ("is a symlink or not a folder" if exc.errno in (errno.ELOOP, errno.ENOTDIR)
                else f"cannot be opened ({exc.strerror})")
        raise RunError(f"the domain lock folder {str(folder)[:120]} {what}: remove it, or set "
                       "LASER_STATION_LOCK_DIR to a folder of your own") from None
    st = os.fstat(fd)
    problem = None
    if st.st_uid != os.getuid():
        problem = f"belongs to uid {st.st_uid}, not to you (uid {os.getuid()})"
    elif st.st_mode & 0o077:
        problem = f"is open to other users (mode {stat.S_IMODE(st.st_mode):o}); chmod 700 it"
    if problem:
        os.close(fd)
        raise RunError(f"the domain lock folder {str(folder)[:120]} {problem}, or set "
                       "LASER_STATION_LOCK_DIR to a folder of your own")
    return fd


class DomainLock:
    """A claimed domain id: an exclusive ``flock`` on ``ID.lock`` in the lock folder, which
    holds the claimer's pid.

    The file is opened without following a symlink and without truncating it, and removed by
    :meth:`close` while the lock is still held. A claimer that locks a file and then finds
    that its name no longer leads to the inode it locked (the holder removed it in between)
    tries again, so that two runs never hold the same id through two files. The lock is
    released when the process ends, however it ends; the file of a killed run stays until the
    next claim removes it.
    """

    def __init__(self, domain_id: int, dir_fd: int, fd: int):
        self.domain_id, self._dir_fd, self._fd = domain_id, dir_fd, fd
        self._ino = os.fstat(fd).st_ino

    @property
    def name(self) -> str:
        return f"{self.domain_id}.lock"

    @property
    def path(self) -> Path:
        return LOCK_DIR / self.name

    def close(self) -> None:
        """Remove the lock file (only while holding its lock) and release the id."""
        if self._fd is None:
            return
        try:
            if os.stat(self.name, dir_fd=self._dir_fd, follow_symlinks=False).st_ino \
                    == self._ino:
                os.unlink(self.name, dir_fd=self._dir_fd)
        except OSError:
            pass  # gone already: nothing to remove
        finally:
            os.close(self._fd)
            os.close(self._dir_fd)
            self._fd = None


def _try_lock(domain_id: int, dir_fd: int):
    """Lock ``ID.lock``: a DomainLock, or the pid written in the file (0 if unknown) when
    another process holds it."""
    import fcntl
    name = f"{domain_id}.lock"
    while True:
        try:
            fd = os.open(name, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600,
                         dir_fd=dir_fd)
        except OSError as exc:
            raise RunError(f"domain lock file {str(LOCK_DIR / name)[:120]}: "
                           f"{exc.strerror}{' (a symlink)' if exc.errno == errno.ELOOP else ''}"
                           "; remove it") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
            os.close(fd)
            return int(holder) if holder.isdigit() else 0
        try:
            same = os.stat(name, dir_fd=dir_fd, follow_symlinks=False).st_ino \
                == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:  # removed (or replaced) by its holder before we locked it: again
            os.close(fd)
            continue
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:
            os.close(fd)
            raise RunError(f"domain lock file {str(LOCK_DIR / name)[:120]} is not a plain "
                           "file of its own (a hard link?); remove it")
        os.ftruncate(fd, 0)  # our own file now, under our lock
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        return DomainLock(domain_id, os.dup(dir_fd), fd)


def _sweep(dir_fd: int) -> None:
    """Remove the lock files that no process holds: those of runs that were killed (the
    same rule as :meth:`DomainLock.close`: removed only while locked)."""
    import fcntl
    for name in os.listdir(dir_fd):
        if not name.endswith(".lock"):
            continue
        try:
            fd = os.open(name, os.O_RDWR | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC,
                         dir_fd=dir_fd)
        except OSError:
            continue  # gone meanwhile, or not a file to touch
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            if os.stat(name, dir_fd=dir_fd, follow_symlinks=False).st_ino == \
                    os.fstat(fd).st_ino:
                os.unlink(name, dir_fd=dir_fd)
        except OSError:
            pass  # held: a run's; or removed by someone else holding it
        finally:
            os.close(fd)


def claim_domain_id(preferred: int | None = None):
    """Claim a ROS domain id no other laser_station run on this machine holds.

    Returns (domain_id, lock): the :class:`DomainLock` must stay open for the run; close it
    at the end (it removes its file). The files of killed runs are removed first. Ids 1..101
    are searched, starting at a pid-derived one (Fast DDS's port mapping on Linux stays valid
    up to 101) past those this process claimed before; a ``preferred`` id is claimed as given,
    and :class:`DomainTakenError` (naming the holder's pid) if another run holds it.
    """
    global _claims
    dir_fd = _open_lock_dir()
    try:
        _sweep(dir_fd)
        if preferred is not None:
            candidates = [preferred]
        else:
            start = os.getpid() + _claims
            candidates = [1 + (start + k) % 101 for k in range(101)]
        for domain_id in candidates:
            got = _try_lock(domain_id, dir_fd)
            if isinstance(got, DomainLock):
                _claims += 1
                return domain_id, got
            if preferred is not None:
                pid = f" (pid {got})" if got else ""
                raise DomainTakenError(f"ROS domain id {domain_id} is held by another "
                                       f"laser_station run on this machine{pid}; give another "
                                       "--domain-id, or none (a free one is picked)")
    finally:
        os.close(dir_fd)
    raise RunError("no free ROS domain id in 1..101: too many runs on this machine")
