"""The gait of thesis 8.5.2 (nd_trajectory.gait / walk): curves, footsteps, the moving frame, and the
support-foot state machine (ROS-free)."""

import math

import numpy as np
import pytest

from nd_trajectory.curves import curve_from_dict, curve_to_dict
from nd_trajectory.dnn import DnnOutput
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.gait import Gait, GaitConfig, GaitCurve, SupportStateMachine
from nd_trajectory.spec import DnnSpec
from nd_trajectory.walk import Walk

CONFIG = GaitConfig(step_period_s=6.0, steps=4)


def test_footsteps_alternate_one_step_apart():
    gait = Gait(CONFIG)
    steps = gait.footsteps()
    assert [s.side for s in steps[:4]] == ["right", "left", "right", "left"]
    assert np.allclose([s.sole_centre[0] for s in steps], (np.arange(len(steps)) - 0.5) * 0.35)
    assert all(abs(abs(s.sole_centre[1]) - 0.135) < 1e-12 for s in steps)
    assert len(steps) == CONFIG.steps + 2


@pytest.mark.parametrize("name", ["left_foot", "right_foot", "com"])
def test_moving_frame_curves_are_periodic_and_smooth(name):
    gait = Gait(CONFIG)
    theta = np.linspace(0.0, 2 * math.pi, 4001)
    value, d1, _d2 = gait.moving(name, theta)
    assert np.allclose(value[0], value[-1], atol=1e-12) and np.allclose(d1[0], d1[-1], atol=1e-9)
    h = 1e-6
    inner = theta[1:-1]
    ahead, behind = gait.moving(name, inner + h)[0], gait.moving(name, inner - h)[0]
    assert np.max(np.abs((ahead - behind) / (2 * h) - d1[1:-1])) < 1e-6
    step = np.max(np.abs(np.diff(value, axis=0)))
    assert step < 5e-3  # continuous: no jumps between neighbouring samples


def test_statically_stable_design():
    """In single support the COM is over the support sole centre and the swing foot is lifted first, then
    moved, then lowered; the COM moves only in double support."""
    gait = Gait(CONFIG)
    for step in range(3):
        sole = gait.support_footstep(step).sole_centre
        ss = np.linspace(step * math.pi + gait.half_ds, step * math.pi + gait.touchdown_phase, 200)
        com = gait.world("com", ss)[0]
        assert np.allclose(com[:, :2], sole[:2], atol=1e-12)
        swing = "right_foot" if gait.support_side(step) == "left" else "left_foot"
        foot, rate, _ = gait.world(swing, ss)
        moving_x = np.abs(rate[:, 0]) > 1e-9
        lifted = foot[:, 2] > CONFIG.ankle_height_m + CONFIG.swing_height_m - 1e-9
        assert np.all(lifted[moving_x])  # x moves only at full height
    start = gait.world("com", 0.0)[0]
    assert np.allclose(start[:2], [0.0, 0.0])
    after = gait.world("com", gait.half_ds)[0]
    assert np.allclose(after[:2], [0.175, 0.135])  # the first shift: half a step forward, half the separation


def test_world_from_moving_restores_the_walk():
    gait = Gait(CONFIG)
    for theta in (0.3, 2.0, 5.5, 9.0):
        moving, rate, _ = gait.moving("left_foot", theta)
        world, world_rate = gait.world_from_moving(moving, rate * CONFIG.omega_rad_s, theta)
        expected, expected_rate, _ = gait.world("left_foot", theta)
        assert np.allclose(world, expected) and np.allclose(world_rate, expected_rate * CONFIG.omega_rad_s)


def test_gait_curve_round_trips_and_ignores_the_step_count():
    curve = GaitCurve(CONFIG, "com")
    back = curve_from_dict(curve_to_dict(curve))
    assert np.allclose(back.value(1.0), curve.value(1.0))
    other = GaitCurve(GaitConfig(step_period_s=6.0, steps=9), "com")
    assert curve_to_dict(other) == curve_to_dict(curve)


