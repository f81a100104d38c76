"""The laser node's stamp pairing: the track and the state of one step, matched by stamp.

Plain bookkeeping, tested without DDS (``test/unit/test_lockstep.py``); the laser node
(``ros/nodes/laser.py``) is its one client.
"""

from __future__ import annotations

from collections import deque


class StampPairing:
    """Pairs two inputs of one step by stamp (the laser node's track and state).

    :meth:`add` returns the pair once both halves of a stamp have arrived, and drops every
    older unpaired half; a stamp already answered is reported by :meth:`answered`, so that a
    resent step gets the same answer again.

    ``reference``: the half whose stamps are the steps' (the state, which the time master
    sends); :meth:`stray` then finds a half of the other kind that can pair with no step.

    Parameters
    ----------
    reference : 0, 1 or None
        The half that defines the steps (None: no check).
    keep : int
        How many of the latest step stamps are remembered (a late answer to a resent step
        comes within one or two steps).
    """

    def __init__(self, reference: int | None = None, keep: int = 64):
        self._halves: tuple[dict, dict] = ({}, {})
        self.last_t_ns: int | None = None
        self.reference = reference
        self._steps: deque[int] = deque(maxlen=keep)  # the reference's stamps, as they came

    def answered(self, t_ns: int) -> bool:
        """``t_ns`` is the last stamp paired (a resend: answer it again)."""
        return self.last_t_ns == t_ns

    def add(self, which: int, t_ns: int, value):
        """Half ``which`` (0 or 1) of stamp ``t_ns``; the pair (value0, value1) or None."""
        if which == self.reference and t_ns not in self._steps:
            self._steps.append(t_ns)
        if self.answered(t_ns):
            return None
        mine, other = self._halves[which], self._halves[1 - which]
        mine[t_ns] = value
        if t_ns not in other:
            return None
        pair = [None, None]
        pair[which], pair[1 - which] = mine.pop(t_ns), other.pop(t_ns)
        for half in self._halves:
            for old in [k for k in half if k < t_ns]:
                del half[old]
        self.last_t_ns = t_ns
        return tuple(pair)

    def stray(self) -> tuple[int, int] | None:
        """(its stamp, the latest step's stamp) of a held half that no step can pair, or None.

        The lockstep has one step in flight, and the time master moves on only once this
        node has answered: so this node sees every step's state, and while the latest step is
        unanswered no later step exists. A half stamped with no step seen and earlier than the
        latest step, or later than it while it is unanswered, is stamped wrong (off by as
        little as 1 ns); one later than an answered step may be the next step's, arrived
        before its state, and waits for it. Older than the ``keep`` steps remembered: not
        judged.
        """
        held = self._halves[1 - self.reference] if self.reference is not None else None
        if not held or not self._steps:
            return None
        latest, first = max(self._steps), min(self._steps)
        full = len(self._steps) == self._steps.maxlen
        for t_ns in held:
            if t_ns in self._steps or (full and t_ns < first):
                continue
            if t_ns < latest or not self.answered(latest):
                return t_ns, latest
        return None
