"""A laser controller over the core pulsed laser, with Phipps' logarithmic coupling law.

A thin plug-in: everything (geometry, spot, transmission, fluence, interception, heat, the
firing limit, the laser/beam topic, the lockstep) is the built-in pulsed laser's
(``laser_station.physics.pulsed``, ``laser_station.ros.nodes.laser``); only Cm(phi) is
replaced, by the shape Phipps et al. use for ns pulses on metals:

    Cm(phi) = 0 for phi <= phi_th;   Cm(phi) = Cm_opt e ln(x) / x,  x = phi / phi_th,

zero at the ablation threshold, the peak Cm_opt at phi_opt = e phi_th, falling as ln(x)/x
beyond (plasma shielding). phi_th and Cm_opt are the material fit's (``debris.material`` at
the laser's wavelength and pulse duration), so the two laws share threshold and peak and
differ only in shape (the core's peaks at 3 phi_th and falls as phi^-1/4). Needs
``laser.model: pulsed``:

    laser-station run config/default.yaml --set laser.model=pulsed \
        --replace laser="{python} examples/phipps_laser/phipps_laser.py --ros-args \
                         --params-file {params}"
"""

from dataclasses import fields
import math
import sys

from laser_station.physics.pulsed import PulsedLaser
from laser_station.ros.nodes.base import spin_node
from laser_station.ros.nodes.laser import LaserNode


class PhippsLogLaser(PulsedLaser):
    """The core pulsed laser with ``Cm = Cm_opt e ln(x) / x``, ``x = phi / phi_th``."""

    def coupling_N_s_J(self, fluence_J_m2: float) -> float:
        x = fluence_J_m2 / self.regime.threshold_fluence_J_m2
        if not x > 1.0:
            return 0.0
        return self.regime.coupling_opt_N_s_J * math.e * math.log(x) / x


class PhippsLaserNode(LaserNode):
    """The built-in laser node, its pulsed laser swapped for :class:`PhippsLogLaser`."""

    def __init__(self, **kwargs):  # name, namespace, ... (and bus= in a composed process)
        super().__init__(**kwargs)
        if not self.pulsed:  # one line on stderr, exit status 1 (spin_node)
            model = self.get_parameter("laser.model").value
            raise SystemExit(f"phipps_laser: laser.model = {model!r}; expected 'pulsed' (this "
                             "plug-in replaces the pulsed laser's coupling law): add --set "
                             "laser.model=pulsed")
        core = self.laser.laser
        self.laser.laser = PhippsLogLaser(**{f.name: getattr(core, f.name)
                                             for f in fields(core)})


def main() -> int:
    return spin_node(PhippsLaserNode, sys.argv)


if __name__ == "__main__":
    raise SystemExit(main())
