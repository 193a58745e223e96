"""ROS 2 environment for every process the project starts: loopback-only discovery and a
per-run ROS domain ID that no concurrent run on this machine holds.

Discovery beyond loopback happens only when the user asks for it (``nd run --discovery subnet`` or
``--peers HOST,...``, or their own ``ROS_AUTOMATIC_DISCOVERY_RANGE`` / ``ROS_STATIC_PEERS``), as rmw
reads them: ``LOCALHOST`` announces only to 127.0.0.1 (no multicast) plus the static peers,
``SUBNET`` multicasts on the LAN (plus the static peers)."""

from __future__ import annotations

import fcntl
import os
import random
import tempfile
from collections.abc import Mapping, MutableMapping, Sequence
from pathlib import Path

from nd_common.fastdds import use_project_profile

DISCOVERY_RANGE_VAR = "ROS_AUTOMATIC_DISCOVERY_RANGE"
DOMAIN_ID_VAR = "ROS_DOMAIN_ID"
STATIC_PEERS_VAR = "ROS_STATIC_PEERS"
#: ``--discovery`` choices -> ROS_AUTOMATIC_DISCOVERY_RANGE
DISCOVERY_RANGES = {"localhost": "LOCALHOST", "subnet": "SUBNET"}
# Fast DDS maps a domain to UDP ports 7400 + 250*id; ids 0..101 are valid on every OS.
MIN_DOMAIN_ID = 1
MAX_DOMAIN_ID = 101


class DomainLease:
    """Holds an exclusive lock on one ROS domain ID for the lifetime of the object.

    Concurrent runs (two test sessions, a test and ``nd run``) each lease a different ID, so
    their DDS traffic never crosses. The lock is an ``flock`` on a file in the temp dir, so a
    crashed holder releases it automatically.
    """

    def __init__(self, preferred: int | None = None, lock_dir: Path | None = None, label: str = "") -> None:
        self._lock_dir = lock_dir or default_lock_dir()
        self._lock_dir.mkdir(parents=True, exist_ok=True)
        self._handle = None
        candidates = list(range(MIN_DOMAIN_ID, MAX_DOMAIN_ID + 1))
        random.SystemRandom().shuffle(candidates)
        if preferred is not None:
            candidates.insert(0, preferred)
        for domain_id in candidates:
            # "a+": opening must not truncate the label of a live holder of this domain
            handle = open(self._lock_dir / f"domain_{domain_id}.lock", "a+")  # noqa: SIM115
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                handle.close()
                continue
            self._handle = handle
            self.domain_id = domain_id
            handle.seek(0)
            handle.truncate()
            if label:  # e.g. "nd run three_link_linear": lets `nd echo` find the run's domain
                handle.write(label)
                handle.flush()
            return
        raise RuntimeError(f"no free ROS domain ID in {MIN_DOMAIN_ID}..{MAX_DOMAIN_ID}")

    def release(self) -> None:
        if self._handle is not None:
            fcntl.flock(self._handle, fcntl.LOCK_UN)
            self._handle.close()
            self._handle = None

    def __enter__(self) -> DomainLease:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def lease_exactly(domain_id: int, label: str = "", lock_dir: Path | None = None) -> DomainLease | None:
    """The lease of ``domain_id`` itself (for a domain the user chose), None if another process holds it."""
    lock_dir = lock_dir or default_lock_dir()
    if domain_id in held_domains(lock_dir):
        return None
    lease = DomainLease(preferred=domain_id, lock_dir=lock_dir, label=label)
    if lease.domain_id != domain_id:  # taken in between: give the other one back
        lease.release()
        return None
    return lease


def default_lock_dir() -> Path:
    return Path(tempfile.gettempdir()) / "nd_ros_domains"


def held_domains(lock_dir: Path | None = None) -> dict[int, str]:
    """Domains leased by other live processes on this machine, with the label each holder wrote."""
    held: dict[int, str] = {}
    for path in sorted((lock_dir or default_lock_dir()).glob("domain_*.lock")):
        try:
            domain_id = int(path.stem.removeprefix("domain_"))
            with open(path) as handle:
                try:
                    fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
                except OSError:
                    held[domain_id] = handle.read().strip()
                else:
                    fcntl.flock(handle, fcntl.LOCK_UN)
        except (OSError, ValueError):
            continue
    return held


def ros_environment(base: Mapping[str, str] | None = None, domain_id: int | None = None) -> dict[str, str]:
    """Environment for a child process: loopback discovery unless the user chose otherwise,
    and ``domain_id`` unless ``ROS_DOMAIN_ID`` is already set by the user."""
    env = dict(os.environ if base is None else base)
    env.setdefault(DISCOVERY_RANGE_VAR, "LOCALHOST")
    use_project_profile(env)
    if domain_id is not None:
        env.setdefault(DOMAIN_ID_VAR, str(domain_id))
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


def apply_discovery(env: MutableMapping[str, str], discovery: str | None = None, peers: Sequence[str] = ()) -> None:
    """The user's explicit discovery choice on a child environment: ``discovery`` (a key of
    DISCOVERY_RANGES) sets the range; ``peers`` (host names or addresses) are added to
    ``ROS_STATIC_PEERS``, which rmw contacts by unicast in the LOCALHOST and SUBNET ranges."""
    if discovery is not None:
        if discovery not in DISCOVERY_RANGES:
            raise ValueError(f"discovery must be one of {sorted(DISCOVERY_RANGES)}, not {discovery!r}")
        env[DISCOVERY_RANGE_VAR] = DISCOVERY_RANGES[discovery]
    if peers:
        existing = [p for p in env.get(STATIC_PEERS_VAR, "").split(";") if p]
        env[STATIC_PEERS_VAR] = ";".join(dict.fromkeys([*existing, *peers]))


def describe_discovery(env: Mapping[str, str]) -> str:
    """One line for the run's banner: how this process's DDS participants find the others."""
    text = env.get(DISCOVERY_RANGE_VAR, "LOCALHOST").lower()
    if env.get(STATIC_PEERS_VAR):
        text += f" + static peers {env[STATIC_PEERS_VAR]}"
    return text


def ensure_loopback_discovery() -> None:
    """Called by every node entry point before rclpy.init: never leave loopback by default, and
    use the project's Fast DDS profile (fast repair of dropped samples) unless the user set one."""
    os.environ.setdefault(DISCOVERY_RANGE_VAR, "LOCALHOST")
    use_project_profile()