def test_spec_derives_the_oscillator_frequency_from_the_pace():
    params = {"tasks": ["com"], "task.com.curve": "gait", "task.com.gait_curve": "com", "gait.step_period_s": 8.0,
              "feedback.enabled": False}
    spec = DnnSpec.from_mapping(params)
    assert spec.oscillator.omega_rad_s == pytest.approx(math.pi / 8.0)
    assert spec.gait is not None and spec.gait.step_period_s == 8.0


# -- the switching logic ---------------------------------------------------------------------------------
def test_switch_waits_for_the_touchdown_contact():
    gait = Gait(CONFIG)
    machine = SupportStateMachine(gait, touchdown_timeout_s=1.0)
    td = machine.touchdown_theta(0)
    assert machine.decide(0.0, td - 0.01, {"left": True, "right": False}) == (True, False)
    # planned touchdown reached, the right foot still in the air: the gait clock waits
    assert machine.decide(1.0, td, {"left": True, "right": False}) == (False, False)
    assert machine.decide(1.5, td, {"left": True, "right": False}) == (False, False)
    assert machine.decide(1.6, td, {"left": True, "right": True}) == (True, True)
    assert machine.support == "right" and machine.state.step == 1
    assert machine.state.switches[0]["waited_s"] == pytest.approx(0.6)
    assert machine.state.forced_switches == 0


def test_early_contact_does_not_switch_and_timeout_forces():
    gait = Gait(CONFIG)
    machine = SupportStateMachine(gait, touchdown_timeout_s=0.5)
    td = machine.touchdown_theta(0)
    assert machine.decide(0.0, td - 0.1, {"left": True, "right": True}) == (True, False)  # early: the plan decides
    assert machine.decide(1.0, td, {"left": True, "right": False}) == (False, False)
    assert machine.decide(1.6, td, {"left": True, "right": False}) == (True, True)
    assert machine.state.forced_switches == 1


def test_with_the_swing_foot_waiting_the_gait_clock_goes_on_and_the_switch_waits():
    gait = Gait(CONFIG)
    machine = SupportStateMachine(gait, touchdown_timeout_s=0.5, wait="swing_foot")
    td = machine.touchdown_theta(0)
    assert machine.decide(1.0, td, {"left": True, "right": False}) == (True, False)
    assert machine.decide(1.2, td + 0.01, {"left": True, "right": False}) == (True, False)
    assert machine.support == "left" and machine.state.waiting_since_s == 1.0
    assert machine.decide(1.3, td + 0.02, {"left": True, "right": True}) == (True, True)
    assert machine.support == "right" and machine.state.switches[0]["waited_s"] == pytest.approx(0.3)
    assert machine.state.forced_switches == 0
    with pytest.raises(TrajectoryError, match="touchdown wait"):
        SupportStateMachine(gait, wait="com")


def test_walk_ends_after_the_last_step():
    gait = Gait(GaitConfig(step_period_s=6.0, steps=2))
    machine = SupportStateMachine(gait)
    sides = []
    for k in range(2):
        _, switched = machine.decide(float(k), machine.touchdown_theta(k), {"left": True, "right": True})
        assert switched
        sides.append(machine.support)
    assert sides == ["right", "left"]
    assert machine.decide(9.0, machine.end_theta, {"left": True, "right": True}) == (False, False)


def _output(theta: float, gait: Gait) -> DnnOutput:
    tasks = {name: tuple(np.asarray(v, dtype=float) * (gait.config.omega_rad_s ** i)
                         for i, v in enumerate(gait.moving(name, theta))) for name in ("left_foot", "right_foot", "com")}
    return DnnOutput(0.0, tasks, np.zeros(3), 0.0, 0.0, theta % (2 * math.pi))


