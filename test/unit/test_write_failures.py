"""A write that fails after the start (the disk fills during the writing) is one error line,
exit 1, and never leaves a half-written file where a reader looks for the whole one.

The full disk is made by a writer that raises ``OSError(ENOSPC)`` after it has written a
part of its rows: the way a real full disk fails (``write(2)`` returns ENOSPC part-way
through a file). Every file a command writes is written beside its name and renamed onto it
once complete (``app.files.replaced``), so what a reader finds under the name is either the
whole new file or what was there before, and no ``.part`` file is left behind.
"""

import csv
import errno
import json
from pathlib import Path

import pytest

from laser_station.app import files
from laser_station.cli import main

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
NETWORK = ROOT / "config" / "examples" / "network.yaml"
FULL = "No space left on device"
SHORT = ["--set", "stop.max_duration_s=1200", "--set", "integrator.policy=fixed"]


@pytest.fixture
def full_disk(monkeypatch):
    """csv writers that write 2 rows (a header and one row) and then fail as a full disk does."""
    real = csv.writer

    class Filling:
        def __init__(self, fh, *args, **kwargs):
            self._w = real(fh, *args, **kwargs)
            self._fh = fh
            self._left = 2

        def writerow(self, row):
            if self._left == 0:
                self._fh.flush()  # the rows so far are on disk, as a real partial write leaves
                raise OSError(errno.ENOSPC, FULL)
            self._left -= 1
            return self._w.writerow(row)

        def writerows(self, rows):
            for row in rows:
                self.writerow(row)

    monkeypatch.setattr(csv, "writer", Filling)


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


def _no_parts(folder: Path) -> None:
    left = [p.name for p in Path(folder).rglob("*.part")]
    assert not left, left


def test_replaced_renames_a_whole_file_and_keeps_the_old_one_on_failure(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("old\n")
    path.chmod(0o640)
    with pytest.raises(OSError):
        with files.replaced(path) as part:
            part.write_text("half")
            raise OSError(errno.ENOSPC, FULL)
    assert path.read_text() == "old\n"
    _no_parts(tmp_path)
    with files.replaced(path) as part:
        assert part.parent == path.parent and part != path
        part.write_text("new\n")
        assert path.read_text() == "old\n"  # not yet: only once the block ends
    assert path.read_text() == "new\n"
    assert path.stat().st_mode & 0o777 == 0o640  # the mode the file had
    _no_parts(tmp_path)


def test_passes_csv_on_a_full_disk_is_one_line_and_keeps_the_old_file(tmp_path, capsys,
                                                                      full_disk):
    out = tmp_path / "passes.csv"
    out.write_text("the previous table\n")
    assert main(["passes", str(NETWORK), "--station", "metsahovi", "--csv", str(out)]) == 1
    err = _one_line(capsys)
    assert FULL in err and "--csv" in err, err
    assert out.read_text() == "the previous table\n"
    _no_parts(tmp_path)


def test_simulate_on_a_full_disk_is_one_line_exit_1_and_no_half_series(tmp_path, capsys,
                                                                       full_disk):
    out = tmp_path / "run"
    assert main(["simulate", str(DEFAULT), *SHORT, "--out", str(out), "--quiet"]) == 1
    err = _one_line(capsys)
    assert FULL in err and "writing the results" in err, err
    # The summary (written first) is whole; the series that failed is not there at all.
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_steps"] > 3
    assert not (out / "timeseries.csv").exists()
    _no_parts(out)


def test_simulate_writes_the_same_files_through_the_rename(tmp_path):
    """Through the rename the series is whole: from the start to the run's last step."""
    out = tmp_path / "run"
    assert main(["simulate", str(DEFAULT), *SHORT, "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    with (out / "timeseries.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[0]["t_s"]) == 0.0  # from the start ...
    assert float(rows[-1]["t_s"]) == summary["final_t_s"]  # ... to the last step, whole
    _no_parts(out)


def test_a_sweep_on_a_full_disk_is_one_line_exit_1_and_no_half_table(tmp_path, capsys,
                                                                      full_disk):
    out = tmp_path / "sweep"
    code = main(["sweep", str(DEFAULT), *SHORT, "--grid", "laser.min_elevation_deg=20,40",
                 "--workers", "1", "--out", str(out), "--quiet"])
    assert code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err and FULL in err[-1] and "results.csv" in err[-1], err
    assert not (out / "results.csv").exists()
    _no_parts(out)
