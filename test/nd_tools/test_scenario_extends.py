"""Scenarios that extend another (``nd_run.extends``): the merge rules, and the shipped scenarios differ
from their base only in the keys their own file writes."""

from __future__ import annotations

from pathlib import Path

import pytest

from nd_common.errors import ConfigError
from nd_common.params import flatten
from nd_tools.scenario import RUN_SECTION, extend_section, find_scenario, load_scenario, read_yaml

CONFIG = Path(__file__).resolve().parents[2] / "config"
EXTENDING = sorted(p.stem for p in CONFIG.glob("*.yaml")
                   if (read_yaml(p.read_text()).get(RUN_SECTION) or {}).get("ros__parameters", {}).get("extends"))


def own_sections(name: str) -> dict[str, dict]:
    document = read_yaml(find_scenario(name).read_text())
    return {node: flatten(body["ros__parameters"]) for node, body in document.items()}


def test_own_keys_replace_the_base_in_place_and_new_ones_follow():
    base = {"a": 1, "b": 2, "c": 3}
    assert list(extend_section(base, {"d": 4, "b": 20}).items()) == [("a", 1), ("b", 20), ("c", 3), ("d", 4)]


def test_a_list_replaces_a_map_and_a_map_entry_replaces_a_list():
    base = {"kv.hip": 1.0, "kv.knee": 2.0, "lam": [5.0], "f": 3.0}
    assert extend_section(base, {"kv": [9.0]}) == {"kv": [9.0], "lam": [5.0], "f": 3.0}
    assert extend_section(base, {"lam.hip": 6.0, "kv.knee": 7.0}) == {"kv.hip": 1.0, "kv.knee": 7.0, "f": 3.0,
                                                                     "lam.hip": 6.0}


def test_a_null_removes_the_inherited_key_and_what_lies_under_it_in_any_order():
    base = {"task.com.curve": "sinusoid", "task.com.mean": [0.0], "task.torso.curve": "constant", "frame_id": "x"}
    own = {"task.com.curve": "constant", "task.torso": None, "frame_id": None, "task.com.mean": None}
    assert extend_section(base, own) == {"task.com.curve": "constant"}
    assert extend_section(base, dict(reversed(own.items()))) == {"task.com.curve": "constant"}
    assert extend_section(base, {"nowhere": None}) == base


def test_a_scenario_extends_a_file_beside_it_and_a_removed_key_takes_the_schema_default(tmp_path):
    (tmp_path / "base.yaml").write_text((CONFIG / "three_link_neuro.yaml").read_text())
    child = tmp_path / "child.yaml"
    child.write_text("nd_run: {ros__parameters: {extends: base, duration_s: 2.0}}\n"
                     "nd_control: {ros__parameters: {nac.f: ~, nac.g: 40.0}}\n")
    scenario = load_scenario(str(child))
    assert scenario.run["duration_s"] == 2.0 and scenario.sections["nd_control"]["nac.g"] == 40.0
    assert "nac.f" not in scenario.sections["nd_control"]  # the node's default (200) applies
    assert scenario.sections["nd_ik"] == load_scenario("three_link_neuro").sections["nd_ik"]
    child.write_text("nd_run: {ros__parameters: {extends: base}}\nnd_control: {ros__parameters: {nac.kv.joint9: 1.0}}\n")
    with pytest.raises(ConfigError) as caught:  # the base's list nac.kv is replaced by a map missing every joint
        load_scenario(str(child))
    assert caught.value.key == "nd_control.nac.kv.joint9"


def test_scenarios_that_extend_each_other_in_a_cycle_are_refused_naming_it(tmp_path):
    (tmp_path / "a.yaml").write_text("nd_run: {ros__parameters: {extends: b}}\n")
    (tmp_path / "b.yaml").write_text("nd_run: {ros__parameters: {extends: a}}\n")
    with pytest.raises(ConfigError, match=r"nd_run\.extends.*in a cycle: a -> b -> a") as caught:
        load_scenario(str(tmp_path / "a.yaml"))
    assert caught.value.key == "nd_run.extends"
    (tmp_path / "a.yaml").write_text("nd_run: {ros__parameters: {extends: a}}\n")
    with pytest.raises(ConfigError, match=r"in a cycle: a -> a"):
        load_scenario(str(tmp_path / "a.yaml"))


@pytest.mark.parametrize("name", EXTENDING)
def test_a_shipped_scenario_differs_from_its_base_only_where_its_file_says(name):
    """Every key the merged scenario has differently from its base is one its file writes (or removes
    with ~, or a key under one), and every key the file writes changes something (a map: as a whole)."""
    own = own_sections(name)
    base_name = own[RUN_SECTION].pop("extends")
    base, merged = load_scenario(base_name).sections, load_scenario(name).sections

    def written(node: str, key: str) -> bool:
        return any(key == k or key.startswith(k + ".") for k in own.get(node, {}))

    for node in base.keys() | merged.keys():
        before, after = base.get(node, {}), merged.get(node, {})
        changed = {k for k in before.keys() | after.keys() if before.get(k, ...) != after.get(k, ...)}
        assert all(written(node, key) for key in changed), (node, sorted(k for k in changed if not written(node, k)))
        same = {k for k, v in own.get(node, {}).items() if v is not None and before.get(k, ...) == v}
        # an entry of a map is fine if the map as a whole changes (a start posture that keeps one joint)
        redundant = sorted(k for k in same if not any(c.rsplit(".", 1)[0] == k.rsplit(".", 1)[0] for c in changed))
        assert not redundant, f"{name}: {node} repeats its base's {redundant}"
        removed = [k for k, v in own.get(node, {}).items()
                   if v is None and not any(b == k or b.startswith(k + ".") for b in before)]
        assert not removed, f"{name}: {node} removes keys its base does not have: {removed}"
