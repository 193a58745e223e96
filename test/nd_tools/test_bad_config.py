"""Bad scenario input, property-based: every `-p` override and scenario YAML either loads or fails with
one line naming the key (ConfigError) or the file (ScenarioError), before any process starts."""

from __future__ import annotations

import math

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from nd_common.errors import ConfigError, NdError
from nd_common.params import ROS_BUILTIN_PARAMS
from nd_model.robots import resolve_urdf, urdf_names
from nd_tools.scenario import NODE_MODULES, RUN_SECTION, ScenarioError, load_scenario, node_schema

SCENARIOS = ("three_link_neuro", "three_link_apf", "atlas_stand", "dnn_circle")

# every parameter of every node (a `*` group segment gets a name the scenarios use)
KEYS = sorted({(node, name.replace("*", "ee" if node == "nd_ik" else "main"))
               for node in (*NODE_MODULES, RUN_SECTION) for name in node_schema(node).params})

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=6), st.sampled_from(["nan", ".nan", ".inf", "-.inf", "1e999", "[", "{a: 1}"]))
values = st.one_of(scalars, st.lists(scalars, max_size=6), st.dictionaries(st.text(max_size=3), scalars, max_size=2))


def yaml_text(value) -> str:
    """The value as a user types it after `:=` (YAML flow syntax)."""
    if isinstance(value, str):
        return value
    return yaml.safe_dump(value, default_flow_style=True, width=10_000).strip().removesuffix("...").strip()


def assert_one_line_naming(error: NdError, key: str | None = None) -> None:
    text = str(error)
    assert "\n" not in text and "Traceback" not in text
    if key is not None:
        assert isinstance(error, ConfigError), text
        assert error.key.startswith(key.split(".")[0]), text
        assert f"'{error.key}'" in text


@given(st.sampled_from(SCENARIOS), st.sampled_from(KEYS), values)
def test_any_override_loads_or_names_its_key(scenario, key, value):
    node, name = key
    try:
        load_scenario(scenario, [f"{node}.{name}:={yaml_text(value)}"])
    except NdError as error:
        assert_one_line_naming(error, node)


@given(st.sampled_from(SCENARIOS), st.sampled_from(KEYS),
       st.sampled_from([math.nan, math.inf, -math.inf, 1e308 * 10]))
def test_non_finite_numbers_are_refused_naming_the_key(scenario, key, value):
    node, name = key
    kind = node_schema(node).lookup(name).kind
    if not kind.startswith("float"):
        return
    text = {math.inf: ".inf", -math.inf: "-.inf"}.get(value, ".nan")
    override = f"{node}.{name}:={'[' + text + ']' if kind.endswith('[]') else text}"
    with pytest.raises(ConfigError, match="must be finite") as caught:
        load_scenario(scenario, [override])
    assert caught.value.key == f"{node}.{name}"


@given(st.sampled_from(["three_link_neuro", "atlas_stand"]), st.sampled_from([*NODE_MODULES, RUN_SECTION]),
       st.text(alphabet="abcdefghijklmnopqrstuvwxyz_.", min_size=1, max_size=12))
def test_unknown_keys_are_refused_naming_them(scenario, node, name):
    name = name.strip(".") or "x"
    if node_schema(node).lookup(name) is not None or ".." in name or name in ROS_BUILTIN_PARAMS:
        return
    with pytest.raises(ConfigError, match="unknown parameter") as caught:
        load_scenario(scenario, [f"{node}.{name}:=1.0"])
    assert caught.value.key == f"{node}.{name}"


# lists with one entry per joint (or 1 for every joint) of the three-link arm (3 joints) and Atlas (28)
PER_JOINT = [
    ("nd_control.nac.kv", {1}), ("nd_control.nac.lambda", {1}), ("nd_ik.limits.acceleration_rad_s2", {1}),
    ("nd_ik.approach.acceleration_rad_s2", {1}),
]
JOINTS = {"three_link_neuro": 3, "atlas_stand": 28}


