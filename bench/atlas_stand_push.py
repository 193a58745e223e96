"""The largest push Atlas survives standing (the README's push table): ``atlas_stand_push`` with one 0.1 s push
on the pelvis at 5.5 s, a coarse bisection over its impulse per direction and controller.

Each probe is one lock-step ``nd run atlas_stand_push --composed`` of 8 s (2.4 s after the push); survived =
``metrics.json``'s ``pushes[0].survived`` (no fall within 2 s after the push) and no fall later in the
run either (``walking.falls`` = 0: computed torque collapses slowly, 2.3 s after a 20 N s push). The search starts at
``--start`` N s, doubles while the robot stays up and halves the bracket once it falls, ``--probes``
runs per direction. Usage:

    .venv/bin/python bench/atlas_stand_push.py -o runs/atlas_stand_push_table --controllers nac,pd
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path

from push_probe import run_one_push

DIRECTIONS = {"lateral": (0.0, 1.0, 0.0), "sagittal": (1.0, 0.0, 0.0)}  # +y: to the left, +x: forward
PUSH_TIME_S, PUSH_DURATION_S, RUN_S = 5.5, 0.1, 8.0


def probe(out: Path, controller: str, direction: str, impulse_n_s: float, extra: list[str]) -> dict:
    """One run with one push of ``impulse_n_s`` in ``direction`` (``extra``: further -p overrides);
    returns its push metrics."""
    folder = out / f"{controller}_{direction}_{impulse_n_s:g}"
    force = [round(c * impulse_n_s / PUSH_DURATION_S, 6) for c in DIRECTIONS[direction]]
    other = "sagittal" if direction == "lateral" else "lateral"
    key = f"nd_sim_bridge.perturbation.push.{direction}"
    command = [sys.executable, "-m", "nd_tools.cli", "run", "atlas_stand_push", "--composed", "-q", "--duration", str(RUN_S),
               "-o", str(folder), "-p", "nd_run.render:=never", "-p", f"nd_control.controller.type:={controller}",
               "-p", f"nd_sim_bridge.perturbation.push.{other}.time_s:=100.0",  # the other push never comes
               "-p", f"{key}.time_s:={PUSH_TIME_S}", "-p", f"{key}.duration_s:={PUSH_DURATION_S}",
               "-p", f"{key}.force_n:={json.dumps(force)}", *(a for p in extra for a in ("-p", p))]
    metrics, push, exit_code = run_one_push(command, folder)
    # survived: no fall within the metrics' window after the push, nor later in the run (a slow collapse)
    falls_in_run = (metrics.get("walking") or {}).get("falls")
    survived = push["survived"] and falls_in_run == 0
    return {"controller": controller, "direction": direction, "impulse_n_s": push["impulse_n_s"],
            "survived": survived, "survived_window": push["survived"], "falls_in_run": falls_in_run,
            "fall_s": push.get("fall", {}).get("first_s"),
            "zmp_min_margin_m": push.get("zmp_min_margin_m"), "exit_code": exit_code, "run": str(folder)}


def search(out: Path, controller: str, direction: str, start: float, probes: int, log: Path,
           extra: list[str]) -> list[dict]:
    """Coarse bisection: double while survived, then halve the bracket [largest survived, smallest fallen]."""
    survived_max, fallen_min = 0.0, None
    impulse, done = start, []
    for _ in range(probes):
        row = probe(out, controller, direction, impulse, extra)
        done.append(row)
        with log.open("a") as stream:
            stream.write(json.dumps(row) + "\n")
        print(json.dumps(row), flush=True)
        if row["survived"]:
            survived_max = max(survived_max, impulse)
        else:
            fallen_min = impulse if fallen_min is None else min(fallen_min, impulse)
        impulse = 2.0 * impulse if fallen_min is None else round(0.5 * (survived_max + fallen_min), 1)
    return done


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # the runs' children stop on SIGINT even if ours was ignored
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", type=Path, required=True, help="folder for the runs and results.jsonl")
    parser.add_argument("--controllers", default="nac", help="comma-separated nd_control.controller.type values")
    parser.add_argument("--directions", default="lateral,sagittal")
    parser.add_argument("--start", type=float, default=20.0, help="first impulse (N s)")
    parser.add_argument("--probes", type=int, default=4, help="runs per direction and controller")
    parser.add_argument("-p", dest="params", action="append", default=[], metavar="NODE.PARAM:=VALUE",
                        help="a further override for every run, e.g. nd_control.computed_torque.gravity_model:=load_shared")
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)
    log = args.output / "results.jsonl"
    for controller in args.controllers.split(","):
        for direction in args.directions.split(","):
            search(args.output, controller, direction, args.start, args.probes, log, args.params)
    print_table([json.loads(line) for line in log.read_text().splitlines() if line.strip()])


def print_table(rows: list[dict]) -> None:
    """Per controller and direction, every probe of the folder (this call's and earlier ones')."""
    print("| controller | direction | largest impulse survived (N s) | smallest impulse fallen (N s) | probes |")
    print("|---|---|---|---|---|")
    for controller, direction in dict.fromkeys((r["controller"], r["direction"]) for r in rows):
        mine = sorted((r for r in rows if r["controller"] == controller and r["direction"] == direction),
                      key=lambda r: r["impulse_n_s"])
        up = [r["impulse_n_s"] for r in mine if r["survived"]]
        down = [r["impulse_n_s"] for r in mine if r["survived"] is False]
        tried = ", ".join(f"{r['impulse_n_s']:.0f}" for r in mine)
        print(f"| {controller} | {direction} | {f'{max(up):.0f}' if up else '< ' + f'{min(down):.0f}'} | "
              f"{f'{min(down):.0f}' if down else '-'} | {tried} |")

if __name__ == "__main__":
    main()
