import numpy as np

from nd_common.msgs import joint_reference_to_msg, msg_to_joint_reference, msg_to_task_reference, task_reference_to_msg
from nd_common.records import JointReference, TaskReference, TaskSample, ViaPoint


def sample(name, offset):
    return TaskSample(name, [offset, 2.0, 3.0], [0.0, 0.0, np.sin(0.2), np.cos(0.2)], [0.1, 0.2, 0.3], [0.0, 0.0, 1.0],
                      [1.0, 0.0, 0.0], [0.0, 0.5, 0.0])


def assert_same(a: TaskSample, b: TaskSample):
    for field in ("position", "quaternion_xyzw", "linear_velocity", "angular_velocity", "linear_acceleration",
                  "angular_acceleration"):
        assert np.allclose(getattr(a, field), getattr(b, field)), field


def test_task_reference_round_trip_with_via_point():
    ref = TaskReference(1_500_000_000, "base_link", {"ee": sample("ee", 1.0), "com": sample("com", 0.5)},
                        ViaPoint(1_625_000_000, {"ee": sample("ee", 4.0), "com": sample("com", 5.0)}))
    msg = task_reference_to_msg(ref)
    assert len(msg.points) == 2 and msg.points[1].time_from_start.nanosec == 125_000_000
    back = msg_to_task_reference(msg)
    assert back.stamp_ns == ref.stamp_ns and back.frame_id == "base_link" and list(back.tasks) == ["ee", "com"]
    for name in ref.tasks:
        assert_same(back.tasks[name], ref.tasks[name])
        assert_same(back.via_point.tasks[name], ref.via_point.tasks[name])
    assert back.via_point.time_ns == 1_625_000_000


def test_one_point_reference_has_no_via_point():
    back = msg_to_task_reference(task_reference_to_msg(TaskReference(7, "w", {"ee": sample("ee", 1.0)})))
    assert back.via_point is None and back.stamp_ns == 7


def test_joint_reference_round_trip():
    ref = JointReference(42, ("a", "b"), np.array([1.0, 2.0]), np.array([0.1, 0.2]), np.array([-1.0, 3.0]))
    back = msg_to_joint_reference(joint_reference_to_msg(ref))
    assert back.names == ("a", "b") and back.stamp_ns == 42
    assert np.allclose(back.acceleration, ref.acceleration)
