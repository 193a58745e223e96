"""``nd sweep``: a grid of ``nd run``s on a Dask cluster, resumable, with a results table and a plot.

The grid is the product of the ``-p node.param:=a,b,c`` lists (times ``--repeat``); each point is one
``nd run SCENARIO -p node.param:=a ...`` subprocess in its own folder ``OUT/runs/<point>/`` with its own
leased ROS domain (the sweep removes ROS_DOMAIN_ID from the runs' environment), run by a Dask task:
on a ``LocalCluster`` of ``--jobs`` single-threaded workers by default (in this process: each task only
starts and waits for its ``nd run``, which is where the work is, so no worker processes or ports are
needed), or on the cluster of ``--scheduler tcp://HOST:8786`` (workers need the project installed and
``OUT`` on a shared file system).

Resuming: a point's folder holds ``sweep_point.json`` (scenario, overrides, run options, repeat) before
its run starts; the point is finished when that marker matches and the run's ``metrics.json`` says
exit code 0. Finished points are skipped; any other folder of the grid is run again from scratch.
A failing run is recorded with its exit code and reason (the orchestrator's own message), not fatal.
Ctrl-C (SIGINT/SIGTERM) asks every running ``nd run`` to stop (a Dask ``Event``), records them as
interrupted, and writes the table of what is done.

Outputs: ``OUT/results.csv``, ``OUT/results.md`` (the chosen ``--metric`` dotted paths into each
run's metrics.json) and ``OUT/comparison.png``.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from nd_common.env import DOMAIN_ID_VAR
from nd_common.errors import ConfigError, NdError
from nd_tools.scenario import load_scenario, parse_override

if TYPE_CHECKING:  # Dask loads when a sweep starts
    from distributed import Client, LocalCluster

MARKER = "sweep_point.json"
RESULT = "sweep_result.json"
LOG = "sweep.log"
DEFAULT_METRICS = ("real_time_factor", "joints.tracking_rms_rad_all")
STOP_POLL_S = 0.5
EXIT_OK, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 130


# -- the grid ---------------------------------------------------------------------------------------
def split_values(text: str) -> list[str]:
    """``a,b,[1, 2],'x,y'`` -> ``['a', 'b', '[1, 2]', "'x,y'"]``: commas inside brackets or quotes
    belong to the value (each value is YAML, read by the run's own ``-p`` parser)."""
    values, current, depth, quote = [], "", 0, ""
    for char in text:
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            values.append(current.strip())
            current = ""
            continue
        current += char
    values.append(current.strip())
    return values


def parse_grid(specs: Sequence[str]) -> list[tuple[str, list[str]]]:
    """``["node.param:=a,b"]`` -> ``[("node.param", ["a", "b"])]``; each value goes through the
    orchestrator's ``-p`` parser, so a malformed one fails here, naming the key."""
    grid: list[tuple[str, list[str]]] = []
    for spec in specs:
        if ":=" not in spec:
            raise ConfigError(spec, "a sweep parameter must look like node.param:=a,b,c")
        key, text = spec.split(":=", 1)
        values = split_values(text)
        if not all(values):
            raise ConfigError(key, f"empty value in the list {text!r}")
        for value in values:
            parse_override(f"{key}:={value}")
        if key in (k for k, _ in grid):
            raise ConfigError(key, "swept twice: give all its values in one -p")
        grid.append((key, values))
    if not grid:
        raise ConfigError("-p", "nd sweep needs at least one -p node.param:=a,b,...")
    return grid


@dataclass(frozen=True)
class SweepPoint:
    index: int
    values: tuple[tuple[str, str], ...]  # (key, value as written) per swept key
    repeat: int
    repeats: int

    @property
    def overrides(self) -> list[str]:
        return [f"{key}:={value}" for key, value in self.values]

    @property
    def name(self) -> str:
        """Folder name: the values (not the index), so a grid that grows keeps its finished runs."""
        raw = ",".join(f"{key}={value}" for key, value in self.values)
        text = ",".join(f"{key}={re.sub(r'[^A-Za-z0-9._+-]+', '_', value)}" for key, value in self.values)
        if text != raw or len(text) > 120:  # a value changed (or cut): keep distinct values apart
            text = text[:100] + "~" + hashlib.sha1(raw.encode()).hexdigest()[:8]
        return f"{text}_r{self.repeat}" if self.repeats > 1 else text


def grid_points(grid: Sequence[tuple[str, Sequence[str]]], repeats: int = 1) -> list[SweepPoint]:
    keys = [key for key, _ in grid]
    combos = itertools.product(*(values for _, values in grid))
    points: list[SweepPoint] = []
    for combo in combos:
        for repeat in range(repeats):
            points.append(SweepPoint(len(points), tuple(zip(keys, combo, strict=True)), repeat, repeats))
    return points


def marker(scenario: str, point: SweepPoint, run_args: Sequence[str]) -> dict[str, Any]:
    return {"scenario": scenario, "overrides": point.overrides, "run_args": list(run_args), "repeat": point.repeat}


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def is_finished(folder: Path, expected_marker: Mapping[str, Any]) -> bool:
    """The run of this point (same marker) ended with exit code 0."""
    metrics = _read_json(folder / "metrics.json")
    return (_read_json(folder / MARKER) == dict(expected_marker) and isinstance(metrics, dict)
            and metrics.get("exit_code") == 0)


# -- one run (a Dask task) --------------------------------------------------------------------------
def failure_reason(log_text: str, limit: int = 400) -> str:
    """The orchestrator's ``nd run: ...`` line, plus the error line of the node's log it quotes."""
    lines = log_text.splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith("nd run: ")]
    if not starts:
        tail = [line for line in lines if line.strip()][-3:]
        return " | ".join(tail)[:limit] or "no output"
    head = lines[starts[-1]].removeprefix("nd run: ")
    head = re.sub(r"; log \S+:$", "", head)
    errors = [line.split("]: ", 1)[-1] for line in lines[starts[-1] + 1:] if "[ERROR]" in line]
    return (head + (f": {errors[-1]}" if errors else ""))[:limit]


