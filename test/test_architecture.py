"""The package import graph of docs/ARCHITECTURE.md (Packages), read with ast from src/: nd_model
under the three robot-facing packages, which do not import each other; nd_tools reaches a node's
configuration through its package's config module, never through the node module; every package.xml
declares exactly what its package imports (rosdep keys)."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path

import yaml

from nd_tools.scenario import CONFIG_MODULES, NODE_MODULES

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file())
ROBOT_FACING = ("nd_sim_bridge", "nd_ik", "nd_control")


def imports_of(nodes: Iterable[ast.AST]) -> set[str]:
    """Absolute module names the import statements among ``nodes`` import (``from x import y`` gives
    ``x``; ``import x.y``, ``x.y``)."""
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
    return found


def imported_modules(path: Path) -> set[str]:
    """Absolute module names a Python file imports anywhere in it."""
    return imports_of(ast.walk(ast.parse(path.read_text(), filename=str(path))))


def top_level_imports(directory: Path) -> set[str]:
    """First components of every module the Python files under ``directory`` import."""
    return {name.split(".")[0] for path in directory.rglob("*.py") for name in imported_modules(path)}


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


# Python module -> rosdep key. Upstream keys (ros/rosdistro rosdep/base.yaml, python.yaml; ROS packages
# in jazzy/distribution.yaml); the *-pip keys of PROJECT_KEYS are defined in the repository's rosdep.yaml.
UPSTREAM_KEYS = {"numpy": "python3-numpy", "yaml": "python3-yaml", "pinocchio": "pinocchio",
                 "pybullet": "python3-pybullet-pip", "matplotlib": "python3-matplotlib", "PIL": "python3-pil",
                 "rosbags": "python3-rosbags-pip", "mcap_ros2": "mcap-ros2-support", "pytest": "python3-pytest",
                 "hypothesis": "python3-hypothesis", "numba": "python3-numba"}
PROJECT_KEYS = {"mcap": "python3-mcap-pip", "distributed": "python3-distributed-pip",
                "imageio_ffmpeg": "python3-imageio-ffmpeg-pip", "lz4": "python3-lz4-pip",
                "zstandard": "python3-zstandard-pip"}
ROS_PACKAGE = re.compile(r"^(rclpy|rosidl_parser|\w+_msgs|\w+_interfaces)$")


def rosdep_keys(modules: set[str], local: set[str] = frozenset()) -> set[str]:
    """The rosdep keys of the non-standard-library modules (``local``: helper modules beside the tests)."""
    keys = set()
    for module in modules - set(sys.stdlib_module_names) - local - {"__future__"}:
        key = UPSTREAM_KEYS.get(module) or PROJECT_KEYS.get(module)
        if key is None:
            assert module in PACKAGES or ROS_PACKAGE.match(module), f"no rosdep key known for the import {module!r}"
            key = module
        keys.add(key)
    return keys


def declared(package: str, *tags: str) -> set[str]:
    root = ET.parse(SRC / package / "package.xml").getroot()
    return {element.text.strip() for tag in tags for element in root.iter(tag)}


def test_every_package_xml_declares_what_its_package_imports():
    for package in PACKAGES:
        needed = rosdep_keys(top_level_imports(SRC / package / package)) - {package}
        if package == "nd_tools":  # starts every graph node and reads its config module by name (NODE_MODULES)
            needed |= {module.split(".")[0] for module in NODE_MODULES.values()}
        exec_deps = declared(package, "depend", "exec_depend")
        assert not needed - exec_deps, f"{package}/package.xml lacks {sorted(needed - exec_deps)}"
        assert not exec_deps - needed, f"{package}/package.xml declares unused {sorted(exec_deps - needed)}"


def test_the_tests_third_party_imports_are_declared():
    for package in PACKAGES:
        tests = REPO / "test" / package
        if not tests.is_dir():
            continue
        local = {path.stem for path in tests.glob("*.py")}
        needed = rosdep_keys(top_level_imports(tests), local) - set(PACKAGES)
        missing = needed - declared(package, "depend", "exec_depend", "test_depend")
        assert not missing, f"{package}/package.xml lacks test dependencies {sorted(missing)}"


def test_the_project_rosdep_keys_are_defined_and_pinned():
    definitions = yaml.safe_load((REPO / "rosdep.yaml").read_text())
    assert set(definitions) == set(PROJECT_KEYS.values())
    pinned = {line.split("==")[0].lower() for line in (REPO / "requirements.lock").read_text().splitlines()
              if "==" in line and not line.startswith("#")}
    for key, platforms in definitions.items():
        for platform in ("debian", "ubuntu"):
            packages = platforms[platform]["pip"]["packages"]
            assert packages and all(name.lower() in pinned for name in packages), (key, platform, packages)
