"""A run's trajectory as CZML for Cesium: ``trajectory.czml``, written with ``czml3``.

CZML is the JSON document CesiumJS loads (the *CZML Guide* and *Packet* pages of
AnalyticalGraphicsInc/czml-writer's wiki): a list of packets, the first one ``id =
"document"`` with ``version = "1.0"``, a name and the clock; each later packet one object.
This module writes, from :func:`laser_station.app.czml.czml_packets`:

- ``document``: the run's scenario as its name (``output.name``, the scenario file's name
  unless it sets one; without either, the plots' title) and the title as its description,
  the clock over the samples' interval from the scenario epoch, :data:`CLOCK_MULTIPLIER`
  simulated seconds per second, looping;
- ``debris``: the sampled position (``result.trajectory``, the dense output), a path (the
  orbit's trail, one period behind the debris), a point and a label;
- ``station/NAME`` for each station: a point and a label at its WGS84 position;
- ``beam/NAME`` for each station that fired: a straight line from the station to the debris
  (references to the two positions), available only while that station fires.

Frame. CZML names two frames: ``INERTIAL`` is ICRF and ``FIXED`` the Earth-fixed frame.
The project's "eci" is TEME of date (docs/design.md "Frames and time"), which is not ICRF
(they differ by precession and nutation since J2000, about 0.35 deg in 2025, some 40 km at a
low orbit), so the positions are rotated to Earth-fixed with the project's own Earth rotation,
``EarthRotation.eci_to_ecef`` (``r_ecef = R3(GMST) r_eci``: IAU 1982 GMST at UT1 = UTC, no
polar motion, no equation of the equinoxes, Vallado et al. 2006 TEME to PEF) and written
with ``referenceFrame = FIXED``: the ground track, the stations and the beams of this file are
those of every plot of the run. Against ITRF this frame is off by the polar motion (< 15 m)
and by |UT1 - UTC| < 0.9 s of Earth rotation (< 400 m at the equator); Cesium draws it as
ITRF. The stations are written in the same frame (``frames.geodetic_to_ecef``, WGS84).

Time. Sample times are seconds since the scenario epoch (``orbit.epoch_utc``, the position's
``epoch``), written as the run's ``t_s``; the clock's and the intervals' ISO 8601 times are the
epoch plus ``t_s`` to the microsecond (UTC, ``Z``). Cesium counts seconds from an epoch as SI
seconds across a leap second, the intervals here on 86400 s days: a run across a leap second
(none since 2016-12-31) has its interval ends 1 s apart from its samples after it.
"""

from __future__ import annotations

from datetime import datetime, timedelta, timezone
import math
from pathlib import Path

import numpy as np

from laser_station.app.files import replaced
from laser_station.app.oem import epoch_datetime
from laser_station.app.plots import run_title, sites_of
from laser_station.physics.constants import MU_EARTH_m3_s2
from laser_station.physics.frames import EarthRotation, Site

#: Simulated seconds per wall second of the document's clock: a 90-minute orbit in 90 s.
CLOCK_MULTIPLIER = 60.0
#: The largest sample spacing for which the position names Lagrange interpolation of degree
#: 5 (six samples of the position: on a 6600 km circular orbit it errs by 0.06 mm between
#: samples 30 s apart, 4 mm at 60 s, far below what a viewer draws); sparser samples are
#: joined by straight lines, which look wrong rather than swing wide.
LAGRANGE_MAX_SPACING_s = 60.0
LAGRANGE_DEGREE = 5
#: Colours (RGBA, 0-255): the scene's of app/scene.py, as the viewer draws them.
DEBRIS_RGBA = [230, 38, 26, 255]
TRAIL_RGBA = [255, 140, 26, 230]
STATION_RGBA = [26, 191, 51, 255]
BEAM_RGBA = [51, 255, 77, 255]
LABEL_RGBA = [255, 255, 255, 255]


def ecef_positions_m(t_s, r_eci_m, epoch_utc: str) -> np.ndarray:
    """The eci positions ``r_eci_m`` (N, 3) m at ``t_s`` (N,) s since ``epoch_utc``, in the
    Earth-fixed frame: ``EarthRotation.from_iso(epoch_utc).eci_to_ecef`` (GMST, no polar
    motion; module docstring). Returns (N, 3) m."""
    rotation = EarthRotation.from_iso(epoch_utc)
    r = np.asarray(r_eci_m, dtype=float)
    return np.asarray(rotation.eci_to_ecef(r.T, np.asarray(t_s, dtype=float)), float).T


