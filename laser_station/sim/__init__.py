"""The simulation core, ROS-free: from a scenario to a model, the node roles, the lockstep.

- :mod:`~laser_station.sim.assembly`: scenario -> force model, start state, policy, roles;
- :mod:`~laser_station.sim.roles`: what each node does (tracker, laser, drag, propagator);
- :mod:`~laser_station.sim.lockstep`: the time master, its ledger, the step barrier, pairing;
- :mod:`~laser_station.sim.engine`: ``simulate`` and ``simulate_reference``;
- :mod:`~laser_station.sim.reference`: the continuous reference integration with events;
- :mod:`~laser_station.sim.dense`: the trajectory sampled inside the steps (dense output);
- :mod:`~laser_station.sim.result`: the figures and results of a run (one type).

What the commands make of these results (files, plots, tables, the viewer's scene) is one
layer up, in :mod:`laser_station.app`; nothing here imports it.

Nothing here imports rclpy or a message package (a test checks it); ``laser_station.ros``
wraps these objects in nodes.
"""
