"""Scripted pushes: the schedule (which push acts when), its checks naming the key, and the world
applying a push as an impulse at the link's COM."""

from pathlib import Path

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_sim_bridge.config import BridgeConfig, preflight
from nd_sim_bridge.pushes import Push, PushSchedule, check_schedule
from nd_sim_bridge.world import SimWorld, WorldSpec

LATERAL = Push("lateral", "pelvis", 1.0, 0.1, (0.0, 200.0, 0.0))
SAGITTAL = Push("sagittal", "pelvis", 2.0, 0.2, (-150.0, 0.0, 0.0))


def test_a_push_acts_over_its_half_open_window():
    schedule = PushSchedule((LATERAL, SAGITTAL))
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


@pytest.mark.parametrize("override, key", [
    ("lateral.link:=hed", "lateral.link"),
    ("sagittal.time_s:=5.55", "sagittal.time_s"),  # overlaps the lateral push on the pelvis
    ("lateral.duration_s:=-0.1", "lateral.duration_s"),
    ("lateral.time_s:=-1.0", "lateral.time_s"),
    ("lateral.force_n:=[1.0,2.0]", "lateral.force_n"),
])
def test_the_orchestrators_preflight_refuses_a_bad_push_naming_its_key(override, key):
    """``load_scenario`` (what ``nd run`` does before any process starts) checks the pushes."""
    from nd_tools.scenario import load_scenario

    load_scenario("atlas_push", [])
    with pytest.raises(ConfigError) as caught:
        load_scenario("atlas_push", [f"nd_sim_bridge.perturbation.push.{override}"])
    assert caught.value.key == f"nd_sim_bridge.perturbation.push.{key}"
