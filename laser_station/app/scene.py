"""What a 3D viewer and a map show of a run, without ROS: shapes in eci, the sub-satellite
point and the numbers to plot (the recorder draws them; ``ros.viz`` turns them into
visualization_msgs/MarkerArray, sensor_msgs/NavSatFix and sensor_msgs/JointState).

Every shape is in the inertial frame "eci" (the stations move with the Earth's rotation, the
debris along its orbit), so a viewer needs no transform tree: a 3D panel with its display frame
set to ``eci`` shows the whole scene. (``/tf`` would need tf2_msgs, which the ROS wheels we
install lack; an Earth-fixed view is the map panel's job: the sub-satellite point.)

Shapes (``ns`` / ``id``, sizes in m):

- ``earth``: the WGS84 ellipsoid (a sphere scaled to the equatorial and polar radii), the
  equator and the Greenwich meridian (which turns with the Earth), a line strip each;
- ``debris``: a sphere at the debris (drawn 60 km wide: its real size would not show);
- ``trail``: a line strip of the last ``trail_points`` (120) drawn positions (the recorder
  draws every 120 s of simulated time: four hours, a few orbits);
- ``station`` / ``label``: a sphere at each station (40 km) and its name;
- ``cone``: each station's visibility cone at its epsilon, cut at the debris' current distance
  from the Earth's centre: 16 generator lines and the rim (where the debris would be seen at
  epsilon), a line list;
- ``beam``: a line from each station that fires to the debris (only while it fires).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
import math

import numpy as np

from laser_station.physics.constants import F_EARTH_WGS84, R_EARTH_WGS84_m
from laser_station.physics.frames import EarthRotation, Site, ecef_to_geodetic, look_angles
from laser_station.physics.orbits import perigee_apogee_radius_m

#: WGS84 polar radius, m (a (1 - f)).
R_POLAR_m = R_EARTH_WGS84_m * (1.0 - F_EARTH_WGS84)
_GRID_LIFT = 1.002  # the equator and meridian drawn just above the ellipsoid
DEBRIS_DRAWN_m = 60e3
STATION_DRAWN_m = 40e3
CONE_LINES = 16
COLOURS = {"earth": (0.16, 0.35, 0.75, 0.55), "grid": (0.85, 0.85, 0.9, 0.8),
           "debris": (0.9, 0.15, 0.1, 1.0), "trail": (1.0, 0.55, 0.1, 0.9),
           "station": (0.1, 0.75, 0.2, 1.0), "cone": (0.1, 0.75, 0.2, 0.35),
           "beam": (0.2, 1.0, 0.3, 1.0), "label": (1.0, 1.0, 1.0, 1.0)}


@dataclass
class Shape:
    """One marker: ``kind`` sphere, line_strip, line_list or text; ``position`` its centre
    (m, eci) for a sphere or text, ``points`` (n, 3) m eci for lines; ``scale`` (m): a
    sphere's diameters, a line's width (x), a text's height (z)."""

    ns: str
    id: int
    kind: str
    colour: tuple
    scale: tuple
    position: tuple = (0.0, 0.0, 0.0)
    points: np.ndarray | None = None
    text: str = ""


