"""Safe start in the graph: a reference that does not start at the robot's pose is approached within
the URDF's joint velocity limits, with the trajectory held at its start until the approach ends."""

import json
import subprocess
import sys

import numpy as np
import pytest

from nd_common.testing import scaled
from nd_tools import analysis

pytestmark = [pytest.mark.ros, pytest.mark.slow]

# the example: the circle starts 0.58 m from the arm's end effector at (1.7, 0)
OFF_START = ("-p", "nd_trajectory.task.ee.center:=[1.1,0.5]", "-p", "nd_trajectory.task.ee.diameter:=0.6")


def run(tmp_path, *extra: str) -> tuple[dict, object]:
    out = tmp_path / "run"
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "run", "three_link_apf", "--duration", "1.5",
                             "-o", str(out), "-q", *OFF_START, *extra], capture_output=True, text=True, timeout=scaled(600))
    assert result.returncode == 0, result.stdout + result.stderr
    return json.loads((out / "metrics.json").read_text()), out


def test_an_off_reference_start_is_approached_within_the_joint_limits(tmp_path):
    metrics, out = run(tmp_path)
    approach, limits = metrics["approach"], metrics["limits"]
    assert approach["needed"] and approach["start_task_error_m"] == pytest.approx(0.583, abs=1e-3)
    assert approach["target_converged"] and 0.1 < approach["duration_s"] < 1.5
    # the simulated arm, not only the reference: peak |qdot| below the URDF limit (30 rad/s), and during
    # the approach below the approach's own fraction of it (0.5)
    assert limits["arm_peak_velocity_over_limit"] <= 1.0
    assert approach["arm_peak_velocity_over_limit"] <= 0.5
    assert limits["velocity_limit_rad_s"] == [30.0, 30.0, 30.0]
    # the trajectory waited at its start until the approach ended, then ran
    data = analysis.load_run(out / "bag")
    desired = data.task_desired
    held = desired.t < approach["end_s"]
    assert np.ptp(desired.position[held], axis=0).max() == 0.0
    assert np.ptp(desired.position[~held], axis=0).max() > 0.01
    # the approach ends on the first reference point: the experiment starts there, with the arm on it
    actual = data.task_actual
    at_end = np.searchsorted(actual.t, approach["end_s"])
    start_error = np.linalg.norm(actual.position[at_end, 0, :2] - desired.position[held][0, 0, :2])
    assert start_error < 5e-3
    assert "ee" in metrics["tasks_after_approach"]


def test_without_the_approach_the_arm_flies_to_the_reference(tmp_path):
    """The protection test: the same start with the approach switched off exceeds the URDF limit."""
    metrics, _ = run(tmp_path, "-p", "nd_ik.approach.enabled:=false")
    assert not metrics["approach"].get("duration_s")
    assert metrics["limits"]["arm_peak_velocity_over_limit"] > 1.0
