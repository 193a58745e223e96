"""``nd run``: start the graph's nodes as processes, record, supervise, stop, analyse.

Every child runs with loopback-only discovery and the run's ROS domain (leased, unless the user
set ROS_DOMAIN_ID). Children get their own session so a terminal Ctrl-C reaches only the
orchestrator, which then stops them in order (graph nodes first, the recorder last so the bag
holds everything) with SIGINT, then SIGTERM, then SIGKILL (each after a SIGCONT, so a frozen one
can act on it); they receive SIGTERM if the orchestrator itself dies (``child_process``). Their PIDs
are in ``logs/pids.json``. A node that dies, exits early, or stops touching its heartbeat file
(``logs/<node>.heartbeat``, older than ``liveness_timeout_s``: frozen) stops the run with a message
naming it and a non-zero exit; the recording is finalised either way. A user's ROS_DOMAIN_ID that
another `nd run` holds is refused before anything starts.

Split across hosts (``--nodes``): each host's orchestrator starts only its share of the scenario's
nodes, on the ROS_DOMAIN_ID the user gives every host, and the recorder only on the host that runs
the ``--record-on`` node (the bridge's by default). The orchestrators see each other through
``nd_tools.peers`` and stop together: when the bridge finishes, when a node on any host dies, when a
host goes silent. Discovery stays on loopback unless ``--peers`` / ``--discovery subnet`` say otherwise;
then no participant is created before a network interface runs (``nd_common.interfaces``).
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from nd_common.env import (
    DISCOVERY_RANGE_VAR,
    DOMAIN_ID_VAR,
    STATIC_PEERS_VAR,
    DomainLease,
    apply_discovery,
    describe_discovery,
    held_domains,
    lease_exactly,
    ros_environment,
)
from nd_common.errors import NdError
from nd_common.fastdds import PROFILE_VARS, user_profile, write_split_profile
from nd_common.interfaces import wait_for_running_interface
from nd_common.liveness import describe_process_state, heartbeat_age_s, is_stopping
from nd_tools.child_process import ManagedProcess, describe_exit
from nd_tools.scenario import NODE_MODULES, Scenario, ScenarioError, load_scenario, write_params

if TYPE_CHECKING:  # imported where used: a run loads what it needs
    from nd_tools.analysis import RunData
    from nd_tools.peers import PeerWatch
    from nd_tools.run_folder import RobotDescription

EXIT_OK = 0
EXIT_NODE_FAILED = 1
EXIT_INTERRUPTED = 130
RECORDER = "nd_recorder"
COMPOSED = "nd_graph"
BRIDGE = "nd_sim_bridge"
RUN_LABEL = "nd run"  # the lease label of a run's domain (`nd echo` finds it; a second run refuses it)


class DomainInUse(NdError):
    """The user's ROS_DOMAIN_ID is the domain of another run: a second graph there would mix two robots."""


@dataclass
class RunOptions:
    scenario: str
    duration_s: float | None = None
    output_dir: Path | None = None
    mode: str | None = None
    composed: bool = False
    record: bool | None = None
    gui: bool = False
    overrides: list[str] = field(default_factory=list)
    quiet: bool = False
    nodes: list[str] | None = None  # this host's share of a split graph (None: every node of the scenario)
    record_on: str = BRIDGE  # split graph: the recorder runs on the host that runs this node
    discovery: str | None = None  # "localhost" / "subnet" (None: the environment's, loopback by default)
    peers: list[str] = field(default_factory=list)  # ROS_STATIC_PEERS to add
    domain_id: int | None = None  # sets ROS_DOMAIN_ID for this run (a split graph needs one shared id)
    peer_timeout_s: float = 5.0  # split graph: a host silent this long stops the run
    parent_pid: int | None = None  # stop as on Ctrl-C once this process is no longer the parent (nd sweep)


