"""The walking push tables (README, "Dynamic walking"): one 0.1 s push on the pelvis in the 5th step of a
walking scenario, at a gait phase, for each row and impulse until the first fall.

Each probe is one lock-step ``nd run SCENARIO --composed --duration 19`` (4-5 s after the push). The push is
started by the right foot's contact events (``perturbation.push.p.after``, nd_sim_bridge.pushes), not at a time,
so a row hits the same phase under every controller: mid-swing = its lift-off after 13 s + 0.5 s (half the 1.0 s
swing), mid double support = its touchdown after 13 s + 0.25 s (half the 0.5 s double support). Survived =
``metrics.json``'s ``pushes[0].survived`` and no fall later in the run (``walk.fell``); each probe's phase as hit
(``pushes[0].contact_phase``) is in ``results.jsonl``. A row stops at its first fall. Usage:

    .venv/bin/python bench/atlas_walk_push.py -o runs/walk_push_ct --scenario atlas_walk_dynamic_ct
    .venv/bin/python bench/atlas_walk_push.py -o runs/walk_push_nac_id --scenario atlas_walk_dynamic_nac \\
        -p nd_control.nac.prior:=contact_dynamics --jobs 2
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from push_probe import run_one_push

PUSH = "nd_sim_bridge.perturbation.push.p"
ARM_S, DURATION_S, RUN_S = 13.0, 0.1, 19.0
#: row -> (force direction, contact event of r_foot, delay after it in s)
ROWS = {
    "lateral, mid-swing, +y": ((0.0, 1.0, 0.0), "lift_off", 0.5),
    "lateral, mid-swing, -y": ((0.0, -1.0, 0.0), "lift_off", 0.5),
    "lateral, mid double support, +y": ((0.0, 1.0, 0.0), "touchdown", 0.25),
    "lateral, mid double support, -y": ((0.0, -1.0, 0.0), "touchdown", 0.25),
    "sagittal, mid-swing, +x": ((1.0, 0.0, 0.0), "lift_off", 0.5),
}


def push_overrides(row: str, impulse_n_s: float) -> list[str]:
    """The ``-p`` overrides of the push of ``row`` at ``impulse_n_s``."""
    direction, event, delay_s = ROWS[row]
    force = [round(c * impulse_n_s / DURATION_S, 6) for c in direction]
    return [f"{PUSH}.link:=pelvis", f"{PUSH}.time_s:={ARM_S}", f"{PUSH}.after:={event}", f"{PUSH}.contact_link:=r_foot",
            f"{PUSH}.delay_s:={delay_s}", f"{PUSH}.duration_s:={DURATION_S}", f"{PUSH}.force_n:={json.dumps(force)}"]


def probe(out: Path, scenario: str, row: str, impulse_n_s: float, extra: list[str]) -> dict:
    """One run of ``scenario`` with the push of ``row`` at ``impulse_n_s``; its result."""
    folder = out / f"{row.replace(', ', '_').replace(' ', '_')}_{impulse_n_s:g}"
    command = [sys.executable, "-m", "nd_tools.cli", "run", scenario, "--composed", "-q", "--duration", str(RUN_S),
               "-o", str(folder), "-p", "nd_run.render:=never",
               *(a for p in [*push_overrides(row, impulse_n_s), *extra] for a in ("-p", p))]
    metrics, push, exit_code = run_one_push(command, folder)
    walk = metrics.get("walk") or {}
    return {"scenario": scenario, "row": row, "impulse_n_s": push["impulse_n_s"],
            "survived": bool(push["survived"]) and not walk.get("fell"),
            "fall_s": (walk.get("fall") or {}).get("first_s"), "start_s": push["start_s"],
            "contact_phase": push.get("contact_phase"), "exit_code": exit_code, "run": str(folder)}


def escalate(out: Path, scenario: str, row: str, impulses: list[float], log: Path, extra: list[str]) -> list[dict]:
    """The row's impulses in order until the first fall."""
    done = []
    for impulse in impulses:
        result = probe(out, scenario, row, impulse, extra)
        done.append(result)
        with log.open("a") as stream:
            stream.write(json.dumps(result) + "\n")
        print(json.dumps(result), flush=True)
        if not result["survived"]:
            break
    return done


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # the runs' children stop on SIGINT even if ours was ignored
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", type=Path, required=True, help="folder for the runs and results.jsonl")
    parser.add_argument("--scenario", default="atlas_walk_dynamic_ct")
    parser.add_argument("--rows", default=";".join(ROWS), help=f"';'-separated rows of {list(ROWS)}")
    parser.add_argument("--impulses", default="10,20,30,40", help="N s, tried in order until the first fall")
    parser.add_argument("--jobs", type=int, default=1, help="rows run at once (each run takes one core)")
    parser.add_argument("-p", dest="params", action="append", default=[], metavar="NODE.PARAM:=VALUE",
                        help="a further override for every run, e.g. nd_control.nac.prior:=contact_dynamics")
    args = parser.parse_args()
    rows = args.rows.split(";")
    unknown = [row for row in rows if row not in ROWS]
    if unknown:
        parser.error(f"unknown rows {unknown}; known: {list(ROWS)}")
    impulses = [float(v) for v in args.impulses.split(",")]
    args.output.mkdir(parents=True, exist_ok=True)
    log = args.output / "results.jsonl"
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        list(pool.map(lambda row: escalate(args.output, args.scenario, row, impulses, log, args.params), rows))
    print_table([json.loads(line) for line in log.read_text().splitlines() if line.strip()])


def print_table(results: list[dict]) -> None:
    """Per row, every probe of the folder (this call's and earlier ones') in impulse order."""
    print("| push (0.1 s on the pelvis, 5th step) | " + " / ".join(f"{r:g}" for r in (10, 20, 30, 40)) +
          " N s | largest survived |")
    print("|---|---|---|")
    for row in ROWS:
        mine = sorted((r for r in results if r["row"] == row), key=lambda r: r["impulse_n_s"])
        if not mine:
            continue
        cells = ["survived" if r["survived"] else f"falls at {r['fall_s']:.1f} s" for r in mine]
        up = [r["impulse_n_s"] for r in mine if r["survived"]]
        fell = any(not r["survived"] for r in mine)
        largest = f"{max(up):.0f}" if up else "< " + f"{mine[0]['impulse_n_s']:.0f}"
        print(f"| {row} | {' / '.join(cells)} | {largest if fell or not up else '≥ ' + largest} N s |")


if __name__ == "__main__":
    main()
