"""What the commands of ``laser-station`` share.

The exit statuses, the one error line, the checks of the flags that name a folder, a file, a
domain id or a role (a one-line ``ScenarioError`` before anything runs), and writing and
printing a run's results.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import sys

from laser_station.scenario import ScenarioError, cut_text, error_line

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def error(message) -> None:
    """Print ``message`` as the one error line (``scenario.error_line``)."""
    print(error_line(message), file=sys.stderr)


#: ROS 2 domain ids: DDS maps an id d to the UDP ports 7400 + 250 d + 10 + 2 p (RTPS
#: PortParameters: base 7400, domain gain 250, unicast offset 10, participant gain 2), so
#: 232 is the highest whose ports stay below 65536 (docs.ros.org "About Domain ID").
MAX_DOMAIN_ID = 232


def check_domain_id(domain_id, flag: str = "--domain-id") -> None:
    if domain_id is not None and not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise ScenarioError(f"{flag} {domain_id}; expected 0 <= N <= {MAX_DOMAIN_ID} (DDS's "
                            "UDP ports of higher ids pass 65535; 0-101 are free of Linux's "
                            "ephemeral ports)")


def check_out_dir(path, flag: str = "--out") -> None:
    """``path`` is a folder this process can write in, or can be made: a one-line
    ScenarioError before anything runs otherwise (nothing is left behind by the check)."""
    if path is None:
        return
    try:  # a name too long for the file system: an OSError from the first look at it
        _check_out_dir_at(Path(path), flag)
    except OSError as exc:
        raise ScenarioError(f"{flag} {cut_text(str(path))} cannot be written "
                            f"({exc.strerror or exc}); expected a folder this user can write "
                            "in") from None


def _check_out_dir_at(path: Path, flag: str) -> None:
    import tempfile

    shown = cut_text(str(path))
    if path.exists() and not path.is_dir():
        raise ScenarioError(f"{flag} {shown} is a file; expected a folder (a new one, or one "
                            "to write into)")
    probe = path
    while not probe.exists():  # the nearest folder above that exists
        probe = probe.parent
    if not probe.is_dir():
        raise ScenarioError(f"{flag} {shown}: {cut_text(str(probe))} is a file, so no folder "
                            "can be made there; expected a folder path")
    try:
        tempfile.TemporaryDirectory(dir=probe, prefix=".laser_station_probe_").cleanup()
    except OSError as exc:
        raise ScenarioError(f"{flag} {shown} cannot be written ({exc.strerror or exc}); "
                            "expected a folder this user can write in") from None


def csv_target(path, flag: str = "--csv"):
    """Open a temporary file beside ``path`` for its rows (renamed onto it once written, so
    that nothing half-written is left); a one-line ScenarioError if ``path`` cannot be one."""
    try:  # a name too long for the file system: an OSError from the first look at it
        return _csv_target_at(Path(path), flag)
    except OSError as exc:
        raise ScenarioError(f"{flag} {cut_text(str(path))} cannot be written "
                            f"({exc.strerror or exc}); expected a file path in a folder this "
                            "user can write in") from None


def _csv_target_at(path: Path, flag: str):
    import tempfile

    shown = cut_text(str(path))
    if path.is_dir():
        raise ScenarioError(f"{flag} {shown} is a folder; expected a file path")
    if path.exists() and not path.is_file():
        raise ScenarioError(f"{flag} {shown} is not a regular file (a device, a pipe); "
                            "expected a file path")
    above = path.parent
    while not above.exists():
        above = above.parent
    if not above.is_dir():
        raise ScenarioError(f"{flag} {shown}: {cut_text(str(above))} is a file, so the file "
                            "cannot be made there; expected a file path")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.",
                                           suffix=".part", delete=False, newline="")
    except OSError as exc:
        raise ScenarioError(f"{flag} {shown} cannot be written ({exc.strerror or exc}); "
                            "expected a file path in a folder this user can write in") from None


def publish(part: Path, path) -> None:
    """Rename the written ``part`` onto ``path`` with the mode a new file would get (or the
    mode ``path`` has): ``app.files.mode_for``, as every result file gets it."""
    from laser_station.app.files import mode_for
    os.chmod(part, mode_for(Path(path)))
    os.replace(part, path)


def check_roles(scenario, roles) -> None:
    """``--replace``/``--external`` role names the scenario's graph has room for (a ROS name,
    or STATION/tracker, STATION/laser of its network); a one-line ScenarioError otherwise (a
    name such as ``../x`` would put the role's log outside the run's folder)."""
    from laser_station.ros import roles as graph
    from laser_station.ros.errors import RunError
    try:
        graph.expand_roles(scenario, list(roles))
    except RunError as exc:
        raise ScenarioError(str(exc)) from None


def replace_commands(items) -> dict:
    """``--replace ROLE=COMMAND`` items as {role: command} (ScenarioError: exit 2)."""
    out = {}
    for item in items:
        role, sep, command = item.partition("=")
        if not sep or not role or not command.strip():
            raise ScenarioError(f"--replace {cut_text(item)!r}; expected ROLE=COMMAND")
        out[role] = command
    return out


def check_record(record: str | None) -> None:
    from laser_station.ros.roles import RECORD_MODES
    if record is not None and record not in RECORD_MODES:
        raise ScenarioError(f"--record {record!r}; expected one of {', '.join(RECORD_MODES)}")


def remove_empty_tree(path: Path) -> None:
    """Remove ``path`` if it and its sub-folders hold no file (a refused run's folder)."""
    if not path.is_dir() or any(p.is_file() or p.is_symlink() for p in path.rglob("*")):
        return
    for sub in sorted(path.rglob("*"), key=lambda p: -len(p.parts)):
        sub.rmdir()
    path.rmdir()


def write_results(result, out_dir) -> dict | None:
    """``output.write_all``; None, its failure said in one line, if writing fails (a full
    disk, a folder made read-only meanwhile)."""
    from laser_station.app import output
    try:
        return output.write_all(result, out_dir)
    except OSError as exc:
        error(f"writing the results to {cut_text(str(out_dir))} failed "
              f"({exc.strerror or exc})")
        return None


def print_result(result, paths) -> None:
    summary = result.summary()
    summary.pop("scenario")
    summary.pop("engagement_intervals_s")
    print(json.dumps(summary, indent=2))
    print("wrote: " + ", ".join(str(p) for p in paths))
    warn_figures(result)


def warn_figures(result) -> None:
    """A result whose figures are not all the run's own says so on stderr (one line)."""
    if result.figures_note:
        print(f"laser-station: warning: {result.figures_note}", file=sys.stderr)
    if getattr(result, "series_stride", 1) > 1:
        print(f"laser-station: warning: timeseries.csv keeps one row in "
              f"{result.series_stride} only (its rows reached output.max_rows = "
              f"{result.scenario['output']['max_rows']}); the figures are the run's own",
              file=sys.stderr)

