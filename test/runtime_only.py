"""What requirements.txt installs, and a Python that can import nothing else.

The venv also holds the test tools (requirements-test.txt: pytest, hypothesis, skyfield, ...),
so a module of laser_station that imports one of them works here and fails on a machine set
up with ``pip install -r requirements.txt``. Two uses:

- imported by ``test/test_declared_dependencies.py``: the requirements, the distributions
  they install, the distributions an import name comes from;
- run as a script, ``python test/runtime_only.py ARGS...``: ``laser-station ARGS...`` with
  every module blocked whose distribution requirements.txt does not install (with their own
  dependencies, as installed here): the import fails as it would there.

Names are compared normalised (PEP 503: ``ros_rclpy`` = ``ros-rclpy``); import names go to
distributions through ``importlib.metadata.packages_distributions``.
"""

from __future__ import annotations

import functools
import importlib.metadata as md
from pathlib import Path
import re
import sys

from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
REQUIREMENTS = ROOT / "requirements.txt"
PACKAGE = "laser_station"
#: The ROS 2 wheels' meta distributions: their content is their dependencies.
ROS_META_PREFIX = "ros-jazzy-"
#: What the ROS wheels themselves are called (ros-rclpy, ros-nav-msgs, ...).
ROS_PREFIX = "ros-"


def normalise(name: str) -> str:
    """A distribution name as PEP 503 compares it."""
    return re.sub(r"[-_.]+", "-", name).lower()


def listed(path: Path = REQUIREMENTS) -> list[Requirement]:
    """The requirements a file lists (comments and ``-r`` lines left out)."""
    reqs = []
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line and not line.startswith("-"):
            reqs.append(Requirement(line))
    return reqs


def closure(reqs) -> set[str]:
    """The distributions ``reqs`` install: each with its extras, then their dependencies (as
    the installed metadata gives them), normalised."""
    seen: set[tuple[str, frozenset]] = set()
    todo = [(r.name, frozenset(r.extras)) for r in reqs]
    while todo:
        name, extras = todo.pop()
        if (normalise(name), extras) in seen:
            continue
        seen.add((normalise(name), extras))
        try:
            requires = md.requires(name) or []
        except md.PackageNotFoundError:
            continue
        for text in requires:
            r = Requirement(text)
            if r.marker is None or any(r.marker.evaluate({"extra": e})
                                       for e in (extras or {""})):
                todo.append((r.name, frozenset(r.extras)))
    return {name for name, _ in seen}


def declared(reqs) -> set[str]:
    """The distributions a module of the package may import from: those listed, and the ROS
    wheels (``ros-*``) that a listed ``ros-jazzy-*`` meta distribution installs (nothing else
    that comes in with them: a library must be listed to be imported)."""
    names = {normalise(r.name) for r in reqs}
    meta = [r for r in reqs if normalise(r.name).startswith(ROS_META_PREFIX)]
    return names | {d for d in closure(meta) if d.startswith(ROS_PREFIX)}


@functools.cache
def _packages() -> dict:
    return md.packages_distributions()


def distributions_of(import_name: str) -> set[str]:
    """The installed distributions that provide top-level module ``import_name``, normalised
    (a ROS wheel's package gives two: ``ros-rclpy`` and the ``rclpy`` egg-info it carries)."""
    return {normalise(d) for d in _packages().get(import_name, ())}


def needs_no_distribution(import_name: str) -> bool:
    """The standard library, or the package itself."""
    return import_name in sys.stdlib_module_names or import_name == PACKAGE


class RuntimeOnly:
    """A meta path finder that refuses a top-level module whose distributions are all outside
    ``allowed`` (a module of no distribution, or of the standard library, goes through)."""

    def __init__(self, allowed: set[str]):
        self.allowed = allowed

    def find_spec(self, fullname, path=None, target=None):
        if "." in fullname or needs_no_distribution(fullname):
            return None
        dists = distributions_of(fullname)
        if dists and not dists & self.allowed:
            raise ModuleNotFoundError(f"No module named {fullname!r}", name=fullname)
        return None


def main(argv: list[str]) -> int:
    """``laser-station argv`` importing only what requirements.txt installs."""
    sys.meta_path.insert(0, RuntimeOnly(closure(listed())))
    from laser_station import cli
    return cli.main(argv)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