def test_walk_expresses_the_tasks_in_the_support_frame_and_jumps_at_the_switch():
    """Replay of a switch: before it the swing foot (right) lands one step ahead of the left; after it the
    frame is the right foot and the swing foot (left) is one step behind."""
    config = GaitConfig(step_period_s=6.0, steps=4)
    gait = Gait(config)
    walk = Walk(config, {"left": "l_foot", "right": "r_foot"}, arm_swing=True)
    walk.start(_output(0.0, gait))
    td = walk.machine.touchdown_theta(0)
    walk.theta = td
    before = walk.samples(_output(td, gait))
    assert walk.support_frame == "l_foot"
    assert np.allclose(before["swing_foot"].position, [0.35, -0.27, 0.0], atol=1e-9)
    advance, switched = walk.decide(1.0, {"left": True, "right": True})
    assert advance and switched and walk.support_frame == "r_foot"
    after = walk.samples(_output(td, gait))
    assert np.allclose(after["swing_foot"].position, [-0.35, 0.27, 0.0], atol=1e-9)
    assert np.allclose(after["com"].position[:2], before["com"].position[:2] - [0.35, -0.27], atol=1e-9)
    assert set(after) == {"com", "torso", "swing_foot", "left_hand", "right_hand"}
    # the hand opposite the swing foot (the left one, the right foot having swung) is ahead
    assert after["left_hand"].position[0] > after["right_hand"].position[0]


def test_walk_diagnostics_are_a_record_labelled_as_published():
    config = GaitConfig(step_period_s=6.0, steps=4)
    gait = Gait(config)
    walk = Walk(config, {"left": "l_foot", "right": "r_foot"}, arm_swing=True)
    walk.start(_output(0.0, gait))
    diagnostics = walk.diagnostics(_output(0.0, gait))
    assert (diagnostics.step, diagnostics.support, diagnostics.waiting) == (0, "left", False)
    labelled = dict(diagnostics.labelled())
    assert list(labelled)[:4] == ["walk.theta", "walk.step", "walk.support", "walk.waiting"]
    assert labelled["walk.support"] == 0.0 and labelled["walk.theta"] == walk.theta
    desired = walk.desired()
    assert [labelled[f"desired.com.{c}"] for c in "xyz"] == [float(v) for v in desired["com"]]
    assert labelled["desired.left_hand.x"] == float(desired["left_hand"][0]) and "desired.left_hand.y" not in labelled


def test_a_late_touchdown_reaches_down():
    config = GaitConfig(step_period_s=6.0, steps=4)
    gait = Gait(config)
    walk = Walk(config, {"left": "l_foot", "right": "r_foot"}, reach_down_m_s=0.02, reach_down_max_m=0.01)
    walk.start(_output(0.0, gait))
    walk.theta = walk.machine.touchdown_theta(0)
    assert walk.decide(1.0, {"left": True, "right": False}) == (False, False)
    assert walk.decide(1.25, {"left": True, "right": False}) == (False, False)
    assert walk.samples(_output(walk.theta, gait))["swing_foot"].position[2] == pytest.approx(-0.005)
    walk.decide(1.9, {"left": True, "right": False})
    assert walk.samples(_output(walk.theta, gait))["swing_foot"].position[2] == pytest.approx(-0.01)


def test_with_the_swing_foot_waiting_the_com_goes_on_and_the_swing_target_holds():
    """touchdown_wait swing_foot: while the switch waits, the COM follows the running gait clock (its rate
    not zero), the swing foot's target stays where the wait began (at rest), reaching down from there; after
    the switch the new swing foot follows its curve again."""
    config = GaitConfig(step_period_s=6.0, steps=4)
    gait = Gait(config)
    walk = Walk(config, {"left": "l_foot", "right": "r_foot"}, touchdown_wait="swing_foot", reach_down_m_s=0.02)
    walk.start(_output(walk.machine.touchdown_theta(0), gait))
    assert walk.decide(1.0, {"left": True, "right": False}) == (True, False)
    first = walk.samples(walk.advanced(_output(walk.theta, gait)))
    later_theta = walk.theta + 0.05
    assert walk.decide(1.5, {"left": True, "right": False}) == (True, False)
    later = walk.samples(walk.advanced(_output(later_theta, gait)))
    assert walk.theta == pytest.approx(later_theta)
    assert np.linalg.norm(later["com"].linear_velocity) > 0.0
    assert not np.allclose(later["com"].position, first["com"].position)
    assert np.allclose(later["swing_foot"].position[:2], first["swing_foot"].position[:2], atol=1e-12)
    assert later["swing_foot"].position[2] == pytest.approx(first["swing_foot"].position[2] - 0.01)
    assert np.allclose(later["swing_foot"].linear_velocity, [0.0, 0.0, -0.02])
    assert walk.decide(1.6, {"left": True, "right": True}) == (True, True)
    after = walk.samples(walk.advanced(_output(later_theta + 0.01, gait)))
    expected = np.asarray(gait.world("left_foot", later_theta + 0.01)[0]) - walk.support_origin()
    assert np.allclose(after["swing_foot"].position, expected, atol=1e-9)


