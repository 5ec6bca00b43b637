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


def closed_loop_matrix(controller, dplant, delay):
    """The loop's state matrix with r = 0, assembled in numpy from the plant's and the
    controller's own state spaces (DiscretePlant.matrices, Controller.matrices): an oracle
    for the core's closed-loop poles, whose eigenvalues numpy (LAPACK dgeev) computes."""
    ap, bp, cp, _ = dplant.matrices()
    ac, bc, cc, dc = controller.matrices()
    npl, nc = ap.shape[0], ac.shape[0]
    n = npl + nc + delay
    a = np.zeros((n, n))
    a[:npl, :npl] = ap
    a[npl:npl + nc, npl:npl + nc] = ac
    meas = np.zeros((1, n))            # the measurement the controller sees
    if delay == 0:
        meas[0, :npl] = cp[0]
    else:
        a[npl + nc, :npl] = cp[0]      # w1+ = y, w2+ = w1, ..., the controller sees w_d
        for i in range(1, delay):
            a[npl + nc + i, npl + nc + i - 1] = 1.0
        meas[0, n - 1] = 1.0
    u_row = np.zeros((1, n))           # u = C_c x_c + D_c e with e = -meas
    u_row[0, npl:npl + nc] = cc[0]
    u_row -= dc[0, 0] * meas
    a[:npl, :] += bp @ u_row
    a[npl:npl + nc, :] -= bc @ meas
    return a


#: Three modes 0.2 Hz apart at zeta = 0.002: lightly damped clustered poles, where a
#: characteristic polynomial loses digits (a Schur-Cohn test on one was 1.2e-4 off).
CLUSTERED_MODES = [(600.0, 0.002, 1.0), (600.2, 0.002, 1.0), (600.4, 0.002, 1.0)]
