"""What the commands make of the engine's results: files, plots, tables, the viewer's scene.

The layer above the engine (:mod:`laser_station.sim`): it reads a scenario and a run's result
and writes them out, and never steps a run itself.

- :mod:`~laser_station.app.output`: ``summary.json``, ``timeseries.csv`` and the plots;
- :mod:`~laser_station.app.coastlines`: the coastlines of the ground-track map (Natural Earth);
- :mod:`~laser_station.app.budget`: the body of ``laser-station budget`` (the pulsed link budget);
- :mod:`~laser_station.app.passes`: the body of ``laser-station passes`` (the pass table);
- :mod:`~laser_station.app.scene`: what a 3D viewer and a map show (the recorder draws it).

It imports physics, the scenario and sim, never ``laser_station.ros`` (a test checks it); sim
imports nothing of it.
"""
