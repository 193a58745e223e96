"""`make soak`: long runs that show nothing leaks, nothing is lost and nothing slows down.

    python bench/soak.py [--minutes 30] [--only SCENARIO] [--rate-factor F] [--out runs/soak-TIME]

Runs ``three_link_neuro`` in lock-step and ``atlas_stand`` in realtime, each for the given wall-clock
minutes, then stopped with Ctrl-C as a user would (a realtime run that cannot keep up with the wall
clock on this machine simulates less than that; a soak is about wall time: leaks and slow-downs).
Every 10 s it samples the resident memory (VmRSS, /proc) of every process of the run. Checks, per run:
  - memory: each process's RSS at the end within 5 % of its RSS after the warm-up (the first 20 %);
  - nothing lost: the recording holds every message the nodes published (metrics.json ``recording``);
  - no slow-down: each node's tick compute time, p99 over the last window (5 min, or a third of a
    shorter run) within 10 % of the first window's (the mean of the nodes' 10 s windows' p99).
Writes ``soak.json`` and ``soak.md`` into the output folder; exit code 1 if a check fails.
"""

from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

from nd_common.liveness import child_argvs

SAMPLE_PERIOD_S = 10.0
WARM_UP_FRACTION = 0.2
RSS_GROWTH_LIMIT = 0.05
P99_GROWTH_LIMIT = 0.10
COMPARE_WINDOW_S = 300.0
RUNS = (("three_link_neuro", "lockstep"), ("atlas_stand", "realtime"))


def children(pid: int) -> dict[int, str]:
    """Direct children of ``pid`` with a short name (the module they run)."""
    found = {}
    for child, argv in child_argvs(pid).items():
        module = next((argv[i + 1] for i, a in enumerate(argv) if a == "-m" and i + 1 < len(argv)), "?")
        found[child] = module.rsplit(".", 1)[0] if module.endswith(".node") else module
    return found


