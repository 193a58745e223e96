"""The package import graph of docs/ARCHITECTURE.md (Packages), read with ast from src/: nd_model
under the three robot-facing packages, which do not import each other; nd_tools reaches a node's
configuration through its package's config module, never through the node module."""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

from nd_tools.scenario import CONFIG_MODULES, NODE_MODULES

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file())
ROBOT_FACING = ("nd_sim_bridge", "nd_ik", "nd_control")


def imported_modules(path: Path) -> set[str]:
    """Absolute module names a Python file imports (``from x import y`` gives ``x``; ``import x.y``, ``x.y``)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
    return found


def package_imports() -> dict[str, dict[str, set[str]]]:
    """For each package, the other project packages it imports -> the importing modules."""
    graph: dict[str, dict[str, set[str]]] = {package: defaultdict(set) for package in PACKAGES}
    for package in PACKAGES:
        for path in (SRC / package / package).rglob("*.py"):
            module = ".".join(path.relative_to(SRC / package).with_suffix("").parts)
            for name in imported_modules(path):
                top = name.split(".")[0]
                if top in PACKAGES and top != package:
                    graph[package][top].add(f"{module} imports {name}")
    return graph


GRAPH = package_imports()


def test_the_robot_facing_packages_build_on_nd_model_and_not_on_each_other():
    for package in ROBOT_FACING:
        assert "nd_model" in GRAPH[package], f"{package} does not use nd_model"
        for other in ROBOT_FACING:
            assert other not in GRAPH[package], sorted(GRAPH[package][other])


def test_nd_model_is_under_everything_but_nd_common():
    assert set(GRAPH["nd_model"]) <= {"nd_common"}, dict(GRAPH["nd_model"])
    assert not GRAPH["nd_common"], dict(GRAPH["nd_common"])


def test_the_graph_has_no_cycle():
    def reaches(start: str, goal: str, seen: set[str]) -> bool:
        return any(nxt == goal or (nxt not in seen and reaches(nxt, goal, seen | {nxt})) for nxt in GRAPH[start])

    cyclic = [package for package in PACKAGES if reaches(package, package, {package})]
    assert not cyclic, {package: sorted(GRAPH[package]) for package in cyclic}


def test_nd_tools_imports_no_node_module():
    """No graph node's ``<package>.node`` (nd_common.node is the node runtime, not a node)."""
    imported = {edge: edge.split(" imports ")[1] for edges in GRAPH["nd_tools"].values() for edge in edges}
    node_modules = sorted(edge for edge, name in imported.items() if name.endswith(".node") and name != "nd_common.node")
    assert not node_modules, node_modules


def test_the_node_module_table_is_written_once():
    """Only nd_tools.scenario spells a graph node's module name; everything else uses its table."""
    spelled = []
    for path in (SRC / "nd_tools" / "nd_tools").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value in NODE_MODULES.values():
                spelled.append(f"{path.relative_to(SRC)}:{node.lineno}")
    assert {place.split(":")[0] for place in spelled} == {"nd_tools/nd_tools/scenario.py"}, spelled


def test_every_graph_node_has_a_config_module_without_ros():
    """The orchestrator and the CLI read each node's schema and checks without starting rclpy."""
    code = ("import importlib, sys; mods = [importlib.import_module(m) for m in sys.argv[1:]]; "
            "assert all(hasattr(m, 'PARAMS') and hasattr(m, 'preflight') for m in mods); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('rclpy', 'pybullet') or m.endswith('_msgs')))")
    result = subprocess.run([sys.executable, "-c", code, *CONFIG_MODULES.values()], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
