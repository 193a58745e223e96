"""The bridge's lock-step protocol as a ROS-free state machine; time is passed in (seconds, monotonic).

One tick (docs/ARCHITECTURE.md, "Lock-step protocol"): the bridge publishes the state stamped k and
waits for the graph's answer stamped k; the answer's command is applied for one control period and
the state k+1 is published. Around that loop:

- **start signal**: with ``wait_for_recorder`` no state is published before the recorder said it
  is ready (every node of the graph is, and each of their topics is matched); without a recorder,
  ``wait_for_graph`` waits instead for every node of the graph to say it is ready;
- **resend**: a state unanswered for ``resend_period_s`` is published again, and again every
  ``resend_period_s`` (a message can be lost while subscriptions are still matching), without
  restarting the timeout;
- **timeout**: nothing for ``startup_timeout_s`` (tick 0: nodes are starting) or ``timeout_s`` ends the
  run, naming what it waited for;
- **recorder window**: an answered tick is not stepped while the recorder's progress is more than
  ``recorder_window_steps`` ticks behind; the step is deferred until the progress arrives;
- **halt**: after a refusal (a foreign publisher) or the end of the run nothing moves any more.

The node wires this to topics: it publishes when told to, calls :meth:`LockstepProtocol.published`
after publishing, steps the physics with the command :meth:`answered` or
:meth:`recorder_progressed` returns, and calls :meth:`stepped` after each step.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Generic, TypeVar

Command = TypeVar("Command")


@dataclass(frozen=True)
class LockstepTiming:
    """The protocol's parameters (``lockstep.*`` of the bridge)."""

    tick_ns: int
    resend_period_s: float
    timeout_s: float
    startup_timeout_s: float
    wait_for_recorder: bool = False
    wait_for_graph: bool = False  # without a recorder: the graph's nodes give the start signal
    recorder_window_steps: int = 0  # 0 = no backpressure from the recorder


class WaitingFor(enum.Enum):
    RECORDER_READY = "the recorder's ready signal"
    GRAPH_READY = "every graph node's ready signal"
    RECORDER_PROGRESS = "the recorder's progress"
    ANSWER = "an answer"


class PollAction(enum.Enum):
    NOTHING = "nothing"
    RESEND = "resend"
    TIMEOUT = "timeout"


@dataclass(frozen=True)
class Poll:
    """What the periodic check decided: ``RESEND`` the current state, or ``TIMEOUT`` the run."""

    action: PollAction
    waiting_for: WaitingFor | None = None
    waited_s: float = 0.0
    timeout_s: float = 0.0


class LockstepProtocol(Generic[Command]):
    """One bridge's lock-step state: the tick, what it waits for, since when."""

    def __init__(self, timing: LockstepTiming, now_s: float) -> None:
        self.timing = timing
        self.tick = 0
        self.start_signalled = not (timing.wait_for_recorder or timing.wait_for_graph)
        self.recorder_stamp_ns = -1
        self.awaiting_answer = False  # the current state is out and not answered yet
        self.deferred: Command | None = None  # answered, held back by the recorder window
        self.halted = False
        self.waiting_since_s = now_s
        self.last_sent_s = now_s
        self.wait_s = 0.0  # total time between publishing a state and its answer
        self.resends = 0

    @property
    def stamp_ns(self) -> int:
        return self.tick * self.timing.tick_ns

    @property
    def may_publish(self) -> bool:
        return self.start_signalled and not self.halted

    def halt(self) -> None:
        self.halted = True

    # -- events --------------------------------------------------------------------------------
    def start_signal(self) -> bool:
        """The recorder's ready signal, or (``wait_for_graph``) every graph node's; True: publish the
        first state now."""
        if self.start_signalled:
            return False
        self.start_signalled = True
        return not self.halted and self.tick == 0 and not self.awaiting_answer

    def published(self, now_s: float, resend: bool = False) -> None:
        """The node published the state of the current tick (``resend``: again, the timeout keeps counting)."""
        self.awaiting_answer = True
        self.last_sent_s = now_s
        if resend:
            self.resends += 1
        else:
            self.waiting_since_s = now_s

    def answered(self, command: Command, now_s: float) -> Command | None:
        """The graph answered the current state; returns the command to step with now, or None (nothing
        to answer, or the step is deferred until the recorder catches up)."""
        if self.halted or not self.awaiting_answer:
            return None
        self.wait_s += now_s - self.waiting_since_s
        self.awaiting_answer = False
        if self.recorder_behind():
            self.deferred = command
            return None
        return command

    def recorder_progressed(self, stamp_ns: int) -> Command | None:
        """The recorder's progress report; returns a deferred command that may be stepped now."""
        self.recorder_stamp_ns = max(self.recorder_stamp_ns, stamp_ns)
        if self.deferred is None or self.halted or self.recorder_behind():
            return None
        command, self.deferred = self.deferred, None
        return command

    def stepped(self) -> None:
        """The physics advanced one control period: the next tick."""
        self.tick += 1

    def poll(self, now_s: float) -> Poll:
        """The periodic check: resend an unanswered state, or time out."""
        if self.halted:
            return Poll(PollAction.NOTHING)
        waited_s = now_s - self.waiting_since_s
        timeout_s = self.timing.startup_timeout_s if self.tick == 0 else self.timing.timeout_s
        if waited_s > timeout_s:
            return Poll(PollAction.TIMEOUT, self.waiting_for(), waited_s, timeout_s)
        if self.awaiting_answer and now_s - self.last_sent_s > self.timing.resend_period_s:
            return Poll(PollAction.RESEND, WaitingFor.ANSWER, waited_s, timeout_s)
        return Poll(PollAction.NOTHING, self.waiting_for(), waited_s, timeout_s)

    # -- state -----------------------------------------------------------------------------------
    def recorder_behind(self) -> bool:
        window = self.timing.recorder_window_steps
        return window > 0 and self.recorder_stamp_ns < self.stamp_ns - window * self.timing.tick_ns

    def waiting_for(self) -> WaitingFor:
        if not self.start_signalled:
            return WaitingFor.RECORDER_READY if self.timing.wait_for_recorder else WaitingFor.GRAPH_READY
        if self.deferred is not None:
            return WaitingFor.RECORDER_PROGRESS
        return WaitingFor.ANSWER
