import numpy as np
import pinocchio as pin

from nd_model.rotations import quaternion_xyzw


def test_quaternion_is_bit_identical_to_eigens_conversion():
    rng = np.random.default_rng(3)
    for _ in range(500):
        rotation = pin.rpy.rpyToMatrix(*rng.uniform(-np.pi, np.pi, 3)) + rng.normal(0.0, 1e-9, (3, 3))
        expected = pin.Quaternion(rotation).normalized().coeffs()  # the leaking constructor, as an oracle
        assert np.array_equal(quaternion_xyzw(rotation), expected)


def test_quaternion_of_the_identity_is_w_one():
    assert quaternion_xyzw(np.eye(3)).tolist() == [0.0, 0.0, 0.0, 1.0]
