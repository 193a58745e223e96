"""Scenarios: ROS 2 parameter YAML files under config/, one per scenario.

A scenario file holds one ``<node>: {ros__parameters: {...}}`` section per node of the graph and
an ``nd_run`` section for the orchestrator (which nodes run, duration, recording). Loading
validates every section against its node's parameter schema, so a typo fails before any process
starts, naming the key.
"""

from __future__ import annotations

import importlib
import os
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from nd_common.config_records import ConfigRecord
from nd_common.errors import ConfigError, NdError
from nd_common.node_config import COMMON_PARAMS
from nd_common.params import Param, Schema, flatten, write_params_file

#: Graph nodes: name -> the node's process entry point (``main``; ``NODE_CLASS`` for composed runs).
#: Its package's public ``config`` module (CONFIG_MODULES) holds the configuration record (``CONFIG``,
#: from which the schema ``PARAMS`` derives) and the ``preflight`` check: nd_tools reads a node's
#: configuration there, as that record, never from the node module or by string key.
NODE_MODULES = {
    "nd_sim_bridge": "nd_sim_bridge.node",
    "nd_trajectory": "nd_trajectory.node",
    "nd_ik": "nd_ik.node",
    "nd_control": "nd_control.node",
}
CONFIG_MODULES = {node: module.rsplit(".", 1)[0] + ".config" for node, module in NODE_MODULES.items()}
RUN_SECTION = "nd_run"

RUN_PARAMS = (
    Param("description", "", "what the scenario shows"),
    Param("extends", "", "another scenario whose sections this one starts from: its own keys override the base's, "
          "`key: ~` removes an inherited key (nd_tools.scenario.extend_section)"),
    Param("nodes", ["nd_sim_bridge", "nd_trajectory", "nd_ik", "nd_control"], "graph nodes to start, in order"),
    Param("duration_s", 10.0, "simulated duration of the run", minimum=0.0),
    Param("duration_after_walk_s", -1.0, "walking scenarios: if >= 0, the duration is nd_trajectory's hold_until_s + "
          "gait.steps x gait.step_period_s + this (so -p on the pace or the step count sets it); -1 = duration_s"),
    Param("mode", "lockstep", "lockstep or realtime", choices=("lockstep", "realtime")),
    Param("record", True, "record every topic of the run into DIR/bag"),
    Param("record_exclude_regex", "", "topics not to record"),
    Param("compression", "none", "chunk compression of the recording", choices=("none", "zstd")),
    Param("recorder_window_steps", 4, "lock-step backpressure: ticks the bridge may run ahead of the recorder",
          minimum=0),
    Param("plots", "auto", "figure set: auto (from the topics present), or a named set"),
    Param("render", "auto", "after the run, draw the robot from the bag (filmstrip + video, `nd render`): auto (for "
          "floating-base robots), always, never; true / false mean always / never", choices=("auto", "always", "never")),
    Param("render_fps", 12.0, "video frames per second of the run's render", minimum=1.0, maximum=120.0),
    Param("render_speed", 1.0, "sim seconds per video second of the run's render (1 = real time)", minimum=0.01),
    Param("render_size", [480, 360], "frame width and height of the run's render (pixels, even)", length=2,
          check=lambda size: None if all(v >= 16 and v % 2 == 0 for v in size) else "sizes must be even and >= 16"),
    Param("render_every_s", 0.0, "filmstrip: a frame every this many sim seconds; 0 = 12 frames on a round step",
          minimum=0.0),
    Param("node_shutdown_timeout_s", 5.0, "grace period for SIGINT before SIGTERM / SIGKILL", minimum=0.1),
    Param("liveness_timeout_s", 5.0, "stop the run when a process's heartbeat file is older than this (a frozen "
          "node: SIGSTOP, a deadlock, a callback that never returns); 0 = never", minimum=0.0),
    Param("compare_with", [""], "other scenarios whose recordings the plots may overlay (e.g. cond(J) of ch. 5/7)"),
)
RUN_SCHEMA = Schema(RUN_SECTION, RUN_PARAMS)


class _Yaml12FloatLoader(yaml.SafeLoader):
    """SafeLoader that also reads 1e-05 (no dot) as a float, as YAML 1.2 and rcl's parser do."""


_Yaml12FloatLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                   |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                   |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                   |[-+]?\.(?:inf|Inf|INF)
                   |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def read_yaml(text: str) -> Any:
    """Like yaml.safe_load (same constructors), with the YAML 1.2 float rule."""
    loader = _Yaml12FloatLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


