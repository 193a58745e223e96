"""`make bench`: every benchmark of the project, one after the other, each printing its own table.

    python bench/run_all.py [--quick]

Benchmarks (time.perf_counter medians inside a process, or whole runs of the real graph):
  bench_lockstep.py    lock-step loop: bare 4-hop rclpy relay vs the graph, multi-process vs composed,
                       recording overhead (issue 2, 3); again on atlas_com: real-time factor and
                       per-node compute time (issue 7)
  bench_recorder.py    recorder throughput at 1 kHz with 0 drops (issue 3)
  bench_trajectory.py  one DNN step for 1 and 4 tasks, training time (issue 4)
  bench_ik.py          M-ZNN step vs DLS solve, Kronecker vs mixed product, CLIK vs PyBullet/Pinocchio,
                       cost vs chain length (issue 5)
  bench_control.py     one NAC update, three-link arm and Atlas (issue 6)
  bench_split.py       the graph split over a veth link between two network namespaces against one
                       host: lock-step RTF, realtime tracking error (issue 15; needs root)
  bench_sweep.py       nd sweep on a LocalCluster of 2 workers against the same runs one after
                       another (issue 15)
Results go to bench/results/: JSON (committed: `make bench-compare` prints the ratios of a new run
to them, `bench/speed_table.py` the README's speed table) and PNG (not committed). The numbers depend
on the machine and its load (each JSON file records the load average): quote the ratios, which
compare things measured in the same run. `make profile` records flame graphs (bench/profile_nodes.py).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs (a smoke test of the benchmarks)")
    args = parser.parse_args()
    # (script and its arguments, extra arguments of the full run, extra arguments of --quick)
    benchmarks = [
        (["bench_lockstep.py"], [], ["--seconds", "2", "--ticks", "1000"]),
        (["bench_lockstep.py", "--scenario", "atlas_com", "--no-relay"], ["--seconds", "4"], ["--seconds", "2.5"]),
        (["bench_recorder.py"], [], ["--ticks", "1000"]),
        (["bench_trajectory.py"], [], ["--calls", "300"]),
        (["bench_ik.py"], [], ["--quick"]),
        (["bench_control.py"], [], ["--calls", "2000"]),
        (["bench_split.py"], [], ["--lockstep-s", "1", "--realtime-s", "1"]),
        (["bench_sweep.py"], [], ["--duration", "1"]),
    ]
    failed = []
    for command, full, short in benchmarks:
        label = " ".join(command)
        print(f"\n=== {label}", flush=True)
        start = time.perf_counter()
        script, *rest = command
        code = subprocess.call([sys.executable, str(HERE / script), *rest, *(short if args.quick else full)])
        print(f"--- {label}: exit {code}, {time.perf_counter() - start:.0f} s", flush=True)
        if code:
            failed.append(label)
    print("\n=== speed table (bench/speed_table.py)", flush=True)
    subprocess.call([sys.executable, str(HERE / "speed_table.py")])
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
