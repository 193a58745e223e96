"""Session-wide test environment: loopback-only DDS and a private ROS domain for this session.

The domain is leased with a file lock (nd_common.env.DomainLease), so concurrent test sessions
on one machine never share a domain. Set ND_TEST_DOMAIN_ID to force one.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

from nd_common.env import DOMAIN_ID_VAR, DomainLease
from nd_common.fastdds import use_project_profile

# Property-based tests (hypothesis): bounded and derandomized, so a run takes seconds and CI sees the
# same examples every time; HYPOTHESIS_PROFILE=explore searches more, with fresh random examples.
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("explore", max_examples=2000, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
use_project_profile()  # every process the tests start inherits it
_forced = os.environ.get("ND_TEST_DOMAIN_ID")
_LEASE = DomainLease(preferred=int(_forced) if _forced else None)
os.environ[DOMAIN_ID_VAR] = str(_LEASE.domain_id)


def pytest_configure(config):
    from nd_common.testing import interrupt_on_sigterm

    interrupt_on_sigterm()  # a SIGTERMed suite leaves no nd run behind (test/test_sigterm.py)


def pytest_report_header(config):
    return f"ROS_DOMAIN_ID={os.environ[DOMAIN_ID_VAR]} (leased for this session), discovery range LOCALHOST"


def pytest_unconfigure(config):
    _LEASE.release()


def pytest_sessionstart(session):
    """Compile the numba kernels once, before any test starts a node (a fresh clone has no cache:
    compiling takes 10-30 s, which a node's first tick must not pay under a lock-step timeout)."""
    from nd_control.nac_kernels import warm_up as warm_up_nac
    from nd_ik.mzn_kernels import warm_up as warm_up_mzn
    from nd_trajectory.dnn_kernels import warm_up as warm_up_dnn

    warm_up_nac()
    warm_up_mzn()
    warm_up_dnn()



@pytest.fixture
def ros():
    """An rclpy node in the test process on the session's private domain."""
    from nd_common.testing import RosHarness

    harness = RosHarness()
    yield harness
    harness.close()