def firing_intervals_s(result) -> dict[str, list[list[float]]]:
    """Each station's laser-on intervals [start, end] (s since the epoch), by name.

    One station: the run's ``engagement_intervals_s`` (the ledger's). A network: from the
    time series, each run of rows with ``laser_force_N@NAME > 0`` from its first row's time
    to the next row's (a row's force is held over the step it starts; the series keeps
    every firing step and the one after it), the ledger's rule per station.
    """
    sites = sites_of(result.scenario)
    if len(sites) == 1:
        return {sites[0]["name"]: [list(map(float, iv))
                                   for iv in result.engagement_intervals_s]}
    cols = result.timeseries or {}
    t = np.asarray(cols.get("t_s", ()), dtype=float)
    out = {}
    for st in sites:
        force = np.asarray(cols.get(f"laser_force_N@{st['name']}", np.zeros(t.size)), float)
        on = np.concatenate(([False], force > 0.0, [False]))
        starts = np.flatnonzero(on[1:] & ~on[:-1])
        ends = np.flatnonzero(~on[1:] & on[:-1])  # one past the last firing row
        out[st["name"]] = [[float(t[a]), float(t[min(b, t.size - 1)])]
                           for a, b in zip(starts, ends)]
    return out


def _utc(epoch: datetime, t_s: float) -> datetime:
    # float64 t_s of a year resolves 4 ns: the microsecond is exact enough (as app.oem).
    return (epoch + timedelta(microseconds=round(t_s * 1e6))).replace(tzinfo=timezone.utc)


def _reference(packet_id: str) -> str:
    """``id#position``, with ``\\`` and ``#`` in the id escaped (CZML ReferenceValue)."""
    return packet_id.replace("\\", "\\\\").replace("#", "\\#") + "#position"


def czml_packets(t_s, r_ecef_m, epoch_utc: str, name: str, stations=(), firing=None,
                 debris_name: str = "debris", description: str = "") -> list:
    """The CZML packets (``czml3.Packet``) of the module docstring.

    Parameters
    ----------
    t_s : (N,) array_like, s
        Sample times since ``epoch_utc``, strictly increasing, N >= 2.
    r_ecef_m : (N, 3) array_like, m
        The debris' positions, Earth-fixed (:func:`ecef_positions_m`).
    epoch_utc : str
        The scenario epoch, ISO 8601 UTC.
    name : str
        The document's name (the run's scenario).
    stations : sequence of (name, Site)
        The stations, in the scenario's order.
    firing : dict, optional
        {station name: [[start, end], ...] s since the epoch} (:func:`firing_intervals_s`);
        a station with intervals gets a beam.
    debris_name, description : str
        The debris' label and the document's description.

    Raises
    ------
    ValueError
        Shapes that do not match, fewer than two samples, non-finite values, times that do
        not increase or a bad epoch, each in one line.
    """
    import czml3
    from czml3.enums import ArcTypes, ClockRanges, ClockSteps, InterpolationAlgorithms

    t = np.asarray(t_s, dtype=float)
    r = np.asarray(r_ecef_m, dtype=float)
    n = t.shape[0] if t.ndim == 1 else -1
    if n < 2 or r.shape != (n, 3):
        raise ValueError(f"t_s, r_ecef_m of shapes {t.shape}, {r.shape}; expected (N,), "
                         f"(N, 3) with N >= 2")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(r))):
        raise ValueError("t_s, r_ecef_m hold NaN or inf; expected finite samples")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError(f"t_s = {t.tolist()[:5]}...; expected strictly increasing times")
    epoch = epoch_datetime(epoch_utc)
    start = _utc(epoch, float(t[0]))
    span = czml3.TimeInterval(start=start, end=_utc(epoch, float(t[-1])))
    clock = czml3.Clock(interval=span, currentTime=start, multiplier=CLOCK_MULTIPLIER,
                        range=ClockRanges.LOOP_STOP, step=ClockSteps.SYSTEM_CLOCK_MULTIPLIER)
    out = [czml3.Packet(id="document", name=name, version=czml3.CZML_VERSION,
                        description=description or None, clock=clock)]
    dense = float(np.max(np.diff(t))) <= LAGRANGE_MAX_SPACING_s
    position = czml3.Position(
        epoch=epoch.replace(tzinfo=timezone.utc), referenceFrame="FIXED",
        cartesian=np.column_stack([t, r]).ravel().tolist(),  # [t, x, y, z, t, x, ...]
        interpolationAlgorithm=(InterpolationAlgorithms.LAGRANGE if dense
                                else InterpolationAlgorithms.LINEAR),
        interpolationDegree=LAGRANGE_DEGREE if dense else 1)
    out.append(czml3.Packet(
        id="debris", name=debris_name, availability=span, position=position,
        path=czml3.Path(leadTime=0.0, trailTime=_period_s(r), width=2.0, resolution=60.0,
                        material=_solid(TRAIL_RGBA)),
        point=czml3.Point(pixelSize=8.0, color=czml3.Color(rgba=DEBRIS_RGBA)),
        label=_label(debris_name)))
    for st_name, site in stations:
        sid = f"station/{st_name}"
        out.append(czml3.Packet(
            id=sid, name=st_name,
            position=czml3.Position(referenceFrame="FIXED",
                                    cartesian=[float(x) for x in site.r_ecef_m]),
            point=czml3.Point(pixelSize=10.0, color=czml3.Color(rgba=STATION_RGBA)),
            label=_label(st_name)))
        on = [iv for iv in (firing or {}).get(st_name, ()) if iv[1] > iv[0]]
        if on:
            beam = czml3.Polyline(
                positions=czml3.PositionList(references=[_reference(sid),
                                                         _reference("debris")]),
                arcType=ArcTypes.NONE, width=3.0, material=_solid(BEAM_RGBA))
            out.append(czml3.Packet(
                id=f"beam/{st_name}", name=f"{st_name} firing", polyline=beam,
                availability=czml3.TimeIntervalCollection(values=[
                    czml3.TimeInterval(start=_utc(epoch, a), end=_utc(epoch, b))
                    for a, b in on])))
    return out