class Orchestrator:
    """One run of one scenario."""

    def __init__(self, options: RunOptions) -> None:
        self.options = options
        self.scenario: Scenario = load_scenario(options.scenario, options.overrides)
        run = self.scenario.run
        self.duration_s = options.duration_s if options.duration_s is not None else self._scenario_duration_s()
        self.mode = options.mode or run["mode"]
        self.record = run["record"] if options.record is None else options.record
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        self.run_dir = Path(options.output_dir or Path("runs") / f"{self.scenario.name}-{stamp}")
        self.logs_dir = self.run_dir / "logs"
        self.bag_dir = self.run_dir / "bag"
        self.processes: list[ManagedProcess] = []
        self._interrupted = False
        self.local_nodes = self._local_nodes()
        self.split = self.local_nodes != self.scenario.nodes
        self.record_here = self.record and (not self.split or options.record_on in self.local_nodes)
        self.peer_watch: PeerWatch | None = None
        self._peers_seen: list[dict[str, Any]] = []
        self._domain_id: int | None = None
        if self.split and options.domain_id is None and DOMAIN_ID_VAR not in os.environ:
            raise NdError(f"--nodes: a graph split across hosts needs the hosts' shared {DOMAIN_ID_VAR}: "
                          f"set it (or --domain-id N) to the same value on every host")

    def _local_nodes(self) -> list[str]:
        """The scenario's nodes this host runs, in the scenario's order."""
        nodes = self.scenario.nodes
        if self.options.nodes is None:
            return list(nodes)
        chosen = [n for n in self.options.nodes if n]
        unknown = [n for n in chosen if n not in nodes]
        if unknown or not chosen:
            raise NdError(f"--nodes: {', '.join(unknown) or 'no node'} is not a node of the scenario "
                          f"{self.scenario.name} (its nodes: {', '.join(nodes)})")
        if self.options.record_on not in nodes:
            raise NdError(f"--record-on: {self.options.record_on} is not a node of the scenario "
                          f"{self.scenario.name} (its nodes: {', '.join(nodes)})")
        return [n for n in nodes if n in chosen]

    def _scenario_duration_s(self) -> float:
        """duration_s, or for a walk the hold, the planned steps and ``duration_after_walk_s``."""
        run = self.scenario.run
        after = run["duration_after_walk_s"]
        if after < 0 or "nd_trajectory" not in self.scenario.nodes:
            return float(run["duration_s"])
        trajectory = self.scenario.config("nd_trajectory")
        if not trajectory.walk.enabled:
            return float(run["duration_s"])
        return float(trajectory.hold_until_s + trajectory.gait().duration_s + after)

    # -- set-up -------------------------------------------------------------------------------
    def _node_extras(self) -> dict[str, dict[str, Any]]:
        run = self.scenario.run
        extras: dict[str, dict[str, Any]] = {}
        for node in self.scenario.nodes:
            extra: dict[str, Any] = {"mode": self.mode, "stats_path": str(self.logs_dir / f"{node}.stats.json"),
                                     "heartbeat_path": str(self._heartbeat_path(node))}
            if node == BRIDGE:
                extra.update({"run.duration_s": float(self.duration_s),
                              "lockstep.graph_nodes": [n for n in self.scenario.nodes if n != BRIDGE] or [""],
                              "run.status_path": str(self.logs_dir / "bridge_status.json"),
                              "run.gui": self.options.gui,
                              "lockstep.wait_for_recorder": self.record,  # realtime too: start with the graph
                              "lockstep.wait_for_graph": True,  # without a recorder, the nodes give the start
                              # composed: the recorder batches its takes for 1 ms, so allow a longer window
                              "lockstep.recorder_window_steps": (run["recorder_window_steps"] * (4 if self.options.composed
                                                                 else 1)) if self.record else 0})
            else:
                extra["use_sim_time"] = True
            if node == "nd_trajectory" and "nd_ik" in self.scenario.nodes:
                extra["approach.wait"] = True  # the IK says on /nd_ik/approach when its approach ends
            extras[node] = extra
        if self.record:
            extras[RECORDER] = {
                # progress = the stamp of the bridge's lock-step answer (the last message of a tick)
                "progress_stamp_topic": self.scenario.config(BRIDGE).lockstep.answer_topic,
                "output_dir": str(self.bag_dir), "exclude_regex": run["record_exclude_regex"],
                "compression": run["compression"], "expected_nodes": list(self.scenario.nodes),
                "stats_path": str(self.logs_dir / f"{RECORDER}.stats.json"), "mode": self.mode,
                "heartbeat_path": str(self._heartbeat_path(RECORDER)),
            }
        return extras

    @staticmethod
    def _lease_users_domain(value: str, label: str) -> DomainLease | None:
        """Refuse a domain another `nd run` holds; else hold it (if free) so that a second run refuses it."""
        try:
            domain_id = int(value)
        except ValueError:
            return None  # rmw reports a malformed ROS_DOMAIN_ID itself
        holder = held_domains().get(domain_id, "")
        if holder.startswith(RUN_LABEL):
            raise DomainInUse(f"ROS_DOMAIN_ID={domain_id} is the domain of another run ({holder!r}); a second graph "
                              f"there would mix two robots: refusing to start. Unset ROS_DOMAIN_ID (every run "
                              f"leases a domain of its own) or stop the other run")
        return lease_exactly(domain_id, label)

    def _heartbeat_path(self, node: str) -> Path:
        return self.logs_dir / f"{node}.heartbeat"

    def _start(self, env: dict[str, str], params_path: Path) -> None:
        ros_args = ["--ros-args", "--params-file", str(params_path)]
        if self.record_here:
            self.processes.append(ManagedProcess(
                RECORDER, [sys.executable, "-m", "nd_tools.recorder_node", *ros_args],
                self.logs_dir / f"{RECORDER}.log", env))
        if self.options.composed:
            argv = [sys.executable, "-m", "nd_tools.composed", "--nodes", ",".join(self.local_nodes), *ros_args]
            self.processes.append(ManagedProcess(COMPOSED, argv, self.logs_dir / f"{COMPOSED}.log", env))
            return
        for node in self.local_nodes:
            argv = [sys.executable, "-m", NODE_MODULES[node], *ros_args]
            self.processes.append(ManagedProcess(node, argv, self.logs_dir / f"{node}.log", env))

    def _write_pids(self) -> None:
        """logs/pids.json: every child's PID and the nodes it runs (to find what outlived a run)."""
        pids = {"orchestrator": os.getpid(), "ros_domain_id": self._domain_id,
                "children": {p.name: {"pid": p.pid, "nodes": self._nodes_of(p)} for p in self.processes}}
        (self.logs_dir / "pids.json").write_text(json.dumps(pids, indent=2))

    def _nodes_of(self, process: ManagedProcess) -> list[str]:
        return list(self.scenario.nodes) if process.name == COMPOSED else [process.name]

    @property
    def _bridge(self) -> ManagedProcess | None:
        if BRIDGE not in self.local_nodes:
            return None  # on another host: its orchestrator reports the end (nd_tools.peers)
        name = COMPOSED if self.options.composed else BRIDGE
        return next((p for p in self.processes if p.name == name), None)

    # -- supervision -------------------------------------------------------------------------------
    def _progress(self, started: float) -> None:
        if self.options.quiet:
            return
        status = self._bridge_status()
        if status is None:
            remote = self.peer_watch.remote_sim_time_s() if self.peer_watch is not None else None
            if remote is None:
                return
            status = {"sim_time_s": remote, "real_time_factor": remote / max(time.monotonic() - started, 1e-9)}
        line = (f"t = {status['sim_time_s']:7.2f} / {self.duration_s:.2f} s   "
                f"real-time factor {status['real_time_factor']:5.2f}   wall {time.monotonic() - started:6.1f} s")
        if sys.stderr.isatty():
            print("\r" + line, end="", file=sys.stderr, flush=True)
        elif int(time.monotonic() - started) % 10 == 0:
            print(line, file=sys.stderr, flush=True)

    def _bridge_status(self) -> dict[str, Any] | None:
        try:
            status: dict[str, Any] = json.loads((self.logs_dir / "bridge_status.json").read_text())
            return status
        except (OSError, ValueError):
            return None

    def _supervise(self) -> tuple[int, str]:
        started = time.monotonic()
        last_progress = 0.0
        while True:
            if self._interrupted:
                return EXIT_INTERRUPTED, "interrupted: stopping the graph"
            if self.options.parent_pid is not None and os.getppid() != self.options.parent_pid:
                return EXIT_INTERRUPTED, "the process that started this run is gone: stopping the graph"
            if self.peer_watch is not None:
                verdict = self.peer_watch.verdict()
                if verdict is not None:
                    return verdict
            for process in self.processes:
                code = process.poll()
                if code is None:
                    continue
                if process is self._bridge and code == 0:
                    early = self._bridge_ended_early()
                    if early is None:
                        other = self._stopped_early()
                        if other is None:
                            return EXIT_OK, "run complete"
                        return EXIT_NODE_FAILED, f"{other}; log {self.logs_dir}"
                    return EXIT_NODE_FAILED, f"node {process.name} stopped the run (exit code 0 {early}); " \
                                             f"log {process.log_path}:\n{process.tail()}"
                detail = process.tail()
                return (code if code > 0 else EXIT_NODE_FAILED,
                        f"node {process.name} stopped the run ({describe_exit(code)}); "
                        f"log {process.log_path}:\n{detail}")
            frozen = self._frozen()
            if frozen is not None:
                return EXIT_NODE_FAILED, frozen
            now = time.monotonic()
            if now - last_progress > 0.5:
                self._progress(started)
                last_progress = now
            if self.peer_watch is None:
                time.sleep(0.05)
            else:
                status = self._bridge_status()
                self.peer_watch.sim_time_s = status["sim_time_s"] if status else None
                self.peer_watch.spin(0.05)

    def _bridge_ended_early(self) -> str | None:
        """Why a bridge that exited with 0 did not complete the run (e.g. SIGTERM from outside), else None."""
        if self.duration_s <= 0:
            return None
        try:
            sim_time_s = json.loads((self.logs_dir / "nd_sim_bridge.stats.json").read_text())["sim_time_s"]
        except (OSError, ValueError, KeyError):
            return "without writing its statistics"
        if sim_time_s < self.duration_s - 1e-9:
            return f"at t = {sim_time_s:.3f} s of {self.duration_s:g} s"
        return None

    def _frozen(self) -> str | None:
        """A message naming the process whose heartbeat is the oldest of those older than the liveness
        timeout (a frozen process can hold up its peers: the first one to freeze is the cause)."""
        timeout_s = self.scenario.run["liveness_timeout_s"]
        if timeout_s <= 0:
            return None
        now_s = time.time()
        stale: list[tuple[float, str, ManagedProcess, bool]] = []
        for process in self.processes:
            for node in self._nodes_of(process):
                path = self._heartbeat_path(node)
                age_s = heartbeat_age_s(path, now_s)
                if age_s is None or age_s <= timeout_s:
                    continue
                stopping = is_stopping(path)
                if stopping and age_s <= timeout_s + self.scenario.run["node_shutdown_timeout_s"]:
                    continue  # shutting down (finalising a bag): its exit, or its silence, comes next
                stale.append((age_s, node, process, stopping))
        if not stale:
            return None
        stale.sort(key=lambda entry: -entry[0])
        age_s, node, process, stopping = stale[0]
        others = "".join(f"; {n} silent for {a:.1f} s" for a, n, _, _ in stale[1:])
        return (f"node {node} is not responding{' while stopping' if stopping else ''}: no heartbeat for {age_s:.1f} s "
                f"(liveness_timeout_s {timeout_s:g}; process {process.pid} is {describe_process_state(process.pid)}"
                f"{others}); log {process.log_path}:\n{process.tail()}")

    def _stopped_early(self) -> str | None:
        """At the end of the run: a message naming a process (not the bridge's) that had begun to stop
        on its own (e.g. a recorder that got SIGTERM and is finalising its bag), else None."""
        bridge = self._bridge
        for process in self.processes:
            if process is bridge:
                continue
            code = process.poll()
            if code is not None:
                return f"node {process.name} stopped the run ({describe_exit(code)})"
            if any(is_stopping(self._heartbeat_path(node)) for node in self._nodes_of(process)):
                return f"node {process.name} stopped before the end of the run (it was shutting down already)"
        return None

    def _stop_all(self) -> dict[str, int]:
        grace = self.scenario.run["node_shutdown_timeout_s"]
        for process in self.processes:  # a frozen recorder catches up while the graph stops (their writers go)
            process.resume()
        codes: dict[str, int] = {}
        for process in sorted(self.processes, key=lambda p: p.name == RECORDER):
            codes[process.name] = process.stop(grace)
        return codes

    def _on_signal(self, signum: int, frame: FrameType | None) -> None:
        self._interrupted = True

    # -- the run --------------------------------------------------------------------------------
    def _lease(self) -> DomainLease | None:
        """The run's domain: leased (labelled, `nd echo` finds it); or the user's, refused if another
        `nd run` holds it (a split graph's hosts share theirs on purpose)."""
        label = f"{RUN_LABEL} {self.scenario.name}"
        requested = str(self.options.domain_id) if self.options.domain_id is not None else os.environ.get(DOMAIN_ID_VAR)
        if requested is None:
            return DomainLease(label=label)
        return None if self.split else self._lease_users_domain(requested, label)

    def run(self) -> int:
        if self.record and self.bag_dir.is_dir() and any(self.bag_dir.iterdir()):
            raise ScenarioError("the output folder already holds a bag: choose another -o", path=str(self.bag_dir))
        lease = self._lease()  # before anything exists: a domain another run holds is refused
        self.logs_dir.mkdir(parents=True, exist_ok=True)
        params_path = self.run_dir / "params.yaml"
        write_params(self.scenario.params_file(self._node_extras()), params_path)
        (self.run_dir / "scenario.yaml").write_text(self.scenario.path.read_text())
        previous = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            env = self._environment()
            if DOMAIN_ID_VAR not in env:
                assert lease is not None  # no domain was given, so _lease leased one
                env[DOMAIN_ID_VAR] = str(lease.domain_id)
            self._domain_id = int(env[DOMAIN_ID_VAR])
            if not self.options.quiet:
                here = (f"{', '.join(self.local_nodes)} of {', '.join(self.scenario.nodes)}"
                        f"{' + recorder' if self.record_here else ''} (split graph)" if self.split
                        else ', '.join(self.scenario.nodes))
                print(f"nd run {self.scenario.name}: {here}"
                      f"{' (composed)' if self.options.composed else ''}, {self.mode}, {self.duration_s:g} s, "
                      f"ROS_DOMAIN_ID={env[DOMAIN_ID_VAR]}, discovery {describe_discovery(env)} -> {self.run_dir}",
                      file=sys.stderr, flush=True)
            if self.split:
                self.peer_watch = self._peer_watch(env)
            self._start(env, params_path)
            self._write_pids()
            exit_code, message = self._supervise()
            if self.peer_watch is not None:  # tell the other hosts first: they stop while this one does
                self.peer_watch.finish(exit_code, message)
                self._peers_seen = self.peer_watch.summary()
            codes = self._stop_all()
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            if self.peer_watch is not None:
                self.peer_watch.close()
            if lease is not None:
                lease.release()
        if sys.stderr.isatty() and not self.options.quiet:
            print(file=sys.stderr)
        if exit_code != EXIT_OK:
            print(f"nd run: {message}", file=sys.stderr, flush=True)
        recorder_code = codes.get(RECORDER)
        if recorder_code not in (None, 0, -signal.SIGINT):
            print(f"nd run: the recorder ended with {describe_exit(recorder_code)}", file=sys.stderr)
        self._analyse(exit_code)
        return exit_code

    def _environment(self) -> dict[str, str]:
        """The children's environment: the user's, loopback discovery unless asked otherwise, the run's
        domain; a split graph gets the split Fast DDS profile (short discovery lease) unless the user
        chose a profile."""
        base = dict(os.environ)
        chose_profile = user_profile(base) is not None
        if self.options.domain_id is not None:
            base[DOMAIN_ID_VAR] = str(self.options.domain_id)
        env = ros_environment(base)
        apply_discovery(env, self.options.discovery, self.options.peers)
        if self.split and not chose_profile:
            for var in PROFILE_VARS:
                env.pop(var, None)
            env[PROFILE_VARS[0]] = str(write_split_profile(self.run_dir / "fastdds_split.xml"))
        return env

    def _peer_watch(self, env: dict[str, str]) -> PeerWatch:
        from nd_tools.peers import PeerWatch, config_digest

        startup_timeout_s = self.scenario.config(BRIDGE).lockstep.startup_timeout_s
        if env.get(STATIC_PEERS_VAR) or env.get(DISCOVERY_RANGE_VAR, "LOCALHOST") != "LOCALHOST":
            # before any participant: Fast DDS lists the interfaces once, at its creation
            wait_for_running_interface(startup_timeout_s)
        return PeerWatch(env, scenario=self.scenario.name, local_nodes=self.local_nodes, all_nodes=self.scenario.nodes,
                         record_here=self.record_here, needs_recorder=self.record,
                         digest=config_digest(self.scenario.name, self.scenario.sections, self.duration_s, self.mode,
                                              self.record),
                         peer_timeout_s=self.options.peer_timeout_s, startup_timeout_s=startup_timeout_s)

    def _task_rows(self) -> dict[str, tuple[str, ...]] | None:
        if "nd_ik" not in self.scenario.nodes:
            return None
        rows: dict[str, tuple[str, ...]] = self.scenario.config("nd_ik").task_rows()
        return rows

    def _period_s(self) -> float | None:
        """The reference's period (the oscillator's), for the periodicity metric."""
        if "nd_trajectory" not in self.scenario.nodes:
            return None
        trajectory = self.scenario.config("nd_trajectory")
        if trajectory.walk.enabled:
            return None  # a walk is not periodic in the joints
        return 2 * math.pi / float(trajectory.spec().oscillator.omega_rad_s)

    def _stance_from_s(self) -> float:
        """Stance metrics start when a floating-base robot's harness lets go (0 without a harness)."""
        if "nd_sim_bridge" not in self.scenario.nodes:
            return 0.0
        harness = self.scenario.config(BRIDGE).harness
        return float(harness.release_time_s) if harness.enabled else 0.0

    def _robot(self) -> RobotDescription | None:
        """The simulated robot (run_folder.RobotDescription), or None without a robot."""
        if "nd_sim_bridge" not in self.scenario.nodes:
            return None
        from nd_tools.run_folder import RobotDescription

        bridge = self.scenario.config(BRIDGE)
        return RobotDescription.from_config(bridge) if bridge.robot.urdf else None

    def _foot_model(self) -> tuple[Path, tuple[str, ...]] | None:
        """(URDF, contact links) of a floating-base robot, for the feet's displacement in the world."""
        robot = self._robot()
        return robot.foot_model if robot is not None else None

    def _render(self, run_data: RunData) -> dict[str, Any] | None:
        """Filmstrip and video of the robot into DIR/render (``nd render``), when the scenario's
        ``nd_run.render`` asks for it (auto: floating-base robots). Never raises: a failure is reported
        in the summary and on stderr, and the bag, metrics and plots stay."""
        mode = self.scenario.run["render"]
        try:
            robot = self._robot()
        except Exception as error:  # fail-safe by design
            return {"error": f"{type(error).__name__}: {error}"}
        if mode == "never" or robot is None or (mode == "auto" and robot.fixed_base):
            return None
        try:
            from nd_tools import render

            run = self.scenario.run
            width, height = run["render_size"]
            options = render.RenderOptions(fps=run["render_fps"], speed=run["render_speed"], width=width,
                                           height=height, every_s=run["render_every_s"] or None)
            if not self.options.quiet:
                print("rendering the robot from the bag (nd render) ...", file=sys.stderr, flush=True)
            return render.render(run_data, self.run_dir / "render", options, robot=robot).as_dict()
        except (Exception, KeyboardInterrupt) as error:  # fail-safe by design
            message = f"{type(error).__name__}: {error}"
            print(f"nd run: rendering failed ({message}); the bag, metrics and plots are kept", file=sys.stderr)
            return {"error": message}

    def _bag_line(self) -> str:
        if self.record_here:
            return str(self.bag_dir)
        return f"(recorded on the host that runs {self.options.record_on})" if self.record else "(not recorded)"

    def _walk(self) -> dict[str, Any] | None:
        """Arguments of metrics.walk_metrics for a walking scenario (nd_trajectory.walk.enabled), else None."""
        model = self._foot_model()
        if model is None or "nd_trajectory" not in self.scenario.nodes:
            return None
        trajectory = self.scenario.config("nd_trajectory")
        if not trajectory.walk.enabled:
            return None
        walk = {"urdf": model[0], "walk_start_s": float(trajectory.hold_until_s), "feet": model[1],
                "step_length_m": float(trajectory.gait().step_length_m)}
        if "nd_ik" in self.scenario.nodes and self.scenario.config("nd_ik").task_set == "humanoid":
            walk["torso_frame"] = self.scenario.config("nd_ik").humanoid.torso_frame  # the robot's, not Atlas's
        return walk

    def _analyse(self, exit_code: int) -> None:
        """metrics.json and plots from the recording and the nodes' stats files; then the render
        (metrics.json is written before it and again with its outcome)."""
        stats = {}
        for path in self.logs_dir.glob("*.stats.json"):
            try:
                stats[path.name.removesuffix(".stats.json")] = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
        summary: dict[str, Any] = {"scenario": self.scenario.name, "exit_code": exit_code, "mode": self.mode,
                                   "composed": self.options.composed, "duration_s": self.duration_s,
                                   "ros_domain_id": self._domain_id}
        if self.split:
            summary["split"] = {"nodes_here": self.local_nodes, "recorded_here": self.record_here,
                                "other_hosts": self._peers_seen}
        metrics_path = self.run_dir / "metrics.json"
        rendered = None
        if self.record_here and any(self.bag_dir.glob("*.mcap")):
            from nd_tools import analysis, metrics, plots

            run = analysis.load_run(self.bag_dir)  # decoded once for all
            foot_model = self._foot_model()
            summary.update(metrics.compute(run, stats, task_rows=self._task_rows(), period_s=self._period_s(),
                                           stance_from_s=self._stance_from_s(), foot_model=foot_model,
                                           walk=self._walk()))
            figures = plots.plot_run(run, self.run_dir / "plots", foot_model=foot_model)
            summary["plots"] = [str(f) for f in figures]
            metrics_path.write_text(json.dumps(summary, indent=2, default=float))
            rendered = self._render(run)
            if rendered is not None:
                summary["render"] = rendered
        else:
            summary["node_stats"] = stats
        metrics_path.write_text(json.dumps(summary, indent=2, default=float))
        if not self.options.quiet:
            lines = [f"run folder: {self.run_dir}", f"  bag: {self._bag_line()}",
                     f"  metrics: {metrics_path}", f"  plots: {self.run_dir / 'plots'}"]
            if rendered is not None and "error" not in rendered:
                if rendered.get("filmstrip"):
                    lines.append(f"  filmstrip: {rendered['filmstrip']}")
                if rendered.get("video"):
                    lines.append(f"  video: {rendered['video']}")
            elif rendered is not None:
                lines.append(f"  render: failed ({rendered['error']})")
            print("\n".join(lines), file=sys.stderr)