@given(st.sampled_from(sorted(JOINTS)), st.sampled_from(PER_JOINT), st.integers(0, 40))
def test_a_per_joint_list_must_match_the_robot(scenario, entry, length):
    key, also_valid = entry
    n = JOINTS[scenario]
    override = f"{key}:={[1.0 + 0.5 * i for i in range(length)]}"
    if length in also_valid | {n}:
        load_scenario(scenario, [override])
        return
    with pytest.raises(ConfigError) as caught:
        load_scenario(scenario, [override])
    assert caught.value.key == key, str(caught.value)
    assert_one_line_naming(caught.value, key)


@given(st.integers(0, 8), st.booleans())
def test_initial_positions_and_velocities_as_lists_are_per_joint(length, velocities):
    key = "nd_sim_bridge.robot.initial_velocities" if velocities else "nd_sim_bridge.robot.initial_positions"
    override = f"{key}:={[0.1 * (i + 1) for i in range(length)]}"  # replaces the scenario's map
    if length in (1, 3):  # one value for every joint, or one per joint of the arm
        load_scenario("three_link_neuro", [override])
        return
    with pytest.raises(ConfigError) as caught:
        load_scenario("three_link_neuro", [override])
    assert caught.value.key == key


@given(st.integers(0, 8))
def test_an_initial_position_list_pairs_with_the_initial_joint_names(length):
    override = f"nd_sim_bridge.robot.initial_positions:={[0.1 * (i + 1) for i in range(length)]}"
    names = "nd_sim_bridge.robot.initial_joint_names:=[joint1, joint3]"
    if length == 2:
        load_scenario("three_link_graze", [names, override])
        return
    with pytest.raises(ConfigError) as caught:
        load_scenario("three_link_graze", [names, override])
    assert caught.value.key == "nd_sim_bridge.robot.initial_positions"


@pytest.mark.parametrize("scenario, node, key", [
    ("atlas_stand", "nd_sim_bridge", "robot.initial_positions"),
    ("three_link_neuro", "nd_sim_bridge", "robot.initial_velocities"),
    ("atlas_stand", "nd_ik", "limits.acceleration_rad_s2"),
    ("three_link_neuro", "nd_ik", "approach.acceleration_rad_s2"),
    ("atlas_stand", "nd_control", "nac.lambda"),
])
def test_a_per_joint_map_names_its_missing_or_unknown_joint(tmp_path, scenario, node, key):
    """The orchestrator's preflight (load_scenario checks every section before any process starts)
    refuses a map keyed by joint name that misses a joint or names one the robot lacks: ``node.key.<joint>``."""
    sections = load_scenario(scenario).sections
    document = {name: {"ros__parameters": values} for name, values in sections.items()}
    joints = urdf_names(resolve_urdf(sections["nd_sim_bridge"]["robot.urdf"])).joints
    section = document[node]["ros__parameters"]

    def load(values: dict[str, float]):
        for name in [k for k in section if k == key or k.startswith(key + ".")]:
            del section[name]
        section[key] = values
        path = tmp_path / f"{scenario}.yaml"
        path.write_text(yaml.safe_dump(document))
        return load_scenario(str(path))

    full = {joint: 1.0 + 0.5 * i for i, joint in enumerate(joints)}
    loaded = load(full).sections[node]
    assert [loaded[f"{key}.{joint}"] for joint in joints] == list(full.values())
    with pytest.raises(ConfigError, match="is missing") as caught:
        load({joint: value for joint, value in full.items() if joint != joints[1]})
    assert caught.value.key == f"{node}.{key}.{joints[1]}"
    assert_one_line_naming(caught.value, f"{node}.{key}")
    with pytest.raises(ConfigError, match="is not a") as caught:
        load({**full, "knee": 1.0})
    assert caught.value.key == f"{node}.{key}.knee"
    assert_one_line_naming(caught.value, f"{node}.{key}")


@given(st.integers(0, 5))
def test_clik_gains_have_one_value_or_one_per_task_row(length):
    override = f"nd_ik.clik.gain_per_s:={[20.0] * length}"
    if length in (1, 2):  # three_link_neuro's task has rows x, y
        load_scenario("three_link_neuro", [override])
        return
    with pytest.raises(ConfigError, match="one per task row") as caught:
        load_scenario("three_link_neuro", [override])
    assert caught.value.key == "nd_ik.clik.gain_per_s"


