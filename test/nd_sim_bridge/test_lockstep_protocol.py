"""The bridge's lock-step protocol (nd_sim_bridge.lockstep_protocol), every transition, with injected time."""

import pytest

from nd_sim_bridge.lockstep_protocol import LockstepProtocol, LockstepTiming, PollAction, WaitingFor

TICK_NS = 1_000_000


def protocol(**timing) -> LockstepProtocol:
    defaults = {"tick_ns": TICK_NS, "resend_period_s": 0.2, "timeout_s": 10.0, "startup_timeout_s": 120.0}
    return LockstepProtocol(LockstepTiming(**{**defaults, **timing}), now_s=0.0)


def run_ticks(p: LockstepProtocol, ticks: int, now_s: float = 0.0) -> float:
    """Publish, answer and step ``ticks`` times (1 ms of wall time per hop)."""
    for _ in range(ticks):
        p.published(now_s)
        now_s += 0.001
        assert p.answered("cmd", now_s) == "cmd"
        p.stepped()
    return now_s


def test_a_tick_publishes_answers_and_steps_in_order():
    p = protocol()
    assert p.may_publish and p.tick == 0 and not p.awaiting_answer
    p.published(0.0)
    assert p.awaiting_answer
    assert p.answered("cmd", 0.004) == "cmd"
    assert not p.awaiting_answer and p.wait_s == pytest.approx(0.004)
    p.stepped()
    assert p.tick == 1 and p.stamp_ns == TICK_NS


def test_an_answer_without_a_state_out_is_ignored():
    p = protocol()
    assert p.answered("cmd", 0.0) is None  # nothing published yet
    p.published(0.0)
    assert p.answered("first", 0.001) == "first"
    assert p.answered("second", 0.002) is None  # the same state answered twice
    assert p.tick == 0


def test_the_first_state_waits_for_the_recorder():
    p = protocol(wait_for_recorder=True)
    assert not p.may_publish
    assert p.poll(50.0).waiting_for is WaitingFor.RECORDER_READY
    assert p.start_signal() is True  # publish the first state now
    assert p.may_publish
    assert p.start_signal() is False  # a second ready signal changes nothing


def test_without_a_recorder_the_first_state_can_wait_for_the_graph():
    p = protocol(wait_for_graph=True, startup_timeout_s=5.0)
    assert not p.may_publish
    assert p.poll(1.0).waiting_for is WaitingFor.GRAPH_READY
    assert p.poll(5.1).waiting_for is WaitingFor.GRAPH_READY  # the timeout names the graph, not a recorder
    assert p.start_signal() is True
    assert p.may_publish


def test_no_recorder_signal_is_a_startup_timeout_naming_it():
    p = protocol(wait_for_recorder=True, startup_timeout_s=5.0)
    assert p.poll(4.9).action is PollAction.NOTHING
    poll = p.poll(5.1)
    assert poll.action is PollAction.TIMEOUT and poll.waiting_for is WaitingFor.RECORDER_READY
    assert poll.timeout_s == 5.0 and poll.waited_s == pytest.approx(5.1)


def test_an_unanswered_state_is_resent_every_period_and_the_timeout_keeps_counting():
    p = protocol(resend_period_s=0.2, timeout_s=1.0)
    now = run_ticks(p, 1)  # past tick 0: the normal timeout applies
    p.published(now)
    assert p.poll(now + 0.1).action is PollAction.NOTHING
    resends = []
    for k in range(1, 32):  # a poll every 30 ms
        t = now + k * 0.03
        if p.poll(t).action is PollAction.RESEND:
            p.published(t, resend=True)
            resends.append(round(t - now, 2))
    assert resends == [0.21, 0.42, 0.63, 0.84]  # one per resend period, not one per poll
    assert p.resends == 4
    poll = p.poll(now + 1.05)
    assert poll.action is PollAction.TIMEOUT and poll.waiting_for is WaitingFor.ANSWER  # counted from the first send


def test_tick_zero_has_the_startup_timeout_later_ticks_the_normal_one():
    p = protocol(timeout_s=1.0, startup_timeout_s=30.0)
    p.published(0.0)
    assert p.poll(20.0).action is PollAction.RESEND
    assert p.poll(31.0).action is PollAction.TIMEOUT
    q = protocol(timeout_s=1.0, startup_timeout_s=30.0)
    now = run_ticks(q, 3)
    q.published(now)
    assert q.poll(now + 1.1).action is PollAction.TIMEOUT


def test_an_answer_resets_the_wait():
    p = protocol(timeout_s=1.0)
    now = run_ticks(p, 2)
    p.published(now)
    p.answered("cmd", now + 0.9)
    p.stepped()
    p.published(now + 0.9)
    assert p.poll(now + 1.5).action is not PollAction.TIMEOUT


def test_the_recorder_window_defers_the_step_until_progress_arrives():
    p = protocol(recorder_window_steps=2)
    p.recorder_progressed(0)
    now = run_ticks(p, 2)  # ticks 0 and 1: the recorder at 0 is within two ticks
    p.published(now)
    assert p.answered("held", now + 0.001) == "held"  # tick 2: 0 >= 2 - 2
    p.stepped()
    p.published(now + 0.002)
    assert p.answered("held", now + 0.003) is None  # tick 3: the recorder is 3 ticks behind
    assert p.deferred == "held" and p.poll(now + 0.004).waiting_for is WaitingFor.RECORDER_PROGRESS
    assert p.recorder_progressed(0) is None  # still behind
    assert p.recorder_progressed(TICK_NS) == "held"  # caught up: step now
    assert p.deferred is None and p.recorder_progressed(2 * TICK_NS) is None


def test_recorder_progress_never_goes_back():
    p = protocol(recorder_window_steps=1)
    p.recorder_progressed(5 * TICK_NS)
    p.recorder_progressed(2 * TICK_NS)  # a late, re-sent report
    assert p.recorder_stamp_ns == 5 * TICK_NS


def test_a_deferred_step_times_out_naming_the_recorder_progress():
    p = protocol(recorder_window_steps=1, timeout_s=1.0)
    now = run_ticks(p, 1)
    p.published(now)
    assert p.answered("cmd", now) is None
    poll = p.poll(now + 1.5)
    assert poll.action is PollAction.TIMEOUT and poll.waiting_for is WaitingFor.RECORDER_PROGRESS


def test_nothing_moves_after_a_halt():
    p = protocol(recorder_window_steps=1)
    now = run_ticks(p, 1)
    p.published(now)
    assert p.answered("cmd", now) is None  # deferred
    p.halt()
    assert not p.may_publish
    assert p.recorder_progressed(10 * TICK_NS) is None
    assert p.answered("cmd", now) is None
    assert p.poll(now + 500.0).action is PollAction.NOTHING
    q = protocol(wait_for_recorder=True)
    q.halt()
    assert q.start_signal() is False
