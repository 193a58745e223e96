"""Regenerate the small recordings the replay tests use (``make fixtures``).

Each fixture is a short, zstd-compressed lock-step run of a scenario: ``<out>/<name>/bag/`` (a
rosbag2 bag) and ``<out>/<name>/params.yaml`` (the run's parameters, which the replayed node gets).

    python -m nd_tools.fixtures test/data
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

from nd_tools.orchestrator import RECORDER, Orchestrator, RunOptions
from nd_tools.scenario import write_params

#: name -> (scenario, simulated seconds): three_link_neuro exercises all four nodes' neuro-dynamic paths
#: (DNN trajectory, M-ZNN CLIK, neuro-adaptive control, the PyBullet bridge).
FIXTURES = {"three_link_neuro": ("three_link_neuro", 0.4)}


#: Run-specific keys (paths into the temporary run folder) that a fixture does not keep.
RUN_KEYS = ("stats_path", "run.status_path", "output_dir")


def portable_params(document: dict[str, Any]) -> dict[str, Any]:
    """The run's parameter file without the recorder section and the paths into the run folder."""
    return {node: {"ros__parameters": {k: v for k, v in body["ros__parameters"].items() if k not in RUN_KEYS}}
            for node, body in document.items() if node != RECORDER}


def make_fixture(out_dir: Path, name: str, scenario: str, duration_s: float) -> Path:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        code = Orchestrator(RunOptions(scenario=scenario, duration_s=duration_s, output_dir=run_dir, quiet=True,
                                       overrides=["nd_run.compression:=zstd"])).run()
        if code != 0:
            raise SystemExit(f"fixture {name}: the run failed (exit {code}); see {run_dir / 'logs'}")
        target = out_dir / name
        if target.exists():
            shutil.rmtree(target)
        target.mkdir(parents=True)
        shutil.copytree(run_dir / "bag", target / "bag")
        write_params(portable_params(yaml.safe_load((run_dir / "params.yaml").read_text())), target / "params.yaml")
    return target


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path)
    args = parser.parse_args(argv)
    for name, (scenario, duration_s) in FIXTURES.items():
        target = make_fixture(args.out_dir, name, scenario, duration_s)
        size = sum(p.stat().st_size for p in target.rglob("*") if p.is_file())
        print(f"{target}: {size / 1024:.0f} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
