"""Shared fixtures of the uwbkit Python tests: the source tree (scenarios) and a fixed layout."""
import os

import numpy as np
import pytest

SOURCE_DIR = os.environ.get("UWB_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))


@pytest.fixture
def anchors():
    # Six anchors at two heights around a 10 m x 10 m room (not coplanar: 3-D is determined).
    return np.array([[0, 0, 0.3], [10, 0, 3.0], [10, 10, 0.3], [0, 10, 3.0], [5, -2, 2.0], [5, 12, 1.0]])


@pytest.fixture
def scenario():
    return lambda name: os.path.join(SOURCE_DIR, "scenarios", name)
