"""``--replace``/``check-node`` commands (roles.command_of, the one place they are built):
``{python}`` and a bare leading ``python``/``python3`` are the interpreter laser-station runs
on, as it is named (not a resolved symlink), whatever PATH holds (issue 18)."""

import sys

import pytest

from laser_station.ros import orchestrator, roles

PARAMS = "/tmp/run dir/it's/params.yaml"  # a space and a quote: still one argument


@pytest.mark.parametrize("template", [
    "{python} node.py --ros-args --params-file {params}",
    "python node.py --ros-args --params-file {params}",
    "python3 node.py --ros-args --params-file {params}",
])
def test_python_is_this_interpreter_and_params_the_file(template):
    cmd = roles.command_of(template, PARAMS)
    assert cmd == [sys.executable, "node.py", "--ros-args", "--params-file", PARAMS]


def test_python_is_the_interpreter_as_named_not_resolved(monkeypatch):
    # A venv's python is a symlink to the base interpreter, which lacks the venv's packages.
    monkeypatch.setattr(sys, "executable", "/opt/my venv/bin/python")
    assert roles.command_of("python -m pkg {params}", PARAMS) == [
        "/opt/my venv/bin/python", "-m", "pkg", PARAMS]
    assert roles.command_of("env A=1 {python} x.py", PARAMS) == [
        "env", "A=1", "/opt/my venv/bin/python", "x.py"]


@pytest.mark.parametrize("template, program", [
    ("/usr/bin/python3 node.py", "/usr/bin/python3"),  # a path is the user's choice
    ("python3.11 node.py", "python3.11"),
    ("mypython node.py", "mypython"),
    ("./node python", "./node"),  # only the program, not an argument
])
def test_other_programs_are_kept(template, program):
    cmd = roles.command_of(template, PARAMS)
    assert cmd[0] == program and sys.executable not in cmd[1:]


def test_a_placeholder_in_the_params_path_is_not_expanded_again():
    cmd = roles.command_of("{python} n.py {params}", "/tmp/{python}/params.yaml")
    assert cmd == [sys.executable, "n.py", "/tmp/{python}/params.yaml"]


def test_an_unclosed_quote_is_a_run_error():
    with pytest.raises(orchestrator.RunError, match="No closing quotation"):
        roles.command_of("{python} 'n.py {params}", PARAMS)
