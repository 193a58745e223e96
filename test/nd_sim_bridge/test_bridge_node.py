"""The bridge node as a ROS process: lock-step handshake, command rejection, timeouts, realtime safe state."""

import json

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from nd_common.qos import DATA_QOS
from nd_common.testing import scaled, start_node

pytestmark = pytest.mark.ros
JOINTS = ["joint1", "joint2", "joint3"]


def bridge_params(tmp_path, **extra):
    params = {"robot.urdf": "three_link/three_link.urdf", "robot.initial_joint_names": ["joint1", "joint2"],
              "robot.initial_positions": [0.5, 0.8], "run.duration_s": 0.2,
              "stats_path": str(tmp_path / "bridge.stats.json")}
    params.update(extra)
    return {"nd_sim_bridge": {"ros__parameters": params}}


class Answerer:
    """Answers every /joint_states with a command from ``make(state, tick)``, recording the states."""

    def __init__(self, ros, make):
        self.states = {}
        self.publisher = ros.node.create_publisher(JointState, "/joint_commands", DATA_QOS)
        self.arrays = ros.node.create_publisher(Float64MultiArray, "/effort_controller/commands", DATA_QOS)
        self.make = make
        self.node = ros.node
        self.subscription = ros.node.create_subscription(JointState, "/joint_states", self.on_state, DATA_QOS)

    def close(self):
        for entity in (self.subscription, self.publisher, self.arrays):
            self.node.destroy_subscription(entity) if entity is self.subscription else self.node.destroy_publisher(entity)

    def on_state(self, msg):
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        first = stamp not in self.states
        self.states[stamp] = np.array(msg.position)
        for command in self.make(msg, len(self.states) - 1 if first else None):
            if isinstance(command, Float64MultiArray):
                self.arrays.publish(command)
            else:
                command.header.stamp = msg.header.stamp
                self.publisher.publish(command)


def command(names, efforts):
    msg = JointState()
    msg.name = list(names)
    msg.effort = [float(e) for e in efforts]
    return msg


def run_bridge(ros, tmp_path, make, name, answerers=None, **extra):
    answerer = Answerer(ros, make)
    if answerers is not None:
        answerers.append(answerer)
    process = start_node("nd_sim_bridge.node", bridge_params(tmp_path, **extra), tmp_path, name)
    assert ros.spin_until(lambda: process.poll() is not None, 60.0), "bridge did not finish"
    code = process.wait()
    ros.spin_for(0.2)
    answerer.close()
    return code, answerer.states, json.loads((tmp_path / "bridge.stats.json").read_text())


def test_bad_commands_are_rejected_counted_and_never_applied(ros, tmp_path):
    def good(state, tick):
        return [command(JOINTS, [0.0, 0.0, 0.0])]

    (tmp_path / "a").mkdir()
    code, reference, stats = run_bridge(ros, tmp_path / "a", good, "good")
    assert code == 0 and stats["rejected_commands_total"] == 0

    bad_variants = [
        command(JOINTS, [float("nan"), 300.0, 0.0]),
        command(JOINTS[:2], [300.0, 300.0]),
        command(["joint1", "joint2", "elbow"], [300.0, 300.0, 300.0]),
        command(JOINTS, [300.0, float("inf"), 300.0]),
    ]

    def bad(state, tick):
        if tick is None:
            return []
        # every state is answered by a bad command first; the bridge steps holding the last valid one (zero)
        return [bad_variants[tick % len(bad_variants)]]

    (tmp_path / "b").mkdir()
    code, states, stats = run_bridge(ros, tmp_path / "b", bad, "bad", **{"lockstep.max_rejected_commands": 0})
    assert code == 0
    assert stats["accepted_commands"] == 0
    assert stats["rejected_commands_total"] == stats["ticks"] == 200
    assert set(stats["rejected_commands"]) == {"non_finite", "missing_joint", "unknown_joint"}
    # never applied: the arm moved exactly as with zero efforts (lock-step runs are deterministic)
    common = sorted(set(reference) & set(states))
    assert len(common) == 200
    for stamp in common:
        assert np.array_equal(reference[stamp], states[stamp])


def test_physics_substeps_per_tick_hold_the_command_and_advance_the_clock(ros, tmp_path):
    """control.period_steps = 4: each tick steps the physics 4 times with the command held and stamps
    4 ms later; the states are those of a 1-step-per-tick run fed the same command, bit for bit."""
    def constant(state, tick):
        return [command(JOINTS, [20.0, -10.0, 2.0])]

    (tmp_path / "one").mkdir()
    code, every_step, stats = run_bridge(ros, tmp_path / "one", constant, "one")
    assert code == 0 and stats["ticks"] == 200
    (tmp_path / "four").mkdir()
    code, every_fourth, stats = run_bridge(ros, tmp_path / "four", constant, "four", **{"control.period_steps": 4})
    assert code == 0 and stats["ticks"] == 50
    stamps = sorted(every_fourth)
    assert np.diff(stamps).tolist() == [4_000_000] * (len(stamps) - 1)
    assert set(stamps) <= set(every_step)
    assert not np.array_equal(every_fourth[stamps[0]], every_fourth[stamps[-1]])  # it moved
    for stamp in stamps:
        assert np.array_equal(every_step[stamp], every_fourth[stamp])


