"""`make test-stress`: the ROS tests (`pytest -m ros`) ROUNDS times in a row, with two CPU-burning
processes beside them, to show the suite does not depend on luck (0 failures expected).

    python bench/stress_tests.py [--rounds 20] [--burners 2] [-- extra pytest arguments]

The tests' timeouts scale with the measured load (nd_common.testing.time_scale; ND_TEST_TIME_SCALE
overrides it). Writes ``stress.json`` (per round: exit code, failures, duration) into --out.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import IO

from nd_common.testing import interrupt_on_sigterm

BURN = "while True: pass"
SUITE_STOP_TIMEOUT_S = 120.0  # a stopped suite tears its fixtures down within this


def run_suite(command: list[str], stream: IO[bytes]) -> int:
    """One round; interrupted, the suite gets SIGTERM (its conftest stops the runs it waits for) and is
    waited for, not killed: a SIGKILLed pytest would leave its ``nd run``s running."""
    suite = subprocess.Popen(command, stdout=stream, stderr=subprocess.STDOUT)
    try:
        return suite.wait()
    except BaseException:
        suite.terminate()
        try:
            suite.wait(timeout=SUITE_STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            suite.kill()
        raise


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--burners", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("pytest_args", nargs="*", help="extra pytest arguments (after --)")
    args = parser.parse_args(argv)
    out = args.out or Path("runs") / f"stress-{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    out.mkdir(parents=True, exist_ok=True)
    interrupt_on_sigterm()  # stopped by SIGTERM: the finally below still stops the suite and the burners
    burners = [subprocess.Popen([sys.executable, "-c", BURN]) for _ in range(args.burners)]
    rounds = []
    try:
        for k in range(args.rounds):
            started = time.monotonic()
            log = out / f"round_{k + 1:02d}.log"
            with log.open("wb") as stream:
                code = run_suite([sys.executable, "-m", "pytest", "-m", "ros", "-q", "-p", "no:randomly",
                                  *args.pytest_args], stream)
            summary = log.read_text(errors="replace").strip().splitlines()[-1:] or [""]
            failed = sum(int(n) for n in re.findall(r"(\d+) (?:failed|error)", summary[0]))
            rounds.append({"round": k + 1, "exit_code": code, "failed": failed, "summary": summary[0],
                           "duration_s": time.monotonic() - started})
            print(f"round {k + 1}/{args.rounds}: {summary[0]} ({rounds[-1]['duration_s']:.0f} s)", flush=True)
            (out / "stress.json").write_text(json.dumps({"burners": args.burners, "rounds": rounds}, indent=2))
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    failures = sum(1 for r in rounds if r["exit_code"] != 0)
    print(f"{len(rounds)} rounds, {failures} with failures (log and stress.json in {out})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
