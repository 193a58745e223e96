"""One pushed run for the push benches (atlas_stand_push.py, atlas_walk_push.py): run an ``nd run`` command and
read back its metrics and its one push."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def run_one_push(command: list[str], folder: Path) -> tuple[dict, dict, int]:
    """(metrics.json, its single push entry, the exit code) of ``command``, which writes to ``folder``."""
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
    metrics_path = folder / "metrics.json"
    if not metrics_path.is_file():
        raise RuntimeError(f"{' '.join(command)} wrote no metrics (exit {result.returncode}): {result.stderr[-2000:]}")
    metrics = json.loads(metrics_path.read_text())
    pushes = metrics.get("pushes") or []
    if len(pushes) != 1:
        raise RuntimeError(f"{folder}: expected one push in metrics.json, got {pushes}")
    return metrics, pushes[0], result.returncode
