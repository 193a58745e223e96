"""``nd run``'s render step (after metrics and plots, into DIR/render): when it runs (nd_run.render),
what metrics.json and the printout say, and that a failing render loses nothing."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from nd_common.errors import ConfigError
from nd_tools import plots, render
from nd_tools.orchestrator import Orchestrator, RunOptions

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "three_link_neuro"
SMALL = ["-p", "nd_run.render_size:=[160, 120]", "-p", "nd_run.render_fps:=10.0"]


def _orchestrator(tmp_path, scenario: str, *overrides: str) -> Orchestrator:
    args = [a for a in (*SMALL, *overrides) if a != "-p"]
    orchestrator = Orchestrator(RunOptions(scenario=scenario, output_dir=tmp_path / "run", overrides=args))
    orchestrator.logs_dir.mkdir(parents=True)
    shutil.copytree(FIXTURE / "bag", orchestrator.bag_dir)  # as if the run had just recorded it
    return orchestrator


@pytest.fixture
def no_plots(monkeypatch):
    monkeypatch.setattr(plots, "plot_run", lambda *args, **kwargs: [])  # the figures have tests of their own


def test_render_setting_auto_always_never(tmp_path):
    arm = Orchestrator(RunOptions(scenario="three_link_neuro", output_dir=tmp_path / "a"))
    assert arm.scenario.run["render"] == "auto" and arm._robot().fixed_base
    assert arm._render(None) is None  # auto: a fixed-base arm is not rendered
    atlas = Orchestrator(RunOptions(scenario="atlas_stand", output_dir=tmp_path / "b"))
    assert not atlas._robot().fixed_base and atlas._foot_model()[1] == ("l_foot", "r_foot")
    for value, expected in (("false", "never"), ("true", "always"), ("never", "never")):
        run = Orchestrator(RunOptions(scenario="atlas_stand", output_dir=tmp_path / "c",
                                      overrides=[f"nd_run.render:={value}"])).scenario.run
        assert run["render"] == expected
    assert Orchestrator(RunOptions(scenario="atlas_stand", output_dir=tmp_path / "d",
                                   overrides=["nd_run.render:=never"]))._render(None) is None
    with pytest.raises(ConfigError, match="render_size"):
        Orchestrator(RunOptions(scenario="atlas_stand", overrides=["nd_run.render_size:=[161, 120]"]))


def test_analyse_renders_into_the_run_folder_and_lists_it(tmp_path, no_plots, capsys):
    orchestrator = _orchestrator(tmp_path, "three_link_neuro", "-p", "nd_run.render:=always")
    orchestrator._analyse(0)
    summary = json.loads((orchestrator.run_dir / "metrics.json").read_text())
    assert summary["joints"]["names"] == ["joint1", "joint2", "joint3"]  # the metrics are all there
    rendered = summary["render"]
    assert rendered["filmstrip"] == str(orchestrator.run_dir / "render" / "filmstrip.png")
    assert Path(rendered["filmstrip"]).is_file() and Path(rendered["video"]).is_file()
    assert rendered["video_frames"] == 5 and rendered["size"] == [160, 120]
    printed = capsys.readouterr().err
    assert f"filmstrip: {rendered['filmstrip']}" in printed and f"video: {rendered['video']}" in printed


def test_a_failing_render_keeps_the_bag_and_the_metrics(tmp_path, no_plots, monkeypatch, capsys):
    def broken(*args, **kwargs):
        raise RuntimeError("TinyRenderer ran out of triangles")

    monkeypatch.setattr(render, "render", broken)
    orchestrator = _orchestrator(tmp_path, "three_link_neuro", "-p", "nd_run.render:=always")
    orchestrator._analyse(0)
    summary = json.loads((orchestrator.run_dir / "metrics.json").read_text())
    assert summary["render"] == {"error": "RuntimeError: TinyRenderer ran out of triangles"}
    assert summary["joints"]["names"] and (orchestrator.bag_dir / "bag_0.mcap").is_file()
    printed = capsys.readouterr().err
    assert "rendering failed (RuntimeError: TinyRenderer ran out of triangles)" in printed
    assert "render: failed" in printed and "metrics:" in printed
