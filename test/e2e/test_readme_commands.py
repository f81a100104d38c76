"""The plug-in commands of the README and the examples' READMEs run as written, from a plain
shell: the venv not activated, not on PATH, nothing sourced (issue 18: ``python
examples/...`` ran PATH's python, which has no rclpy, and failed with "No module named
'nav_msgs'").

Every ``laser-station run ... --replace`` and ``laser-station check-node`` line of their code
blocks that starts an example runs through bash with ``laser-station`` as the venv's script
(the README: "`laser-station` is `.venv/bin/laser-station`"). Runs are cut short (``--set
stop.max_duration_s``) and write to a temporary folder; check-node runs as written. The
phipps example's refusal of the default scenario, with the newcomer's bare ``python``, must
print the one line its README shows.
"""

import os
from pathlib import Path
import re
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "docs" / "plugins.md",
        *sorted((ROOT / "examples").glob("*/README.md"))]
VENV_BIN = Path(sys.executable).parent
LASER_STATION = VENV_BIN / "laser-station"
RUN_SHORT = "--set stop.max_duration_s=600 --quiet"  # a few steps: the plug-in answers them
AT_ONCE = 4  # commands running together (each is a graph of processes; CI has two cores)
TIMEOUT_S = 300.0  # for all of them, on a loaded machine


def readme_commands() -> dict[str, list[str]]:
    """{command line: [files that show it]} for each plug-in command in DOCS' code blocks
    (continuation lines joined)."""
    found = {}
    for path in DOCS:
        for block in re.findall(r"^```[^\n]*\n(.*?)^```", path.read_text(), re.M | re.S):
            for line in block.replace("\\\n", " ").splitlines():
                line = " ".join(line.split())
                if line.startswith("laser-station ") and "examples/" in line and (
                        " --replace " in line or line.startswith("laser-station check-node ")):
                    found.setdefault(line, []).append(str(path.relative_to(ROOT)))
    return found


COMMANDS = readme_commands()
PHIPPS_README = (ROOT / "examples" / "phipps_laser" / "README.md").read_text()
REFUSAL = re.search(r"^phipps_laser: laser\.model = .*$", PHIPPS_README, re.M)[0]
# The newcomer's command: check-node on the default scenario, a bare python.
PHIPPS_CHECK = next(c for c in COMMANDS if c.startswith("laser-station check-node laser "))
REFUSED = PHIPPS_CHECK.replace(" --set laser.model=pulsed", "").replace("{python}", "python")


def plain_shell_env() -> dict:
    """This process's environment as a shell's without the venv: no venv directory on PATH, and
    nothing of the ROS wheels' start-up hook (its LD_LIBRARY_PATH and the flag that says it
    ran) nor of an activated venv; no ROS_LOG_DIR either."""
    drop = {"_ROS_WHEELS_BOOTSTRAP_COMPLETE", "LD_LIBRARY_PATH", "VIRTUAL_ENV", "PYTHONHOME",
            "PYTHONPATH", "ROS_LOG_DIR"}
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["PATH"] = os.pathsep.join(
        p for p in env.get("PATH", os.defpath).split(os.pathsep)
        if p and Path(p).resolve() != VENV_BIN.resolve())
    return env


def shell_line(command: str, out: Path) -> str:
    """``command`` as the test types it: laser-station by the path the README gives, a run cut
    short into ``out``."""
    assert command.startswith("laser-station ")
    line = str(LASER_STATION) + command[len("laser-station"):]
    if " --replace " in command:
        line += f" {RUN_SHORT} --out {out}"
    return line


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """Every command, AT_ONCE at a time, from ROOT in a plain shell: command -> (finished
    process, its run folder)."""
    assert LASER_STATION.exists(), f"{LASER_STATION}: the venv's laser-station script"
    env = plain_shell_env()
    assert not any(Path(p).resolve() == VENV_BIN.resolve()
                   for p in env["PATH"].split(os.pathsep))
    base = tmp_path_factory.mktemp("readme")
    todo = [(c, base / f"run{i}") for i, c in enumerate([*COMMANDS, REFUSED])]
    running, done = {}, {}
    end = time.monotonic() + TIMEOUT_S
    try:
        while todo or running:
            while todo and len(running) < AT_ONCE:
                command, out = todo.pop(0)
                with open(f"{out}.stdout", "w") as o, open(f"{out}.stderr", "w") as e:
                    running[command] = (subprocess.Popen(
                        ["bash", "-c", shell_line(command, out)], cwd=ROOT, env=env,
                        stdout=o, stderr=e), out)
            for command, (p, out) in list(running.items()):
                if p.poll() is not None:
                    done[command] = (subprocess.CompletedProcess(
                        p.args, p.returncode, Path(f"{out}.stdout").read_text(),
                        Path(f"{out}.stderr").read_text()), out)
                    del running[command]
            assert time.monotonic() < end, f"still running after {TIMEOUT_S:g} s: {running}"
            time.sleep(0.2)
    finally:
        for p, _ in running.values():
            p.kill()
            p.wait()
    return done


def test_the_readmes_show_each_example_in_a_run_and_a_check():
    """What the other tests run: every example has both commands, the README one too."""
    for name, role in [("noisy_tracker", "tracker"), ("phipps_laser", "laser"),
                       ("srp_force", "srp")]:
        script = f"examples/{name}/{name}.py"
        mine = [c for c in COMMANDS if script in c]
        assert any(f"--replace {role}=" in c for c in mine), (name, list(COMMANDS))
        assert any(c.startswith(f"laser-station check-node {role} ") for c in mine), name
        assert all(f"examples/{name}/README.md" in COMMANDS[c] for c in mine), name
    assert any("README.md" in files for files in COMMANDS.values())
    assert all('"{python} examples/' in c for c in COMMANDS)  # the documented form


@pytest.mark.parametrize("command", [c for c in COMMANDS if " --replace " in c])
def test_run_with_an_example_replaced(command, ran):
    proc, out = ran[command]
    assert proc.returncode == 0, proc.stderr[-3000:]
    role = re.search(r" --replace (\w+)=", command)[1]
    assert (out / "summary.json").exists()
    assert "Traceback" not in (out / "logs" / f"{role}.log").read_text()


@pytest.mark.parametrize("command", [c for c in COMMANDS
                                     if c.startswith("laser-station check-node ")])
def test_check_node_of_an_example_conforms(command, ran):
    proc, _ = ran[command]
    role = command.split()[2]
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == f"{role}: conforms"


def test_phipps_refuses_the_default_scenario_in_one_line(ran):
    proc, _ = ran[REFUSED]
    assert proc.returncode == 1, proc.stdout + proc.stderr
    # The node's log, as check-node shows it, is the README's line and nothing more: no
    # traceback of int(), and a bare python that was the venv's (PATH's has no laser_station).
    assert f"node log (last lines): {REFUSAL}\n" in proc.stderr, proc.stderr
    assert proc.stdout.splitlines() == [
        "violation: the node exited with status 1 before it answered a step",
        "laser: 1 contract violation(s)"]
