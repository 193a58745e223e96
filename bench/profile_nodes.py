"""`make profile`: a py-spy flame graph (SVG) of every node of a short lock-step run, and where the
time goes in each (the largest inclusive and self shares, from the flame graph's own counts).

    python bench/profile_nodes.py [--scenario atlas_com] [--duration 3] [--rate 250] [--composed]

Runs `nd run SCENARIO --duration S --no-record` and attaches `py-spy record --nonblocking` to each
node process once the bridge has stepped 100 ticks (start-up, URDF loading, DNN training and loading
the numba kernels stay out).
Writes bench/results/profile_<scenario>_<node>.svg and profile_<scenario>.json (the summary).
py-spy samples from outside the process; --nonblocking does not pause it, so the loop runs at its
usual speed (one more process per node on the machine, though: the run's own RTF is not a figure).
"""

from __future__ import annotations

import argparse
import html
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

HERE = Path(__file__).parent
RESULTS = HERE / "results"
#: One bar of py-spy's (inferno) SVG: its tooltip "function (file) (1,234 samples, 12.34%)", its depth
#: (y) and its extent in samples (fg:x, fg:w).
BAR = re.compile(r'<g><title>(?P<frame>.*?) \([\d,]+ samples?, [\d.]+%\)</title><rect [^>]*?y="(?P<y>[\d.]+)"'
                 r'[^>]*?fg:x="(?P<x>\d+)" fg:w="(?P<w>\d+)"')
STEPPING_TICKS = 100  # attach once the bridge has stepped this many ticks: every node is past its start-up


def py_spy() -> str:
    found = shutil.which("py-spy", path=str(Path(sys.executable).parent)) or shutil.which("py-spy")
    if not found:
        raise SystemExit("py-spy is not installed (it is pinned in requirements.lock: make setup)")
    return found


def stepped(status_file: Path) -> int:
    """Ticks the bridge reports in its status file (0 before the first one)."""
    try:
        return int(json.loads(status_file.read_text()).get("ticks", 0))
    except (OSError, ValueError):
        return 0


def wait_for(predicate, timeout_s: float, what: str, run: subprocess.Popen) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if run.poll() is not None:
            raise SystemExit(f"the run ended (exit {run.returncode}) before {what}")
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out waiting for {what}")
        time.sleep(0.05)


TITLE_TEXT = re.compile(r'(<text id="title"[^>]*>)[^<]*(</text>)')


def retitle(svg: Path, title: str) -> None:
    """Replace py-spy's title (its command line, with this machine's paths) by ``title``."""
    svg.write_text(TITLE_TEXT.sub(lambda m: m[1] + html.escape(title) + m[2], svg.read_text(), count=1))


def summarise(svg: Path, top: int) -> dict:
    """Per function: inclusive share (samples of the stacks it is on) and self share (samples with it
    on top of the stack), in percent of the node's samples, from the bars of the flame graph."""
    bars = [(float(m["y"]), int(m["x"]), int(m["w"]), html.unescape(m["frame"])) for m in BAR.finditer(svg.read_text())]
    if not bars:
        raise SystemExit(f"{svg}: no flame-graph bars found (not a py-spy SVG?)")
    root_y, _, total, _ = max(bars, key=lambda bar: bar[2])
    depths = sorted({y for y, *_ in bars}, key=lambda y: abs(y - root_y))  # root first, deeper levels after
    step = (depths[1] - root_y) if len(depths) > 1 else 16.0  # py-spy draws icicles: + (down); else -
    by_depth: dict[float, list[tuple[int, int]]] = defaultdict(list)
    for y, x, w, _ in bars:
        by_depth[y].append((x, w))
    inclusive: dict[str, int] = defaultdict(int)
    own: dict[str, int] = defaultdict(int)
    for y, x, w, frame in bars:
        inclusive[frame] += w
        own[frame] += w - sum(cw for cx, cw in by_depth.get(y + step, []) if x <= cx < x + w)

    def top_shares(counts: dict[str, int]) -> dict[str, float]:
        ranked = sorted(counts.items(), key=lambda kv: -kv[1])[:top]
        return {frame: round(100.0 * count / total, 2) for frame, count in ranked}

    return {"samples": total, "inclusive_percent": top_shares(inclusive), "self_percent": top_shares(own)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="atlas_com")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated seconds")
    parser.add_argument("--rate", type=int, default=250, help="py-spy samples per second")
    parser.add_argument("--composed", action="store_true", help="profile the composed process instead")
    parser.add_argument("--top", type=int, default=25, help="functions listed per node in the summary")
    parser.add_argument("-o", "--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    spy = py_spy()
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        argv = [sys.executable, "-m", "nd_tools.cli", "run", args.scenario, "--duration", str(args.duration),
                "--no-record", "-q", "-o", str(run_dir), *(["--composed"] if args.composed else [])]
        run = subprocess.Popen(argv)
        pids_file, status_file = run_dir / "logs" / "pids.json", run_dir / "logs" / "bridge_status.json"
        wait_for(pids_file.exists, 120, "the node processes", run)
        wait_for(lambda: stepped(status_file) >= STEPPING_TICKS, 300, f"the bridge's first {STEPPING_TICKS} ticks", run)
        children = json.loads(pids_file.read_text())["children"]
        spies = {}
        for name, child in children.items():
            svg = args.out / f"profile_{args.scenario}_{name}.svg"
            spies[name] = (svg, subprocess.Popen([spy, "record", "--nonblocking", "--rate", str(args.rate), "--format",
                                                  "flamegraph", "--nolineno", "--pid", str(child["pid"]), "--output", str(svg)],
                                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True))
        code = run.wait(timeout=1800)
        summary = {"scenario": args.scenario, "duration_s": args.duration, "composed": args.composed,
                   "rate_hz": args.rate, "run_exit_code": code, "nodes": {}}
        for name, (svg, spy_process) in spies.items():
            _, err = spy_process.communicate(timeout=120)
            if not svg.exists():
                print(f"{name}: py-spy wrote no flame graph: {err.strip()}", file=sys.stderr)
                continue
            retitle(svg, f"{name} on {args.scenario}, {args.duration:g} s lock-step (py-spy {args.rate} Hz, make profile)")
            summary["nodes"][name] = {"svg": svg.name, **summarise(svg, args.top)}
    (args.out / f"profile_{args.scenario}.json").write_text(json.dumps(summary, indent=2))
    for name, node in summary["nodes"].items():
        print(f"\n## {name} ({node['samples']} samples): self % (top 12)")
        for frame, share in list(node["self_percent"].items())[:12]:
            print(f"{share:6.1f}  {frame}")
    print(f"\nflame graphs and summary in {args.out}")
    return code


if __name__ == "__main__":
    sys.exit(main())
