import os

import pytest

from skboostrange.datasets import get_data_home


@pytest.fixture(scope="session")
def shared_data():
    """The recorded data folder: skip when absent, fail when running in CI."""
    home = get_data_home()
    if home is None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("CI=true but the recorded data (../shared/data) was not found")
        pytest.skip("the recorded data (../shared/data or SKBOOSTRANGE_DATA) is not present")
    return home
