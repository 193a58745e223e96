"""Recorder throughput: the graph's topic mix (per tick: /clock, /joint_states, the task reference,
the joint reference, the task state, 4 Float64 diagnostics, /joint_commands; /nd/markers every 20th
tick) published by ``nd_tools.traffic`` in its own process and recorded by ``nd_recorder`` in
another, on a leased private ROS domain. Prints a table and writes bench/results/recorder.json.

Rows:
  1 kHz lock-step   the graph's rate, writers with the contract's QoS (keep-last 10), paced by the
                    recorder's progress with a window of 4 ticks (as the bridge does): must lose 0
  as fast as ...    no pacing except the recorder's progress (window 50): the recorder's capacity
                    (a lower bound: the Python publisher is about as fast as the recorder)
  ... zstd          the same with zstd chunk compression
  no recorder       the generator alone, same tick count: the loop's rate without recording

    python bench/bench_recorder.py [--ticks 5000]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from nd_common.env import DomainLease, ros_environment
from nd_tools.bag_reader import BagReader

HERE = Path(__file__).parent
RESULTS = HERE / "results"


def traffic(env: dict[str, str], *args: str) -> dict:
    out = subprocess.run([sys.executable, "-m", "nd_tools.traffic", *args], env=env, capture_output=True, text=True,
                         timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def recorded(env: dict[str, str], ticks: int, rate_hz: float, window: int, compression: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        bag, stats = Path(tmp) / "bag", Path(tmp) / "stats.json"
        recorder = subprocess.Popen(
            [sys.executable, "-m", "nd_tools.recorder_node", "--ros-args", "-p", f"output_dir:={bag}",
             "-p", f"stats_path:={stats}", "-p", f"compression:={compression}",
             "-p", "exclude_regex:=^/(rosout|parameter_events)$",
             "-p", "expected_topics:=['/clock','/joint_states','/nd_trajectory/reference','/nd_ik/task_state',"
                   "'/nd_ik/joint_reference','/nd_ik/condition_number','/nd_ik/mzn_residual','/nd_ik/task_error',"
                   "'/nd_control/filtered_error','/joint_commands','/nd/markers','/nd_trajectory/support_foot']"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            result = traffic(env, "--ticks", str(ticks), "--rate", str(rate_hz), "--lockstep", str(window),
                             "--wait-ready", "60", "--final-wait", "60")
        finally:
            recorder.send_signal(2)
            recorder.wait(timeout=60)
        record = json.loads(stats.read_text())
        info = BagReader(bag).info
        wall = result["until_recorded_wall_s"]
        messages = sum(result["published"].values())
        cpu = record["cpu_time_since_ready_s"]
        return {"ticks": ticks, "published": messages, "recorded": record["message_count"],
                "lost": record["lost_total"], "complete": record["recorded"] == result["published"],
                "wall_s": wall, "ticks_per_s": ticks / wall, "messages_per_s": messages / wall,
                "mb_per_s": info.size_bytes / wall / 1e6, "file_mb": info.size_bytes / 1e6,
                "recorder_cpu_us_per_message": cpu / messages * 1e6, "recorder_cpu_share": cpu / wall}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ticks", type=int, default=5000)
    args = parser.parse_args()
    with DomainLease(label="bench_recorder") as lease:
        env = ros_environment(None, lease.domain_id)
        rows = {
            "1 kHz lock-step (window 4, keep-last 10)": recorded(env, args.ticks, 1000.0, 4, "none"),
            "as fast as the recorder (window 50)": recorded(env, args.ticks, 0.0, 50, "none"),
            "as fast as the recorder, zstd": recorded(env, args.ticks, 0.0, 50, "zstd"),
        }
        alone = traffic(env, "--ticks", str(args.ticks), "--linger", "0")
        rows["no recorder (generator alone)"] = {"ticks": args.ticks, "ticks_per_s": args.ticks / alone["loop_wall_s"],
                                                 "published": sum(alone["published"].values())}
    print(f"{'case':<42} {'ticks/s':>8} {'msg/s':>8} {'MB/s':>6} {'lost':>5} {'complete':>8} {'rec CPU us/msg':>14} "
          f"{'rec CPU':>7}")
    for name, row in rows.items():
        if "messages_per_s" not in row:
            print(f"{name:<42} {row['ticks_per_s']:8.0f}")
            continue
        print(f"{name:<42} {row['ticks_per_s']:8.0f} {row['messages_per_s']:8.0f} {row['mb_per_s']:6.2f} {row['lost']:5d} "
              f"{'yes' if row['complete'] else 'NO':>8} {row['recorder_cpu_us_per_message']:14.1f} "
              f"{row['recorder_cpu_share']:7.0%}")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "recorder.json").write_text(json.dumps({"when": time.strftime("%Y-%m-%d %H:%M:%S"), "rows": rows},
                                                      indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
