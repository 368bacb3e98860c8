import numpy as np
import pytest

import vehicle


@pytest.fixture(scope="session")
def sedan():
    return vehicle.load("midsize_sedan")


@pytest.fixture(scope="session")
def sedan_no_camber(sedan):
    """The sedan's rigid variant (no kinematics, compliance or toe; rigid in roll and steering)
    without static camber: the car of the rigid-body closed forms."""
    return sedan.rigid().replace(static_camber_front_rad=0.0, static_camber_rear_rad=0.0)


def step_steer(model, force, steer=0.03, at=0.5):
    """controller(t, x): a steer step at time `at` with a constant longitudinal force command."""
    before = np.asarray(model.control(0.0, force), dtype=float)
    after = np.asarray(model.control(steer, force), dtype=float)
    return lambda t, x: after if t >= at else before
