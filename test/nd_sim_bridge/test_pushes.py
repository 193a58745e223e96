"""Scripted pushes: the timeline (which push acts when; a push started by a contact event), the
schedule's checks naming the key, and the world applying a push as an impulse at the link's COM."""

from pathlib import Path

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_sim_bridge.config import BridgeConfig, preflight
from nd_sim_bridge.pushes import Push, PushSchedule, PushTimeline, PushTrigger, check_schedule
from nd_sim_bridge.world import SimWorld, WorldSpec

LATERAL = Push("lateral", "pelvis", 1.0, 0.1, (0.0, 200.0, 0.0))
SAGITTAL = Push("sagittal", "pelvis", 2.0, 0.2, (-150.0, 0.0, 0.0))


def test_a_push_acts_over_its_half_open_window():
    schedule = PushTimeline(PushSchedule((LATERAL, SAGITTAL)))
    assert schedule.active(0.999) == []
    assert schedule.active(1.0) == [LATERAL] and schedule.active(1.099) == [LATERAL]
    assert schedule.active(1.1) == [] and schedule.active(1.0999999999999) == []  # the end, within rounding
    assert schedule.active(2.1) == [SAGITTAL] and schedule.active(3.0) == []
    assert schedule.ending(1.099, 1.1) == [LATERAL] and schedule.ending(1.05, 1.06) == []
    assert LATERAL.impulse_n_s == pytest.approx(20.0) and SAGITTAL.impulse_n_s == pytest.approx(30.0)
    # the window on a 1 ms step: exactly 100 steps of the lateral push
    assert sum(bool(schedule.active(k * 0.001)) for k in range(900, 1200)) == 100


