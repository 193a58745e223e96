from nd_sim_bridge.graph_check import describe_foreign, foreign_command_publishers, second_state_publishers

GRAPH = ["nd_sim_bridge", "nd_trajectory", "nd_ik", "nd_control"]


def test_one_bridge_per_state_topic():
    assert second_state_publishers({"/clock": ["/nd_sim_bridge"], "/joint_states": ["/nd_sim_bridge"]}) is None
    message = second_state_publishers({"/clock": ["/nd_sim_bridge", "/nd_sim_bridge"]})
    assert "2 publishers of /clock" in message and "second graph" in message


def test_only_the_graphs_nodes_may_command_each_once():
    assert foreign_command_publishers({"/joint_commands": ["/nd_control"], "/effort_controller/commands": []},
                                      GRAPH) == {}
    foreign = foreign_command_publishers({"/joint_commands": ["/nd_control", "/nd_fault_flood"]}, GRAPH)
    assert foreign == {"/joint_commands": ["/nd_fault_flood (not in this graph)"]}
    assert "/nd_fault_flood" in describe_foreign(foreign, GRAPH)
    twice = foreign_command_publishers({"/joint_commands": ["/nd_control", "/nd_control"]}, GRAPH)
    assert "second graph" in twice["/joint_commands"][0]


def test_a_publisher_whose_node_is_not_known_yet_is_checked_later():
    assert foreign_command_publishers({"/joint_commands": ["/_NODE_NAME_UNKNOWN_"]}, GRAPH) == {}
