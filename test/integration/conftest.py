"""Fixtures of the tests that run the whole graph with `nd run`."""

from __future__ import annotations

import json
import subprocess
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from nd_common.testing import scaled


def _wait_for_ticks(run_dir: Path, processes: Sequence[subprocess.Popen], ticks: int, timeout_s: float = 120.0) -> None:
    """Until the bridge of the run in ``run_dir`` reports ``ticks`` steps (its status file); fails as soon
    as one of ``processes`` stops (with its output when it is piped) or after ``timeout_s`` (scaled)."""
    status = run_dir / "logs" / "bridge_status.json"
    deadline = time.monotonic() + scaled(timeout_s)
    while time.monotonic() < deadline:
        for process in processes:
            assert process.poll() is None, f"{process.args} stopped before the run stepped: " + (
                process.stdout.read() if process.stdout else "(output in its log)")
        try:
            if json.loads(status.read_text())["ticks"] >= ticks:
                return
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.1)
    raise AssertionError(f"the run in {run_dir} did not step {ticks} times in {timeout_s} s")


@pytest.fixture
def wait_for_ticks() -> Callable[..., None]:
    """``wait_for_ticks(run_dir, processes, ticks, timeout_s=120)``: wait for a run to be stepping."""
    return _wait_for_ticks