def test_schedule_checks_name_the_key():
    links = ("pelvis", "utorso")
    with pytest.raises(ConfigError, match=r"push\.lateral\.link.*'head' is not in the URDF"):
        check_schedule([Push("lateral", "head", 1.0, 0.1, (0.0, 1.0, 0.0))], links, "push")
    with pytest.raises(ConfigError, match=r"push\.lateral\.duration_s.*must be > 0"):
        check_schedule([Push("lateral", "pelvis", 1.0, -0.1, (0.0, 1.0, 0.0))], links, "push")
    late = Push("late", "pelvis", 1.05, 0.1, (1.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match=r"push\.late\.time_s.*overlaps push 'lateral'"):
        check_schedule([LATERAL, late], links, "push")
    # one after the other, or at once on another link: fine
    after = Push("after", "pelvis", 1.1, 0.1, (1.0, 0.0, 0.0))
    torso = Push("torso", "utorso", 1.05, 0.1, (1.0, 0.0, 0.0))
    assert check_schedule([LATERAL, after, torso], links, "push").links == ("pelvis", "utorso")


def lift_off_push(time_s=1.0, delay_s=0.05, hold_s=0.02, link="pelvis", name="swing"):
    return Push(name, link, time_s, 0.1, (0.0, 100.0, 0.0), PushTrigger("lift_off", "r_foot", delay_s, hold_s))


def feed(timeline, contact_at, until_s=3.0, dt_s=0.001):
    """Step the timeline through ``until_s`` with r_foot's contact ``contact_at(t)``; (time, push) of each start."""
    started = []
    for k in range(1, round(until_s / dt_s) + 1):
        t = k * dt_s
        started += [(t, push) for push in timeline.observe(t, {"r_foot": contact_at(t)})]
    return started


def test_a_triggered_push_starts_its_delay_after_the_first_held_lift_off_after_its_time():
    """The foot lifts at 0.5 s (before the push watches), lands at 0.9 s, flickers off for 5 ms at 1.2 s
    (shorter than the 20 ms hold: no lift-off), and lifts at 1.400 s after a flicker at 1.395 s: the push
    starts at 1.400 + 0.05 s, its window fixed 20 ms after the lift-off, and acts for its 0.1 s."""
    def r_foot(t):
        if t < 0.5 - 1e-9 or 0.9 - 1e-9 <= t < 1.2 - 1e-9 or 1.205 - 1e-9 <= t < 1.395 - 1e-9:
            return True
        return 1.396 - 1e-9 <= t < 1.4 - 1e-9
    timeline = PushTimeline(PushSchedule((lift_off_push(),)))
    assert timeline.waiting and timeline.active(1.45) == [] and timeline.not_started == ["swing"]
    started = feed(timeline, r_foot)
    assert len(started) == 1 and not timeline.waiting and timeline.not_started == []
    seen_s, push = started[0]
    assert seen_s == pytest.approx(1.42) and push.time_s == pytest.approx(1.45)
    assert timeline.active(1.4495) == [] and timeline.active(1.45) == [push] and timeline.active(1.5495) == [push]
    assert timeline.ending(1.549, 1.55) == [push]
    assert sum(bool(timeline.active(k * 0.001)) for k in range(1300, 1700)) == 100


def test_a_touchdown_trigger_needs_the_foot_seen_in_the_air_after_its_time():
    """Armed at 1.0 s while the foot is down, the first touchdown is the landing after the 1.3 s lift-off."""
    push = Push("land", "pelvis", 1.0, 0.1, (1.0, 0.0, 0.0), PushTrigger("touchdown", "r_foot", 0.0, 0.0))
    timeline = PushTimeline(PushSchedule((push,)))
    started = feed(timeline, lambda t: not 1.3 - 1e-9 <= t < 1.7 - 1e-9)
    assert [round(p.time_s, 6) for _, p in started] == [1.7]


def test_a_lifting_foot_that_touches_again_briefly_is_not_a_touchdown():
    """Lifting at 1.300 s the foot is in the air for 5 ms, back on the ground for 60 ms (a heel still loaded),
    then swings until 2.0 s: the touchdown is the landing at 2.0 s, not the 60 ms contact (the 5 ms of air
    before it did not hold the 20 ms)."""
    push = Push("land", "pelvis", 1.0, 0.1, (1.0, 0.0, 0.0), PushTrigger("touchdown", "r_foot", 0.25, 0.02))
    timeline = PushTimeline(PushSchedule((push,)))
    started = feed(timeline, lambda t: t < 1.3 - 1e-9 or 1.305 - 1e-9 <= t < 1.365 - 1e-9 or t >= 2.0 - 1e-9)
    assert [round(p.time_s, 6) for _, p in started] == [2.25]


def test_a_triggered_push_never_overlaps_another_on_its_link():
    """Its event at 1.4 s + 0.05 s falls in a timed push's window [1.4, 1.5): it starts at that window's end;
    on another link it starts as asked."""
    timed = Push("timed", "pelvis", 1.4, 0.1, (1.0, 0.0, 0.0))
    timeline = PushTimeline(PushSchedule((timed, lift_off_push(), lift_off_push(link="utorso", name="torso"))))
    started = feed(timeline, lambda t: t < 1.4 - 1e-9)
    assert {p.name: round(p.time_s, 6) for _, p in started} == {"swing": 1.5, "torso": 1.45}
    assert [p.name for p in timeline.active(1.45)] == ["timed", "torso"] and timeline.active(1.5)[0].name == "swing"


def test_trigger_checks_name_the_key():
    links, contacts = ("pelvis",), ("l_foot", "r_foot")
    assert check_schedule([lift_off_push()], links, "push", contacts).pushes[0].trigger.event == "lift_off"
    with pytest.raises(ConfigError, match=r"push\.swing\.contact_link.*'r_foot' is not a contact link"):
        check_schedule([lift_off_push()], links, "push", ("l_foot",))
    with pytest.raises(ConfigError, match=r"push\.swing\.delay_s.*must be >= hold_s"):
        check_schedule([lift_off_push(delay_s=0.01)], links, "push", contacts)
    # a triggered push is not checked against the timed windows (its own is deferred past them)
    check_schedule([Push("timed", "pelvis", 1.0, 0.1, (1.0, 0.0, 0.0)), lift_off_push()], links, "push", contacts)


def atlas_params(**pushes):
    values = {"robot.urdf": "atlas/atlas.urdf", "robot.fixed_base": False}
    for name, push in pushes.items():
        values.update({f"perturbation.push.{name}.{k}": v for k, v in push.items()})
    return values


def test_the_bridge_configuration_reads_named_pushes_and_preflight_checks_them():
    config = BridgeConfig.from_params(atlas_params(
        lateral={"link": "pelvis", "time_s": 5.5, "duration_s": 0.1, "force_n": [0.0, 300.0, 0.0]},
        sagittal={"link": "pelvis", "time_s": 8.0, "force_n": [-200.0, 0.0, 0.0]}))
    assert [p.name for p in config.perturbation.pushes()] == ["lateral", "sagittal"]
    assert config.perturbation.pushes()[1] == Push("sagittal", "pelvis", 8.0, 0.1, (-200.0, 0.0, 0.0))
    preflight(config)
    bad_link = BridgeConfig.from_params(atlas_params(a={"link": "hed", "time_s": 1.0, "force_n": [1.0, 0.0, 0.0]}))
    with pytest.raises(ConfigError, match=r"nd_sim_bridge\.perturbation\.push\.a\.link"):
        preflight(bad_link)
    with pytest.raises(ConfigError, match=r"perturbation\.push\.a\.duration_s"):
        BridgeConfig.from_params(atlas_params(a={"link": "pelvis", "time_s": 1.0, "duration_s": -0.1,
                                                 "force_n": [1.0, 0.0, 0.0]}))
    with pytest.raises(ConfigError, match=r"perturbation\.push\.a\.force_n"):
        BridgeConfig.from_params(atlas_params(a={"link": "pelvis", "time_s": 1.0, "force_n": [1.0, 0.0]}))
    with pytest.raises(ConfigError, match=r"perturbation\.push\.a\.time_s"):
        BridgeConfig.from_params(atlas_params(a={"link": "pelvis", "force_n": [1.0, 0.0, 0.0]}))
    assert BridgeConfig.from_params({}).perturbation.pushes() == ()


def test_the_bridge_configuration_reads_a_triggered_push_and_preflight_checks_its_contact_link():
    swing = {"link": "pelvis", "time_s": 13.0, "force_n": [0.0, 100.0, 0.0], "after": "lift_off",
             "contact_link": "r_foot", "delay_s": 0.5}
    config = BridgeConfig.from_params({**atlas_params(swing=swing), "contacts.links": ["l_foot", "r_foot"]})
    assert config.perturbation.pushes()[0].trigger == PushTrigger("lift_off", "r_foot", 0.5, 0.02)
    preflight(config)
    with pytest.raises(ConfigError, match=r"nd_sim_bridge\.perturbation\.push\.swing\.contact_link"):
        preflight(BridgeConfig.from_params({**atlas_params(swing=swing), "contacts.links": ["l_foot"]}))
    with pytest.raises(ConfigError, match=r"perturbation\.push\.swing\.after"):
        BridgeConfig.from_params(atlas_params(swing={**swing, "after": "midswing"}))


def box_urdf(tmp_path: Path, mass_kg: float = 2.0) -> Path:
    path = tmp_path / "box.urdf"
    path.write_text(f"""<?xml version="1.0"?>
<robot name="box">
  <link name="box"><inertial><origin xyz="0.1 0 0"/><mass value="{mass_kg}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
  <joint name="mount" type="fixed"><parent link="box"/><child link="lid"/><origin xyz="0 0 0.1"/></joint>
  <link name="lid"><inertial><mass value="1.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>""")
    return path


@pytest.mark.parametrize("link", ["box", "lid"])
def test_the_world_applies_a_push_as_an_impulse(tmp_path, link):
    """Weightless and alone, the 3 kg body's COM gains exactly impulse / mass: 10 N over 0.1 s on a
    1 ms step is 100 steps (semi-implicit Euler is exact for a constant force), nothing before the push."""
    push = Push("p", link, 0.05, 0.1, (0.0, 10.0, 0.0))
    world = SimWorld(WorldSpec(str(box_urdf(tmp_path)), fixed_base=False, gravity_m_s2=(0.0, 0.0, 0.0),
                               pushes=PushSchedule((push,))))
    com = {0: world.center_of_mass()}
    for _ in range(400):
        world.step()
        com[world.steps] = world.center_of_mass()
    assert np.array_equal(com[50], com[0])
    velocity = (com[400] - com[200]) / 0.2
    # (the multibody solver couples the tumbling links slightly; one step more or less would be 1 %)
    assert velocity[1] == pytest.approx(10.0 * 0.1 / 3.0, rel=1e-4)
    assert np.all(np.abs(velocity[[0, 2]]) < 1e-3)
    world.close()


def test_the_world_starts_a_touchdown_push_at_the_landing_it_sees(tmp_path):
    """A box dropped from 5 cm: a twin world without the push gives the first step of held contact; the
    push (after touchdown, 30 ms later) starts there, and the runs are bit-identical until it acts."""
    def world(pushes):
        return SimWorld(WorldSpec(str(box_urdf(tmp_path)), fixed_base=False, ground_plane=True,
                                  base_position_m=(0.0, 0.0, 0.15), contact_links=("box",), pushes=pushes))
    free = world(PushSchedule())
    landed_s, states = None, {}
    for _ in range(400):
        free.step()
        states[free.steps] = free.base_pose()[0]
        if landed_s is None and free.contacts()[0].in_contact:
            landed_s = free.time_s
    free.close()
    assert landed_s is not None and 0.05 < landed_s < 0.2
    push = Push("tap", "box", 0.0, 0.05, (0.0, 20.0, 0.0), PushTrigger("touchdown", "box", 0.03, 0.01))
    pushed = world(PushSchedule((push,)))
    for _ in range(400):
        pushed.step()
        if pushed.time_s < landed_s + 0.03 - 1e-9:
            assert np.array_equal(pushed.base_pose()[0], states[pushed.steps])
    assert [w.time_s for w in pushed.pushes.windows] == [pytest.approx(landed_s + 0.03)]
    assert pushed.base_pose()[0][1] > states[400][1] + 1e-3
    pushed.close()


def test_no_push_changes_nothing(tmp_path):
    """A push on another time window leaves every step before it bit-identical to a world without pushes."""
    runs = []
    for schedule in (PushSchedule(), PushSchedule((Push("p", "box", 1.0, 0.1, (5.0, 0.0, 0.0)),))):
        world = SimWorld(WorldSpec(str(box_urdf(tmp_path)), fixed_base=False, ground_plane=True,
                                   base_position_m=(0.0, 0.0, 0.3), pushes=schedule))
        for _ in range(400):
            world.step()
        runs.append(np.r_[world.base_pose()[0], world.base_velocity()[0]])
        world.close()
    assert np.array_equal(runs[0], runs[1])


@pytest.mark.parametrize("scenario, override, key", [
    ("atlas_stand_push", "lateral.link:=hed", "lateral.link"),
    ("atlas_stand_push", "sagittal.time_s:=5.55", "sagittal.time_s"),  # overlaps the lateral push on the pelvis
    ("atlas_stand_push", "lateral.duration_s:=-0.1", "lateral.duration_s"),
    ("atlas_stand_push", "lateral.time_s:=-1.0", "lateral.time_s"),
    ("atlas_stand_push", "lateral.force_n:=[1.0,2.0]", "lateral.force_n"),
    ("atlas_push", "lateral_swing.contact_link:=r_fot", "lateral_swing.contact_link"),
    ("atlas_push", "lateral_swing.after:=mid_swing", "lateral_swing.after"),
    ("atlas_push", "sagittal_swing.delay_s:=0.01", "sagittal_swing.delay_s"),  # below its 0.02 s hold
])
def test_the_orchestrators_preflight_refuses_a_bad_push_naming_its_key(scenario, override, key):
    """``load_scenario`` (what ``nd run`` does before any process starts) checks the pushes."""
    from nd_tools.scenario import load_scenario

    load_scenario(scenario, [])
    with pytest.raises(ConfigError) as caught:
        load_scenario(scenario, [f"nd_sim_bridge.perturbation.push.{override}"])
    assert caught.value.key == f"nd_sim_bridge.perturbation.push.{key}"