def _stop_requested(event_name: str | None) -> bool:
    if not event_name:
        return False
    from distributed import Event

    try:
        return bool(Event(event_name).is_set())
    except Exception:  # the scheduler is going away: stop too
        return True


def run_point(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one point as ``nd run`` (on a Dask worker) and return its result (also written to RESULT)."""
    folder = Path(task["folder"])
    expected = task["marker"]
    if is_finished(folder, expected):  # finished meanwhile (a shared folder, another sweep)
        return saved_result(folder, task)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    (folder / MARKER).write_text(json.dumps(expected, indent=1))
    env = dict(os.environ)
    env.pop(DOMAIN_ID_VAR, None)  # each run leases its own domain
    argv = [sys.executable, "-m", "nd_tools.cli", "run", expected["scenario"], "-o", str(folder), "-q",
            "--parent-pid", str(os.getpid()), *expected["run_args"]]
    for override in expected["overrides"]:
        argv += ["-p", override]
    started = time.monotonic()
    interrupted = False
    with open(folder / LOG, "wb") as log:
        process = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env)
        while True:
            try:
                process.wait(timeout=STOP_POLL_S)
                break
            except subprocess.TimeoutExpired:
                pass
            if not interrupted and _stop_requested(task.get("stop_event")):
                interrupted = True
                process.send_signal(signal.SIGINT)  # the orchestrator stops its nodes and writes metrics.json
        code = process.returncode
    wall_s = time.monotonic() - started
    metrics = _read_json(folder / "metrics.json")
    status = "ok" if code == 0 else ("interrupted" if interrupted or code == EXIT_INTERRUPTED else "failed")
    result = {"index": task["index"], "name": folder.name, "folder": str(folder), "status": status, "exit_code": code,
              "reason": "" if code == 0 else failure_reason((folder / LOG).read_text(errors="replace")),
              "wall_s": wall_s, "worker": _worker_address(), "resumed": False,
              "metrics": metrics if isinstance(metrics, dict) else {}}
    (folder / RESULT).write_text(json.dumps(result, indent=1, default=float))
    return result


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return ""


def saved_result(folder: Path, task: Mapping[str, Any]) -> dict[str, Any]:
    """The result of a finished point, from its folder."""
    result = _read_json(folder / RESULT) or {}
    metrics = _read_json(folder / "metrics.json") or {}
    return {"index": task["index"], "name": folder.name, "folder": str(folder), "status": "ok", "exit_code": 0,
            "reason": "", "wall_s": result.get("wall_s"), "worker": result.get("worker", ""), "resumed": True,
            "metrics": metrics}


# -- the table and the plot -------------------------------------------------------------------------
def metric_value(metrics: Mapping[str, Any], dotted: str) -> Any:
    """``tasks.ee.position_rms_m`` -> metrics["tasks"]["ee"]["position_rms_m"] (None if absent); a key
    that itself holds dots is matched whole first."""
    if dotted in metrics:
        return metrics[dotted]
    parts = dotted.split(".")
    for cut in range(len(parts) - 1, 0, -1):
        head = ".".join(parts[:cut])
        if isinstance(metrics.get(head), Mapping):
            return metric_value(metrics[head], ".".join(parts[cut:]))
    return None


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (dict, list)):
        return json.dumps(value, default=float)
    return str(value)


@dataclass
class SweepTable:
    scenario: str
    grid: list[tuple[str, list[str]]]
    metrics: list[str]
    rows: list[dict[str, Any]] = field(default_factory=list)  # per point, in grid order

    def add(self, point: SweepPoint, result: Mapping[str, Any]) -> None:
        row: dict[str, Any] = {"run": point.name, **dict(point.values), "repeat": point.repeat,
                               "status": result.get("status", ""), "exit_code": result.get("exit_code"),
                               "wall_s": result.get("wall_s"), "resumed": result.get("resumed", False)}
        for metric in self.metrics:
            row[metric] = metric_value(result.get("metrics") or {}, metric)
        row["reason"] = result.get("reason", "")
        self.rows.append(row)

    @property
    def swept(self) -> list[tuple[str, list[str]]]:
        """The keys given more than one value (all of them when none is): the table's and plot's axes."""
        return [(k, v) for k, v in self.grid if len(v) > 1] or self.grid

    @property
    def fixed(self) -> list[tuple[str, str]]:
        """The keys given one value while others vary: named once above the table, not in every row."""
        swept = {k for k, _ in self.swept}
        return [(k, v[0]) for k, v in self.grid if k not in swept]

    @property
    def columns(self) -> list[str]:
        return ["run", *(k for k, _ in self.grid), "repeat", "status", "exit_code", "wall_s", "resumed",
                *self.metrics, "reason"]

    def write_csv(self, path: Path) -> Path:
        with open(path, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=self.columns)
            writer.writeheader()
            for row in self.rows:
                writer.writerow({k: _cell(row.get(k)) for k in self.columns})
        return path

    def write_markdown(self, path: Path, header: Sequence[str] = ()) -> Path:
        keys = [k for k, _ in self.swept]
        columns = [*keys, *(["repeat"] if any(r["repeat"] for r in self.rows) else []), "status", "wall (s)",
                   *self.metrics]
        fixed = ["Every run with " + ", ".join(f"`{k}:={v}`" for k, v in self.fixed) + "."] if self.fixed else []
        lines = [f"# nd sweep {self.scenario}", "", *header, *(["", *fixed] if fixed else []), "",
                 "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
        for row in self.rows:
            status = row["status"] + (" (earlier)" if row["resumed"] else "")
            if row["status"] != "ok":
                status += f" (exit {row['exit_code']}): {row['reason']}".replace("|", "/")
            cells = [*(row[k] for k in keys), *([row["repeat"]] if "repeat" in columns else []), status,
                     _cell(None if row["wall_s"] is None else round(float(row["wall_s"]), 1)),
                     *(_cell(row[m]) for m in self.metrics)]
            lines.append("| " + " | ".join(str(c) for c in cells) + " |")
        summary = self.summary_lines()
        if summary:
            lines += ["", "Mean ± standard deviation over the repeats that finished:", "", *summary]
        path.write_text("\n".join(lines) + "\n")
        return path

    def summary_lines(self) -> list[str]:
        if not any(r["repeat"] for r in self.rows):
            return []
        keys = [k for k, _ in self.swept]
        lines = ["| " + " | ".join([*keys, "runs ok", *self.metrics]) + " |", "|" + "---|" * (len(keys) + 1 + len(self.metrics))]
        groups: dict[tuple[str, ...], list[dict[str, Any]]] = {}
        for row in self.rows:
            groups.setdefault(tuple(row[k] for k in keys), []).append(row)
        for values, rows in groups.items():
            ok = [r for r in rows if r["status"] == "ok"]
            cells = [*values, f"{len(ok)}/{len(rows)}"]
            for metric in self.metrics:
                numbers = [float(r[metric]) for r in ok if isinstance(r[metric], (int, float))]
                if not numbers:
                    cells.append("")
                    continue
                mean = sum(numbers) / len(numbers)
                std = math.sqrt(sum((x - mean) ** 2 for x in numbers) / (len(numbers) - 1)) if len(numbers) > 1 else 0.0
                cells.append(f"{mean:.6g} ± {std:.2g}")
            lines.append("| " + " | ".join(str(c) for c in cells) + " |")
        return lines

    def plot(self, path: Path) -> Path:
        """One panel per metric: the metric against the first key with several values, one line per
        combination of the other such keys (the mean over repeats; each finished run a dot)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        first, others = self.swept[0], [k for k, _ in self.swept[1:]]
        x_values = first[1]
        numeric = all(_is_number(v) for v in x_values)
        positions = [float(v) for v in x_values] if numeric else list(range(len(x_values)))
        panels = [m for m in self.metrics if any(isinstance(r[m], (int, float)) for r in self.rows)] or self.metrics[:1]
        fig, axes = plt.subplots(len(panels), 1, figsize=(7.5, 2.8 * len(panels)), squeeze=False)
        for ax, metric in zip(axes[:, 0], panels, strict=True):
            series: dict[tuple[str, ...], dict[int, list[float]]] = {}
            for row in self.rows:
                value = row[metric]
                if row["status"] != "ok" or not isinstance(value, (int, float)):
                    continue
                label = tuple(f"{k}={row[k]}" for k in others)
                series.setdefault(label, {}).setdefault(x_values.index(row[first[0]]), []).append(float(value))
            for label, by_x in series.items():
                xs = sorted(by_x)
                ax.plot([positions[i] for i in xs], [sum(by_x[i]) / len(by_x[i]) for i in xs], marker="o",
                        label=", ".join(label) or None)
                for i in xs:
                    ax.scatter([positions[i]] * len(by_x[i]), by_x[i], s=12, color="0.4", zorder=3)
            failed = sum(1 for r in self.rows if r["status"] != "ok")
            ax.set_ylabel(metric, fontsize=8)
            ax.set_title(f"{metric}" + (f"  ({failed} run(s) failed or interrupted: not shown)" if failed else ""), fontsize=9)
            if not numeric:
                ax.set_xticks(positions, x_values)
            ax.grid(True, alpha=0.3)
            if others and series:
                ax.legend(fontsize=7)
        axes[-1, 0].set_xlabel(first[0])
        fig.suptitle(f"nd sweep {self.scenario}", fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# -- the sweep (client side) ------------------------------------------------------------------------
@dataclass
class SweepOptions:
    scenario: str
    grid_specs: list[str]
    output_dir: Path
    repeat: int = 1
    jobs: int | None = None
    scheduler: str | None = None
    metrics: list[str] = field(default_factory=lambda: list(DEFAULT_METRICS))
    run_args: list[str] = field(default_factory=list)  # passed to every nd run (--duration, --mode, ...)
    quiet: bool = False


class Progress:
    """One line on stderr: a bar, counts, elapsed time and an estimate of the rest."""

    def __init__(self, total: int, skipped: int, quiet: bool) -> None:
        self.total, self.skipped, self.quiet = total, skipped, quiet
        self.done = self.ok = self.failed = 0
        self.started = time.monotonic()
        self.tty = sys.stderr.isatty()

    def update(self, result: Mapping[str, Any] | None = None) -> None:
        if result is not None:
            self.done += 1
            self.ok += result.get("status") == "ok"
            self.failed += result.get("status") != "ok"
        if self.quiet:
            return
        width = 24
        filled = round(width * self.done / self.total) if self.total else width
        elapsed = time.monotonic() - self.started
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        line = (f"nd sweep [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} runs, {self.ok} ok, "
                f"{self.failed} failed" + (f", {self.skipped} finished earlier" if self.skipped else "") +
                f", {elapsed:5.0f} s" + (f", ~{eta:.0f} s left" if self.done and self.done < self.total else ""))
        if result is not None and not self.tty:
            line += f"  <- {result.get('name')}: {result.get('status')}"
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.tty and not self.quiet:
            print(file=sys.stderr)


def _cluster(options: SweepOptions) -> tuple[Client, LocalCluster | None]:
    """(client, cluster or None): the user's scheduler, or a LocalCluster of --jobs workers."""
    from distributed import Client, LocalCluster

    if options.scheduler:
        try:
            return Client(options.scheduler, timeout="30s"), None
        except (OSError, TimeoutError, ValueError) as error:
            raise NdError(f"--scheduler: cannot reach the Dask scheduler at {options.scheduler}: {error}") from error
    jobs = options.jobs or max(1, os.cpu_count() or 1)
    # threads of this process: each task only starts and waits for an `nd run` subprocess; no ports, no dashboard
    cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=False, dashboard_address=None,
                           silence_logs=40)
    return Client(cluster), cluster


def run_sweep(options: SweepOptions) -> int:
    grid = parse_grid(options.grid_specs)
    if options.repeat < 1:
        raise ConfigError("--repeat", "must be at least 1")
    points = grid_points(grid, options.repeat)
    for combo in {tuple(p.overrides) for p in points}:  # fail before anything starts, naming the key
        load_scenario(options.scenario, list(combo))
    out = options.output_dir
    (out / "runs").mkdir(parents=True, exist_ok=True)
    definition = {"scenario": options.scenario, "grid": grid, "repeat": options.repeat, "run_args": options.run_args,
                  "metrics": options.metrics}
    (out / "sweep.json").write_text(json.dumps(definition, indent=1))
    tasks: dict[int, dict[str, Any]] = {p.index: {"index": p.index, "folder": str((out / "runs" / p.name).resolve()),
                       "marker": marker(options.scenario, p, options.run_args)} for p in points}
    results: dict[int, dict[str, Any]] = {}
    for point in points:
        task = tasks[point.index]
        if is_finished(Path(task["folder"]), task["marker"]):
            results[point.index] = saved_result(Path(task["folder"]), task)
    todo = [p for p in points if p.index not in results]
    progress = Progress(len(points), len(results), options.quiet)
    progress.done = progress.ok = len(results)
    started = time.monotonic()
    interrupted = False
    if todo:
        interrupted = _run_on_cluster(options, todo, tasks, results, progress)
    progress.close()
    wall_s = time.monotonic() - started
    table = SweepTable(options.scenario, grid, options.metrics)
    for point in points:
        table.add(point, results.get(point.index, {"status": "not run", "reason": "interrupted before it started"}))
    where = (f"scheduler {options.scheduler}" if options.scheduler
             else f"LocalCluster of {options.jobs or os.cpu_count()} workers")
    header = [f"{len(points)} runs ({' × '.join(str(len(v)) for _, v in grid)} grid"
              f"{f' × {options.repeat} repeats' if options.repeat > 1 else ''}), nd run options: "
              f"`{' '.join(options.run_args) or '(the scenario defaults)'}`; {where}; "
              f"this invocation {wall_s:.1f} s ({len(points) - len(todo)} finished earlier), "
              f"{datetime.now().strftime('%Y-%m-%d %H:%M')}."]
    table.write_csv(out / "results.csv")
    table.write_markdown(out / "results.md", header)
    table.plot(out / "comparison.png")
    failed = [r for r in table.rows if r["status"] != "ok"]
    if not options.quiet:
        print(f"nd sweep: {len(points) - len(failed)}/{len(points)} runs ok in {wall_s:.1f} s"
              f" ({len(points) - len(todo)} finished earlier, skipped) -> {out / 'results.md'}, "
              f"{out / 'results.csv'}, {out / 'comparison.png'}", file=sys.stderr)
        for row in failed:
            print(f"  {row['run']}: {row['status']} (exit {row['exit_code']}) {row['reason']}", file=sys.stderr)
    if interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED if failed else EXIT_OK


def _run_on_cluster(options: SweepOptions, todo: list[SweepPoint], tasks: dict[int, dict[str, Any]],
                    results: dict[int, dict[str, Any]], progress: Progress) -> bool:
    """Submit the points, collect their results; True if interrupted (SIGINT / SIGTERM)."""
    from distributed import Event, as_completed

    client, cluster = _cluster(options)
    stop_flag: list[int] = []
    previous = {s: signal.signal(s, lambda signum, _f: stop_flag.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        event_name = f"nd-sweep-stop-{uuid.uuid4().hex}"
        stop_event = Event(event_name, client=client)
        limit = options.jobs if options.scheduler and options.jobs else len(todo)
        pending = list(todo)
        running: dict[Any, SweepPoint] = {}
        futures = as_completed()

        def submit() -> None:
            while pending and len(running) < limit and not stop_flag:
                point = pending.pop(0)
                task = {**tasks[point.index], "stop_event": event_name}
                future = client.submit(run_point, task, key=f"nd-run-{point.index}-{event_name[-8:]}", pure=False)
                running[future] = point
                futures.add(future)

        submit()
        progress.update()
        stopping_since: float | None = None
        while running:
            if stop_flag and stopping_since is None:
                stopping_since = time.monotonic()
                stop_event.set()
                if not options.quiet:
                    print("\nnd sweep: stopping the running runs (they are recorded as interrupted)", file=sys.stderr)
            if stopping_since is not None and time.monotonic() - stopping_since > 90:
                break  # the runs did not stop in time: leave them to their orchestrators' parent watch
            batch = futures.next_batch(block=False)
            if not batch:
                time.sleep(0.2)
                continue
            for future in batch:
                point = running.pop(future)
                try:
                    result = future.result()
                except Exception as error:  # the worker died, the task could not be sent...
                    result = {"index": point.index, "name": point.name, "status": "failed", "exit_code": None,
                              "reason": f"{type(error).__name__}: {error}", "wall_s": None, "metrics": {}}
                results[point.index] = result
                progress.update(result)
            submit()
        return bool(stop_flag)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        client.close()
        if cluster is not None:
            cluster.close()


def parse_metrics(values: Sequence[str] | None) -> list[str]:
    metrics = [m for v in values or [] for m in v.split(",") if m]
    for metric in metrics:
        if not re.fullmatch(r"[A-Za-z0-9_.\-]+", metric):
            raise NdError(f"--metric: {metric!r} is not a dotted path into metrics.json (e.g. tasks.ee.position_rms_m)")
    return metrics or list(DEFAULT_METRICS)