def rss_kib(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def soak_run(scenario: str, mode: str, minutes: float, out: Path, rate_factor: float = 1.0) -> dict:
    run_dir = out / f"{scenario}-{mode}"
    wall_s = minutes * 60.0
    duration = 100 * wall_s  # stopped by Ctrl-C after wall_s
    argv = [sys.executable, "-m", "nd_tools.cli", "run", scenario, "--mode", mode, "--duration", f"{duration:g}",
            "-p", "nd_run.render:=never", "-o", str(run_dir), "-q"]  # a soak is not about pictures
    if mode == "realtime" and rate_factor != 1.0:
        argv += ["-p", f"nd_sim_bridge.realtime.rate_factor:={rate_factor:g}"]
    log = open(out / f"{scenario}-{mode}.log", "wb")  # noqa: SIM115
    process = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    started = time.monotonic()
    samples: list[dict] = []
    while process.poll() is None and time.monotonic() - started < wall_s:  # sample for wall_s, then Ctrl-C
        now = time.monotonic() - started
        samples.append({"t_s": now, "rss_kib": {name: rss_kib(pid) for pid, name in children(process.pid).items()}})
        time.sleep(min(SAMPLE_PERIOD_S, max(0.0, wall_s - (time.monotonic() - started))))
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    exit_code = process.wait(timeout=wall_s + 1800)
    log.close()
    return {"scenario": scenario, "mode": mode, "rate_factor": rate_factor if mode == "realtime" else None,
            "wall_s": time.monotonic() - started, "exit_code": exit_code,
            "run_dir": str(run_dir), "rss_samples": samples, **evaluate(run_dir, samples, wall_s)}


def evaluate(run_dir: Path, samples: list[dict], wall_s: float) -> dict:
    result: dict = {"checks": {}}
    # per process, over the samples while it ran (nodes end before the orchestrator's analysis)
    names = sorted({name for s in samples for name in s["rss_kib"]})
    growth = {}
    for name in names:
        alive = [(s["t_s"], s["rss_kib"][name]) for s in samples if s["rss_kib"].get(name)]
        if len(alive) < 2:
            continue
        warm = [(t, rss) for t, rss in alive if t >= alive[0][0] + WARM_UP_FRACTION * (alive[-1][0] - alive[0][0])]
        first, last = warm[0][1], warm[-1][1]
        growth[name] = {"after_warm_up_kib": first, "end_kib": last, "growth": (last - first) / first,
                        "samples": len(alive)}
    span_s = max((t for s in samples for t in [s["t_s"]] if s["rss_kib"]), default=wall_s)
    result["rss"] = growth
    result["checks"]["rss_growth_below_5_percent"] = bool(growth) and all(
        g["growth"] < RSS_GROWTH_LIMIT for g in growth.values())
    try:
        metrics = json.loads((run_dir / "metrics.json").read_text())
    except (OSError, ValueError):
        metrics = {}
    recording = metrics.get("recording", {})
    result["recording"] = {k: recording.get(k) for k in ("messages", "complete", "lost", "published_minus_recorded",
                                                         "finished_cleanly")}
    result["sim_duration_s"] = metrics.get("sim_duration_s")
    result["real_time_factor"] = metrics.get("real_time_factor")
    result["rejected_commands"] = metrics.get("rejected_commands")
    result["checks"]["nothing_lost"] = bool(recording.get("complete")) and recording.get("lost") == 0
    window_s = min(COMPARE_WINDOW_S, span_s / 3.0)
    ticks = {}
    for path in sorted((run_dir / "logs").glob("*.stats.json")):
        stats = json.loads(path.read_text())
        windows = stats.get("compute_windows") or []
        if len(windows) < 2:
            continue
        end = windows[-1]["end_s"]
        first = [w["p99_ms"] for w in windows if w["end_s"] <= window_s]
        last = [w["p99_ms"] for w in windows if w["end_s"] > end - window_s]
        if first and last:
            p99_first, p99_last = sum(first) / len(first), sum(last) / len(last)
            ticks[path.name.removesuffix(".stats.json")] = {
                "p99_first_ms": p99_first, "p99_last_ms": p99_last, "change": p99_last / p99_first - 1.0,
                "windows": len(windows), "ticks": stats.get("ticks_timed")}
        if "deadline_misses" in stats:
            result.setdefault("deadline_misses", {})[path.name] = stats["deadline_misses"]
    result["tick_p99"] = ticks
    result["compare_window_s"] = window_s
    result["checks"]["tick_p99_within_10_percent"] = bool(ticks) and all(
        t["change"] <= P99_GROWTH_LIMIT for t in ticks.values())
    return result


def markdown(report: dict) -> str:
    lines = [f"# Soak, {report['minutes']:g} min per run ({report['started']})", ""]
    for run in report["runs"]:
        lines += [f"## {run['scenario']} ({run['mode']})", "",
                  f"wall {run['wall_s']:.0f} s, simulated {run.get('sim_duration_s') or 0:.1f} s, "
                  f"rate factor {run.get('rate_factor') or '-'}, "
                  f"real-time factor {run.get('real_time_factor') or 0:.2f}, exit code {run['exit_code']}", "",
                  "| process | RSS after warm-up (MiB) | at the end (MiB) | growth |", "|---|---|---|---|"]
        for name, g in run["rss"].items():
            lines.append(f"| {name} | {g['after_warm_up_kib'] / 1024:.1f} | {g['end_kib'] / 1024:.1f} | "
                         f"{100 * g['growth']:+.2f} % |")
        rec = run["recording"]
        lines += ["", f"recording: {rec.get('messages')} messages, complete {rec.get('complete')}, lost {rec.get('lost')}",
                  "", f"| node | tick p99, first {run['compare_window_s'] / 60:g} min (ms) | last (ms) | change |",
                  "|---|---|---|---|"]
        for name, t in run["tick_p99"].items():
            lines.append(f"| {name} | {t['p99_first_ms']:.3f} | {t['p99_last_ms']:.3f} | {100 * t['change']:+.1f} % |")
        lines += ["", "checks: " + ", ".join(f"{k} {'pass' if v else 'FAIL'}" for k, v in run["checks"].items()), ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=30.0, help="wall-clock minutes per run")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--rate-factor", type=float, default=1.0,
                        help="the realtime run's simulated seconds per wall second (below 1 on a machine that cannot "
                             "keep up with the scenario)")
    parser.add_argument("--only", choices=[scenario for scenario, _ in RUNS], default=None, help="one of the runs")
    args = parser.parse_args(argv)
    started = datetime.now().strftime("%Y%m%d-%H%M%S")
    out = args.out or Path("runs") / f"soak-{started}"
    out.mkdir(parents=True, exist_ok=True)
    report = {"minutes": args.minutes, "started": started, "runs": []}
    for scenario, mode in RUNS:
        if args.only not in (None, scenario):
            continue
        print(f"soak: {scenario} ({mode}) for {args.minutes:g} min ...", file=sys.stderr, flush=True)
        report["runs"].append(soak_run(scenario, mode, args.minutes, out, args.rate_factor))
        (out / "soak.json").write_text(json.dumps(report, indent=2))
    (out / "soak.md").write_text(markdown(report))
    print(markdown(report))
    print(f"soak report: {out / 'soak.md'}", file=sys.stderr)
    return 0 if all(all(run["checks"].values()) for run in report["runs"]) else 1


if __name__ == "__main__":
    sys.exit(main())
