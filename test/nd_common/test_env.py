from nd_common.env import DomainLease, ros_environment


def test_leases_are_exclusive(tmp_path):
    first = DomainLease(lock_dir=tmp_path)
    second = DomainLease(preferred=first.domain_id, lock_dir=tmp_path)
    assert first.domain_id != second.domain_id
    first.release()
    third = DomainLease(preferred=first.domain_id, lock_dir=tmp_path)
    assert third.domain_id == first.domain_id
    second.release()
    third.release()


def test_environment_defaults_to_loopback_but_keeps_user_choice():
    env = ros_environment({}, domain_id=12)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_DOMAIN_ID"] == "12"
    user = ros_environment({"ROS_DOMAIN_ID": "3", "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}, domain_id=12)
    assert user["ROS_DOMAIN_ID"] == "3" and user["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"


def test_held_domains_lists_other_holders_with_their_label(tmp_path):
    from nd_common.env import held_domains

    lease = DomainLease(lock_dir=tmp_path, label="nd run demo")
    assert held_domains(tmp_path) == {lease.domain_id: "nd run demo"}
    other = DomainLease(preferred=lease.domain_id, lock_dir=tmp_path)  # tries the held domain first
    assert other.domain_id != lease.domain_id
    assert held_domains(tmp_path)[lease.domain_id] == "nd run demo"
    other.release()
    lease.release()
    assert held_domains(tmp_path) == {}
