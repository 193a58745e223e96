"""The project's Fast DDS profile (``fastdds_profile.xml``: a 50 ms heartbeat period for reliable
writers, so a sample the transport dropped is repaired in milliseconds instead of up to 3 s).

Measured with a 2 kHz burst of the graph's 12 topics on this 2-core machine under load: with the
default profile the low-rate /nd/markers topic lost its tail in 3 of 14 runs (its writer exited
before the repair); with this profile in 0 of 16.

A graph split across hosts (``nd run --nodes``) uses a variant, written into the run folder
(``write_split_profile``): the same writer defaults plus a participant profile with a short
discovery lease (3 s instead of Fast DDS's 20 s, announced every second), so the nodes of a host
that died or became unreachable leave the ROS graph before the bridge's 10 s lock-step timeout,
which then names them. Discovery itself (loopback, subnet multicast, static peers) is left to the
ROS 2 environment variables, which rmw_fastrtps applies on top of this profile.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path

PROFILE_VARS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
SPLIT_LEASE_S = 3
SPLIT_ANNOUNCEMENT_S = 1

_SPLIT_PARTICIPANT = """  <!-- A graph split across hosts (nd run with a share of the nodes): a participant that stops
       announcing itself for {lease} s (its process died, its host is unreachable) leaves the graph. -->
  <participant profile_name="nd_split_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>{lease}</sec><nanosec>0</nanosec></leaseDuration>
          <leaseAnnouncement><sec>{announce}</sec><nanosec>0</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
"""


def profile_path() -> Path:
    return Path(__file__).with_name("fastdds_profile.xml")


def user_profile(env: MutableMapping[str, str] | None = None) -> str | None:
    """The profile file the user chose (one of PROFILE_VARS), or None (also when it is the project's own,
    which an earlier ``use_project_profile`` may have set)."""
    target = os.environ if env is None else env
    chosen = next((target[var] for var in PROFILE_VARS if target.get(var)), None)
    return None if chosen == str(profile_path()) else chosen


def use_project_profile(env: MutableMapping[str, str] | None = None) -> None:
    """Point Fast DDS at the project's profile unless the user chose one; call before rclpy.init
    (or on a child process's environment)."""
    target = os.environ if env is None else env
    if user_profile(target) is None:
        target[PROFILE_VARS[0]] = str(profile_path())


def split_profile_text(lease_s: int = SPLIT_LEASE_S, announcement_s: int = SPLIT_ANNOUNCEMENT_S) -> str:
    """The project's profile plus the split-graph participant profile (short discovery lease)."""
    if not 0 < announcement_s < lease_s:
        raise ValueError("the lease must be longer than the announcement period")
    text = profile_path().read_text()
    closing = text.rindex("</profiles>")
    return text[:closing] + _SPLIT_PARTICIPANT.format(lease=lease_s, announce=announcement_s) + text[closing:]


def write_split_profile(path: Path, lease_s: int = SPLIT_LEASE_S, announcement_s: int = SPLIT_ANNOUNCEMENT_S) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(split_profile_text(lease_s, announcement_s))
    return path
