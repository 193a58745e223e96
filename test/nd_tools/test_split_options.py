"""`nd run --nodes` and its discovery options, before any process starts (no root, no ROS traffic)."""

import xml.etree.ElementTree as ET

import pytest

from nd_common.env import apply_discovery, describe_discovery
from nd_common.errors import NdError
from nd_common.fastdds import PROFILE_VARS, profile_path, split_profile_text, user_profile
from nd_tools.orchestrator import Orchestrator, RunOptions

NS = "{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}"


def orchestrator(tmp_path, **options) -> Orchestrator:
    return Orchestrator(RunOptions(scenario="three_link_linear", output_dir=tmp_path / "run", **options))


def test_only_this_hosts_nodes_start_and_the_recorder_runs_where_asked(tmp_path):
    sim = orchestrator(tmp_path, nodes=["nd_sim_bridge"])
    assert sim.split and sim.local_nodes == ["nd_sim_bridge"] and sim.record_here
    control = orchestrator(tmp_path, nodes=["nd_control", "nd_ik", "nd_trajectory"])
    assert control.local_nodes == ["nd_trajectory", "nd_ik", "nd_control"]  # the scenario's order
    assert control.record and not control.record_here
    assert orchestrator(tmp_path, nodes=["nd_control"], record_on="nd_control").record_here
    everything = orchestrator(tmp_path, nodes=["nd_sim_bridge", "nd_trajectory", "nd_ik", "nd_control"])
    assert not everything.split  # all nodes on one host is a plain run


def test_bad_split_options_say_what_is_wrong(tmp_path, monkeypatch):
    with pytest.raises(NdError, match="nd_planner is not a node of the scenario three_link_linear"):
        orchestrator(tmp_path, nodes=["nd_planner"])
    with pytest.raises(NdError, match="--record-on: nd_recorder is not a node"):
        orchestrator(tmp_path, nodes=["nd_sim_bridge"], record_on="nd_recorder")
    monkeypatch.delenv("ROS_DOMAIN_ID")
    with pytest.raises(NdError, match="shared ROS_DOMAIN_ID"):
        orchestrator(tmp_path, nodes=["nd_sim_bridge"])
    assert orchestrator(tmp_path, nodes=["nd_sim_bridge"], domain_id=7).split


def test_a_split_run_gets_static_peers_and_the_short_lease_profile(tmp_path):
    run = orchestrator(tmp_path, nodes=["nd_sim_bridge"], peers=["10.0.0.2", "robot.local"], domain_id=7)
    env = run._environment()
    assert env["ROS_DOMAIN_ID"] == "7" and env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_STATIC_PEERS"] == "10.0.0.2;robot.local"
    assert env[PROFILE_VARS[0]] == str(tmp_path / "run" / "fastdds_split.xml")
    assert "subnet" in describe_discovery({**env, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})
    plain = orchestrator(tmp_path)._environment()
    assert plain[PROFILE_VARS[0]] == str(profile_path()) and "ROS_STATIC_PEERS" not in plain


def test_discovery_is_widened_only_when_asked():
    env = {"ROS_STATIC_PEERS": "a"}
    apply_discovery(env)
    assert env == {"ROS_STATIC_PEERS": "a"}
    apply_discovery(env, "subnet", ["b", "a"])
    assert env == {"ROS_STATIC_PEERS": "a;b", "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    with pytest.raises(ValueError, match="discovery must be one of"):
        apply_discovery(env, "everywhere")


def test_the_split_profile_keeps_the_writer_defaults_and_shortens_the_lease():
    root = ET.fromstring(split_profile_text())
    assert root.find(f"{NS}data_writer") is not None  # the project's heartbeat profile
    participant = root.find(f"{NS}participant")
    assert participant.get("is_default_profile") == "true"
    lease = participant.find(f"{NS}rtps/{NS}builtin/{NS}discovery_config/{NS}leaseDuration/{NS}sec")
    assert lease.text == "3"
    assert user_profile({PROFILE_VARS[0]: str(profile_path())}) is None  # the project's own is not the user's
    assert user_profile({PROFILE_VARS[1]: "/etc/mine.xml"}) == "/etc/mine.xml"
