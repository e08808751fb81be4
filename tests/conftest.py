import importlib.util
import os

import pytest
from hypothesis import HealthCheck, settings

from skboostrange.datasets import get_data_home

# Property-based tests (hypothesis). Profiles, chosen with HYPOTHESIS_PROFILE:
# - "ci" (the default): few examples per test, no deadline, so that all the fuzz tests
#   of the suite together stay within about a minute of CI time;
# - "long": HYPOTHESIS_PROFILE=long python -m pytest tests/test_fuzz_*.py
#   runs 20x as many examples per test, for a deeper search before a release or after
#   touching a reader or a kernel (several minutes).
settings.register_profile(
    "ci", max_examples=25, deadline=None, derandomize=True, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile(
    "long", max_examples=500, deadline=None, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "needs_rosbags: reads or writes ROS bags; skipped without the optional "
        "'rosbags' package (the 'ros' extra)")


def pytest_runtest_setup(item):
    if item.get_closest_marker("needs_rosbags") and importlib.util.find_spec("rosbags") is None:
        pytest.skip("the optional 'rosbags' package (the 'ros' extra) is not installed")


@pytest.fixture(scope="session")
def shared_data():
    """The recorded data folder: skip when absent, fail when running in CI."""
    home = get_data_home()
    if home is None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("CI=true but the recorded data (../shared/data) was not found")
        pytest.skip("the recorded data (../shared/data or SKBOOSTRANGE_DATA) is not present")
    return home