@dataclass
class Scene:
    """The scene of a scenario: ``sites`` [(name, Site, epsilon rad)], the epoch's rotation."""

    sites: list
    rotation: EarthRotation
    trail_points: int = 120
    trail: deque = field(default=None)

    def __post_init__(self):
        self.trail = deque(maxlen=self.trail_points)
        # The Earth's lines: the equator is fixed in eci, the meridian in ecef (rotated when
        # drawn).
        a = np.linspace(0.0, 2.0 * math.pi, 97)
        self._equator = np.stack([R_EARTH_WGS84_m * np.cos(a), R_EARTH_WGS84_m * np.sin(a),
                                  np.zeros_like(a)], axis=1) * _GRID_LIFT
        lat = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 49)
        self._meridian_ecef = np.stack([R_EARTH_WGS84_m * np.cos(lat), np.zeros_like(lat),
                                        R_POLAR_m * np.sin(lat)]) * _GRID_LIFT

    @classmethod
    def of(cls, s, trail_points: int = 120) -> "Scene":
        views = dict(zip(s.station_names(), s.station_views()))
        sites = [(n, Site.from_degrees(v.station.latitude_deg, v.station.longitude_deg,
                                       v.station.altitude_m),
                  math.radians(v.laser.min_elevation_deg)) for n, v in views.items()]
        return cls(sites, EarthRotation.from_iso(s.orbit.epoch_utc), trail_points)

    def station_eci(self, site: Site, t_s: float) -> np.ndarray:
        return np.asarray(self.rotation.ecef_to_eci(site.r_ecef_m, t_s), float)

    def shapes(self, t_s: float, y, firing) -> list[Shape]:
        """Every shape at ``t_s`` with the debris at ``y`` (6,) m, m/s eci; ``firing`` one
        flag per station (in the scenario's order). Adds the debris to the trail."""
        r = np.asarray(y[:3], float)
        self.trail.append(r.copy())
        out = [Shape("earth", 0, "sphere", COLOURS["earth"],
                     (2 * R_EARTH_WGS84_m, 2 * R_EARTH_WGS84_m, 2 * R_POLAR_m))]
        meridian = np.asarray(self.rotation.ecef_to_eci(self._meridian_ecef, t_s), float).T
        out += [Shape("earth", 1, "line_strip", COLOURS["grid"], (8e3, 0, 0),
                      points=self._equator),
                Shape("earth", 2, "line_strip", COLOURS["grid"], (8e3, 0, 0),
                      points=meridian)]
        out.append(Shape("debris", 0, "sphere", COLOURS["debris"], (DEBRIS_DRAWN_m,) * 3,
                         position=tuple(r)))
        if len(self.trail) > 1:
            out.append(Shape("trail", 0, "line_strip", COLOURS["trail"], (6e3, 0, 0),
                             points=np.array(self.trail)))
        rn = float(np.linalg.norm(r))
        for k, ((name, site, eps), fires) in enumerate(zip(self.sites, firing)):
            p = self.station_eci(site, t_s)
            out.append(Shape("station", k, "sphere", COLOURS["station"],
                             (STATION_DRAWN_m,) * 3, position=tuple(p)))
            up = p / np.linalg.norm(p)
            out.append(Shape("label", k, "text", COLOURS["label"], (0, 0, 150e3),
                             position=tuple(p + up * 150e3), text=name))
            out.append(Shape("cone", k, "line_list", COLOURS["cone"], (4e3, 0, 0),
                             points=self.cone(site, eps, t_s, rn)))
            if fires:
                out.append(Shape("beam", k, "line_list", COLOURS["beam"], (10e3, 0, 0),
                                 points=np.array([p, r])))
        return out

    def cone(self, site: Site, eps_rad: float, t_s: float, radius_m: float) -> np.ndarray:
        """Line-list points of a station's visibility cone: rays at elevation ``eps_rad``
        around the azimuth, each to where it meets the sphere of ``radius_m`` about the
        Earth's centre (the debris' distance), and the rim through their ends."""
        p_ecef = site.r_ecef_m
        enu = site.R_enu_from_ecef.T  # columns: east, north, up in ecef
        az = np.linspace(0.0, 2.0 * math.pi, CONE_LINES, endpoint=False)
        dirs = (np.outer(np.cos(eps_rad) * np.sin(az), enu[:, 0])
                + np.outer(np.cos(eps_rad) * np.cos(az), enu[:, 1])
                + np.sin(eps_rad) * enu[:, 2])
        # |p + s d| = R: s = -p.d + sqrt((p.d)^2 - |p|^2 + R^2) (the far root: outward)
        pd = dirs @ p_ecef
        disc = np.maximum(pd * pd - p_ecef @ p_ecef + radius_m * radius_m, 0.0)
        ends = p_ecef + (-pd + np.sqrt(disc))[:, None] * dirs
        pts = []
        for j in range(CONE_LINES):
            pts += [p_ecef, ends[j], ends[j], ends[(j + 1) % CONE_LINES]]
        return np.asarray(self.rotation.ecef_to_eci(np.array(pts).T, t_s), float).T

    def figures(self, t_s: float, y, height_m: float) -> tuple[list[str], list[float]]:
        """(names, values) to plot at ``t_s``: perigee and apogee altitude above the
        equatorial radius (km, as the summary's), ``height_m`` (the debris' height above the
        ellipsoid, :meth:`subsatellite`'s) in km, then each station's geometric elevation of
        the debris (deg, ``frames.look_angles``)."""
        r, v = np.asarray(y[:3], float), np.asarray(y[3:6], float)
        rp, ra = perigee_apogee_radius_m(r, v)
        names = ["perigee_altitude_km", "apogee_altitude_km", "height_km"]
        values = [(float(rp) - R_EARTH_WGS84_m) / 1e3, (float(ra) - R_EARTH_WGS84_m) / 1e3,
                  height_m / 1e3]
        for name, site, _ in self.sites:
            names.append(f"elevation_deg@{name}")
            values.append(math.degrees(float(
                look_angles(r, v, site, self.rotation, t_s).elevation_rad)))
        return names, values

    def subsatellite(self, t_s: float, y) -> tuple[float, float, float]:
        """Geodetic latitude (deg), longitude (deg, -180..180) and height (m) of the debris."""
        lat, lon, h = ecef_to_geodetic(self.rotation.eci_to_ecef(np.asarray(y[:3], float), t_s))
        return math.degrees(float(lat)), math.degrees(float(lon)), float(h)