def _solid(rgba):
    import czml3
    return czml3.PolylineMaterial(solidColor=czml3.SolidColorMaterial(
        color=czml3.Color(rgba=rgba)))


def _label(text: str):
    import czml3
    from czml3.types import Cartesian2Value
    return czml3.Label(text=text, font="12pt sans-serif", fillColor=czml3.Color(rgba=LABEL_RGBA),
                       pixelOffset=Cartesian2Value(values=[10, -10]))


def _period_s(r_ecef_m: np.ndarray) -> float:
    """A trail of one orbit: the circular period at the mean radius, 2 pi sqrt(r^3 / mu)
    (rotation leaves |r| as it is)."""
    radius_m = float(np.mean(np.linalg.norm(r_ecef_m, axis=1)))
    return 2.0 * math.pi * math.sqrt(radius_m ** 3 / MU_EARTH_m3_s2)


def write_czml(path, packets) -> Path:
    """The packets as a CZML document (``czml3.Document``, compact JSON: a year's samples
    make tens of MB) onto ``path``, through :func:`laser_station.app.files.replaced`."""
    from czml3 import Document

    text = Document(packets=list(packets)).to_json(indent=None)
    path = Path(path)
    with replaced(path) as part:
        part.write_text(text + "\n")
    return path


def samples_of(result) -> tuple[np.ndarray, np.ndarray] | None:
    """The run's dense samples to write: (t_s (N,) s, r_eci_m (N, 3) m), a row at the time
    of the row before (a sample kept twice) dropped; None for a run without two samples
    (no ``result.trajectory``: no file)."""
    traj = getattr(result, "trajectory", None) or {}
    t = np.asarray(traj.get("t_s", ()), dtype=float)
    if t.size == 0:
        return None
    keep = np.concatenate(([True], np.diff(t) > 0.0))
    if keep.sum() < 2:
        return None
    return t[keep], np.column_stack([np.asarray(traj[k], dtype=float)[keep]
                                     for k in ("x_m", "y_m", "z_m")])


def write_run_czml(result, out_dir) -> Path | None:
    """``trajectory.czml`` of a run in ``out_dir``: its dense samples (:func:`samples_of`)
    rotated to Earth-fixed, its stations and their firing; None (no file) without samples."""
    found = samples_of(result)
    if found is None:
        return None
    t, r_eci = found
    sc = result.scenario
    epoch_utc = sc["orbit"]["epoch_utc"]
    stations = [(st["name"], Site.from_degrees(st["latitude_deg"], st["longitude_deg"],
                                               st["altitude_m"])) for st in sites_of(sc)]
    norad = (getattr(result, "target", None) or {}).get("norad_id")
    # The plots' title, its lines joined again: what was run, the laser, the outcome.
    title = " ".join(run_title(result).splitlines())
    packets = czml_packets(
        t, ecef_positions_m(t, r_eci, epoch_utc), epoch_utc,
        name=(sc.get("output") or {}).get("name") or title, stations=stations,
        firing=firing_intervals_s(result), debris_name=f"NORAD {norad}" if norad else "debris",
        description=(f"{title}. Positions: Earth-fixed (TEME rotated by GMST, UT1 = UTC, no "
                     f"polar motion), from the run's dense-output samples."))
    return write_czml(Path(out_dir) / "trajectory.czml", packets)
