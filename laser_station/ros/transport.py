"""How the processes of a run find each other: Fast DDS over UDP, never shared memory.

The stack's own one-host mode (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) makes rmw_fastrtps
add Fast DDS's shared-memory transport, whose ports (``/dev/shm/fastrtps_port7000`` and up)
every participant on the machine shares, whatever its domain. A process killed (SIGKILL, which
the orchestrator sends to a node that ignores SIGINT) or stopped (SIGSTOP, a debugger) while it
opens such a port leaves it half made, and from then on every new participant on the machine
that opens the same port waits forever inside ``rmw_create_node`` (measured: one wedged port
turned every later run into "graph not connected after 60 s" until /dev/shm was cleaned; seen
on CI after the silent-node test). So:

- one host (:func:`localhost_env`): the participant profile ``fastdds_localhost.xml``: UDP on
  the loopback interface only, discovery by unicast to 127.0.0.1 (what LOCALHOST does, without
  the shared memory), and ``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT`` so that rmw leaves
  the profile's transports alone;
- across hosts (:func:`network_env`): Fast DDS's built-in transports restricted to UDPv4
  (``FASTDDS_BUILTIN_TRANSPORTS``), discovery as the user configures it (multicast,
  ``ROS_STATIC_PEERS`` or a discovery server).

A profile file of the user's own (``FASTRTPS_DEFAULT_PROFILES_FILE`` already set) is kept: it
then decides the transports.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

PROFILE = Path(__file__).with_name("fastdds_localhost.xml")
PROFILE_VAR = "FASTRTPS_DEFAULT_PROFILES_FILE"
RANGE_VAR = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def localhost_env(env: dict) -> dict:
    """Set ``env`` (a process environment, changed in place and returned) for a one-host run."""
    env[RANGE_VAR] = "SYSTEM_DEFAULT"
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated; it would ask rmw for LOCALHOST again
    if env.get(PROFILE_VAR, str(PROFILE)) == str(PROFILE):
        env[PROFILE_VAR] = str(PROFILE)
    env.pop("FASTDDS_BUILTIN_TRANSPORTS", None)  # the profile decides
    return env


def network_env(env: dict) -> dict:
    """Set ``env`` for a run across hosts: discovery as configured, UDP only."""
    if env.get(PROFILE_VAR) == str(PROFILE):
        env.pop(PROFILE_VAR)  # ours is for one host; a user's own stays
        if env.get(RANGE_VAR) == "SYSTEM_DEFAULT":
            env.pop(RANGE_VAR)
    env.setdefault("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4")
    return env


@contextlib.contextmanager
def process_env(localhost: bool):
    """This process's environment set as :func:`localhost_env` or :func:`network_env` while
    a participant is created in it (rcl and Fast DDS read it then), restored afterwards.

    Fast DDS loads its default profile file once a process: the first participant decides
    for every later one in the same process.
    """
    with environ((localhost_env if localhost else network_env)(dict(os.environ))):
        yield


@contextlib.contextmanager
def environ(env: dict):
    """This process's environment replaced by ``env`` (a whole environment), restored
    afterwards."""
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(env)
    try:
        yield
    finally:
        os.environ.clear()
        os.environ.update(saved)


def shared_memory_ports(pid: int | str = "self") -> list[str]:
    """The Fast DDS shared-memory files a process has mapped (Linux ``/proc``): none for a
    process set up by this module."""
    try:
        maps = Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return []
    return sorted({line.split()[-1] for line in maps.splitlines()
                   if "/dev/shm/fastrtps" in line})