# -- the dynamic gait: the COM of ZMP preview control ---------------------------------------------------
DYNAMIC = GaitConfig(step_length_m=0.2, swing_height_m=0.05, step_period_s=1.5, double_support_fraction=1 / 3,
                     steps=6, com_height_m=0.86, com_model="zmp_preview")


def test_the_dynamic_gaits_zmp_stays_on_its_plan_over_the_support_sole():
    gait = Gait(DYNAMIC)
    plan = gait.preview_plan(DYNAMIC.steps)
    assert np.max(np.abs(plan.zmp - plan.zmp_reference)) < 3e-3  # the pendulum's ZMP on the planned one
    # in single support the planned ZMP is the support sole's centre
    for step in range(DYNAMIC.steps):
        theta = step * math.pi + 0.5 * math.pi
        sole = gait.support_footstep(step).sole_centre
        assert np.allclose(gait.zmp_reference(np.array([theta]), DYNAMIC.steps)[0], sole[:2], atol=1e-12)
    # the COM sways less than the feet: it passes inside the support foot, not over it
    com_y = gait.world("com", np.linspace(0, DYNAMIC.steps * math.pi, 2000))[0][:, 1]
    assert 0.03 < np.max(np.abs(com_y)) < 0.5 * DYNAMIC.foot_separation_m


@pytest.mark.parametrize("name", ["com", "left_foot", "right_foot"])
def test_the_dynamic_walk_is_its_periodic_part_plus_the_transient(name):
    gait = Gait(DYNAMIC)
    omega = DYNAMIC.omega_rad_s
    for theta in np.linspace(0.0, gait.end_theta, 97):
        world = gait.world(name, theta)
        periodic = gait.moving(name, theta)
        offset, rate, acceleration = gait.transient(name, float(theta))
        assert np.allclose(world[0], periodic[0] + [gait.drift(theta), 0, 0] + offset, atol=1e-12)
        assert np.allclose(world[1] * omega, periodic[1] * omega + [DYNAMIC.speed_m_s, 0, 0] + rate, atol=1e-9)
        assert np.allclose(world[2] * omega**2, periodic[2] * omega**2 + acceleration, atol=1e-7)


def test_the_dynamic_transient_is_the_start_and_the_stop_only():
    gait = Gait(DYNAMIC)
    start = np.linalg.norm(gait.transient("com", 0.0)[0])
    middle = max(np.linalg.norm(gait.transient("com", t)[0]) for t in np.linspace(2 * math.pi, 4 * math.pi, 50))
    assert start > 0.01 and middle < 1e-4
    end = gait.transient("com", gait.end_theta)
    assert np.linalg.norm(end[0]) > 0.01  # the COM came to rest while the periodic gait would walk on
    rest_rate = gait.world("com", gait.end_theta)[1]
    assert np.linalg.norm(rest_rate) * DYNAMIC.omega_rad_s < 0.02
    # the periodic cycle is the long walk's steady state: the next cycle repeats it
    a = gait._preview_com_world(np.linspace(6 * math.pi, 8 * math.pi, 200), 12)[0]
    b = gait._preview_com_world(np.linspace(8 * math.pi, 10 * math.pi, 200), 12)[0]
    assert np.allclose(a[:, 1], b[:, 1], atol=1e-6) and np.allclose(a[:, 0] + 0.4, b[:, 0], atol=1e-6)


