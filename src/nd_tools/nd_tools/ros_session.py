"""The ROS side of the inspection commands (``nd topics/echo/record/play``): which domain to join,
an rclpy context + node + EventsExecutor for the command's lifetime, and topic discovery.

Domain: the user's ``ROS_DOMAIN_ID`` if set; else ``--domain``; else the domain of the one
``nd run`` currently running on this machine (it leases its domain with the label
``nd run <scenario>``, see ``nd_common.env.held_domains``); else a freshly leased one. Discovery
stays on the loopback interface unless the user chose otherwise.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any

from nd_common.env import DISCOVERY_RANGE_VAR, DOMAIN_ID_VAR, DomainLease, held_domains
from nd_common.fastdds import use_project_profile
from nd_common.private_context import close_private_node
from nd_tools.bag_format import BagError

RUN_LABEL_PREFIX = "nd run"


class CommandError(BagError):
    """A command cannot do what it was asked (missing topic, ambiguous domain...)."""


def choose_domain(requested: int | None) -> tuple[int | None, DomainLease | None, str]:
    """(domain id, a lease to hold while running or None, how it was chosen)."""
    if os.environ.get(DOMAIN_ID_VAR):
        return int(os.environ[DOMAIN_ID_VAR]), None, f"{DOMAIN_ID_VAR} from the environment"
    if requested is not None:
        return requested, None, "--domain"
    runs = {d: label for d, label in held_domains().items() if label.startswith(RUN_LABEL_PREFIX)}
    if len(runs) == 1:
        (domain, label), = runs.items()
        return domain, None, f"the running `{label}`"
    if len(runs) > 1:
        listing = ", ".join(f"{d} ({label})" for d, label in sorted(runs.items()))
        raise CommandError(f"several runs are active ({listing}); choose one with --domain or {DOMAIN_ID_VAR}")
    lease = DomainLease()
    return lease.domain_id, lease, "a fresh leased domain (no `nd run` is active)"


class RosSession:
    """``with RosSession("nd_echo", domain) as s:`` -> ``s.node``, ``s.spin_once()``."""

    def __init__(self, node_name: str, domain: int | None = None, verbose: bool = False) -> None:
        self.node_name = node_name
        self.requested_domain = domain
        self.verbose = verbose
        self.node: Any = None
        self._lease: DomainLease | None = None

    def __enter__(self) -> RosSession:
        import rclpy
        from rclpy.context import Context
        from rclpy.experimental.events_executor import EventsExecutor
        from rclpy.signals import SignalHandlerOptions

        os.environ.setdefault(DISCOVERY_RANGE_VAR, "LOCALHOST")
        use_project_profile()
        domain, self._lease, how = choose_domain(self.requested_domain)
        os.environ[DOMAIN_ID_VAR] = str(domain)
        if self.verbose:
            print(f"ROS_DOMAIN_ID={domain} ({how})", file=sys.stderr)
        self.domain_id = domain
        self.context = Context()
        rclpy.init(args=[], context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(self.node_name, context=self.context, start_parameter_services=False)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        return self

    def spin_once(self, timeout_s: float = 0.01) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def spin_for(self, duration_s: float) -> None:
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self.spin_once(min(0.01, max(0.0, end - time.monotonic())))

    def ok(self) -> bool:
        return self.context.ok()

    def __exit__(self, *exc: object) -> None:
        try:
            close_private_node(self.context, self.node, self.executor)
        finally:
            if self._lease is not None:
                self._lease.release()


def discover_topics(session: RosSession, settle_s: float = 0.3, max_s: float = 5.0, min_s: float = 3.0,
                    include_hidden: bool = False) -> dict[str, list[str]]:
    """Topic -> types, once at least ``min_s`` passed (remote participants take a moment to be
    discovered) and the list has not changed for ``settle_s`` (at most ``max_s``)."""
    start = time.monotonic()
    end = start + max(max_s, min_s)
    last: dict[str, list[str]] = {}
    stable_since = time.monotonic()
    while time.monotonic() < end:
        session.spin_once(0.02)
        current = {name: list(types) for name, types in session.node.get_topic_names_and_types()
                   if include_hidden or not any(p.startswith("_") for p in name.split("/") if p)}
        if current != last:
            last = current
            stable_since = time.monotonic()
        elif time.monotonic() - start >= min_s and time.monotonic() - stable_since >= settle_s:
            break
    return dict(sorted(last.items()))


def wait_for_publishers(session: RosSession, topic: str, timeout_s: float) -> tuple[str, list[Any]]:
    """(type, publisher endpoint infos) of ``topic`` once it has a publisher; CommandError after
    ``timeout_s``."""
    end = time.monotonic() + timeout_s
    while True:
        publishers = session.node.get_publishers_info_by_topic(topic)
        if publishers:
            types = sorted({p.topic_type for p in publishers})
            if len(types) > 1:
                raise CommandError("the topic's publishers disagree on its type", topic=topic, types=types)
            return types[0], publishers
        if time.monotonic() >= end:
            raise CommandError(f"topic {topic} has no publisher (waited {timeout_s:g} s)", topic=topic,
                               domain=session.domain_id)
        session.spin_once(0.05)
