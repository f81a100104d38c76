"""Processes as /proc shows them (psutil is not installed): for tests that check that a
stopped command leaves nothing running."""

from pathlib import Path
import signal


def running(pid: int) -> bool:
    """``pid`` runs (a zombie, ended but not yet reaped, does not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rpartition(")")[2].split()[:1] != ["Z"]


def children(pid: int) -> list[int]:
    """The processes ``pid`` started (any of its threads)."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def descendants(pid: int) -> set[int]:
    """Its children, theirs, and so on."""
    out, todo = set(), [pid]
    while todo:
        kids = [k for k in children(todo.pop()) if k not in out]
        out.update(kids)
        todo += kids
    return out


def command_line(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def sigint_ignored(pid: int | str = "self") -> bool:
    """SIGINT is ignored by the process (/proc/PID/status SigIgn)."""
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("SigIgn:"):
                return bool(int(line.split()[1], 16) >> (signal.SIGINT - 1) & 1)
    return False
