"""mypy --strict over the ROS-free modules (the ``[tool.mypy]`` file list of pyproject.toml), and that
list checked against the module import graph: a module is ROS-free when neither it nor any project
module it imports (transitively, anywhere in the file) imports rclpy or a ROS interface package."""

from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_architecture import PACKAGES, ROS_PACKAGE, SRC, imports_of

REPO = SRC.parent


def project_modules() -> dict[str, Path]:
    """Every module under ``src/<package>/<package>/``: dotted name -> file (a package is its ``__init__``)."""
    modules: dict[str, Path] = {}
    for package in PACKAGES:
        for path in sorted((SRC / package / package).rglob("*.py")):
            parts = path.relative_to(SRC / package).with_suffix("").parts
            modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


MODULES = project_modules()


def import_time_statements(tree: ast.AST) -> list[ast.AST]:
    """The nodes of ``tree`` that run when the module is imported: all but function bodies (a
    function-local import is the lazy kind, e.g. ``rclpy.serialization`` only when a message is decoded)."""
    found: list[ast.AST] = []
    pending = [tree]
    while pending:
        node = pending.pop()
        found.append(node)
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            pending.extend(ast.iter_child_nodes(node))
    return found


def direct_imports(path: Path) -> set[str]:
    """The modules importing ``path`` loads itself: its import statements outside function bodies, ``x.y``
    for a ``from x import y`` that names a project submodule, and the parent packages of each (importing
    ``a.b`` runs ``a``)."""
    statements = import_time_statements(ast.parse(path.read_text(), filename=str(path)))
    names = imports_of(statements)
    names.update(f"{node.module}.{alias.name}" for node in statements
                 if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module
                 for alias in node.names if f"{node.module}.{alias.name}" in MODULES)
    return names | {".".join(name.split(".")[:i]) for name in names for i in range(1, name.count(".") + 1)}


def ros_reasons() -> dict[str, str]:
    """Project module -> why it is not ROS-free (the import chain to the ROS package); ROS-free ones are absent."""
    imports = {module: direct_imports(path) for module, path in MODULES.items()}
    reasons = {module: f"imports {name}" for module, names in imports.items()
               for name in sorted(names) if ROS_PACKAGE.match(name.split(".")[0])}
    changed = True
    while changed:  # propagate to every importer until nothing changes (the graph may have cycles)
        changed = False
        for module, names in imports.items():
            tainted = sorted(name for name in names if name in reasons and name != module)
            if module not in reasons and tainted:
                reasons[module] = f"imports {tainted[0]}, which {reasons[tainted[0]]}"
                changed = True
    return reasons


def ros_free_files() -> list[str]:
    """Repository-relative paths of the ROS-free modules, sorted."""
    reasons = ros_reasons()
    return sorted(str(path.relative_to(REPO)) for module, path in MODULES.items() if module not in reasons)


MYPY_CONFIG = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["mypy"]


def test_the_mypy_file_list_is_exactly_the_ros_free_modules():
    configured = sorted(MYPY_CONFIG["files"])
    expected = ros_free_files()
    reasons = ros_reasons()
    listed_with_ros = {path: reasons[module] for module, path in
                       ((m, str(p.relative_to(REPO))) for m, p in MODULES.items()) if path in configured and module in reasons}
    assert not listed_with_ros, f"not ROS-free, remove from [tool.mypy] files: {listed_with_ros}"
    missing = sorted(set(expected) - set(configured))
    assert not missing, f"ROS-free modules missing from [tool.mypy] files: {missing}"
    assert configured == expected, f"[tool.mypy] files lists non-modules or duplicates: {configured}"


def test_the_ros_free_set_follows_the_import_graph():
    """rclpy directly, an interface package, and one only through another project module; a lazy
    (function-local) rclpy import leaves a module ROS-free, as importing it loads no ROS."""
    reasons = ros_reasons()
    assert reasons["nd_common.qos"] == "imports rclpy.qos"
    assert reasons["nd_common.stamps"] == "imports builtin_interfaces.msg"
    assert reasons["nd_ik.via_points"] == "imports nd_common.stamps, which imports builtin_interfaces.msg"
    assert "rclpy.serialization" in imports_of(ast.walk(ast.parse(MODULES["nd_tools.bag_reader"].read_text())))
    assert "nd_tools.bag_reader" not in reasons
    assert "nd_model.robot_model" not in reasons


def test_no_listed_module_is_exempt():
    """Every listed module is checked: no override switches its errors off."""
    exempt = [override["module"] for override in MYPY_CONFIG.get("overrides", []) if override.get("ignore_errors")]
    assert not exempt, f"[tool.mypy] overrides with ignore_errors: {exempt}"


def test_mypy_strict_is_clean_on_the_ros_free_modules():
    """The same check as ``make lint`` (its cache in build/: cold on a fresh clone)."""
    assert MYPY_CONFIG.get("strict") is True
    result = subprocess.run([sys.executable, "-m", "mypy"], cwd=REPO, capture_output=True, text=True, timeout=300)
    if result.returncode != 0 and "error:" not in result.stdout:
        pytest.fail(f"mypy did not run: {result.stderr or result.stdout}")
    assert result.returncode == 0, result.stdout
