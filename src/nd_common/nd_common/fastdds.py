"""The project's Fast DDS profile (``fastdds_profile.xml``: a 50 ms heartbeat period for reliable
writers, so a sample the transport dropped is repaired in milliseconds instead of up to 3 s).

Measured with a 2 kHz burst of the graph's 12 topics on this 2-core machine under load: with the
default profile the low-rate /nd/markers topic lost its tail in 3 of 14 runs (its writer exited
before the repair); with this profile in 0 of 16."""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path

PROFILE_VARS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def profile_path() -> Path:
    return Path(__file__).with_name("fastdds_profile.xml")


def use_project_profile(env: MutableMapping[str, str] | None = None) -> None:
    """Point Fast DDS at the project's profile unless the user chose one; call before rclpy.init
    (or on a child process's environment)."""
    target = os.environ if env is None else env
    if not any(target.get(var) for var in PROFILE_VARS):
        target[PROFILE_VARS[0]] = str(profile_path())
