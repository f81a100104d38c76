"""The propagator node's step barrier: one answer per topic for step k, resend and timeout.

Pure bookkeeping on wall time, so that the rules are tested without DDS
(``test/unit/test_lockstep.py``); the propagator node (``ros/nodes/propagator.py``) is its one
client.
"""

from __future__ import annotations

import numpy as np


class StepBarrier:
    """Step k of the propagator node: one answer stamped t_k per force and ack topic.

    Pure bookkeeping on wall time (seconds from any monotonic clock), so the resend and timeout
    rules are tested without DDS.

    Parameters
    ----------
    force_topics, ack_topics : list of str
    resend_s : float, s
        Resend the step when it has no complete answer this long after it was (re)sent.
    timeout_s : float, s
        Give up on the step this long after it was first sent.
    data_topics : list of str
        Topics whose stamped value of step k is awaited too (a pulsed laser's beam).
    first_resend_s : float or None, s
        ``resend_s`` of the first step (None: the same). At start-up a message can be lost
        while the endpoints of other nodes still match one another; a quick resend costs
        nothing (every answer is repeated, every repeat ignored), a fixed wait before the
        first step costs every run.
    first_timeout_s : float or None, s
        ``timeout_s`` of the first step (None: the same): start-up, where a node may load or
        compile at its first message, or a loaded machine start it late.
    """

    def __init__(self, force_topics, ack_topics, resend_s: float, timeout_s: float,
                 data_topics=(), first_resend_s: float | None = None,
                 first_timeout_s: float | None = None):
        self.first_resend_s = float(resend_s if first_resend_s is None else first_resend_s)
        self.first_timeout_s = float(timeout_s if first_timeout_s is None else first_timeout_s)
        self.opened = 0  # steps opened so far
        self.force_topics = list(force_topics)
        self.ack_topics = list(ack_topics)
        self.data_topics = list(data_topics)
        self.data: dict = {}
        self.resend_s = float(resend_s)
        self.timeout_s = float(timeout_s)
        self.t_ns = -1
        self.forces: dict[str, np.ndarray] = {}
        self.acks: set[str] = set()
        self.opened_s = 0.0
        self.sent_s = 0.0
        self.resends = 0

    def open(self, t_ns: int, now_s: float) -> None:
        """Step ``t_ns`` is published: forget the last step's answers."""
        self.t_ns = int(t_ns)
        self.opened += 1
        self.forces = {}
        self.acks = set()
        self.data = {}
        self.opened_s = self.sent_s = now_s

    def offer_force(self, topic: str, t_ns: int, force_N: np.ndarray) -> bool:
        """A force answer; True if it counts (an earlier step's or a repeated one does not)."""
        if t_ns != self.t_ns or topic in self.forces or topic not in self.force_topics:
            return False
        self.forces[topic] = force_N
        return True

    def offer_ack(self, topic: str, t_ns: int) -> bool:
        """An acknowledgement; True if it counts."""
        if t_ns != self.t_ns or topic not in self.ack_topics:
            return False
        self.acks.add(topic)
        return True

    def offer_data(self, topic: str, t_ns: int, value) -> bool:
        """A data answer (``data_topics``); True if it counts."""
        if t_ns != self.t_ns or topic in self.data or topic not in self.data_topics:
            return False
        self.data[topic] = value
        return True

    @property
    def complete(self) -> bool:
        return (len(self.forces) == len(self.force_topics)
                and len(self.acks) == len(self.ack_topics)
                and len(self.data) == len(self.data_topics))

    def ordered_forces(self) -> dict[str, np.ndarray]:
        """The forces in ``force_topics`` order (the sum is taken in this order)."""
        return {t: self.forces[t] for t in self.force_topics}

    def missing(self) -> list[str]:
        """The topics that have not answered this step."""
        return ([t for t in self.force_topics if t not in self.forces]
                + [t for t in self.ack_topics if t not in self.acks]
                + [t for t in self.data_topics if t not in self.data])

    @property
    def step_timeout_s(self) -> float:
        """The current step's timeout (s): ``first_timeout_s`` for the first, else
        ``timeout_s``."""
        return self.first_timeout_s if self.opened == 1 else self.timeout_s

    def poll(self, now_s: float) -> str:
        """``"wait"``, ``"resend"`` (then call :meth:`resent`) or ``"timeout"``."""
        if self.complete:
            return "wait"
        if now_s - self.opened_s > self.step_timeout_s:
            return "timeout"
        if now_s - self.sent_s > (self.first_resend_s if self.opened == 1 else self.resend_s):
            return "resend"
        return "wait"

    def resent(self, now_s: float) -> None:
        """The step was published again."""
        self.sent_s = now_s
        self.resends += 1
