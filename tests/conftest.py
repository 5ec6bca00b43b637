import numpy as np
import pytest

import snapff
from browser import browser  # noqa: F401  (the fixture: a headless, offline Chromium; tests/browser.py)

TS = 0.25e-3


def reference_axis():
    return snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0), snapff.Mode(1100, 0.02, -1.0),
                                    snapff.Mode(2500, 0.02, 1.0)])


@pytest.fixture
def axis():
    return reference_axis()


@pytest.fixture
def controller(axis):
    return snapff.pd_lowpass(axis, 80.0, TS, lowpass_hz=400.0)


def bang_bang_acceleration(n_pre=100, n_acc=400, n_post=400, a=10.0):
    """+a, -a with rest before and after: a rigid-body move that ends at rest."""
    return np.concatenate([np.zeros(n_pre), np.full(n_acc, a), np.full(n_acc, -a), np.zeros(n_post)])
