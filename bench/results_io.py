"""The benchmarks' JSON results in bench/results/ (``make bench`` writes them, ``make bench-compare``
compares them with the committed ones): one file per benchmark, with when, where and at what load."""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).resolve().parent / "results"


def write_results(name: str, results: dict[str, Any]) -> Path:
    """bench/results/<name>.json: ``results`` plus the time, the machine and its load average."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.json"
    payload = {"when": time.strftime("%Y-%m-%d %H:%M:%S"), "machine": platform.machine(), "cpus": os.cpu_count(),
               "load_average": list(os.getloadavg()), **results}
    path.write_text(json.dumps(payload, indent=2, default=float) + "\n")
    return path
