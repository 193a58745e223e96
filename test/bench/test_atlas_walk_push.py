"""bench/atlas_walk_push.py: its pushes are valid triggered pushes of the walking scenarios, a row stops at
its first fall, and the table states what was run."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import atlas_walk_push as awp

from nd_sim_bridge.config import BridgeConfig, preflight
from nd_sim_bridge.pushes import PushTrigger
from nd_tools.scenario import load_scenario


def test_each_rows_push_is_a_triggered_push_the_scenario_accepts():
    for row, (direction, event, delay_s) in awp.ROWS.items():
        scenario = load_scenario("atlas_walk_dynamic_ct", awp.push_overrides(row, 20.0))
        config = BridgeConfig.from_params(scenario.sections["nd_sim_bridge"])
        preflight(config)
        (push,) = config.perturbation.pushes()
        assert push.trigger == PushTrigger(event, "r_foot", delay_s, 0.02) and push.time_s == awp.ARM_S
        assert push.impulse_n_s == 20.0 and [round(f / 200.0, 9) for f in push.force_n] == list(direction)


def test_a_row_stops_at_its_first_fall_and_the_table_says_so(tmp_path, monkeypatch, capsys):
    falls_from = {"lateral, mid-swing, +y": 30.0, "lateral, mid-swing, -y": 10.0}

    def probe(out, scenario, row, impulse, extra):
        survived = impulse < falls_from.get(row, 1e9)
        return {"scenario": scenario, "row": row, "impulse_n_s": impulse, "survived": survived,
                "fall_s": None if survived else 16.0}

    monkeypatch.setattr(awp, "probe", probe)
    log = tmp_path / "results.jsonl"
    done = awp.escalate(tmp_path, "s", "lateral, mid-swing, +y", [10.0, 20.0, 30.0, 40.0], log, [])
    assert [r["impulse_n_s"] for r in done] == [10.0, 20.0, 30.0]
    done += awp.escalate(tmp_path, "s", "lateral, mid-swing, -y", [10.0, 20.0], log, [])
    done += awp.escalate(tmp_path, "s", "sagittal, mid-swing, +x", [10.0, 20.0], log, [])
    awp.print_table(done)
    table = capsys.readouterr().out
    assert "| lateral, mid-swing, +y | survived / survived / falls at 16.0 s | 20 N s |" in table
    assert "| lateral, mid-swing, -y | falls at 16.0 s | < 10 N s |" in table
    assert "| sagittal, mid-swing, +x | survived / survived | ≥ 20 N s |" in table
