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


def test_reply_cache_replays_last_answer():
    sent = []
    cache = ReplyCache()
    cache.start(7)
    cache.send(sent.append, "m1")
    cache.send(sent.append, "m2")
    assert cache.replay() == 2
    assert sent == ["m1", "m2", "m1", "m2"]
