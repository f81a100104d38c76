"""``laser-station check-node ROLE COMMAND``: does a node keep the topic contract?

The harness starts COMMAND (``{params}`` becomes a parameter file generated from the scenario,
also in ``LASER_STATION_PARAMS``) on a domain id of its own with localhost discovery, plays the
propagator's part for ROLE (and the tracker's, for a laser controller), and checks every answer
against ``docs/topics.md``:

- tracker: states in, ``tracker/track`` (nav_msgs/Odometry) out: a NaN position below epsilon,
  a finite line of sight near the geometry above it (tolerance ``LOS_TOLERANCE_m``), the
  station id as ``child_frame_id``; every track valid as ``convert.track_problem`` judges it
  (what the laser node refuses in a run); a NaN position is a miss allowed at any step, but
  not at every step well above epsilon (a tracker that never tracks);
- laser: states and tracks (NaN tracks included) in, ``laser/force`` out: finite, zero without
  a track;
- drag: states in, ``drag/force`` out; any other ROLE is an extra force node: states in,
  ``ROLE/force`` (geometry_msgs/WrenchStamped) out.

For every step: the message type on the topic, exactly one answer, stamped with the step's
stamp, ``frame_id`` "eci", finite values, within ``timeout_s``. One step is sent twice (the
propagator's resend rule): it must be answered again, with the same message. The script walks
through the scenario's first pass: invisible, rising and approaching, culmination, receding,
set. Last comes a stop: SIGINT must end the node within ``STOP_TIMEOUT_s``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os
from pathlib import Path
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from laser_station.physics.orbits import kepler_propagate
from laser_station.ros import contract, convert, roles
from laser_station.ros.domain_lock import DomainTakenError, claim_domain_id
from laser_station.ros.errors import RunError
from laser_station.ros.processes import node_env
from laser_station.scenario import Scenario
from laser_station.sim import assembly

# A line of sight farther than this from the geometry is a wrong frame or station [m].
LOS_TOLERANCE_m = 5_000.0
# Steps this far from epsilon decide whether a track is required or forbidden [rad].
VISIBLE_MARGIN_rad = math.radians(2.0)
INVISIBLE_MARGIN_rad = math.radians(5.0)
STOP_TIMEOUT_s = 10.0
SUPPORTED = ("tracker", "laser", "drag")  # and any extra force ROLE


@dataclass
class Step:
    """One scripted step: the state at t_ns and what the geometry says about it."""

    t_ns: int
    y: np.ndarray
    visible: bool | None  # True/False well inside/outside the cone; None near epsilon
    track: tuple | None  # (los, v_rel) of the built-in tracker, None when not visible
    label: str


def script(s: Scenario, n_pass_steps: int = 8) -> list[Step]:
    """Steps through the first pass of ``s``: before, rising, approaching, receding, after.

    Two-body states (the harness needs realistic geometry, not an exact trajectory).
    """
    tracker = assembly.make_tracker(s)
    y0 = assembly.initial_state(s)
    eps = tracker.min_elevation_rad

    def state(t_s):
        r, v = kepler_propagate(y0[:3], y0[3:], t_s) if t_s > 0 else (y0[:3], y0[3:])
        return np.concatenate((np.asarray(r, float), np.asarray(v, float)))

    grid = np.arange(0.0, 6.0 * 3600.0, 5.0)
    rise = set_ = None
    for t in grid:
        tr = tracker.track(float(t), *np.split(state(float(t)), 2))
        if rise is None and tr.elevation_rad >= eps + VISIBLE_MARGIN_rad:
            rise = float(t)
        elif rise is not None and tr.elevation_rad < eps + VISIBLE_MARGIN_rad:
            set_ = float(t) - 5.0
            break
    if rise is None or set_ is None or set_ <= rise:
        raise ValueError("the scenario has no pass above epsilon within 6 h: the check needs "
                         "one (use the default scenario)")
    times = [0.0, max(rise - 120.0, 1.0), rise - 60.0] if rise > 121.0 else [0.0]
    times += list(np.linspace(rise, set_, n_pass_steps))
    times += [set_ + 120.0, set_ + 600.0]
    steps = []
    for k, t in enumerate(times):
        y = state(t)
        tr = tracker.track(t, y[:3], y[3:])
        if tr.elevation_rad >= eps + VISIBLE_MARGIN_rad:
            visible = True
        elif tr.elevation_rad < eps - INVISIBLE_MARGIN_rad:
            visible = False
        else:
            visible = None
        rr = tr.range_rate_m_s
        label = (f"step {k} (t = {t:.1f} s, elevation {math.degrees(tr.elevation_rad):.1f} deg"
                 + (", approaching" if tr.visible and rr < 0 else
                    ", receding" if tr.visible else ", below epsilon") + ")")
        steps.append(Step(round(t * convert.NS_PER_S), y, visible,
                          (tr.los_eci_m, tr.v_rel_eci_m_s) if tr.visible else None, label))
    return steps


def output_topic(role: str) -> contract.TopicSpec:
    """The contract entry of what ROLE publishes."""
    if role == "tracker":
        return contract.TRACK
    if role == "laser":
        return contract.LASER_FORCE
    if role == "drag":
        return contract.DRAG_FORCE
    return contract.TopicSpec(f"{role}/force", contract.DRAG_FORCE.msg_type, contract.QOS_LOCKSTEP,
                              role, contract.FRAME_ECI, "N", "an extra force")


def _finite(*values) -> bool:
    return all(math.isfinite(v) for v in values)


class Checker:
    """The harness node (a private context) and the checks."""

    def __init__(self, role: str, s: Scenario, domain_id: int, timeout_s: float, env: dict):
        from laser_station.ros import transport
        from laser_station.ros.nodes.base import PrivateNode
        self.role, self.s, self.timeout_s = role, s, timeout_s
        self.proc = None  # the node's process (wait_for_node)
        self.answered = 0  # steps it answered
        self.out = output_topic(role)
        # The node's environment (transport, ROS_LOG_DIR in the check's folder) while rclpy
        # starts here: nothing is written to ~/.ros/log.
        with transport.environ(env):
            self._private = PrivateNode("laser_station_check_node", domain_id)
        self.node, self.executor = self._private.node, self._private.executor
        self.state_pub = self.node.create_publisher(contract.STATE.type_class, contract.STATE.name,
                                                    contract.STATE.qos)
        self.track_pub = None
        if role == "laser":
            self.track_pub = self.node.create_publisher(contract.TRACK.type_class,
                                                        contract.TRACK.name, contract.TRACK.qos)
        self.sub = self.node.create_subscription(self.out.type_class, self.out.name,
                                                 self._on_answer, self.out.qos)
        self.answers: list = []
        self.violations: list[str] = []
        # Stamps of the steps well above epsilon that got a track, and that got none (NaN).
        self.tracked: set[int] = set()
        self.misses: set[int] = set()

    def _on_answer(self, msg) -> None:
        self.answers.append(msg)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            self.executor.spin_once(timeout_sec=min(left, 0.05))

    def violation(self, text: str) -> None:
        self.violations.append(text)

    # --- start-up ------------------------------------------------------------------------------

    def wait_for_node(self, proc: subprocess.Popen, start_timeout_s: float) -> bool:
        """Wait until the node publishes our output topic and subscribes to its inputs."""
        inputs = [contract.STATE.name] + ([contract.TRACK.name] if self.role == "laser" else [])
        end = time.monotonic() + start_timeout_s
        self.proc = proc

        def exited() -> bool:
            if proc.poll() is None:
                return False
            self.violation(exit_before_answer(proc.poll()))
            return True

        while time.monotonic() < end:
            self.spin(0.1)
            if exited():
                return False
            infos = self.node.get_publishers_info_by_topic(self.out.name)
            if infos and all(self.node.count_subscribers(t) > 0 for t in inputs):
                types = {i.topic_type for i in infos}
                if types != {self.out.msg_type}:
                    self.violation(f"{self.out.name} has type {', '.join(sorted(types))}; "
                                   f"expected {self.out.msg_type}")
                    return False
                if self.sub.get_publisher_count() > 0 and \
                        self.state_pub.get_subscription_count() > 0:
                    self.spin(0.5)  # endpoint matching in both directions
                    return not exited()  # it may refuse its scenario once it is built
        missing = [f"a publisher on {self.out.name}"] if not \
            self.node.get_publishers_info_by_topic(self.out.name) else []
        missing += [f"a subscriber on {t}" for t in inputs if self.node.count_subscribers(t) == 0]
        self.violation(f"the node did not join the graph within {start_timeout_s:g} s: missing "
                       + ", ".join(missing))
        return False

    # --- one step ------------------------------------------------------------------------------

    def send(self, step: Step, nan_track: bool = False) -> list:
        """Publish the step's inputs; return the answers that arrived (up to a short grace)."""
        self.answers.clear()
        state = convert.state_msg(step.t_ns, step.y)
        self.state_pub.publish(state)
        if self.track_pub is not None:
            if step.track is None or nan_track:
                los = vrel = np.full(3, np.nan)
            else:
                los, vrel = step.track
            self.track_pub.publish(convert.track_msg(step.t_ns, self.s.station.name, los, vrel))
        end = time.monotonic() + self.timeout_s
        while time.monotonic() < end and not self.answers and not self.gone():
            self.spin(0.02)
        if self.answers:
            self.spin(0.3)  # a second answer to the same step would show up by now
        return list(self.answers)

    def gone(self) -> bool:
        """The node's process has exited (its exit is the violation, not the steps it then
        could not answer)."""
        return self.proc is not None and self.proc.poll() is not None

    def check_answers(self, step: Step, answers: list, nan_track: bool = False,
                      most: int = 1) -> None:
        where = f"{self.out.name}, {step.label}"
        if answers:
            self.answered += 1
        if not answers:
            self.violation(f"{where}: no answer within {self.timeout_s:g} s (a missed step)")
            return
        right = [m for m in answers if convert.ns_from_time(m.header.stamp) == step.t_ns]
        for m in answers:
            t_ns = convert.ns_from_time(m.header.stamp)
            if t_ns != step.t_ns:
                self.violation(f"{where}: stamp {t_ns} ns, expected the step's stamp "
                               f"{step.t_ns} ns")
        if len(right) > most:
            self.violation(f"{where}: {len(right)} answers; expected exactly one"
                           + (" per input message" if most > 1 else ""))
        for m in answers[:1]:
            if m.header.frame_id != contract.FRAME_ECI:
                self.violation(f"{where}: frame_id {m.header.frame_id!r}, expected "
                               f"{contract.FRAME_ECI!r}")
            if self.role == "tracker":
                self._check_track(where, step, m)
            else:
                self._check_force(where, step, m, nan_track)

    def _check_track(self, where: str, step: Step, m) -> None:
        p = m.pose.pose.position
        nan = math.isnan(p.x)  # in all three, once track_values_problem has passed it
        if m.child_frame_id != self.s.station.name:
            self.violation(f"{where}: child_frame_id {m.child_frame_id!r}, expected the station "
                           f"id {self.s.station.name!r}")
        problem = convert.track_values_problem(m)  # what the laser node refuses in a run
        if problem:
            self.violation(f"{where}: {problem}")
            return
        if nan:
            if step.visible:
                self.misses.add(step.t_ns)
            return  # no track: required below epsilon, allowed above it (a miss, a lost track)
        if step.visible:
            self.tracked.add(step.t_ns)
        if step.visible is False:
            self.violation(f"{where}: a track below epsilon; expected a NaN position (no track)")
            return
        if step.track is not None:
            err = float(np.linalg.norm(np.array([p.x, p.y, p.z]) - step.track[0]))
            if err > LOS_TOLERANCE_m:
                self.violation(f"{where}: line of sight {err / 1e3:.1f} km from the geometry "
                               f"(tolerance {LOS_TOLERANCE_m / 1e3:g} km): not debris minus "
                               "station in eci?")

    def _check_force(self, where: str, step: Step, m, nan_track: bool) -> None:
        f = m.wrench.force
        if not _finite(f.x, f.y, f.z):
            self.violation(f"{where}: non-finite force ({f.x}, {f.y}, {f.z}) N")
            return
        if self.role == "laser" and (step.track is None or nan_track) and (f.x, f.y, f.z) != \
                (0.0, 0.0, 0.0):
            self.violation(f"{where}: force ({f.x:.3g}, {f.y:.3g}, {f.z:.3g}) N without a "
                           "track; expected zero")

    # --- the script ----------------------------------------------------------------------------

    def run_script(self, steps: list[Step]) -> None:
        resend_at = next((k for k, st in enumerate(steps) if st.visible), len(steps) // 2)
        for k, step in enumerate(steps):
            # The laser also gets a lost track in the middle of the pass.
            nan_track = self.role == "laser" and k == resend_at + 2 and step.track is not None
            answers = self.send(step, nan_track)
            if not answers and self.gone():
                return  # the exit is said once (check), not as every step it left unanswered
            self.check_answers(step, answers, nan_track)
            if k == resend_at and answers:
                again = self.send(step, nan_track)
                resent = Step(step.t_ns, step.y, step.visible, step.track,
                              step.label + " sent again")
                # A resent step reaches a laser controller twice (state and track again).
                self.check_answers(resent, again, nan_track,
                                   most=2 if self.track_pub is not None else 1)
                if again and not _same(answers[0], again[0]):
                    self.violation(f"{self.out.name}, {resent.label}: a different answer; the "
                                   "resend rule asks for the same message")
        if self.role == "tracker" and self.misses and not self.tracked:
            self.violation(f"{self.out.name}: a non-finite (NaN) line of sight at every one "
                           f"of the {len(self.misses)} steps well above epsilon (elevation at "
                           f"least epsilon + {math.degrees(VISIBLE_MARGIN_rad):g} deg): a "
                           "tracker that never tracks; NaN is for a miss or a lost track")

    def close(self) -> None:
        self._private.close()


def exit_before_answer(code) -> str:
    """The violation of a node that exited before it answered a step (it did not start, or
    refused its scenario)."""
    return f"the node exited with status {code} before it answered a step"


def _same(a, b) -> bool:
    """Two answers carry the same values (NaN equals NaN)."""
    def values(m):
        if hasattr(m, "wrench"):
            f = m.wrench.force
            return (f.x, f.y, f.z)
        p, v = m.pose.pose.position, m.twist.twist.linear
        return (p.x, p.y, p.z, v.x, v.y, v.z)
    return all((x == y) or (math.isnan(x) and math.isnan(y))
               for x, y in zip(values(a), values(b)))


def check(role: str, command: str | None, s: Scenario, *, domain_id: int | None = None,
          timeout_s: float = 5.0, start_timeout_s: float = 60.0, log=None) -> list[str]:
    """Start ``command`` (None: the built-in node) for ``role`` and return the violations.

    The check's folder (parameter file, the node's log, rcl's logs) is a new temporary one,
    removed at the end, also when the check fails or is interrupted.
    """
    if role in ("propagator", "recorder"):
        raise ValueError(f"check-node checks a tracker, laser, drag or extra force node, not "
                         f"the {role}")
    if not roles.ROLE_NAME.fullmatch(role):  # it names the node's topic and log file
        raise ValueError(f"role {role[:60]!r}: expected a ROS name (letters, digits and _, "
                         "starting with a letter, at most 63), or STATION/tracker, "
                         "STATION/laser")
    station, _, base = role.rpartition("/")
    if station:  # a network station's node: the same node, checked in that station's view
        if base not in roles.STATION_ROLES or station not in s.station_names():
            raise ValueError(f"role {role[:60]!r}: expected STATION/tracker or STATION/laser "
                             f"with a station of the scenario: {', '.join(s.station_names())}")
        s, role = s.for_station(station), base
    elif s.is_network and role in roles.STATION_ROLES:
        raise ValueError(f"role {role!r} in a station network; expected STATION/{role}, one "
                         f"of {', '.join(f'{n}/{role}' for n in s.station_names())}")
    domain_id, lock = claim_domain_id(domain_id)
    try:
        work = Path(tempfile.mkdtemp(prefix="laser_station_check_"))
    except BaseException:
        lock.close()
        raise
    try:
        return _check_in(work, role, command, s, domain_id, timeout_s, start_timeout_s, log)
    finally:
        lock.close()
        shutil.rmtree(work, ignore_errors=True)


def _check_in(work: Path, role: str, command: str | None, s: Scenario, domain_id: int,
              timeout_s: float, start_timeout_s: float, log) -> list[str]:
    """:func:`check`'s body, in the folder ``work``."""
    from laser_station.ros.params_file import write_params_file
    params_file = work / "params.yaml"
    extra = [] if role in SUPPORTED else [f"{role}/force"]
    write_params_file(params_file, s, roles.params_for(s, work, False, "mcap", extra))
    env = node_env(domain_id, work / "ros", localhost=True)
    env["LASER_STATION_PARAMS"] = str(params_file)
    if command is None:
        cmd = roles.builtin_command(role, params_file)
    else:
        cmd = roles.command_of(command, params_file)
    log_path = work / f"{role}.log"
    checker = None
    with open(log_path, "w") as log_fh:
        try:
            proc = subprocess.Popen(cmd, env=env, stdout=log_fh, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, start_new_session=True)
        except OSError as exc:
            raise RunError(f"cannot start {shlex.join(cmd)[:120]}: "
                                        f"{exc.strerror or exc}") from None
        try:
            checker = Checker(role, s, domain_id, timeout_s, env)
            joined = checker.wait_for_node(proc, start_timeout_s)
            if joined:
                checker.run_script(script(s))
            if proc.poll() is not None:
                if joined:  # an exit before that is said by wait_for_node
                    # A node that refuses its scenario once built may have shown its
                    # endpoints first (on a loaded machine, for seconds): the same line.
                    checker.violation(
                        f"the node exited with status {proc.poll()} during the check"
                        if checker.answered else exit_before_answer(proc.poll()))
            else:
                os.killpg(proc.pid, signal.SIGINT)
                try:
                    proc.wait(timeout=STOP_TIMEOUT_s)
                except subprocess.TimeoutExpired:
                    checker.violation(f"the node did not stop within {STOP_TIMEOUT_s:g} s of "
                                      "SIGINT")
        finally:
            if proc.poll() is None:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                proc.wait()
            violations = list(checker.violations) if checker is not None else []
            if checker is not None:
                checker.close()
    if violations and log is not None:
        tail = log_path.read_text(errors="replace").strip().splitlines()[-5:]
        if tail:
            log("node log (last lines): " + " | ".join(tail))
    return violations


def _error(exc) -> None:
    from laser_station.scenario import error_line
    print(error_line(exc), file=sys.stderr)


def main(role: str, command: str | None, s: Scenario, domain_id: int | None,
         timeout_s: float) -> int:
    """The command line's body: print each violation, or "conforms"; 0 conforms, 1 not."""
    try:
        violations = check(role, command, s, domain_id=domain_id, timeout_s=timeout_s,
                           log=lambda text: print(text, file=sys.stderr))
    except (ValueError, DomainTakenError) as exc:
        _error(exc)
        return 2
    except RunError as exc:  # a command that cannot start, an unclosed quote
        _error(exc)
        return 1
    except KeyboardInterrupt:  # the node is stopped and the check's folder removed
        print(f"laser-station: check-node {role}: interrupted", file=sys.stderr)
        return 130
    for v in violations:
        print(f"violation: {v}")
    if violations:
        print(f"{role}: {len(violations)} contract violation(s)")
        return 1
    print(f"{role}: conforms")
    return 0
