"""Files written whole or not at all: a temporary file beside the name, renamed onto it.

A disk that fills while a command writes (or a folder made read-only meanwhile) must not
leave a half-written ``timeseries.csv`` or ``results.csv`` where a reader takes it for the
whole one. Every result file is written to a temporary name in the same folder and renamed
onto its name once complete (``rename(2)`` within one file system is atomic: a reader sees
the old file or the new one); on any failure the temporary file is removed and the old file,
if there was one, is left as it was.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
import tempfile
from typing import Iterator


@contextlib.contextmanager
def replaced(path) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed onto ``path`` when the block ends.

    Write the file's content to the yielded path; when the block ends without an exception
    the file gets the mode ``path`` had (or a new file's: 0o666 less the umask) and replaces
    ``path``. If the block raises, the temporary file is removed and the exception goes on.

    Parameters
    ----------
    path : str or Path
        The file's name.

    Yields
    ------
    Path
        ``.NAME.XXXXXXXX.part`` in the same folder (hidden, so a glob for ``*.csv`` does not
        find it while it is written).
    """
    path = Path(path)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    os.close(fd)
    part = Path(name)
    try:
        yield part
        os.chmod(part, mode_for(path))
        os.replace(part, path)
    except BaseException:
        part.unlink(missing_ok=True)
        raise


def mode_for(path: Path) -> int:
    """The permission bits ``path`` has, or those a new file gets (0o666 less the umask)."""
    try:
        return path.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def save_figure(fig, path, dpi: int = 110) -> None:
    """``fig.savefig`` of a PNG at ``dpi`` onto ``path`` through :func:`replaced`."""
    with replaced(path) as part:
        fig.savefig(part, dpi=dpi, format="png")
