"""The graph split across two "hosts" over a veth link against one host (issue 15). Needs root.

    python bench/bench_split.py [--scenario three_link_linear] [--lockstep-s 5] [--realtime-s 5] [--rounds 1]

Two network namespaces joined by a veth pair (nd_common.netns: private /30 addresses that exist only
inside them, static peers, nothing else reachable): the bridge in one, nd_trajectory, nd_ik and
nd_control in the other. Lock-step (no recording, so the recorder's work does not hide the
transport): real-time factor over the stepping time and milliseconds per tick, for one host, the
split on one host's loopback (two orchestrators, same domain) and the split over the veth link.
Realtime (recorded on the bridge's host): end-effector and joint tracking error, and the ticks the
bridge spent in its safe state (no fresh command), for one host and over the link.
Results: bench/results/split.json.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from nd_common.env import DOMAIN_ID_VAR, DomainLease
from nd_common.netns import NetnsUnavailable, VethPair

HERE = Path(__file__).parent
BRIDGE = "nd_sim_bridge"
CONTROL = "nd_trajectory,nd_ik,nd_control"


def nd_run(scenario: str, out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "nd_tools.cli", "run", scenario, "-q", "-o", str(out), *args]


def read(out: Path) -> dict:
    metrics = json.loads((out / "metrics.json").read_text())
    bridge = json.loads((out / "logs" / f"{BRIDGE}.stats.json").read_text())
    ticks, stepping = bridge["ticks"], bridge["stepping_wall_s"]
    row = {"exit_code": metrics["exit_code"], "ticks": ticks, "rtf_stepping": bridge["sim_time_s"] / stepping,
           "ms_per_tick": 1e3 * stepping / ticks, "safe_state_ticks": bridge["safe_state_ticks"],
           "resends": bridge["resends"]}
    if "tasks" in metrics:
        row["ee_rms_mm"] = 1e3 * metrics["tasks"]["ee"]["position_rms_m"]
        row["joint_rms_rad"] = metrics["joints"]["tracking_rms_rad_all"]
    return row


def one_host(scenario: str, out: Path, args: list[str], domain: int) -> dict:
    env = {**os.environ, DOMAIN_ID_VAR: str(domain)}
    subprocess.run(nd_run(scenario, out, *args), env=env, check=True, timeout=900)
    return read(out)


def split(scenario: str, out: Path, args: list[str], domain: int, veth: VethPair | None) -> dict:
    env = {**os.environ, DOMAIN_ID_VAR: str(domain)}
    sides = []
    for side, nodes in enumerate((BRIDGE, CONTROL)):
        argv = nd_run(scenario, out / f"host{side}", "--nodes", nodes, *args)
        if veth is None:
            sides.append(subprocess.Popen(argv, env=env))
        else:
            sides.append(veth.popen(side, [*argv, "--peers", veth.addresses[1 - side]], env=env))
    codes = [p.wait(timeout=900) for p in sides]
    if any(codes):
        raise RuntimeError(f"split run failed: exit codes {codes} ({out})")
    return read(out / "host0")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="three_link_linear")
    parser.add_argument("--lockstep-s", default="5")
    parser.add_argument("--realtime-s", default="5")
    parser.add_argument("--rate-factor", default="1.0", help="realtime: simulated seconds per wall second")
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--only", choices=("lockstep", "realtime"), help="run only these rows")
    args = parser.parse_args()
    try:
        veth = VethPair.create(tag="bench")
    except NetnsUnavailable as error:
        print(f"bench_split: cannot build two network namespaces: {error}", file=sys.stderr)
        return 2
    work = Path(tempfile.mkdtemp(prefix="nd_bench_split_"))
    lockstep = ["--duration", args.lockstep_s, "--no-record"]
    realtime = ["--duration", args.realtime_s, "--mode", "realtime", "-p",
                f"nd_sim_bridge.realtime.rate_factor:={args.rate_factor}"]
    rows: dict[str, list[dict]] = {}
    try:
        with DomainLease(label="bench_split") as lease:
            d = lease.domain_id
            for index in range(args.rounds):
                runs = {
                    "lockstep, one host": lambda o: one_host(args.scenario, o, lockstep, d),
                    "lockstep, split on one host (loopback)": lambda o: split(args.scenario, o, lockstep, d, None),
                    "lockstep, split over the veth link": lambda o: split(args.scenario, o, lockstep, d, veth),
                    "realtime, one host": lambda o: one_host(args.scenario, o, realtime, d),
                    "realtime, split over the veth link": lambda o: split(args.scenario, o, realtime, d, veth),
                }
                for label, run in runs.items():
                    if args.only and not label.startswith(args.only):
                        continue
                    row = run(work / f"r{index}" / label.replace(" ", "_").replace(",", ""))
                    row["load_average"] = os.getloadavg()[0]
                    rows.setdefault(label, []).append(row)
                    print(f"{label}: " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                                    for k, v in row.items()), flush=True)
    finally:
        veth.destroy()
        shutil.rmtree(work, ignore_errors=True)
    (HERE / "results").mkdir(exist_ok=True)
    name = f"split_{args.only}.json" if args.only else "split.json"
    (HERE / "results" / name).write_text(json.dumps({"scenario": args.scenario, "rate_factor": args.rate_factor,
                                                     "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
