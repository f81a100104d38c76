"""Import boundaries of the layout (docs/design.md, "Where things are"; house style, section 1).

- No module of laser_station outside ``laser_station/ros/`` imports rclpy, rosidl or a
  ``*_msgs`` package; the command line (``laser_station/cli.py`` and the commands' bodies,
  ``laser_station/commands/``) enters ros/ only inside functions.
- ``laser_station/physics/`` imports neither ``laser_station.sim``, ``laser_station.app``,
  ``laser_station.ros``, the scenario nor rosbags: formulas only.
- ``laser_station/sim/`` (the engine) imports neither ``laser_station.ros`` nor
  ``laser_station.app`` (the layer above it: files, plots, tables, the viewer's scene).
- ``laser_station/app/`` imports no ``laser_station.ros``.
- No two modules import each other, directly or round a circle (module-level imports).
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "laser_station"
ROS_LIBS = ("rclpy", "rosidl")


def _imports(path: Path, top_level_only: bool = False):
    tree = ast.parse(path.read_text(), filename=str(path))
    nodes = tree.body if top_level_only else ast.walk(tree)
    for node in nodes:
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.lineno, node.module
            for alias in node.names:  # "from laser_station.sim import engine"
                yield node.lineno, f"{node.module}.{alias.name}"


def _is_ros(name: str) -> bool:
    top = name.split(".")[0]
    return top.endswith("_msgs") or top in ROS_LIBS


def _imports_of(path: Path, packages: tuple) -> list:
    """(line, name) of every import of ``path`` (nested ones too) from one of ``packages``."""
    return [(line, n) for line, n in _imports(path)
            if any(n == p or n.startswith(p + ".") for p in packages)]


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = sorted(PKG.rglob("*.py"))
OUTSIDE_ROS = [p for p in MODULES if "ros" not in p.relative_to(PKG).parts]


def test_layout_found():
    names = {_module_name(p) for p in MODULES}
    for needed in ("laser_station.physics.fast", "laser_station.sim.engine",
                   "laser_station.sim.lockstep", "laser_station.app.output",
                   "laser_station.ros.nodes.propagator",
                   "laser_station.thesis.baseline", "laser_station.reproduce",
                   "laser_station.commands.graph"):
        assert needed in names, needed
    assert len(OUTSIDE_ROS) >= 25, OUTSIDE_ROS


@pytest.mark.parametrize("path", OUTSIDE_ROS, ids=lambda p: str(p.relative_to(PKG)))
def test_no_ros_import_outside_ros(path):
    top_only = path.name == "cli.py"  # the command line enters ros/ inside its functions
    bad = [(line, n) for line, n in _imports(path, top_only)
           if _is_ros(n) or (top_only and n.startswith("laser_station.ros"))]
    if path.relative_to(PKG).parts[0] == "commands":  # and so do the commands' bodies
        bad += [(line, n) for line, n in _imports(path, top_level_only=True)
                if n.startswith("laser_station.ros")]
    assert not bad, f"{path.relative_to(PKG)} imports ROS: {bad}"


@pytest.mark.parametrize("path", sorted((PKG / "physics").rglob("*.py")),
                         ids=lambda p: p.name)
def test_physics_is_formulas_only(path):
    bad = [(line, n) for line, n in _imports(path)
           if n.split(".")[0] == "rosbags" or n.startswith(("laser_station.sim",
                                                            "laser_station.app",
                                                            "laser_station.ros",
                                                            "laser_station.scenario"))]
    assert not bad, f"physics/{path.name} imports {bad}"


@pytest.mark.parametrize("path", sorted((PKG / "sim").rglob("*.py")), ids=lambda p: p.name)
def test_sim_imports_neither_ros_nor_app(path):
    bad = _imports_of(path, ("laser_station.ros", "laser_station.app"))
    assert not bad, f"sim/{path.name} imports {bad}"


@pytest.mark.parametrize("path", sorted((PKG / "app").rglob("*.py")), ids=lambda p: p.name)
def test_app_does_not_import_ros(path):
    bad = _imports_of(path, ("laser_station.ros",))
    assert not bad, f"app/{path.name} imports {bad}"


def _graph() -> dict:
    names = {_module_name(p): p for p in MODULES}
    graph = {}
    for name, path in names.items():
        deps = set()
        for _, imp in _imports(path, top_level_only=True):
            if imp in names and imp != name:
                deps.add(imp)
        graph[name] = deps
    return graph


def _cycle(graph: dict):
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if state.get(m) is None:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if state.get(n) is None:
            found = visit(n)
            if found:
                return found
    return None


def test_no_import_cycles():
    graph = _graph()
    # A package's __init__ importing its own submodules is not a cycle of two modules.
    for name, deps in graph.items():
        graph[name] = {d for d in deps if not (d.startswith(name + ".")
                                                and (PKG.parent / Path(*name.split("."))
                                                     / "__init__.py").exists())}
    assert _cycle(graph) is None, f"import cycle: {' -> '.join(_cycle(graph))}"


def test_detectors_can_fail(tmp_path):
    """The checks themselves catch a leak and a circle."""
    p = tmp_path / "leak.py"
    p.write_text("import numpy\nfrom nav_msgs.msg import Odometry\nimport rclpy.node\n")
    assert [n for _, n in _imports(p) if _is_ros(n)] == ["nav_msgs.msg", "nav_msgs.msg.Odometry",
                                                        "rclpy.node"]
    up = tmp_path / "up.py"  # a sim module reaching the layer above it, inside a function
    up.write_text("import numpy\ndef f():\n    from laser_station.app import output\n"
                  "    import laser_station.applied\n")
    assert _imports_of(up, ("laser_station.ros", "laser_station.app")) == [
        (3, "laser_station.app"), (3, "laser_station.app.output")]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
