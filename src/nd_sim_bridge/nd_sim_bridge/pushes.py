"""Scripted external pushes (ROS-free): which push acts at a time, and the schedule's checks.

A push is a constant force (N, world frame) on one link's centre of mass over the half-open window
[time_s, time_s + duration_s) of simulated time. The world applies every push active at the start of
a physics step for that step (PyBullet clears external forces after each step), so a push of
duration d on a step dt acts over round(d / dt) steps: impulse = force x steps x dt.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from nd_common.errors import ConfigError

#: Times closer than this (s) are equal: a window's edges fall on physics steps without rounding surprises.
TIME_TOLERANCE_S = 1e-9


@dataclass(frozen=True)
class Push:
    """One push: ``force_n`` (x, y, z, N, world frame) on ``link``'s COM over [time_s, time_s + duration_s)."""

    name: str
    link: str
    time_s: float
    duration_s: float
    force_n: tuple[float, float, float]

    @property
    def end_s(self) -> float:
        return self.time_s + self.duration_s

    def active(self, time_s: float) -> bool:
        """Whether the push acts on the step starting at ``time_s``."""
        return self.time_s - TIME_TOLERANCE_S <= time_s < self.end_s - TIME_TOLERANCE_S

    @property
    def impulse_n_s(self) -> float:
        """|force| x duration (N s)."""
        return math.hypot(*self.force_n) * self.duration_s


@dataclass(frozen=True)
class PushSchedule:
    """The pushes of a run, in configuration order."""

    pushes: tuple[Push, ...] = ()

    def active(self, time_s: float) -> list[Push]:
        """The pushes acting on the step that starts at ``time_s``."""
        return [push for push in self.pushes if push.active(time_s)]

    def ending(self, previous_s: float, time_s: float) -> list[Push]:
        """The pushes active at ``previous_s`` and no longer at ``time_s`` (their end fell in between)."""
        return [push for push in self.pushes if push.active(previous_s) and not push.active(time_s)]

    @property
    def links(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(push.link for push in self.pushes))


def check_schedule(pushes: Sequence[Push], links: Iterable[str], key: str) -> PushSchedule:
    """The schedule of ``pushes`` after its checks; a ConfigError names ``<key>.<name>.<field>``:
    a link not among ``links``, a duration that is not positive, two pushes on one link whose windows
    overlap (each message on /nd_sim/pushes is one push on its link)."""
    known = list(links)
    for push in pushes:
        if push.link not in known:
            raise ConfigError(f"{key}.{push.name}.link", f"link {push.link!r} is not in the URDF", known=known)
        if not push.duration_s > 0.0:
            raise ConfigError(f"{key}.{push.name}.duration_s", f"must be > 0, got {push.duration_s}")
        if not push.time_s >= 0.0:
            raise ConfigError(f"{key}.{push.name}.time_s", f"must be >= 0, got {push.time_s}")
    for i, first in enumerate(pushes):
        for second in pushes[i + 1:]:
            if first.link == second.link and first.time_s < second.end_s and second.time_s < first.end_s:
                raise ConfigError(f"{key}.{second.name}.time_s",
                                  f"push {second.name!r} [{second.time_s}, {second.end_s}) s overlaps push "
                                  f"{first.name!r} [{first.time_s}, {first.end_s}) s on link {first.link!r}")
    return PushSchedule(tuple(pushes))