@pytest.mark.parametrize("override, key", [
    ("nd_ik.joints:=[joint9]", "nd_ik.joints"),
    ("nd_ik.task.ee.frame:=no_such_link", "nd_ik.task.ee.frame"),
    ("nd_ik.task.ee.rows:=[q]", "nd_ik.task.ee.rows"),
    ("nd_ik.base_frame:=nowhere", "nd_ik.base_frame"),
    ("nd_control.joints:=[joint1,elbow]", "nd_control.joints"),
    ("nd_sim_bridge.robot.initial_joint_names:=[joint1,joint2,knee]", "nd_sim_bridge.robot.initial_joint_names"),
    ("nd_sim_bridge.robot.base_orientation_xyzw:=[0,0,0,0]", "nd_sim_bridge.robot.base_orientation_xyzw"),
    ("nd_sim_bridge.plant.payload_kg:=1.0", None),  # valid: ee_link exists
    ("nd_sim_bridge.contacts.links:=[foot]", "nd_sim_bridge.contacts.links"),
    ("nd_sim_bridge.robot.urdf:=missing.urdf", "nd_sim_bridge.robot.urdf"),
])
def test_names_are_checked_against_the_robot(override, key):
    if key is None:
        load_scenario("three_link_neuro", [override])
        return
    with pytest.raises(ConfigError) as caught:
        load_scenario("three_link_neuro", [override])
    assert caught.value.key == key
    assert_one_line_naming(caught.value, key)


def test_an_integer_list_for_a_float_list_is_written_as_floats():
    """rclpy refuses an INTEGER_ARRAY override of a DOUBLE_ARRAY parameter: the run's params file holds floats."""
    scenario = load_scenario("three_link_neuro", ["nd_control.nac.kv:=[50, 50, 50]", "nd_run.duration_s:=3"])
    document = scenario.params_file({})
    assert document["nd_control"]["ros__parameters"]["nac.kv"] == [50.0, 50.0, 50.0]
    assert all(isinstance(v, float) for v in document["nd_control"]["ros__parameters"]["nac.kv"])
    assert isinstance(document[RUN_SECTION]["ros__parameters"]["duration_s"], float)


documents = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                          st.dictionaries(st.text(max_size=8), inner, max_size=3)),
                         max_leaves=12)


@given(st.one_of(documents, st.dictionaries(st.sampled_from([*NODE_MODULES, RUN_SECTION, "nd_x"]),
                                            st.one_of(documents, st.fixed_dictionaries({"ros__parameters": documents})),
                                            max_size=3)))
def test_a_scenario_file_of_any_shape_loads_or_fails_in_one_line(tmp_path_factory, document):
    path = tmp_path_factory.mktemp("scenario") / "fuzzed.yaml"
    path.write_text(yaml.safe_dump(document))
    try:
        load_scenario(str(path))
    except (ConfigError, ScenarioError) as error:
        assert_one_line_naming(error)


@given(st.binary(max_size=200))
def test_a_scenario_file_of_random_bytes_fails_in_one_line(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("scenario") / "garbage.yaml"
    path.write_bytes(data)
    try:
        load_scenario(str(path))
    except (ConfigError, ScenarioError) as error:
        assert_one_line_naming(error)


def test_an_override_replaces_a_per_joint_map_or_one_of_its_entries():
    written = load_scenario("atlas_stand").sections["nd_control"]
    assert len([k for k in written if k.startswith("nac.kv.")]) == JOINTS["atlas_stand"]
    as_list = load_scenario("atlas_stand", ["nd_control.nac.kv:=[3.0]"]).sections["nd_control"]
    assert as_list["nac.kv"] == [3.0] and not [k for k in as_list if k.startswith("nac.kv.")]
    one = load_scenario("atlas_stand", ["nd_control.nac.kv.l_leg_hpz:=9.0"]).sections["nd_control"]
    assert one["nac.kv.l_leg_hpz"] == 9.0 and one["nac.kv.r_leg_hpz"] == written["nac.kv.r_leg_hpz"]
    with pytest.raises(ConfigError) as caught:
        load_scenario("atlas_stand", ["nd_control.nac.kv.l_leg_hpq:=9.0"])
    assert caught.value.key == "nd_control.nac.kv.l_leg_hpq" and "not a controlled joint" in str(caught.value)