def test_the_dynamic_walk_leads_in_before_its_clock_runs():
    gait = Gait(DYNAMIC)
    walk = Walk(DYNAMIC, {"left": "l_foot", "right": "r_foot"})
    walk.start(_output(0.0, gait))
    at_rest = walk.samples(_output(0.0, gait))["com"]
    assert np.allclose(at_rest.position[:2] + walk.support_origin()[:2],
                       0.5 * (gait.footstep(0).sole_centre + gait.footstep(1).sole_centre)[:2], atol=1e-9)
    assert np.allclose(at_rest.linear_velocity, 0.0, atol=1e-9)
    # the lead-in: lead_s of the COM moving while the gait clock waits
    for t in np.arange(10.0, 10.0 + DYNAMIC.lead_s - 1e-9, 0.1):
        assert walk.decide(float(t), {"left": True, "right": True}) == (False, False)
    moving = walk.samples(_output(0.0, gait))["com"]
    assert np.linalg.norm(moving.linear_velocity) > 0.05
    assert walk.decide(10.0 + DYNAMIC.lead_s + 0.001, {"left": True, "right": True})[0]  # now the clock runs


def test_the_quasi_static_gaits_identity_has_no_dynamic_keys():
    """The DNN cache key of the thesis's gaits is what it was before the dynamic gait existed."""
    keys = set(GaitConfig().shape_dict())
    assert not keys & {"com_model", "preview_s", "preview_dt_s", "preview_jerk_weight", "lead_s", "settle_s"}
    assert {"com_model", "preview_s"} <= set(DYNAMIC.shape_dict())
    assert curve_from_dict(curve_to_dict(GaitCurve(DYNAMIC, "com"))).config.shape_dict() == DYNAMIC.shape_dict()


def test_the_arc_swing_moves_over_the_whole_single_support_and_is_smooth():
    config = GaitConfig(step_length_m=0.2, swing_height_m=0.05, step_period_s=1.5, double_support_fraction=1 / 3,
                        steps=4, swing_profile="arc")
    gait = Gait(config)
    theta = np.linspace(0.0, 2 * math.pi, 6001)
    _value, d1, d2 = gait.moving("right_foot", theta)
    h = 1e-6
    inner = theta[1:-1]
    for derivative, order in ((d1, 0), (d2, 1)):
        ahead, behind = gait.moving("right_foot", inner + h)[order], gait.moving("right_foot", inner - h)[order]
        assert np.max(np.abs((ahead - behind) / (2 * h) - derivative[1:-1])) < 1e-4
    world = gait.world("right_foot", theta)[0]
    mid = gait.half_ds + 0.5 * (gait.touchdown_phase - gait.half_ds)  # mid swing of step 0 (the right foot)
    assert abs(gait.world("right_foot", mid)[0][2] - config.ankle_height_m - 0.05) < 1e-12
    assert abs(gait.world("right_foot", mid)[0][0] - world[0, 0] - 0.2) < 1e-12  # half way: one step of two
    assert GaitConfig().shape_dict() == {k: v for k, v in GaitConfig().shape_dict().items() if k != "swing_profile"}
    assert config.shape_dict()["swing_profile"] == "arc"


def test_the_dynamic_walks_desired_com_is_the_one_it_publishes_in_the_lead_in():
    gait = Gait(DYNAMIC)
    walk = Walk(DYNAMIC, {"left": "l_foot", "right": "r_foot"})
    walk.start(_output(0.0, gait))
    for t in (0.0, 0.5, 1.2):
        walk.decide(10.0 + t, {"left": True, "right": True})
        published = walk.samples(_output(0.0, gait))["com"].position
        assert np.allclose(walk.desired()["com"], published, atol=1e-12)
