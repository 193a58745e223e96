"""Scripted external pushes (ROS-free): which push acts at a time, and the schedule's checks.

A push is a constant force (N, world frame) on one link's centre of mass over the half-open window
[time_s, time_s + duration_s) of simulated time. The world applies every push active at the start of
a physics step for that step (PyBullet clears external forces after each step), so a push of
duration d on a step dt acts over round(d / dt) steps: impulse = force x steps x dt.

A push may start at a contact event instead of a fixed time (``PushTrigger``): ``delay_s`` after a
contact link's first lift-off (or touchdown) at or after the push's ``time_s``, so "mid-swing of the
5th step" hits the same gait phase under every controller, whose steps drift apart in time (a gait
clock that waits for touchdown). A foot's contact flickers as it lands or lifts, so an event counts
once the old contact state has held for ``hold_s`` and then the new one has too (its time is the new
state's first step). The run's actual windows are kept by ``PushTimeline``: a triggered push's is
fixed once its event is seen; it never overlaps another push on its link (it starts at that push's
end instead).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

from nd_common.errors import ConfigError

#: Times closer than this (s) are equal: a window's edges fall on physics steps without rounding surprises.
TIME_TOLERANCE_S = 1e-9


#: What starts a push: its time, or a contact link's lift-off or touchdown (``PushTrigger``).
PUSH_STARTS = ("time", "lift_off", "touchdown")


@dataclass(frozen=True)
class PushTrigger:
    """A push started ``delay_s`` after ``contact_link``'s first ``event`` (lift_off: contact, then none;
    touchdown: none, then contact) at or after the push's ``time_s``; the old state and then the new one
    must each hold ``hold_s`` (``delay_s >= hold_s``: the push cannot start before its event is known)."""

    event: str
    contact_link: str
    delay_s: float = 0.0
    hold_s: float = 0.02


@dataclass(frozen=True)
class Push:
    """One push: ``force_n`` (x, y, z, N, world frame) on ``link``'s COM over [time_s, time_s + duration_s).
    With a ``trigger``, ``time_s`` is when the push starts watching for its contact event."""

    name: str
    link: str
    time_s: float
    duration_s: float
    force_n: tuple[float, float, float]
    trigger: PushTrigger | None = None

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
    """The pushes of a run as configured, in configuration order (their windows: ``PushTimeline``)."""

    pushes: tuple[Push, ...] = ()

    @property
    def links(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(push.link for push in self.pushes))


def check_schedule(pushes: Sequence[Push], links: Iterable[str], key: str,
                   contact_links: Iterable[str] = ()) -> PushSchedule:
    """The schedule of ``pushes`` after its checks; a ConfigError names ``<key>.<name>.<field>``:
    a link not among ``links``, a duration that is not positive, two timed pushes on one link whose
    windows overlap (each message on /nd_sim/pushes is one push on its link), a trigger's contact link
    not among ``contact_links`` (the bridge's /nd_sim/contacts links) or its delay shorter than its hold."""
    known = list(links)
    contacts = list(contact_links)
    for push in pushes:
        trigger = push.trigger
        if trigger is not None:
            if trigger.event not in PUSH_STARTS[1:]:
                raise ConfigError(f"{key}.{push.name}.after", f"must be one of {PUSH_STARTS}, got {trigger.event!r}")
            if trigger.contact_link not in contacts:
                raise ConfigError(f"{key}.{push.name}.contact_link",
                                  f"{trigger.contact_link!r} is not a contact link (contacts.links)", known=contacts)
            if not trigger.hold_s >= 0.0:
                raise ConfigError(f"{key}.{push.name}.hold_s", f"must be >= 0, got {trigger.hold_s}")
            if not trigger.delay_s >= trigger.hold_s:
                raise ConfigError(f"{key}.{push.name}.delay_s",
                                  f"must be >= hold_s ({trigger.hold_s} s): the event is known only once it held, "
                                  f"got {trigger.delay_s}")
        if push.link not in known:
            raise ConfigError(f"{key}.{push.name}.link", f"link {push.link!r} is not in the URDF", known=known)
        if not push.duration_s > 0.0:
            raise ConfigError(f"{key}.{push.name}.duration_s", f"must be > 0, got {push.duration_s}")
        if not push.time_s >= 0.0:
            raise ConfigError(f"{key}.{push.name}.time_s", f"must be >= 0, got {push.time_s}")
    timed = [push for push in pushes if push.trigger is None]
    for i, first in enumerate(timed):
        for second in timed[i + 1:]:
            if first.link == second.link and first.time_s < second.end_s and second.time_s < first.end_s:
                raise ConfigError(f"{key}.{second.name}.time_s",
                                  f"push {second.name!r} [{second.time_s}, {second.end_s}) s overlaps push "
                                  f"{first.name!r} [{first.time_s}, {first.end_s}) s on link {first.link!r}")
    return PushSchedule(tuple(pushes))


class _ContactEvent:
    """Watches one contact link for a trigger's event from ``armed_s`` on: the old state held ``hold_s``,
    then the new state's first step, confirmed once it too has held ``hold_s`` (a lifting foot that
    touches again for a few tens of ms is not a touchdown: the air before it did not hold)."""

    def __init__(self, trigger: PushTrigger, armed_s: float) -> None:
        self.trigger = trigger
        self.armed_s = armed_s
        self.contact_after = trigger.event == "touchdown"
        self.old_start_s: float | None = None
        self.old_state_held = False
        self.start_s: float | None = None

    def _held(self, since_s: float, time_s: float) -> bool:
        return time_s - since_s >= self.trigger.hold_s - TIME_TOLERANCE_S

    def update(self, time_s: float, in_contact: bool) -> float | None:
        """The event's time once confirmed, else None (``in_contact``: the link's state at ``time_s``)."""
        if time_s < self.armed_s - TIME_TOLERANCE_S:
            return None
        if in_contact != self.contact_after:  # the old state
            self.start_s = None
            if self.old_start_s is None:
                self.old_start_s = time_s
            self.old_state_held = self.old_state_held or self._held(self.old_start_s, time_s)
            return None
        self.old_start_s = None
        if not self.old_state_held:
            return None
        if self.start_s is None:
            self.start_s = time_s
        return self.start_s if self._held(self.start_s, time_s) else None


class PushTimeline:
    """A run's push windows as it goes: the timed pushes' as configured; a triggered push's from its
    event on (``observe``), deferred past any window it would overlap on its link."""

    def __init__(self, schedule: PushSchedule) -> None:
        self.windows: list[Push] = [push for push in schedule.pushes if push.trigger is None]
        self._waiting = {push.name: (push, _ContactEvent(push.trigger, push.time_s))
                         for push in schedule.pushes if push.trigger is not None}

    @property
    def waiting(self) -> bool:
        """Whether a triggered push still waits for its event (then ``observe`` needs the contacts)."""
        return bool(self._waiting)

    @property
    def not_started(self) -> list[str]:
        """The triggered pushes whose event has not been seen (yet): the run's statistics name them."""
        return list(self._waiting)

    def observe(self, time_s: float, in_contact: Mapping[str, bool]) -> list[Push]:
        """Feed the contact links' states at ``time_s`` (after a physics step); the pushes whose event
        this confirmed, with their windows fixed."""
        started = []
        for name, (push, watch) in list(self._waiting.items()):
            assert push.trigger is not None
            event_s = watch.update(time_s, bool(in_contact.get(push.trigger.contact_link, False)))
            if event_s is None:
                continue
            start_s = event_s + push.trigger.delay_s
            while (blocking := [w for w in self.windows if w.link == push.link and w.time_s < start_s + push.duration_s
                                and start_s < w.end_s]):
                start_s = max(w.end_s for w in blocking)
            window = replace(push, time_s=start_s)
            self.windows.append(window)
            del self._waiting[name]
            started.append(window)
        return started

    def active(self, time_s: float) -> list[Push]:
        """The pushes acting on the step that starts at ``time_s``."""
        return [push for push in self.windows if push.active(time_s)]

    def ending(self, previous_s: float, time_s: float) -> list[Push]:
        """The pushes active at ``previous_s`` and no longer at ``time_s`` (their end fell in between)."""
        return [push for push in self.windows if push.active(previous_s) and not push.active(time_s)]