class ScenarioError(NdError):
    """A scenario cannot be found or read."""


def config_dirs() -> list[Path]:
    """Where scenario files are looked up: $ND_CONFIG_PATH entries, ./config, the installed share dir."""
    dirs = [Path(d) for d in os.environ.get("ND_CONFIG_PATH", "").split(os.pathsep) if d]
    dirs.append(Path.cwd() / "config")
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "config").is_dir() and (parent / "src" / "nd_tools").is_dir():
            dirs.append(parent / "config")
            break
    dirs.append(Path(sys.prefix) / "share" / "nd_tools" / "config")
    return dirs


def find_scenario(name: str) -> Path:
    candidate = Path(name)
    if candidate.suffix in (".yaml", ".yml") and candidate.is_file():
        return candidate
    for directory in config_dirs():
        path = directory / f"{name}.yaml"
        if path.is_file():
            return path
    available = sorted({p.stem for d in config_dirs() if d.is_dir() for p in d.glob("*.yaml")})
    raise ScenarioError("unknown scenario", scenario=name, available=available)


def parse_override(text: str) -> tuple[str, str, Any]:
    """``node.param:=value`` (value in YAML syntax, as ``ros2 run --ros-args -p``)."""
    if ":=" not in text:
        raise ConfigError(text, "an override must look like node.param:=value")
    key, value = text.split(":=", 1)
    if "." not in key:
        raise ConfigError(key, "an override must name the node: node.param:=value")
    node, param = key.split(".", 1)
    try:
        return node, param, read_yaml(value) if value else ""
    except yaml.YAMLError as error:
        raise ConfigError(key, f"the value is not YAML ({yaml_problem(error)}): {value!r}") from error


