"""Lock-step loop cost: bare 4-hop relay vs the real graph, multi-process vs composed, with and
without recording. Prints a table (ms per tick, ticks per second, real-time factor at the scenario's
physics rate, each node's own compute time per tick) and writes bench/results/lockstep_<scenario>.json.

    python bench/bench_lockstep.py [--scenario three_link_linear] [--seconds 5] [--ticks 3000]
    python bench/bench_lockstep.py --scenario atlas_com --seconds 4 --no-relay   # issue 7: Atlas RTF
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results_io import write_results

from nd_common.env import DomainLease, ros_environment

HERE = Path(__file__).parent


def relay(ticks: int, composed: bool, env: dict[str, str]) -> float:
    script = str(HERE / "relay_chain.py")
    if composed:
        out = subprocess.run([sys.executable, script, "composed", str(ticks)], env=env, capture_output=True, text=True,
                             timeout=300, check=True)
        return float(out.stdout.strip())
    hops = [subprocess.Popen([sys.executable, script, "hop", str(i)], env=env) for i in range(4)]
    try:
        time.sleep(1.0)
        out = subprocess.run([sys.executable, script, "driver", str(ticks)], env=env, capture_output=True, text=True,
                             timeout=300, check=True)
        return float(out.stdout.strip())
    finally:
        for hop in hops:
            hop.send_signal(2)
        for hop in hops:
            hop.wait(timeout=10)


def graph(scenario: str, seconds: float, composed: bool, record: bool, env: dict[str, str]) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        argv = [sys.executable, "-m", "nd_tools.cli", "run", scenario, "--duration", str(seconds), "-o", tmp, "-q"]
        if composed:
            argv.append("--composed")
        if not record:
            argv.append("--no-record")
        subprocess.run(argv, env=env, check=True, timeout=900)
        logs = Path(tmp) / "logs"
        stats = json.loads((logs / "nd_sim_bridge.stats.json").read_text())
        # wall time of the stepping itself: from the first answered state to the end (no start-up)
        ms_per_tick = 1e3 * stats["stepping_wall_s"] / max(stats["ticks"] - 1, 1)
        node_ms = {}
        for path in sorted(logs.glob("*.stats.json")):
            node_stats = json.loads(path.read_text())
            if node_stats.get("ticks_timed"):
                node_ms[node_stats["node"]] = node_stats["compute_ms_mean"]
        return {"ticks": stats["ticks"], "ms_per_tick": ms_per_tick, "real_time_factor": stats["real_time_factor"],
                "physics_wall_s": stats["physics_wall_s"], "lockstep_wait_wall_s": stats["lockstep_wait_wall_s"],
                "node_compute_ms_mean": node_ms}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="three_link_linear")
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--no-relay", action="store_true", help="only the scenario's graph, no bare relay rows")
    parser.add_argument("--name", help="results file bench/results/<name>.json (default lockstep_<scenario>)")
    args = parser.parse_args()
    with DomainLease() as lease:
        env = ros_environment(dict(os.environ), lease.domain_id)
        env["ROS_DOMAIN_ID"] = str(lease.domain_id)
        rows = {}
        if not args.no_relay:
            rows["relay, multi-process"] = {"ms_per_tick": relay(args.ticks, False, env)}
            rows["relay, composed"] = {"ms_per_tick": relay(args.ticks, True, env)}
        rows[f"{args.scenario}, multi-process"] = graph(args.scenario, args.seconds, False, False, env)
        rows[f"{args.scenario}, composed"] = graph(args.scenario, args.seconds, True, False, env)
        rows[f"{args.scenario}, multi-process, recording"] = graph(args.scenario, args.seconds, False, True, env)
    print(f"{'configuration':45s} {'ms/tick':>9s} {'ticks/s':>9s} {'RTF':>6s}  node compute ms/tick (mean)")
    for name, row in rows.items():
        rtf = f"{row['real_time_factor']:6.3f}" if "real_time_factor" in row else f"{'':6s}"
        nodes = ", ".join(f"{node} {ms:.3f}" for node, ms in row.get("node_compute_ms_mean", {}).items())
        print(f"{name:45s} {row['ms_per_tick']:9.3f} {1e3 / row['ms_per_tick']:9.0f} {rtf}  {nodes}")
    multi = rows[f"{args.scenario}, multi-process"]["ms_per_tick"]
    ratios = {
        "graph multi / graph composed": multi / rows[f"{args.scenario}, composed"]["ms_per_tick"],
        "recording overhead": rows[f"{args.scenario}, multi-process, recording"]["ms_per_tick"] / multi - 1.0,
    }
    if not args.no_relay:
        ratios["graph multi / relay multi"] = multi / rows["relay, multi-process"]["ms_per_tick"]
        relay_multi, relay_composed = rows["relay, multi-process"], rows["relay, composed"]
        ratios["relay multi / relay composed"] = relay_multi["ms_per_tick"] / relay_composed["ms_per_tick"]
    for name, value in ratios.items():
        print(f"{name:45s} {value:9.3f}")
    write_results(args.name or f"lockstep_{args.scenario}", {"seconds": args.seconds, "rows": rows, "ratios": ratios})


if __name__ == "__main__":
    main()