def test_array_commands_of_the_wrong_length_are_rejected(ros, tmp_path):
    def answer(state, tick):
        return [Float64MultiArray(data=[1.0, 2.0])]  # every state, re-sent ones too: a rejected array is no answer

    code, _, stats = run_bridge(ros, tmp_path, answer, "array", **{"lockstep.max_rejected_commands": 50,
                                                                    "lockstep.resend_period_s": 0.01})
    assert code != 0  # the run stops after 50 rejected commands
    assert stats["rejected_commands"] == {"wrong_length": 50} and stats["accepted_commands"] == 0


def test_missing_controller_is_a_clear_timeout_not_a_deadlock(tmp_path):
    process = start_node("nd_sim_bridge.node", bridge_params(tmp_path, **{"lockstep.startup_timeout_s": 1.5}),
                         tmp_path, "lonely")
    code = process.wait(timeout=scaled(30))
    log = (tmp_path / "lonely.log").read_text()
    assert code == 3
    assert "lock-step timeout" in log and "/joint_commands" in log and "t=0.000 s" in log


def test_realtime_goes_to_the_safe_state_after_the_command_timeout(ros, tmp_path):
    state = {"sent": 0}
    answerers = []

    def answer(msg, tick):
        # the controller answers once its own command writer has matched the bridge's reader (the graph
        # can list the bridge's subscription before that match), and stops after 100 commands
        if tick is None or state["sent"] >= 100 or not answerers[0].publisher.get_subscription_count():
            return []
        state["sent"] += 1
        return [command(JOINTS, [0.0, 0.0, 0.0])]

    code, _, stats = run_bridge(ros, tmp_path, answer, "realtime", answerers, mode="realtime",
                                     **{"run.duration_s": 4.0, "realtime.command_timeout_s": 0.05,
                                        "realtime.safe_damping_n_m_s": 50.0})
    assert code == 0
    # a realtime bridge waits for no one: on a loaded machine discovery takes a good part of a second,
    # hence the 4 s run; the controller must have matched and sent all its commands well before the end
    assert state["sent"] == 100, (state, stats)
    # no handshake in realtime: commands sent before the subscription matched are lost, so only
    # "most of them arrived" holds; after the controller went silent the bridge held the safe state
    assert 50 <= stats["accepted_commands"] <= 100, (state, stats)
    # each command holds for at most the 50 ms timeout: at most ~100 + 50 ticks (plus scheduling lag) are not safe
    assert stats["safe_state_ticks"] >= stats["ticks"] - 400, stats


def test_a_push_moves_the_arm_and_is_published_with_its_link_and_stamp(ros, tmp_path):
    """Lock-step is deterministic: with zero efforts the arm's states equal a run without the push up
    to the push's start and differ after it; /nd_sim/pushes carries the push on every tick it acts
    (frame_id = the link, stamp = sim time) and a zero wrench at its end; the arm has no feet: no
    /nd_sim/zmp."""
    from geometry_msgs.msg import WrenchStamped

    def zero(state, tick):
        return [command(JOINTS, [0.0, 0.0, 0.0])]

    (tmp_path / "a").mkdir()
    code, free, _ = run_bridge(ros, tmp_path / "a", zero, "free")
    assert code == 0
    wrenches = []
    subscription = ros.node.create_subscription(WrenchStamped, "/nd_sim/pushes", wrenches.append, DATA_QOS)
    zmp_publishers = []

    def zero_and_look(state, tick):
        if tick == 5:
            zmp_publishers.append(len(ros.node.get_publishers_info_by_topic("/nd_sim/zmp")))
        return zero(state, tick)

    (tmp_path / "b").mkdir()
    push = {"perturbation.push.tap.link": "link3", "perturbation.push.tap.time_s": 0.05,
            "perturbation.push.tap.duration_s": 0.02, "perturbation.push.tap.force_n": [0.0, 0.0, 50.0]}
    code, pushed, _ = run_bridge(ros, tmp_path / "b", zero_and_look, "pushed", **push)
    ros.node.destroy_subscription(subscription)
    assert code == 0 and zmp_publishers == [0]
    stamps = sorted(set(free) & set(pushed))
    assert len(stamps) == 200
    before = [s for s in stamps if s <= 50_000_000]  # the state at 0.05 s is the last one before the push acts
    assert all(np.array_equal(free[s], pushed[s]) for s in before)
    assert not np.allclose(free[stamps[-1]], pushed[stamps[-1]], atol=1e-3)
    by_stamp = {w.header.stamp.sec * 10**9 + w.header.stamp.nanosec: w for w in wrenches}
    assert sorted(by_stamp) == [50_000_000 + k * 1_000_000 for k in range(21)]  # 20 ticks acting, then the end
    assert {w.header.frame_id for w in wrenches} == {"link3"}
    forces = [(by_stamp[s].wrench.force.x, by_stamp[s].wrench.force.y, by_stamp[s].wrench.force.z)
              for s in sorted(by_stamp)]
    assert forces[:20] == [(0.0, 0.0, 50.0)] * 20 and forces[20] == (0.0, 0.0, 0.0)
