"""bench/controller_replay.py: a recorded lock-step run's controller inputs, replayed offline through the
controller its params.yaml describes, give the recorded efforts; a changed gain does not."""

import subprocess
import sys
from pathlib import Path

import pytest

from nd_common.testing import scaled

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import controller_replay as cr

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(scope="module")
def nac_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("replay") / "three_link_neuro"
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "run", "three_link_neuro", "--composed",
                             "--duration", "0.3", "-o", str(out), "-q", "-p", "nd_run.render:=never"],
                            capture_output=True, text=True, timeout=scaled(600))
    assert result.returncode == 0, result.stdout + result.stderr
    return out


def test_the_replay_gives_the_recorded_efforts_and_splits_out_the_learned_torque(nac_run):
    result = cr.replay(nac_run)
    assert result["controller"] == "NeuroAdaptiveController" and result["ticks"] >= 300
    assert result["max_abs_difference_from_recorded_n_m"] < 1e-9
    learned = result["learned_torque_n_m"]
    assert len(learned["joints"]) == 3 and all(g is None for g in learned["rms_gated"])  # no stance gate
    assert all(u > 0.0 for u in learned["rms_ungated"])  # the networks learned something in 0.3 s


def test_a_replay_with_another_gain_differs(nac_run, tmp_path):
    changed = tmp_path / "changed"
    changed.mkdir()
    (changed / "bag").symlink_to(nac_run / "bag")
    params = (nac_run / "params.yaml").read_text()
    assert '"nac.f": 300.0' in params
    (changed / "params.yaml").write_text(params.replace('"nac.f": 300.0', '"nac.f": 301.0'))
    assert cr.replay(changed)["max_abs_difference_from_recorded_n_m"] > 1e-6
