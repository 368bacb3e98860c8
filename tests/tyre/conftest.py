import math

import numpy as np
import pytest

import tyre

DEG = math.pi / 180.0
LOADS_N = (2000.0, 4000.0, 6000.0, 8000.0)


@pytest.fixture(scope="session")
def paper_tyre():
    return tyre.load("bakker1987")


@pytest.fixture(scope="session")
def c(paper_tyre):
    return paper_tyre.coefficients


@pytest.fixture
def rng():
    return np.random.default_rng(870421)
