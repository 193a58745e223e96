"""Replay tests: each graph node, alone in its process, fed the fixture recording's inputs in
lock-step, reproduces the recorded outputs (fixture: `make fixtures`, a 0.4 s three_link_neuro run).

Tolerances: the simulator and the controller are deterministic to the bit on the machine that
recorded; across machines numpy/BLAS kernels may round differently, so values are compared to
1e-9 (absolute, the messages' units) and the exact-byte count is reported in the assertion message.
The trajectory node retrains its DNN from the seeded spec (Levenberg-Marquardt): its weights may
differ in the last bits across machines, hence 1e-6 m there.
"""

from pathlib import Path

import pytest

from nd_tools.replay import replay_node

pytestmark = [pytest.mark.ros, pytest.mark.slow]
FIXTURE = Path(__file__).resolve().parents[1] / "data" / "three_link_neuro"
TICKS = 300


@pytest.mark.parametrize("node, tolerance", [
    ("nd_sim_bridge", 1e-9),
    ("nd_control", 1e-9),
    ("nd_ik", 1e-9),
    ("nd_trajectory", 1e-6),
])
def test_node_reproduces_its_recorded_outputs(node, tolerance, tmp_path):
    result = replay_node(node, FIXTURE, tmp_path, ticks=TICKS)
    result.assert_matches(tolerance)
    for comparison in result.comparisons.values():
        print(f"{node} {comparison.topic}: {comparison.exact}/{comparison.compared} byte-identical, "
              f"max |difference| {comparison.max_abs_difference:.3g}")