def yaml_problem(error: yaml.YAMLError) -> str:
    """A YAML error in one line: what, and where (line:column)."""
    problem = getattr(error, "problem", None) or getattr(error, "context", None) or str(error)
    mark = getattr(error, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return " ".join(str(problem).split()) + where


def node_schema(node: str) -> Schema:
    if node == RUN_SECTION:
        return RUN_SCHEMA
    if node not in NODE_MODULES:
        raise ConfigError(node, f"unknown node; known: {sorted(NODE_MODULES)}")
    return Schema(node, [*COMMON_PARAMS, *importlib.import_module(CONFIG_MODULES[node]).PARAMS])


def config_record(node: str, snapshot: Mapping[str, Any]) -> Any:
    """The node's configuration record (its config module's ``CONFIG``) of a validated snapshot."""
    record: type[ConfigRecord] = importlib.import_module(CONFIG_MODULES[node]).CONFIG
    return record.from_snapshot(snapshot)


@dataclass
class Scenario:
    name: str
    path: Path
    sections: dict[str, dict[str, Any]]  # node -> flat parameters as written (after overrides)

    @property
    def run(self) -> Mapping[str, Any]:
        return RUN_SCHEMA.validate(self.sections.get(RUN_SECTION, {}))

    @property
    def nodes(self) -> list[str]:
        return list(self.run["nodes"])

    def config(self, node: str) -> Any:
        """The configuration record of one of the graph's nodes (its section validated, defaults filled)."""
        return config_record(node, node_schema(node).validate(self.sections.get(node, {})))

    def validate(self) -> None:
        """Check every section (schema, then the node's own preflight); the values are kept as coerced
        (e.g. an integer list for a float list becomes floats: rclpy would refuse the integer array)."""
        for node, values in self.sections.items():
            snapshot = node_schema(node).validate(values)
            self.sections[node] = {key: snapshot.get(key, value) for key, value in values.items()}
            module = importlib.import_module(CONFIG_MODULES[node]) if node in CONFIG_MODULES else None
            check = getattr(module, "preflight", None)
            if check is not None:
                try:
                    check(config_record(node, snapshot))  # node-specific checks (e.g. the DNN spec), raising ConfigError
                except ConfigError as error:
                    if error.key.startswith(f"{node}."):
                        raise
                    raise ConfigError(f"{node}.{error.key}", error.detail, **error.context) from error
        for node in self.nodes:
            if node not in NODE_MODULES:
                raise ConfigError(f"{RUN_SECTION}.nodes", f"unknown node {node!r}; known: {sorted(NODE_MODULES)}")

    def params_file(self, extra: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
        """The ROS 2 parameter file of the run: the scenario's sections plus ``extra`` per node."""
        document: dict[str, Any] = {}
        for node in set(self.sections) | set(extra):
            values = {**self.sections.get(node, {}), **extra.get(node, {})}
            document[node] = {"ros__parameters": values}
        return document


def extend_section(base: Mapping[str, Any], own: Mapping[str, Any]) -> dict[str, Any]:
    """One node's parameters of a scenario that extends another (``nd_run.extends``): the base's, in
    their order, with each of its own keys replacing the base's key, the map entries under it
    (``nac.kv: [3.0]`` replaces the map ``nac.kv.<joint>``) and a list it refines (``nac.kv.<joint>``
    replaces the list ``nac.kv``); ``key: ~`` removes the inherited key and everything under it."""
    def replaced(key: str) -> bool:
        return any(key.startswith(mine + ".") or mine.startswith(key + ".") for mine in own)

    merged = {key: own.get(key, value) for key, value in base.items() if key in own or not replaced(key)}
    merged.update((key, value) for key, value in own.items() if key not in merged)
    return {key: value for key, value in merged.items() if value is not None}


#: The longest chain of ``nd_run.extends`` (atlas_push -> atlas_walk_dynamic_nac_ct -> ... -> atlas_com is 7 deep).
MAX_EXTENDS_DEPTH = 10


def load_scenario(name: str, overrides: Sequence[str] = (), _chain: tuple[Path, ...] = ()) -> Scenario:
    path = find_scenario(name)
    try:
        document = read_yaml(path.read_bytes().decode("utf-8")) or {}
    except OSError as error:
        raise ScenarioError(f"cannot read the scenario file: {error.strerror}", path=str(path)) from error
    except UnicodeDecodeError as error:
        raise ScenarioError(f"scenario file is not UTF-8 text ({error.reason} at byte {error.start})",
                            path=str(path)) from error
    except yaml.YAMLError as error:
        raise ScenarioError(f"scenario file is not valid YAML: {yaml_problem(error)}", path=str(path)) from error
    if not isinstance(document, dict):
        raise ScenarioError("scenario file must be a mapping of node sections", path=str(path))
    sections: dict[str, dict[str, Any]] = {}
    for node, body in document.items():
        if not isinstance(body, dict) or set(body) != {"ros__parameters"} or not isinstance(body["ros__parameters"], dict):
            raise ConfigError(str(node), "each section must be `<node>: {ros__parameters: {...}}`", path=str(path))
        sections[node] = flatten(body["ros__parameters"])
    base = sections.get(RUN_SECTION, {}).pop("extends", "")
    if base:
        chain = (*_chain, path.resolve())
        beside = path.parent / f"{base}.yaml"
        parent_path = find_scenario(str(beside) if beside.is_file() else base).resolve()
        if parent_path in chain:
            cycle = " -> ".join(p.stem for p in (*chain, parent_path))
            raise ConfigError(f"{RUN_SECTION}.extends", f"scenarios extend each other in a cycle: {cycle}", path=str(path))
        if len(chain) >= MAX_EXTENDS_DEPTH:
            raise ConfigError(f"{RUN_SECTION}.extends", f"more than {MAX_EXTENDS_DEPTH} scenarios extend each other",
                              path=str(path))
        parent = load_scenario(str(parent_path), (), chain).sections
        sections = {node: extend_section(parent.get(node, {}), sections.get(node, {}))
                    for node in [*parent, *(n for n in sections if n not in parent)]}
    for text in overrides:
        node, param, value = parse_override(text)
        spec = node_schema(node).lookup(param) if node == RUN_SECTION or node in NODE_MODULES else None
        if node == RUN_SECTION and param == "render" and isinstance(value, bool):
            value = "always" if value else "never"  # `-p nd_run.render:=false`, before the str coercion
        if spec is not None:
            value = spec.coerce(f"{node}.{param}", value)  # -p x:=4 for a float parameter is 4.0
        section = sections.setdefault(node, {})
        for key in [k for k in section if k.startswith(param + ".")]:
            del section[key]  # `-p nd_control.nac.kv:=[...]` replaces the map nac.kv.<joint> the scenario wrote
        section[param] = value
    run = sections.get(RUN_SECTION, {})
    if isinstance(run.get("render"), bool):  # `render: true` / `-p nd_run.render:=false`
        run["render"] = "always" if run["render"] else "never"
    scenario = Scenario(path.stem, path, sections)
    scenario.validate()
    return scenario


def write_params(document: Mapping[str, Any], path: Path) -> None:
    write_params_file(document, path)
