"""`nd sweep` on a LocalCluster against the same runs one after another (issue 15).

    python bench/bench_sweep.py [--scenario three_link_neuro] [-p nd_control.nac.f:=100,200,300,500]
                                [--duration 10] [--jobs 2] [--rounds 1] [--composed]

Each round times the grid's runs as plain `nd run`s one after the other, then `nd sweep --jobs N` of the
same grid into a fresh folder (the two alternate, so a change in the machine's load hits both), and
prints the wall times and their ratio. Results: bench/results/sweep.json.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).parent


def nd(*args: str) -> list[str]:
    return [sys.executable, "-m", "nd_tools.cli", *args]


def sequential(scenario: str, key: str, values: list[str], run_args: list[str], out: Path) -> tuple[float, list[int]]:
    env = dict(os.environ)
    env.pop("ROS_DOMAIN_ID", None)
    start = time.monotonic()
    codes = [subprocess.call(nd("run", scenario, "-p", f"{key}:={v}", *run_args, "-q", "-o", str(out / f"{key}={v}")),
                             env=env, stdout=subprocess.DEVNULL)
             for v in values]
    return time.monotonic() - start, codes


def swept(scenario: str, spec: str, run_args: list[str], jobs: int, out: Path) -> tuple[float, int]:
    start = time.monotonic()
    code = subprocess.call(nd("sweep", scenario, "-p", spec, *run_args, "--jobs", str(jobs), "-q", "-o", str(out)))
    return time.monotonic() - start, code


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="three_link_neuro")
    parser.add_argument("-p", dest="spec", default="nd_control.nac.f:=100,200,300,500")
    parser.add_argument("--duration", default="10")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--composed", action="store_true", help="every run's nodes in one process")
    args = parser.parse_args()
    run_args = ["--duration", args.duration, *(["--composed"] if args.composed else [])]
    key, values_text = args.spec.split(":=", 1)
    values = values_text.split(",")
    work = Path(tempfile.mkdtemp(prefix="nd_bench_sweep_"))
    rounds = []
    try:
        for index in range(args.rounds):
            seq_s, seq_codes = sequential(args.scenario, key, values, run_args, work / f"seq{index}")
            sweep_s, sweep_code = swept(args.scenario, args.spec, run_args, args.jobs, work / f"sweep{index}")
            rounds.append({"sequential_s": seq_s, "sweep_s": sweep_s, "ratio": sweep_s / seq_s,
                           "sequential_exit_codes": seq_codes, "sweep_exit_code": sweep_code,
                           "load_average": os.getloadavg()})
            print(f"round {index + 1}: {len(values)} runs one after another {seq_s:.1f} s, nd sweep --jobs {args.jobs} "
                  f"{sweep_s:.1f} s: ratio {sweep_s / seq_s:.2f} (load average {os.getloadavg()[0]:.2f})", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    result = {"scenario": args.scenario, "grid": args.spec, "duration_s": float(args.duration), "jobs": args.jobs,
              "composed": args.composed, "cpus": os.cpu_count(), "rounds": rounds}
    (HERE / "results").mkdir(exist_ok=True)
    name = "sweep_composed.json" if args.composed else "sweep.json"
    (HERE / "results" / name).write_text(json.dumps(result, indent=1))
    ok = all(r["sweep_exit_code"] == 0 and not any(r["sequential_exit_codes"]) for r in rounds)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
