"""Fixtures of the tyre tests (issue 2): the paper's tyre and a seeded generator."""

import numpy as np
import pytest

import tyre


@pytest.fixture(scope="session")
def paper_tyre():
    return tyre.load("bakker1987")


@pytest.fixture(scope="session")
def c(paper_tyre):
    return paper_tyre.coefficients


@pytest.fixture
def rng():
    return np.random.default_rng(870421)
