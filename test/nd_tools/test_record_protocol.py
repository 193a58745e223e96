"""The recorder's ready and progress protocol (nd_tools.record_protocol), every transition, with injected time."""

from nd_tools.record_protocol import GraphView, ProgressReporter, ReadyGate, missing_for_ready, qualified

ANNOUNCE = "/nd/node_ready"


def view(matched=(), present=(), announced=(), publications=None) -> GraphView:
    return GraphView(frozenset(matched), frozenset(present), frozenset(announced), publications or {})


def test_node_names_are_qualified():
    assert qualified("nd_ik") == qualified("/nd_ik") == "/nd_ik"
    assert qualified("/robot/nd_ik") == "/robot/nd_ik"


def test_expected_topics_must_be_matched():
    assert missing_for_ready(["/a", "/b"], [], view(matched=["/a"]), ANNOUNCE) == ["/b"]
    assert missing_for_ready(["/a"], [], view(matched=["/a"]), ANNOUNCE) == []


def test_an_expected_node_goes_from_absent_to_starting_to_matched():
    nodes = ["nd_ik", "/robot/nd_control"]
    absent = view()
    assert missing_for_ready([], nodes, absent, ANNOUNCE) == ["node nd_ik", "node /robot/nd_control"]
    # in the graph (its constructor is still running: no announcement yet)
    starting = view(present=["/nd_ik", "/robot/nd_control"], announced=["/robot/nd_control"],
                    publications={"/robot/nd_control": ["/joint_commands"]})
    assert missing_for_ready([], nodes, starting, ANNOUNCE) == [
        "node nd_ik (starting: not announced on /nd/node_ready yet)", "/joint_commands"]
    # announced, and every recorded publication matched
    done = view(matched=["/joint_commands", "/nd_ik/joint_reference"], present=["/nd_ik", "/robot/nd_control"],
                announced=["/nd_ik", "/robot/nd_control"],
                publications={"/nd_ik": ["/nd_ik/joint_reference"], "/robot/nd_control": ["/joint_commands"]})
    assert missing_for_ready([], nodes, done, ANNOUNCE) == []


def test_a_late_publisher_of_an_announced_node_holds_ready_back():
    late = view(matched=["/x"], present=["/n"], announced=["/n"], publications={"/n": ["/x", "/y"]})
    assert missing_for_ready([], ["n"], late, ANNOUNCE) == ["/y"]


def test_ready_after_settling_and_only_once():
    gate = ReadyGate(settle_s=0.3)
    assert gate.update(["/a"], 0.0) is False
    assert gate.update([], 1.0) is False  # complete since 1.0
    assert gate.update(["/a"], 1.2) is False  # a publisher went away: start again
    assert gate.update([], 1.3) is False
    assert gate.update([], 1.5) is False
    assert gate.update([], 1.6) is True and gate.ready
    assert gate.update([], 2.0) is False  # ready stays ready, reported once
    assert gate.update(["/a"], 2.1) is False and gate.ready


def test_progress_is_sent_every_n_messages_or_after_the_period():
    progress = ProgressReporter(period_s=0.02, every_n=3, resend_s=0.25)
    assert progress.recorded(1, 0.0) == 1  # the first one: the period since "never" is over
    assert progress.recorded(2, 0.001) is None
    assert progress.recorded(3, 0.002) is None
    assert progress.recorded(4, 0.003) == 4  # the third since the last report
    assert progress.recorded(5, 0.004) is None
    assert progress.recorded(6, 0.030) == 6  # the period passed


def test_pending_progress_goes_out_with_housekeeping():
    progress = ProgressReporter(period_s=0.02, every_n=10, resend_s=0.25)
    progress.recorded(1, 0.0)
    progress.recorded(2, 0.001)
    assert progress.housekeeping(0.01) is None  # pending, but within the period
    assert progress.housekeeping(0.03) == 2
    assert progress.pending == 0


def test_the_latest_report_is_resent_while_nothing_new_comes():
    progress = ProgressReporter(period_s=0.02, every_n=1, resend_s=0.25)
    assert progress.housekeeping(1.0) is None  # nothing recorded yet: nothing to report
    assert progress.recorded(7, 1.0) == 7
    assert progress.housekeeping(1.1) is None
    assert progress.housekeeping(1.26) == 7  # a bridge that missed the report is answered
    assert progress.housekeeping(1.3) is None
    assert progress.housekeeping(1.52) == 7


def test_a_repeated_stamp_is_not_a_new_report_and_flush_sends_only_what_is_new():
    progress = ProgressReporter(period_s=10.0, every_n=1, resend_s=100.0)
    assert progress.recorded(5, 0.0) == 5
    assert progress.recorded(5, 0.1) is None  # the same tick recorded twice (a re-sent command)
    assert progress.flush(0.2) is None
    slow = ProgressReporter(period_s=10.0, every_n=5, resend_s=100.0)
    assert slow.recorded(5, 0.0) == 5
    assert slow.recorded(6, 0.1) is None  # neither n messages nor the period yet
    assert slow.flush(0.2) == 6  # the end of the recording
    assert slow.flush(0.3) is None
