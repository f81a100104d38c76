"""Every import of laser_station is declared where its installer looks (issue 18).

- requirements.txt: each top-level name a module of ``laser_station/`` imports (anywhere in
  the module, a function's import too) is the standard library, the package itself, or comes
  from a distribution requirements.txt lists. The ROS 2 wheels are the exception that needs a
  mapping: ``rclpy`` and ``nav_msgs`` come from ``ros-rclpy`` and ``ros-nav-msgs`` (and the
  ``rclpy``/``nav_msgs`` egg-info those wheels carry), which the listed meta wheels
  ``ros-jazzy-rclpy`` and ``ros-jazzy-common-interfaces`` install; so a ``ros-*`` wheel that a
  listed ``ros-jazzy-*`` installs counts as listed. Nothing else does: ``lz4`` comes in with
  rosbags, but a module importing it must list it.
- package.xml: each ROS package a module imports (a name from a ``ros-*`` wheel) is a
  ``<depend>`` or ``<exec_depend>``, so that rosdep and colcon see it.
"""

from pathlib import Path
import xml.etree.ElementTree as ET

import pytest
import runtime_only as ro
from test_import_boundaries import MODULES, PKG, _imports

ROOT = PKG.parent
PACKAGE_XML = ROOT / "package.xml"


def _top_names(paths, root: Path = ROOT) -> dict[str, list[str]]:
    """Top-level import names of the modules (absolute imports): {name: ["path:line", ...]}."""
    out: dict[str, list[str]] = {}
    for path in paths:
        for line, name in _imports(path):
            out.setdefault(name.split(".")[0], []).append(f"{path.relative_to(root)}:{line}")
    return out


def undeclared_imports(names: dict, declared: set[str]) -> dict[str, str]:
    """{import name: why} for each name not from a declared distribution."""
    bad = {}
    for name, where in sorted(names.items()):
        if ro.needs_no_distribution(name):
            continue
        dists = ro.distributions_of(name)
        if not dists:
            bad[name] = f"no installed distribution provides it ({where[0]})"
        elif not dists & declared:
            bad[name] = (f"from {', '.join(sorted(dists))}, not in requirements.txt "
                         f"({where[0]})")
    return bad


def ros_packages(names) -> set[str]:
    """The imported names that ROS 2 wheels provide (ROS packages: rclpy, *_msgs, ...)."""
    return {n for n in names if any(d.startswith(ro.ROS_PREFIX)
                                    for d in ro.distributions_of(n))}


def package_xml_depends(text: str) -> set[str]:
    """The package names of package.xml's <depend> and <exec_depend> entries."""
    root = ET.fromstring(text)
    return {e.text.strip() for tag in ("depend", "exec_depend") for e in root.iter(tag)}


NAMES = _top_names(MODULES)
DECLARED = ro.declared(ro.listed())


def test_the_walk_sees_the_imports_that_matter():
    # A function's import (the bag's recovery read) and the ROS wheels are in the walk.
    assert "mcap" in NAMES and any("ros/bag.py" in w for w in NAMES["mcap"])
    assert {"rclpy", "nav_msgs", "sensor_msgs", "numpy", "yaml"} <= set(NAMES)
    # The ROS mapping: rclpy comes from ros-rclpy, which the listed meta wheel installs.
    assert "ros-rclpy" in ro.distributions_of("rclpy") and "ros-rclpy" in DECLARED
    assert "ros-jazzy-rclpy" in DECLARED and "ros-sensor-msgs" in DECLARED


def test_every_import_is_in_requirements_txt():
    assert undeclared_imports(NAMES, DECLARED) == {}


@pytest.mark.parametrize("source, name", [
    ("import skyfield.api\n", "skyfield"),  # requirements-test.txt only
    ("from hypothesis import given\n", "hypothesis"),  # requirements-test.txt only
    ("def f():\n    import pytest\n", "pytest"),  # inside a function
    ("import lz4.frame\n", "lz4"),  # installed with rosbags, not listed
])
def test_an_import_from_the_test_tools_or_a_dependency_of_one_is_caught(tmp_path, source,
                                                                        name):
    module = tmp_path / "laser_station_extra.py"
    module.write_text("import numpy\nimport rclpy\n" + source)
    assert set(undeclared_imports(_top_names([module], tmp_path), DECLARED)) == {name}


def test_mcap_is_a_runtime_requirement():
    """The recovery read of a bag cut short imports mcap (ros/bag.py); `report` needs it."""
    assert "mcap" in {ro.normalise(r.name) for r in ro.listed()}
    assert "mcap" not in {ro.normalise(r.name)
                          for r in ro.listed(ROOT / "requirements-test.txt")}


def test_package_xml_declares_every_ros_package_imported():
    ros = ros_packages(NAMES)
    assert {"rclpy", "nav_msgs", "sensor_msgs", "visualization_msgs", "rosgraph_msgs",
            "std_msgs", "geometry_msgs", "diagnostic_msgs"} <= ros
    assert not ros & {"numpy", "yaml", "rosbags", "mcap"}
    assert ros - package_xml_depends(PACKAGE_XML.read_text()) == set()


def test_a_missing_ros_depend_is_caught():
    text = PACKAGE_XML.read_text().replace("<exec_depend>sensor_msgs</exec_depend>", "")
    assert "sensor_msgs" in ros_packages(NAMES) - package_xml_depends(text)
