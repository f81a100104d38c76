"""Warm node processes: a study's runs through the graph on processes kept from run to run."""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import time

from laser_station.ros.domain_lock import claim_domain_id
from laser_station.ros.errors import RunError
from laser_station.ros.monitor import Monitor
from laser_station.ros.processes import ForkedNode, Launcher, stop_all


class WarmGraph:
    """Built-in node processes kept from one run to the next (a study through the graph).

    The first run given the graph starts its nodes as every run does (forked by the
    launcher, which stays, ``laser_station.ros.processes --serve``); each node process then
    keeps its rclpy context, its DDS participant, its node and that node's endpoints, and
    resets the node from each run's own parameter file (``nodes.base.serve_node``,
    ``ScenarioNode.reset``: the base's run state and the class's ``setup`` again, the same
    parameters, topics and lockstep as a process of its own, so the same answer). A run then
    costs its nodes' reset, not processes, imports, participants and discovery. At the end of
    a run its nodes are told to stop (the recorder closes the bag) and report their exit
    status. The graph holds one domain id and the orchestrator's own node from the first run to
    :meth:`close`.

    A run that fails, is interrupted or needs other roles (another network, no recorder)
    stops the processes; the next run starts them again. Use as a context manager::

        with WarmGraph() as g:
            for s in scenarios:
                run(s, out, graph=g)
    """

    def __init__(self):
        self.domain_id, self.lock = None, None
        self.launcher, self.monitor = None, None
        self.shape: list | None = None  # (role, ROS arguments) of the processes (_shape)
        self.starts = 0  # how many times the node processes were started

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def claim(self, domain_id: int | None):
        """The graph's domain id and lock (claimed by the first run)."""
        if self.lock is None:
            self.domain_id, self.lock = claim_domain_id(domain_id)
        elif domain_id is not None and domain_id != self.domain_id:
            raise RunError(f"--domain-id {domain_id}: this warm graph runs on domain "
                           f"{self.domain_id}")
        return self.domain_id, self.lock

    def monitor_for(self, env: dict):
        if self.monitor is None:
            self.monitor = Monitor(self.domain_id, env)
        self.monitor.reset()
        return self.monitor

    @property
    def roles(self) -> list[str]:
        return [role for role, _ in self.shape or []]

    def alive(self) -> bool:
        """The node processes are all running (between runs: waiting for the next)."""
        la = self.launcher
        return (la is not None and la.popen.poll() is None and not la.ended
                and set(la.pids) == set(self.roles) and not la.codes)

    @staticmethod
    def _shape(specs: list[dict]) -> list:
        """What must be equal for a run to use the processes of the last: the roles and
        their ROS arguments but the parameter file (a node keeps its name, namespace and
        remappings from run to run)."""
        out = []
        for sp in specs:
            argv = list(sp["argv"])
            if "--params-file" in argv:
                argv[argv.index("--params-file") + 1] = "PARAMS"
            out.append((sp["role"], argv))
        return out

    def launch(self, specs: list[dict], env: dict, logs: Path) -> Launcher:
        """Start the run of ``specs`` on the warm processes (starting them if none fit)."""
        shape = self._shape(specs)
        if self.launcher is not None and not (shape == self.shape and self.alive()):
            self._stop()
        if self.launcher is None:
            from laser_station.ros.composed import BUILTIN_CLASSES
            serve = [{"role": sp["role"], "module": sp["module"], "log": sp["log"],
                      "class": BUILTIN_CLASSES[sp["role"].rpartition("/")[2]]}
                     for sp in specs]
            self.launcher = Launcher(serve, env, logs, serve=True,
                                      on_change=self.monitor.wake)
            self.shape = shape
            self.starts += 1
        self.launcher.start_run({sp["role"]: {"argv": sp["argv"], "log": sp["log"]}
                                 for sp in specs})
        return self.launcher

    def end_run(self, procs, clean: bool, grace_s: float = 10.0) -> dict:
        """End the run's nodes; the processes stay if the run was ``clean`` and every node
        ended its run. Returns each role's exit code."""
        la = self.launcher
        if clean and la is not None and self.alive():
            try:
                la.stop_run()
                deadline = time.monotonic() + grace_s
                for p in procs:
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except (OSError, subprocess.TimeoutExpired):
                pass
            codes = {p.role: p.poll() for p in procs}
            if self.alive() and None not in codes.values():
                return codes
        codes = stop_all(procs, la)
        self.launcher = None
        return codes

    def _stop(self) -> None:
        if self.launcher is not None:
            procs = [ForkedNode(self.launcher, r, Path(os.devnull)) for r in self.roles]
            stop_all(procs, self.launcher)
            self.launcher = None

    def close(self) -> None:
        """Stop the node processes, the orchestrator's node, and free the domain id."""
        try:
            self._stop()
        finally:
            if self.monitor is not None:
                self.monitor.close()
                self.monitor = None
            if self.lock is not None:
                self.lock.close()
                self.lock = None
