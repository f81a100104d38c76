"""Size and privacy rules of the layout (issue 20, "Must show"; docs/design.md).

- No module of ``laser_station/`` is over 800 lines.
- No function or method is over 120 lines, from its ``def`` line to its last line
  (decorators not counted; a nested function counts inside its parent and on its own).
- No module uses a private name (one leading underscore, not a dunder) of another
  ``laser_station`` module: neither ``from laser_station.x import _y`` nor ``x._y`` where
  ``x`` is bound to a ``laser_station`` module by an import. A private module (such as
  ``physics/_arrays.py``) is its package's own: only the modules of that package import it.

Each check reports ``file:line: name`` for every offender, and their count. The detector
tests below run each check on a tiny package written to a temporary directory, so that a
check which could no longer fire would fail here.
"""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "laser_station"
MAX_MODULE_LINES = 800
MAX_FUNCTION_LINES = 120


def _modules(pkg: Path) -> list:
    return sorted(pkg.rglob("*.py"))


def _module_name(path: Path, pkg: Path) -> str:
    parts = list(path.relative_to(pkg.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def long_modules(pkg: Path, limit: int = MAX_MODULE_LINES) -> list:
    """``file:1: N lines`` for every module of ``pkg`` over ``limit`` lines."""
    out = []
    for path in _modules(pkg):
        n = len(path.read_text().splitlines())
        if n > limit:
            out.append(f"{path.relative_to(pkg.parent)}:1: {n} lines")
    return out


def long_functions(pkg: Path, limit: int = MAX_FUNCTION_LINES) -> list:
    """``file:line: name N lines`` for every function of ``pkg`` over ``limit`` lines."""
    out = []
    for path in _modules(pkg):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1  # lineno is the def line
                if n > limit:
                    out.append(f"{path.relative_to(pkg.parent)}:{node.lineno}: "
                               f"{node.name} {n} lines")
    return out


def _bound_modules(tree: ast.AST, modules: set) -> dict:
    """Local name -> dotted module name, for every name an import binds to a module of
    ``modules`` (``import a.b as m``, ``from a import b``; ``import a.b`` binds ``a``)."""
    bound = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.asname and alias.name in modules:
                    bound[alias.asname] = alias.name
                elif not alias.asname:
                    top = alias.name.split(".")[0]
                    if top in modules:
                        bound[top] = top
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                full = f"{node.module}.{alias.name}"
                if full in modules:
                    bound[alias.asname or alias.name] = full
    return bound


def _dotted(node: ast.AST, bound: dict):
    """The dotted name ``node`` reads, if it is rooted at a bound module name, else None."""
    if isinstance(node, ast.Name):
        return bound.get(node.id)
    if isinstance(node, ast.Attribute):
        head = _dotted(node.value, bound)
        return None if head is None else f"{head}.{node.attr}"
    return None


def _outside_private_module(name: str, me: str) -> bool:
    """``name`` has a private part (``a.b._c`` or ``a.b._c.d``) and ``me`` is not a module
    of the package that holds it (``a.b``)."""
    parts = name.split(".")
    for i, part in enumerate(parts):
        if _is_private(part) and not me.startswith(".".join(parts[:i]) + "."):
            return True
    return False


def private_imports(pkg: Path) -> list:
    """``file:line: module._name`` for every use of another module's private name, and of a
    private module outside its package."""
    paths = _modules(pkg)
    modules = {_module_name(p, pkg) for p in paths}
    out = []
    for path in paths:
        me = _module_name(path, pkg)
        tree = ast.parse(path.read_text(), filename=str(path))
        where = path.relative_to(pkg.parent)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                out += [f"{where}:{node.lineno}: {a.name}" for a in node.names
                        if a.name in modules and _outside_private_module(a.name, me)]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module not in modules or node.module == me:
                    continue
                for a in node.names:
                    full = f"{node.module}.{a.name}"
                    if ((_is_private(a.name) and full not in modules)
                            or _outside_private_module(full, me)):
                        out.append(f"{where}:{node.lineno}: {full}")
        bound = _bound_modules(tree, modules)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _is_private(node.attr):
                owner = _dotted(node.value, bound)
                if owner in modules and owner != me:
                    out.append(f"{where}:{node.lineno}: {owner}.{node.attr}")
    return out


def _report(found: list, what: str) -> str:
    return f"{len(found)} {what}:\n" + "\n".join(found)


def test_package_found():
    assert len(_modules(PKG)) >= 50, PKG


def test_no_module_over_800_lines():
    found = long_modules(PKG)
    assert not found, _report(found, f"modules over {MAX_MODULE_LINES} lines")


def test_no_function_over_120_lines():
    found = long_functions(PKG)
    assert not found, _report(found, f"functions over {MAX_FUNCTION_LINES} lines")


def test_no_private_name_used_across_modules():
    found = private_imports(PKG)
    assert not found, _report(found, "private names used across modules")


# Detectors: each check fires on a tiny package that breaks its rule, and on nothing else.

def _package(tmp_path: Path, files: dict) -> Path:
    pkg = tmp_path / "laser_station"
    for rel, text in {"__init__.py": "", **files}.items():
        path = pkg / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return pkg


def test_long_module_detected(tmp_path):
    pkg = _package(tmp_path, {"big.py": "x = 1\n" * 801, "edge.py": "x = 1\n" * 800})
    assert long_modules(pkg) == ["laser_station/big.py:1: 801 lines"]


def test_long_function_detected(tmp_path):
    body, nested = "    x = 1\n", "        x = 1\n"
    text = ("@staticmethod\n@staticmethod\n"      # decorators are not counted
            "def edge():\n" + body * 119 +        # 120 lines with its def: allowed
            "def outer():\n" + "    def inner():\n" + nested * 120 +
            "class C:\n    async def method(self):\n" + nested * 120)
    found = long_functions(_package(tmp_path, {"sub/f.py": text}))
    assert sorted(found) == sorted([
        "laser_station/sub/f.py:123: outer 122 lines",
        "laser_station/sub/f.py:124: inner 121 lines",
        "laser_station/sub/f.py:246: method 121 lines",
    ])


def test_private_name_detected(tmp_path):
    pkg = _package(tmp_path, {
        "physics/__init__.py": "",
        "physics/forces.py": "_rhs = 1\n__all__ = []\n\n\ndef _own():\n    return _rhs\n",
        "thesis/__init__.py": "",
        "thesis/algorithm.py": "_FLOOR_RADIUS_m = 0.1\n",
        "bad.py": ("from laser_station.physics.forces import _rhs, __all__\n"
                   "from laser_station.physics import forces\n"
                   "import laser_station.thesis.algorithm as algorithm\n"
                   "import laser_station.physics.forces\n"
                   "a = forces._rhs + algorithm._FLOOR_RADIUS_m\n"
                   "b = laser_station.physics.forces._rhs\n"),
        "good.py": ("from laser_station.physics import forces\n"
                    "import numpy as np\n"
                    "a = forces.__all__, np._NoValue\n"
                    "forces_obj = object()\n"
                    "b = forces_obj.__class__\n"),
        "physics/self_use.py": ("import laser_station.physics.self_use as me\n"
                                "_x = 1\n"
                                "y = me._x\n"),
        # a private module: its package's siblings may import it, no one else
        "physics/_arrays.py": "TWO_PI = 6.283185307179586\n",
        "physics/frames.py": ("from laser_station.physics._arrays import TWO_PI\n"
                              "from laser_station.physics import _arrays\n"
                              "import laser_station.physics._arrays\n"),
        "sim/__init__.py": "",
        "sim/engine.py": ("from laser_station.physics._arrays import TWO_PI\n"
                          "from laser_station.physics import _arrays\n"
                          "import laser_station.physics._arrays as arrays\n"),
    })
    assert sorted(private_imports(pkg)) == sorted([
        "laser_station/bad.py:1: laser_station.physics.forces._rhs",
        "laser_station/bad.py:5: laser_station.physics.forces._rhs",
        "laser_station/bad.py:5: laser_station.thesis.algorithm._FLOOR_RADIUS_m",
        "laser_station/bad.py:6: laser_station.physics.forces._rhs",
        "laser_station/sim/engine.py:1: laser_station.physics._arrays.TWO_PI",
        "laser_station/sim/engine.py:2: laser_station.physics._arrays",
        "laser_station/sim/engine.py:3: laser_station.physics._arrays",
    ])
