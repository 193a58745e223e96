from nd_common.lockstep import ReplyCache, StampJoin


def test_join_waits_for_all_inputs_of_a_stamp():
    join = StampJoin(["state", "reference"])
    assert join.offer("state", 10, "s10") == "wait"
    assert join.offer("reference", 20, "r20") == "wait"
    assert join.offer("reference", 10, "r10") == "ready"
    assert join.take(10) == {"state": "s10", "reference": "r10"}
    # the same stamp again is a repeat (a resend), older ones are ignored
    assert join.offer("state", 10, "s10") == "repeat"
    assert join.offer("state", 5, "s5") == "wait"
    assert join.offer("state", 20, "s20") == "ready"


def test_take_drops_older_pending_stamps():
    join = StampJoin(["a", "b"])
    join.offer("a", 1, 1)
    join.offer("a", 2, 2)
    join.offer("b", 2, 2)
    join.take(2)
    assert join.offer("b", 1, 1) == "wait"  # stamp 1 is in the past now
    assert join._pending == {}


class _Stamped:
    def __init__(self, name: str) -> None:
        self.header = name


def test_reply_cache_replays_last_answer():
    sent = []
    cache = ReplyCache()
    cache.start(7)
    m1, m2 = _Stamped("m1"), _Stamped("m2")
    cache.send(sent.append, m1)
    cache.send(sent.append, m2)
    assert cache.replay() == 2
    assert sent == [m1, m2, m1, m2]


def test_reply_cache_sends_an_unstamped_diagnostic_once():
    """A diagnostic re-sent after the bridge stepped on would be timed at the next tick's /clock."""
    sent = []
    cache = ReplyCache()
    cache.start(7)
    answer = _Stamped("joint reference")
    cache.send(sent.append, 3.5)  # e.g. a std_msgs/Float64: no header
    cache.send(sent.append, answer)
    assert cache.replay() == 1
    assert sent == [3.5, answer, answer]
