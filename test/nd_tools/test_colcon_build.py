"""Every src/nd_* package is an ament_python package that `colcon build` builds (as on a ROS 2 Jazzy install)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from nd_common.testing import scaled

REPO = Path(__file__).resolve().parents[2]
PACKAGES = sorted(p.name for p in (REPO / "src").iterdir() if (p / "package.xml").is_file())


@pytest.mark.slow
def test_colcon_builds_every_package(tmp_path):
    colcon = Path(sys.executable).parent / "colcon"
    if not colcon.exists():
        pytest.skip("colcon is not installed in this environment")
    shutil.copytree(REPO / "src", tmp_path / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    result = subprocess.run([str(colcon), "build", "--event-handlers", "console_direct-"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=scaled(600))
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert f"{len(PACKAGES)} packages finished" in result.stdout + result.stderr
    for package in PACKAGES:
        share = tmp_path / "install" / package / "share"
        assert (share / package / "package.xml").is_file()
        assert (share / "ament_index" / "resource_index" / "packages" / package).is_file()
    # the node executables land where `ros2 run <pkg> <exe>` looks for them
    assert (tmp_path / "install" / "nd_sim_bridge" / "lib" / "nd_sim_bridge" / "nd_sim_bridge").is_file()


def test_package_manifests_are_format_3_ament_python():
    for package in PACKAGES:
        text = (REPO / "src" / package / "package.xml").read_text()
        assert '<package format="3">' in text and "<build_type>ament_python</build_type>" in text
        assert (REPO / "src" / package / "resource" / package).is_file()
        assert (REPO / "src" / package / "setup.cfg").is_file()
